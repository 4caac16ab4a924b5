"""Stability boundaries in a plane of two parameters: two-parameter Hopf continuation.

A Hopf boundary is the set of parameter pairs (x, y) at which the characteristic function has a
pair of roots ±iξ on the imaginary axis: the two real equations

    Re Δ(iξ; x, y) = 0,    Im Δ(iξ; x, y) = 0                                   (*)

in the three unknowns (ξ, x, y).  For the spring-pendulum (3.11) its closed form is (3.10)
(thesis Section B.2.5, (B.39)); for the rod models it is the curve ℓ*(τg) of Figs. 3.6-3.7 and the
vertical line τg = τg* of the microgravity model (3.51).

The curve is traced by pseudo-arclength continuation with both parameters free:

- unknowns are scaled, v = (ξ/sξ, x/Lx, y/Ly) with Lx, Ly the widths of the parameter box and
  sξ the starting frequency, so that one step length means the same in any units;
- the tangent is the null vector of the 2×3 Jacobian of (*) (the cross product of its rows),
  with ∂Δ(iξ)/∂ξ = i Δ'(iξ) and ∂Δ/∂p from :meth:`BoundCharacteristic.dp`;
- the predictor steps along the tangent; the corrector is a chord Newton iteration on (*)
  augmented by the arclength condition t·(v − v_pred) = 0, reusing the Jacobian of the last
  accepted point (one evaluation of Δ per iteration);
- the step grows when the corrector converges easily and shrinks when it is slow, fails, jumps
  (correction larger than the step) or turns too sharply;
- the trace stops at the edge of the box (the last point is solved exactly on the edge), when
  ξ falls to zero (the Hopf curve meets a real-root curve), or after ``max_points``.

:class:`BoundaryTracer` is an iterator over :class:`BoundaryPoint`; :func:`trace_boundary`
collects both directions from a starting point into a :class:`BoundaryCurve`.  Starting points
come from :func:`find_start` (a scan of the spectral abscissa along one axis, or a guess) or
:func:`start_from_hopf`.  :func:`classify_regions` labels a grid as stable node / stable spiral /
unstable (Fig. 3.1b's three regions) and :func:`plot_boundary` draws curves and regions.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field, replace
from typing import Callable, Iterator, Mapping, Sequence

import numpy as np

from continuation.equation.characteristic import BoundCharacteristic, CharacteristicEquation
from continuation.errors import NumericalFailure
from continuation.validation import check_choice, check_int, check_real, check_step_factors, check_steps
from continuation.records import HopfPoint

__all__ = ["Axis", "BoundaryProblem", "BoundaryOptions", "BoundaryPoint", "BoundaryTracer",
           "BoundaryCurve", "RegionMap", "REGION_NAMES", "find_start", "start_from_hopf",
           "trace_boundary", "classify", "classify_regions", "plot_boundary"]

#: Labels of :class:`RegionMap` codes 0, 1, 2 (thesis Fig. 3.1b).
REGION_NAMES = ("stable node", "stable spiral", "unstable")


# ---------------------------------------------------------------------------------------------
# problem, options, points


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


# ---------------------------------------------------------------------------------------------
# starting points


def find_start(problem: BoundaryProblem, *, x: float | None = None, y: float | None = None,
               spectral_abscissa: Callable[[BoundCharacteristic], tuple[float, float]] | None = None,
               guess: tuple[float, float] | None = None, n_scan: int = 41,
               real_tol: float = 1e-8) -> BoundaryPoint:
    """A first boundary point with one parameter fixed.

    Give exactly one of ``x`` or ``y`` (the fixed value); the other parameter is free.  Either
    ``guess = (xi, value of the free parameter)`` is refined by Newton, or the free parameter is
    scanned over its range (``n_scan`` points) with ``spectral_abscissa(fn) -> (re, im)`` (the
    real and imaginary part of the rightmost root of ``fn``), and the first change of sign of
    ``re`` through a complex pair is refined.  Scan along y for a boundary that is not
    horizontal, along x for one that is not vertical.  A rightmost root with
    ``|im| <= real_tol * max(1, |re|)`` is real: its crossings are not Hopf points.

    Raises
    ------
    ValueError
        Bad input.  NumericalFailure: no Hopf crossing in the range, or no convergence.
    """
    if (x is None) == (y is None):
        raise ValueError("find_start: give exactly one of x= or y= (the fixed value); "
                         f"got x={x}, y={y}")
    if (spectral_abscissa is None) == (guess is None):
        raise ValueError("find_start: give exactly one of spectral_abscissa= or guess=")
    fixed_axis, free_axis = (problem.x, problem.y) if x is not None else (problem.y, problem.x)
    fixed_value = float(x if x is not None else y)
    if not fixed_axis.contains(fixed_value):
        raise ValueError(f"{fixed_axis.name} must be in [{fixed_axis.lo:g}, {fixed_axis.hi:g}]; "
                         f"got {fixed_value:g}")
    fixed = 1 if x is not None else 2
    ev = _Evaluator(problem)

    def point(xi, value):
        u = np.empty(3)
        u[0] = xi
        u[fixed] = fixed_value
        u[3 - fixed] = value
        return u

    if guess is not None:
        xi0, value0 = (float(g) for g in guess)
        scale = np.array([max(abs(xi0), 1e-12), problem.x.width, problem.y.width])
        u, res = _solve_fixed(ev, point(xi0, value0), fixed, scale)
        return _checked_start(problem, u, res)
    if not (isinstance(n_scan, int) and n_scan >= 2):
        raise ValueError(f"n_scan must be an integer in [2, inf); got {n_scan}")
    values = np.linspace(free_axis.lo, free_axis.hi, n_scan)
    scanned = []
    for value in values:
        u = point(0.0, value)
        re, im = spectral_abscissa(ev.bound(u[1], u[2]))
        re, im = float(re), abs(float(im))
        if im <= real_tol * max(1.0, abs(re)):
            im = 0.0  # a real root
        scanned.append((re, im))
    for k in range(n_scan - 1):
        (re0, im0), (re1, im1) = scanned[k], scanned[k + 1]
        if (re0 < 0) == (re1 < 0):
            continue
        if im0 == 0 and im1 == 0:
            continue  # a real root crosses: not a Hopf point
        lam = re0 / (re0 - re1)
        value = values[k] + lam * (values[k + 1] - values[k])
        xi0 = im0 if abs(re0) < abs(re1) and im0 > 0 else (im1 if im1 > 0 else im0)
        scale = np.array([max(xi0, 1e-12), problem.x.width, problem.y.width])
        try:
            u, res = _solve_fixed(ev, point(xi0, value), fixed, scale)
        except NumericalFailure:
            continue
        lo, hi = sorted((values[k], values[k + 1]))
        span = hi - lo
        if u[0] > 0 and lo - 0.5 * span <= u[3 - fixed] <= hi + 0.5 * span:
            return _checked_start(problem, u, res)
    raise NumericalFailure(f"find_start: no Hopf crossing found for {free_axis.name} in "
                           f"[{free_axis.lo:g}, {free_axis.hi:g}] at {fixed_axis.name} = "
                           f"{fixed_value:g}; widen the range, raise n_scan or give a guess")


def start_from_hopf(problem: BoundaryProblem, hopf: HopfPoint) -> BoundaryPoint:
    """The boundary point of a one-parameter Hopf point (:class:`HopfPoint`).

    ``hopf.parameter`` must be x or y; the other free parameter takes its value from
    ``problem.values``.  The point is re-solved by Newton from (``hopf.omega``, ``hopf.value``).
    """
    names = (problem.x.name, problem.y.name)
    if hopf.parameter not in names:
        raise ValueError(f"hopf.parameter must be one of {names}; got {hopf.parameter!r}")
    if hopf.parameter == problem.x.name:
        return find_start(problem, y=problem.values[problem.y.name],
                          guess=(hopf.omega, hopf.value))
    return find_start(problem, x=problem.values[problem.x.name], guess=(hopf.omega, hopf.value))


def _checked_start(problem: BoundaryProblem, u: np.ndarray, res: float) -> BoundaryPoint:
    xi, x, y = (float(v) for v in u)
    if not xi > 1e-8:
        raise NumericalFailure(f"boundary start converged to xi = {xi:.3g} ~ 0 (a real root, not "
                               "a Hopf pair); give a guess with xi > 0")
    if not problem.inside(x, y):
        raise NumericalFailure(f"boundary start ({problem.x.name}, {problem.y.name}) = "
                               f"({x:.6g}, {y:.6g}) lies outside the box; change the guess or range")
    return BoundaryPoint(x, y, abs(xi), res)


# ---------------------------------------------------------------------------------------------
# the tracer


def _tangent(J: np.ndarray) -> np.ndarray:
    t = np.cross(J[0], J[1])
    n = np.linalg.norm(t)
    if not (n > 1e-14 * np.linalg.norm(J[0]) * np.linalg.norm(J[1])) or not np.isfinite(n):
        raise NumericalFailure("boundary: the 2x3 Jacobian of Δ(iξ) is singular (double root "
                               "or ξ = 0); the curve cannot be continued here")
    return t / n


class BoundaryTracer:
    """Iterator over the points of a Hopf boundary, from ``start`` in one direction.

    Parameters
    ----------
    problem : BoundaryProblem
    start : BoundaryPoint
        A point on the boundary (:func:`find_start`, :func:`start_from_hopf`).
    options : BoundaryOptions, optional
    direction : +1 or -1
        +1 moves first towards increasing values of whichever parameter changes faster (in box
        units) at the start; -1 the other way.

    After iteration, ``status`` is one of ``"box"``, ``"xi_to_zero"``, ``"max_points"``,
    ``"closed"`` or ``"failed"`` (with ``message``); ``evaluations`` counts calls of Δ, Δ' and
    symbolic ∂Δ/∂p (finite-difference ∂Δ/∂p count as calls of Δ).
    """

    def __init__(self, problem: BoundaryProblem, start: BoundaryPoint,
                 options: BoundaryOptions | None = None, direction: int = 1):
        if direction not in (1, -1):
            raise ValueError(f"direction must be +1 or -1; got {direction}")
        if not isinstance(start, BoundaryPoint):
            raise ValueError(f"start must be a BoundaryPoint; got {type(start).__name__}")
        self.problem = problem
        self.options = options or BoundaryOptions()
        self.direction = direction
        self.start = start
        self.status = "running"
        self.message = ""
        self.points = 0
        self._ev = _Evaluator(problem)
        self._scale = np.array([max(abs(start.xi), 1e-12), problem.x.width, problem.y.width])
        self._h = self.options.step
        self._v = None
        self._curvature = None

    @property
    def evaluations(self) -> int:
        return self._ev.total

    @property
    def counts(self) -> dict:
        return dict(self._ev.counts)

    def __iter__(self) -> Iterator[BoundaryPoint]:
        return self

    def __next__(self) -> BoundaryPoint:
        if self.status != "running":
            raise StopIteration
        if self._v is not None and self.points >= self.options.max_points:
            return self._stop("max_points", f"{self.points} points")
        try:
            return self._first() if self._v is None else self._step()
        except NumericalFailure as exc:
            if self.options.on_failure == "raise":
                self.status, self.message = "failed", str(exc)
                raise
            return self._stop("failed", str(exc))

    # -- internals ------------------------------------------------------------------------

    def _stop(self, status: str, message: str = ""):
        self.status, self.message = status, message
        raise StopIteration

    def _u(self, v: np.ndarray) -> np.ndarray:
        return v * self._scale

    def _jac_scaled(self, u: np.ndarray) -> np.ndarray:
        return self._ev.jacobian(*u) * self._scale

    def _factor(self, Jv: np.ndarray, t: np.ndarray) -> np.ndarray:
        A = np.vstack([Jv, t])
        try:
            return np.linalg.inv(A)
        except np.linalg.LinAlgError:
            raise NumericalFailure("boundary: singular augmented Jacobian") from None

    def _first(self) -> BoundaryPoint:
        s = self.start
        u = np.array([s.xi, s.x, s.y])
        if not self.problem.inside(s.x, s.y):
            raise ValueError(f"start ({self.problem.x.name}, {self.problem.y.name}) = "
                             f"({s.x:g}, {s.y:g}) must lie in the box [{self.problem.x.lo:g}, "
                             f"{self.problem.x.hi:g}] x [{self.problem.y.lo:g}, {self.problem.y.hi:g}]")
        Jv = self._jac_scaled(u)
        t = _tangent(Jv)
        lead = 1 if abs(t[1]) >= abs(t[2]) else 2
        if t[lead] < 0:
            t = -t
        self._t = self.direction * t
        self._v = u / self._scale
        self._v0 = self._v.copy()
        self._Ainv = self._factor(Jv, self._t)
        self.points = 1
        return s

    def _chord(self, v_pred: np.ndarray) -> tuple[np.ndarray | None, float, int]:
        """Quasi-Newton from the predictor: the last point's Jacobian, improved by Broyden's
        rank-one updates; one evaluation of Δ per iteration.

        Returns (v, |Δ| at v, iterations) once the next correction would be below ``newton_tol``
        (v is the iterate at which Δ was evaluated, so the residual is exact), or
        (None, nan, iterations) when the iteration is slow or diverges.
        """
        opts = self.options
        v = v_pred.copy()
        B = self._Ainv.copy()
        prev = math.inf
        G_old = s_old = None
        for k in range(1, opts.max_newton + 1):
            F = self._ev.residual(*self._u(v))
            G = np.array([F[0], F[1], float(self._t @ (v - v_pred))])
            if G_old is not None:
                yk = G - G_old
                By = B @ yk
                denom = float(s_old @ By)
                if denom != 0 and math.isfinite(denom):
                    B = B + np.outer(s_old - By, s_old @ B) / denom
            delta = -(B @ G)
            nrm = float(np.max(np.abs(delta)))
            if not math.isfinite(nrm):
                return None, math.nan, k
            if nrm <= opts.newton_tol:
                return v, float(np.hypot(F[0], F[1])), k
            if k > 1 and nrm > 0.5 * prev:
                # slow or diverging: accept only at the noise floor
                if nrm <= 1e3 * opts.newton_tol:
                    return v, float(np.hypot(F[0], F[1])), k
                return None, math.nan, k
            v = v + delta
            prev, G_old, s_old = nrm, G, delta
        return None, math.nan, opts.max_newton

    def _step(self) -> BoundaryPoint:
        opts = self.options
        v_old, t_old = self._v, self._t
        while True:
            h = self._h
            if h < opts.min_step:
                xi_small = self._v[0] < 1e-2  # ξ below 1 % of its start: the BT-like end
                if xi_small:
                    return self._stop("xi_to_zero", "step underflow as xi -> 0")
                raise NumericalFailure(
                    f"boundary: step fell below min_step={opts.min_step:g} at "
                    f"({self.problem.x.name}, {self.problem.y.name}) = "
                    f"({self._u(v_old)[1]:.6g}, {self._u(v_old)[2]:.6g}); lower min_step or "
                    "raise max_newton")
            v_pred = v_old + h * t_old
            if self._curvature is not None:
                v_pred = v_pred + 0.5 * h * h * self._curvature
            v_new, res, its = self._chord(v_pred)
            if v_new is None or np.max(np.abs(v_new - v_pred)) > 0.5 * h + 10 * opts.newton_tol:
                self._h = h * opts.shrink
                continue
            u_new = self._u(v_new)
            if u_new[0] <= opts.xi_min * self._scale[0]:
                # ξ → 0: the Hopf curve ends on a curve of real roots; approach it by halving
                if h <= 1e-3 or v_old[0] <= 1e-3:
                    return self._stop("xi_to_zero", f"xi = {self._u(v_old)[0]:.3g} at the end")
                self._h = h * opts.shrink
                continue
            if not self.problem.inside(u_new[1], u_new[2]):
                return self._clip(v_old, v_new)
            Jv = self._jac_scaled(u_new)
            t_new = _tangent(Jv)
            if t_new @ t_old < 0:
                t_new = -t_new
            if t_new @ t_old < math.cos(opts.max_angle):
                self._h = h * opts.shrink
                continue
            break
        # closed curve: the step passed by the start point again
        if self.points >= 3 and _segment_distance(self._v0, v_old, v_new) < 0.25 * h:
            return self._stop("closed", "the boundary closed on its start point")
        arc = float(np.linalg.norm(v_new - v_old))
        self._curvature = (t_new - t_old) / arc if arc > 0 else None
        self._v, self._t = v_new, t_new
        self._Ainv = self._factor(Jv, t_new)
        if its <= 5:
            self._h = min(h * opts.grow, opts.max_step)
        elif its >= 7:
            self._h = max(h * 0.7, opts.min_step)
        self.points += 1
        return BoundaryPoint(float(u_new[1]), float(u_new[2]), float(u_new[0]), res)

    def _clip(self, v_old: np.ndarray, v_new: np.ndarray) -> BoundaryPoint:
        """Last point: the crossing of the box edge, solved exactly on the edge."""
        p = self.problem
        u_old, u_new = self._u(v_old), self._u(v_new)
        crossings = []
        for idx, axis in ((1, p.x), (2, p.y)):
            for edge in (axis.lo, axis.hi):
                if (u_old[idx] - edge) * (u_new[idx] - edge) < 0 or (
                        not axis.contains(u_new[idx]) and u_old[idx] == edge):
                    lam = (edge - u_old[idx]) / (u_new[idx] - u_old[idx])
                    crossings.append((lam, idx, edge))
        crossings.sort()
        for lam, idx, edge in crossings:
            u = u_old + lam * (u_new - u_old)
            u[idx] = edge
            if lam <= 1e-12:
                return self._stop("box", "started on the box edge")
            try:
                u, res = _solve_fixed(self._ev, u, idx, self._scale)
            except NumericalFailure:
                continue
            if p.inside(u[1], u[2]) and u[0] > 0:
                self.points += 1
                self.status, self.message = "box", f"{'x' if idx == 1 else 'y'} = {edge:g}"
                return BoundaryPoint(float(u[1]), float(u[2]), float(u[0]), float(res))
        raise NumericalFailure("boundary: could not solve the last point on the box edge")


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    d = b - a
    lam = float(np.clip((p - a) @ d / max(d @ d, 1e-300), 0.0, 1.0))
    return float(np.linalg.norm(a + lam * d - p))


# ---------------------------------------------------------------------------------------------
# curves


@dataclass(frozen=True)
class BoundaryCurve:
    """A traced boundary: points ordered along the curve.

    ``status`` holds the stop reason of each direction traced; ``evaluations`` the number of
    calls of Δ, Δ' and ∂Δ/∂p spent on tracing (not on finding the start).
    """

    x_name: str
    y_name: str
    x: np.ndarray
    y: np.ndarray
    xi: np.ndarray
    residual: np.ndarray
    status: tuple[str, ...] = ()
    evaluations: int = 0
    #: "hopf" (Δ(iξ; x, y) = 0, ξ > 0) or "real" (a real root through ω = 0: Δ(0; x, y) = 0)
    kind: str = "hopf"

    @classmethod
    def from_points(cls, problem: BoundaryProblem, points: Sequence[BoundaryPoint],
                    status: tuple[str, ...] = (), evaluations: int = 0) -> "BoundaryCurve":
        arr = np.array([[q.x, q.y, q.xi, q.residual] for q in points], dtype=float).reshape(-1, 4)
        return cls(problem.x.name, problem.y.name, arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3],
                   tuple(status), int(evaluations))

    def __len__(self) -> int:
        return len(self.x)

    @property
    def points(self) -> list[BoundaryPoint]:
        return [BoundaryPoint(*map(float, row))
                for row in zip(self.x, self.y, self.xi, self.residual)]

    @property
    def evaluations_per_point(self) -> float:
        return self.evaluations / max(len(self), 1)

    def _repr_html_(self) -> str:
        from continuation.records import html_table
        rows = [("axes", f"{self.x_name} × {self.y_name}"), ("points", len(self)), ("stop reasons", self.status)]
        if len(self):
            rows += [(f"{self.x_name} range", f"[{np.min(self.x):.6g}, {np.max(self.x):.6g}]"),
                     (f"{self.y_name} range", f"[{np.min(self.y):.6g}, {np.max(self.y):.6g}]"),
                     ("ξ range", f"[{np.min(self.xi):.6g}, {np.max(self.xi):.6g}]"),
                     ("largest |Δ(iξ)|", f"{np.max(self.residual):.2e}")]
        return html_table("Stability boundary curve", rows)

    def _repr_png_(self) -> bytes | None:
        if not len(self):
            return None
        from continuation.plotting import boundary_figure, png_bytes
        return png_bytes(boundary_figure(self))

    def to_csv(self, path) -> None:
        """Columns: x name, y name, xi, residual (:func:`write_csv` for several curves)."""
        write_csv([self], path)

    def as_json(self) -> dict:
        return {"kind": self.kind, "x": self.x_name, "y": self.y_name, "status": list(self.status),
                "evaluations": self.evaluations,
                "points": [{self.x_name: float(a), self.y_name: float(b), "xi": float(c),
                            "residual": float(d)}
                           for a, b, c, d in zip(self.x, self.y, self.xi, self.residual)]}


def write_csv(curves: Sequence["BoundaryCurve"], path, *, kinds: Sequence[str] | None = None,
              time_unit: Callable[[float, float], float] | None = None) -> None:
    """The points of ``curves``, one row each, values written to round-trip (repr).

    Columns: ``curve`` (its index, when there are several curves or ``kinds`` are given), the
    x and y names, ``xi`` (dimensionless frequency), ``omega_rad_per_s`` (when ``time_unit(x, y)``
    gives the seconds per model time unit there), ``residual``, and last ``kind`` (with
    ``curve``).
    """
    several = len(curves) != 1 or kinds is not None
    first = curves[0] if curves else None
    names = [first.x_name, first.y_name] if first is not None else ["x", "y"]
    header = (["curve"] if several else []) + names + ["xi"] \
        + (["omega_rad_per_s"] if time_unit is not None else []) + ["residual"] \
        + (["kind"] if several else [])
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for k, curve in enumerate(curves):
            kind = kinds[k] if kinds is not None else curve.kind
            for xv, yv, xi, res in zip(curve.x, curve.y, curve.xi, curve.residual):
                row = ([k] if several else []) + [repr(float(xv)), repr(float(yv)), repr(float(xi))]
                if time_unit is not None:
                    row.append(repr(float(xi) / time_unit(float(xv), float(yv))))
                writer.writerow(row + [repr(float(res))] + ([kind] if several else []))


def trace_boundary(problem: BoundaryProblem, start: BoundaryPoint | HopfPoint,
                   options: BoundaryOptions | None = None, *,
                   both_directions: bool = True) -> BoundaryCurve:
    """Trace the boundary through ``start`` (both ways by default) into a :class:`BoundaryCurve`.

    ``start`` is a :class:`BoundaryPoint` or a :class:`HopfPoint` (see :func:`start_from_hopf`).
    Points run from the end reached with direction -1 to the end reached with +1.
    """
    if isinstance(start, HopfPoint):
        start = start_from_hopf(problem, start)
    forward = BoundaryTracer(problem, start, options, direction=1)
    ahead = list(forward)
    statuses = [forward.status]
    evaluations = forward.evaluations
    behind: list[BoundaryPoint] = []
    if both_directions and forward.status != "closed":
        backward = BoundaryTracer(problem, start, options, direction=-1)
        behind = list(backward)[1:]
        statuses.insert(0, backward.status)
        evaluations += backward.evaluations
    return BoundaryCurve.from_points(problem, behind[::-1] + ahead, tuple(statuses), evaluations)


# ---------------------------------------------------------------------------------------------
# regions and plots


@dataclass(frozen=True)
class RegionMap:
    """Labels of a grid: ``labels[j, i]`` for (x[i], y[j]), codes into :data:`REGION_NAMES`.

    ``rightmost[j, i]`` is the rightmost root found there.
    """

    x_name: str
    y_name: str
    x: np.ndarray
    y: np.ndarray
    labels: np.ndarray
    rightmost: np.ndarray
    names: tuple[str, ...] = REGION_NAMES

    def fraction(self, name: str) -> float:
        return float(np.mean(self.labels == self.names.index(name)))


def classify(root: complex, real_tol: float = 1e-8) -> int:
    """0 stable node (rightmost root real, Re < 0), 1 stable spiral, 2 unstable (Re ≥ 0)."""
    root = complex(root)
    if not (math.isfinite(root.real) and math.isfinite(root.imag)):
        raise NumericalFailure(f"classify: rightmost root is not finite ({root})")
    if root.real >= 0:
        return 2
    return 0 if abs(root.imag) <= real_tol * max(1.0, abs(root.real)) else 1


def classify_regions(problem: BoundaryProblem, rightmost: Callable[[BoundCharacteristic], complex],
                     *, nx: int = 60, ny: int = 60, x_values: Sequence[float] | None = None,
                     y_values: Sequence[float] | None = None,
                     real_tol: float = 1e-8) -> RegionMap:
    """Stable node / stable spiral / unstable on a grid of the problem's box (Fig. 3.1b).

    ``rightmost(fn) -> complex`` returns the rightmost root of ``fn`` (a BoundCharacteristic);
    it is what makes this model-agnostic.  A root with ``|Im| <= real_tol * max(1, |Re|)``
    counts as real.
    """
    xs = np.linspace(problem.x.lo, problem.x.hi, nx) if x_values is None else np.asarray(
        x_values, dtype=float)
    ys = np.linspace(problem.y.lo, problem.y.hi, ny) if y_values is None else np.asarray(
        y_values, dtype=float)
    labels = np.empty((len(ys), len(xs)), dtype=int)
    roots = np.empty((len(ys), len(xs)), dtype=complex)
    for j, yv in enumerate(ys):
        for i, xv in enumerate(xs):
            try:
                root = complex(rightmost(problem.bind(xv, yv)))
            except NumericalFailure:   # e.g. Δ beyond double range there: left unclassified (-1)
                roots[j, i] = complex("nan")
                labels[j, i] = -1
                continue
            roots[j, i] = root
            labels[j, i] = classify(root, real_tol)
    return RegionMap(problem.x.name, problem.y.name, xs, ys, labels, roots)


def plot_boundary(curves: Sequence[BoundaryCurve] | BoundaryCurve, regions: RegionMap | None = None,
                  *, path, labels: Sequence[str] | None = None, title: str | None = None,
                  xlabel: str | None = None, ylabel: str | None = None, dpi: int = 120) -> None:
    """Draw boundary curves (and optionally the regions of :func:`classify_regions`) to a PNG
    (:func:`continuation.plotting.plot_boundary`, in the project's palette)."""
    from continuation.plotting import plot_boundary as draw
    draw(curves, regions, path=path, labels=labels, title=title, xlabel=xlabel, ylabel=ylabel, dpi=dpi)
