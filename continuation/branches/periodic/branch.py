"""Branches of periodic orbits: pseudo-arclength continuation in one parameter.

Problem, method and result: a :class:`~.collocation.SystemFamily` (μ ↦ DelaySystem) says what,
:class:`BranchOptions` how, :class:`OrbitBranch` is what came out.  :class:`OrbitContinuation`
is an iterator over the corrected :class:`~.collocation.Orbit` s; :func:`orbits_from_hopf`
collects a branch born at a Hopf point.

The unknowns are z = (nodal profile, period T, parameter μ) with the weighted inner product
⟨a, b⟩ = Σ a_U b_U/(N·m) + a_T b_T + a_μ b_μ (the profile part approximates the L² product
over the period).  A step predicts z + h t along the unit tangent t and corrects with Newton on
the collocation equations, the phase condition (reference: the previous orbit) and
⟨t, z − z_pred⟩ = 0.  Newton reuses the Jacobian of the previous orbit (a chord iteration)
while it contracts fast, and refreshes it otherwise; ∂/∂μ is a forward difference.  A step
that does not converge, or lands farther than h from its prediction, is halved; an easy one
grows the step.  The mesh is re-equidistributed every ``adapt_every`` orbits.

Start at a Hopf point (thesis Theorem B.2.8): the normal form (:mod:`continuation.normal_form`,
first Lyapunov coefficient) predicts the orbit at μ1 = μ0 + δ,
x(t) ≈ x* + 2|z| Re(q e^{iξt}) with |z|² = −α'δ/Re c1 and its period; the secant from the Hopf
point (zero amplitude, T = 2π/ξ) to that prediction is the first tangent.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable, Iterator, Sequence

import numpy as np

from continuation.branches.periodic import special_points as sp_
from continuation.branches.periodic.collocation import (CollocationOptions, NeutralDirections, Orbit,
                                                        PhaseCondition, SystemFamily, _matrix,
                                                        correct_orbit,
                                                        linearise, orbit_from_solution, remesh,
                                                        scale_of, solve_sparse)
from continuation.branches.periodic.floquet import (floquet_mode, floquet_multipliers,
                                                    safe_multiplier_errors)
from continuation.branches.periodic.mesh import Mesh
from continuation.equation.delay_system import DelaySystem
from continuation.errors import NumericalFailure
from continuation.validation import check_int, check_real, check_steps


@dataclass(frozen=True)
class BranchOptions:
    """How a branch of orbits is continued.

    Parameters
    ----------
    collocation : CollocationOptions
        Mesh size, degree, Newton tolerances.
    step, min_step, max_step : float
        Pseudo-arclength steps (weighted norm, see the module docstring);
        ``min_step <= step <= max_step``.
    max_points : int
        Orbits on the branch (landed orbits not counted) before it stops.
    grow : float
        Step factor after an easy step (> 1).
    easy_iterations : int
        A correction with at most this many Newton iterations is easy.
    adapt_every : int
        Re-equidistribute the mesh every this many orbits (0: never).
    initial_amplitude : float
        Size 2|z|·max|q_k| of the first orbit predicted by the normal form (state units).
    detect : bool
        Detect and refine folds, period doublings and tori.
    multiplier_errors : bool
        Estimate the error of each reported multiplier (the orbit solved again on the halved
        mesh, :func:`.floquet.multiplier_errors`; about doubles the cost of an orbit).
    """

    collocation: CollocationOptions = field(default_factory=CollocationOptions)
    step: float = 0.05
    min_step: float = 1e-6
    max_step: float = 0.5
    max_points: int = 50
    grow: float = 1.4
    easy_iterations: int = 4
    adapt_every: int = 5
    initial_amplitude: float = 1e-2
    detect: bool = True
    multiplier_errors: bool = True

    def __post_init__(self):
        check_steps(self.min_step, self.step, self.max_step)
        check_real("initial_amplitude", self.initial_amplitude, 0.0, low_open=True)
        check_int("max_points", self.max_points, 1, 100_000)
        check_real("grow", self.grow, 1.0, 4.0, low_open=True)
        check_int("adapt_every", self.adapt_every, 0)


@dataclass(eq=False)
class _Point:
    """A corrected point of the branch with what the next step needs."""

    mesh: Mesh
    z: np.ndarray
    lin: object
    jp: np.ndarray
    phase: PhaseCondition
    neutral: NeutralDirections
    tangent: np.ndarray
    orbit: Orbit
    floquet: object
    size: float | None = None   # max amplitude over the states, computed once (see _size)

    @property
    def n(self):
        return self.lin.residual.shape[1]

    @property
    def value(self):
        return float(self.z[-1])

    def profile(self, z=None):
        z = self.z if z is None else z
        return z[:-2].reshape(self.mesh.n_nodes, self.n)


def _weights(mesh: Mesh, n: int) -> np.ndarray:
    return np.concatenate([np.full(mesh.n_nodes * n, 1.0 / mesh.n_nodes), [1.0, 1.0]])


def _parameter_column(family, mesh, U, T, value, lin) -> np.ndarray:
    """∂(residual)/∂μ by a forward difference (the system rebuilt at μ + δ)."""
    delta = 1e-7 * (1.0 + abs(value))
    shifted = linearise(family(value + delta), mesh, U, T, jacobian=False)
    return ((shifted.residual - lin.residual) / delta).ravel()


def _bordered(lin, phase, neutral, jp, t_row):
    """Newton matrix of (collocation, phase, neutral conditions, arclength) in
    (profile, T, μ, λ): see :class:`NeutralDirections` for λ."""
    q = neutral.count
    return _matrix(lin, phase, extra_columns=[jp] + neutral.columns(),
                   extra_rows=neutral.rows(2 + q) + [np.concatenate([t_row, np.zeros(q)])])


def _tangent(lin, phase, neutral, jp, direction, weights) -> np.ndarray:
    """Unit tangent (weighted norm) of the branch, oriented along ``direction``."""
    matrix = _bordered(lin, phase, neutral, jp, direction * weights)
    rhs = np.zeros(matrix.shape[0])
    rhs[-1] = 1.0
    t = solve_sparse(matrix, rhs)[: len(direction)]
    t /= math.sqrt(float(t @ (weights * t)))
    if float(t @ (weights * direction)) < 0:
        t = -t
    return t


#: a branch whose amplitude falls below this fraction of its peak ends at a Hopf point
HOPF_FRACTION = 0.05


class OrbitContinuation:
    """Iterator over the orbits of a branch (pseudo-arclength, see the module docstring).

    Parameters
    ----------
    family : SystemFamily
    mesh : Mesh
        Mesh of the seed.
    z_pred : ndarray
        First predicted point (profile, T, μ) on ``mesh``.
    tangent : ndarray
        Direction of the first correction's arclength condition (normalised here).
    reference : ndarray (N·m, n)
        Phase reference of the first correction.
    options : BranchOptions
    bounds : (float, float) or None
        Stop when μ leaves [lo, hi] (the orbit at the crossed end is landed exactly).
    at : sequence of float
        Parameter values at which orbits are landed exactly.
    """

    def __init__(self, family: SystemFamily, mesh: Mesh, z_pred, tangent, reference,
                 options: BranchOptions = BranchOptions(), *, bounds=None, at: Sequence[float] = ()):
        self.family, self.options = family, options
        self.bounds = None if bounds is None else (min(bounds), max(bounds))
        self.targets = sorted(float(v) for v in at)
        self._seed = (mesh, np.asarray(z_pred, float), np.asarray(tangent, float), np.asarray(reference, float))
        self.step = options.step
        self.status, self.message = "running", ""
        self.special_points: list = []
        self.points = 0
        self.current: _Point | None = None
        self.newton_iterations = 0
        self._peak = 0.0

    # -- correction ------------------------------------------------------------------------
    def _correct(self, mesh, z_pred, t, phase, lin0, jp0, neutral=None):
        """Newton on (collocation, phase, neutral conditions, arclength) from z_pred; None
        when it fails."""
        opts = self.options.collocation
        n = phase.row.size // mesh.n_nodes
        weights = _weights(mesh, n)
        z = z_pred.copy()
        shape = (mesh.n_nodes, n)

        def evaluate(z, jacobian):
            return linearise(self.family(z[-1]), mesh, z[:-2].reshape(shape), z[-2], jacobian=jacobian)

        try:
            from scipy.sparse.linalg import splu
            lin = lin0 if lin0 is not None else evaluate(z, True)
            if neutral is None:
                neutral = NeutralDirections(lin, z[:-2].reshape(shape))
            jp = jp0 if jp0 is not None else _parameter_column(self.family, mesh, z[:-2].reshape(shape), z[-2], z[-1], lin)
            lu = splu(_bordered(lin, phase, neutral, jp, t * weights))
            current = lin if lin0 is None else evaluate(z, False)
            lam = np.zeros(neutral.count)
            previous = math.inf
            for iteration in range(1, opts.max_newton + 1):
                U = z[:-2].reshape(shape)
                g = np.concatenate([(current.residual - neutral.forcing(lam)).ravel(), [phase(U)],
                                    neutral(U), [float((t * weights) @ (z - z_pred))]])
                delta = -lu.solve(g)
                z = z + delta[: len(z)]
                lam = lam + delta[len(z):]
                size = np.abs(delta).max()
                current = evaluate(z, False)
                scale = max(1.0, float(np.abs(z[:-2]).max()), abs(z[-2]))
                if size <= opts.newton_tol * scale and np.abs(current.residual).max() <= opts.residual_tol * scale_of(current):
                    self.newton_iterations += iteration
                    final = evaluate(z, True)
                    return z, final, iteration
                if size > 0.3 * previous:   # slow contraction: refresh the Jacobian
                    lin = evaluate(z, True)
                    current = lin
                    jp = _parameter_column(self.family, mesh, z[:-2].reshape(shape), z[-2], z[-1], lin)
                    lu = splu(_bordered(lin, phase, neutral, jp, t * weights))
                    previous = math.inf
                else:
                    previous = size
        except (NumericalFailure, RuntimeError, ValueError, FloatingPointError, OverflowError):
            return None
        return None

    def _make_point(self, mesh, z, lin, direction, errors: bool = True) -> _Point:
        n = lin.residual.shape[1]
        U = z[:-2].reshape(mesh.n_nodes, n)
        phase = PhaseCondition(mesh, U)
        neutral = NeutralDirections(lin, U)
        lin.neutral = neutral.vectors if neutral.count else None
        jp = _parameter_column(self.family, mesh, U, z[-2], z[-1], lin)
        tangent = _tangent(lin, phase, neutral, jp, direction, _weights(mesh, n))
        orbit = orbit_from_solution(self.family, z[-1], mesh, U, z[-2], lin, 0, floquet=False)
        floquet = floquet_multipliers(lin)
        errors = (safe_multiplier_errors(self.family, z[-1], mesh, U, z[-2], floquet.multipliers,
                                         self.options.collocation)
                  if errors and self.options.multiplier_errors else None)
        orbit = replace(orbit, multipliers=floquet.multipliers, trivial_error=floquet.trivial_error,
                        stable=floquet.stable, multiplier_errors=errors, evidence={"monodromy_size": floquet.size,
                                                         "structural_multipliers": floquet.structural})
        return _Point(mesh, z, lin, jp, phase, neutral, tangent, orbit, floquet)

    def _first(self) -> _Point:
        mesh, z_pred, t0, reference = self._seed
        n = reference.shape[1]
        weights = _weights(mesh, n)
        t0 = t0 / math.sqrt(float(t0 @ (weights * t0)))
        phase = PhaseCondition(mesh, reference)
        result = self._correct(mesh, z_pred, t0, phase, None, None)
        if result is None:
            raise NumericalFailure(f"{self.family.parameter}: the first orbit of the branch did not converge "
                                   "from its prediction; lower initial_amplitude or refine the mesh")
        z, lin, _ = result
        point = self._make_point(mesh, z, lin, t0)
        if self.options.collocation.adapt:
            point = self._remesh(point)
        return point

    def _remesh(self, point: _Point) -> _Point:
        n = point.n
        mesh, U = remesh(point.mesh, point.profile())
        tangent_profile = point.mesh.evaluate(point.tangent[:-2].reshape(point.mesh.n_nodes, n), mesh.nodes)
        U, T, lin, _ = correct_orbit(self.family, point.value, mesh, U, point.z[-2],
                                     self.options.collocation)
        z = np.concatenate([U.ravel(), [T, point.value]])
        direction = np.concatenate([tangent_profile.ravel(), point.tangent[-2:]])
        return self._make_point(mesh, z, lin, direction)

    # -- stepping ---------------------------------------------------------------------------
    def _advance(self, a: _Point, h: float):
        z_pred = a.z + h * a.tangent
        result = self._correct(a.mesh, z_pred, a.tangent, a.phase, a.lin, a.jp, a.neutral)
        if result is None:
            return None
        z, lin, iterations = result
        weights = _weights(a.mesh, a.n)
        distance = math.sqrt(float((z - z_pred) @ (weights * (z - z_pred))))
        if distance > max(h, 1e-12):
            return None
        try:
            return self._make_point(a.mesh, z, lin, a.tangent), iterations
        except (NumericalFailure, RuntimeError, ValueError):
            return None

    def __iter__(self) -> Iterator[Orbit]:
        opts = self.options
        try:
            self.current = self._first()
        except (NumericalFailure, RuntimeError, ValueError) as exc:
            self.status, self.message = "failed", str(exc)
            return
        self.points = 1
        yield from self._landings(None, self.current)
        if self._outside(self.current.value):
            self.status, self.message = "range_end", "the first orbit lies outside the range"
            return
        yield self.current.orbit
        while self.points < opts.max_points:
            a = self.current
            advanced = None
            while advanced is None:
                advanced = self._advance(a, self.step)
                if advanced is None:
                    self.step /= 2
                    if self.step < opts.min_step:
                        self.status = "failed"
                        self.message = (f"continuation step fell below min_step={opts.min_step:g} at "
                                        f"{self.family.parameter} = {a.value:.10g}; lower min_step or "
                                        "refine the mesh")
                        return
            b, iterations = advanced
            if opts.detect:
                self._detect(a, b, self.step)
            if iterations <= opts.easy_iterations:
                self.step = min(self.step * opts.grow, opts.max_step)
            self.points += 1
            yield from self._landings(a, b)
            if self._outside(b.value):
                self.status, self.message = "range_end", f"{self.family.parameter} left the range"
                return
            if opts.adapt_every and self.points % opts.adapt_every == 0:
                try:
                    b = self._remesh(b)
                except (NumericalFailure, RuntimeError, ValueError):
                    pass
            self.current = b
            yield b.orbit
            if self._at_hopf(a, b):
                self.status = "hopf"
                self.message = (f"the amplitude fell to {self._size(b):.3g} (from {self._peak:.3g}) at "
                                f"{self.family.parameter} = {b.value:.10g}: the branch ends at a Hopf point")
                return
        self.status, self.message = "max_points", f"max_points={opts.max_points} reached"

    @staticmethod
    def _size(point: _Point) -> float:
        # the extrema are refined by Newton on the profile: worth computing once per point
        if point.size is None:
            point.size = max(point.orbit.amplitude.values())
        return point.size

    def _at_hopf(self, a: _Point, b: _Point) -> bool:
        """The amplitude shrinks to a few per cent of its peak: the branch has reached a Hopf
        point (continuing would pass through zero amplitude onto the same orbits shifted by
        half a period, with a spurious turning point in between)."""
        self._peak = max(self._peak, self._size(a), self._size(b))
        return self._size(b) < self._size(a) and self._size(b) < HOPF_FRACTION * self._peak

    def _outside(self, value: float) -> bool:
        return self.bounds is not None and not (self.bounds[0] <= value <= self.bounds[1])

    def _landings(self, a: _Point | None, b: _Point):
        """Orbits exactly at the targets (and a crossed range end) strictly after a, up to and
        including b, in the order the branch meets them."""
        if a is None:
            return
        targets = set(self.targets) | (set(self.bounds) if self.bounds is not None else set())
        lo, hi = sorted((a.value, b.value))
        hits = [v for v in targets if lo <= v <= hi and v != a.value]
        for v in sorted(hits, key=lambda v: abs(v - a.value)):
            orbit = self._land(a, b, v)
            if orbit is not None:
                yield orbit

    def _land(self, a: _Point, b: _Point, v: float):
        frac = (v - a.value) / (b.value - a.value)
        z = a.z + frac * (b.z - a.z)
        try:
            U, T, lin, its = correct_orbit(self.family, v, a.mesh, z[:-2].reshape(a.mesh.n_nodes, a.n), z[-2],
                                           self.options.collocation, reference=a.profile())
            orbit = orbit_from_solution(self.family, v, a.mesh, U, T, lin, its,
                                        errors=self.options.multiplier_errors, options=self.options.collocation)
        except NumericalFailure:
            return None
        return replace(orbit, evidence={**orbit.evidence, "landed": True})

    # -- bifurcations ---------------------------------------------------------------------
    def _detect(self, a: _Point, b: _Point, h: float):
        tests = {
            "fold": lambda p: (float(p.tangent[-1]), sp_.fold_multiplier(p.floquet.all_multipliers)),
            "period_doubling": lambda p: sp_.period_doubling_test(p.floquet.all_multipliers),
            "torus": lambda p: sp_.torus_test(p.floquet.all_multipliers),
        }
        peak = max(self._peak, self._size(a), self._size(b))
        near_hopf = min(self._size(a), self._size(b)) < HOPF_FRACTION * peak
        for kind, test in tests.items():
            fa, _ = test(a)
            fb, _ = test(b)
            if not sp_.changes(fa, fb) or (kind == "fold" and near_hopf):
                continue

            def psi(sigma, test=test):
                result = self._advance_fixed(a, sigma)
                if result is None:
                    raise NumericalFailure("refinement step did not converge")
                value, _ = test(result)
                return value, result

            try:
                sigma, value, point, ok = sp_.illinois(psi, 0.0, fa, h, fb, xtol=1e-10 * max(h, 1e-3),
                                                       ftol=1e-11, max_iter=40)
            except NumericalFailure:
                point, ok, value = b, False, fb
            _, multiplier = test(point)
            self.special_points.append(sp_.CycleBifurcation(
                kind=kind, parameter=self.family.parameter, value=point.value,
                bracket=(a.value, b.value), period=float(point.z[-2]), multiplier=multiplier,
                test_value=abs(float(value)), refined=bool(ok), orbit=point.orbit))

    def _advance_fixed(self, a: _Point, sigma: float):
        """The corrected point at arclength σ from a along a's tangent (for refinements)."""
        z_pred = a.z + sigma * a.tangent
        result = self._correct(a.mesh, z_pred, a.tangent, a.phase, a.lin, a.jp, a.neutral)
        if result is None:
            return None
        z, lin, _ = result
        # refinement iterates: the special point's orbit is not serialised, so no error estimates
        return self._make_point(a.mesh, z, lin, a.tangent, errors=False)


# ---------------------------------------------------------------------------------------
@dataclass(eq=False)
class OrbitBranch:
    """A branch of periodic orbits.

    Attributes
    ----------
    parameter : str
    orbits : list of Orbit
        In continuation order (landed orbits in place, marked ``evidence["landed"]``).
    special_points : list of CycleBifurcation
    status, message : str
        "range_end", "max_points", "hopf" (the amplitude returned to zero) or "failed", and why.
    origin : dict
        Where the branch starts (``{"kind": "hopf", "value", "omega", "lyapunov"}`` or
        ``{"kind": "period_doubling", "value"}``).
    normal_form : HopfNormalForm or None
    born_at : dict or None
        For a branch switched to at a point of another branch: ``{"branch": index of that
        branch in the list it belongs to, "kind", "value"}``; None for a branch born at a
        Hopf point.
    """

    parameter: str
    orbits: list
    special_points: list
    status: str
    message: str
    origin: dict = field(default_factory=dict)
    normal_form: object = None
    born_at: dict | None = None

    @property
    def values(self) -> np.ndarray:
        return np.array([o.value for o in self.orbits])

    @property
    def periods(self) -> np.ndarray:
        return np.array([o.period for o in self.orbits])

    def amplitudes(self, state: str | int = 0) -> np.ndarray:
        """max − min of ``state`` along the branch."""
        names = self.orbits[0].state_names if self.orbits else ()
        key = names[state] if isinstance(state, int) else state
        return np.array([o.amplitude[key] for o in self.orbits])

    @property
    def stable(self) -> list:
        return [o.stable for o in self.orbits]

    def to_json(self, orbit_row: Callable[[Orbit], dict] | None = None) -> dict:
        """The branch as JSON-ready data; ``orbit_row`` may add model-specific fields."""
        rows = []
        for orbit in self.orbits:
            row = orbit_json(orbit)
            if orbit_row is not None:
                row.update(orbit_row(orbit))
            rows.append(row)
        return {"parameter": self.parameter, "origin": self.origin, "born_at": self.born_at,
                "status": self.status,
                "message": self.message, "orbits": rows,
                "special_points": [p.as_json() for p in self.special_points]}

    def plot(self, ax=None, state: str | int = 0):
        """Amplitude (max − min of ``state``) against the parameter; stable solid, unstable
        dashed, special points marked.  Returns the matplotlib Axes."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(6, 4))
        x, y = self.values, self.amplitudes(state)
        stable = np.array([s is True for s in self.stable])
        for i in range(len(x) - 1):
            ax.plot(x[i:i + 2], y[i:i + 2], "-" if stable[i] and stable[i + 1] else "--", color="C0")
        for p in self.special_points:
            amp = p.orbit.amplitude[self.orbits[0].state_names[state] if isinstance(state, int) else state] \
                if p.orbit is not None else np.nan
            ax.plot([p.value], [amp], "o", color="C3")
            ax.annotate(p.kind.replace("_", " "), (p.value, amp), fontsize=8)
        ax.set_xlabel(self.parameter)
        label = (self.orbits[0].state_names[state] if isinstance(state, int) else state) if self.orbits else ""
        ax.set_ylabel(f"amplitude of {label} (max − min)")
        return ax


def orbit_json(orbit: Orbit) -> dict:
    """An orbit as the ``orbits --json`` row (periods in SI and model units)."""
    return {orbit.parameter: orbit.value, "period": orbit.period * orbit.time_unit,
            "period_model": orbit.period, "amplitude": orbit.amplitude,
            "multipliers": [{"re": m.real, "im": m.imag, "error": e} for m, e in
                            zip(orbit.multipliers or (), orbit.multiplier_errors or (None,) * len(orbit.multipliers or ()))],
            "stable": orbit.stable, "trivial_multiplier_error": orbit.trivial_error,
            "mesh": {"intervals": orbit.mesh.intervals, "degree": orbit.mesh.degree},
            "residual": orbit.residual, "landed": bool(orbit.evidence.get("landed", False))}


def _with_derivatives(system: DelaySystem) -> DelaySystem:
    """The system with jacobians and multilinear forms (finite differences when absent)."""
    if system.jacobians is not None and (system.second is not None or system.third is not None):
        return system
    from continuation.normal_form import numerical_multilinear
    forms = numerical_multilinear(system.rhs, system.equilibrium, system.delays)
    return replace(system, jacobians=system.jacobians or forms.jacobians, second=forms.second,
                   third=forms.third)


def hopf_normal_form(family: SystemFamily, value: float, omega: float):
    """The normal form at a Hopf point (first Lyapunov coefficient and onset predictions)."""
    from continuation.normal_form import first_lyapunov
    return first_lyapunov(_with_derivatives(family(value)), omega, parameter=family.parameter,
                          value=value, system_at=lambda v: _with_derivatives(family(v)))


def continuation_from_hopf(system_at, parameter: str, value: float, omega: float,
                           options: BranchOptions = BranchOptions(), *, bounds=None,
                           at: Sequence[float] = (), normal_form=None) -> tuple[OrbitContinuation, object]:
    """(iterator, normal form) for the branch born at the Hopf point (value, ξ = omega)."""
    family = system_at if isinstance(system_at, SystemFamily) else SystemFamily(system_at, parameter)
    nf = hopf_normal_form(family, value, omega) if normal_form is None else normal_form
    if nf.dlambda_dmu is None or nf.dlambda_dmu.real == 0 or nf.c1.real == 0 or not nf.sign_certified:
        transversality = None if nf.dlambda_dmu is None else nf.dlambda_dmu.real
        raise NumericalFailure(f"{parameter} = {value}: degenerate Hopf point (transversality {transversality}, "
                               f"first Lyapunov coefficient {nf.lyapunov:.3g} not distinguishable from 0; a linear "
                               "system has no isolated periodic orbits); no branch can be started")
    system = family(value)
    q = nf.q
    size = 2 * float(np.abs(q).max())
    r = options.initial_amplitude / size
    delta = -r * r * nf.c1.real / nf.dlambda_dmu.real
    mu1 = value + delta
    mesh = Mesh.uniform(options.collocation.intervals, options.collocation.degree)
    s = mesh.nodes
    U = system.equilibrium[None, :] + 2 * r * np.real(q[None, :] * np.exp(2j * math.pi * s)[:, None])
    period = nf.predicted_period(mu1)
    z_pred = np.concatenate([U.ravel(), [period, mu1]])
    z_hopf = np.concatenate([np.tile(system.equilibrium, mesh.n_nodes), [nf.period0, value]])
    cont = OrbitContinuation(family, mesh, z_pred, z_pred - z_hopf, U, options, bounds=bounds, at=at)
    return cont, nf


def orbits_from_hopf(system_at, parameter: str, value: float, omega: float,
                     options: BranchOptions = BranchOptions(), *, bounds=None,
                     at: Sequence[float] = (), normal_form=None) -> OrbitBranch:
    """The branch of periodic orbits born at a Hopf point.

    Parameters
    ----------
    system_at : callable or SystemFamily
        μ ↦ DelaySystem (jacobians and multilinear forms are taken from it when present,
        from finite differences otherwise).
    parameter : str
    value, omega : float
        The Hopf point μ0 and its frequency ξ (system time unit), e.g. from
        :func:`continuation.hopf_points`.
    options : BranchOptions
    bounds : (float, float), optional
        Parameter range; the branch stops where it leaves it (landing on the end).
    at : sequence of float
        Parameter values at which orbits are landed exactly.
    normal_form : HopfNormalForm, optional
        Computed already (e.g. from symbolic derivatives); default: :func:`hopf_normal_form`.
    """
    cont, nf = continuation_from_hopf(system_at, parameter, value, omega, options, bounds=bounds, at=at,
                                      normal_form=normal_form)
    orbits = list(cont)
    origin = {"kind": "hopf", "value": float(value), "omega": float(nf.omega), "lyapunov": nf.lyapunov,
              "criticality": nf.criticality}
    return OrbitBranch(parameter, orbits, list(cont.special_points), cont.status, cont.message, origin, nf)


def orbits_from_period_doubling(system_at, point: sp_.CycleBifurcation,
                                options: BranchOptions = BranchOptions(), *, bounds=None,
                                at: Sequence[float] = (), amplitude: float | None = None) -> OrbitBranch:
    """The branch of period-2T orbits emanating from a period-doubling point.

    At the point the Floquet mode v of the multiplier −1 satisfies v(t + T) = −v(t); on the
    doubled period the new branch leaves the old one (represented twice over) along (v, 0, 0).
    ``amplitude``: size of the first step along v (default: ``options.step``)."""
    family = system_at if isinstance(system_at, SystemFamily) else SystemFamily(system_at, point.parameter)
    if point.kind != "period_doubling":
        raise ValueError(f"point: need a period_doubling point; got kind {point.kind!r}")
    orbit = point.orbit
    lin = linearise(family(orbit.value), orbit.mesh, orbit.profile, orbit.period)
    mu, mode = floquet_mode(lin, -1.0)
    mode = np.real(mode)
    mesh2 = orbit.mesh.repeated(2)
    U2 = np.vstack([orbit.profile, orbit.profile])
    v2 = np.vstack([mode[:-1], -mode[:-1]])
    direction = np.concatenate([v2.ravel(), [0.0, 0.0]])
    n = orbit.profile.shape[1]
    weights = _weights(mesh2, n)
    direction /= math.sqrt(float(direction @ (weights * direction)))
    h = options.step if amplitude is None else amplitude
    z_pd = np.concatenate([U2.ravel(), [2 * orbit.period, orbit.value]])
    cont = OrbitContinuation(family, mesh2, z_pd + h * direction, direction, U2, options,
                             bounds=bounds, at=at)
    orbits = list(cont)
    origin = {"kind": "period_doubling", "value": float(orbit.value), "multiplier": {"re": mu.real, "im": mu.imag}}
    return OrbitBranch(point.parameter, orbits, list(cont.special_points), cont.status, cont.message, origin)


def orbits_from_orbit(system_at, orbit: Orbit, options: BranchOptions = BranchOptions(), *,
                      direction: int = 1, bounds=None, at: Sequence[float] = ()) -> OrbitBranch:
    """The branch through a corrected orbit (e.g. from :func:`.collocation.solve_orbit` on a
    time-stepper run), continued with the parameter increasing (``direction=1``) or
    decreasing (``-1``) at first."""
    if direction not in (1, -1):
        raise ValueError(f"direction must be 1 or -1; got {direction!r}")
    family = system_at if isinstance(system_at, SystemFamily) else SystemFamily(system_at, orbit.parameter)
    z = np.concatenate([orbit.profile.ravel(), [orbit.period, orbit.value]])
    tangent = np.zeros_like(z)
    tangent[-1] = direction        # the first correction keeps the parameter fixed
    cont = OrbitContinuation(family, orbit.mesh, z, tangent, orbit.profile,
                             replace(options, collocation=replace(options.collocation, adapt=False)),
                             bounds=bounds, at=at)
    orbits = list(cont)
    origin = {"kind": "orbit", "value": float(orbit.value), "period": float(orbit.period)}
    return OrbitBranch(orbit.parameter, orbits, list(cont.special_points), cont.status, cont.message, origin)
