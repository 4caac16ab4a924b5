"""Roots of a real polynomial in Re ω > 0 by the Routh array (equations without delay).

A characteristic function without delay (a chain-trick system of ODEs) is a polynomial
P(ω) = Σ p_m ω^m, the quasi-polynomial with N = 0, where Pontryagin's criterion (thesis
Theorem B.2.10) has nothing to say.  Routh's theorem: when no element of the first column of
the Routh array vanishes, P has no roots on the imaginary axis and the number of roots with
Re ω > 0 is the number of sign changes along that column.  A vanishing element (a root on the
axis, or roots placed symmetrically about 0) is not resolved here: the criterion refuses.

The array is built in exact rational arithmetic from the (binary, exact) float coefficients,
so its signs carry no rounding error.
"""
from __future__ import annotations

from fractions import Fraction

from continuation.equation.quasipolynomial import QuasiPolynomial
from continuation.errors import NumericalFailure
from continuation.records import Certificate


def routh_array(coefficients) -> list[list[Fraction]]:
    """The Routh array of p_M ω^M + … + p_0, ``coefficients`` highest power first (p_M ≠ 0).

    Raises NumericalFailure when an element of the first column vanishes (singular case)."""
    p = [Fraction(c) for c in coefficients]
    if not p or p[0] == 0:
        raise ValueError("coefficients: the leading coefficient must be nonzero")
    rows = [p[0::2], p[1::2]]
    width = len(rows[0])
    rows = [row + [Fraction(0)] * (width - len(row)) for row in rows]
    degree = len(p) - 1
    while len(rows) < degree + 1:
        upper, lower = rows[-2], rows[-1]
        if lower[0] == 0:
            raise NumericalFailure(
                f"Routh array: a zero in the first column (row {len(rows) - 1}): the polynomial has a "
                "root on the imaginary axis or roots symmetric about 0; the count is not decided here")
        row = [(lower[0] * upper[j + 1] - upper[0] * lower[j + 1]) / lower[0]
               for j in range(width - 1)] + [Fraction(0)]
        rows.append(row)
    if rows[-1][0] == 0:
        raise NumericalFailure("Routh array: a zero in the first column (last row): a root at ω = 0")
    return rows[:degree + 1]


def routh_hurwitz(quasi: QuasiPolynomial) -> Certificate:
    """Number of roots with Re ω > 0 of a quasi-polynomial without delay (N = 0).

    Returns
    -------
    Certificate
        ``method="routh-hurwitz"``, ``proof=True`` (exact arithmetic on the given
        coefficients); the evidence holds the first column.
    """
    if quasi.N != 0:
        raise ValueError(f"{quasi.name}: the Routh-Hurwitz criterion is for polynomials (N = 0); "
                         f"this one has delays (N = {quasi.N})")
    degree = quasi.M
    coefficients = [quasi.coefficients.get((m, 0), 0.0) for m in range(degree, -1, -1)]
    if degree == 0:
        raise ValueError(f"{quasi.name}: a nonzero constant has no roots to count")
    column = [row[0] for row in routh_array(coefficients)]
    changes = sum(1 for a, b in zip(column, column[1:]) if (a > 0) != (b > 0))
    return Certificate(changes, "routh-hurwitz", True,
                       {"degree": degree, "first_column": [float(c) for c in column]})
