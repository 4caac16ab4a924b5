"""Brent's method (continuation/roots/brent.py) against closed-form zeros and scipy's brentq."""
from __future__ import annotations

import math

import mpmath
import pytest
from scipy.optimize import brentq as scipy_brentq

from continuation.errors import NumericalFailure
from continuation.roots.brent import brentq

DOTTIE = 0.7390851332151607   # the zero of cos x − x (0.739085133215160641655312087673873…)
with mpmath.workdps(30):       # ξ tan ξ = 1 in (0, π/2): the pendulum's ω̂ at τ1 = 1 (3.10)
    XI = float(mpmath.findroot(lambda x: x * mpmath.tan(x) - 1, 0.86))

CASES = [
    (lambda x: math.cos(x) - x, 0.0, 1.0, DOTTIE),
    (lambda x: x ** 3 - 2.0, 0.0, 3.0, 2.0 ** (1.0 / 3.0)),
    (lambda x: math.exp(x) - 10.0, -5.0, 5.0, math.log(10.0)),
    (lambda x: math.atan(1e6 * (x - 0.123)), -1.0, 1.0, 0.123),     # a step-like zero
    (lambda x: (x - 0.3) ** 3, 0.0, 1.0, 0.3),                       # a triple zero
    (lambda x: math.tan(x) * x - 1.0, 1e-15, math.pi / 2 - 1e-9, XI),
    (lambda x: math.sin(x), 3.0, 4.0, math.pi),
    (lambda x: 1e-300 * (x - 2.5), 0.0, 10.0, 2.5),                  # tiny values, no underflow
]


@pytest.mark.parametrize("f, a, b, zero", CASES)
def test_zero_within_the_tolerance_asked_for(f, a, b, zero):
    xtol, rtol = 1e-15, 1e-15
    x = brentq(f, a, b, xtol=xtol, rtol=rtol, maxiter=500)
    # the stopping rule places x within xtol + rtol|x| of a sign change; for the triple
    # zero the sign change is where (x − 0.3)³ rounds to 0, a few ulps off 0.3
    slack = 8e-16 if f is CASES[4][0] else 0.0
    assert abs(x - zero) <= xtol + rtol * abs(zero) + 2 * math.ulp(zero) + slack


@pytest.mark.parametrize("f, a, b, zero", [c for c in CASES if c[0] is not CASES[4][0]])
def test_agrees_with_scipy_and_uses_no_more_evaluations(f, a, b, zero):
    counts = []
    for solver in (brentq, scipy_brentq):
        calls = [0]

        def counted(x):
            calls[0] += 1
            return f(x)
        found = solver(counted, a, b, xtol=1e-15, rtol=1e-15, maxiter=500)
        counts.append(calls[0])
        assert abs(found - zero) <= 1e-15 + 1e-15 * abs(zero) + 2 * math.ulp(zero)
    assert counts[0] <= counts[1] + 3
    assert counts[0] <= 60     # superlinear: bisection alone needs ~50 on these brackets


def test_ends_and_reversed_bracket():
    assert brentq(lambda x: x - 1.0, 1.0, 2.0) == 1.0
    assert brentq(lambda x: x - 2.0, 1.0, 2.0) == 2.0
    assert abs(brentq(lambda x: math.cos(x) - x, 1.0, 0.0, xtol=1e-15, rtol=1e-15) - DOTTIE) <= 2e-15


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match=r"f\(a\) and f\(b\) must have opposite signs"):
        brentq(lambda x: x * x + 1.0, -1.0, 1.0)
    with pytest.raises(ValueError, match="xtol must be > 0; got 0"):
        brentq(lambda x: x, -1.0, 1.0, xtol=0)
    with pytest.raises(ValueError, match="rtol must be >= 4 eps"):
        brentq(lambda x: x, -1.0, 1.0, rtol=1e-17)


def test_non_convergence_names_the_knob():
    with pytest.raises(NumericalFailure, match="raise maxiter"):
        brentq(lambda x: (x - 0.3) ** 3, 0.0, 1.0, xtol=1e-15, rtol=1e-15, maxiter=10)
