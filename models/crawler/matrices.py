"""The matrices of the small-deformation crawler: V (1.49), G (1.70), J (1.41), J_p (1.83),
E_V and E_G (1.87) — each from its closed form and, independently, from its definition.

Definitions used (numerical, any N):

- V = skw(∂v/∂ε at ε = 0) (1.48), the Jacobian by complex-step differentiation of v(ε) (1.36),
  exact to round-off;
- G = D(0) + w I (1.65), D assembled from the dissipation d1 (A.55)-(A.60) in
  :func:`models.crawler.discrete.dissipation_matrix`;
- E_V = Jᵀ V J − J_pᵀ V J_p and E_G = Jᵀ G J − J_pᵀ G J_p (1.86).

Seed glitch: (1.83) prints J_p with prefactor 1/L; (A.87) has 1/ℓ, and only 1/ℓ makes (1.86)
hold with E_V, E_G vanishing outside the last row and column (J_p = J − (1/ℓ) e_1 e_Nᵀ).
"""
from __future__ import annotations

import numpy as np

from models.crawler.discrete import dissipation_matrix, velocity_coefficients

__all__ = ["V_closed", "G_closed", "J_matrix", "Jp_matrix", "E_V_closed", "E_G_closed",
           "exchange_matrix", "velocity_jacobian", "V_from_definition", "G_from_definition",
           "E_V_from_definition", "E_G_from_definition", "Vu_star_closed", "Gu_star_closed",
           "is_toeplitz", "is_circulant", "is_skew_centrosymmetric", "is_bisymmetric"]


def V_closed(N: int, p: float, ell: float = 1.0) -> np.ndarray:
    """V of (1.49)/(A.4): ``V_ij = ℓ(p−1)(N+i−j)/(2N²)`` for i<j, 0 on the diagonal, skew."""
    i, j = np.meshgrid(np.arange(1, N + 1), np.arange(1, N + 1), indexing="ij")
    c = ell * (p - 1.0) / (2.0 * N**2)
    return np.where(i < j, c * (N + i - j), np.where(i > j, -c * (N + j - i), 0.0))


def G_closed(N: int, w: float, ell: float = 1.0) -> np.ndarray:
    """G of (1.70)/(A.81)."""
    i, j = np.meshgrid(np.arange(1, N + 1), np.arange(1, N + 1), indexing="ij")
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    off = ell**3 / (4.0 * N) * (2 * lo - 1) * (2 * (N - hi) + 1)
    diag = ell**3 / (12.0 * N) * (4 * N * (3 * i - 2) - 3 * (2 * i - 1) ** 2) + w
    return np.where(i == j, diag, off).astype(float)


def J_matrix(N: int, ell: float = 1.0) -> np.ndarray:
    """J of (1.40)-(1.41): ε = J u with ε_n = (u_n − u_{n−1})/ℓ, u_0 = 0."""
    return (np.eye(N) - np.eye(N, k=-1)) / ell


def Jp_matrix(N: int, ell: float = 1.0) -> np.ndarray:
    """J_p of (A.87) (periodic: u_0 = u_N); prefactor 1/ℓ (see the module note on (1.83))."""
    J = J_matrix(N, ell)
    J[0, -1] -= 1.0 / ell
    return J


def E_V_closed(N: int, p: float, ell: float = 1.0) -> np.ndarray:
    """E_V of (1.87): last column (N−1, −1, …, −1, 0)ᵀ, last row (1−N, 1, …, 1, 0), times
    (p−1)/(2N²ℓ).

    Seed glitch: (1.87) prints the prefactor ℓ(p−1)/(2N²); Jᵀ V J scales as V/ℓ², so the
    consistent prefactor is (p−1)/(2N²ℓ).  The two agree at ℓ = 1 (the thesis' figures).
    """
    E = np.zeros((N, N))
    if N == 1:
        return E
    E[0, -1], E[-1, 0] = N - 1, 1 - N
    E[1:-1, -1], E[-1, 1:-1] = -1.0, 1.0
    return (p - 1.0) / (2.0 * N**2 * ell) * E


def E_G_closed(N: int, w: float, ell: float = 1.0) -> np.ndarray:
    """E_G of (1.87): last column and row (a, 6ℓ, …, 6ℓ, b)/(12N) with a = 2ℓ(3−N) + 12Nw/ℓ²,
    b = ℓ(9−4N) − 12Nw/ℓ² (N ≥ 2).

    Seed glitches: the typeset matrix omits the corner b (it is defined in the legend), and
    (1.87) writes ℓ³ and w where Jᵀ G J (G ~ ℓ³ + w, J ~ 1/ℓ) gives ℓ and w/ℓ²; the two
    agree at ℓ = 1.  For N = 1, J_p = 0 and E_G = G/ℓ².
    """
    a = 2 * ell * (3 - N) + 12 * N * w / ell**2
    b = ell * (9 - 4 * N) - 12 * N * w / ell**2
    E = np.zeros((N, N))
    if N == 1:
        # J = J_p − (−1/ℓ)e1e1ᵀ collapses: J = 1/ℓ, J_p = 0, so E_G = G/ℓ².
        return G_closed(1, w, ell) / ell**2
    E[0, -1] = E[-1, 0] = a
    E[1:-1, -1] = E[-1, 1:-1] = 6 * ell
    E[-1, -1] = b
    return E / (12.0 * N)


def Vu_star_closed(N: int, p: float, ell: float = 1.0) -> np.ndarray:
    """V*_u = J_pᵀ V J_p of (A.88): ±(p−1)/(2L) on the cyclic first off-diagonals, L = Nℓ."""
    L = N * ell
    E = np.roll(np.eye(N), 1, axis=1)          # E[i, i+1] = 1 cyclically
    return (p - 1.0) / (2.0 * L) * (E - E.T)


def Gu_star_closed(N: int, w: float, ell: float = 1.0) -> np.ndarray:
    """G*_u = J_pᵀ G J_p of (A.89), read as: diagonal (2N−3)ℓ/(3N) + 2w/ℓ², cyclic first
    off-diagonals (N−6)ℓ/(6N) − w/ℓ², all other entries −ℓ/N.

    Seed glitch: (A.89) labels the first value "i = j − 1" and the second "i = j + 1", which
    would make a symmetric matrix unsymmetric; the reading above is the one J_pᵀ G J_p gives
    (and its rows sum to zero, as J_p 1 = 0 requires).
    """
    E = np.roll(np.eye(N), 1, axis=1)
    off = E + E.T if N > 2 else np.ones((N, N)) - np.eye(N)
    M = np.full((N, N), -ell / N)
    M[off > 0] = (N - 6) * ell / (6.0 * N) - w / ell**2
    np.fill_diagonal(M, (2 * N - 3) * ell / (3.0 * N) + 2 * w / ell**2)
    return M


def exchange_matrix(N: int) -> np.ndarray:
    """K of (1.94)/(A.48): ones on the anti-diagonal."""
    return np.fliplr(np.eye(N))


# -- from the definitions ----------------------------------------------------------------
def velocity_jacobian(eps, p: float, ell: float = 1.0, step: float = 1e-30) -> np.ndarray:
    """∂v_i/∂ε_j at ``eps`` by complex-step differentiation of (1.36) (no subtractive error)."""
    eps = np.asarray(eps, dtype=float)
    N = eps.size
    pert = eps[None, :] + 1j * step * np.eye(N)          # row j perturbs ε_j
    v = velocity_coefficients(pert, p, ell)              # (N_j, N_i)
    return (v.imag / step).T


def V_from_definition(N: int, p: float, ell: float = 1.0) -> np.ndarray:
    """V = skw(v_ε(0)) = (v_ε(0) − v_ε(0)ᵀ)/2 (1.48)."""
    A = velocity_jacobian(np.zeros(N), p, ell)
    return 0.5 * (A - A.T)


def G_from_definition(N: int, w: float, ell: float = 1.0, p: float = 0.0) -> np.ndarray:
    """G = D(0) + w I (1.65) from the dissipation (A.55)-(A.60); independent of p at ε = 0."""
    return dissipation_matrix(np.zeros(N), p, ell) + w * np.eye(N)


def E_V_from_definition(N: int, p: float, ell: float = 1.0) -> np.ndarray:
    """Jᵀ V J − J_pᵀ V J_p with V from its definition (1.86)."""
    V = V_from_definition(N, p, ell)
    J, Jp = J_matrix(N, ell), Jp_matrix(N, ell)
    return J.T @ V @ J - Jp.T @ V @ Jp


def E_G_from_definition(N: int, w: float, ell: float = 1.0) -> np.ndarray:
    """Jᵀ G J − J_pᵀ G J_p with G from its definition (1.86)."""
    G = G_from_definition(N, w, ell)
    J, Jp = J_matrix(N, ell), Jp_matrix(N, ell)
    return J.T @ G @ J - Jp.T @ G @ Jp


# -- structure ----------------------------------------------------------------------------
def is_toeplitz(M, atol: float = 1e-12) -> bool:
    """Constant along every descending diagonal (A.5)."""
    M = np.asarray(M)
    return bool(np.allclose(M[1:, 1:], M[:-1, :-1], rtol=0, atol=atol))


def is_circulant(M, atol: float = 1e-12) -> bool:
    """Each row is the previous one rotated one place to the right."""
    M = np.asarray(M)
    return bool(all(np.allclose(M[k], np.roll(M[0], k), rtol=0, atol=atol) for k in range(M.shape[0])))


def is_skew_centrosymmetric(M, atol: float = 1e-12) -> bool:
    """Kᵀ M K = −M (A.6)."""
    K = exchange_matrix(np.asarray(M).shape[0])
    return bool(np.allclose(K.T @ M @ K, -np.asarray(M), rtol=0, atol=atol))


def is_bisymmetric(M, atol: float = 1e-12) -> bool:
    """Symmetric about both diagonals (A.82)-(A.84)."""
    M = np.asarray(M)
    return bool(np.allclose(M, M.T, rtol=0, atol=atol)
                and np.allclose(M, np.flipud(np.fliplr(M)).T, rtol=0, atol=atol))
