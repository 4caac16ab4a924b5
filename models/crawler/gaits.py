"""Optimal gaits in the small-deformation regime (thesis 1.4.2-1.4.3, appendix A.2).

Maximise 𝒱 = ∫ ε̇·Vε dt subject to ∫(Aε·ε + Bε̇·ε̇) dt = c, with A = 0 (B s.p.d.) or B = 0
(A s.p.d.).  With M = B^{-1/2} V B^{-1/2} (resp. A^{-1/2} V A^{-1/2}), skew-symmetric with
eigenvalues ±iμ_j, the optimum is ε(t) = Re(α̂ e^{2πit/T} e) with e = B^{-1/2} v, v the unit
eigenvector of +iμ_M (μ_M the largest μ_j), and 𝒱 = λ c with λ = μ_M T/(2π) (A.18) for A = 0,
λ = 2π μ_M/T (A.36) for B = 0.  In the form (1.56), ε_n(t) = ρ_a ρ_n sin(2πt/T + ϑ_n) with
ρ_n = |e_n| and ϑ_n = arg e_n (up to a common shift; here ϑ_1 = 0).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from continuation.errors import NumericalFailure

__all__ = ["OptimalGait", "optimal_gait", "inverse_sqrt", "euler_lagrange_residual",
           "IPDFit", "ipd_fit", "symmetry_errors"]


def inverse_sqrt(B) -> np.ndarray:
    """B^{-1/2} of a symmetric positive-definite matrix (eigendecomposition)."""
    B = np.asarray(B, dtype=float)
    lam, Q = np.linalg.eigh(0.5 * (B + B.T))
    if lam[0] <= 0:
        raise ValueError(f"B must be symmetric positive definite; smallest eigenvalue {lam[0]:g}")
    return (Q / np.sqrt(lam)) @ Q.T


@dataclass(frozen=True)
class OptimalGait:
    """The small-deformation optimum.

    Attributes
    ----------
    mu_max : float, largest μ_j (modulus of the eigenvalues ±iμ_j of M)
    mu : array, all μ_j ≥ 0, descending (one per ± pair; 0 appears for odd N)
    e : complex array (N,), the gait vector B^{-1/2} v with ‖v‖ = 1
    multiplier : float, Lagrange multiplier λ; 𝒱 = λ c at the optimum
    case : "A=0" or "B=0"
    T : float, period
    """

    mu_max: float
    mu: np.ndarray
    e: np.ndarray
    multiplier: float
    case: str
    T: float
    spectral_gap: float

    @property
    def moduli(self) -> np.ndarray:
        """ρ_n = |e_n|."""
        return np.abs(self.e)

    @property
    def phases(self) -> np.ndarray:
        """ϑ_n of (1.56), unwrapped along n, with ϑ_1 = 0 (radians)."""
        ph = np.unwrap(np.angle(self.e))
        return ph - ph[0]

    def amplitude(self, c: float) -> float:
        """ρ_a of (1.56) for cost c: (T/π)√(c/2T) for A = 0, 2√(c/2T) for B = 0."""
        alpha = np.sqrt(c / (2 * self.T))
        return (self.T / np.pi) * alpha if self.case == "A=0" else 2 * alpha

    def strain(self, t, c: float = 1.0) -> np.ndarray:
        """ε(t) (array (len(t), N)) of (1.56) for cost c."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        omega = 2 * np.pi / self.T
        return self.amplitude(c) * self.moduli[None, :] * np.sin(omega * t[:, None]
                                                                  + self.phases[None, :])

    def strain_rate(self, t, c: float = 1.0) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        omega = 2 * np.pi / self.T
        return self.amplitude(c) * omega * self.moduli[None, :] * np.cos(
            omega * t[:, None] + self.phases[None, :])

    def strain_acceleration(self, t, c: float = 1.0) -> np.ndarray:
        omega = 2 * np.pi / self.T
        return -omega**2 * self.strain(t, c)


def optimal_gait(V, B=None, A=None, T: float = 1.0, gap_tol: float = 1e-9) -> OptimalGait:
    """The optimum of appendix A.2: case A = 0 (give ``B``) or B = 0 (give ``A``).

    Parameters
    ----------
    V : array (N, N), skew-symmetric
    B, A : array (N, N), symmetric positive definite; exactly one of them
    T : float, period (> 0)

    Raises
    ------
    ValueError
        Both or neither of A, B given, or V = 0 (no gait moves the crawler).
    NumericalFailure
        The top eigenvalue is not simple (the eigenspace of +iμ_M has dimension > 1), so the
        optimum is not unique (the hypothesis of appendix A.2 fails).
    """
    if (A is None) == (B is None):
        raise ValueError("give exactly one of B (case A = 0) or A (case B = 0)")
    if not T > 0:
        raise ValueError(f"T must be in (0, inf); got {T}")
    V = np.asarray(V, dtype=float)
    if not np.allclose(V, -V.T, atol=1e-14 * max(1.0, np.abs(V).max())):
        raise ValueError("V must be skew-symmetric")
    weight = B if B is not None else A
    R = inverse_sqrt(weight)
    M = R @ V @ R
    M = 0.5 * (M - M.T)
    if not np.any(M):
        raise ValueError("V vanishes (p = 1): every gait gives zero displacement, no optimum")
    # −iM is Hermitian; (−iM)x = μx  ⇔  Mx = iμx.
    mus, X = np.linalg.eigh(-1j * M)
    mu_max = float(mus[-1])
    gap = float(mus[-1] - mus[-2]) if len(mus) > 1 else float(mus[-1])
    if gap <= gap_tol * max(mu_max, 1e-300):
        raise NumericalFailure(f"top eigenvalue of B^(-1/2) V B^(-1/2) is not simple (gap {gap:.2e}); "
                               "the optimal gait is not unique")
    v = X[:, -1]
    e = R @ v
    # fix the free global phase (immaterial) so that e_1 is real positive
    e = e * np.exp(-1j * np.angle(e[0]))
    multiplier = mu_max * T / (2 * np.pi) if B is not None else 2 * np.pi * mu_max / T
    positive = np.sort(np.abs(mus))[::-1][: (len(mus) + 1) // 2]
    return OptimalGait(mu_max=mu_max, mu=positive, e=e, multiplier=multiplier,
                       case="A=0" if B is not None else "B=0", T=float(T), spectral_gap=gap)


def euler_lagrange_residual(gait: OptimalGait, V, B=None, A=None, samples: int = 64,
                            constraint_basis=None) -> float:
    """max_t ‖V ε̇ − λ(B ε̈ − A ε)‖ / max_t ‖V ε̇‖ for the gait's ε(t) (equation (1.52)).

    With ``constraint_basis`` P (columns spanning the admissible strains, e.g. Σε = 0 for the
    periodic crawler (1.79)), the residual is projected, Pᵀ(V ε̇ − λ B ε̈): the component along
    the constraint normal is taken up by its multiplier.
    """
    t = np.linspace(0, gait.T, samples, endpoint=False)
    eps, eps_d, eps_dd = gait.strain(t), gait.strain_rate(t), gait.strain_acceleration(t)
    V = np.asarray(V, dtype=float)
    lhs = eps_d @ V.T
    rhs = np.zeros_like(lhs)
    if B is not None:
        rhs += eps_dd @ np.asarray(B).T
    if A is not None:
        rhs -= eps @ np.asarray(A).T
    rhs *= gait.multiplier
    if constraint_basis is not None:
        P = np.asarray(constraint_basis)
        lhs, rhs = lhs @ P, rhs @ P
    return float(np.abs(lhs - rhs).max() / np.abs(lhs).max())


def symmetry_errors(gait: OptimalGait) -> dict:
    """Departures from (1.71) ρ_{N+1−n} = ρ_n and (1.72) ϑ_{n+1}−ϑ_n = ϑ_{N+1−n}−ϑ_{N−n}."""
    rho, th = gait.moduli, gait.phases
    d = np.diff(th)
    return {"moduli": float(np.abs(rho - rho[::-1]).max() / rho.max()),
            "phase_differences": float(np.abs(d - d[::-1]).max()) if d.size else 0.0}


@dataclass(frozen=True)
class IPDFit:
    """Identical-phase-difference fit (1.73)-(1.74): ρ_n ≈ ρ̄, ϑ_n ≈ n ϑ* + ϑ0."""

    rho_bar: float
    theta_star: float
    theta_0: float
    modulus_relative_error: np.ndarray     # |ρ_n − ρ̄| / ρ_n
    phase_error: np.ndarray                # ϑ_n − (n ϑ* + ϑ0), radians
    component_relative_error: np.ndarray   # |e_n − ρ̄ e^{i(nϑ*+ϑ0)}| / |e_n|

    @property
    def wave_speed_per_period(self) -> float:
        """v of (1.75) in reference lengths per period, with T = 1: −2π/ϑ*."""
        return -2 * np.pi / self.theta_star


def ipd_fit(moduli, phases) -> IPDFit:
    """Least-squares fit of (1.73)-(1.74) to a gait's moduli and unwrapped phases."""
    rho = np.asarray(moduli, dtype=float)
    th = np.asarray(phases, dtype=float)
    n = np.arange(1, rho.size + 1)
    rho_bar = float(rho.mean())
    slope, intercept = np.polyfit(n, th, 1)
    fit = slope * n + intercept
    comp = np.abs(rho * np.exp(1j * th) - rho_bar * np.exp(1j * fit)) / rho
    return IPDFit(rho_bar, float(slope), float(intercept), np.abs(rho - rho_bar) / rho,
                  th - fit, comp)
