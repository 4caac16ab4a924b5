"""The spring-pendulum models: generated characteristic equation, checks, parameters."""
import cmath
import math

import pytest

from models.pendulum.model import Pendulum, PendulumDiscrete, hopf_closed_form


def test_generated_characteristic_equation_is_311_numerically():
    eq = Pendulum(y=0.95, tau1=1.3, tau2=0.02, beta=0.7).characteristic()
    f = eq.bind()
    for w in (0.2 + 1j, -0.5 + 3j):
        expected = (1 - 0.95) * (w * w + 1.3 * w) * cmath.exp(w) + 0.7 * 0.02
        assert abs(f.f(w) - expected) <= 1e-14 * abs(expected)
        h = 1e-6
        numeric = (f.f(w + h) - f.f(w - h)) / (2 * h)
        assert abs(f.df(w) - numeric) < 1e-8
        numeric_y = (f.with_param("y", 0.95 + h).f(w) - f.with_param("y", 0.95 - h).f(w)) / (2 * h)
        assert abs(f.dp("y", w) - numeric_y) < 1e-8


@pytest.mark.parametrize("cls", [Pendulum, PendulumDiscrete])
def test_every_derivation_check_passes(cls):
    checks = cls().derivation_checks()
    assert checks and all(c.passed for c in checks), [c.line() for c in checks if not c.passed]


def test_physical_parameters_map_to_dimensionless_groups():
    m = Pendulum(tau_g="20h", tau_r="12min", tau_m="12min", ell_over_ell_c=0.99)
    assert m.values["tau1"] == pytest.approx(1.0)
    assert m.values["tau2"] == pytest.approx(0.01)
    assert m.values["y"] == pytest.approx(0.9801)
    assert m.characteristic().bind().time_unit() == pytest.approx(720.0)
    m = Pendulum(q=0.01, ell=0.1, B=1e-4)
    assert m.values["y"] == pytest.approx(0.01 * 0.01 / 2e-4)


def test_incomplete_physical_loading_is_refused():
    with pytest.raises(ValueError, match="B: to set y from physical parameters give q, ell and B together"):
        Pendulum(q=0.01, ell=0.1)


def test_published_y_star():
    y_star, xi = hopf_closed_form(1.0, 0.01, 0.8)
    assert round(y_star, 3) == 0.993          # thesis: y* ≈ 0.993
    assert xi * math.tan(xi) == pytest.approx(1.0, rel=1e-14)


def test_rhs_linearisation_matches_characteristic_equation():
    m = Pendulum(y=0.99)
    system = m.rhs()
    f = m.characteristic().bind()
    import numpy as np
    for w in (0.1 + 0.9j, -0.3 + 2j):
        det = np.linalg.det(system.characteristic_matrix(w))
        assert abs(det - f.f(w) * cmath.exp(-w) / (1 - 0.99)) < 1e-12 * abs(det)
