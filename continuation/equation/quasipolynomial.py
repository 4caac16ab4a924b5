"""Quasi-polynomials with commensurate delays, P(ω, e^ω) = Σ p_mn ω^m e^{nω}.

Seed Theorem B.2.10 writes the characteristic function of a retarded equation with delays that
are integer multiples of one delay (the time unit) as

    Δ(ω) = P(ω, e^ω) = Σ_{m=0}^{M} Σ_{n=0}^{N} p_mn ω^m e^{nω},   p_MN ≠ 0        (B.31)

Coefficients given with negative n (the natural "delay form" ω² + aω + b e^{−ω}) are
normalised by multiplying with e^{n_shift ω} so that n runs over 0..N; this does not move any
root.  The *delay form* D(ω) = e^{−Nω} P(ω, e^ω) = Σ p_mn ω^m e^{−(N−n)ω} is what the
certificates evaluate on Re ω ≥ 0, where |e^{−(N−n)ω}| ≤ 1.

The quasi-polynomial is *retarded* when the highest power ω^M appears only with e^{Nω}: then
the principal term p_MN ω^M e^{Nω} dominates for large |ω| in Re ω ≥ 0 (thesis Lemma B.2.12(iv)
uses this with (B.34)).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import mpmath
import numpy as np

from continuation.equation.characteristic import CharacteristicEquation
from continuation.equation.bounds import retarded_radius


def delay_sum(terms, omega):
    """Σ p ω^m e^{−τω} over ``terms`` = [(m, τ, p)] in complex128; ``omega`` may be an array."""
    w = np.asarray(omega, dtype=complex)
    total = np.zeros_like(w)
    for m, tau, p in terms:
        total = total + p * w ** m * (np.exp(-tau * w) if tau else 1.0)
    return total if total.ndim else complex(total)


def delay_sum_derivative(terms, omega):
    """d/dω of :func:`delay_sum`."""
    w = np.asarray(omega, dtype=complex)
    total = np.zeros_like(w)
    for m, tau, p in terms:
        term = -tau * w ** m if tau else 0.0
        if m:
            term = term + m * w ** (m - 1)
        total = total + p * term * (np.exp(-tau * w) if tau else 1.0)
    return total if total.ndim else complex(total)


@dataclass(frozen=True)
class QuasiPolynomial:
    """P(ω, e^ω) = Σ p_mn ω^m e^{nω} with real coefficients, n = 0..N after normalisation.

    Parameters
    ----------
    coefficients : mapping of (m, n) to float
        p_mn; n may be negative (delays); zero coefficients are dropped.
    name : str
        Used in messages and in :meth:`to_characteristic`.
    """

    coefficients: Mapping[tuple[int, int], float]
    name: str = "quasi-polynomial"

    def __post_init__(self):
        cleaned = {}
        for key, value in dict(self.coefficients).items():
            try:
                m, n = (int(key[0]), int(key[1]))
            except (TypeError, ValueError, IndexError):
                raise ValueError(f"coefficients: keys must be (m, n) integer pairs; got {key!r}") from None
            if m < 0 or m != key[0] or n != key[1]:
                raise ValueError(f"coefficients: m must be an integer >= 0 and n an integer; got {key!r}")
            value = float(value)
            if not math.isfinite(value):
                raise ValueError(f"coefficients: p_{m}{n} must be finite; got {value}")
            if value != 0.0:
                cleaned[(m, n)] = cleaned.get((m, n), 0.0) + value
        cleaned = {k: v for k, v in cleaned.items() if v != 0.0}
        if not cleaned:
            raise ValueError("coefficients: at least one nonzero p_mn is needed; got all zero")
        shift = -min(n for _, n in cleaned)
        normalised = {(m, n + shift): v for (m, n), v in sorted(cleaned.items())}
        object.__setattr__(self, "coefficients", normalised)
        object.__setattr__(self, "_shift", shift)

    # ---- structure ---------------------------------------------------------------------
    @property
    def M(self) -> int:
        """Highest power of ω."""
        return max(m for m, _ in self.coefficients)

    @property
    def N(self) -> int:
        """Highest power of e^ω after normalisation (n = 0..N)."""
        return max(n for _, n in self.coefficients)

    @property
    def shift(self) -> int:
        """The n_shift added to every n by the normalisation."""
        return self._shift

    @property
    def principal_term(self) -> tuple[int, int, float]:
        """(M, N, p_MN); raises ValueError when p_MN = 0 (no principal term, Theorem B.2.10)."""
        p = self.coefficients.get((self.M, self.N), 0.0)
        if p == 0.0:
            raise ValueError(f"{self.name}: p_MN = 0 for (M, N) = ({self.M}, {self.N}); "
                             "Theorem B.2.10 needs a principal term p_MN ≠ 0")
        return self.M, self.N, p

    def is_retarded(self) -> bool:
        """True when ω^M appears only with e^{Nω} (principal term p_MN ω^M e^{Nω})."""
        return all(n == self.N for m, n in self.coefficients if m == self.M)

    def delay_terms(self) -> list[tuple[int, int, float]]:
        """[(m, k, p)] of the delay form D(ω) = Σ p ω^m e^{−kω}, k = N − n ≥ 0."""
        return [(m, self.N - n, p) for (m, n), p in self.coefficients.items()]

    # ---- evaluation --------------------------------------------------------------------
    def __call__(self, omega):
        return self.evaluate(omega)

    def evaluate(self, omega):
        """P(ω, e^ω) in complex128; ``omega`` may be an array."""
        w = np.asarray(omega, dtype=complex)
        total = np.zeros_like(w)
        for (m, n), p in self.coefficients.items():
            total = total + p * w ** m * np.exp(n * w)
        return total if total.ndim else complex(total)

    def derivative(self, omega):
        """dP/dω in complex128."""
        w = np.asarray(omega, dtype=complex)
        total = np.zeros_like(w)
        for (m, n), p in self.coefficients.items():
            term = n * w ** m if n else 0.0
            if m:
                term = term + m * w ** (m - 1)
            total = total + p * term * np.exp(n * w)
        return total if total.ndim else complex(total)

    def delay_form(self, omega):
        """D(ω) = e^{−Nω} P(ω, e^ω) in complex128 (bounded terms on Re ω ≥ 0)."""
        return delay_sum(self.delay_terms(), omega)

    def delay_form_derivative(self, omega):
        return delay_sum_derivative(self.delay_terms(), omega)

    def evaluate_mp(self, omega):
        """P(ω, e^ω) in mpmath at the working precision."""
        w = mpmath.mpmathify(omega)
        return mpmath.fsum(mpmath.mpf(p) * w ** m * mpmath.exp(n * w)
                           for (m, n), p in self.coefficients.items())

    def derivative_mp(self, omega):
        w = mpmath.mpmathify(omega)
        return mpmath.fsum(mpmath.mpf(p) * (n * w ** m + (m * w ** (m - 1) if m else 0)) * mpmath.exp(n * w)
                           for (m, n), p in self.coefficients.items())

    # ---- bounds used by the certificates --------------------------------------------------
    def unstable_radius(self) -> float:
        """R such that D(ω) ≠ 0 for Re ω ≥ 0, |ω| ≥ R (retarded quasi-polynomials only).

        On Re ω ≥ 0, |D(ω) − p_MN ω^M| ≤ Σ_{(m,n)≠(M,N)} |p_mn| |ω|^m, because
        |e^{−(N−n)ω}| ≤ 1.  R is (slightly above) the largest positive root of
        |p_MN| r^M − Σ_m c_m r^m, c_m = Σ_n |p_mn| over the other terms; for r ≥ R the
        principal term strictly dominates (Rouché, Theorem B.2.11).
        """
        return self.root_radius(0.0)

    def root_radius(self, margin: float = 0.0) -> float:
        """R such that every root with Re ω ≥ −``margin`` has |ω| < R (so |Im ω| < R).

        :func:`continuation.equation.bounds.retarded_radius` on the delay form; raises
        ValueError when the quasi-polynomial is not retarded."""
        if not self.is_retarded():
            raise ValueError(f"{self.name}: not retarded (ω^{self.M} appears with a delay); "
                             "no radius bound from the principal term")
        if self.M == 0:
            raise ValueError(f"{self.name}: M = 0, nothing to bound")
        return retarded_radius(self.delay_terms(), margin)

    def derivative_bound(self, r: float, *, real_axis_form: bool = False) -> float:
        """Upper bound of |D'(ω)| on Re ω ≥ 0, |ω| ≤ r (or of |P'(ω)| for real-axis use).

        With ``real_axis_form`` the bound is for P(iβ) on real β (|e^{inβ}| = 1):
        Σ |p_mn| (m r^{m−1} + n r^m).
        """
        total = 0.0
        if real_axis_form:
            for (m, n), p in self.coefficients.items():
                total += abs(p) * ((m * r ** (m - 1) if m else 0.0) + n * r ** m)
        else:
            for m, k, p in self.delay_terms():
                total += abs(p) * ((m * r ** (m - 1) if m else 0.0) + k * r ** m)
        return total

    # ---- conversion ----------------------------------------------------------------------
    def to_characteristic(self, name: str | None = None, *, expression: str | None = None,
                          time_unit=None) -> CharacteristicEquation:
        """The fixed quasi-polynomial as a parameterless :class:`CharacteristicEquation`."""
        kwargs = {}
        if time_unit is not None:
            kwargs["time_unit"] = time_unit
        N = self.N
        return CharacteristicEquation(
            name=name or self.name, parameters=(), values={},
            f=lambda omega, *args: self.evaluate(omega),
            df_domega=lambda omega, *args: self.derivative(omega),
            f_mp=lambda omega, *args: self.evaluate_mp(omega),
            df_domega_mp=lambda omega, *args: self.derivative_mp(omega),
            kind="quasi-polynomial", delays=tuple(range(1, N + 1)),
            expression=expression or self.text(), **kwargs)

    def text(self) -> str:
        parts = []
        for (m, n), p in sorted(self.coefficients.items(), key=lambda kv: (-kv[0][1], -kv[0][0])):
            factor = {0: "", 1: "ω"}.get(m, f"ω^{m}")
            exp = {0: "", 1: "e^ω"}.get(n, f"e^({n}ω)")
            body = "·".join(x for x in (factor, exp) if x)
            parts.append(f"{p:+.6g}" + (f"·{body}" if body else ""))
        return " ".join(parts)

    def __repr__(self) -> str:
        return f"QuasiPolynomial({self.text()})"


@dataclass(frozen=True)
class ExponentialPolynomial:
    """D(ω) = Σ p ω^m e^{−τω} with any non-negative real delays τ (not only commensurate).

    The delay form of a retarded equation with incommensurate delays,
    P(ω) + Σ_k Q_k(ω) e^{−ωτ_k} with deg Q_k < deg P.  It offers what the argument-principle
    certificate needs (:func:`continuation.certificates.argument.count_unstable`): the proven
    radius from |P| > Σ|Q_k| on Re ω ≥ 0 (:func:`continuation.equation.bounds.retarded_radius`),
    a proven bound of |D'| and evaluation in double precision and in ball arithmetic.

    Parameters
    ----------
    coefficients : mapping of (m, tau) to float
        p for the term p ω^m e^{−τω}; τ ≥ 0 real, m ≥ 0 integer.
    """

    coefficients: Mapping[tuple[int, float], float]
    name: str = "exponential polynomial"

    def __post_init__(self):
        cleaned = {}
        for key, value in dict(self.coefficients).items():
            try:
                m, tau = int(key[0]), float(key[1])
            except (TypeError, ValueError, IndexError):
                raise ValueError(f"coefficients: keys must be (m, tau) pairs; got {key!r}") from None
            if m < 0 or m != key[0] or not (tau >= 0 and math.isfinite(tau)):
                raise ValueError(f"coefficients: m must be an integer >= 0 and tau a finite "
                                 f"number >= 0; got {key!r}")
            value = float(value)
            if not math.isfinite(value):
                raise ValueError(f"coefficients: p for {key!r} must be finite; got {value}")
            if value != 0.0:
                cleaned[(m, tau)] = cleaned.get((m, tau), 0.0) + value
        cleaned = {k: v for k, v in cleaned.items() if v != 0.0}
        if not cleaned:
            raise ValueError("coefficients: at least one nonzero coefficient is needed; got all zero")
        object.__setattr__(self, "coefficients", dict(sorted(cleaned.items())))

    @classmethod
    def from_exponents(cls, coefficients: Mapping[tuple[int, float], float],
                       name: str = "exponential polynomial") -> "ExponentialPolynomial":
        """From Σ p_mn ω^m e^{nω} with real n (the convention of :class:`QuasiPolynomial`,
        n < 0 for delays): the delay form e^{−n_max ω}·(…), τ = n_max − n."""
        top = max(float(n) for _, n in coefficients)
        return cls({(m, top - float(n)): p for (m, n), p in coefficients.items()}, name=name)

    @property
    def M(self) -> int:
        return max(m for m, _ in self.coefficients)

    @property
    def N(self) -> float:
        """The largest delay."""
        return max(tau for _, tau in self.coefficients)

    def delay_terms(self) -> list[tuple[int, float, float]]:
        """[(m, τ, p)] of D(ω) = Σ p ω^m e^{−τω}."""
        return [(m, tau, p) for (m, tau), p in self.coefficients.items()]

    def is_retarded(self) -> bool:
        M = self.M
        return (M, 0.0) in self.coefficients and all(tau == 0 for m, tau in self.coefficients if m == M)

    def evaluate(self, omega):
        return self.delay_form(omega)

    def delay_form(self, omega):
        """D(ω) in complex128; ``omega`` may be an array."""
        return delay_sum(self.delay_terms(), omega)

    def delay_form_derivative(self, omega):
        return delay_sum_derivative(self.delay_terms(), omega)

    def unstable_radius(self) -> float:
        """Proven: no root with Re ω ≥ 0 has |ω| ≥ R (|P| > Σ|Q_k| there)."""
        return self.root_radius(0.0)

    def root_radius(self, margin: float = 0.0) -> float:
        return retarded_radius(self.delay_terms(), margin)

    def derivative_bound(self, r: float) -> float:
        """Upper bound of |D'(ω)| on Re ω ≥ 0, |ω| ≤ r: Σ |p| (m r^{m−1} + τ r^m)."""
        return sum(abs(p) * ((m * r ** (m - 1) if m else 0.0) + tau * r ** m)
                   for m, tau, p in self.delay_terms())

    def __repr__(self) -> str:
        parts = [f"{p:+.6g}·ω^{m}·e^(−{tau:g}ω)" for m, tau, p in self.delay_terms()]
        return f"ExponentialPolynomial({' '.join(parts)})"


def root_radius_from_coefficients(coefficients: Mapping[tuple[int, float], float],
                                  margin: float = 0.0) -> float:
    """Proven radius of the roots with Re ω ≥ −``margin`` of Σ p_mn ω^m e^{nω}: through
    :class:`QuasiPolynomial` for integer n, :class:`ExponentialPolynomial` otherwise.
    Raises ValueError when the function is not retarded."""
    if all(float(n) == int(n) for _, n in coefficients):
        return QuasiPolynomial(coefficients).root_radius(margin)
    return ExponentialPolynomial.from_exponents(coefficients).root_radius(margin)
