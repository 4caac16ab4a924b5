"""What a stability boundary is, as a problem: Δ(iξ; x, y) = 0 in a box of two parameters.

A Hopf boundary is the set of parameter pairs (x, y) at which the characteristic function has a
pair of roots ±iξ on the imaginary axis: the two real equations

    Re Δ(iξ; x, y) = 0,    Im Δ(iξ; x, y) = 0                                   (*)

in the three unknowns (ξ, x, y).  For the spring-pendulum (3.11) its closed form is (3.10)
(thesis Section B.2.5, (B.39)); for the rod models it is the curve ℓ*(τg) of Figs. 3.6-3.7 and the
vertical line τg = τg* of the microgravity model (3.51).

:class:`BoundaryProblem` says what (the equation, the two free :class:`Axis` and the other
parameters' values), :class:`BoundaryOptions` how to trace, :class:`BoundaryPoint` is one solution
of (*).  The evaluator gives (*) and its real 2×3 Jacobian with ∂Δ(iξ)/∂ξ = i Δ'(iξ) and ∂Δ/∂p
from :meth:`BoundCharacteristic.dp`, counting evaluations; Newton with one parameter held solves
(*) for a start (:mod:`continuation.boundaries.start`) and on a box edge
(:mod:`continuation.boundaries.tracer`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Mapping

import numpy as np

from continuation.equation.characteristic import BoundCharacteristic, CharacteristicEquation
from continuation.errors import NumericalFailure
from continuation.validation import check_choice, check_int, check_real, check_step_factors, check_steps

__all__ = ["Axis", "BoundaryProblem", "BoundaryOptions", "BoundaryPoint"]


@dataclass(frozen=True)
class Axis:
    """One free parameter and its range: ``name`` in ``[lo, hi]``."""

    name: str
    lo: float
    hi: float

    def __post_init__(self):
        if not (math.isfinite(self.lo) and math.isfinite(self.hi) and self.lo < self.hi):
            raise ValueError(f"range of {self.name}: need finite lo < hi; got "
                             f"[{self.lo}, {self.hi}]")

    @property
    def width(self) -> float:
        return self.hi - self.lo

    def contains(self, value: float, slack: float = 1e-12) -> bool:
        pad = slack * self.width
        return self.lo - pad <= value <= self.hi + pad


def _axis(spec, label: str) -> Axis:
    if isinstance(spec, Axis):
        return spec
    try:
        name, lo, hi = spec
    except (TypeError, ValueError):
        raise ValueError(f"{label}: expected (name, lo, hi); got {spec!r}") from None
    return Axis(str(name), float(lo), float(hi))


@dataclass(frozen=True)
class BoundaryProblem:
    """What to trace: Δ(iξ; x, y) = 0 in the box ``x.lo ≤ x ≤ x.hi``, ``y.lo ≤ y ≤ y.hi``.

    Parameters
    ----------
    equation : CharacteristicEquation
        The characteristic function Δ(ω; p), ω dimensionless.
    x, y : (name, lo, hi) or Axis
        The two free parameters (names from ``equation.parameters``) and their ranges.
    values : mapping, optional
        Values of the other parameters (defaults: ``equation.values``); values given for x or y
        are used where a starting point needs them (:func:`start_from_hopf`).
    """

    equation: CharacteristicEquation
    x: Axis
    y: Axis
    values: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "x", _axis(self.x, "x"))
        object.__setattr__(self, "y", _axis(self.y, "y"))
        params = self.equation.parameters
        for label, axis in (("x", self.x), ("y", self.y)):
            if axis.name not in params:
                raise ValueError(f"{label}: unknown parameter {axis.name!r}; valid: "
                                 f"{', '.join(params)}")
        if self.x.name == self.y.name:
            raise ValueError(f"x and y must be different parameters; got {self.x.name!r} twice")
        unknown = set(self.values) - set(params)
        if unknown:
            raise ValueError(f"values: unknown parameter(s) {', '.join(sorted(unknown))}; "
                             f"valid: {', '.join(params)}")
        merged = dict(self.equation.values)
        merged.update({k: float(v) for k, v in self.values.items()})
        object.__setattr__(self, "values", merged)

    def bind(self, x: float, y: float) -> BoundCharacteristic:
        """Δ(·; x, y) with the other parameters at ``values``."""
        return self.equation.bind(self.values, **{self.x.name: x, self.y.name: y})

    def inside(self, x: float, y: float) -> bool:
        return self.x.contains(x) and self.y.contains(y)


@dataclass(frozen=True)
class BoundaryOptions:
    """How to trace.  Steps are arclengths in scaled unknowns (fractions of the box).

    Parameters
    ----------
    step, min_step, max_step : float
        Initial, smallest and largest step; ``min_step <= step <= max_step``.
    grow, shrink : float
        Step factor after an easy step (> 1) and after a failed one (in (0, 1)).
    max_newton : int
        Chord-Newton iterations allowed per step before the step is halved.
    newton_tol : float
        Convergence tolerance on the scaled Newton correction.
    max_points : int
        Points per direction (the start included).
    max_angle : float
        Largest turn of the tangent between two points, radians.
    xi_min : float
        Stop when ξ falls below ``xi_min`` times the starting frequency.
    on_failure : str
        ``"raise"`` (NumericalFailure) or ``"stop"`` (status ``"failed"``, points kept).
    """

    step: float = 0.02
    min_step: float = 1e-7
    max_step: float = 0.1
    grow: float = 1.6
    shrink: float = 0.5
    max_newton: int = 8
    newton_tol: float = 1e-12
    max_points: int = 2000
    max_angle: float = 0.4
    xi_min: float = 1e-6
    on_failure: str = "raise"

    def __post_init__(self):
        check_steps(self.min_step, self.step, self.max_step)
        check_step_factors(self.grow, self.shrink)
        check_int("max_newton", self.max_newton, 2)
        check_real("newton_tol", self.newton_tol, 0.0, 1e-3, low_open=True, high_open=True)
        check_int("max_points", self.max_points, 1)
        check_real("max_angle", self.max_angle, 0.0, math.pi / 2, low_open=True, high_open=True)
        check_real("xi_min", self.xi_min, 0.0, 1.0, high_open=True)
        check_choice("on_failure", self.on_failure, ("raise", "stop"))


@dataclass(frozen=True)
class BoundaryPoint:
    """A point of the boundary: Δ(iξ; x, y) = 0 with ``residual`` = |Δ(iξ; x, y)|."""

    x: float
    y: float
    xi: float
    residual: float


# ---------------------------------------------------------------------------------------------
# evaluation with counters


class _Evaluator:
    """Δ(iξ; x, y) and its real 2×3 Jacobian, counting evaluations of Δ, Δ' and ∂Δ/∂p."""

    def __init__(self, problem: BoundaryProblem):
        self.problem = problem
        self.counts = {"f": 0, "df": 0, "dp": 0}
        eq = problem.equation
        counts = self.counts

        def counted(fn, key):
            def wrapper(*args):
                counts[key] += 1
                return fn(*args)
            return wrapper

        self.equation = replace(
            eq, f=counted(eq.f, "f"), df_domega=counted(eq.df_domega, "df"),
            df_dparams={k: counted(v, "dp") for k, v in eq.df_dparams.items()})
        self.base = [float(problem.values[p]) for p in eq.parameters]
        self.ix = eq.parameters.index(problem.x.name)
        self.iy = eq.parameters.index(problem.y.name)

    @property
    def total(self) -> int:
        return sum(self.counts.values())

    def bound(self, x: float, y: float) -> BoundCharacteristic:
        args = list(self.base)
        args[self.ix] = x
        args[self.iy] = y
        return BoundCharacteristic(self.equation, tuple(args))

    def residual(self, xi: float, x: float, y: float) -> np.ndarray:
        d = self.bound(x, y).f(1j * xi)
        return np.array([d.real, d.imag])

    def jacobian(self, xi: float, x: float, y: float) -> np.ndarray:
        """Rows Re, Im; columns ∂/∂ξ, ∂/∂x, ∂/∂y."""
        b = self.bound(x, y)
        w = 1j * xi
        d_xi = 1j * b.df(w)
        d_x = b.dp(self.problem.x.name, w)
        d_y = b.dp(self.problem.y.name, w)
        return np.array([[d_xi.real, d_x.real, d_y.real], [d_xi.imag, d_x.imag, d_y.imag]])


def _solve_fixed(ev: _Evaluator, u: np.ndarray, fixed: int, scale: np.ndarray, *,
                 tol: float = 1e-13, max_iter: int = 30) -> tuple[np.ndarray, float]:
    """Newton on (*) with unknown ``fixed`` (1 = x, 2 = y) held; u = (ξ, x, y) unscaled."""
    u = np.array(u, dtype=float)
    free = [0, 2] if fixed == 1 else [0, 1]
    for _ in range(max_iter):
        F = ev.residual(*u)
        J = ev.jacobian(*u)[:, free] * scale[free]
        try:
            delta = -np.linalg.solve(J, F)
        except np.linalg.LinAlgError:
            raise NumericalFailure("boundary start: singular Jacobian (Δ does not depend on the "
                                   "free parameter here?); scan the other axis or give a guess")
        u[free] += delta * scale[free]
        if not np.all(np.isfinite(u)):
            break
        if np.max(np.abs(delta)) < tol:
            d = ev.bound(u[1], u[2]).f(1j * u[0])
            return u, abs(d)
    raise NumericalFailure("boundary: Newton on Δ(iξ) = 0 did not converge from "
                           f"(xi, x, y) = ({u[0]:.6g}, {u[1]:.6g}, {u[2]:.6g}); "
                           "give a better guess or change the range")
