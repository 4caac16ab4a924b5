"""Microgravity model: (3.47), τg* of (3.48) and τ̃g of (3.49)."""
import pytest

from models.rods.micro import RodMicro, tau_g_star, tau_g_tilde


def test_derivation_checks_pass():
    checks = RodMicro().derivation_checks()
    assert all(c.passed for c in checks), [c.line() for c in checks if not c.passed]


def test_published_critical_growth_times():
    # thesis: τg* ≈ 3.52 h, τ̃g ≈ 24.83 h (η = 20, τ̄r = τ̄m = 12 min)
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


def test_tracker_hopf_equals_closed_form_348_to_1e10():
    from continuation.branches.hopf import hopf_points
    (point,) = hopf_points(RodMicro().characteristic(), "tau_g", (3600.0, 50 * 3600.0))
    assert abs(point.value - tau_g_star(20, 720, 720)) <= 1e-10 * point.value
    assert point.crossing == "to_stable"


def test_tracker_merger_equals_closed_form_349():
    from continuation.branches.hopf import merger_points
    (merger,) = merger_points(RodMicro().characteristic(), "tau_g", (3600.0, 50 * 3600.0))
    assert abs(merger.value - tau_g_tilde(20, 720, 720)) <= 1e-10 * merger.value
