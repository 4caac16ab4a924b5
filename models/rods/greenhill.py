"""Greenhill's self-buckling constant α0 of a heavy column (thesis (3.36)).

A column clamped at its base and free at its top, of bending stiffness EI and weight q per
unit length, buckles when ``q ℓ³ / (E I)`` reaches α0.  Linearised about the straight
configuration, the angle θ(s) solves

    E I θ'' + q (ℓ − s) θ = 0,   θ(0) = 0 (clamped),   θ'(ℓ) = 0 (torque free),

i.e. in s ↦ s/ℓ:  θ'' + α (1 − s) θ = 0, θ(0) = θ'(1) = 0, and α0 is its first eigenvalue.
Two independent routes are given:

* :func:`alpha0_shooting` — integrate the initial-value problem θ(0) = 0, θ'(0) = 1 with
  ``scipy.integrate.solve_ivp`` at tight tolerance and find the first sign change of θ'(1)
  by Brent's method;
* :func:`alpha0_bessel` — the closed form.  With t = 1 − s the equation is θ_tt + α t θ = 0,
  whose solution regular in θ_t at t = 0 is √t J_{−1/3}((2/3)√α t^{3/2}); θ = 0 at t = 1
  gives (2/3)√α0 = j, the first positive zero of J_{−1/3}, so α0 = (9/4) j².

Both are cached (:func:`functools.lru_cache`); :func:`alpha0` returns the closed form
(accurate to rounding), the shooting value is its check.
"""
from __future__ import annotations

import functools

import mpmath
import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.special import jv

from continuation.errors import NumericalFailure


def _tip_slope(alpha: float, rtol: float = 1e-12, atol: float = 1e-14) -> float:
    """θ'(1) of the solution of θ'' + α(1 − s)θ = 0 with θ(0) = 0, θ'(0) = 1."""
    sol = solve_ivp(lambda s, u: (u[1], -alpha * (1.0 - s) * u[0]), (0.0, 1.0), (0.0, 1.0),
                    method="DOP853", rtol=rtol, atol=atol)
    if not sol.success:
        raise NumericalFailure(f"Greenhill shooting: solve_ivp failed ({sol.message}); "
                               "loosen rtol")
    return float(sol.y[1, -1])


@functools.lru_cache(maxsize=None)
def alpha0_shooting(bracket: tuple[float, float] = (1.0, 20.0)) -> float:
    """First eigenvalue α0 of Greenhill's problem by shooting (thesis (3.36)).

    The bracket is scanned for the first sign change of θ'(1; α); Brent's method then
    converges to ``xtol = 1e-13``.
    """
    grid = np.linspace(bracket[0], bracket[1], 40)
    values = [_tip_slope(a, rtol=1e-8, atol=1e-10) for a in grid]
    for lo, hi, vlo, vhi in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if vlo * vhi < 0:
            return float(brentq(_tip_slope, lo, hi, xtol=1e-13, rtol=1e-15))
    raise NumericalFailure(f"Greenhill shooting: no eigenvalue in bracket {bracket}; widen it")


@functools.lru_cache(maxsize=None)
def alpha0_bessel(dps: int | None = None):
    """α0 = (9/4) j²_{−1/3,1} (closed form; see the module docstring).

    ``dps=None`` returns a float (the zero found by Brent's method on ``scipy.special.jv``
    and polished by mpmath); an integer returns an ``mpmath.mpf`` at that many digits.
    """
    j_double = brentq(lambda x: jv(-1.0 / 3.0, x), 1.0, 3.0, xtol=1e-15)
    digits = 20 if dps is None else int(dps)
    with mpmath.workdps(digits + 10):
        j = mpmath.findroot(lambda x: mpmath.besselj(mpmath.mpf(-1) / 3, x), j_double)
        value = mpmath.mpf(9) / 4 * j ** 2
        if dps is None:
            return float(value)
        return +value


def alpha0() -> float:
    """Greenhill's constant α0 ≈ 7.837 (thesis (3.36)), computed, cached."""
    return alpha0_bessel()
