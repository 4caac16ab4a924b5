"""The unstable members of the rods' root family, searched in the window's right part only,
are the window's zeros with Re ω̂ > 0 (the whole window searched as the second route)."""
import numpy as np
import pytest

from models.rods import near_zero
from models.rods.gravi import RodGravi
from models.rods.pg import RodPG

HOUR = 3600.0
CASES = [("gravi", 0.5, 1.5), ("gravi", 0.5, 3.0), ("pg", 0.5, 3.7), ("pg", 0.9, 3.8), ("pg", 0.5, 4.5)]


def _bound(case, ell, tau_g_h):
    model = RodGravi() if case == "gravi" else RodPG(tau_rp=720.0, tau_mp=720.0, tau_r=720.0, tau_m=720.0)
    equation = model.characteristic()
    return equation, equation.bind(ell_over_ell_c=ell, tau_g=tau_g_h * HOUR)


@pytest.mark.parametrize("case, ell, tau_g_h", CASES)
def test_right_part_holds_the_windows_unstable_zeros(case, ell, tau_g_h):
    equation, fn = _bound(case, ell, tau_g_h)
    whole = sorted((w for w in near_zero._family_roots(equation, fn) if w.real > 0), key=lambda w: w.real)
    right = sorted(near_zero._unstable_roots(equation, fn), key=lambda w: w.real)
    assert len(right) == len(whole)
    np.testing.assert_allclose(right, whole, rtol=0, atol=1e-12)
    best = near_zero.unstable_member(equation, fn)
    assert (best is None) == (not whole)
    if whole:
        assert abs(best - whole[-1]) < 1e-12


def test_instability_is_found_where_the_family_is_unstable_and_not_where_it_is_stable():
    """Small τg: members unstable (the family's law); large τg: none in the window."""
    assert near_zero.unstable_member(*_bound("gravi", 0.5, 1.5)).real > 0
    assert near_zero.unstable_member(*_bound("gravi", 0.5, 12.0)) is None
