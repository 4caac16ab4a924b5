"""The discrete crawler of N segments (thesis section 1.4).

Strains are arrays whose last axis has length N (``eps[..., n-1]`` is ε_n).  Lengths are in
units of the segment reference length ``ell`` (any consistent unit), velocities in length per
time unit of the supplied history.
"""
from __future__ import annotations

import numpy as np

__all__ = ["friction_weights", "velocity_coefficients", "force_coefficient", "tip_velocity",
           "displacement", "dissipation_matrix", "dissipation_rate_quadrature"]


def friction_weights(eps, p: float):
    """(1 + ε_n)^{1-p}: the weight of segment n in (1.32)-(1.35).

    Raises ValueError if some ε_n ≤ −1 (condition (1.6)).  Complex ``eps`` is accepted (used
    for complex-step differentiation).
    """
    eps = np.asarray(eps)
    if not np.iscomplexobj(eps) and np.any(eps <= -1.0):
        raise ValueError(f"eps must satisfy eps_n > -1 for every segment (1.6); got min {eps.min():g}")
    return (1.0 + eps) ** (1.0 - p)


def velocity_coefficients(eps, p: float, ell: float = 1.0):
    """v(ε) of (1.36): ``v_n = -(ℓ/2) [(1+ε_n)^{1-p} + 2 Σ_{m>n} (1+ε_m)^{1-p}] / Σ_j (1+ε_j)^{1-p}``.

    Parameters
    ----------
    eps : array (..., N)
    p : float, friction exponent of (1.7)
    ell : float, segment reference length ℓ = L/N

    Returns
    -------
    array (..., N)
    """
    w = friction_weights(eps, p)
    total = w.sum(axis=-1, keepdims=True)
    # tail_n = Σ_{m>n} w_m
    tail = np.flip(np.cumsum(np.flip(w, axis=-1), axis=-1), axis=-1) - w
    return -0.5 * ell * (w + 2.0 * tail) / total


def force_coefficient(eps, p: float, ell: float = 1.0, mu: float = 1.0):
    """q(ε) of (1.36): ``[μ ℓ Σ_j (1+ε_j)^{1-p}]^{-1}``."""
    w = friction_weights(eps, p)
    return 1.0 / (mu * ell * w.sum(axis=-1))


def tip_velocity(eps, eps_dot, p: float, ell: float = 1.0, external_force=0.0, mu: float = 1.0):
    """ṡ0 of (1.35)-(1.36): ``v(ε)·ε̇ + q(ε) F_e``."""
    eps_dot = np.asarray(eps_dot)
    v = velocity_coefficients(eps, p, ell)
    return np.sum(v * eps_dot, axis=-1) + force_coefficient(eps, p, ell, mu) * external_force


def displacement(eps, eps_dot, t, p: float, ell: float = 1.0, external_force=0.0,
                 mu: float = 1.0, periodic: bool = False) -> float:
    """The displacement functional 𝒟 of (1.37) for a sampled history.

    Parameters
    ----------
    eps, eps_dot : arrays (M, N), the strain history and its time derivative at times ``t``
    t : array (M,), increasing sample times
    periodic : bool
        If True, ``t`` are M equispaced points of one period [0, T) (endpoint excluded) and
        the periodic trapezoidal rule is used (spectrally accurate for smooth gaits); the
        period is ``M (t[1] - t[0])``.  Otherwise the trapezoidal rule on ``t``.
    """
    t = np.asarray(t, dtype=float)
    rate = tip_velocity(eps, eps_dot, p, ell, external_force, mu)
    if periodic:
        return float(np.sum(rate) * (t[1] - t[0]))
    return float(np.trapezoid(rate, t))


def dissipation_matrix(eps, p: float, ell: float = 1.0):
    """D(ε) of (1.63), assembled from its definition (A.55)-(A.60).

    d1 = ∫_0^L (1+ε)^{1-p} ṡ² dS with ṡ = ṡ0 + χ̇ and, on segment n (x = S − (n−1)ℓ ∈ [0, ℓ]),
    ṡ = a_n·ε̇ + x ε̇_n where a_n = v(ε) + ℓ Σ_{i<n} e_i.  Integrating the square exactly in x
    gives ``D = Σ_n w_n [ℓ a_n a_nᵀ + (ℓ²/2)(a_n e_nᵀ + e_n a_nᵀ) + (ℓ³/3) e_n e_nᵀ]``.

    Parameters
    ----------
    eps : array (N,)

    Returns
    -------
    array (N, N), symmetric
    """
    eps = np.asarray(eps, dtype=float)
    n_seg = eps.shape[-1]
    w = friction_weights(eps, p)
    v = velocity_coefficients(eps, p, ell)
    D = np.zeros((n_seg, n_seg))
    for n in range(n_seg):
        a = v.copy()
        a[:n] += ell
        b = np.zeros(n_seg)
        b[n] = 1.0
        D += w[n] * (ell * np.outer(a, a) + 0.5 * ell**2 * (np.outer(a, b) + np.outer(b, a))
                     + ell**3 / 3.0 * np.outer(b, b))
    return D


def dissipation_rate_quadrature(eps, eps_dot, p: float, ell: float = 1.0, nodes: int = 4) -> float:
    """d1 of (1.62) by Gauss–Legendre quadrature in S of (1+ε)^{1-p} ṡ², segment by segment.

    A second route to ``eps_dot · D(eps) eps_dot`` (the integrand is a quadratic in S on each
    segment, so ``nodes >= 2`` is exact up to round-off).
    """
    eps = np.asarray(eps, dtype=float)
    eps_dot = np.asarray(eps_dot, dtype=float)
    x, wq = np.polynomial.legendre.leggauss(nodes)
    x = 0.5 * ell * (x + 1.0)
    wq = 0.5 * ell * wq
    s0_dot = tip_velocity(eps, eps_dot, p, ell)
    w = friction_weights(eps, p)
    total = 0.0
    base = 0.0
    for n in range(eps.shape[-1]):
        s_dot = s0_dot + base + x * eps_dot[n]
        total += w[n] * np.sum(wq * s_dot**2)
        base += ell * eps_dot[n]
    return float(total)

