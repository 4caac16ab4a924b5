"""Tip-growth kinematics (thesis section 2.4): REGR G(S, t) = H(ζ) F(ζ) with ζ = s_v − (ℓ_v − ℓ_g)
the distance above the base of the apical growth zone (2.25).

- :func:`simulate_tip_growth` — the scheme (2.31): γ_{n+1} = γ_n [1 + h G(S, t_n)], s_v by
  integrating γ in S (trapezoidal rule on a material grid), for any F;
- :func:`length_ode` — ℓ_v(t) from (2.29), dℓ_v/dt = ∫_{max(0, ℓ_g − ℓ_v)}^{ℓ_g} F, a second
  route that does not need the material field;
- :func:`linear_length` — the law (2.30), ℓ_v = ℓ_0 + t ∫_0^{ℓ_g} F for ℓ_0 ≥ ℓ_g.

Units are the caller's (the thesis uses cm and h); only consistency matters.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
from scipy import integrate

from continuation.errors import NumericalFailure
from continuation.validation import check_int, check_real

__all__ = ["material_grid", "GrowthProfile", "TipGrowthSolution", "simulate_tip_growth", "length_ode",
           "linear_length", "monotonicity_report"]


@dataclass(frozen=True)
class GrowthProfile:
    """F : [0, ℓ_g] → R₊ of (2.25), with its discontinuities (for quadrature).

    Parameters
    ----------
    F : callable, vectorised, ζ (distance from the base of the growth zone) -> REGR (1/time)
    ell_g : float, length of the growth zone (> 0)
    jumps : points of (0, ℓ_g) where F may jump
    name : str
    """

    F: Callable
    ell_g: float
    jumps: tuple = ()
    name: str = ""

    def integral(self, a: float, b: float) -> float:
        """∫_a^b F(ζ) dζ by adaptive quadrature split at ``jumps``."""
        if b <= a:
            return 0.0
        cuts = [a, *[z for z in self.jumps if a < z < b], b]
        total = 0.0
        for lo, hi in zip(cuts[:-1], cuts[1:]):
            val, _ = integrate.quad(lambda z: float(self.F(np.array([z]))[0]), lo, hi,
                                    epsabs=1e-14, epsrel=1e-13, limit=200)
            total += val
        return total

    def regr(self, zeta):
        """G = H(ζ) F(ζ) for ζ ≤ ℓ_g (2.25b); zero below the growth zone."""
        zeta = np.asarray(zeta, dtype=float)
        return np.where(zeta > 0, self.F(np.clip(zeta, 0.0, self.ell_g)), 0.0)


@dataclass
class TipGrowthSolution:
    """Output of :func:`simulate_tip_growth`.

    Attributes
    ----------
    S : (M,) material grid on [0, ℓ_0]
    t : (n+1,) time grid t_n = n h
    ell_v, P : (n+1,) tip length ℓ_v(t_n) and exiting material point P(t_n) (0 while the whole
        organ is in the growth zone)
    t_star : (M,) first grid time at which each node is out of the growth zone (inf if never;
        0 for nodes that start below it)
    t_out, s_v : requested output times and s_v(S, t_out) of shape (len(t_out), M)
    """

    S: np.ndarray
    t: np.ndarray
    ell_v: np.ndarray
    P: np.ndarray
    t_star: np.ndarray
    t_out: np.ndarray
    s_v: np.ndarray
    h: float
    min_stretch_increment: float = 0.0
    min_P_increment: float = 0.0


def material_grid(ell_0: float, nodes: int, grading: str = "tip") -> np.ndarray:
    """Material grid on [0, ℓ_0]: ``"uniform"``, or ``"tip"`` (half uniform, half geometric
    towards S = ℓ_0 down to 1e-13 ℓ_0: the apex is stretched like e^{max F · t})."""
    if grading == "uniform":
        return np.linspace(0.0, ell_0, nodes)
    if grading != "tip":
        raise ValueError(f"grading must be 'uniform' or 'tip'; got {grading!r}")
    half = max(2, nodes // 2)
    geo = ell_0 - np.geomspace(1e-13 * ell_0, ell_0, nodes - half)
    return np.unique(np.concatenate([np.linspace(0.0, ell_0, half), geo, [ell_0]]))


def simulate_tip_growth(profile: GrowthProfile, ell_0: float, t_end: float, h: float,
                        nodes: int = 2001, t_out: Sequence[float] | None = None,
                        grading: str = "tip", resolution: float = 0.1) -> TipGrowthSolution:
    """The scheme (2.31) on a material grid of ``nodes`` points (see :func:`material_grid`).

    Raises NumericalFailure when some grid interval inside the growth zone is stretched to more
    than ``resolution`` × ℓ_g (the quadrature in S would be unreliable): increase ``nodes``
    or reduce ``t_end``.

    Parameters
    ----------
    profile : GrowthProfile
    ell_0 : float, initial length (> 0)
    t_end : float, final time (> 0);  h : float, time step (0 < h ≤ t_end)
    nodes : int, material grid points (≥ 3)
    t_out : output times for the field s_v (snapped to the nearest step); default 21 times
    """
    ell_0 = check_real("ell_0", ell_0, 0.0, low_open=True)
    t_end = check_real("t_end", t_end, 0.0, low_open=True)
    h = check_real("h", h, 0.0, t_end, low_open=True)
    nodes = check_int("nodes", nodes, 3)
    steps = int(round(t_end / h))
    t = h * np.arange(steps + 1)
    S = material_grid(ell_0, nodes, grading)
    nodes = S.size
    out_times = np.linspace(0, t_end, 21) if t_out is None else np.asarray(t_out, dtype=float)
    out_idx = np.clip(np.rint(out_times / h).astype(int), 0, steps)
    gamma = np.ones(nodes)
    ell_v = np.empty(steps + 1)
    P = np.empty(steps + 1)
    t_star = np.full(nodes, np.inf)
    fields = {}
    min_dgamma = np.inf
    wanted = set(out_idx.tolist())
    half_dS = 0.5 * np.diff(S)
    for n in range(steps + 1):
        # the trapezoidal s_v = ∫_0^S γ dS' (2.31), on the fixed grid
        s_v = np.zeros(nodes)
        np.cumsum((gamma[1:] + gamma[:-1]) * half_dS, out=s_v[1:])
        ell_v[n] = s_v[-1]
        base = ell_v[n] - profile.ell_g
        P[n] = 0.0 if base <= 0 else float(np.interp(base, s_v, S))
        G = profile.regr(s_v - base)
        widest = float(np.max(np.diff(s_v)[(G[1:] > 0) | (G[:-1] > 0)], initial=0.0))
        if widest > resolution * profile.ell_g:
            raise NumericalFailure(f"tip-growth grid under-resolved at t = {t[n]:g}: an interval "
                                   f"of the growth zone spans {widest:.3g} > {resolution:g} ell_g; "
                                   "increase nodes or reduce t_end")
        newly_out = (G == 0) & ~np.isfinite(t_star)
        t_star[newly_out] = t[n]
        if n in wanted:
            fields[n] = s_v.copy()
        if n < steps:
            new = gamma * (1.0 + h * G)
            min_dgamma = min(min_dgamma, float((new - gamma).min()))
            gamma = new
    if not np.all(np.isfinite(ell_v)):
        raise NumericalFailure("tip-growth scheme overflowed; reduce h or t_end")
    return TipGrowthSolution(S=S, t=t, ell_v=ell_v, P=P, t_star=t_star, t_out=t[out_idx],
                             s_v=np.array([fields[i] for i in out_idx]), h=h,
                             min_stretch_increment=min_dgamma,
                             min_P_increment=float(np.diff(P).min()) if steps else 0.0)


def length_ode(profile: GrowthProfile, ell_0: float, t, rtol: float = 1e-11) -> np.ndarray:
    """ℓ_v(t) from (2.29): dℓ_v/dt = ∫_{max(0, ℓ_g − ℓ_v)}^{ℓ_g} F(ζ) dζ, ℓ_v(0) = ℓ_0."""
    t = np.asarray(t, dtype=float)
    total = profile.integral(0.0, profile.ell_g)

    def rhs(_, y):
        lo = max(0.0, profile.ell_g - y[0])
        return [total if lo == 0.0 else profile.integral(lo, profile.ell_g)]

    sol = integrate.solve_ivp(rhs, (0.0, float(t.max())), [ell_0], t_eval=t, rtol=rtol,
                              atol=rtol * ell_0, method="DOP853")
    if not sol.success:
        raise NumericalFailure(f"length ODE (2.29) failed: {sol.message}; loosen rtol")
    return sol.y[0]


def linear_length(profile: GrowthProfile, ell_0: float, t) -> np.ndarray:
    """(2.30): ℓ_v = ℓ_0 + t ∫_0^{ℓ_g} F, valid for ℓ_0 ≥ ℓ_g (ValueError otherwise)."""
    if ell_0 < profile.ell_g:
        raise ValueError(f"ell_0 must be in [ell_g, inf) = [{profile.ell_g:g}, inf) for the "
                         f"linear law (2.30); got {ell_0:g}")
    return ell_0 + np.asarray(t, dtype=float) * profile.integral(0.0, profile.ell_g)


def monotonicity_report(sol: TipGrowthSolution) -> dict:
    """Theorem 2.4.1 on a computed solution: s_v(·, t) increasing, γ(S, ·) non-decreasing,
    P(t) non-decreasing (strictly increasing once positive)."""
    ds = np.diff(sol.s_v, axis=1)
    positive = sol.P > 0
    dP = np.diff(sol.P[positive])
    return {"s_v_increasing_in_S": bool(np.all(ds > 0)),
            "gamma_nondecreasing_in_t": bool(sol.min_stretch_increment >= 0),
            "P_nondecreasing": bool(sol.min_P_increment >= -1e-12 * sol.S[-1]),
            "P_strictly_increasing_when_positive": bool(dP.size == 0 or np.all(dP > 0))}
