"""Symbolic (sympy) derivations of chapter 1 and appendix A, as derivation checks.

Each check derives a quantity from its definition and compares it with the thesis' closed form:
V = skw(∂v/∂ε(0)) (1.48) against (1.49)/(A.3)-(A.4); G = D(0) + wI from the dissipation
(1.62)-(1.65) against (1.70); E_V, E_G (1.86)-(1.87); the circulant V*_u, G*_u (A.88)-(A.89)
and their Fourier eigenvalues (A.103)-(A.104); the wavenumber law (1.88); the smooth and
square waves (1.18)-(1.21), (1.25)-(1.28); the Fang functional used in fang.py.
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from continuation.records import DerivationCheck
from models.crawler import matrices as mx

__all__ = ["velocity_symbolic", "V_symbolic", "G_symbolic", "derivation_checks"]

ell, p, w = sp.symbols("ell p w", positive=True)


def velocity_symbolic(N: int, eps):
    """v(ε) of (1.36) in sympy, for a list of N symbols ``eps``."""
    weights = [(1 + e) ** (1 - p) for e in eps]
    total = sum(weights)
    return [-ell / 2 * (weights[n] + 2 * sum(weights[n + 1:])) / total for n in range(N)]


def V_symbolic(N: int) -> sp.Matrix:
    """skw(∂v/∂ε at 0) (1.48), symbolic in ℓ, p."""
    eps = sp.symbols(f"e1:{N + 1}")
    v = velocity_symbolic(N, eps)
    # at ε = 0 the weights (1 + ε)^{1−p} are 1 and the entries polynomials in ℓ, p: a plain
    # replacement and expansion give them (``subs`` and ``cancel`` cost 6x more, same entries)
    zero = {e: 0 for e in eps}
    Jac0 = sp.Matrix(N, N, lambda i, j: sp.expand(sp.diff(v[i], eps[j]).xreplace(zero)))
    return ((Jac0 - Jac0.T) / 2).applyfunc(sp.expand), Jac0


def G_symbolic(N: int) -> sp.Matrix:
    """D(0) + w I from d1 = ∫_0^L (1+ε)^{1-p} ṡ² dS at ε = 0 (A.55)-(A.59), symbolic in ℓ, w."""
    ed = sp.symbols(f"d1:{N + 1}")
    x = sp.symbols("x")
    v0 = [-ell / 2 * (1 + 2 * (N - 1 - n)) / N for n in range(N)]      # v(0), (A.72)
    s0_dot = sum(v0[n] * ed[n] for n in range(N))
    d1 = 0
    for n in range(N):
        s_dot = s0_dot + ell * sum(ed[:n]) + x * ed[n]
        # ∫_0^ℓ of a polynomial in x: its antiderivative (zero at 0) at ℓ
        d1 += sp.Poly(s_dot**2, x).integrate().eval(ell)
    H = sp.hessian(sp.expand(d1), ed) / 2
    return (H + w * sp.eye(N)).applyfunc(sp.expand)


def _closed_V(N):
    return sp.Matrix(N, N, lambda i, j: ell * (p - 1) * (N + i - j) / (2 * N**2) if i < j
                     else (-ell * (p - 1) * (N + j - i) / (2 * N**2) if i > j else 0))


def _closed_vjac(N):
    # (A.3), 1-based i, j
    def entry(i, j):
        i, j = i + 1, j + 1
        if i < j:
            return ell * (p - 1) * (2 * i - 1) / (2 * N**2)
        if i == j:
            return ell * (p - 1) * (2 * i - N - 1) / (2 * N**2)
        return ell * (p - 1) * (2 * i - 2 * N - 1) / (2 * N**2)
    return sp.Matrix(N, N, entry)


def _closed_G(N):
    def entry(i, j):
        i, j = i + 1, j + 1
        if i < j:
            return ell**3 / (4 * N) * (2 * i - 1) * (2 * (N - j) + 1)
        if i > j:
            return ell**3 / (4 * N) * (2 * j - 1) * (2 * (N - i) + 1)
        return ell**3 / (12 * N) * (4 * N * (3 * i - 2) - 3 * (2 * i - 1) ** 2) + w
    return sp.Matrix(N, N, entry)


def _J(N, periodic=False):
    J = sp.zeros(N, N)
    for i in range(N):
        J[i, i] = 1 / ell
        if i > 0:
            J[i, i - 1] = -1 / ell
    if periodic:
        J[0, N - 1] += -1 / ell
    return J


def _is_zero(M) -> bool:
    """Every entry of M is 0.  The entries are rational functions of ℓ, p, w (at ε = 0 the
    powers (1 + ε)^{1−p} are 1), for which ``cancel`` (numerator and denominator coprime,
    expanded) is a canonical form: zero exactly when the entry is.  Most are polynomials in
    ℓ, 1/ℓ, p, w, whose expansion is already canonical (and much cheaper): an entry that
    expands to 0 is 0, any other is decided by ``cancel``."""
    return all(_zero(e) for e in M)


def _zero(e) -> bool:
    """The entry ``e`` is identically 0 (see :func:`_is_zero`)."""
    return sp.expand(e) == 0 or sp.cancel(e) == 0


def _check_matrices(n_max: int) -> list[DerivationCheck]:
    out = []
    okV, okA, okG, okE, okC = True, True, True, True, True
    for N in range(1, n_max + 1):
        V, Jac0 = V_symbolic(N)
        okA &= _is_zero(Jac0 - _closed_vjac(N))
        okV &= _is_zero(V - _closed_V(N))
        G = G_symbolic(N)
        okG &= _is_zero(G - _closed_G(N))
        J, Jp = _J(N), _J(N, True)
        EV = (J.T * V * J - Jp.T * V * Jp).applyfunc(sp.expand)
        EG = (J.T * G * J - Jp.T * G * Jp).applyfunc(sp.expand)
        if N >= 2:
            EVc = sp.zeros(N, N)
            EVc[0, N - 1], EVc[N - 1, 0] = N - 1, 1 - N
            for i in range(1, N - 1):
                EVc[i, N - 1], EVc[N - 1, i] = -1, 1
            EVc = EVc * (p - 1) / (2 * N**2 * ell)
            a = 2 * ell * (3 - N) + 12 * N * w / ell**2
            b = ell * (9 - 4 * N) - 12 * N * w / ell**2
            EGc = sp.zeros(N, N)
            EGc[0, N - 1] = EGc[N - 1, 0] = a
            for i in range(1, N - 1):
                EGc[i, N - 1] = EGc[N - 1, i] = 6 * ell
            EGc[N - 1, N - 1] = b
            EGc = EGc / (12 * N)
            okE &= _is_zero(EV - EVc) and _is_zero(EG - EGc)
        if N >= 3:
            Vu, Gu = (Jp.T * V * Jp), (Jp.T * G * Jp)
            L = N * ell
            for i in range(N):
                for j in range(N):
                    d = (j - i) % N
                    vu = (p - 1) / (2 * L) if d == 1 else (-(p - 1) / (2 * L) if d == N - 1 else 0)
                    if d == 0:
                        gu = (2 * N - 3) * ell / (3 * N) + 2 * w / ell**2
                    elif d in (1, N - 1):
                        gu = (N - 6) * ell / (6 * N) - w / ell**2
                    else:
                        gu = -ell / N
                    okC &= _zero(Vu[i, j] - vu) and _zero(Gu[i, j] - gu)
    rng = f"N = 1..{n_max}, symbolic in ell, p, w"
    out.append(DerivationCheck("v_eps(0)", "∂v_i/∂ε_j at ε = 0 from (1.36) equals (A.3)", okA,
                               rng + "; (A.2) as printed is garbled, derived directly", "A.2-A.3"))
    out.append(DerivationCheck("V", "skw(∂v/∂ε(0)) from (1.36) equals (1.49)/(A.4)", okV, rng,
                               "1.48-1.49, A.4"))
    out.append(DerivationCheck("G", "D(0) + wI from d1 = ∫(1+ε)^{1-p} ṡ² dS equals (1.70)/(A.81)",
                               okG, rng + "; D(0) independent of p", "1.62-1.65, 1.70, A.55-A.81"))
    out.append(DerivationCheck(
        "E_V, E_G", "JᵀVJ − J_pᵀVJ_p and JᵀGJ − J_pᵀGJ_p equal (1.87)", okE,
        f"N = 2..{n_max}; J_p has prefactor 1/ℓ as in (A.87), not 1/L as printed in (1.83); "
        "(1.87) is consistent only at ℓ = 1: the general prefactors are (p−1)/(2N²ℓ) for E_V "
        "and 6ℓ, a = 2ℓ(3−N)+12Nw/ℓ², b = ℓ(9−4N)−12Nw/ℓ² for E_G; the corner b is missing "
        "from the printed matrix", "1.83, 1.86-1.87, A.87"))
    out.append(DerivationCheck(
        "V*_u, G*_u", "J_pᵀVJ_p and J_pᵀGJ_p are circulant with entries (A.88)-(A.89)", okC,
        f"N = 3..{n_max}; (A.89) read with diagonal (2N−3)ℓ/(3N)+2w/ℓ², cyclic first "
        "off-diagonals (N−6)ℓ/(6N)−w/ℓ², others −ℓ/N (the printed case labels are garbled)",
        "1.84, A.88-A.89"))
    return out


def _check_structure(n_max: int) -> list[DerivationCheck]:
    ok_t = ok_s = ok_b = True
    for N in range(1, n_max + 1):
        V = mx.V_from_definition(N, 3.0, 1.0)
        G = mx.G_from_definition(N, 0.7, 1.0)
        ok_t &= mx.is_toeplitz(V)
        ok_s &= mx.is_skew_centrosymmetric(V)
        ok_b &= mx.is_bisymmetric(G)
    return [DerivationCheck("V structure", "V is skew-symmetric Toeplitz and skew-centrosymmetric",
                            ok_t and ok_s, f"numerical, N = 1..{n_max}", "A.5-A.6"),
            DerivationCheck("G structure", "G is bisymmetric (hence centrosymmetric)", ok_b,
                            f"numerical, N = 1..{n_max}", "A.82-A.85")]


def _check_numeric(n_max: int = 12) -> DerivationCheck:
    worst = 0.0
    for N in range(1, n_max + 1):
        for pp, ww, ll in ((100.0, 1.0, 1.0), (0.0, 10.0, 1.0), (2.5, 0.3, 0.6)):
            worst = max(worst,
                        np.abs(mx.V_from_definition(N, pp, ll) - mx.V_closed(N, pp, ll)).max(),
                        np.abs(mx.G_from_definition(N, ww, ll) - mx.G_closed(N, ww, ll)).max(),
                        np.abs(mx.E_V_from_definition(N, pp, ll) - mx.E_V_closed(N, pp, ll)).max(),
                        np.abs(mx.E_G_from_definition(N, ww, ll) - mx.E_G_closed(N, ww, ll)).max())
    return DerivationCheck("V, G, E_V, E_G numerically",
                           "complex-step Jacobian and assembled dissipation equal the closed forms",
                           worst < 1e-10, f"N = 1..{n_max}, max abs difference {worst:.1e}",
                           "1.49, 1.70, 1.87")


def _check_fourier() -> list[DerivationCheck]:
    N, j = sp.symbols("N j", positive=True, integer=True)
    th = sp.symbols("theta", real=True)
    L = N * ell
    # first rows of V*_u and G*_u: positions 0, 1, N-1 and the rest
    v1 = (p - 1) / (2 * L)
    g0 = (2 * N - 3) * ell / (3 * N) + 2 * w / ell**2
    g1 = (N - 6) * ell / (6 * N) - w / ell**2
    gr = -ell / N
    z = sp.exp(sp.I * th)
    v_sym = v1 * (z - 1 / z)
    # Σ_{k=3}^{N-1} z^{k-1} = (Σ_{all} − 1 − z − z^{N-1}) with Σ_all = 0 for θ = 2π(j−1)/N ≠ 0
    g_sym = g0 + g1 * (z + 1 / z) + gr * (0 - 1 - z - 1 / z)
    v_ok = sp.simplify(sp.expand_complex(v_sym - sp.I * (p - 1) / L * sp.sin(th))) == 0
    g_target = 2 * (ell / 3 + w / ell**2 + (ell / 6 - w / ell**2) * sp.cos(th))
    g_ok = sp.simplify(sp.expand_complex(g_sym - g_target).rewrite(sp.cos)) == 0
    # wavenumber law: stationary point of sin θ/(a + b cos θ)
    a, b = ell / 3 + w / ell**2, ell / 6 - w / ell**2
    f = sp.sin(th) / (a + b * sp.cos(th))
    num = sp.simplify(sp.numer(sp.together(sp.diff(f, th))))
    cos_star = sp.Rational(1, 2) * (6 * w - ell**3) / (3 * w + ell**3)
    law_ok = sp.simplify(num.subs(sp.sin(th) ** 2, 1 - sp.cos(th) ** 2).subs(sp.cos(th), cos_star)) == 0
    lim_inf = sp.limit(cos_star, w, sp.oo) == 1
    lim_0 = sp.simplify(cos_star.subs(w, 0) + sp.Rational(1, 2)) == 0
    return [DerivationCheck("Fourier eigenvalues",
                            "v_j = i(p−1)/L sin θ_j, g_j = 2[ℓ/3 + w/ℓ² + (ℓ/6 − w/ℓ²) cos θ_j]",
                            bool(v_ok and g_ok), "θ_j = 2π(j−1)/N ≠ 0, from the circulant rows",
                            "A.103-A.104"),
            DerivationCheck("wavenumber law",
                            "d/dθ[sin θ/(a+b cos θ)] = 0 at cos θ = ½(6w−ℓ³)/(3w+ℓ³)",
                            bool(law_ok and lim_inf and lim_0),
                            "cos θ → 1 as w → ∞ (k → 1 as the integer optimum), cos θ = −1/2 at w = 0 "
                            "(k ≈ N/3)", "1.88, A.111-A.112")]


def _check_waves() -> list[DerivationCheck]:
    S, t, Z, L, c, e0, d, xi = sp.symbols("S t Z L c epsilon_0 delta xi", positive=True)
    eps = e0 * sp.cos(2 * sp.pi / L * (Z - c * t))
    chi = S + sp.integrate(eps, (Z, 0, S), manual=True)
    chi_closed = S + e0 * L / (2 * sp.pi) * (sp.sin(2 * sp.pi / L * (S - c * t))
                                             + sp.sin(2 * sp.pi * c * t / L))
    ok_chi = sp.simplify(sp.expand_trig(chi - chi_closed)) == 0
    chi_dot = sp.diff(chi, t)
    travel = -c * (eps.subs(Z, S) - eps.subs(Z, 0))
    ok_travel = sp.simplify(sp.expand_trig(chi_dot - travel)) == 0
    # p = 0: s0 dot = −∫(1+ε)χ̇/∫(1+ε)
    num = sp.integrate(sp.expand((1 + eps.subs(Z, S)) * chi_dot), (S, 0, L))
    den = sp.integrate(1 + eps.subs(Z, S), (S, 0, L), manual=True)
    s0dot = sp.simplify(-num / den)
    s0_closed = -e0 * L / (2 * sp.pi) * sp.sin(2 * sp.pi * c * t / L) + e0**2 * c * t / 2
    ok_121 = sp.simplify(sp.expand_trig(s0dot - sp.diff(s0_closed, t))) == 0
    # square wave speeds: phase τ = ct mod L ≤ L − ξ: χ̇ = −2δc on a length ξ where ε = δ
    P = sp.symbols("p", nonnegative=True)
    wp, wm = (1 + d) ** (1 - P), (1 - d) ** (1 - P)
    den = wp * xi + wm * (L - xi)
    A = -(wp * (-2 * d * c) * xi) / den
    B = -(wm * (2 * d * c) * (L - xi)) / den
    A_thesis = 2 * d * c * wp * xi / den
    B_thesis = 2 * d * c * wm * (xi - L) / den
    ok_AB = sp.simplify(A - A_thesis) == 0 and sp.simplify(B - B_thesis) == 0
    mean = sp.simplify(((L - xi) / c * A + xi / c * B).subs(P, 1))
    # Fang functional for ε_n = a sin(ωt + η_n), N = 3 generic V
    a_, om, T = sp.symbols("a omega T", positive=True)
    etas = sp.symbols("eta1:4", real=True)
    Vs = sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"V{min(i, j)}{max(i, j)}") * (1 if i < j else -1)
                   if i != j else 0)
    tt = sp.symbols("tt", real=True)
    ep = sp.Matrix([a_ * sp.sin(2 * sp.pi * tt / T + e) for e in etas])
    integrand = (ep.diff(tt).T * Vs * ep)[0]
    val = sp.integrate(sp.expand(sp.expand_trig(integrand)), (tt, 0, T))
    target = 2 * sp.pi * a_**2 * sum(Vs[i, j] * sp.sin(etas[j] - etas[i])
                                     for i in range(3) for j in range(i + 1, 3))
    ok_fang = sp.simplify(sp.expand_trig(val - target)) == 0
    return [DerivationCheck("smooth wave χ", "∫_0^S (1+ε) dZ equals (1.18)", bool(ok_chi), "", "1.18"),
            DerivationCheck("traveling-wave χ̇", "χ̇ = −c[ε(S,t) − ε(0,t)] for ε = f(S − ct)",
                            bool(ok_travel), "used for both waves", "1.13, 1.18, 1.25"),
            DerivationCheck("smooth wave, p = 0", "(1.11) with (1.16) integrates to (1.21)",
                            bool(ok_121), "", "1.19-1.21"),
            DerivationCheck("square wave speeds", "(1.11) with (1.25) gives A(p), B(p) of (1.27)-(1.28)",
                            bool(ok_AB and mean == 0), "αA + (β−α)B = 0 at p = 1 (no drift)",
                            "1.25-1.29"),
            DerivationCheck("Fang functional", "∫ε̇·Vε dt = 2πa² Σ_{j<k} V_jk sin(η_k − η_j)",
                            bool(ok_fang), "N = 3 symbolic V; used by fang.optimise_phases", "1.92")]


def derivation_checks(n_symbolic: int = 5, n_numeric: int = 12) -> list[DerivationCheck]:
    """All chapter-1 derivation checks (``motility derive crawler``)."""
    return (_check_matrices(n_symbolic) + _check_structure(n_numeric) + [_check_numeric(n_numeric)]
            + _check_fourier() + _check_waves())
