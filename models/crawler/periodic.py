"""The periodic ("infinite") crawler (thesis 1.4.3 "The edge-effect", appendix A.4).

Strains of one module satisfy Σ ε_n = 0 (1.78).  With ε = J_p u, the problem has the circulant
operators V*_u = J_pᵀ V J_p and G*_u = J_pᵀ G J_p, diagonal in the Fourier basis; their
eigenvalues v_j, g_j are (A.103)-(A.104).  The optimum is an exact peristaltic wave (1.80)-(1.81)
with wavenumber k maximising (p−1) sin(2πk/N) / [ℓ/3 + w/ℓ² + (ℓ/6 − w/ℓ²) cos(2πk/N)] (A.111),
close to the real number (1.88).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from continuation.errors import NumericalFailure
from models.crawler.gaits import OptimalGait, optimal_gait
from models.crawler.matrices import G_closed, Jp_matrix, V_closed

__all__ = ["fourier_eigenvalues", "fourier_eigenvalues_closed", "wavenumber_law",
           "optimal_wavenumber", "PeriodicGait", "periodic_optimal_gait", "zero_sum_basis"]


def fourier_eigenvalues(N: int, p: float, w: float, ell: float = 1.0):
    """(v_j, g_j), j = 1..N, of V*_u and G*_u computed from the matrices (FFT of their first
    rows, (A.95)-(A.96)): ``v_j = Σ_k {V*_u}_{1k} e^{2πi(k−1)(j−1)/N}``."""
    Jp = Jp_matrix(N, ell)
    Vu = Jp.T @ V_closed(N, p, ell) @ Jp
    Gu = Jp.T @ G_closed(N, w, ell) @ Jp
    k = np.arange(N)
    phase = np.exp(2j * np.pi * np.outer(k, k) / N)     # [j-1, k-1]
    return phase @ Vu[0], (phase @ Gu[0]).real


def fourier_eigenvalues_closed(N: int, p: float, w: float, ell: float = 1.0):
    """(A.103)-(A.104): v_j = i (p−1)/L sin(2π(j−1)/N);
    g_j = 2[ℓ/3 + w/ℓ² + (ℓ/6 − w/ℓ²) cos(2π(j−1)/N)] for j ≠ 1, g_1 = 0."""
    L = N * ell
    theta = 2 * np.pi * np.arange(N) / N
    v = 1j * (p - 1.0) / L * np.sin(theta)
    g = 2 * (ell / 3 + w / ell**2 + (ell / 6 - w / ell**2) * np.cos(theta))
    g[0] = 0.0
    return v, g


def wavenumber_law(N: int, w: float, ell: float = 1.0) -> float:
    """The real number (1.88): (N/2π) arccos(½ (6w − ℓ³)/(3w + ℓ³)).

    From d/dθ [sin θ/(a + b cos θ)] = 0 ⇔ cos θ = −b/a with a = ℓ/3 + w/ℓ², b = ℓ/6 − w/ℓ².
    Limits: w → ∞ gives 0⁺ (so the integer optimum is k = 1); w = 0 gives N/3.
    """
    return N / (2 * np.pi) * np.arccos(0.5 * (6 * w - ell**3) / (3 * w + ell**3))


def optimal_wavenumber(N: int, p: float, w: float, ell: float = 1.0):
    """(k, direction, ratios): k ∈ 1..⌊N/2⌋ maximising |v_{k+1}/g_{k+1}| (A.111).

    ``direction`` is +1 when the optimum moves the crawler towards +s with the Fourier mode
    k itself (p > 1) and −1 when it uses mode N − k (p < 1); ``ratios[k-1] = v_{k+1}/(i g_{k+1})``.
    """
    v, g = fourier_eigenvalues_closed(N, p, w, ell)
    ratios = (v[1:] / (1j * g[1:])).real
    ks = np.arange(1, N)
    best = int(ks[np.argmax(ratios)])
    k = min(best, N - best)
    return k, (1 if best <= N / 2 else -1), ratios


def zero_sum_basis(N: int) -> np.ndarray:
    """An orthonormal basis (N × (N−1)) of {ε : Σ ε_n = 0} (1.78)."""
    Q, _ = np.linalg.qr(np.column_stack([np.ones(N), np.eye(N)[:, : N - 1]]))
    return Q[:, 1:]


@dataclass(frozen=True)
class PeriodicGait:
    """Optimal gait of the periodic crawler.

    ``gait`` is the optimum of the restricted problem (ε = P y, P the zero-sum basis), found as
    an eigenproblem; ``wavenumber``/``direction`` come from the Fourier eigenvalues (A.111);
    ``mu_max`` = max_j |v_j|/g_j, which equals the restricted problem's largest μ.
    """

    gait: OptimalGait
    wavenumber: int
    direction: int
    mu_max: float
    mu_max_fourier: float
    wavenumber_real: float


def periodic_optimal_gait(N: int, p: float, w: float, ell: float = 1.0, T: float = 1.0) -> PeriodicGait:
    """Optimal gait (1.79)-(1.81) of the periodic crawler; N ≥ 3, p ≠ 1."""
    if N < 3:
        raise ValueError(f"N must be an integer in [3, inf) for the periodic crawler; got {N}")
    P = zero_sum_basis(N)
    Vr = P.T @ V_closed(N, p, ell) @ P
    Gr = P.T @ G_closed(N, w, ell) @ P
    reduced = optimal_gait(Vr, B=Gr, T=T)
    e = P @ reduced.e
    e = e * np.exp(-1j * np.angle(e[0]))
    gait = OptimalGait(mu_max=reduced.mu_max, mu=reduced.mu, e=e, multiplier=reduced.multiplier,
                       case=reduced.case, T=reduced.T, spectral_gap=reduced.spectral_gap)
    k, direction, ratios = optimal_wavenumber(N, p, w, ell)
    v, g = fourier_eigenvalues_closed(N, p, w, ell)
    mu_f = float(np.max(np.abs(v[1:]) / g[1:]))
    if abs(mu_f - gait.mu_max) > 1e-9 * mu_f:
        raise NumericalFailure(f"periodic crawler: restricted eigenproblem gives mu = {gait.mu_max:.12g}, "
                               f"Fourier eigenvalues (A.103)-(A.104) give {mu_f:.12g}")
    return PeriodicGait(gait, k, direction, gait.mu_max, mu_f, float(wavenumber_law(N, w, ell)))
