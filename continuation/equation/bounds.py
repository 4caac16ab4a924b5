"""Proven bounds on where the roots of a retarded quasi-polynomial can be.

In delay form a retarded quasi-polynomial with any non-negative real delays is

    D(ω) = P(ω) + Σ_k Q_k(ω) e^{−ω τ_k},   τ_k > 0,  deg Q_k < deg P = M,

P(ω) = Σ_m p_m ω^m with p_M ≠ 0.  On the half-plane Re ω ≥ −ε (ε ≥ 0), |e^{−ωτ}| ≤ e^{ετ}, so

    |D(ω) − p_M ω^M| ≤ Σ_{m<M} (|p_m| + Σ_k |q_km| e^{ετ_k}) |ω|^m =: Σ_m c_m |ω|^m,

and |p_M| r^M > Σ_m c_m r^m for every r ≥ R (R the largest positive root of the difference,
which exceeds it from there on) means D(ω) ≠ 0 there: every root with Re ω ≥ −ε has |ω| < R,
hence |Im ω| < R (Rouché's argument of thesis Theorem B.2.11, as in Lemma B.2.12(iv)).  With
ε = 0 this is the radius of the certificates; with ε > 0 it bounds the height of a search box
that must hold every root right of Re ω = −ε.
"""
from __future__ import annotations

import math
from typing import Iterable

import numpy as np


def principal_radius(lead: float, lower) -> float:
    """R such that ``lead`` r^M > Σ_{m<M} lower[m] r^m for all r ≥ R (M = len(lower)).

    Parameters
    ----------
    lead : float
        |p_M| > 0.
    lower : sequence of float
        c_0 … c_{M−1} ≥ 0.

    The difference has exactly one positive root (one change of sign in its coefficients);
    R is slightly above it and checked: a positive difference at R proves R above the root.
    """
    c = np.asarray(lower, dtype=float)
    M = len(c)
    if not (lead > 0 and math.isfinite(lead)):
        raise ValueError(f"lead: the principal coefficient must be finite and nonzero; got {lead}")
    if M == 0:
        raise ValueError("lower: M = 0, nothing to bound")
    if np.any(c < 0) or not np.all(np.isfinite(c)):
        raise ValueError("lower: the bounds c_m must be finite and >= 0")
    if not c.any():
        return 1e-12

    def excess(r):
        return lead * r ** M - sum(c[m] * r ** m for m in range(M))
    # The coefficients of the difference change sign once (Descartes): it has one positive
    # root r*, is negative below and positive above it.  So excess(R) > 0 proves R > r*:
    # take the root from numpy.roots, step slightly above it and check; bisect otherwise.
    roots = np.roots(np.concatenate([[lead], -c[::-1]]))
    positive = roots[(np.abs(roots.imag) <= 1e-9 * np.abs(roots)) & (roots.real > 0)].real
    if len(positive):
        radius = float(np.max(positive)) * (1 + 1e-9) + 1e-12
        if excess(radius) > 0:
            return radius
    upper = max(1.0, float(np.sum(c)) / lead) * 1.0001 + 1e-12
    low = 0.0
    for _ in range(200):
        mid = 0.5 * (low + upper)
        if excess(mid) > 0:
            upper = mid
        else:
            low = mid
    radius = upper * (1 + 1e-9) + 1e-12
    if not excess(radius) > 0:
        raise ArithmeticError("radius bound failed")  # pragma: no cover
    return radius


def retarded_radius(terms: Iterable[tuple[int, float, float]], margin: float = 0.0) -> float:
    """Proven radius R: no zero of D(ω) = Σ p ω^m e^{−τω} with Re ω ≥ −``margin`` has |ω| ≥ R.

    Parameters
    ----------
    terms : iterable of (m, tau, p)
        The delay form: power m ≥ 0, delay τ ≥ 0 (any real), coefficient p.
    margin : float
        ε ≥ 0: the half-plane Re ω ≥ −ε.

    Raises
    ------
    ValueError
        When D is not retarded (the highest power of ω also appears with a delay, or not
        without one): no such bound exists from the principal term.
    """
    if not (margin >= 0 and math.isfinite(margin)):
        raise ValueError(f"margin must be a finite number >= 0; got {margin}")
    terms = [(int(m), float(tau), float(p)) for m, tau, p in terms if p != 0]
    if not terms:
        raise ValueError("terms: all coefficients are zero")
    if any(tau < 0 or not math.isfinite(tau) for _, tau, _ in terms):
        raise ValueError("terms: delays must be finite and >= 0")
    M = max(m for m, _, _ in terms)
    lead = sum(p for m, tau, p in terms if m == M and tau == 0)
    if any(m == M and tau > 0 for m, tau, _ in terms) or lead == 0:
        raise ValueError(f"not retarded: ω^{M} appears with a delay (or not without one); "
                         "no radius bound from the principal term")
    if M == 0:
        raise ValueError("M = 0: a constant has no roots to bound")
    lower = np.zeros(M)
    for m, tau, p in terms:
        if (m, tau) != (M, 0.0):
            lower[m] += abs(p) * (math.exp(margin * tau) if tau else 1.0)
    return principal_radius(abs(lead), lower)
