"""Separated-variables route for rod-pg with τ̄m = τm, τ̄r = τr (thesis Appendix B.2.7).

Modes θ̂ = S(ŝ) T(t̂) of (B.47) need a constant c with (B.48); S solves the boundary problem

    (η − c) S'' + β μ S' − c y (1 − ŝ) S = 0,  S(0) = 0,  (η − c) S'(1) + β μ S(1) = 0  (B.49)

— of the form (*) of :mod:`models.rods.evaluate` with (a, b, c) = (η − c, βμ, −c y), whose
determinant is (B.53) up to a non-vanishing factor — and T solves
T'' + τ1 T' + c τ2 T(t̂ − 1) = 0 (B.50), whose characteristic equation (B.51) has roots ±iξ*
when ξ* tan ξ* = τ1 and c τ2 = ξ*²/cos ξ*.  (Proposition B.2.17 as transcribed reads
"ξ = c τ2 cos ξ"; substituting ω = iξ in (B.51) gives ξ² = c τ2 cos ξ, which with
ζ = c τ2 sin ξ/ξ = τ1 is what (B.54) uses.)  Hence the critical growth time (B.54):

    τg*(ℓ) = τr c(ℓ) sin ξ*/ξ*.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from continuation.errors import NumericalFailure
from models.rods import parameters as P
from models.rods.evaluate import airy_determinant
from models.rods.greenhill import alpha0


def separated_determinant(c: float, y: float, mu: float, beta: float, eta: float) -> float:
    """Normalised determinant of (B.49) at real c (real up to rounding)."""
    F = airy_determinant(eta - c, beta * mu, -c * y, derivatives=False)[0]
    return F.real


def separation_constant(ell_over_ell_c: float, beta: float = 0.8, eta: float = 20.0,
                        r: float = 0.5e-3, E: float = 10e6, rho: float = 1000.0,
                        g: float = 9.81, c_max: float = 1e6) -> float:
    """The largest eigenvalue c > η of (B.49) (the most destabilising mode), via (B.53).

    The interval (η, c_max] is scanned on a logarithmic grid for sign changes of the
    determinant; each is refined by Brent's method.  Raises NumericalFailure if none.
    """
    if not ell_over_ell_c > 0:
        raise ValueError(f"ell_over_ell_c must be in (0, inf); got {ell_over_ell_c}")
    y = alpha0() * ell_over_ell_c ** 3
    mu = ell_over_ell_c * P.critical_length(E, r, rho, g) / r
    grid = eta + np.geomspace(1e-6 * max(eta, 1.0), c_max, 2000)
    values = []
    for c in grid:
        try:
            values.append(separated_determinant(c, y, mu, beta, eta))
        except NumericalFailure:   # |F| ~ e^{βμ/(2(c−η))} beyond double range near c = η
            values.append(math.nan)
    roots = [brentq(separated_determinant, lo, hi, args=(y, mu, beta, eta), xtol=1e-13,
                    rtol=1e-14)
             for lo, hi, vlo, vhi in zip(grid[:-1], grid[1:], values[:-1], values[1:])
             if vlo * vhi < 0]
    if not roots:
        raise NumericalFailure(f"(B.53): no eigenvalue c in ({eta}, {c_max}] at "
                               f"ell_over_ell_c={ell_over_ell_c}; raise c_max")
    return float(max(roots))


def hopf_frequency(tau1: float) -> float:
    """ξ* ∈ (0, π/2) with ξ tan ξ = τ1 (Lemma B.2.12 applied to (B.51))."""
    if not tau1 > 0:
        raise ValueError(f"tau1 must be in (0, inf); got {tau1}")
    return brentq(lambda xi: xi * math.tan(xi) - tau1, 1e-12, math.pi / 2 - 1e-12,
                  xtol=1e-15)


def tau_g_critical_separated(ell_over_ell_c: float, tau_r: float = 720.0,
                             tau_m: float = 720.0, beta: float = 0.8, eta: float = 20.0,
                             r: float = 0.5e-3, E: float = 10e6, rho: float = 1000.0,
                             g: float = 9.81) -> float:
    """Critical growth time τg*(ℓ) = τr c(ℓ) sin ξ*/ξ* in seconds (thesis (B.54)).

    Valid for rod-pg with τ̄m = τm and τ̄r = τr; the straight shoot is unstable for
    τg < τg*(ℓ) (Proposition B.2.17).
    """
    c = separation_constant(ell_over_ell_c, beta, eta, r, E, rho, g)
    xi = hopf_frequency(tau_r / tau_m)
    return tau_r * c * math.sin(xi) / xi


def critical_length_separated(tau_g: float, bracket: tuple[float, float] = (0.5, 0.99),
                              **params) -> float:
    """ℓ*/ℓc at which τg*(ℓ) = τg (Brent's method on (B.54))."""
    return brentq(lambda x: tau_g_critical_separated(x, **params) - tau_g, *bracket,
                  xtol=1e-13)
