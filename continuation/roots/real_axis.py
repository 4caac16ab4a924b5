"""Real roots of a characteristic function on a real interval: sign changes refined by Newton.

The box search (:mod:`continuation.roots.box`) needs a contour on which Δ is analytic and
non-zero.  Functions with essential singularities on the real axis (the rods' Airy determinants
(3.35), (3.60) at ω̂ = 0 and ω̂ = −τr/τm) keep their boxes off the axis, and their real roots are
found here instead: Δ is real on the real axis for real parameters, so a simple real root is a
sign change of Re Δ on a grid that keeps a gap from each singular point.
"""
from __future__ import annotations

import numpy as np

from continuation.equation.characteristic import array_form
from continuation.errors import NumericalFailure
from continuation.roots.newton import newton

#: relative size of Im Δ on the real axis above which Δ is taken as not real there
REAL_TOLERANCE = 1e-8


def real_roots(fn, lo: float, hi: float, *, n: int = 200, gap: float = 0.02,
               tol: float = 1e-13, max_iter: int = 30, above: float | None = None) -> list[float]:
    """Simple real roots of ``fn`` in [lo, hi], largest first.

    Parameters
    ----------
    fn : BoundCharacteristic
        Δ(ω) at fixed parameters, with ``f``, ``df`` and ``singular_points()``.
    lo, hi : float
        The real interval searched (lo < hi).
    n : int
        Grid points; a root pair closer than (hi − lo)/n can be missed (an even number of sign
        changes in one cell), which is why this is a scan, not a count.
    gap : float
        Grid points closer than ``gap`` to a real singular point of ``fn`` are skipped.
    tol, max_iter : float, int
        Newton's stopping rule from the secant guess in each sign-change cell (where Newton
        does not settle in the cell, Brent's method on Re Δ there, to ``tol`` relative).
    above : float, optional
        Only the roots above this are wanted (the rightmost root, when a root with this real
        part is already known): the cells of the same grid that lie below it are not sampled,
        so the roots above it are those of the whole scan.

    Raises
    ------
    ValueError
        ``lo >= hi`` or ``n < 2``.
    NumericalFailure
        Δ is not real on the real axis (complex coefficients): a sign-change scan does not
        apply; or a cell's sign change whose root cannot be located (Δ not evaluable there).
    """
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"real interval must have finite lo < hi, got [{lo}, {hi}]")
    if n < 2:
        raise ValueError(f"n must be an integer >= 2, got {n}")
    singular = [z.real for z in fn.singular_points() if abs(z.imag) < 1e-12]
    grid = np.linspace(lo, hi, n)
    if above is not None and above > lo:
        # from the last grid point at or below ``above``: the cells above it are whole
        grid = grid[max(int(np.searchsorted(grid, above, side="right")) - 1, 0):]
    xs = [float(x) for x in grid if all(abs(x - s) >= gap for s in singular)]
    values = _values(fn, xs)
    if any(abs(v.imag) > REAL_TOLERANCE * max(1.0, abs(v)) for v in values if v == v):
        raise NumericalFailure(f"{fn.equation.name}: Δ is not real on the real axis at {fn.values}; "
                               "search a box that contains the real axis instead")
    cell = 2 * (hi - lo) / n
    roots = []
    for (x0, v0), (x1, v1) in zip(zip(xs, values), zip(xs[1:], values[1:])):
        if v0 == v0 and v1 == v1 and v0.real * v1.real < 0 and x1 - x0 < cell:
            guess = x0 - v0.real * (x1 - x0) / (v1.real - v0.real)
            result = newton(fn.f, fn.df, complex(guess), tol=tol, max_iter=max_iter)
            if result.converged and x0 - 1e-9 <= result.omega.real <= x1 + 1e-9 \
                    and abs(result.omega.imag) < 1e-9:
                roots.append(float(result.omega.real))
            else:
                # the sign change holds a root (Re Δ is continuous in the cell) that Newton
                # did not settle on (stalled by rounding, or gone to another root): Brent's
                # method on Re Δ in the cell finds it
                roots.append(_bracketed(fn, x0, x1, tol))
    return sorted(roots, reverse=True)


def _values(fn, xs: list[float]) -> list[complex]:
    """Δ on the grid ``xs``, NaN where it cannot be evaluated: in one call of the model's array
    form where it has one (the same values as ``fn.f``), else point by point."""
    many = array_form(fn)
    if many is not None and xs:
        try:
            return [complex(v) for v in many(np.array(xs, dtype=complex))[0].tolist()]
        except (NumericalFailure, OverflowError, ZeroDivisionError):
            pass   # a point the array form cannot take: each point says what it is, below
    values = []
    for x in xs:
        try:
            values.append(complex(fn.f(complex(x))))
        except (NumericalFailure, OverflowError, ZeroDivisionError):
            values.append(complex("nan"))
    return values


def _bracketed(fn, x0: float, x1: float, tol: float) -> float:
    """The zero of Re Δ in [x0, x1], where it changes sign, by Brent's method.

    Raises
    ------
    NumericalFailure
        Where Δ cannot be evaluated inside the cell: the root is there, but not located."""
    from continuation.roots.brent import brentq
    try:
        return brentq(lambda x: fn.f(complex(x)).real, x0, x1, xtol=tol * max(1.0, abs(x0)))
    except (NumericalFailure, OverflowError, ZeroDivisionError) as exc:
        raise NumericalFailure(f"{fn.equation.name}: Re Δ changes sign in [{x0:.12g}, {x1:.12g}] "
                               f"at {fn.values}, but its root there was not located ({exc})") from None
