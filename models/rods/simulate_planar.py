"""Nonlinear planar graviceptive rod (3.22)-(3.24), quasi-static, as a DelaySystem.

Time t̂ = t/τr (delay 1), ŝ = s/ℓ, κ = ℓ u1*.  The memory kernel of (3.22b) is the auxiliary
field w_g (thesis (B.58)-(B.59), planar):

    dw_g/dt̂ = τ1 (sin θ(ŝ, t̂ − 1) − w_g),      dκ/dt̂ = −β μ (τ2/τ1) w_g,

with τ1 = τr/τm, τ2 = τr²/(τg τm), μ = ℓ/r (3.29).  The state is (κ, w_g) at the Chebyshev
nodes of :mod:`models.rods.quasistatic`; θ(·, t̂ − 1) is the quasi-static shape of the delayed
κ, solved by Newton inside the right-hand side (warm-started from the previous call).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from continuation.dde import DDEResult, solve_dde
from continuation.equation.delay_system import DelaySystem
from continuation.dde.limit_cycle import LimitCycleAnalysis, analyse_time_series
from models.rods import parameters as P
from models.rods.journal import ShapeJournal
from models.rods.quasistatic import QuasiStaticPlanarRod
from models.rods.quaternion_rod import ShapePredictor


def planar_rod_system(ell_over_ell_c: float, *, n_nodes: int = 24,
                      tau_g: float = P.TAU_G.default, tau_r: float = P.TAU_R.default,
                      tau_m: float = P.TAU_M.default, beta: float = P.BETA.default,
                      r: float = P.RADIUS.default, E: float = P.YOUNG.default,
                      rho: float = P.DENSITY.default, g: float = P.GRAVITY.default,
                      journal: ShapeJournal | None = None) -> tuple[DelaySystem, QuasiStaticPlanarRod]:
    """The planar rod as a DelaySystem (time unit τr, seconds) and its shape solver.

    Parameters (SI, defaults from the thesis' Table 3.1 with τg = 20 h)
    ----------
    ell_over_ell_c : float, ℓ/ℓc > 0
    n_nodes : int, Chebyshev nodes in ŝ
    tau_g, tau_r, tau_m : float, seconds
    beta : float
    r : float, metres;  E : float, Pa;  rho : kg/m³;  g : m/s²
    journal : ShapeJournal, optional — records each shape the right-hand side solves, at the
        time of its delayed curvature (the warm starts of the run's output samples)
    """
    P.ELL_OVER_ELL_C.validate(ell_over_ell_c)
    for par, value in ((P.TAU_G, tau_g), (P.TAU_R, tau_r), (P.TAU_M, tau_m), (P.BETA, beta),
                       (P.RADIUS, r), (P.YOUNG, E), (P.DENSITY, rho), (P.GRAVITY, g)):
        par.validate(value)
    ell = ell_over_ell_c * P.critical_length(E, r, rho, g)
    groups = P.dimensionless_groups(ell, tau_g, tau_r, tau_m, r, E, rho, g)
    tau1, tau2, mu = groups["tau1"], groups["tau2"], groups["mu"]
    rod = QuasiStaticPlanarRod(groups["y"], n_nodes)
    n = n_nodes
    gain = beta * mu * tau2 / tau1
    # the last delayed κ (as bytes) and sin θ of its shape: the shape is a function of the
    # delayed κ alone, and the collocation's difference quotients perturb the other 3n
    # arguments one at a time, so most calls meet the κ of the call before (exactly)
    # a new delayed κ is solved from the quadratic extrapolation of the last shapes in time
    # (the stepper's stages and the collocation points come in time order): Newton then
    # starts O(Δt³) from the shape instead of O(Δt), and needs one or two iterations fewer
    cache = {"theta": np.zeros(n), "kappa": None, "sin_theta": None}
    predictor = ShapePredictor()
    sin = np.sin

    def rhs(t, x, x_delayed):
        kappa_d = x_delayed[0, :n]
        key = kappa_d.tobytes()
        if key != cache["kappa"]:
            guess = predictor.guess(t)
            theta_d = rod.solve(kappa_d, cache["theta"] if guess is None else guess)
            predictor.add(t, theta_d)
            cache.update(theta=theta_d, kappa=key, sin_theta=sin(theta_d))
            if journal is not None:
                journal.record(t - 1.0, theta_d)
        return field(x, cache["sin_theta"])

    def field(x, sin_theta):
        """f = (−gain w, τ1 (sin θ(κ_d) − w)) for states x (..., 2N) and their sin θ (..., N)."""
        w = x[..., n:]
        out = np.empty(x.shape)
        out[..., :n] = -gain * w
        out[..., n:] = tau1 * (sin_theta - w)
        return out

    # the Jacobians: f is linear in the undelayed state, and θ(κ_d) solves
    # θ − C0 κ_d − B sin θ = 0, so dθ/dκ_d = (I − B diag cos θ)⁻¹ C0
    undelayed = np.zeros((2 * n, 2 * n))
    undelayed[:n, n:] = -gain * np.eye(n)
    undelayed[n:, n:] = -tau1 * np.eye(n)

    def jacobians_at(theta):
        """(..., 2, 2N, 2N): ∂f/∂x(t) and ∂f/∂x(t − 1) for delayed shapes θ (..., N)."""
        cos = np.cos(theta)
        slope = np.linalg.solve(rod.eye - rod.b * cos[..., None, :],
                                np.broadcast_to(rod.c0, cos.shape[:-1] + (n, n)))
        out = np.zeros(cos.shape[:-1] + (2, 2 * n, 2 * n))
        out[..., 0, :, :] = undelayed
        out[..., 1, n:, :n] = tau1 * cos[..., :, None] * slope
        return out

    def state_jacobians(t, x, x_delayed):
        rhs(t, x, x_delayed)                    # θ of this delayed κ (cached when just solved)
        return jacobians_at(cache["theta"])

    def evaluate_many(t, x, x_delayed, jacobians=True):
        """f and, with ``jacobians``, ∂f/∂x(t), ∂f/∂x(t − 1) at M points at once (x (M, 2N),
        x_delayed (M, 1, 2N)): the M delayed shapes solved side by side."""
        theta = rod.solve_batch(x_delayed[:, 0, :n])
        return field(x, sin(theta)), (jacobians_at(theta) if jacobians else None)

    names = tuple(f"kappa_{j}" for j in range(n)) + tuple(f"w_g_{j}" for j in range(n))
    observables = {
        "tip_angle": lambda x: float(rod.solve(x[:n])[-1]),
        "tip_x": lambda x: rod.tip_position(rod.solve(x[:n]))[0] * ell,
    }
    system = PlanarRodSystem(name="rod-gravi-planar", state_names=names, delays=(1.0,), rhs=rhs,
                             equilibrium=np.zeros(2 * n), time_unit=tau_r, observables=observables,
                             state_jacobians=state_jacobians, evaluate_many=evaluate_many)
    return system, rod


@dataclass(frozen=True)
class PlanarRodSystem(DelaySystem):
    """The planar rod's DelaySystem with its exact Jacobians along any state:
    ``state_jacobians(t, x, x_delayed)`` -> (2, 2N, 2N), ∂f/∂x(t) and ∂f/∂x(t − 1) (the
    collocation of its periodic orbits uses them instead of 8N + 1 right-hand sides a point,
    4N of which solve a shape)."""

    state_jacobians: Callable | None = None
    #: ``evaluate_many(t, x, x_delayed, jacobians)`` -> (f (M, 2N), Jacobians (M, 2, 2N, 2N) or
    #: None) at M points at once (x (M, 2N), x_delayed (M, 1, 2N)): the collocation's points,
    #: whose M delayed shapes are then solved side by side
    evaluate_many: Callable | None = None


@dataclass(frozen=True, eq=False)
class PlanarRodRun:
    """A planar rod simulation: the stepper result, the shape solver and the tip series.

    ``t`` in seconds; ``tip_angle`` in radians; ``tip_x`` in metres; ``analysis`` of the tip
    angle with times in seconds; ``time_unit`` = τr, the stepper's time unit.
    """

    result: DDEResult
    rod: QuasiStaticPlanarRod
    t: np.ndarray
    tip_angle: np.ndarray
    tip_x: np.ndarray
    analysis: LimitCycleAnalysis
    ell: float
    time_unit: float          # τr (s): the stepper's time unit

    def shapes(self, times: np.ndarray) -> list[np.ndarray]:
        """Centre lines (N + 1, 3) in metres (e1, e2, e3 = 0; the base point first) of the
        quasi-static shapes at ``times`` (seconds)."""
        states = self.result.sample(np.asarray(times, float) / self.time_unit)
        n = self.rod.n_nodes
        out = []
        for theta in self.rod.solve_batch(states[:, :n]):
            sx, sz = self.rod.shape(theta)
            out.append(np.column_stack([np.append(0.0, sx), np.append(0.0, sz),
                                        np.zeros(n + 1)]) * self.ell)
        return out

    def last_period_shapes(self, count: int = 9, fraction: float = 0.5) -> list[np.ndarray]:
        """``count`` shapes over the first ``fraction`` of the last period (Fig. 3.3c: half)."""
        period = self.analysis.period if np.isfinite(self.analysis.period) else self.t[-1] / 10
        start = self.t[-1] - period
        return self.shapes(np.linspace(start, start + fraction * period, count))


def simulate_planar_rod(ell_over_ell_c: float, t_end: float, *, n_nodes: int = 24,
                        perturbation: float = 0.01, rtol: float = 1e-6, atol: float = 1e-9,
                        samples_per_unit: int = 20, growth_window: tuple[float, float] | None = None,
                        on_failure: str = "raise", **physical) -> PlanarRodRun:
    """Simulate from a uniformly curved history κ ≡ ``perturbation`` (t̂ ≤ 0).

    The memory starts steady, w_g(0) = sin θ(κ ≡ perturbation): the history is a rest
    state that the gravitropic response then corrects.

    Parameters
    ----------
    ell_over_ell_c : float
    t_end : float, seconds
    n_nodes : int
    perturbation : float, tip-scale curvature ℓ u1* of the initial history
    rtol, atol : float, stepper tolerances
    samples_per_unit : int, samples per τr for the analysis
    growth_window : (t_a, t_b) seconds, for the growth-rate fit
    physical : SI overrides for :func:`planar_rod_system`
    """
    journal = ShapeJournal()
    system, rod = planar_rod_system(ell_over_ell_c, n_nodes=n_nodes, journal=journal, **physical)
    tau_r = system.time_unit
    n = n_nodes
    kappa0 = np.full(n, float(perturbation))
    theta0 = rod.solve(kappa0)
    history = np.concatenate([kappa0, np.sin(theta0)])
    result = solve_dde(system, history, (0.0, t_end / tau_r), rtol=rtol, atol=atol,
                       on_failure=on_failure)
    t_hat = np.linspace(0.0, result.t[-1], int(samples_per_unit * result.t[-1]) + 1)
    # the samples' shapes side by side, from the journal's shapes where it has them
    kappa = result.sample(t_hat)[:, :n]
    covered, guesses, _, _ = journal.warm_starts(t_hat)
    shapes = np.empty_like(kappa)
    shapes[covered] = rod.solve_batch(kappa[covered], guesses)
    shapes[~covered] = rod.solve_batch(kappa[~covered])
    journal.clear()
    theta = shapes[:, -1]
    tip_x = np.sin(shapes) @ rod.weights                     # x/ℓ of the tip, as tip_position
    ell = ell_over_ell_c * P.critical_length(physical.get("E", P.YOUNG.default),
                                             physical.get("r", P.RADIUS.default),
                                             physical.get("rho", P.DENSITY.default),
                                             physical.get("g", P.GRAVITY.default))
    t = t_hat * tau_r
    analysis = analyse_time_series(t, theta, growth_window=growth_window)
    return PlanarRodRun(result=result, rod=rod, t=t, tip_angle=theta, tip_x=tip_x * ell,
                        analysis=analysis, ell=ell, time_unit=tau_r)
