"""Nonlinear 3D rod of fixed length, quasi-static, as a DelaySystem (thesis (3.20)-(3.21), B.3).

Time t̂ = t/τr, σ = s/ℓ, κ_j = ℓ u_j*.  The memory kernels of (3.20b)-(3.20c) are auxiliary
fields (thesis (B.58)-(B.59), with h ≈ e2 as in Section 3.3 so that h_j = d_j2):

    dw_g1/dt̂ = (τr/τm)(d22(t̂ − 1) − w_g1),        dw_g2/dt̂ = (τr/τm)(d12(t̂ − 1) − w_g2),
    dw_p1/dt̂ = (τr/τ̄m)(U1(t̂ − τ̄r/τr) − w_p1),    dw_p2/dt̂ = (τr/τ̄m)(U2(t̂ − τ̄r/τr) − w_p2),
    dκ1/dt̂ = (τr/τg)[α (ℓ/r) cos(2π t/τe)       − β (ℓ/r) w_g1 − η w_p1],
    dκ2/dt̂ = (τr/τg)[α (ℓ/r) σ_e sin(2π t/τe)   + β (ℓ/r) w_g2 − η w_p2],

with d_ij = d_i·e_j and U_j = ℓ u_j of the actual (quasi-static) shape of the delayed κ,
solved by :func:`models.rods.quaternion_rod.shape_solver` (quaternions) inside the right-hand side
(Newton warm-started per delay).  σ_e = ±1 (``endogenous_sense``) reverses the sense in which
the endogenous oscillator turns the spontaneous curvature (Fig. 3.8a/b: concordant or
discordant with the flutter rotation).  In the planar case (κ2 = 0) the system is the planar
rod of :mod:`models.rods.simulate_planar` (with θ = π/2 − φ, d22 = sin θ).

State layout: (κ1, κ2, w_g1, w_g2, w_p1, w_p2), each a block of the N Chebyshev nodes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from continuation.dde import DDEResult, solve_dde
from continuation.equation.delay_system import DelaySystem
from continuation.dde.limit_cycle import LimitCycleAnalysis, analyse_time_series
from continuation.validation import check_real
from models.rods import parameters as P
from models.rods.quasistatic3d import NU, QuasiStatic3DRod
from models.rods.journal import ShapeJournal
from models.rods.quaternion_rod import ShapePredictor, shape_solver

MINUTE, HOUR = 60.0, 3600.0
BLOCKS = ("kappa1", "kappa2", "w_g1", "w_g2", "w_p1", "w_p2")


def rod3d_system(ell: float, *, n_nodes: int = 12, tau_g: float = P.TAU_G.default,
                 tau_r: float = P.TAU_R.default, tau_m: float = P.TAU_M.default,
                 tau_rp: float = P.TAU_RP.default, tau_mp: float = P.TAU_MP.default,
                 beta: float = P.BETA.default, eta: float = P.ETA.default, alpha: float = 0.0,
                 tau_e: float = 20 * MINUTE, endogenous_sense: int = 1,
                 r: float = P.RADIUS.default, E: float = P.YOUNG.default,
                 rho: float = P.DENSITY.default, g: float = P.GRAVITY.default,
                 torsion_ratio: float = 1.0 / (1.0 + NU), representation: str = "quaternion",
                 journal: "ShapeJournal | None" = None) -> tuple[DelaySystem, QuasiStatic3DRod]:
    """The 3D rod (3.20) as a DelaySystem (time unit τr) and its shape solver.

    Parameters (SI; defaults: the thesis' Table 3.1 with τg = 20 h, α = 0)
    ----------
    ell : float, metres — rod length ℓ (whole organ active)
    n_nodes : int — Chebyshev nodes in σ = s/ℓ
    tau_g, tau_r, tau_m, tau_rp (τ̄r), tau_mp (τ̄m) : float, seconds
    beta, eta, alpha : float — gravitropic, proprioceptive, endogenous sensitivities
    tau_e : float, seconds — endogenous period
    endogenous_sense : +1 or −1 — sense of rotation of the endogenous oscillator
    r : m;  E : Pa;  rho : kg/m³;  g : m/s²
    torsion_ratio : GJ/(EI) (default 1/(1+ν) = 2/3; ``math.inf`` for no twist)
    representation : "quaternion" (default) or "euler" — unknowns of the shape solver
        (:func:`models.rods.quaternion_rod.shape_solver`)
    journal : ShapeJournal, optional — records every shape the right-hand side solves, by
        the time of the curvature it belongs to (the warm starts of :func:`sample_run`)
    """
    P.ELL.validate(ell)
    for par, value in ((P.TAU_G, tau_g), (P.TAU_R, tau_r), (P.TAU_M, tau_m), (P.BETA, beta),
                       (P.ETA, eta), (P.RADIUS, r), (P.YOUNG, E), (P.DENSITY, rho),
                       (P.GRAVITY, g)):
        par.validate(value)
    tau_rp = check_real("tau_rp", tau_rp, 0.0, low_open=True)
    tau_mp = check_real("tau_mp", tau_mp, 0.0, low_open=True)
    alpha = check_real("alpha", alpha, 0.0)
    tau_e = check_real("tau_e", tau_e, 0.0, low_open=True)
    if endogenous_sense not in (1, -1):
        raise ValueError(f"endogenous_sense must be +1 or -1; got {endogenous_sense}")
    if n_nodes < 4:
        raise ValueError(f"n_nodes must be >= 4; got {n_nodes}")
    groups = P.dimensionless_groups(ell, tau_g, tau_r, tau_m, r, E, rho, g)
    rod = shape_solver(groups["y"], n_nodes, torsion_ratio=torsion_ratio,
                       representation=representation)
    n = n_nodes
    mu = ell / r
    growth = tau_r / tau_g
    rate_g, rate_p = tau_r / tau_m, tau_r / tau_mp
    omega_e = 2 * math.pi * tau_r / tau_e
    proprio = eta > 0
    delay_p = tau_rp / tau_r
    if proprio and abs(delay_p - 1.0) > 1e-14:
        delays = (1.0, delay_p)
        index_p = 1
    else:
        delays = (1.0,)
        index_p = 0
    predictors = [ShapePredictor() for _ in delays]

    def shape(j, t, kappa):
        frames = rod.solve(kappa[:n], kappa[n:2 * n], predictors[j].guess(t))
        predictors[j].add(t, frames)
        if journal is not None:
            journal.record(t - delays[j], frames, rod.inverse_jacobian)
        return frames

    # one delay: the graviceptive and proprioceptive signals of one shape, read in one pass
    sensed = getattr(rod, "sensed", None) if not index_p else None

    def rhs(t, x, x_delayed):
        wg1, wg2, wp1, wp2 = x[2 * n:3 * n], x[3 * n:4 * n], x[4 * n:5 * n], x[5 * n:]
        out = np.empty(6 * n)
        xd = x_delayed[0]
        frames = shape(0, t, xd)
        if sensed is not None:
            d2_up, d1_up, u1, u2 = sensed(frames, xd[:n], xd[n:2 * n])
        else:
            d1, d2, _ = rod.directors(frames)
            d2_up, d1_up = d2[:, 1], d1[:, 1]
        out[2 * n:3 * n] = rate_g * (d2_up - wg1)
        out[3 * n:4 * n] = rate_g * (d1_up - wg2)
        if proprio:
            if sensed is None:
                xp = x_delayed[index_p]
                if index_p:
                    frames = shape(index_p, t, xp)
                u1, u2, _ = rod.curvatures(frames, xp[:n], xp[n:2 * n])
            out[4 * n:5 * n] = rate_p * (u1 - wp1)
            out[5 * n:] = rate_p * (u2 - wp2)
        else:
            out[4 * n:] = 0.0
        drive = alpha * mu
        c = drive * math.cos(omega_e * t)
        s = drive * endogenous_sense * math.sin(omega_e * t)
        out[:n] = growth * (c - beta * mu * wg1 - eta * wp1)
        out[n:2 * n] = growth * (s + beta * mu * wg2 - eta * wp2)
        return out

    names = tuple(f"{b}_{j}" for b in BLOCKS for j in range(n))
    observables = {
        "tip_e1": lambda x: float(rod.tip_position(rod.solve(x[:n], x[n:2 * n]))[0] * ell),
        "tip_e3": lambda x: float(rod.tip_position(rod.solve(x[:n], x[n:2 * n]))[2] * ell),
    }
    system = DelaySystem(name="rod-3d", state_names=names, delays=delays, rhs=rhs,
                         equilibrium=np.zeros(6 * n), time_unit=tau_r, observables=observables)
    return system, rod


def consistent_state(rod: QuasiStatic3DRod, kappa1, kappa2) -> np.ndarray:
    """State (6N,) with the memories at rest for the shape of (κ1, κ2): w_g = (d22, d12),
    w_p = (U1, U2) — a history that has been held long enough for the kernels to settle."""
    n = rod.n_nodes
    k1 = np.broadcast_to(np.asarray(kappa1, float), (n,))
    k2 = np.broadcast_to(np.asarray(kappa2, float), (n,))
    frames = rod.solve(k1, k2)
    d1, d2, _ = rod.directors(frames)
    u1, u2, _ = rod.curvatures(frames, k1, k2)
    return np.concatenate([k1, k2, d2[:, 1], d1[:, 1], u1, u2])


def winding(e1: np.ndarray, e3: np.ndarray) -> float:
    """Net number of turns of the tip projection about its mean (positive: counter-clockwise
    in the (e1, e3) plane, i.e. from e1 towards e3)."""
    z = (np.asarray(e1) - np.mean(e1)) + 1j * (np.asarray(e3) - np.mean(e3))
    return float(np.sum(np.angle(z[1:] / z[:-1])) / (2 * math.pi))


@dataclass(frozen=True, eq=False)
class Rod3DRun:
    """A 3D rod simulation.

    ``t`` (M,) seconds; ``tip`` (M, 3) metres (e1, e2, e3 components of p(ℓ, t), (B.63));
    ``frames`` (M, 4, N) quaternions (or (M, 3, N) Euler angles (φ, ψ, χ), by the rod's
    ``representation``) at the nodes; ``kappa`` (M, 2, N);
    ``analysis`` of the tip's e1 coordinate with the (e1, e3) orbit classified over the last
    cycles; ``max_twist`` = max |U3| / max |(U1, U2)| over the run.
    """

    result: DDEResult
    rod: QuasiStatic3DRod
    t: np.ndarray
    tip: np.ndarray
    frames: np.ndarray
    kappa: np.ndarray
    analysis: LimitCycleAnalysis
    ell: float
    max_twist: float

    def shape(self, index: int) -> np.ndarray:
        """Centre line (N, 3) in metres at sample ``index``."""
        return self.rod.centre_line(self.frames[index]) * self.ell

    def last_period_shapes(self, count: int = 8) -> list[np.ndarray]:
        """Centre lines (N + 1, 3), base point first, at ``count`` instants of the last period
        (of the last tenth of the run when no period was measured), metres."""
        return last_period_shapes(self, self.analysis.period, count)


def last_period_shapes(run, period: float, count: int = 8) -> list[np.ndarray]:
    """``count`` shapes of a run with ``t`` and ``shape(i)`` over its last ``period`` (s)."""
    period = period if np.isfinite(period) else (run.t[-1] - run.t[0]) / 10
    idx = np.searchsorted(run.t, np.linspace(run.t[-1] - period, run.t[-1], count,
                                             endpoint=False))
    return [np.vstack([np.zeros(3), run.shape(int(i))]) for i in idx]


def sample_run(result: DDEResult, rod: QuasiStatic3DRod, ell: float, t_hat: np.ndarray,
               journal: ShapeJournal | None = None):
    """Shapes, tips and twist ratio at the times ``t_hat`` (units of τr).

    With the run's ``journal``, the shapes at the times it covers are solved side by side
    (:meth:`QuasiStatic3DRod.solve_batch`, warm-started from it); the others one after
    the other, each from the extrapolation of the last three (:class:`ShapePredictor`).
    Either way each shape meets the solver's tolerance."""
    n = rod.n_nodes
    states = result.sample(t_hat)
    k1, k2 = states[:, :n], states[:, n:2 * n]
    frames = np.empty((len(t_hat),) + rod.base.shape)
    covered = np.zeros(len(t_hat), bool)
    if journal is not None:
        covered, guesses, inverses, which = journal.warm_starts(t_hat)
        if covered.any():
            frames[covered] = rod.solve_batch(k1[covered], k2[covered], guesses, inverses, which)
    predictor = ShapePredictor()
    for i in np.flatnonzero(~covered):
        if i > 0 and covered[i - 1]:   # after solved ones: extrapolate from them
            for k in range(max(0, i - 3), i):
                if covered[k]:
                    predictor.add(t_hat[k], frames[k])
        frames[i] = rod.solve(k1[i], k2[i], predictor.guess(t_hat[i]))
        predictor.add(t_hat[i], frames[i])
    tip = rod.tip_position(frames) * ell
    u1, u2, u3 = rod.curvatures(frames, k1, k2)
    bend = float(np.max(np.hypot(u1, u2))) if len(t_hat) else 0.0
    twist = float(np.max(np.abs(u3))) if len(t_hat) else 0.0
    kappa = np.stack([k1, k2], axis=1)
    return tip, frames, kappa, (twist / bend if bend > 0 else 0.0)


def rotating_history(rod: QuasiStatic3DRod, amplitude: tuple[float, float],
                     swirl_period: float | None) -> tuple[Callable, np.ndarray]:
    """History for t̂ ≤ 0 and the initial state.

    Without ``swirl_period``: the uniform spontaneous curvature (κ1, κ2) = ``amplitude``,
    held constant (a planar start in the plane that κ defines).  With ``swirl_period`` T
    (signed, units of τr): κ(t̂) = (a1 cos(2π t̂/T), a2 sin(2π t̂/T)) — an elliptic swirl of
    semi-axes (a1, a2); a2 = 0 is a pendular start, 0 < |a2| ≪ a1 a small out-of-plane
    perturbation of it, |a2| = a1 a circular start whose sense is the sign of T.  Memories
    start at rest for κ(0) (:func:`consistent_state`).
    """
    n = rod.n_nodes
    a1, a2 = map(float, amplitude)
    if swirl_period is None:
        x0 = consistent_state(rod, a1, a2)
        return (lambda t: x0), x0
    x0 = consistent_state(rod, a1, 0.0)
    omega = 2 * math.pi / float(swirl_period)

    def history(t):
        out = x0.copy()
        out[:n] = a1 * math.cos(omega * t)
        out[n:2 * n] = a2 * math.sin(omega * t)
        return out
    return history, x0


def simulate_rod3d(ell: float, t_end: float, *, n_nodes: int = 12,
                   perturbation: tuple[float, float] = (0.01, 0.0),
                   swirl_period: float | None = None, rtol: float = 1e-6, atol: float = 1e-9,
                   samples_per_unit: int = 10, cycles: int = 5, previous: "Rod3DRun | None" = None,
                   on_failure: str = "raise", **physical) -> Rod3DRun:
    """Simulate the 3D rod from a uniform spontaneous curvature history.

    Parameters
    ----------
    ell : float, metres
    t_end : float, seconds
    n_nodes : int
    perturbation : (a1, a2) — tip-scale spontaneous curvatures ℓ u* of the history (see
        :func:`rotating_history`); without a swirl, a constant κ = (a1, a2): a planar start
    swirl_period : float seconds, optional — signed period of an elliptic swirl history
        κ = (a1 cos, a2 sin)(2π t/T); the tip then turns from e1 towards −e3 for T > 0
    rtol, atol : stepper tolerances
    samples_per_unit : samples per τr for the analysis and the tip series
    cycles : final cycles used by the limit-cycle analysis and orbit classification
    previous : Rod3DRun, optional — continue from the end of this run (its last stretch of
        solution is the history; it must have the same n_nodes and τr); ``perturbation``
        and ``swirl_period`` are then ignored
    physical : keyword arguments of :func:`rod3d_system`
    """
    journal = ShapeJournal()
    system, rod = rod3d_system(ell, n_nodes=n_nodes, journal=journal, **physical)
    tau_r = system.time_unit
    swirl = None if swirl_period is None else swirl_period / tau_r
    if previous is None:
        history, x0 = rotating_history(rod, perturbation, swirl)
    else:
        if previous.rod.n_nodes != rod.n_nodes:
            raise ValueError(f"previous run has n_nodes = {previous.rod.n_nodes}; got "
                             f"n_nodes = {rod.n_nodes}")
        shift = previous.result.t[-1]
        solution = previous.result.solution
        history = lambda t: solution(t + shift)   # noqa: E731
        x0 = solution(shift)
    result = solve_dde(system, history, (0.0, t_end / tau_r), rtol=rtol, atol=atol,
                       initial_value=x0, on_failure=on_failure)
    t_hat = np.linspace(0.0, result.t[-1], int(samples_per_unit * result.t[-1]) + 1)
    tip, frames, kappa, twist = sample_run(result, rod, ell, t_hat, journal)
    journal.clear()
    t = t_hat * tau_r
    analysis = analyse_time_series(t, tip[:, 0], cycles=cycles, tip=(tip[:, 0], tip[:, 2]))
    return Rod3DRun(result=result, rod=rod, t=t, tip=tip, frames=frames, kappa=kappa,
                    analysis=analysis, ell=ell, max_twist=twist)


def signed_spectrum_peak(t: np.ndarray, tip: np.ndarray, band: tuple[float, float]
                         ) -> tuple[float, float]:
    """Largest peak of the spectrum of z = (x1 − x̄1) + i (x3 − x̄3) with |f| in ``band``
    (1/s): (signed frequency, power).  f < 0 is a clockwise turn in the (e1, e3) plane."""
    z = (tip[:, 0] - tip[:, 0].mean()) + 1j * (tip[:, 2] - tip[:, 2].mean())
    m = len(z)
    dt = float(np.median(np.diff(t)))
    spec = np.abs(np.fft.fft(z * np.hanning(m), 8 * m)) ** 2
    freq = np.fft.fftfreq(8 * m, dt)
    sel = np.flatnonzero((np.abs(freq) >= band[0]) & (np.abs(freq) <= band[1]))
    k = sel[int(np.argmax(spec[sel]))]
    return float(freq[k]), float(spec[k])


def trochoid_signature(t: np.ndarray, tip: np.ndarray, tau_e: float,
                       flutter_band: tuple[float, float]) -> dict:
    """Measure the trochoid of a tip projection (Fig. 3.8).

    z(t) ≈ A e^{2πi f_f t} + B e^{2πi f_e t}: the flutter component f_f (the largest peak with
    |f| in ``flutter_band``) and the endogenous one f_e (|f| near 1/τe).  Criterion:
    *epitrochoid-like* when f_f and f_e have the same sign (concordant rotations),
    *hypotrochoid-like* when opposite (discordant).  Then |z| oscillates at the beat
    frequency |f_f − f_e| = |1/T_f ∓ 1/τe|; the measured dominant period of |z − z̄| is
    returned with the prediction, and the number of lobes per flutter turn
    |f_f − f_e|/|f_f| = T_f/τe ∓ 1.
    """
    f_f, p_f = signed_spectrum_peak(t, tip, flutter_band)
    f_e, p_e = signed_spectrum_peak(t, tip, (0.8 / tau_e, 1.25 / tau_e))
    radius = np.hypot(tip[:, 0] - tip[:, 0].mean(), tip[:, 2] - tip[:, 2].mean())
    from continuation.dde.limit_cycle import windowed_dominant_period
    _, beat = windowed_dominant_period(t, radius, t[-1] - t[0])
    kind = "epitrochoid" if f_f * f_e > 0 else "hypotrochoid"
    return {"kind": kind, "flutter_frequency": f_f, "endogenous_frequency": f_e,
            "flutter_period": 1.0 / abs(f_f), "amplitude_ratio": math.sqrt(p_e / p_f),
            "beat_period": float(beat[0]), "beat_period_predicted": 1.0 / abs(f_f - f_e),
            "lobes_per_turn": abs(f_f - f_e) / abs(f_f)}
