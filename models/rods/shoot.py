"""The growing shoot (thesis (3.16), Section 3.4, Appendix B.3) as a DelaySystem.

Material-point formulation on the reference interval S ∈ [0, ℓ0] (B.3): the Chebyshev nodes
σ_j = S_j/ℓ0 are material points, carried by the growth motion s(S, t) of (B.55)-(B.57)
(:mod:`models.growth.motion`).  At time t the quasi-static balance (3.16c)-(3.16d) is solved
in the current configuration through the stretch λ(S, t) = ∂s/∂S (B.60)-(B.62):

    λ = 1                       for S ≤ ℓ0 − ℓg (never in the growth zone),
    λ = e^{t/τg}                while S is in the growth zone (t < t*(S)),
    λ = ℓg/(ℓ0 − S)             after it left it (differentiate (B.55)-(B.56): ℓ'(t*) t*'(S)),

with t*(S) = τg ln(ℓg/(ℓ0 − S)).  The stiffness follows the lignification law (3.16e),
E = E1 − (E1 − E0) exp(−max{0, t − t*(S)}/τℓ), and the statoliths the avalanche law (3.16f)
in material components, h = Σ h_j d_j,

    τa dh_j/dt = d_j2 − (Σ_k h_k d_k2) h_j        ((h × e2) × h = e2 − (h·e2) h, |h| = 1),

using the *current* shape (one shape solve per right-hand side).  The spontaneous curvatures
grow only in the growth zone, at the rate ε̇* = (1/λ) ∂λ/∂t = G/τg, G = 1 there and 0 outside
((3.16b), (B.60f)-(B.60g)):

    dκ1/dt̂ = (τr/τg) G [α (ℓ0/r) cos(2π t/τe)     − β (ℓ0/r) w_g1 − η w_p1],
    dκ2/dt̂ = (τr/τg) G [α (ℓ0/r) σ_e sin(2π t/τe) + β (ℓ0/r) w_g2 − η w_p2],
    dw_g1/dt̂ = (τr/τm)(h2(t̂ − 1) − w_g1),    dw_g2/dt̂ = (τr/τm)(h1(t̂ − 1) − w_g2),
    dw_p(1,2)/dt̂ = (τr/τ̄m)(U(1,2)(t̂ − τ̄r/τr) − w_p(1,2)),

with κ_j = ℓ0 u_j* and U_j = ℓ0 u_j (per unit current length).  With ``statoliths=False``
h_j = d_j2 of the delayed shape (the quasi-steady limit τa → 0 of Section 3.3).
State layout: (κ1, κ2, w_g1, w_g2, w_p1, w_p2, h1, h2, h3), blocks of N nodes.

Limitations: λ has a kink and G a jump at the moving boundary of the growth zone, so the
Chebyshev interpolant of the shape integrands converges algebraically (not exponentially)
in N there; the history (t < 0) is a shoot at rest with the geometry of t = 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from continuation.dde import DDEResult, solve_dde
from continuation.equation.delay_system import DelaySystem
from continuation.dde.limit_cycle import windowed_dominant_period
from models.growth.lignification import young_modulus_material
from models.growth.motion import exit_time, shoot_length
from models.rods import parameters as P
from models.rods.quasistatic3d import NU, QuasiStatic3DRod
from models.rods.quaternion_rod import ShapePredictor, shape_solver
from continuation.validation import check_real

MINUTE, HOUR, DAY = 60.0, 3600.0, 86400.0
BLOCKS = ("kappa1", "kappa2", "w_g1", "w_g2", "w_p1", "w_p2", "h1", "h2", "h3")


@dataclass(frozen=True)
class ShootGeometry:
    """Growth motion and lignification at the material nodes.

    Parameters
    ----------
    sigma : ndarray (N,) — nodes S/ℓ0 in [0, 1]
    ell_0, ell_g : float, metres;  tau_g, tau_ell : float, seconds;  stiffening : E1/E0
    """

    sigma: np.ndarray
    ell_0: float
    ell_g: float
    tau_g: float
    tau_ell: float
    stiffening: float

    def exit_times(self) -> np.ndarray:
        """t*(S_j) = τg ln(ℓg/(ℓ0 − S_j)) (s); ≤ 0 for S ≤ ℓ0 − ℓg, +inf at the tip."""
        S = self.sigma * self.ell_0
        out = np.full(len(S), math.inf)
        inside = S < self.ell_0 * (1 - 1e-15)
        out[inside] = exit_time(S[inside], self.ell_0, self.ell_g, self.tau_g)
        return out

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """(λ, G, E/E0, ℓ(t)) at the nodes at time t ≥ 0 (seconds)."""
        t_star = self.exit_times()
        S = self.sigma * self.ell_0
        growing = t < t_star
        lam = np.ones(len(S))
        lam[growing] = math.exp(t / self.tau_g)
        exited = (~growing) & (S > self.ell_0 - self.ell_g)
        lam[exited] = self.ell_g / (self.ell_0 - S[exited])
        stiff = np.ones(len(S))
        stiff[~growing] = young_modulus_material(t, t_star[~growing], 1.0, self.stiffening,
                                                 self.tau_ell)
        ell = float(shoot_length(t, self.ell_0, self.ell_g, self.tau_g))
        return lam, growing.astype(float), stiff, ell


def shoot_system(ell_0: float = 0.068, ell_g: float = 0.07, *, n_nodes: int = 12,
                 alpha: float = 0.2, tau_e: float = 24 * MINUTE, tau_g: float = 40 * HOUR,
                 tau_a: float = 2 * MINUTE, tau_ell: float = 6 * DAY, stiffening: float = 200.0,
                 tau_r: float = P.TAU_R.default, tau_m: float = P.TAU_M.default,
                 tau_rp: float = P.TAU_RP.default, tau_mp: float = P.TAU_MP.default,
                 beta: float = P.BETA.default, eta: float = P.ETA.default,
                 endogenous_sense: int = 1, statoliths: bool = True,
                 r: float = P.RADIUS.default, E: float = P.YOUNG.default,
                 rho: float = P.DENSITY.default, g: float = P.GRAVITY.default,
                 torsion_ratio: float = 1.0 / (1.0 + NU), representation: str = "quaternion"):
    """The growing shoot (3.16) as a DelaySystem (time unit τr), its geometry and shape solver.

    Parameters (SI; defaults: Fig. 3.9 — ℓ0 = 6.8 cm, ℓg = 7 cm, α = 0.2, τe = 24 min,
    τg = 40 h — and Table 3.1: τa = 2 min, τℓ = 6 d, E1/E0 = 200, E0 = E = 10 MPa)
    ----------
    ell_0, ell_g : float, metres — initial length and growth-zone length
    n_nodes : int — Chebyshev nodes on S ∈ [0, ℓ0]
    alpha, tau_e, endogenous_sense : endogenous oscillator (3.16g)-(3.16h)
    tau_g, tau_a, tau_ell : float, seconds;  stiffening : E1/E0 ≥ 1
    tau_r, tau_m, tau_rp, tau_mp : float, seconds;  beta, eta : float
    statoliths : bool — (3.16f) as ODE states (True) or the quasi-steady h = e2 (False)
    r, E (= E0), rho, g : SI;  torsion_ratio : GJ/(EI)
    representation : "quaternion" (default) or "euler" shape unknowns; the Euler angles stop
        when the tip tangent turns horizontal (:mod:`models.rods.quaternion_rod`)

    Returns
    -------
    system : DelaySystem
    geometry : ShootGeometry
    rods : (QuasiStatic3DRod, QuasiStatic3DRod) — current-shape and delayed-shape solvers
    """
    for name, value in (("ell_0", ell_0), ("ell_g", ell_g), ("tau_e", tau_e), ("tau_a", tau_a),
                        ("tau_ell", tau_ell), ("tau_rp", tau_rp), ("tau_mp", tau_mp)):
        check_real(name, value, 0.0, low_open=True)
    check_real("alpha", alpha, 0.0)
    if not (stiffening >= 1 and math.isfinite(stiffening)):
        raise ValueError(f"stiffening must be in [1, inf); got {stiffening}")
    for par, value in ((P.TAU_G, tau_g), (P.TAU_R, tau_r), (P.TAU_M, tau_m), (P.BETA, beta),
                       (P.ETA, eta), (P.RADIUS, r), (P.YOUNG, E), (P.DENSITY, rho),
                       (P.GRAVITY, g)):
        par.validate(value)
    if endogenous_sense not in (1, -1):
        raise ValueError(f"endogenous_sense must be +1 or -1; got {endogenous_sense}")
    y = P.load_per_length(rho, g, r) * ell_0 ** 3 / (E * P.second_moment(r))
    rod_now, rod_past = (shape_solver(y, n_nodes, torsion_ratio=torsion_ratio,
                                      representation=representation) for _ in range(2))
    geometry = ShootGeometry(rod_now.nodes.copy(), float(ell_0), float(ell_g), float(tau_g),
                             float(tau_ell), float(stiffening))
    n = n_nodes
    mu0 = ell_0 / r
    growth = tau_r / tau_g
    rate_g, rate_p, rate_a = tau_r / tau_m, tau_r / tau_mp, tau_r / tau_a
    omega_e = 2 * math.pi * tau_r / tau_e
    delay_p = tau_rp / tau_r
    if abs(delay_p - 1.0) > 1e-14:
        raise ValueError(f"shoot: tau_rp must equal tau_r (one delayed shape per step); "
                         f"got tau_rp = {tau_rp}, tau_r = {tau_r}")
    cache = {"geo": {}}
    # Euler angles: the last shape as the guess (an extrapolated one can cross the chart's
    # pole and stop the run before the tangent is horizontal)
    reach = 8.0 if representation == "quaternion" else 0.0
    warm_now, warm_past = ShapePredictor(reach), ShapePredictor(reach)

    def geo(t_hat):
        key = max(t_hat, 0.0)
        store = cache["geo"]
        if key not in store:
            if len(store) > 64:
                store.clear()
            store[key] = geometry.at(key * tau_r)
        return store[key]

    def rhs(t, x, x_delayed):
        out = np.empty(9 * n)
        lam, grow, stiff, _ = geo(t)
        xd = x_delayed[0]
        lam_d, _, stiff_d, _ = geo(t - 1.0)
        past = rod_past.solve(xd[:n], xd[n:2 * n], warm_past.guess(t), stretch=lam_d,
                              stiffness=stiff_d)
        warm_past.add(t, past)
        u1, u2, _ = rod_past.curvatures(past, xd[:n], xd[n:2 * n], stretch=lam_d,
                                        stiffness=stiff_d)
        wg1, wg2, wp1, wp2 = (x[k * n:(k + 1) * n] for k in range(2, 6))
        if statoliths:
            now = rod_now.solve(x[:n], x[n:2 * n], warm_now.guess(t), stretch=lam, stiffness=stiff)
            warm_now.add(t, now)
            d = rod_now.directors(now)
            h = x[6 * n:9 * n].reshape(3, n)
            dj2 = np.stack([d[0][:, 1], d[1][:, 1], d[2][:, 1]])
            along = np.sum(h * dj2, axis=0)
            out[6 * n:] = (rate_a * (dj2 - along[None, :] * h)).ravel()
            h1_d, h2_d = xd[6 * n:7 * n], xd[7 * n:8 * n]
        else:
            d1, d2, _ = rod_past.directors(past)
            h1_d, h2_d = d1[:, 1], d2[:, 1]
            out[6 * n:] = 0.0
        out[2 * n:3 * n] = rate_g * (h2_d - wg1)
        out[3 * n:4 * n] = rate_g * (h1_d - wg2)
        out[4 * n:5 * n] = rate_p * (u1 - wp1)
        out[5 * n:6 * n] = rate_p * (u2 - wp2)
        drive = alpha * mu0
        c = drive * math.cos(omega_e * t)
        s = drive * endogenous_sense * math.sin(omega_e * t)
        out[:n] = growth * grow * (c - beta * mu0 * wg1 - eta * wp1)
        out[n:2 * n] = growth * grow * (s + beta * mu0 * wg2 - eta * wp2)
        return out

    names = tuple(f"{b}_{j}" for b in BLOCKS for j in range(n))
    system = DelaySystem(name="shoot", state_names=names, delays=(1.0,), rhs=rhs,
                         equilibrium=np.zeros(9 * n), time_unit=tau_r)
    return system, geometry, (rod_now, rod_past)


def straight_state(rod: QuasiStatic3DRod) -> np.ndarray:
    """The straight vertical shoot at rest: κ = 0, memories 0 and h = e2, whose material
    components are (h1, h2, h3) = (d1·e2, d2·e2, d3·e2) = (0, 0, 1) (d3 = e2 at rest)."""
    n = rod.n_nodes
    x = np.zeros(9 * n)
    x[8 * n:9 * n] = 1.0
    return x


def endogenous_history(rod: QuasiStatic3DRod, geometry: ShootGeometry, tau_r: float, *,
                       alpha: float = 0.2, tau_e: float = 24 * MINUTE, tau_g: float = 40 * HOUR,
                       r: float = P.RADIUS.default, endogenous_sense: int = 1):
    """History t̂ ≤ 0: a straight shoot whose growth zone carries the zero-mean response of a
    running endogenous oscillator, κ = A (sin ω t, −σ_e cos ω t) with ω = 2π/τe and
    A = α (ℓ0/r) τe/(2π τg) — the periodic solution of (3.16g)-(3.16h) with β = η = 0.
    (Switching the oscillator on at t = 0 from κ = 0 instead leaves a mean bend
    ∫ sin = (1 − cos)/ω that the gravitropic loop then swings out slowly, a start-up artefact.)
    Memories and statoliths at rest for the straight shoot."""
    n = rod.n_nodes
    x_rest = straight_state(rod)
    amp = alpha * (geometry.ell_0 / r) * tau_e / (2 * math.pi * tau_g)
    grow = geometry.at(0.0)[1]
    omega = 2 * math.pi * tau_r / tau_e

    def history(t):
        x = x_rest.copy()
        x[:n] = amp * math.sin(omega * t) * grow
        x[n:2 * n] = -endogenous_sense * amp * math.cos(omega * t) * grow
        return x
    return history


@dataclass(frozen=True, eq=False)
class ShootRun:
    """A growing-shoot simulation.

    ``t`` (M,) s; ``tip`` (M, 3) m; ``length`` (M,) m = ℓ(t) from the motion (B.56);
    ``length_check`` (M,) m = ℓ0 ∫ λ dσ (second route); ``frames`` (M, 4, N) quaternions
    (or (M, 3, N) Euler angles with ``representation="euler"``);
    ``stretch``, ``stiffness`` (M, N); ``window_centres``, ``window_periods`` (s) from
    :func:`windowed_dominant_period` of the tip's e1 coordinate.
    """

    result: DDEResult
    geometry: ShootGeometry
    rod: QuasiStatic3DRod
    t: np.ndarray
    tip: np.ndarray
    length: np.ndarray
    length_check: np.ndarray
    frames: np.ndarray
    stretch: np.ndarray
    stiffness: np.ndarray
    window_centres: np.ndarray
    window_periods: np.ndarray

    def shape(self, index: int) -> np.ndarray:
        """Centre line (N, 3) in metres at sample ``index`` (B.63)."""
        return self.rod.centre_line(self.frames[index], self.stretch[index]) * self.geometry.ell_0

    def shapes_over_run(self, count: int = 12) -> list[np.ndarray]:
        """Centre lines (N + 1, 3), base point first, at ``count`` samples evenly spread from
        the start to the end of the run (Fig. 3.9's superposed shapes), metres."""
        return [np.vstack([np.zeros(3), self.shape(int(i))])
                for i in np.linspace(0, len(self.t) - 1, count).astype(int)]


def simulate_shoot(t_end: float, *, window: float = 4 * HOUR, samples_per_unit: int = 6,
                   rtol: float = 1e-6, atol: float = 1e-9, on_failure: str = "raise",
                   **parameters) -> ShootRun:
    """Simulate the growing shoot from a straight vertical rest state.

    Parameters
    ----------
    t_end : float, seconds
    window : float, seconds — window of :func:`windowed_dominant_period` (step window/2);
        shortened to the run's span when longer
    samples_per_unit : samples per τr
    parameters : keyword arguments of :func:`shoot_system`
    """
    system, geometry, (rod_now, rod_past) = shoot_system(**parameters)
    tau_r = system.time_unit
    history = endogenous_history(rod_now, geometry, tau_r, **{
        k: parameters[k] for k in ("alpha", "tau_e", "tau_g", "r", "endogenous_sense")
        if k in parameters})
    result = solve_dde(system, history, (0.0, t_end / tau_r), rtol=rtol, atol=atol,
                       initial_value=history(0.0), on_failure=on_failure)
    t_hat = np.linspace(0.0, result.t[-1], int(samples_per_unit * result.t[-1]) + 1)
    states = result.sample(t_hat)
    n = rod_now.n_nodes
    m = len(t_hat)
    tip = np.empty((m, 3))
    frames = np.empty((m,) + rod_now.base.shape)
    stretch = np.empty((m, n))
    stiffness = np.empty((m, n))
    length = np.empty(m)
    warm = ShapePredictor(8.0 if parameters.get("representation", "quaternion") == "quaternion"
                          else 0.0)
    for i, (th, x) in enumerate(zip(t_hat, states)):
        lam, _, stiff, ell = geometry.at(th * tau_r)
        guess = rod_now.solve(x[:n], x[n:2 * n], warm.guess(th), stretch=lam, stiffness=stiff)
        warm.add(th, guess)
        frames[i], stretch[i], stiffness[i], length[i] = guess, lam, stiff, ell
        tip[i] = rod_now.tip_position(guess, lam) * geometry.ell_0
    length_check = stretch @ rod_now.weights * geometry.ell_0
    t = t_hat * tau_r
    span = t[-1] - t[0]
    centres, periods = windowed_dominant_period(t, tip[:, 0], min(window, span))
    return ShootRun(result=result, geometry=geometry, rod=rod_now, t=t, tip=tip, length=length,
                    length_check=length_check, frames=frames, stretch=stretch,
                    stiffness=stiffness, window_centres=centres, window_periods=periods)
