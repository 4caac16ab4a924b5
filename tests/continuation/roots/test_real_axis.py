"""Real roots by sign changes on a real interval (continuation.roots.real_axis)."""
import cmath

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


def test_a_newton_run_stalled_by_rounding_in_a_sign_change_cell_still_gives_its_root(monkeypatch):
    """A sign change of Re Δ in a cell holds a root; Newton's iterate that stopped on rounding
    (status "stalled") next to it is that root, not "no root"."""
    calls = {"scalar": 0, "array": 0}
    fn = _lambert_equation(calls).bind()
    plain_newton = real_axis.newton

    def stalled(*args, **kwargs):
        result = plain_newton(*args, **kwargs)
        return NewtonResult(result.omega, "stalled", result.iterations, result.residual,
                            result.derivative, 1e-15)

    monkeypatch.setattr(real_axis, "newton", stalled)
    found = real_roots(fn, -6.0, 1.0)
    assert found == pytest.approx(_reference(), abs=1e-13)
