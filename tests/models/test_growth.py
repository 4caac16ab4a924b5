"""Tip growth: closed forms of Examples 1-2 vs the scheme (2.31); (2.29)-(2.30); Thm 2.4.1."""
import numpy as np
import pytest

from models.growth import (example1_P, example1_ell_v, example1_s_v, example2_P, example2_ell_v,
                           example2_s_v, example_parameters, example_profile, length_ode,
                           linear_length, material_point, monotonicity_report, shoot_motion,
                           simulate_tip_growth, young_modulus_material)
from models.growth.cli import simulate_growth
from models.growth.symbolic import derivation_checks


def _closed(ex, pr, l0):
    if ex == 1:
        args = (l0, pr["ell_g"], pr["k"])
        return (lambda S, t: example1_s_v(S, t, *args), lambda t: example1_ell_v(t, *args),
                lambda t: example1_P(t, *args))
    args = (l0, pr["ell_g"], pr["ell_1"], pr["k"], pr["k_1"])
    return (lambda S, t: example2_s_v(S, t, *args), lambda t: example2_ell_v(t, *args),
            lambda t: example2_P(t, *args))


@pytest.mark.parametrize("ex", [1, 2])
@pytest.mark.parametrize("l0", [1.0, 4.0])
def test_scheme_converges_first_order(ex, l0):
    pr = example_parameters(ex)
    prof = example_profile(ex, pr["k"], pr["ell_g"], pr.get("ell_1"), pr.get("k_1"))
    s_fn, _, P_fn = _closed(ex, pr, l0)
    errs, perr = [], []
    for h in (0.2, 0.1, 0.05):
        sol = simulate_tip_growth(prof, l0, 60.0, h, t_out=[20.0, 40.0, 60.0])
        errs.append(np.abs(sol.s_v - s_fn(sol.S[None, :], sol.t_out[:, None])).max())
        perr.append(np.abs(sol.P - P_fn(sol.t)).max())
    for e in (errs, perr):
        orders = np.log2(np.array(e[:-1]) / np.array(e[1:]))
        assert np.all((orders > 0.75) & (orders < 1.3)), (e, orders)
    assert errs[-1] < 0.05


@pytest.mark.parametrize("ex", [1, 2, 3, 4, 5])
def test_length_two_routes_and_linear_law(ex):
    pr = example_parameters(ex)
    prof = example_profile(ex, pr["k"], pr["ell_g"], pr.get("ell_1"), pr.get("k_1"))
    t = np.linspace(0, 50, 11)
    ode = length_ode(prof, pr["ell_0"], t)
    if ex in (1, 2):
        assert np.abs(ode - _closed(ex, pr, pr["ell_0"])[1](t)).max() < 1e-8
    # ℓ0 ≥ ℓg: (2.30) exactly
    assert np.abs(length_ode(prof, 4.0, t) - linear_length(prof, 4.0, t)).max() < 1e-9
    # scheme: first-order agreement with the ODE
    e = [np.abs(simulate_tip_growth(prof, pr["ell_0"], 50.0, h).ell_v[:: int(5 / h)] - ode).max()
         for h in (0.1, 0.05)]
    assert e[1] < 0.6 * e[0] and e[1] < 0.02
    with pytest.raises(ValueError, match="ell_0"):
        linear_length(prof, 1.0, t)


@pytest.mark.parametrize("ex", [1, 2, 3, 4, 5])
def test_theorem_2_4_1_monotonicity(ex):
    pr = example_parameters(ex)
    prof = example_profile(ex, pr["k"], pr["ell_g"], pr.get("ell_1"), pr.get("k_1"))
    rep = monotonicity_report(simulate_tip_growth(prof, pr["ell_0"], 60.0, 0.1))
    assert all(rep.values()), rep


def test_shoot_motion_inverse_and_lignification():
    for l0 in (1.0, 4.0):
        S = np.linspace(0, l0, 41)[:, None]
        t = np.array([0.0, 5.0, 30.0, 80.0])[None, :]
        s = shoot_motion(S, t, l0, 3.0, 12.0)
        assert np.abs(material_point(s, t, l0, 3.0, 12.0) - S).max() < 1e-12
    E = young_modulus_material(np.array([0.0, 1.0, 1e3]), 1.0, 1e6, 1e7, 5.0)
    assert E[1] == 1e6 and E[2] == pytest.approx(1e7)
    with pytest.raises(ValueError, match="E_1"):
        young_modulus_material(0.0, 0.0, 2.0, 1.0, 1.0)


def test_cli_and_derivations():
    r = simulate_growth(1)
    assert r["ell_v_closed_error"] < 1e-3 and all(r["monotonicity"].values())
    assert r["t_star_0_h"] == pytest.approx(12 * np.log(3.0), abs=0.2)   # O(h) scheme, h = 0.05 h
    with pytest.raises(ValueError, match="example"):
        simulate_growth(6)
    with pytest.raises(ValueError, match="ell_1"):
        simulate_growth(1, ell_1=0.01)
    assert all(c.passed for c in derivation_checks())
