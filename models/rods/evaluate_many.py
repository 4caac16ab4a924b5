"""The rods' Airy determinant in double precision over arrays of ω (the contours' samples).

:func:`models.rods.evaluate.airy_determinant_scaled` evaluates F(a, b, c) of
:mod:`models.rods.evaluate` at one point with every cancellation guard; a winding number on
the notched contours of (3.35) and (3.60) needs it at thousands of points, where the Python
arithmetic of one call (~100 µs) costs a hundred times scipy's Airy functions themselves.
:func:`scaled_many` does the same computation on arrays: one ``airye`` call for all x0, one
for all x1, the TwoSum-corrected x0, the exponents without cancellation
(:func:`models.rods.evaluate._exponents_double`, both of its cases), the boundary bracket
from its series where that applies (:func:`_bracket_series`) — every step of the scalar
route, per element.

:meth:`models.rods.evaluate.AiryEvaluators.log_f_and_dlog_many` makes the attempts of the
scalar route in its order (:func:`branch_order`; every branch with double exponents, then
with 40-digit ones), each on the elements that no earlier attempt resolved, and sends those
that none resolves to the working-precision evaluator: the values are those of the scalar
route, to rounding, for every element.
"""
from __future__ import annotations

import numpy as np
from scipy.special import airye

from models.rods import evaluate as scalar

PI = np.pi
_ROTATIONS = np.array(scalar._ROTATIONS)


def _cube_root(g: np.ndarray) -> np.ndarray:
    """:func:`models.rods.evaluate._cube_root` per element: the real cube root for real g,
    else the principal one."""
    real = g.imag == 0.0
    out = np.empty_like(g)
    out[real] = np.cbrt(g.real[real])
    rest = ~real
    out[rest] = g[rest] ** (1.0 / 3.0)
    return out


def _branch_exponent(p: np.ndarray, g: np.ndarray, branch: int) -> np.ndarray:
    """:func:`models.rods.evaluate._branch_exponent` per element (p = b/2a, g = c/a)."""
    k = _cube_root(g) * _ROTATIONS[branch]
    x1 = (p / k) ** 2
    x0 = x1 - k
    zeta0 = (2.0 / 3.0) * x0 * np.sqrt(x0)
    zeta1 = (2.0 / 3.0) * x1 * np.sqrt(x1)
    return np.maximum(-zeta0.real + np.abs(zeta1.real), np.abs(zeta0.real) - zeta1.real)


def branch_order(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The order in which the scalar route tries the cube-root branches
    (:func:`models.rods.evaluate._attempts`), shape (3, n): 0, 1, 2 while the principal
    branch's products stay below e^{SMALL_PRODUCTS}, else by the size of the products
    (stable, as ``sorted``)."""
    with np.errstate(all="ignore"):
        p = b / (2.0 * a)
        g = c / a
        e = np.stack([_branch_exponent(p, g, j) for j in range(3)])
    order = np.argsort(e, axis=0, kind="stable")
    small = (e[0] <= scalar.SMALL_PRODUCTS) | (a == 0) | (c == 0) | np.isnan(e).any(axis=0)
    return np.where(small, np.arange(3)[:, None], order)


def _two_sum_error(a, b, s):
    bb = s - a
    return (a - (s - bb)) + (b - bb)


def _exponents_double(x0, x1, x1_minus_x0, zeta0, zeta1):
    """:func:`models.rods.evaluate._exponents_double` per element, both of its cases."""
    s0, s1 = np.sqrt(x0), np.sqrt(x1)
    den = s0 + s1
    same_sign = (zeta0.real >= 0) == (zeta1.real >= 0)
    direct = ~(same_sign & (np.abs(den) >= 0.5 * np.maximum(np.abs(s0), np.abs(s1))))
    # the case without cancellation: ζ1 − ζ0 from x1 − x0 (its value is unused where direct)
    diff = (2.0 / 3.0) * x1_minus_x0 * (x1 + s1 * s0 + x0) / np.where(direct, 1.0, den)
    positive = zeta0.real >= 0
    common_re = np.where(positive, 0.0, -2.0 * zeta0.real)
    common_im = -zeta0.imag
    r1 = np.where(positive, diff.real, -diff.real)
    r2 = -diff
    m_rel = np.maximum(r1, r2.real)
    phase = np.exp(1j * common_im)
    t1 = np.exp(r1 - m_rel) * phase
    t2 = np.exp(r2 - m_rel) * phase
    rel = scalar.AIRY_EPS + scalar.EXPONENT_ULPS * (np.abs(diff) + 1.0)
    common_rel = scalar.EXPONENT_ULPS * (np.abs(zeta0) + 1.0)
    m = common_re + m_rel
    if np.any(direct):
        e1 = -zeta0 + np.abs(zeta1.real)
        e2 = np.abs(zeta0.real) - zeta1
        m_direct = np.maximum(e1.real, e2.real)
        m = np.where(direct, m_direct, m)
        t1 = np.where(direct, np.exp(e1 - m_direct), t1)
        t2 = np.where(direct, np.exp(e2 - m_direct), t2)
        rel = np.where(direct, scalar.AIRY_EPS + scalar.EXPONENT_ULPS
                       * (np.abs(zeta0) + np.abs(zeta1)), rel)
        common_rel = np.where(direct, 0.0, common_rel)
    return m, t1, t2, rel, common_rel


def _exponents_exact(x0, x1):
    """:func:`models.rods.evaluate._exponents_mp` element by element (40 digits); NaN where
    x0 or x1 is not finite."""
    m = np.full(x0.shape, np.nan)
    t1 = np.full(x0.shape, np.nan, dtype=complex)
    t2 = np.full(x0.shape, np.nan, dtype=complex)
    for i in np.flatnonzero(np.isfinite(x0) & np.isfinite(x1)).tolist():
        m[i], t1[i], t2[i] = scalar._exponents_mp(complex(x0[i]), complex(x1[i]))
    return m, t1, t2, 2 * scalar.AIRY_EPS, 0.0


def _bracket_series(x1, zeta1, pk):
    """:func:`models.rods.evaluate._bracket_series` per element (where it applies, which the
    caller has checked): ``(minus, bracket, summed)`` with ``minus`` where pk = −√x1 (the
    bracket is Bi's, else Ai's) and ``summed`` where the series reached 1e-17 of its sum by
    its 30th term (elsewhere the scalar route does not use it either).  The same terms,
    summed in the same order, as there."""
    root = np.sqrt(x1)
    minus = np.abs(root + pk) < np.abs(root - pk)
    inv = 1.0 / zeta1
    u = 1.0
    power = np.ones_like(x1)
    total = np.zeros_like(x1)
    summed = np.zeros(x1.shape, dtype=bool)
    for k in range(1, 31):
        u *= (6 * k - 5) * (6 * k - 3) * (6 * k - 1) / ((2 * k - 1) * 216.0 * k)
        v = -u * (6 * k + 1) / (6 * k - 1)
        power = power * inv
        term = np.where(minus, v - u, (-1) ** k * (u - v)) * power
        live = ~summed
        total = np.where(live, total + term, total)
        summed |= live & (np.abs(term) < 1e-17 * np.abs(total))
        if summed.all():
            break
    quarter = x1 ** 0.25
    bracket = np.where(minus, np.exp(1j * zeta1.imag) * quarter / scalar._SQRT_PI * total,
                       quarter / (2.0 * scalar._SQRT_PI) * total)
    return minus, bracket, summed


def scaled_many(a, b, c, da, db, dc, branch, exact: bool = False,
                value_ulps: float = scalar.AIRY_ZETA_ULPS):
    """(m, F, dF, err) per element: :func:`models.rods.evaluate.airy_determinant_scaled` on
    the cube-root ``branch`` (an array of 0, 1, 2) with double exponents (``exact=False``) or
    40-digit ones, and dF = F_a a' + F_b b' + F_c c' from the partials (a', b', c' the
    ω-derivatives of the coefficients).  ``err`` also counts the Airy values' own error,
    ``value_ulps``·(|ζ0| + |ζ1|) relative (AIRY_ZETA_ULPS for the windings; 0, as the scalar
    route, whose tolerance is 1e4 times tighter, for :meth:`f_and_df_many
    <models.rods.evaluate.AiryEvaluators.f_and_df_many>`).

    Elements with a = 0 or c = 0 (where the scalar route raises) come out as NaN, like any
    element whose arithmetic overflowed: the caller hands those to the scalar route.  The
    last value returned says where the exponents ζ0, ζ1 were finite (elsewhere the scalar
    route refuses the point)."""
    with np.errstate(all="ignore"):
        degenerate = (a == 0) | (c == 0)
        a = np.where(degenerate, 1.0, a)
        c = np.where(degenerate, 1.0, c)
        p = b / (2.0 * a)
        g = c / a
        k = _cube_root(g) * _ROTATIONS[branch]
        pk = p / k
        x1 = pk * pk
        x0 = x1 - k
        # −0.0 in Im x to +0.0, as the scalar route (the cut of z^{3/2} in cmath and AMOS)
        x1 = x1.real + 1j * (x1.imag + 0.0)
        x0 = x0.real + 1j * (x0.imag + 0.0)
        ai0, aip0, bi0, bip0 = airye(x0)
        ai1, aip1, bi1, bip1 = airye(x1)
        zeta0 = (2.0 / 3.0) * x0 * np.sqrt(x0)
        zeta1 = (2.0 / 3.0) * x1 * np.sqrt(x1)
        d0 = (_two_sum_error(x1.real, -k.real, x0.real)
              + 1j * _two_sum_error(x1.imag, -k.imag, x0.imag))
        shifted = d0 != 0
        if np.any(shifted):
            half = 0.5 * d0 * d0
            ai0, aip0 = (np.where(shifted, ai0 + d0 * aip0 + half * x0 * ai0, ai0),
                         np.where(shifted, aip0 + d0 * x0 * ai0 + half * (ai0 + x0 * aip0), aip0))
            bi0, bip0 = (np.where(shifted, bi0 + d0 * bip0 + half * x0 * bi0, bi0),
                         np.where(shifted, bip0 + d0 * x0 * bi0 + half * (bi0 + x0 * bip0), bip0))
        if exact:
            m, t1, t2, rel, common_rel = _exponents_exact(x0, x1)
        else:
            m, t1, t2, rel, common_rel = _exponents_double(x0, x1, k + d0, zeta0, zeta1)
        # the Airy values' own rounding, which grows with |ζ| (AIRY_ZETA_ULPS; the windings
        # accept estimates up to WINDING_TOL, where leaving it out would pass garbage)
        rel = rel + value_ulps * (np.abs(zeta0) + np.abs(zeta1))
        u1 = ai0 * bi1 * t1
        u2 = bi0 * ai1 * t2
        v1 = ai0 * bip1 * t1
        v2 = bi0 * aip1 * t2
        psi = u1 - u2
        dpsi = v1 - v2
        G = pk * psi + dpsi
        # the boundary bracket that cancels at large x1, from its series
        series = np.flatnonzero((np.abs(zeta1) >= scalar.BRACKET_SERIES_ZETA)
                                & (zeta1.real >= 20.0)
                                & (np.abs(np.angle(x1)) < np.pi / 3 - 0.1))
        if len(series):
            i = series
            minus, bracket, summed = _bracket_series(x1[i], zeta1[i], pk[i])
            bracket_bi = np.where(minus, bracket, pk[i] * bi1[i] + bip1[i])
            bracket_ai = np.where(minus, pk[i] * ai1[i] + aip1[i], bracket)
            G[i] = np.where(summed, ai0[i] * t1[i] * bracket_bi - bi0[i] * t2[i] * bracket_ai,
                            G[i])
        F = PI * a * G
        err = (rel * PI * np.abs(a) * (np.abs(pk) * (np.abs(u1) + np.abs(u2)) + np.abs(v1)
                                       + np.abs(v2))
               + common_rel * np.abs(F))
        psi_0 = aip0 * bi1 * t1 - bip0 * ai1 * t2
        dpsi_0 = aip0 * bip1 * t1 - bip0 * aip1 * t2
        G_p, G_g = scalar.bracket_partials(psi, dpsi, psi_0, dpsi_0, x1, p, pk, k)
        F_b = 0.5 * PI * G_p
        F_c = PI * G_g
        F_a = PI * (G - p * G_p - g * G_g)
        dF = F_a * da + F_b * db + F_c * dc
        F = np.where(degenerate, np.nan, F)
    finite = np.isfinite(np.abs(zeta0) + np.abs(zeta1)) & ~degenerate
    return m, F, dF, err, finite
