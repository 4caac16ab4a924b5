"""Critical lengths of rod-gravi and rod-pg (thesis Fig. 3.3b, Fig. 3.6, (B.54))."""
import pytest

from continuation.roots.shooting import confirm_root, shooting_characteristic
from continuation.equation.characteristic import BoundCharacteristic
from models.rods import gravi, pg
from models.rods.critical import critical_point, newton_root
from models.rods.gravi import RodGravi
from models.rods.parameters import MINUTE
from models.rods.pg import RodPG
from models.rods.separated import critical_length_separated, tau_g_critical_separated

# published references (3 digits, seed)
GRAVI_STAR = 0.895
GRAVI_STAR_CM = 7.1
PG_STARS = {(12, 12): 0.827, (1, 12): 0.896, (12, 6): 0.838, (6, 6): 0.883}
PG_STAR_CM = 6.56


def shooting_for(bound: BoundCharacteristic, coefficients):
    def coeff(w):
        return coefficients(w, *bound.args)[:3]
    return shooting_characteristic(coeff, lambda w: (1.0, 0.0),
                                   lambda w: (coeff(w)[1], coeff(w)[0]))


def test_rod_gravi_critical_length():
    model = RodGravi()
    bound = model.characteristic().bind()
    hopf = critical_point(bound, "ell_over_ell_c", (0.8, 0.95), 0.6j)
    assert abs(hopf.value - GRAVI_STAR) < 5e-4
    assert abs(hopf.value * model.ell_c * 100 - GRAVI_STAR_CM) < 0.05
    assert hopf.crossing == "to_unstable" and hopf.transversality > 0
    assert hopf.bracket[0] <= hopf.value <= hopf.bracket[1]
    # second route: the shooting root at the Hopf point agrees to 1e-8
    here = bound.with_param("ell_over_ell_c", hopf.value)
    confirm_root(shooting_for(here, gravi.coefficients), 1j * hopf.omega, rtol=1e-8)


@pytest.mark.parametrize("times,reference", sorted(PG_STARS.items()))
def test_rod_pg_critical_lengths_fig_3_6(times, reference):
    tau_rp, tau_mp = times
    model = RodPG(tau_rp=tau_rp * MINUTE, tau_mp=tau_mp * MINUTE)
    bound = model.characteristic().bind()
    hopf = critical_point(bound, "ell_over_ell_c", (0.7, 0.95), 0.6j)
    assert abs(hopf.value - reference) < 5e-4
    assert hopf.crossing == "to_unstable"
    here = bound.with_param("ell_over_ell_c", hopf.value)
    confirm_root(shooting_for(here, pg.coefficients), 1j * hopf.omega, rtol=1e-8)
    if times == (12, 12):
        assert abs(hopf.value * model.ell_c * 100 - PG_STAR_CM) < 0.005


def test_airy_and_shooting_agree_on_roots_and_values():
    for model, coefficients in ((RodGravi(), gravi.coefficients), (RodPG(), pg.coefficients)):
        bound = model.characteristic().bind(ell_over_ell_c=0.85)
        shoot = shooting_for(bound, coefficients)
        root = newton_root(bound, 0.6j)
        assert abs(shoot.refine_root(root) - root) < 1e-8 * (1 + abs(root))
        # values: shooting D = e^{−b/(2a)} F (module docstring of evaluate)
        import cmath
        w = 0.2 + 0.7j
        a, b, *_ = coefficients(w, *bound.args)
        assert abs(shoot(w) - cmath.exp(-b / (2 * a)) * bound.f(w)) < 1e-9 * abs(shoot(w))


def test_separated_route_b54_gives_same_critical_length():
    ell_star = critical_length_separated(20 * 3600.0)
    hopf = critical_point(RodPG().characteristic().bind(), "ell_over_ell_c", (0.7, 0.95), 0.6j)
    assert abs(ell_star - hopf.value) < 1e-9
    assert abs(tau_g_critical_separated(hopf.value) - 20 * 3600.0) < 1e-5 * 3600


def test_separated_route_bad_input():
    with pytest.raises(ValueError, match=r"ell_over_ell_c must be in \(0, inf\); got -1"):
        tau_g_critical_separated(-1)
