"""Microgravity model (issue 2): (3.47), τg* of (3.48) and τ̃g of (3.49)."""
import pytest

from models.rod_micro import RodMicro, tau_g_star, tau_g_tilde


def test_derivation_checks_pass():
    checks = RodMicro().derivation_checks()
    assert all(c.passed for c in checks), [c.line() for c in checks if not c.passed]


def test_published_critical_growth_times():
    # seed: τg* ≈ 3.52 h, τ̃g ≈ 24.83 h (η = 20, τ̄r = τ̄m = 12 min)
    assert round(tau_g_star(20, 720, 720) / 3600, 2) == 3.52
    assert round(tau_g_tilde(20, 720, 720) / 3600, 2) == 24.83


def test_characteristic_equation_values():
    f = RodMicro(tau_g="4h").characteristic().bind()
    import cmath
    w = 0.3 + 1.1j
    b = 20 * 720 ** 2 / (720 * 4 * 3600)
    expected = (w * w + w) * cmath.exp(w) + b
    assert abs(f.f(w) - expected) < 1e-14 * abs(expected)
    assert f.time_unit() == 720.0
