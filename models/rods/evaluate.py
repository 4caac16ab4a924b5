"""Robust evaluation of the rods' Airy boundary determinant, in double precision and mpmath.

Both rod models (and the separated problem (B.49)) lead to the boundary problem

    a Θ'' + b Θ' + c (1 − s) Θ = 0,   Θ(0) = 0,   a Θ'(1) + b Θ(1) = 0,        (*)

with a, b, c depending on ω (seed (3.33), (3.58)-(3.59), (B.49)).  With p = b/(2a), g = c/a,
k any cube root of g, x1 = p²/k², x0 = x1 − k, the general solution is
Θ = e^{−ps}[C1 Ai(x0 + k s) + C2 Bi(x0 + k s)] (see :mod:`models.rods.airy_reduction`) and the
solution with Θ(0) = 0, Θ'(0) = 1 is Θ = (π/k) e^{−ps} Ψ(x0 + ks) with
Ψ(x) = Ai(x0)Bi(x) − Bi(x0)Ai(x) (Wronskian W(Ai, Bi) = 1/π).  Applying the second boundary
condition gives the *normalised determinant*

    F(a, b, c) = π a [ (p/k) Ψ(x1) + Ψ'(x1) ] = (π / (2k)) · {b Ψ(x1) + 2 a k Ψ'(x1)}

whose braces are exactly the left-hand side of (3.60) (and of (3.35) for a = 1).  F equals
e^{p} times a Θ'(1) + b Θ(1) of the normalised solution, so it does **not** depend on which
cube root k is taken (the branch of (3.61)'s fractional powers drops out) and it stays finite
as ℓ → 0, where (3.35) has a spurious zero of order y^{1/3}.

Double precision uses the exponentially scaled Airy functions ``scipy.special.airye``
(``airy`` returns nan for Bi at large arguments): each product Ai(x0)Bi(x1), Bi(x0)Ai(x1)
carries the exponent −ζ0 + |Re ζ1| or |Re ζ0| − ζ1 (ζ = (2/3) z^{3/2}), which are combined
before exponentiating, so F is finite whenever it is representable.  A cancellation estimate
(rounding of the two products compared with |F| and with |∂F/∂ω|) triggers an mpmath
fallback in the model evaluators (:func:`make_evaluators`): first the other two cube-root
branches are tried (they rotate x by ±120°, out of the sectors where Ai and Bi both grow),
then mpmath with precision raised by the measured cancellation.
"""
from __future__ import annotations

import cmath
import math
from typing import Callable

import mpmath
import numpy as np
from scipy.special import airye

from continuation.errors import NumericalFailure

PI = math.pi
#: relative rounding assumed for one scaled Airy value from scipy (AMOS) and one product
AIRY_EPS = 4e-15
#: the double result is trusted if its estimated error moves a Newton step by less than this
#: (relative to 1 + |ω|) or is below this fraction of |F|
CANCELLATION_TOL = 1e-10
#: digits of the mpmath fallback
FALLBACK_DPS = 20
_MAX_EXP = 700.0


def _cube_root(g: complex) -> complex:
    """A cube root of g: the real one for real g (keeps real problems real), else principal."""
    if g.imag == 0.0:
        return complex(math.copysign(abs(g.real) ** (1.0 / 3.0), g.real))
    return g ** (1.0 / 3.0)


_ROTATIONS = (1.0, cmath.exp(2j * math.pi / 3), cmath.exp(-2j * math.pi / 3))


def airy_determinant(a: complex, b: complex, c: complex, derivatives: bool = True,
                     branch: int = 0):
    """F(a, b, c) of the module docstring in double precision, with partials and error.

    Parameters
    ----------
    a, b, c : complex
        Coefficients of (*); a ≠ 0, c ≠ 0.
    derivatives : bool
        Also return ∂F/∂a, ∂F/∂b, ∂F/∂c (from Ai'' = x Ai).
    branch : int
        Which cube root k of c/a (0: the real one for real c/a, else principal; 1, 2: times
        e^{±2πi/3}).  F does not depend on it, the rounding error does: where Ai and Bi
        both grow (|arg x| > π/3) the products cancel, and another branch rotates x by
        ±120° (used by :func:`make_evaluators` when the error estimate is too large).

    Returns
    -------
    tuple
        ``(F, F_a, F_b, F_c, err)`` (partials ``None`` if not requested); ``err`` estimates
        the absolute rounding error of F from the sizes of the cancelling products.

    Raises
    ------
    NumericalFailure
        If a or c vanishes (the Airy form degenerates) or |F| exceeds the double range
        (use the mpmath evaluator).
    """
    a = complex(a)
    b = complex(b)
    c = complex(c)
    if a == 0 or c == 0:
        raise NumericalFailure("Airy determinant: a = 0 or c = 0, the Airy reduction "
                               "degenerates; use the shooting route (continuation.bvp)")
    p = b / (2.0 * a)
    g = c / a
    k = _cube_root(g) * _ROTATIONS[branch]
    x1 = p * p / (k * k)
    x0 = x1 - k
    # A signed zero −0.0 in Im x puts cmath's z^{3/2} and AMOS's scaling on opposite sides of
    # the cut of z^{3/2}; adding +0.0 turns −0.0 into +0.0 (both then agree).
    x1 = complex(x1.real, x1.imag + 0.0)
    x0 = complex(x0.real, x0.imag + 0.0)
    ai, aip, bi, bip = airye(np.array((x0, x1)))
    ai0, ai1 = ai.tolist()
    aip0, aip1 = aip.tolist()
    bi0, bi1 = bi.tolist()
    bip0, bip1 = bip.tolist()
    zeta0 = (2.0 / 3.0) * x0 * cmath.sqrt(x0)
    zeta1 = (2.0 / 3.0) * x1 * cmath.sqrt(x1)
    e1 = -zeta0 + abs(zeta1.real)          # Ai(x0)·Bi(x1)
    e2 = abs(zeta0.real) - zeta1           # Bi(x0)·Ai(x1)
    m = max(e1.real, e2.real)
    if m > _MAX_EXP:
        raise NumericalFailure(f"Airy determinant: |F| ~ e^{m:.0f} exceeds double precision "
                               "range; use the mpmath evaluator (f_mp)")
    t1 = cmath.exp(e1 - m)
    t2 = cmath.exp(e2 - m)
    scale = math.exp(m)
    pk = p / k
    # Ψ, Ψ' (= ∂Ψ/∂x1) with the common scale e^m removed
    u1 = ai0 * bi1 * t1
    u2 = bi0 * ai1 * t2
    v1 = ai0 * bip1 * t1
    v2 = bi0 * aip1 * t2
    psi = u1 - u2
    dpsi = v1 - v2
    G = pk * psi + dpsi
    F = PI * a * G * scale
    err = AIRY_EPS * PI * abs(a) * scale * (abs(pk) * (abs(u1) + abs(u2)) + abs(v1) + abs(v2))
    if not derivatives:
        return F, None, None, None, err
    psi_0 = (aip0 * bi1 * t1 - bip0 * ai1 * t2)       # ∂Ψ/∂x0
    dpsi_0 = (aip0 * bip1 * t1 - bip0 * aip1 * t2)    # ∂Ψ'/∂x0
    dpsi_1 = x1 * psi                                 # ∂Ψ'/∂x1 (Airy equation)
    x_p = 2.0 * p / (k * k)                           # ∂x1/∂p = ∂x0/∂p
    x1_k = -2.0 * p * p / (k * k * k)
    x0_k = x1_k - 1.0
    G_p = psi / k + pk * (psi_0 + dpsi) * x_p + (dpsi_0 + dpsi_1) * x_p
    G_k = (-pk / k * psi + pk * (psi_0 * x0_k + dpsi * x1_k)
           + dpsi_0 * x0_k + dpsi_1 * x1_k)
    G_g = G_k / (3.0 * k * k)
    F_b = 0.5 * PI * G_p * scale
    F_c = PI * G_g * scale
    F_a = PI * (G - p * G_p - g * G_g) * scale
    return F, F_a, F_b, F_c, err


def airy_determinant_mp(a, b, c, derivatives: bool = True, max_tries: int = 8):
    """F(a, b, c) and its partials in mpmath, accurate to the working precision.

    Same formulas as :func:`airy_determinant`; mpmath's exponent range makes scaling
    unnecessary.  The products Ai(x0)Bi(x1), Bi(x0)Ai(x1) can cancel by many digits (both Ai
    and Bi grow where |arg x| > π/3), so the computation is repeated with extra precision
    (the measured cancellation plus guard bits) until the result is good to the working
    precision.  Returns ``(F, F_a, F_b, F_c)`` rounded to the working precision.
    """
    target = mpmath.mp.prec
    extra = 20
    for _ in range(max_tries):
        with mpmath.extraprec(extra):
            values, magnitude = _airy_determinant_mp(a, b, c, derivatives)
            F = values[0]
            loss = (mpmath.log(magnitude / abs(F), 2) if F != 0 else mpmath.inf)
            if loss + 10 <= extra:
                break
            extra = 2 * extra if loss == mpmath.inf else int(loss) + 30
    else:
        raise NumericalFailure(f"Airy determinant (mpmath): cancellation not resolved with "
                               f"{extra} extra bits; raise max_tries")
    return tuple(None if v is None else +v for v in values)


def _airy_determinant_mp(a, b, c, derivatives):
    a = mpmath.mpmathify(a)
    b = mpmath.mpmathify(b)
    c = mpmath.mpmathify(c)
    if a == 0 or c == 0:
        raise NumericalFailure("Airy determinant (mpmath): a = 0 or c = 0")
    p = b / (2 * a)
    g = c / a
    if mpmath.im(g) == 0:
        gr = mpmath.re(g)
        k = mpmath.mpc(mpmath.sign(gr) * mpmath.cbrt(abs(gr)))
    else:
        k = g ** (mpmath.mpf(1) / 3)
    x1 = p * p / (k * k)
    x0 = x1 - k
    ai0, bi0 = mpmath.airyai(x0), mpmath.airybi(x0)
    ai1, bi1 = mpmath.airyai(x1), mpmath.airybi(x1)
    aip1, bip1 = mpmath.airyai(x1, derivative=1), mpmath.airybi(x1, derivative=1)
    pk = p / k
    u1, u2, v1, v2 = ai0 * bi1, bi0 * ai1, ai0 * bip1, bi0 * aip1
    magnitude = abs(mpmath.pi * a) * (abs(pk) * (abs(u1) + abs(u2)) + abs(v1) + abs(v2))
    psi = u1 - u2
    dpsi = v1 - v2
    G = pk * psi + dpsi
    F = mpmath.pi * a * G
    if not derivatives:
        return (F, None, None, None), magnitude
    aip0, bip0 = mpmath.airyai(x0, derivative=1), mpmath.airybi(x0, derivative=1)
    psi_0 = aip0 * bi1 - bip0 * ai1
    dpsi_0 = aip0 * bip1 - bip0 * aip1
    dpsi_1 = x1 * psi
    x_p = 2 * p / (k * k)
    x1_k = -2 * p * p / (k * k * k)
    x0_k = x1_k - 1
    G_p = psi / k + pk * (psi_0 + dpsi) * x_p + (dpsi_0 + dpsi_1) * x_p
    G_k = -pk / k * psi + pk * (psi_0 * x0_k + dpsi * x1_k) + dpsi_0 * x0_k + dpsi_1 * x1_k
    G_g = G_k / (3 * k * k)
    return (F, mpmath.pi * (G - p * G_p - g * G_g), mpmath.pi * G_p / 2,
            mpmath.pi * G_g), magnitude


def robust_partials(a: complex, b: complex, c: complex):
    """(F, F_a, F_b, F_c) from the cube-root branch with the smallest rounding estimate
    relative to the size of the partials (the branch choice of :func:`make_evaluators`), for
    derivatives with respect to parameters.  Raises NumericalFailure when every branch
    cancels below 1e-6 relative accuracy (callers then difference the robust F)."""
    best = None
    for branch in (0, 1, 2):
        try:
            F, Fa, Fb, Fc, err = airy_determinant(a, b, c, branch=branch)
        except NumericalFailure:
            continue
        scale = max(abs(F), abs(Fa), abs(Fb), abs(Fc))
        rel = err / scale if scale > 0 else math.inf
        if best is None or rel < best[0]:
            best = (rel, F, Fa, Fb, Fc)
        if rel <= CANCELLATION_TOL:
            break
    if best is None or best[0] > 1e-6:
        raise NumericalFailure("Airy determinant partials cancel on every branch")
    return best[1:]


#: coefficient functions: ``coeff(omega, *params) -> (a, b, c, da, db, dc)`` (d/dω)
Coefficients = Callable[..., tuple]


def make_evaluators(coeff: Coefficients, coeff_mp: Coefficients):
    """Turn coefficient functions of (*) into the four callables of a characteristic equation.

    ``f(omega, *params)`` and ``df_domega`` evaluate F and dF/dω = F_a a' + F_b b' + F_c c'
    in double precision; when the estimated rounding error of the cancelling products is
    larger than ``CANCELLATION_TOL`` relative to both |F| and |F'|(1 + |ω|), they are
    recomputed by mpmath at ``FALLBACK_DPS`` digits.  ``f_mp``/``df_domega_mp`` work at the
    precision of the mpmath context in force.
    """

    def _double(omega, *params):
        omega = complex(omega)
        a, b, c, da, db, dc = coeff(omega, *params)
        for branch in (0, 1, 2):
            F, Fa, Fb, Fc, err = airy_determinant(a, b, c, branch=branch)
            dF = Fa * da + Fb * db + Fc * dc
            ok = err <= CANCELLATION_TOL * max(abs(F), abs(dF) * (1.0 + abs(omega)))
            if ok:
                break
        if not ok:
            with mpmath.workdps(FALLBACK_DPS):
                F_mp, dF_mp = _mp(mpmath.mpc(omega), *[mpmath.mpf(v) for v in params])
            F, dF = complex(F_mp), complex(dF_mp)
        if not (cmath.isfinite(F) and cmath.isfinite(dF)):
            raise NumericalFailure(f"Airy determinant not finite at omega={omega}; use f_mp")
        return F, dF

    def _mp(omega, *params):
        a, b, c, da, db, dc = coeff_mp(omega, *params)
        F, Fa, Fb, Fc = airy_determinant_mp(a, b, c)
        return F, Fa * da + Fb * db + Fc * dc

    def f(omega, *params):
        return _double(omega, *params)[0]

    def df_domega(omega, *params):
        return _double(omega, *params)[1]

    def f_mp(omega, *params):
        a, b, c, *_ = coeff_mp(omega, *params)
        return airy_determinant_mp(a, b, c, derivatives=False)[0]

    def df_domega_mp(omega, *params):
        return _mp(omega, *params)[1]

    f.both = _double
    f_mp.both = _mp
    return f, df_domega, f_mp, df_domega_mp
