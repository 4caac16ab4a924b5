"""Pontryagin's criterion for quasi-polynomials (thesis Theorems B.2.9-B.2.10, Lemma B.2.12).

For Δ(ω) = P(ω, e^ω) with p_MN ≠ 0 split Δ(iβ) = F(β) + iG(β).  Theorem B.2.10: all roots of
Δ lie in Re ω < 0 **iff** all zeros of G (or of F) are real and at each of them

    S(β) = G'(β)F(β) − G(β)F'(β) > 0.                                             (B.32)

(⇒ is the first part of the theorem, ⇐ is (ii)/(iii).)  Whether all zeros of F (say) are
real is decided with Theorem B.2.9: for ε with φ_*(cos(ε+iν), sin(ε+iν)) ≠ 0 for all ν (φ_* is
the trigonometric coefficient of β^M), F has exactly 4Nk + M zeros in the strip
−2kπ+ε ≤ Re β ≤ 2kπ+ε for large k; all are real iff that many *real* zeros are found.

Numerics, per strip:

- ε is chosen as far as possible (mod 2π) from Re β of the zeros of φ_* (which are
  Re β = arg u for the roots u of the Laurent polynomial φ_*(u), u = e^{iβ});
- real zeros: a grid plus bisection in which every cell is either proven empty
  (|F(a)| + |F(b)| > L1·h with L1 ≥ max|F'| from the coefficients), or proven to hold exactly
  one simple zero (a sign change and |F'(mid)| > L2·h/2, L2 ≥ max|F''|), then ``brentq``;
  a cell that stays undecided means a (near-)multiple zero and the criterion is inconclusive;
- a second route: the argument principle on the strip rectangle |Im β| ≤ H (H from a
  principal-term bound) counts all zeros in the strip; it must equal 4Nk + M (asymptotic
  regime reached) for k and k + 1, and the real count is compared with it.

The sign condition (B.32) is checked at the zeros inside the strip, so the verdict is
"verified on |β| ≤ 2kπ + |ε|" (``proof=False``); the tail is the asymptotic regime of
Theorem B.2.9.  When the criterion says "not stable", the number of unstable roots comes
from :func:`continuation.certificates.argument.count_unstable` (method names both).
"""
from __future__ import annotations

import math
from math import comb, factorial

import numpy as np

from continuation.certificates.argument import count_unstable, rectangle, winding_number
from continuation.errors import NumericalFailure
from continuation.equation.quasipolynomial import QuasiPolynomial
from continuation.records import Certificate
from continuation.roots.brent import brentq

USES = ("auto", "F", "G")


class _Inconclusive(Exception):
    pass


class _Split:
    """F and G of Δ(iβ) = F(β) + iG(β) as entire functions of β, with derivative bounds."""

    def __init__(self, quasi: QuasiPolynomial):
        self.quasi = quasi
        self.terms = [(m, n, p) for (m, n), p in quasi.coefficients.items()]

    def F(self, beta):
        b = np.asarray(beta, dtype=complex)
        value = 0.5 * (self.quasi.evaluate(1j * b) + self.quasi.evaluate(-1j * b))
        return value

    def G(self, beta):
        b = np.asarray(beta, dtype=complex)
        return (self.quasi.evaluate(1j * b) - self.quasi.evaluate(-1j * b)) / 2j

    def dF(self, beta):
        b = np.asarray(beta, dtype=complex)
        return 0.5j * (self.quasi.derivative(1j * b) - self.quasi.derivative(-1j * b))

    def dG(self, beta):
        b = np.asarray(beta, dtype=complex)
        return 0.5 * (self.quasi.derivative(1j * b) + self.quasi.derivative(-1j * b))

    def real(self, which):
        f = self.F if which == "F" else self.G
        return lambda x: np.real(f(x))

    def dreal(self, which):
        f = self.dF if which == "F" else self.dG
        return lambda x: np.real(f(x))

    def bound(self, order: int, r, nu=0.0):
        """max |F^{(order)}| (also for G) on |β| ≤ r, |Im β| ≤ nu (proven, from coefficients)."""
        r = np.asarray(r, dtype=float)
        nu = np.asarray(nu, dtype=float)
        total = np.zeros(np.broadcast(r, nu).shape)
        for m, n, p in self.terms:
            s = np.zeros_like(r)
            for i in range(min(order, m) + 1):
                s = s + comb(order, i) * factorial(m) / factorial(m - i) * r ** (m - i) * float(n) ** (order - i)
            total = total + abs(p) * s * np.exp(n * nu)
        return total * (1 + 1e-12)

    def principal_laurent(self, which):
        """Coefficients t_{−N..N} of φ_*(u), u = e^{iβ}, the coefficient of β^M in F or G."""
        M, N = self.quasi.M, self.quasi.N
        t = np.zeros(2 * N + 1, dtype=complex)
        for (m, n), p in self.quasi.coefficients.items():
            if m != M:
                continue
            if which == "F":   # (i^M S(u) + (−i)^M S(1/u)) / 2
                t[N + n] += (1j) ** M * p / 2
                t[N - n] += (-1j) ** M * p / 2
            else:              # (i^M S(u) − (−i)^M S(1/u)) / (2i)
                t[N + n] += (1j) ** M * p / 2j
                t[N - n] -= (-1j) ** M * p / 2j
        return t


def choose_epsilon(split: _Split, which: str) -> float:
    """ε ∈ [0, 2π) farthest from Re β of every zero of φ_* (Theorem B.2.9's hypothesis)."""
    t = split.principal_laurent(which)
    if abs(t[0]) == 0 or abs(t[-1]) == 0:
        raise ValueError(f"{split.quasi.name}: the β^M coefficient of {which} has no degree-N "
                         "harmonic (p_MN = 0?); Theorem B.2.9 does not apply")
    roots = np.roots(t[::-1])  # u^N φ_*(u) as a polynomial, highest power first
    args = np.sort(np.mod(np.angle(roots), 2 * np.pi)) if len(roots) else np.array([0.0])
    gaps = np.diff(np.concatenate([args, args[:1] + 2 * np.pi]))
    i = int(np.argmax(gaps))
    eps = float(np.mod(args[i] + gaps[i] / 2, 2 * np.pi))
    if eps > np.pi:
        eps -= 2 * np.pi
    return eps


#: cells a search for real zeros may examine before it declares the criterion inconclusive
#: (the count then rests on the argument principle alone, as for any inconclusive case)
MAX_CELLS = 200_000


def real_zeros(split: _Split, which: str, a: float, b: float, *, max_depth: int = 40):
    """All real zeros of F (or G) in [a, b], each proven simple and isolated (see module doc)."""
    f, df = split.real(which), split.dreal(which)
    N = max(split.quasi.N, 1)
    h0 = min(0.05, math.pi / (8 * N))
    n = int(math.ceil((b - a) / h0)) + 1
    if n > MAX_CELLS:
        raise _Inconclusive(f"{which}: the strip [{a:.4g}, {b:.4g}] needs {n} cells (more than "
                            f"{MAX_CELLS}): coefficients of very different scales")
    x = np.linspace(a, b, n)
    y = f(x)
    if np.any(y == 0):
        x = x + (x[1] - x[0]) / 3
        x[0], x[-1] = a, b  # keep the ends
        y = f(x)
        if np.any(y == 0):
            raise _Inconclusive(f"{which} vanishes at a grid point")
    # first pass, vectorised: drop the cells proven empty, keep the rest for the loop below
    h = np.diff(x)
    r = np.maximum(np.abs(x[:-1]), np.abs(x[1:]))
    change = y[:-1] * y[1:] <= 0
    empty = ~change & (np.abs(y[:-1]) + np.abs(y[1:]) > split.bound(1, r) * h)
    keep = np.nonzero(~empty)[0]
    cells = list(zip(x[keep], x[keep + 1], y[keep], y[keep + 1]))
    zeros = []
    depth = {}
    visited = 0
    while cells:
        visited += 1
        if visited > MAX_CELLS:
            raise _Inconclusive(f"{which}: more than {MAX_CELLS} cells examined on [{a:.4g}, {b:.4g}] "
                                "(derivative bounds far above the function: coefficients of very "
                                "different scales)")
        lo, hi, ylo, yhi = cells.pop()
        h = hi - lo
        r = max(abs(lo), abs(hi))
        if ylo * yhi > 0:
            if abs(ylo) + abs(yhi) > split.bound(1, r) * h:
                continue  # proven: no zero in [lo, hi]
        else:
            mid = 0.5 * (lo + hi)
            if abs(df(mid)) > split.bound(2, r) * h / 2:
                zeros.append(brentq(lambda t: float(f(t)), lo, hi, xtol=1e-15 * max(1.0, r), rtol=1e-15, maxiter=200))
                continue  # proven: exactly one simple zero
        d = depth.get((lo, hi), 0)
        if d >= max_depth:
            raise _Inconclusive(f"{which}: cannot separate zeros near β = {lo:.10g} "
                                "(a multiple or nearly multiple zero)")
        mid = 0.5 * (lo + hi)
        ymid = float(f(mid))
        if ymid == 0:
            mid = lo + 0.4 * h
            ymid = float(f(mid))
        depth[(lo, mid)] = depth[(mid, hi)] = d + 1
        cells.append((lo, mid, ylo, ymid))
        cells.append((mid, hi, ymid, yhi))
    return np.sort(np.array(zeros))


def strip_height(split: _Split, which: str, half_width: float) -> float:
    """H such that F (or G) has no zeros with |Im β| ≥ H in the strip (principal harmonic
    bound: e^{|ν|}·|A(β)| > Σ|rest|, A the β-polynomial multiplying e^{∓iNβ})."""
    N, M = split.quasi.N, split.quasi.M
    a = np.zeros(M + 1)
    rest = np.zeros(M + 1)
    for (m, n), p in split.quasi.coefficients.items():
        # in F or G the e^{−iNβ} coefficient is |p|/2 for n = N, the others bounded by |p|
        if n == N:
            a[m] += abs(p) / 2
        else:
            rest[m] += abs(p)
    if N == 0:
        raise ValueError(f"{split.quasi.name}: N = 0 (no delay): use polynomial root counting")
    lead, lower = a[M], a[:M]
    for H in np.arange(1.0, 60.0, 0.5):
        r = np.geomspace(H, max(1e6, 10 * (half_width + H)), 400)
        A_low = lead * r ** M - sum(lower[m] * r ** m for m in range(M))
        R = sum(rest[m] * r ** m for m in range(M + 1))
        if np.all(A_low > 0) and math.exp(H) * np.min(A_low / np.maximum(R, 1e-300)) > 1.05:
            return float(H)
    raise NumericalFailure(f"{split.quasi.name}: no strip height found for {which}")


def strip_count(split: _Split, which: str, k: int, eps: float) -> dict:
    """Real zeros and the argument-principle count of all zeros in the strip rectangle."""
    a, b = -2 * k * math.pi + eps, 2 * k * math.pi + eps
    zeros = real_zeros(split, which, a, b)
    H = strip_height(split, which, max(abs(a), abs(b)))
    f = split.F if which == "F" else split.G
    df = split.dF if which == "F" else split.dG

    def lipschitz(z1, z2):
        r = np.maximum(np.abs(z1), np.abs(z2))
        nu = np.maximum(np.abs(z1.imag), np.abs(z2.imag))
        return split.bound(1, r, nu)

    total = winding_number(f, rectangle(a, b, -H, H), df=df, lipschitz=lipschitz,
                           initial_points=max(64, int(8 * k * max(split.quasi.N, 1))),
                           what=which).count
    return {"k": k, "strip": (a, b), "height": H, "real": len(zeros), "total": total,
            "expected": 4 * split.quasi.N * k + split.quasi.M, "zeros": zeros}


def _analyse(split: _Split, which: str, k_min: int, k_max: int, margin: float):
    """Verdict of one of F, G: ('stable'|'unstable'|'inconclusive', evidence)."""
    eps = choose_epsilon(split, which)
    evidence = {"function": which, "epsilon": eps}
    for k in range(k_min, k_max + 1):
        try:
            first = strip_count(split, which, k, eps)
            second = strip_count(split, which, k + 1, eps)
        except _Inconclusive as why:
            evidence["inconclusive"] = str(why)
            return "inconclusive", evidence
        if first["total"] == first["expected"] and second["total"] == second["expected"]:
            break
    else:
        evidence["inconclusive"] = f"asymptotic count 4Nk+M not reached for k ≤ {k_max + 1}"
        return "inconclusive", evidence
    zeros = second["zeros"]
    evidence.update({"k": second["k"], "strip": second["strip"], "height": second["height"],
                     "strip_counts": {c["k"]: {"real": c["real"], "total": c["total"],
                                               "expected": c["expected"]} for c in (first, second)},
                     "zeros": zeros.tolist()})
    if second["real"] != second["total"]:
        evidence["nonreal_zeros"] = second["total"] - second["real"]
        return "unstable", evidence  # Theorem B.2.10 (⇒): stable would make all zeros real
    F, G, dF, dG = (np.real(g(zeros)) for g in (split.F, split.G, split.dF, split.dG))
    S = dG * F - G * dF
    evidence["signs"] = S.tolist()
    # a zero of G (or F) where F (or G) also vanishes is a root iβ of Δ on the axis
    size = np.array([sum(abs(p) * abs(z) ** m for m, _, p in split.terms) for z in zeros])
    modulus = np.abs(split.quasi.evaluate(1j * zeros)) if len(zeros) else np.array([])
    marginal = modulus <= margin * size
    evidence["min_relative_modulus"] = float(np.min(modulus / size)) if len(zeros) else None
    if np.any(marginal):
        beta = zeros[np.argmax(marginal)]
        raise NumericalFailure(f"{split.quasi.name}: Δ(iβ) ≈ 0 at β = {beta:.12g} "
                               f"(|Δ| = {abs(split.quasi.evaluate(1j * beta)):.3g}): a root on the "
                               "imaginary axis; the count is not defined here — move the parameter")
    if np.all(S > 0):
        return "stable", evidence
    evidence["violations"] = [float(b) for b in zeros[S <= 0]]
    return "unstable", evidence


def _interlace(zf: np.ndarray, zg: np.ndarray, window: tuple[float, float]) -> bool:
    lo, hi = window
    zf = zf[(zf >= lo) & (zf <= hi)]
    zg = zg[(zg >= lo) & (zg <= hi)]
    labels = [lab for _, lab in sorted([(z, 0) for z in zf] + [(z, 1) for z in zg])]
    return all(a != b for a, b in zip(labels, labels[1:]))


def pontryagin(quasi: QuasiPolynomial, *, use: str = "auto", k_min: int = 2, k_max: int = 12,
               margin: float = 1e-9) -> Certificate:
    """Stability certificate by Pontryagin's criterion (Theorem B.2.10 with B.2.9).

    Parameters
    ----------
    quasi : QuasiPolynomial
        Δ(ω) = P(ω, e^ω) with p_MN ≠ 0.
    use : {"auto", "F", "G"}
        Which of F = Re Δ(iβ), G = Im Δ(iβ) carries the criterion; "auto" uses G (as in the
        proof of Lemma B.2.12) and F as a cross-check, and also reports interlacing.
    k_min, k_max : int
        Range of strip indices k tried for the asymptotic count 4Nk + M.
    margin : float
        Relative size of S = G'F − GF' below which a zero counts as "on the axis".

    Returns
    -------
    Certificate
        For a polynomial (N = 0, no delay) the Routh-Hurwitz count
        (:func:`continuation.certificates.routh_hurwitz.routh_hurwitz`).
        ``method="pontryagin"`` when stable (``unstable_roots=0``); otherwise
        ``"pontryagin+argument-principle"`` with the count from the argument principle.

    Raises
    ------
    NumericalFailure
        A root on the imaginary axis, or F and G give contradicting verdicts.
    """
    if use not in USES:
        raise ValueError(f"use must be one of {USES}; got {use!r}")
    if not isinstance(k_min, int) or not (1 <= k_min <= k_max):
        raise ValueError(f"k_min must be an integer in [1, k_max={k_max}]; got {k_min}")
    quasi.principal_term  # raises ValueError without p_MN ≠ 0
    if quasi.N == 0:
        # no delay: a polynomial, where Theorem B.2.9's strips are empty; Routh's criterion
        # is the polynomial case of the same question
        from continuation.certificates.routh_hurwitz import routh_hurwitz
        return routh_hurwitz(quasi)
    split = _Split(quasi)
    order = {"auto": ("G", "F"), "F": ("F",), "G": ("G",)}[use]
    verdicts = {}
    for which in order:
        verdicts[which] = _analyse(split, which, k_min, k_max, margin)
    decided = {w: v for w, (v, _) in verdicts.items() if v != "inconclusive"}
    if len(set(decided.values())) > 1:
        raise NumericalFailure(f"{quasi.name}: Pontryagin's criterion gives {decided} for F and G")
    evidence = {w: e for w, (_, e) in verdicts.items()}
    if len(verdicts) == 2 and all(v == "stable" for v, _ in verdicts.values()):
        # F's and G's zeros were found on strips with their own offsets ε: compare them where
        # both are known, on the common part of the two strips
        (g0, g1), (f0, f1) = evidence["G"]["strip"], evidence["F"]["strip"]
        window = (max(g0, f0), min(g1, f1))
        evidence["interlacing_window"] = window
        evidence["interlacing"] = _interlace(np.array(evidence["F"]["zeros"]),
                                             np.array(evidence["G"]["zeros"]), window)
        if not evidence["interlacing"]:
            raise NumericalFailure(f"{quasi.name}: zeros of F and G do not alternate although "
                                   "(B.32) holds at all of them (Theorem B.2.10 says they must)")
    verdict = next(iter(decided.values()), "inconclusive")
    evidence["verdict"] = verdict
    if verdict == "stable":
        return Certificate(0, "pontryagin", False, evidence)
    counted = count_unstable(quasi=quasi)
    if verdict == "unstable" and counted.unstable_roots == 0:
        raise NumericalFailure(f"{quasi.name}: Pontryagin's criterion says not stable but the "
                               "argument principle finds no root in Re ω > 0")
    evidence["argument_principle"] = counted.evidence
    method = "pontryagin+argument-principle" if verdict == "unstable" else "argument-principle"
    return Certificate(counted.unstable_roots, method, counted.proof, evidence)
