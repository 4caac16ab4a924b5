"""Symbolic reduction of a Θ'' + b Θ' + c(1 − s) Θ = 0 to Airy form (sympy).

With p = b/(2a) and any k such that k³ = c/a, the substitution Θ = e^{−p s} φ(x),

    x(s) = (p² − (c/a)(1 − s)) / k²   (affine in s, dx/ds = k),

turns the equation into Airy's equation φ_xx = x φ, so Θ = e^{−ps}[C1 Ai(x) + C2 Bi(x)].

Branch of the fractional powers.  The verification below uses k only through k³ = c/a
(c is *replaced* by a k³), so it holds for each of the three cube roots; the routine
returns the determinant in terms of the symbol ``k`` and, separately, with the principal
root k = (c/a)^{1/3}.  Changing the branch k → e^{2πi/3} k maps x → e^{2πi/3} x; the functions
Ai(e^{2πi/3}x), Bi(e^{2πi/3}x) span the same solution space (Airy's equation is invariant
under x → e^{2πi/3} x), so the boundary determinant is multiplied by the determinant of the
change of basis, a non-vanishing constant (ratio of Wronskians).  Dividing by the Wronskian
of the basis at s = 0 (= k e^{0}/π for Ai, Bi) gives a branch-free normalised determinant,
the one :mod:`models.rods.evaluate` evaluates; its branch independence is also checked
numerically (tests/models/test_rods_evaluate.py).
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp


@dataclass(frozen=True)
class AiryReduction:
    """Result of :func:`reduce_to_airy`.

    ``theta`` is the general solution (in ``s``, constants ``C1``, ``C2``), ``x`` the Airy
    argument, ``k`` the symbol standing for a cube root of c/a, ``determinant`` the 2×2
    boundary determinant (in terms of ``k``, with c = a k³), ``determinant_principal`` the same
    with k = (c/a)^{1/3} (principal root) and ``residual`` the simplified ODE residual
    (zero when the Airy form satisfies the equation).
    """

    theta: sp.Expr
    x: sp.Expr
    k: sp.Symbol
    determinant: sp.Expr
    determinant_principal: sp.Expr
    residual: sp.Expr
    matrix: sp.Matrix

    @property
    def satisfies_ode(self) -> bool:
        return self.residual == 0


def airy_solution(a, b, k, s, C1, C2):
    """Θ = e^{−bs/(2a)}[C1 Ai(x) + C2 Bi(x)] and x(s) for a Θ'' + bΘ' + a k³ (1 − s)Θ = 0."""
    p = b / (2 * a)
    x = (p ** 2 - k ** 3 * (1 - s)) / k ** 2
    return sp.exp(-p * s) * (C1 * sp.airyai(x) + C2 * sp.airybi(x)), x


def _apply_bc(expr, s, point, bc):
    alpha, beta = bc
    return (alpha * expr + beta * sp.diff(expr, s)).subs(s, point)


def reduce_to_airy(a, b, c, bc0, bc1, s: sp.Symbol | None = None,
                   k: sp.Symbol | None = None) -> AiryReduction:
    """Airy form and boundary determinant of a Θ'' + b Θ' + c (1 − s) Θ = 0.

    Parameters
    ----------
    a, b, c : sympy expressions
        Coefficients (may depend on ω or any other symbol); a, c ≠ 0.
    bc0, bc1 : (alpha, beta)
        Linear homogeneous conditions α Θ + β Θ' = 0 at s = 0 and s = 1.
    s, k : sympy Symbol, optional
        The independent variable and the symbol used for a cube root of c/a.

    Returns
    -------
    AiryReduction
        The residual is computed with ``Ai'' = x Ai`` (sympy's derivative rules for
        ``airyai``/``airybi``), after replacing c by a k³.
    """
    s = sp.Symbol("s") if s is None else s
    k = sp.Symbol("k", nonzero=True) if k is None else k
    C1, C2 = sp.symbols("C1 C2")
    a, b, c = sp.sympify(a), sp.sympify(b), sp.sympify(c)
    theta, x = airy_solution(a, b, k, s, C1, C2)
    c_k = a * k ** 3
    residual = a * sp.diff(theta, s, 2) + b * sp.diff(theta, s) + c_k * (1 - s) * theta
    residual = sp.simplify(sp.expand(residual * sp.exp(b * s / (2 * a))))
    basis = [theta.subs({C1: 1, C2: 0}), theta.subs({C1: 0, C2: 1})]
    matrix = sp.Matrix([[_apply_bc(u, s, 0, bc0) for u in basis],
                        [_apply_bc(u, s, 1, bc1) for u in basis]])
    det = sp.expand(matrix.det())
    principal = det.subs(k, sp.root(c / a, 3))
    return AiryReduction(theta=theta, x=x, k=k, determinant=det,
                         determinant_principal=principal, residual=residual, matrix=matrix)


_AIRY = (sp.airyai, sp.airybi, sp.airyaiprime, sp.airybiprime)


def proportionality_factor(expr1, expr2):
    """r with expr1 = r · expr2 when both are bilinear forms in Airy values, else None.

    Airy function values are replaced by independent symbols; the ratio is formed with
    ``sympy.cancel`` and must be free of them (then r contains only exponentials, powers and
    constants, i.e. is non-vanishing where the determinant is defined).
    """
    replacements = {}
    counter = [0]

    def _sym(e):
        key = (e.func, sp.cancel(sp.together(sp.expand(e.args[0]))))
        if key not in replacements:
            counter[0] += 1
            replacements[key] = sp.Symbol(f"_airy{counter[0]}")
        return replacements[key]

    def _replace(expr):
        expr = sp.expand(expr)
        atoms = sorted(expr.atoms(*_AIRY), key=sp.default_sort_key)
        return expr.xreplace({atom: _sym(atom) for atom in atoms})

    e1 = _replace(expr1)
    e2 = _replace(expr2)
    ratio = sp.simplify(sp.cancel(sp.together(e1 / e2)))
    if ratio.free_symbols & set(replacements.values()):
        return None
    if ratio == 0:
        return None
    return ratio
