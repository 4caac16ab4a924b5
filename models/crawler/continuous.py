"""The continuous 1D crawler (thesis sections 1.1-1.3).

Given a strain history ε(S, t) on S ∈ [0, L], the left-end velocity is (1.11)

    ṡ0 = −∫ (1+ε)^{1−p} χ̇ dS / ∫ (1+ε)^{1−p} dS + F_e / (μ ∫ (1+ε)^{1−p} dS),

with χ̇(S, t) = ∫_0^S ε̇(Z, t) dZ (1.13).  :class:`ContinuousCrawler` evaluates the S-integrals
by Gauss–Legendre quadrature on panels split at the strain's breakpoints and integrates ṡ0 in
t with adaptive quadrature (split at the velocity's switching times).  Closed forms: the
smooth wave (1.16)-(1.21) and the square wave (1.22)-(1.29).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np
from scipy import integrate

from continuation.errors import NumericalFailure
from continuation.validation import check_real

__all__ = ["StrainHistory", "GeneralStrain", "TravelingWave", "smooth_wave", "square_wave",
           "ContinuousCrawler", "smooth_wave_s0", "smooth_wave_mean_velocity",
           "square_wave_speeds", "square_wave_s0", "square_wave_mean_velocity"]


class StrainHistory:
    """A strain history ε(S, t) on [0, L].  Subclasses give ``strain`` and ``chi_dot``.

    ``breakpoints(t)`` lists S-values in (0, L) where ε(·, t) may jump (default none);
    ``switching_times(t0, t1)`` lists times in (t0, t1) where the velocity may jump.
    """

    L: float = 1.0

    def strain(self, S, t):
        raise NotImplementedError

    def chi_dot(self, S, t):
        raise NotImplementedError

    def breakpoints(self, t) -> Sequence[float]:
        return ()

    def switching_times(self, t0: float, t1: float) -> Sequence[float]:
        return ()


@dataclass
class GeneralStrain(StrainHistory):
    """Any strain with a known rate: χ̇ = ∫_0^S ε̇ dZ (1.13) by Gauss–Legendre quadrature.

    Parameters
    ----------
    strain, strain_rate : callables (S array, t float) -> array
    L : float, reference length
    nodes : int, Gauss nodes per unit-length panel for the inner integral
    """

    strain_fn: Callable
    strain_rate_fn: Callable
    L: float = 1.0
    nodes: int = 40

    def strain(self, S, t):
        return self.strain_fn(np.asarray(S, dtype=float), t)

    def chi_dot(self, S, t):
        S = np.atleast_1d(np.asarray(S, dtype=float))
        x, w = np.polynomial.legendre.leggauss(self.nodes)
        # ∫_0^S f = (S/2) Σ w_k f(S (x_k + 1)/2)
        Z = 0.5 * S[:, None] * (x[None, :] + 1.0)
        rate = self.strain_rate_fn(Z.ravel(), t).reshape(Z.shape)
        return 0.5 * S * (rate @ w)


@dataclass
class TravelingWave(StrainHistory):
    """ε(S, t) = profile(S − c t), a wave of speed c on a body of length L.

    For such waves ε̇ = −c ∂_S ε, so (1.13) gives χ̇(S, t) = −c [ε(S, t) − ε(0, t)] exactly
    (this is how (1.18) and (1.25) arise; checked in the derivation checks).

    Parameters
    ----------
    profile : callable, L-periodic
    c : float, wave speed (> 0: the wave travels towards +S)
    jumps : tuple of float
        Positions in [0, L) of the profile's discontinuities (for the quadrature panels).
    """

    profile: Callable
    c: float
    L: float = 1.0
    jumps: tuple = ()

    def strain(self, S, t):
        return self.profile(np.asarray(S, dtype=float) - self.c * t)

    def chi_dot(self, S, t):
        S = np.asarray(S, dtype=float)
        return -self.c * (self.strain(S, t) - self.strain(np.zeros(1), t)[0])

    def breakpoints(self, t):
        pts = [(z + self.c * t) % self.L for z in self.jumps]
        return sorted(s for s in pts if 0.0 < s < self.L)

    def switching_times(self, t0, t1):
        if not self.jumps or self.c == 0:
            return ()
        period = self.L / abs(self.c)
        out = []
        for z in self.jumps:
            # a jump crosses S = 0 when (z + c t) mod L = 0
            first = ((-z) % self.L) / self.c if self.c > 0 else ((z % self.L) / -self.c)
            k0 = math.floor((t0 - first) / period)
            for k in range(k0, k0 + int((t1 - t0) / period) + 3):
                tk = first + k * period
                if t0 < tk < t1:
                    out.append(tk)
        return sorted(out)


def smooth_wave(eps0: float, c: float, L: float = 1.0) -> TravelingWave:
    """ε(S, t) = ε0 cos(2π(S − ct)/L) (1.16); |ε0| < 1 keeps (1.6)."""
    eps0 = check_real("eps0", eps0, -1.0, 1.0, low_open=True, high_open=True)
    L = check_real("L", L, 0.0, low_open=True)
    return TravelingWave(lambda z: eps0 * np.cos(2 * np.pi * z / L), c, L)


def square_wave(delta: float, xi: float, c: float, L: float = 1.0) -> TravelingWave:
    """The square wave (1.22): ε = δ where (S − ct) mod L ≤ ξ, −δ elsewhere; 0 < δ < 1."""
    delta = check_real("delta", delta, 0.0, 1.0, low_open=True, high_open=True)
    L = check_real("L", L, 0.0, low_open=True)
    xi = check_real("xi", xi, 0.0, L, low_open=True, high_open=True)
    return TravelingWave(lambda z: np.where(np.mod(z, L) <= xi, delta, -delta), c, L,
                         jumps=(0.0, xi))


@dataclass
class ContinuousCrawler:
    """Left-end motion s0(t) of a continuous crawler under a prescribed strain (1.11).

    Parameters
    ----------
    history : StrainHistory
    p : float, friction exponent of (1.7), p ≥ 0
    external_force : callable t -> F_e(t), or None (F_e ≡ 0)
    mu : float, friction coefficient μ > 0 (only matters when F_e ≠ 0)
    nodes : int, Gauss–Legendre nodes per S-panel
    """

    history: StrainHistory
    p: float = 0.0
    external_force: Optional[Callable] = None
    mu: float = 1.0
    nodes: int = 48

    def __post_init__(self):
        self.p = check_real("p", self.p, 0.0)
        self.mu = check_real("mu", self.mu, 0.0, low_open=True)

    def _panels(self, t):
        edges = [0.0, *self.history.breakpoints(t), self.history.L]
        x, w = _gauss_legendre(self.nodes)
        S, W = [], []
        for a, b in zip(edges[:-1], edges[1:]):
            if b > a:
                S.append(0.5 * (b - a) * (x + 1.0) + a)
                W.append(0.5 * (b - a) * w)
        return np.concatenate(S), np.concatenate(W)

    def velocity(self, t: float) -> float:
        """ṡ0(t) of (1.11)."""
        S, W = self._panels(t)
        eps = self.history.strain(S, t)
        if np.any(eps <= -1):
            raise ValueError("the strain history must satisfy eps > -1 (1.6)")
        weight = (1.0 + eps) ** (1.0 - self.p)
        drag = np.sum(W * weight)
        rate = -np.sum(W * weight * self.history.chi_dot(S, t)) / drag
        if self.external_force is not None:
            rate += self.external_force(t) / (self.mu * drag)
        return float(rate)

    def s0(self, t, s0_initial: float = 0.0, tol: float = 1e-12):
        """s0 at the times ``t`` (array), integrating ṡ0 from 0 by adaptive quadrature."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        order = np.argsort(t)
        out = np.empty_like(t)
        acc, last = s0_initial, 0.0
        for idx in order:
            ti = t[idx]
            acc += self._integrate(last, ti, tol)
            last = ti
            out[idx] = acc
        return out

    def mean_velocity(self, t0: float, t1: float, tol: float = 1e-12) -> float:
        """(s0(t1) − s0(t0)) / (t1 − t0)."""
        return self._integrate(t0, t1, tol) / (t1 - t0)

    def _integrate(self, a, b, tol):
        if b == a:
            return 0.0
        sign = 1.0
        if b < a:
            a, b, sign = b, a, -1.0
        cuts = [a, *self.history.switching_times(a, b), b]
        total = 0.0
        for lo, hi in zip(cuts[:-1], cuts[1:]):
            val, err, *_ = integrate.quad(self.velocity, lo, hi, epsabs=tol, epsrel=tol,
                                          limit=200, full_output=1)
            if err > 1e3 * tol * max(1.0, abs(val)):
                raise NumericalFailure(f"s0 quadrature on [{lo:g}, {hi:g}] did not reach "
                                       f"tol={tol:g} (error estimate {err:.2e}); raise nodes")
            total += val
        return sign * total


# -- closed forms --------------------------------------------------------------------------
def smooth_wave_mean_velocity(eps0: float, c: float, p: float, L: float = 1.0,
                              points: int = 512) -> float:
    """c ∫ε(1+ε)^{1−p} dS / ∫(1+ε)^{1−p} dS of (1.19)-(1.20), the drift speed of (1.20).

    The ratio does not depend on t (the S-integral spans one wavelength); it is evaluated by
    the periodic trapezoidal rule (spectrally accurate).  Equals ε0² c/2 at p = 0 (1.21).
    """
    theta = 2 * np.pi * np.arange(points) / points
    eps = eps0 * np.cos(theta)
    w = (1.0 + eps) ** (1.0 - p)
    return float(c * np.sum(eps * w) / np.sum(w))


def smooth_wave_s0(t, eps0: float, c: float, p: float, L: float = 1.0):
    """s0(t) of (1.20) with s0(0) = 0; for p = 0 exactly (1.21)."""
    t = np.asarray(t, dtype=float)
    osc = -eps0 * L / (2 * np.pi) * np.sin(2 * np.pi * c * t / L)
    drift = eps0**2 * c / 2.0 if p == 0 else smooth_wave_mean_velocity(eps0, c, p, L)
    return osc + drift * t


def square_wave_speeds(delta: float, xi: float, c: float, p: float, L: float = 1.0):
    """A(p), B(p) of (1.27)-(1.28)."""
    den = (1 + delta) ** (1 - p) * xi + (1 - delta) ** (1 - p) * (L - xi)
    A = 2 * delta * c * (1 + delta) ** (1 - p) * xi / den
    B = 2 * delta * c * (1 - delta) ** (1 - p) * (xi - L) / den
    return A, B


def square_wave_s0(t, delta: float, xi: float, c: float, p: float, L: float = 1.0):
    """s0(t) of (1.29) with s0(0) = 0, α = (L−ξ)/c, β = L/c (c > 0)."""
    t = np.asarray(t, dtype=float)
    A, B = square_wave_speeds(delta, xi, c, p, L)
    alpha, beta = (L - xi) / c, L / c
    whole = np.floor(t / beta)
    frac = t / beta - whole
    within = np.where(frac * beta <= alpha, frac * beta * A, alpha * A + (frac * beta - alpha) * B)
    return whole * (alpha * A + (beta - alpha) * B) + within


def square_wave_mean_velocity(delta: float, xi: float, c: float, p: float, L: float = 1.0) -> float:
    """[αA + (β−α)B]/β, the drift of (1.29); zero at p = 1."""
    A, B = square_wave_speeds(delta, xi, c, p, L)
    alpha, beta = (L - xi) / c, L / c
    return float((alpha * A + (beta - alpha) * B) / beta)


@functools.lru_cache(maxsize=16)
def _gauss_legendre(nodes: int):
    """Gauss–Legendre nodes and weights on [−1, 1] (computed once per order: the velocity
    quadrature asks for them at every time)."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w
