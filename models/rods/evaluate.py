"""Robust evaluation of the rods' Airy boundary determinant, in double precision and mpmath.

Both rod models (and the separated problem (B.49)) lead to the boundary problem

    a Θ'' + b Θ' + c (1 − s) Θ = 0,   Θ(0) = 0,   a Θ'(1) + b Θ(1) = 0,        (*)

with a, b, c depending on ω (thesis (3.33), (3.58)-(3.59), (B.49)).  With p = b/(2a), g = c/a,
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
before exponentiating, so F is finite whenever it is representable; their difference
ζ1 − ζ0 is formed from x1 − x0 = k without cancellation (:func:`_exponents_double`) and the
rounding of x0 = x1 − k is Taylor-corrected.  A cancellation estimate (rounding of the two
products compared with |F| and with |∂F/∂ω|) decides, in the model evaluators
(:class:`AiryEvaluators`), whether the double value is used: the three cube-root branches
are tried (they rotate x by ±120°, out of the sectors where Ai and Bi both grow), all three
with double exponents first, then with the exponents in 40 digits (:func:`_exponents_mp`),
then mpmath with precision raised by the measured cancellation (the same formulas in Arb
balls where python-flint is installed: a hundred times faster, the ball radius saying when
the precision suffices).  On arrays of ω (the contours of the certified counts) the same
attempts run element by element in numpy (:mod:`models.rods.evaluate_many`), with the
tolerance a winding needs (``WINDING_TOL``, see :meth:`AiryEvaluators.log_f_and_dlog_many`).

At small τg and ℓ/ℓc the principal branch's products reach e^{20000} near ω = 0 and cancel
to |F| ~ e^{3} (on the notched contours of τg = 15 min … 1 h, max log|F| is 9.5 … 63): the
evaluators then go on to another branch, and they also give log F = m + log(mantissa) and
F'/F (``log_f``, ``dlog_f_domega``), which never form F and so stay finite where |F| itself
is beyond double range.
"""
from __future__ import annotations

import cmath
import functools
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
#: the array route (:meth:`AiryEvaluators.log_f_and_dlog_many`, the samples of the windings)
#: trusts a double value whose estimated error is below this fraction of |F|: arg F is then
#: off by at most ~1e-6 rad, where a winding needs each sample's phase to ≪ π/4 (see there)
WINDING_TOL = 1e-6
#: digits of the mpmath fallback
FALLBACK_DPS = 20
_MAX_EXP = 700.0
#: relative error of the computed exponents ζ = (2/3) x^{3/2} per unit of |ζ| (a few ulp): a
#: product's phase and size carry an error of EXPONENT_ULPS·|ζ| once the exponents are large
EXPONENT_ULPS = 4.4e-16
#: relative error of scipy's scaled Airy values per unit of |ζ| at their argument: AMOS's
#: argument reduction leaves the scaled Bi off by ~1.5e-16·|ζ| (measured against 40-digit
#: mpmath for |x| = 10 … 1e6 in every direction; 3e-9 at |ζ| = 2e7), three times that here.
#: Below the scalar route's CANCELLATION_TOL it hardly matters; the array route, which
#: accepts errors up to WINDING_TOL, counts it (else, at ω = 0.011i for τg = 1 h, a branch
#: whose products e^{1.7e7} cancel to e^{-6} would pass with a value e^{1.7e7} off)
AIRY_ZETA_ULPS = 4.4e-16
#: above this |ζ0| + |ζ1| the exponents are evaluated in 40 digits (:func:`_exponents_mp`)
EXACT_EXPONENTS_ABOVE = 50.0


def _cube_root(g: complex) -> complex:
    """A cube root of g: the real one for real g (keeps real problems real), else principal."""
    if g.imag == 0.0:
        return complex(math.copysign(abs(g.real) ** (1.0 / 3.0), g.real))
    return g ** (1.0 / 3.0)


_ROTATIONS = (1.0, cmath.exp(2j * math.pi / 3), cmath.exp(-2j * math.pi / 3))
#: (exact exponents, cube-root branch) in the order the evaluators try them: every branch
#: with double exponents first, the 40-digit exponents (twenty times dearer) only after
_ATTEMPTS = tuple((exact, branch) for exact in (False, True) for branch in (0, 1, 2))


def bracket_partials(psi, dpsi, psi_0, dpsi_0, x1, p, pk, k):
    """(∂G/∂p, ∂G/∂g) of the bracket G = pk Ψ(x1) + Ψ'(x1) (F = π a G), with x1 = p²/k²,
    x0 = x1 − k, k³ = g, from Ψ, Ψ' and their x0-derivatives ``psi_0``, ``dpsi_0``
    (∂Ψ'/∂x1 = x1 Ψ by the Airy equation).  Elementwise: the same formula serves complex
    numbers, numpy arrays, mpmath and arb balls."""
    dpsi_1 = x1 * psi
    x_p = 2 * p / (k * k)                           # ∂x1/∂p = ∂x0/∂p
    x1_k = -2 * p * p / (k * k * k)
    x0_k = x1_k - 1
    G_p = psi / k + pk * (psi_0 + dpsi) * x_p + (dpsi_0 + dpsi_1) * x_p
    G_k = -pk / k * psi + pk * (psi_0 * x0_k + dpsi * x1_k) + dpsi_0 * x0_k + dpsi_1 * x1_k
    return G_p, G_k / (3 * k * k)


def airy_determinant(a: complex, b: complex, c: complex, derivatives: bool = True,
                     branch: int = 0, exact_exponents: bool | None = None):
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
        (use :func:`airy_determinant_scaled`, whose exponent is kept apart, or the mpmath
        evaluator).
    """
    m, F, F_a, F_b, F_c, err = airy_determinant_scaled(a, b, c, derivatives, branch,
                                                       exact_exponents)
    if m > _MAX_EXP:
        raise NumericalFailure(f"Airy determinant: |F| ~ e^{m:.0f} exceeds double precision "
                               "range; use the mpmath evaluator (f_mp)")
    scale = math.exp(m)
    if not derivatives:
        return F * scale, None, None, None, err * scale
    return F * scale, F_a * scale, F_b * scale, F_c * scale, err * scale


def airy_determinant_scaled(a: complex, b: complex, c: complex, derivatives: bool = True,
                            branch: int = 0, exact_exponents: bool | None = None,
                            value_ulps: float = 0.0):
    """F(a, b, c) = e^m × (mantissa), with the real exponent m kept apart.

    The same computation as :func:`airy_determinant` (the normalised left-hand side of (3.35)
    and (3.60)), but nothing is multiplied by e^m: the mantissas stay in double range for any
    |F| (at small τg and ℓ/ℓc near ω = 0 the principal branch's products, hence e^m, reach
    e^{20000}), so that
    log F = m + log(mantissa) needs F itself never to be formed.

    ``exact_exponents`` chooses how the exponents ζ are formed: ``False`` in double (their
    rounding, a few ulp of |ζ|, is part of ``err``), ``True`` in 40 digits with the Taylor
    correction of x0 (:func:`_exponents_mp`, ~0.5 ms), ``None`` (default) in 40 digits only
    when |ζ0| + |ζ1| > ``EXACT_EXPONENTS_ABOVE``.  The model evaluators take ``False`` first
    and the exact exponents only where the double estimate fails their cancellation test.
    ``value_ulps`` adds the Airy values' own error, ``value_ulps``·(|ζ0| + |ζ1|) relative
    (AIRY_ZETA_ULPS: what the array route of the windings counts; 0 in the scalar route,
    whose tolerance is tight enough for it not to matter).

    Returns
    -------
    tuple
        ``(m, F, F_a, F_b, F_c, err)`` where the true values are e^m times the returned ones
        (partials ``None`` unless ``derivatives``); ``err`` is the rounding estimate on the same
        scale: AIRY_EPS per Airy value plus the rounding of the exponents −ζ0 + |Re ζ1| and
        |Re ζ0| − ζ1 (a few ulp of |ζ|, which matter once |ζ| is large), times the sizes of
        the cancelling products (and ``value_ulps``·|ζ| per Airy value).

    Raises
    ------
    NumericalFailure
        If a or c vanishes (the Airy form degenerates).
    """
    a = complex(a)
    b = complex(b)
    c = complex(c)
    if a == 0 or c == 0:
        raise NumericalFailure("Airy determinant: a = 0 or c = 0, the Airy reduction "
                               "degenerates; use the shooting route (continuation.roots.shooting)")
    p = b / (2.0 * a)
    g = c / a
    k = _cube_root(g) * _ROTATIONS[branch]
    pk = p / k
    x1 = pk * pk       # so that √x1 = ±pk to rounding of the square root (see _bracket_series)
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
    size = abs(zeta0) + abs(zeta1)
    if not math.isfinite(size):
        # |x| ≳ 1e205 (a Newton iterate far out in the left half plane, where e^{−ω} in the
        # coefficients is ~e^{300}): the exponents themselves overflow
        raise NumericalFailure(f"Airy determinant: the Airy exponents overflow at x1 = "
                               f"{x1:.3g} (|F| ~ e^{{{size:g}}}); ω is too far from the "
                               "region the evaluator serves")
    if exact_exponents is None:
        exact_exponents = size > EXACT_EXPONENTS_ABOVE
    # x0 = fl(x1 − k) is off the exact x1 − k by δ0 (exactly representable, TwoSum), and F
    # is as sensitive to that as to the exponents: the values at x0 are Taylor-corrected
    # (Ai'' = x Ai; same scale factor for a function and its derivative in airye), and the
    # exponents below are those of the double x0.
    d0 = complex(_two_sum_error(x1.real, -k.real, x0.real),
                 _two_sum_error(x1.imag, -k.imag, x0.imag))
    if d0 != 0:
        half = 0.5 * d0 * d0
        ai0, aip0 = (ai0 + d0 * aip0 + half * x0 * ai0,
                     aip0 + d0 * x0 * ai0 + half * (ai0 + x0 * aip0))
        bi0, bip0 = (bi0 + d0 * bip0 + half * x0 * bi0,
                     bip0 + d0 * x0 * bi0 + half * (bi0 + x0 * bip0))
    if exact_exponents:
        m, t1, t2 = _exponents_mp(x0, x1)
        rel, common_rel = 2 * AIRY_EPS, 0.0
    else:
        m, t1, t2, rel, common_rel = _exponents_double(x0, x1, k + d0, zeta0, zeta1)
    rel += value_ulps * size
    # Ψ, Ψ' (= ∂Ψ/∂x1) with the common scale e^m removed
    u1 = ai0 * bi1 * t1
    u2 = bi0 * ai1 * t2
    v1 = ai0 * bip1 * t1
    v2 = bi0 * aip1 * t2
    psi = u1 - u2
    dpsi = v1 - v2
    # G = pk Ψ + Ψ' = Ai(x0)·[pk Bi(x1) + Bi'(x1)] − Bi(x0)·[pk Ai(x1) + Ai'(x1)]: at large
    # x1 one bracket cancels to O(1/ζ1) (pk = ±√x1); from the series it does not
    brackets = _bracket_series(x1, zeta1, pk)
    if brackets is None:
        G = pk * psi + dpsi
    else:
        bracket_bi, bracket_ai = brackets
        if bracket_bi is None:
            bracket_bi = pk * bi1 + bip1
        if bracket_ai is None:
            bracket_ai = pk * ai1 + aip1
        G = ai0 * t1 * bracket_bi - bi0 * t2 * bracket_ai
    F = PI * a * G
    err = (rel * PI * abs(a) * (abs(pk) * (abs(u1) + abs(u2)) + abs(v1) + abs(v2))
           + common_rel * abs(F))
    if not derivatives:
        return m, F, None, None, None, err
    psi_0 = (aip0 * bi1 * t1 - bip0 * ai1 * t2)       # ∂Ψ/∂x0
    dpsi_0 = (aip0 * bip1 * t1 - bip0 * aip1 * t2)    # ∂Ψ'/∂x0
    G_p, G_g = bracket_partials(psi, dpsi, psi_0, dpsi_0, x1, p, pk, k)
    F_b = 0.5 * PI * G_p
    F_c = PI * G_g
    F_a = PI * (G - p * G_p - g * G_g)
    return m, F, F_a, F_b, F_c, err


#: |ζ1| from which the cancelling boundary bracket is summed from its asymptotic series
BRACKET_SERIES_ZETA = 40.0
_SQRT_PI = math.sqrt(math.pi)


def _bracket_series(x1: complex, zeta1: complex, pk: complex):
    """The boundary bracket at s = 1 that cancels at large x1, from the asymptotic series.

    With x1 = pk² the boundary operator pk·f + f' applied to Bi(x1) (when pk = −√x1) or to
    Ai(x1) (when pk = +√x1) cancels at leading order: Bi' ≈ √x Bi, Ai' ≈ −√x Ai.  Formed
    from the airye values it loses the digits of |ζ1|; from the series of DLMF 9.7.5-9.7.6
    (u_k, v_k), in the scaling of airye (Ai e^{ζ}, Bi e^{−|Re ζ|}),

        pk·eBi + eBi' = e^{i Im ζ} x^{1/4}/√π · Σ_{k≥1} (v_k − u_k) ζ^{−k}         (pk = −√x),
        pk·eAi + eAi' = x^{1/4}/(2√π) · Σ_{k≥1} (−1)^k (u_k − v_k) ζ^{−k}          (pk = +√x),

    the k = 0 terms cancelling exactly.  Used where the series is accurate in double: |ζ1| ≥
    BRACKET_SERIES_ZETA, |ph x1| < π/3 − 0.1 and Re ζ1 ≥ 20 (Bi's recessive part, e^{−2 Re ζ}
    relative, below rounding), the terms falling below 1e-17 by k = 30.  Returns
    (bracket of Bi or None, bracket of Ai or None), or None where it does not apply."""
    if abs(zeta1) < BRACKET_SERIES_ZETA or zeta1.real < 20.0:
        return None
    if abs(cmath.phase(x1)) >= math.pi / 3 - 0.1:
        return None
    root = cmath.sqrt(x1)
    sign = -1.0 if abs(root + pk) < abs(root - pk) else 1.0
    inv = 1.0 / zeta1
    u = 1.0
    power = 1.0 + 0j
    total = 0j
    for k in range(1, 31):
        u *= (6 * k - 5) * (6 * k - 3) * (6 * k - 1) / ((2 * k - 1) * 216.0 * k)
        v = -u * (6 * k + 1) / (6 * k - 1)
        power *= inv
        term = ((v - u) if sign < 0 else (-1) ** k * (u - v)) * power
        total += term
        if abs(term) < 1e-17 * abs(total):
            break
    else:
        return None
    quarter = x1 ** 0.25
    if sign < 0:   # pk = −√x1: the Bi bracket cancels
        return cmath.exp(1j * zeta1.imag) * quarter / _SQRT_PI * total, None
    return None, quarter / (2.0 * _SQRT_PI) * total


def _exponents_double(x0: complex, x1: complex, x1_minus_x0: complex, zeta0: complex,
                      zeta1: complex):
    """(m, e^{e1 − m}, e^{e2 − m}, rel, common_rel) with e1 = −ζ0 + |Re ζ1|, e2 = |Re ζ0| − ζ1
    in double precision.

    The two products of F differ by the exponent ζ1 − ζ0, a difference of numbers of size
    up to 10^4 (small ℓ/ℓc and τg) whose rounding, ~|ζ|·1e-16, would be the dominant error
    of F.  Where Re ζ0 and Re ζ1 have the same sign it is formed without cancellation from
    x1 − x0 (exact: k plus the TwoSum remainder of x0):

        ζ1 − ζ0 = (2/3) (x1 − x0) (x1 + √x1 √x0 + x0) / (√x1 + √x0),

    and what is left, −i Im ζ0 (and −2 Re ζ0 for negative real parts), is a factor common to
    both products, whose rounding is a relative error of F as a whole (``common_rel``; it
    does not move a root).  ``rel`` is the rounding relative to the size of the products.
    Otherwise (or when √x1 + √x0 cancels, across the cut of the square root) the exponents
    are formed directly and ``rel`` carries a few ulp of |ζ0| + |ζ1|.
    """
    s0, s1 = cmath.sqrt(x0), cmath.sqrt(x1)
    den = s0 + s1
    same_sign = (zeta0.real >= 0) == (zeta1.real >= 0)
    if same_sign and abs(den) >= 0.5 * max(abs(s0), abs(s1)):
        diff = (2.0 / 3.0) * x1_minus_x0 * (x1 + s1 * s0 + x0) / den    # ζ1 − ζ0
        if zeta0.real >= 0:
            common = complex(0.0, -zeta0.imag)
            r1, r2 = diff.real, -diff
        else:
            common = complex(-2.0 * zeta0.real, -zeta0.imag)
            r1, r2 = -diff.real, -diff
        m_rel = max(r1, r2.real)
        phase = cmath.exp(complex(0.0, common.imag))
        t1 = cmath.exp(r1 - m_rel) * phase
        t2 = cmath.exp(r2 - m_rel) * phase
        rel = AIRY_EPS + EXPONENT_ULPS * (abs(diff) + 1.0)
        return common.real + m_rel, t1, t2, rel, EXPONENT_ULPS * (abs(zeta0) + 1.0)
    e1 = -zeta0 + abs(zeta1.real)          # Ai(x0)·Bi(x1)
    e2 = abs(zeta0.real) - zeta1           # Bi(x0)·Ai(x1)
    m = max(e1.real, e2.real)
    return (m, cmath.exp(e1 - m), cmath.exp(e2 - m),
            AIRY_EPS + EXPONENT_ULPS * (abs(zeta0) + abs(zeta1)), 0.0)


def _two_sum_error(a: float, b: float, s: float) -> float:
    """(a + b) − s exactly, for s = fl(a + b) (Knuth's TwoSum)."""
    bb = s - a
    return (a - (s - bb)) + (b - bb)


def _exponents_mp(x0: complex, x1: complex):
    """(m, e^{e1 − m}, e^{e2 − m}) with e1 = −ζ0 + |Re ζ1|, e2 = |Re ζ0| − ζ1 evaluated from the
    double x0, x1 in 40-digit arithmetic, Im reduced mod 2π before rounding: the phases of
    the two products are then good to a few ulp even when |ζ| ~ 1e4 (where the double
    exponents carry an error of ~|ζ|·1e-16, the dominant error of F).  With python-flint
    installed the same 40 digits in ``arb`` (:func:`_exponents_acb`, ten times cheaper)."""
    flint = _flint()
    if flint is not None and cmath.isfinite(x0) and cmath.isfinite(x1):
        return _exponents_acb(flint, x0, x1)
    with mpmath.workdps(40):
        z0, z1 = mpmath.mpc(x0), mpmath.mpc(x1)
        zeta0 = mpmath.mpf(2) / 3 * z0 * mpmath.sqrt(z0)
        zeta1 = mpmath.mpf(2) / 3 * z1 * mpmath.sqrt(z1)
        e1 = -zeta0 + abs(mpmath.re(zeta1))
        e2 = abs(mpmath.re(zeta0)) - zeta1
        m = max(mpmath.re(e1), mpmath.re(e2))
        two_pi = 2 * mpmath.pi
        out = []
        for e in (e1, e2):
            phase = mpmath.im(e) - two_pi * mpmath.nint(mpmath.im(e) / two_pi)
            out.append(cmath.exp(complex(float(mpmath.re(e) - m), float(phase))))
        return float(m), out[0], out[1]


def airy_determinant_mp(a, b, c, derivatives: bool = True, max_tries: int = 8,
                        branch: int | None = None):
    """F(a, b, c) and its partials in mpmath, accurate to the working precision.

    Same formulas as :func:`airy_determinant`; mpmath's exponent range makes scaling
    unnecessary.  The products Ai(x0)Bi(x1), Bi(x0)Ai(x1) can cancel by many digits (both Ai
    and Bi grow where |arg x| > π/3), so the computation is repeated with extra precision
    (the measured cancellation plus guard bits) until the result is good to the working
    precision.  ``branch`` picks the cube root as in :func:`airy_determinant`: F does not
    depend on it, the cancellation does (at τg = 1 h, ℓ/ℓc = 0.5, ω = 0.25i the products
    are ~e^{20270} on branch 0 and ~e^{12} on branch 2, |F| ~ e^{3}); ``None`` takes the
    branch whose products have the smallest exponent max(Re(−ζ0 + |Re ζ1|), Re(|Re ζ0| − ζ1))
    (computed here, without Airy functions).  Returns ``(F, F_a, F_b, F_c)`` rounded to the
    working precision.
    """
    return _airy_determinant_mp_bits(a, b, c, derivatives, max_tries, branch)[0]


def _airy_determinant_mp_bits(a, b, c, derivatives: bool = True, max_tries: int = 8,
                              branch: int | None = None, extra_bits: int = 20):
    """:func:`airy_determinant_mp` starting with ``extra_bits`` guard bits; returns
    ``(values, bits)`` with the guard bits that sufficed (a good start for a nearby ω)."""
    if _flint() is not None:
        if branch is None:
            branch = _least_cancelling_branch_acb(_flint(), a, b, c)
        return _airy_determinant_acb_bits(a, b, c, derivatives, max_tries, branch, extra_bits)
    if branch is None:
        branch = _least_cancelling_branch_mp(a, b, c)
    extra = extra_bits
    for _ in range(max_tries):
        with mpmath.extraprec(extra):
            try:
                values, magnitude = _airy_determinant_mp(a, b, c, derivatives, branch)
            except OverflowError as exc:   # an argument beyond any exponent mpmath can size
                raise NumericalFailure(f"Airy determinant (mpmath): argument out of range "
                                       f"({exc})") from None
            F = values[0]
            loss = (mpmath.log(magnitude / abs(F), 2) if F != 0 else mpmath.inf)
            if loss + 10 <= extra:
                break
            extra = 2 * extra if loss == mpmath.inf else int(loss) + 30
    else:
        raise NumericalFailure(f"Airy determinant (mpmath): cancellation not resolved with "
                               f"{extra} extra bits; raise max_tries")
    return tuple(None if v is None else +v for v in values), extra


@functools.lru_cache(maxsize=1)
def _flint():
    """The python-flint module (the ``certified`` extra), or None: where it is installed the
    working-precision evaluator computes its Airy values in Arb's ball arithmetic, a hundred
    times faster than mpmath's and with a rigorous error radius."""
    try:
        import flint
    except ImportError:
        return None
    return flint


def _to_mpf(x):
    """The midpoint of an ``arb`` as an mpmath number (exact: mantissa and exponent)."""
    mantissa, exponent = x.mid().man_exp()
    return mpmath.mpf((int(mantissa), int(exponent)))


def _to_mpc(z):
    return mpmath.mpc(_to_mpf(z.real), _to_mpf(z.imag))


def _airy_determinant_acb_bits(a, b, c, derivatives, max_tries, branch, extra_bits):
    """:func:`_airy_determinant_mp_bits` in python-flint ``acb`` arithmetic.

    The same formulas as :func:`_airy_determinant_mp` on the mpmath inputs (converted
    exactly), at the working precision plus ``extra_bits``; the ball of F says how many bits
    the cancelling products left, and the precision is raised until F is good to the working
    precision (relative radius below 2^−prec) (:func:`_airy_determinant_balls`).  Returns
    midpoints rounded to the working precision, and the guard bits that sufficed."""
    flint = _flint()
    saved = flint.ctx.prec
    try:
        values, extra = _airy_determinant_balls(flint, a, b, c, derivatives, max_tries, branch,
                                                extra_bits, mpmath.mp.prec)
        out = tuple(None if v is None else _to_mpc(v) for v in values)
    finally:
        flint.ctx.prec = saved
    return tuple(None if v is None else +v for v in out), extra


def _airy_determinant_balls(flint, a, b, c, derivatives, max_tries, branch, extra_bits,
                            target: int):
    """The balls (F, F_a, F_b, F_c) with F good to ``target`` bits, and the guard bits that
    sufficed; leaves ``flint.ctx.prec`` at the precision used (the caller restores it)."""
    extra = int(extra_bits)
    for _ in range(max_tries):
        flint.ctx.prec = target + extra
        values, magnitude = _airy_determinant_acb(flint, a, b, c, derivatives, branch)
        F = values[0]
        accuracy = F.rel_accuracy_bits()
        if accuracy >= target + 2:
            return values, extra
        # bits lost to cancellation: what was asked minus what came out
        lost = target + extra - max(accuracy, 0)
        extra = 2 * extra if accuracy <= 0 and not F.is_finite() else lost + 30
    raise NumericalFailure(f"Airy determinant (ball arithmetic): cancellation not resolved "
                           f"with {extra} extra bits; raise max_tries")


def _airy_determinant_acb(flint, a, b, c, derivatives, branch):
    """:func:`_airy_determinant_mp` with ``acb`` balls at ``flint.ctx.prec`` bits."""
    a, p, g, k, x0, x1 = _arguments_acb(flint, a, b, c, branch)
    ai0, aip0, bi0, bip0 = x0.airy()
    ai1, aip1, bi1, bip1 = x1.airy()
    pk = p / k
    u1, u2, v1, v2 = ai0 * bi1, bi0 * ai1, ai0 * bip1, bi0 * aip1
    magnitude = abs(a) * (abs(pk) * (abs(u1) + abs(u2)) + abs(v1) + abs(v2))
    psi = u1 - u2
    dpsi = v1 - v2
    G = pk * psi + dpsi
    pi = flint.acb.pi()
    F = pi * a * G
    if not derivatives:
        return (F, None, None, None), magnitude
    psi_0 = aip0 * bi1 - bip0 * ai1
    dpsi_0 = aip0 * bip1 - bip0 * aip1
    G_p, G_g = bracket_partials(psi, dpsi, psi_0, dpsi_0, x1, p, pk, k)
    return (F, pi * (G - p * G_p - g * G_g), pi * G_p / 2, pi * G_g), magnitude


def _arguments_mp(a, b, c, branch):
    """(a, p, g, k, x0, x1) in mpmath for the cube-root ``branch`` (0, 1, 2)."""
    a = mpmath.mpmathify(a)
    b = mpmath.mpmathify(b)
    c = mpmath.mpmathify(c)
    if a == 0 or c == 0:
        raise NumericalFailure("Airy determinant (mpmath): a = 0 or c = 0")
    if branch not in (0, 1, 2):
        raise ValueError(f"branch must be 0, 1 or 2; got {branch!r}")
    p = b / (2 * a)
    g = c / a
    if mpmath.im(g) == 0:
        gr = mpmath.re(g)
        k = mpmath.mpc(mpmath.sign(gr) * mpmath.cbrt(abs(gr)))
    else:
        k = g ** (mpmath.mpf(1) / 3)
    if branch:
        k = k * mpmath.expjpi(mpmath.mpf(2 * (1 if branch == 1 else -1)) / 3)
    x1 = p * p / (k * k)
    return a, p, g, k, x1 - k, x1


def _least_cancelling_branch_mp(a, b, c) -> int:
    """The cube-root branch whose Airy products are smallest (least cancellation in F)."""
    def exponent(branch):
        *_, x0, x1 = _arguments_mp(a, b, c, branch)
        zeta0 = 2 * x0 * mpmath.sqrt(x0) / 3
        zeta1 = 2 * x1 * mpmath.sqrt(x1) / 3
        return max(mpmath.re(-zeta0) + abs(mpmath.re(zeta1)),
                   abs(mpmath.re(zeta0)) - mpmath.re(zeta1))
    return min((0, 1, 2), key=exponent)


def _exponents_acb(flint, x0: complex, x1: complex):
    """:func:`_exponents_mp` in ``arb`` at the precision of 40 digits (136 bits)."""
    ctx = flint.ctx
    saved = ctx.prec
    ctx.prec = _EXPONENT_BITS
    try:
        z0, z1 = flint.acb(x0), flint.acb(x1)
        third2 = flint.arb(2) / 3
        zeta0 = third2 * z0 * z0.sqrt()
        zeta1 = third2 * z1 * z1.sqrt()
        e1 = -zeta0 + abs(zeta1.real)
        e2 = abs(zeta0.real) - zeta1
        m = e1.real if e1.real.mid() >= e2.real.mid() else e2.real
        two_pi = 2 * flint.arb.pi()
        out = []
        for e in (e1, e2):
            turns = round(float((e.imag / two_pi).mid()))
            phase = e.imag - two_pi * turns
            out.append(cmath.exp(complex(float((e.real - m).mid()), float(phase.mid()))))
        return float(m.mid()), out[0], out[1]
    finally:
        ctx.prec = saved


#: the bits of mpmath's 40 digits (workdps(40))
_EXPONENT_BITS = mpmath.libmp.dps_to_prec(40)


def _least_cancelling_branch_acb(flint, a, b, c) -> int:
    """:func:`_least_cancelling_branch_mp` in ``acb`` at the working precision."""
    ctx = flint.ctx
    saved = ctx.prec
    ctx.prec = mpmath.mp.prec
    try:
        def exponent(branch):
            *_, x0, x1 = _arguments_acb(flint, a, b, c, branch)
            zeta0 = 2 * x0 * x0.sqrt() / 3
            zeta1 = 2 * x1 * x1.sqrt() / 3
            first = (-zeta0.real + abs(zeta1.real)).mid()
            second = (abs(zeta0.real) - zeta1.real).mid()
            return first if first >= second else second
        return min((0, 1, 2), key=exponent)
    finally:
        ctx.prec = saved


def _arguments_acb(flint, a, b, c, branch):
    """:func:`_arguments_mp` in ``acb`` at ``flint.ctx.prec`` bits (inputs converted exactly
    when the precision holds them)."""
    acb = flint.acb
    a, b, c = acb(mpmath.mpmathify(a)), acb(mpmath.mpmathify(b)), acb(mpmath.mpmathify(c))
    if a.is_zero() or c.is_zero():
        raise NumericalFailure("Airy determinant (ball arithmetic): a = 0 or c = 0")
    if branch not in (0, 1, 2):
        raise ValueError(f"branch must be 0, 1 or 2; got {branch!r}")
    p = b / (2 * a)
    g = c / a
    if g.imag.is_zero():
        gr = g.real
        k = acb(gr.sgn() * abs(gr).root(3))
    else:
        k = g.root(3)        # the principal cube root, as g ** (1/3) in mpmath
    if branch:
        k = k * acb(flint.fmpq(2 if branch == 1 else -2, 3)).exp_pi_i()
    x1 = p * p / (k * k)
    return a, p, g, k, x1 - k, x1


def _airy_determinant_mp(a, b, c, derivatives, branch=0):
    a, p, g, k, x0, x1 = _arguments_mp(a, b, c, branch)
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
    G_p, G_g = bracket_partials(psi, dpsi, psi_0, dpsi_0, x1, p, pk, k)
    return (F, mpmath.pi * (G - p * G_p - g * G_g), mpmath.pi * G_p / 2,
            mpmath.pi * G_g), magnitude


def _branch_exponent(a: complex, b: complex, c: complex, branch: int) -> float:
    """max(Re(−ζ0 + |Re ζ1|), Re(|Re ζ0| − ζ1)): the size of the branch's Airy products,
    without Airy functions (the smaller, the less they cancel)."""
    p = b / (2.0 * a)
    k = _cube_root(c / a) * _ROTATIONS[branch]
    x1 = (p / k) ** 2
    x0 = x1 - k
    zeta0 = (2.0 / 3.0) * x0 * cmath.sqrt(x0)
    zeta1 = (2.0 / 3.0) * x1 * cmath.sqrt(x1)
    return max(-zeta0.real + abs(zeta1.real), abs(zeta0.real) - zeta1.real)


def _least_cancelling_branch_double(a, b, c) -> int | None:
    """The cube-root branch whose Airy products are smallest, from the coefficients rounded
    to double (:func:`_branch_exponent`; a tenth of the cost of the choice in balls), or None
    (then the working-precision evaluator chooses) where they do not fit a double.  Any
    branch gives F to the working precision; this one with the fewest guard bits."""
    try:
        a, b, c = complex(a), complex(b), complex(c)
        sizes = [_branch_exponent(a, b, c, branch) for branch in (0, 1, 2)]
    except (ArithmeticError, ValueError):
        return None
    if not all(math.isfinite(v) for v in sizes):
        return None
    return min((0, 1, 2), key=sizes.__getitem__)


#: principal-branch products up to e^{this} are taken first without comparing branches
SMALL_PRODUCTS = 5.0


def _attempts(a: complex, b: complex, c: complex):
    """(exact exponents, branch) in the order of :data:`_ATTEMPTS`, except that when the
    principal branch's products exceed e^{SMALL_PRODUCTS} the branches are tried in the order
    of their products' size, smallest first: the least cancellation, hence the most accurate
    value (at small ℓ/ℓc and τg the principal branch cancels from e^{4000}; in rod-pg's left
    half plane from e^{11} to an error of 1e-10 where another branch gives 1e-15)."""
    if a == 0 or c == 0:
        return _ATTEMPTS
    first = _branch_exponent(a, b, c, 0)
    if first <= SMALL_PRODUCTS:
        return _ATTEMPTS
    sizes = (first, _branch_exponent(a, b, c, 1), _branch_exponent(a, b, c, 2))
    order = sorted((0, 1, 2), key=sizes.__getitem__)
    return tuple((exact, branch) for exact in (False, True) for branch in order)


def robust_partials(a: complex, b: complex, c: complex):
    """(F, F_a, F_b, F_c) from the cube-root branch with the smallest rounding estimate
    relative to the size of the partials (the branch choice of :func:`make_evaluators`), for
    derivatives with respect to parameters.  Raises NumericalFailure when every branch
    cancels below 1e-6 relative accuracy (callers then difference the robust F)."""
    best = None
    for exact, branch in _ATTEMPTS:
        try:
            F, Fa, Fb, Fc, err = airy_determinant(a, b, c, branch=branch,
                                                  exact_exponents=exact)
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


@functools.lru_cache(maxsize=64)
def _mp_params(params: tuple) -> tuple:
    """The float parameters as mpmath numbers (exact: a double fits any precision of 53 bits
    or more, FALLBACK_DPS among them), converted once per parameter point."""
    return tuple(mpmath.mpf(v) for v in params)


def _times_exp(value: complex, m: float) -> complex:
    """value · e^m for m beyond exp's range but a representable product."""
    return cmath.exp(m + cmath.log(value)) if value != 0 else 0j


#: coefficient functions: ``coeff(omega, *params) -> (a, b, c, da, db, dc)`` (d/dω)
Coefficients = Callable[..., tuple]


def exp(omega):
    """e^ω for the coefficient functions: ``cmath.exp`` of a number, ``numpy.exp`` of an array
    (so that one formula serves the scalar route and :meth:`AiryEvaluators.log_f_and_dlog_many`)."""
    if isinstance(omega, np.ndarray):
        return np.exp(omega)
    return cmath.exp(omega)


class AiryEvaluators:
    """The characteristic callables of a rod model, from the coefficient functions of (*).

    One object per model, grouped by arithmetic; every group has a value-and-derivative call
    (F and dF/dω = F_a a' + F_b b' + F_c c' come from the same Airy values):

    - double: :meth:`f_and_df`, :meth:`f`, :meth:`df_domega` in complex128.  The double
      result is used when the estimated rounding error of the cancelling products is below
      ``CANCELLATION_TOL`` relative to |F| or to the Newton scale |F'|(1 + |ω|); each
      cube-root branch is tried with double exponents first and with 40-digit exponents
      (:func:`_exponents_mp`, twenty times dearer) only where the double estimate fails;
      when no branch passes, mpmath at ``FALLBACK_DPS`` digits.
    - mpmath: :meth:`f_and_df_mp`, :meth:`f_mp`, :meth:`df_domega_mp` at the precision of
      the mpmath context in force (:func:`airy_determinant_mp`).
    - log: :meth:`log_f_and_dlog`, :meth:`log_f`, :meth:`dlog_f_domega`: log F = m +
      log(mantissa) (principal log of the mantissa: only increments of Im log F mean
      anything) and F'/F, never forming F, so finite where |F| is beyond double range (small
      τg and ℓ/ℓc near ω = 0).  F itself must pass the cancellation test (strict: arg F is
      what the winding uses); else mpmath, and NumericalFailure when that does not resolve
      it or F = 0 at ω (a root on the evaluation point).

    The last double value is remembered, so ``f(ω)`` followed by ``df_domega(ω)`` (a Newton
    step) costs one evaluation; mpmath and log values are cached (Newton runs repeat from
    the same starts, contours revisit their vertices).

    Parameters
    ----------
    coeff, coeff_mp : callable
        ``coeff(omega, *params) -> (a, b, c, da, db, dc)`` in complex128 and in mpmath.
    """

    def __init__(self, coeff: Coefficients, coeff_mp: Coefficients,
                 coeff_many: Coefficients | None = None):
        self.coeff = coeff
        self.coeff_mp = coeff_mp
        self.coeff_many = coeff_many
        self._last = (None, None)
        self._extra_bits = 20
        self._mp_cached = functools.lru_cache(maxsize=1024)(self._mp_uncached)
        self._log_cached = functools.lru_cache(maxsize=16384)(self._log_uncached)

    # --- double -------------------------------------------------------------------------

    def _scaled(self, omega: complex, params: tuple, strict: bool):
        """(m, F, dF) on the first cube-root branch that passes the cancellation test, else
        None (the caller goes to mpmath).

        ``strict``: F itself must be good to CANCELLATION_TOL (log F, arg F are used); else,
        as for ``f``, an error small against the Newton step |F'|(1 + |ω|) also passes, but
        only with products in double range (m ≤ 700): where the products are e^{10^6} and
        cancel, F' is as much rounding noise as F and says nothing."""
        a, b, c, da, db, dc = self.coeff(omega, *params)
        for exact, branch in _attempts(a, b, c):
            m, F, Fa, Fb, Fc, err = airy_determinant_scaled(a, b, c, branch=branch,
                                                            exact_exponents=exact)
            dF = Fa * da + Fb * db + Fc * dc
            newton = not strict and m <= _MAX_EXP
            size = max(abs(F), abs(dF) * (1.0 + abs(omega))) if newton else abs(F)
            if F != 0 and size > 0 and err <= CANCELLATION_TOL * size:
                return m, F, dF
        return None

    def f_and_df(self, omega, *params) -> tuple[complex, complex]:
        """(F, dF/dω) in complex128 at ``omega`` (dimensionless), parameters positionally."""
        omega = complex(omega)
        key = (omega, params)
        if self._last[0] == key:
            return self._last[1]
        scaled = self._scaled(omega, params, strict=False)
        if scaled is not None and scaled[0] <= _MAX_EXP:
            m, F, dF = scaled
            scale = math.exp(m)
            F, dF = F * scale, dF * scale
        elif scaled is not None:
            m, F, dF = scaled
            size = m + math.log(max(abs(F), abs(dF)))
            if size > _MAX_EXP:
                raise NumericalFailure(f"Airy determinant: |F| ~ e^{size:.0f} exceeds double "
                                       "precision range; use log_f or f_mp")
            F, dF = _times_exp(F, m), _times_exp(dF, m)
        else:
            with mpmath.workdps(FALLBACK_DPS):
                F_mp, dF_mp = self.f_and_df_mp(mpmath.mpc(omega),
                                               *[mpmath.mpf(v) for v in params])
            F, dF = complex(F_mp), complex(dF_mp)
        if not (cmath.isfinite(F) and cmath.isfinite(dF)):
            raise NumericalFailure(f"Airy determinant not finite at omega={omega}; use log_f "
                                   "or f_mp")
        self._last = (key, (F, dF))
        return F, dF

    def f(self, omega, *params) -> complex:
        return self.f_and_df(omega, *params)[0]

    def df_domega(self, omega, *params) -> complex:
        return self.f_and_df(omega, *params)[1]

    # --- mpmath -------------------------------------------------------------------------

    def f_and_df_mp(self, omega, *params, branch=None):
        """(F, dF/dω) in mpmath at the working precision (``branch`` as in
        :func:`airy_determinant_mp`)."""
        return self._mp_cached(omega, params, mpmath.mp.prec, branch)

    def _mp_uncached(self, omega, params, prec, branch):
        a, b, c, da, db, dc = self.coeff_mp(omega, *params)
        if branch is None:
            branch = _least_cancelling_branch_double(a, b, c)
        # start from the guard bits the last evaluation needed (Newton iterates are close)
        (F, Fa, Fb, Fc), self._extra_bits = _airy_determinant_mp_bits(
            a, b, c, branch=branch, extra_bits=min(self._extra_bits, 256))
        return F, Fa * da + Fb * db + Fc * dc

    def f_mp(self, omega, *params):
        # with dF/dω: every caller that steps (Newton) asks for the derivative next, and the
        # derivative costs two Airy values more than F's six
        return self.f_and_df_mp(omega, *params)[0]

    def df_domega_mp(self, omega, *params):
        return self.f_and_df_mp(omega, *params)[1]

    # --- log ----------------------------------------------------------------------------

    def _log_uncached(self, omega: complex, *params):
        scaled = self._scaled(omega, params, strict=True)
        if scaled is None:
            return self._log_mp(omega, params)
        m, F, dF = scaled
        log_F = m + cmath.log(F)
        dlog = dF / F
        if not (cmath.isfinite(log_F) and cmath.isfinite(dlog)):
            raise NumericalFailure(f"log of the Airy determinant not finite at omega={omega}")
        return log_F, dlog

    def _log_mp(self, omega: complex, params: tuple, branch: int | None = None
                ) -> tuple[complex, complex]:
        """(log F, F'/F) from the working-precision evaluator at FALLBACK_DPS digits (in Arb
        balls throughout where python-flint is installed, :meth:`_log_ball`, on the cube-root
        ``branch`` when given: any branch gives F to the precision asked for, the least
        cancelling one at the least cost)."""
        flint = _flint()
        if flint is not None:
            return self._log_ball(flint, omega, params, branch)
        with mpmath.workdps(FALLBACK_DPS):
            F_mp, dF_mp = self.f_and_df_mp(mpmath.mpc(omega), *[mpmath.mpf(v) for v in params])
            if F_mp == 0:
                raise NumericalFailure(f"Airy determinant vanishes at omega={omega} "
                                       "(mpmath); log F is not defined on a root")
            log_F, dlog = complex(mpmath.log(F_mp)), complex(dF_mp / F_mp)
        if not (cmath.isfinite(log_F) and cmath.isfinite(dlog)):
            raise NumericalFailure(f"log of the Airy determinant not finite at omega={omega}")
        return log_F, dlog

    def _log_ball(self, flint, omega: complex, params: tuple, branch: int | None = None
                  ) -> tuple[complex, complex]:
        """:meth:`_log_mp` with F, its partials, dF/dω, log F and F'/F all in ``acb`` (F good
        to the FALLBACK_DPS digits, as there; only the coefficients come from mpmath).
        ``branch`` None: the least cancelling one, chosen in ``acb`` (the array route passes
        the one its double exponents chose, which saves that choice)."""
        saved = flint.ctx.prec
        try:
            with mpmath.workdps(FALLBACK_DPS):
                a, b, c, da, db, dc = self.coeff_mp(mpmath.mpc(omega), *_mp_params(params))
                if branch is None:
                    branch = _least_cancelling_branch_acb(flint, a, b, c)
                (F, Fa, Fb, Fc), self._extra_bits = _airy_determinant_balls(
                    flint, a, b, c, True, 8, branch, min(self._extra_bits, 256), mpmath.mp.prec)
                acb = flint.acb
                dF = (Fa * acb(mpmath.mpmathify(da)) + Fb * acb(mpmath.mpmathify(db))
                      + Fc * acb(mpmath.mpmathify(dc)))
                if F.contains(0):
                    raise NumericalFailure(f"Airy determinant vanishes at omega={omega} "
                                           "(ball arithmetic); log F is not defined on a root")
                log_F, dlog = complex(F.log().mid()), complex((dF / F).mid())
        finally:
            flint.ctx.prec = saved
        if not (cmath.isfinite(log_F) and cmath.isfinite(dlog)):
            raise NumericalFailure(f"log of the Airy determinant not finite at omega={omega}")
        return log_F, dlog

    def log_f_and_dlog(self, omega, *params) -> tuple[complex, complex]:
        """(log F, F'/F) in complex128 (see the class docstring)."""
        return self._log_cached(complex(omega), *[float(v) for v in params])

    def _prepare_many(self, omegas, params):
        """(ω flattened, its shape, float parameters, the coefficients on the array, the
        cube-root branches in order of preference, where the coefficients are finite)."""
        from models.rods.evaluate_many import branch_order
        z = np.asarray(omegas, dtype=complex)
        shape = z.shape
        z = z.ravel()
        params = tuple(float(v) for v in params)
        coefficients = self._coefficients_many(z, params)
        order = branch_order(*coefficients[:3])
        finite = np.logical_and.reduce([np.isfinite(x) for x in coefficients])
        return z, shape, params, coefficients, order, finite

    def log_f_and_dlog_many(self, omegas, *params) -> tuple[np.ndarray, np.ndarray]:
        """(log F, F'/F) at every ω of an array, as :meth:`log_f_and_dlog` element by element.

        The attempts of the strict double route (:meth:`_scaled`: each cube-root branch with
        double exponents, then with 40-digit ones) run on arrays
        (:func:`models.rods.evaluate_many.scaled_many`), each on the elements that no earlier
        attempt passed; the rest go to the working-precision evaluator (NumericalFailure
        where that fails too).

        The array form serves the windings of the certified counts (through
        :func:`continuation.certificates.argument.log_route`), which need arg F of each
        sample to far less than the π/4 a segment may turn (and the errors of the samples
        telescope along a closed contour): a double value passes when its estimated error is
        below ``WINDING_TOL`` |F| (1e-6) rather than the scalar route's ``CANCELLATION_TOL``
        (1e-10).  On the notched contours at τg = 1 h the estimates of the points in between
        are 1e-10 … 5e-7 and their actual errors ~1e-13 (measured against 30 digits); sending
        them to the working precision cost twenty times the rest of the winding.  Values
        agree with the scalar route's to within that tolerance."""
        from models.rods.evaluate_many import scaled_many
        z, shape, params, coefficients, order, finite = self._prepare_many(omegas, params)
        log_F = np.full(z.shape, np.nan, dtype=complex)
        dlog = np.full(z.shape, np.nan, dtype=complex)
        # points where a coefficient or an Airy argument is not finite (ω at or next to the
        # essential singularity) take the scalar route whole: its value or its exception
        odd = np.flatnonzero(~finite)
        pending = np.flatnonzero(finite)
        for exact, j in ((exact, j) for exact in (False, True) for j in range(3)):
            if not len(pending):
                break
            m, F, dF, err, ok = scaled_many(*(x[pending] for x in coefficients),
                                            order[j, pending], exact=exact)
            with np.errstate(all="ignore"):
                size = np.abs(F)
                value, slope = m + np.log(F), dF / F
                good = ((F != 0) & (size > 0) & (err <= WINDING_TOL * size)
                        & np.isfinite(value) & np.isfinite(slope))
            log_F[pending[good]] = value[good]
            dlog[pending[good]] = slope[good]
            odd = np.concatenate([odd, pending[~ok]])
            pending = pending[~good & ok]
        for i in pending.tolist():
            log_F[i], dlog[i] = self._log_mp(complex(z[i]), params, int(order[0, i]))
        for i in sorted(odd.tolist()):
            log_F[i], dlog[i] = self.log_f_and_dlog(complex(z[i]), *params)
        return log_F.reshape(shape), dlog.reshape(shape)

    def f_and_df_many(self, omegas, *params) -> tuple[np.ndarray, np.ndarray]:
        """(F, dF/dω) at every ω of an array, as :meth:`f_and_df` element by element: its
        attempts (each cube-root branch with double exponents, then 40-digit ones; a value
        passes with an estimated error below CANCELLATION_TOL of |F| or of the Newton scale
        |F'|(1 + |ω|)) on arrays (:func:`models.rods.evaluate_many.scaled_many`), each on
        the elements no earlier attempt passed; the rest (and products beyond e^700) take
        the scalar route, with its working-precision fallback and its NumericalFailure.
        For the box searches of many points at once (the notches of the certified counts)."""
        from models.rods.evaluate_many import scaled_many
        z, shape, params, coefficients, order, finite = self._prepare_many(omegas, params)
        F_out = np.full(z.shape, np.nan, dtype=complex)
        dF_out = np.full(z.shape, np.nan, dtype=complex)
        rest = [np.flatnonzero(~finite)]
        pending = np.flatnonzero(finite)
        for exact, j in ((exact, j) for exact in (False, True) for j in range(3)):
            if not len(pending):
                break
            m, F, dF, err, ok = scaled_many(*(x[pending] for x in coefficients),
                                            order[j, pending], exact=exact, value_ulps=0.0)
            with np.errstate(all="ignore"):
                in_range = m <= _MAX_EXP
                size = np.where(in_range, np.maximum(np.abs(F), np.abs(dF) * (1.0 + np.abs(z[pending]))),
                                np.abs(F))
                good = (F != 0) & (size > 0) & (err <= CANCELLATION_TOL * size)
                scale = np.exp(np.where(in_range, m, 0.0))
                value, slope = F * scale, dF * scale
                done = good & in_range & np.isfinite(value) & np.isfinite(slope)
            F_out[pending[done]] = value[done]
            dF_out[pending[done]] = slope[done]
            # beyond e^700, or not finite: the scalar route says what it is
            rest.append(pending[(good & ~done) | ~ok])
            pending = pending[~good & ok]
        rest.append(pending)
        for i in sorted(np.concatenate(rest).tolist()):
            F_out[i], dF_out[i] = self.f_and_df(complex(z[i]), *params)
        return F_out.reshape(shape), dF_out.reshape(shape)

    def _coefficients_many(self, z: np.ndarray, params: tuple) -> tuple:
        """(a, b, c, a', b', c') as complex arrays: the model's array coefficients where it
        has them, else its scalar ones element by element."""
        if self.coeff_many is not None:
            with np.errstate(all="ignore"):   # ω = 0: inf or NaN, resolved by the scalar route
                values = self.coeff_many(z, *params)
            return tuple(np.broadcast_to(np.asarray(v, dtype=complex), z.shape) for v in values)
        rows = [self.coeff(w, *params) for w in z.tolist()]
        return tuple(np.array(column, dtype=complex) for column in zip(*rows)) if rows else \
            tuple(np.empty(0, dtype=complex) for _ in range(6))

    def log_f(self, omega, *params) -> complex:
        return self.log_f_and_dlog(omega, *params)[0]

    def dlog_f_domega(self, omega, *params) -> complex:
        return self.log_f_and_dlog(omega, *params)[1]

    def cache_clear(self) -> None:
        """Forget the remembered values (for timing the evaluation itself)."""
        self._last = (None, None)
        self._mp_cached.cache_clear()
        self._log_cached.cache_clear()


def make_evaluators(coeff: Coefficients, coeff_mp: Coefficients,
                    coeff_many: Coefficients | None = None):
    """``(f, df_domega, f_mp, df_domega_mp, log_f, dlog_f_domega)`` of an :class:`AiryEvaluators`.

    Plain functions for the fields of a characteristic equation; each carries its group's
    value-and-derivative call as ``.both`` (``f.both`` = :meth:`AiryEvaluators.f_and_df`,
    ``f_mp.both``, ``log_f.both``), ``f.many`` and ``log_f.many`` the array calls
    (:meth:`AiryEvaluators.f_and_df_many`, :meth:`AiryEvaluators.log_f_and_dlog_many`) and
    ``log_f.cache_clear``; ``f.evaluators``
    is the object.  ``coeff_many`` (optional) is ``coeff`` on arrays of ω.
    """
    ev = AiryEvaluators(coeff, coeff_mp, coeff_many)

    def f(omega, *params):
        return ev.f_and_df(omega, *params)[0]

    def df_domega(omega, *params):
        return ev.f_and_df(omega, *params)[1]

    def f_mp(omega, *params):
        return ev.f_mp(omega, *params)

    def df_domega_mp(omega, *params):
        return ev.f_and_df_mp(omega, *params)[1]

    def log_f(omega, *params):
        return ev.log_f_and_dlog(omega, *params)[0]

    def dlog_f_domega(omega, *params):
        return ev.log_f_and_dlog(omega, *params)[1]

    f.both = ev.f_and_df
    f.many = ev.f_and_df_many
    f_mp.both = ev.f_and_df_mp
    log_f.both = ev.log_f_and_dlog
    log_f.many = ev.log_f_and_dlog_many
    log_f.cache_clear = ev.cache_clear
    f.evaluators = ev
    return f, df_domega, f_mp, df_domega_mp, log_f, dlog_f_domega
