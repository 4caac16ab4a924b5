"""Real roots by sign changes on a real interval (continuation.roots.real_axis)."""
import cmath
import dataclasses
import math

import numpy as np
import pytest
from scipy.special import lambertw

from continuation.equation.characteristic import from_callables
from continuation.roots import real_axis
from continuation.roots.newton import NewtonResult
from continuation.roots.real_axis import real_roots

#: ω e^ω + a has the real roots W_0(−a) and W_{−1}(−a) for 0 < a < 1/e
A = 0.2


def _lambert_equation(calls):
    def f(w, a):
        calls["scalar"] += 1
        return w * cmath.exp(w) + a

    def many(z, a):
        calls["array"] += 1
        e = np.exp(z)
        return z * e + a, (1 + z) * e

    f.many = many
    return from_callables(f, lambda w, a: (1 + w) * cmath.exp(w), name="w e^w + a",
                          parameters=("a",), values={"a": A})


def _reference():
    return sorted((float(lambertw(-A, k).real) for k in (0, -1)), reverse=True)


def test_the_grid_is_sampled_by_the_array_form_with_the_roots_of_the_scalar_route(monkeypatch):
    """A model with an array form of Δ (``f.many``, the rods' Airy determinants) has the scan's
    grid evaluated in one call; the roots are Lambert W's, and those of the scan without it."""
    calls = {"scalar": 0, "array": 0}
    fn = _lambert_equation(calls).bind()
    batched = real_roots(fn, -6.0, 1.0)
    assert calls["array"] == 1
    scalar_calls = calls["scalar"]
    monkeypatch.setattr(real_axis, "array_form", lambda fn: None)
    plain = real_roots(fn, -6.0, 1.0)
    assert calls["scalar"] - scalar_calls >= 200    # every grid point, one by one
    assert len(batched) == len(plain) == 2
    for found, scanned, exact in zip(batched, plain, _reference()):
        assert found == pytest.approx(exact, abs=1e-13)
        assert scanned == pytest.approx(exact, abs=1e-13)


@pytest.mark.parametrize("status, shift", [("stalled", 0.0), ("stalled", 1e-7),
                                           ("max_iter", 0.0), ("converged", 0.3)])
def test_a_sign_change_newton_does_not_settle_on_still_gives_its_root(monkeypatch, status, shift):
    """A sign change of Re Δ in a cell holds a root: where Newton from the secant guess
    stalls (by rounding, or with corrections still of 1e-7), runs out of iterations, or
    converges to a root outside the cell, Brent's method in the cell finds it."""
    calls = {"scalar": 0, "array": 0}
    fn = _lambert_equation(calls).bind()
    plain_newton = real_axis.newton

    def unsettled(*args, **kwargs):
        result = plain_newton(*args, **kwargs)
        return NewtonResult(result.omega + shift, status, result.iterations, result.residual,
                            result.derivative, 1e-7 if shift else 1e-15)

    monkeypatch.setattr(real_axis, "newton", unsettled)
    found = real_roots(fn, -6.0, 1.0)
    assert found == pytest.approx(_reference(), abs=1e-12)


def test_a_sign_change_whose_root_cannot_be_evaluated_is_a_failure(monkeypatch):
    """Where Newton does not settle and Δ cannot be evaluated inside the cell, the scan
    says so (NumericalFailure) rather than leaving the root out."""
    from continuation.errors import NumericalFailure
    calls = {"scalar": 0, "array": 0}
    fn = _lambert_equation(calls).bind()
    grid = set(np.linspace(-6.0, 1.0, 200).tolist())
    plain_f = fn.equation.f

    def refusing(w, a):
        if w.real not in grid:
            raise NumericalFailure("not evaluable here")
        return plain_f(w, a)

    refusing.many = plain_f.many
    broken = dataclasses.replace(fn.equation, f=refusing).bind()
    monkeypatch.setattr(real_axis, "newton", lambda *args, **kwargs: NewtonResult(
        args[2], "diverged", 0, math.inf, complex("nan"), math.inf))
    with pytest.raises(NumericalFailure, match="changes sign"):
        real_roots(broken, -6.0, 1.0)


@pytest.mark.parametrize("above", [-6.0, -3.0, float(lambertw(-A, 0).real) - 1e-3, 0.5])
def test_roots_above_a_known_one_are_those_of_the_whole_scan(above):
    """``above`` samples only the grid's cells above it (the rightmost root's search, once a
    root with that real part is known): the roots above it are the whole scan's, the same
    floats, and the cells below are not evaluated."""
    calls = {"scalar": 0, "array": 0}
    fn = _lambert_equation(calls).bind()
    whole = real_roots(fn, -6.0, 1.0)
    sampled = []
    many = fn.equation.f.many
    fn.equation.f.many = lambda z, a: sampled.append(len(z)) or many(z, a)
    part = real_roots(fn, -6.0, 1.0, above=above)
    assert part[:len([x for x in whole if x > above])] == [x for x in whole if x > above]
    assert sampled[0] <= 200 * (1.0 - above) / 7.0 + 2
