"""Fang et al.'s phase optimisation (thesis 1.5.1, (1.89)-(1.98)) against the eigen-optimum.

Gaits ε_n(t) = a sin(2πt/T + η_n) (1.89) all have ∫ ε̇·ε̇ dt = c* = 2N(aπ)²/T (1.96).  For them
the small-deformation functional (1.92) is, in closed form,

    𝒱(η) = ∫_0^T ε̇·Vε dt = 2π a² Σ_{j<k} V_jk sin(η_k − η_j),

(derived in :func:`models.crawler.symbolic.derivation_checks`).  The eigen-optimum of (1.97)
(A = 0, B = I) reaches 𝒱* = λ c* = μ_V N π a², μ_V the largest eigenvalue modulus of V, and
(1.98) is its gait.  Both are compared on the full nonlinear average velocity u_s (1.90),
computed by the periodic trapezoidal rule in t.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from continuation.errors import NumericalFailure
from models.crawler.discrete import velocity_coefficients
from models.crawler.gaits import ipd_fit, optimal_gait
from models.crawler.matrices import V_closed

__all__ = ["phase_functional", "phase_functional_gradient", "optimise_phases", "average_velocity",
           "FangComparison", "compare_with_eigen_optimum"]


def phase_functional(eta, V, a: float) -> float:
    """𝒱(η) = 2π a² Σ_{j<k} V_jk sin(η_k − η_j) = π a² Im(z* V z), z = e^{iη}."""
    z = np.exp(1j * np.asarray(eta, dtype=float))
    return float(np.pi * a**2 * np.imag(np.conj(z) @ (V @ z)))


def phase_functional_gradient(eta, V, a: float) -> np.ndarray:
    """∂𝒱/∂η_m = −2π a² Re(z̄_m (V z)_m)."""
    z = np.exp(1j * np.asarray(eta, dtype=float))
    return -2 * np.pi * a**2 * np.real(np.conj(z) * (V @ z))


def optimise_phases(V, a: float, starts: int = 4, seed: int = 0, eta0=None):
    """Maximise (1.92) over η ∈ [0, 2π)^N with L-BFGS from IPD and random starts.

    Returns (eta, value).  The IPD starts use the phase slope of V's own eigen-optimum fit.
    """
    V = np.asarray(V, dtype=float)
    N = V.shape[0]
    scale = 1.0 / (np.pi * a**2 * max(np.abs(V).max(), 1e-300))
    fun = lambda x: -phase_functional(x, V, a) * scale
    jac = lambda x: -phase_functional_gradient(x, V, a) * scale
    rng = np.random.default_rng(seed)
    guesses = []
    if eta0 is not None:
        guesses.append(np.asarray(eta0, dtype=float))
    ref = optimal_gait(V, B=np.eye(N))
    fit = ipd_fit(ref.moduli, ref.phases)
    n = np.arange(1, N + 1)
    guesses.append(fit.theta_star * n)
    guesses += [rng.uniform(0, 2 * np.pi, N) for _ in range(max(0, starts - len(guesses)))]
    best = None
    for x0 in guesses:
        res = optimize.minimize(fun, x0, jac=jac, method="L-BFGS-B",
                                options={"maxiter": 20000, "gtol": 1e-12, "ftol": 1e-15})
        if best is None or res.fun < best.fun:
            best = res
    if not np.isfinite(best.fun):
        raise NumericalFailure("phase optimisation (1.92) failed; increase starts")
    eta = np.mod(best.x - best.x[0], 2 * np.pi)
    return eta, phase_functional(eta, V, a)


def average_velocity(eps_fn, eps_dot_fn, T: float, p: float, ell: float = 1.0,
                     samples: int = 256) -> float:
    """u_s = (1/T) ∫_0^T v(ε)·ε̇ dt (1.90), periodic trapezoidal rule with ``samples`` points."""
    t = np.arange(samples) * (T / samples)
    eps, eps_d = eps_fn(t), eps_dot_fn(t)
    return float(np.mean(np.sum(velocity_coefficients(eps, p, ell) * eps_d, axis=-1)))


@dataclass(frozen=True)
class FangComparison:
    """u_s of the Fang optimum (1.92) and of the eigen-optimum (1.97)-(1.98) for one N, p."""

    N: int
    p: float
    fang_small: float       # 𝒱(η̃)/T
    eigen_small: float      # μ_V N π a²/T
    fang_nonlinear: float   # u_s (1.90) of η̃
    eigen_nonlinear: float  # u_s (1.90) of (1.98)
    eta: np.ndarray

    @property
    def ratio_small(self) -> float:
        return self.eigen_small / self.fang_small

    @property
    def ratio_nonlinear(self) -> float:
        return self.eigen_nonlinear / self.fang_nonlinear


def compare_with_eigen_optimum(N: int, p: float, T: float = 2 * np.pi, a: float = 2.0**-10,
                               ell: float = 1.0, samples: int = 256, starts: int = 3) -> FangComparison:
    """Fig. 1.10 for one (N, p): the default parameters are the figure's."""
    V = V_closed(N, p, ell)
    eta, val = optimise_phases(V, a, starts=starts)
    omega = 2 * np.pi / T
    fang_eps = lambda t: a * np.sin(omega * t[:, None] + eta[None, :])
    fang_dot = lambda t: a * omega * np.cos(omega * t[:, None] + eta[None, :])
    gait = optimal_gait(V, B=np.eye(N), T=T)
    amp = a * np.sqrt(N) * gait.moduli                 # (1.98) with ‖v‖ = 1
    ph = gait.phases
    eig_eps = lambda t: amp[None, :] * np.sin(omega * t[:, None] + ph[None, :])
    eig_dot = lambda t: amp[None, :] * omega * np.cos(omega * t[:, None] + ph[None, :])
    eigen_small = gait.mu_max * N * np.pi * a**2 / T
    return FangComparison(
        N=N, p=p, fang_small=val / T, eigen_small=float(eigen_small),
        fang_nonlinear=average_velocity(fang_eps, fang_dot, T, p, ell, samples),
        eigen_nonlinear=average_velocity(eig_eps, eig_dot, T, p, ell, samples), eta=eta)
