"""Shooting route for coefficient-dependent boundary problems (continuation/roots/shooting.py)."""
import math

import pytest
from scipy.optimize import brentq
from scipy.special import jv

from continuation.roots.shooting import confirm_root, shooting_characteristic
from continuation.errors import NumericalFailure


def greenhill():
    # θ'' + ω(1 − s)θ = 0, θ(0) = 0, θ'(1) = 0: first eigenvalue (9/4) j²_{−1/3,1}
    return shooting_characteristic(lambda w: (1.0, 0.0, w), lambda w: (1.0, 0.0),
                                   lambda w: (0.0, 1.0))


def bessel_alpha0():
    j = brentq(lambda x: jv(-1.0 / 3.0, x), 1.0, 3.0, xtol=1e-15)
    return 2.25 * j * j


def test_shooting_root_matches_bessel_closed_form():
    root = greenhill().refine_root(7.0)
    assert abs(root - bessel_alpha0()) < 1e-9 * bessel_alpha0()
    assert abs(root.imag) < 1e-12


def test_constant_coefficient_problem_closed_form():
    # a=1, b=0, c: for c = 0 we use instead Θ'' + bΘ' = 0 with Θ(0)=0 and Θ'(1) + ωΘ(1)=0:
    # Θ = 1 − e^{−bs}; condition b e^{−b} + ω(1 − e^{−b}) = 0 ⇒ ω = −b e^{−b}/(1 − e^{−b}).
    b = 0.7
    sh = shooting_characteristic(lambda w: (1.0, b, 0.0), lambda w: (1.0, 0.0),
                                 lambda w: (w, 1.0))
    exact = -b * math.exp(-b) / (1 - math.exp(-b))
    assert abs(sh.refine_root(0.3) - exact) < 1e-10


def test_confirm_root_raises_on_disagreement():
    with pytest.raises(NumericalFailure, match="disagrees"):
        confirm_root(greenhill(), 7.0, rtol=1e-8)
    assert abs(confirm_root(greenhill(), bessel_alpha0()) - bessel_alpha0()) < 1e-8


def test_derivative_by_differences_of_analytic_function():
    sh = greenhill()
    w = 5.0 + 0.5j
    h = 1e-4
    assert abs(sh.derivative(w) - (sh(w + h) - sh(w - h)) / (2 * h)) < 1e-6


def test_bad_input():
    with pytest.raises(ValueError, match=r"rtol must be in \(0, 1\); got 2"):
        shooting_characteristic(lambda w: (1, 0, w), lambda w: (1, 0), lambda w: (0, 1), rtol=2)
    with pytest.raises(NumericalFailure, match="a\\(omega\\) = 0"):
        shooting_characteristic(lambda w: (0, 0, w), lambda w: (1, 0), lambda w: (0, 1))(1.0)
