"""A real zero of a function that changes sign on an interval: Brent's method.

Brent (1973), *Algorithms for Minimization without Derivatives*, chapter 4: inverse quadratic
interpolation (or the secant step) while it shrinks the bracket fast enough, bisection
otherwise, so that the bracket always holds a sign change and the number of evaluations is
at most about the square of bisection's, and superlinear on smooth functions.

Here rather than :func:`scipy.optimize.brentq` because importing :mod:`scipy.optimize` costs
0.3-0.8 s, more than the whole of ``motility hopf pendulum`` otherwise; the arguments are the
same (``xtol``, ``rtol``, ``maxiter``), and so is the stopping rule: the returned x is within
``xtol + rtol·|x|`` of a sign change of ``f``.
"""
from __future__ import annotations

from typing import Callable

from continuation.errors import NumericalFailure

_EPS = 2.220446049250313e-16


def brentq(f: Callable[[float], float], a: float, b: float, *, xtol: float = 2e-12,
           rtol: float = 4 * _EPS, maxiter: int = 100) -> float:
    """A zero of ``f`` in [a, b], where f(a) and f(b) have opposite signs.

    Parameters
    ----------
    f : callable
        ``f(x) -> float``, continuous on [a, b].
    a, b : float
        The bracket (either order).
    xtol, rtol : float
        The zero is located to within ``xtol + rtol·|x|`` (``xtol > 0``, ``rtol ≥ 4·eps``).
    maxiter : int
        Most iterations (one evaluation of ``f`` each).

    Returns
    -------
    float
        x with a sign change of ``f`` within the tolerance of it (or f(x) == 0).

    Raises
    ------
    ValueError
        If f(a) and f(b) have the same sign, or a tolerance is out of range.
    NumericalFailure
        If ``maxiter`` iterations do not reach the tolerance.
    """
    if not xtol > 0:
        raise ValueError(f"xtol must be > 0; got {xtol}")
    if not rtol >= 4 * _EPS:
        raise ValueError(f"rtol must be >= 4 eps = {4 * _EPS:.3g}; got {rtol}")
    if not maxiter >= 1:
        raise ValueError(f"maxiter must be >= 1; got {maxiter}")
    fa, fb = float(f(a)), float(f(b))
    if fa == 0.0:
        return float(a)
    if fb == 0.0:
        return float(b)
    if (fa > 0) == (fb > 0):
        raise ValueError(f"f(a) and f(b) must have opposite signs; got f({a}) = {fa}, f({b}) = {fb}")
    # b: the best estimate; c: the other end of the bracket (f(b), f(c) of opposite signs);
    # a: the previous b; step, previous_step: the last two steps taken
    c, fc = a, fa
    step = previous_step = b - a
    for _ in range(maxiter):
        if (fb > 0) == (fc > 0):        # the sign change is now between a and b
            c, fc = a, fa
            step = previous_step = b - a
        if abs(fc) < abs(fb):           # keep the smaller residual in b
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 0.5 * (xtol + rtol * abs(b))
        half = 0.5 * (c - b)            # the bisection step
        if fb == 0.0 or abs(half) <= tol:
            return float(b)
        if abs(previous_step) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:                  # two points: the secant step
                p, q = 2.0 * half * s, 1.0 - s
            else:                       # three points: inverse quadratic interpolation
                q, r = fa / fc, fb / fc
                p = s * (2.0 * half * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0:
                q = -q
            else:
                p = -p
            # accept the interpolated step p/q only if it stays well inside the bracket and
            # shrinks faster than the step before last; else bisect
            if 2.0 * p < min(3.0 * half * q - abs(tol * q), abs(previous_step * q)):
                previous_step, step = step, p / q
            else:
                previous_step = step = half
        else:
            previous_step = step = half
        a, fa = b, fb
        b += step if abs(step) > tol else (tol if half > 0 else -tol)
        fb = float(f(b))
    raise NumericalFailure(f"brentq: no convergence to xtol={xtol:g}, rtol={rtol:g} in "
                           f"maxiter={maxiter} iterations on [{min(b, c)}, {max(b, c)}]; "
                           "raise maxiter")


__all__ = ["brentq"]
