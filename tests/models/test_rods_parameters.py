"""Rod parameters, Greenhill's α0 and ℓc (models/rods/parameters.py, greenhill.py)."""
import math

import pytest

from models.rods.greenhill import alpha0, alpha0_bessel, alpha0_shooting
from models.rods.gravi import RodGravi
from models.rods.parameters import critical_length, dimensionless_groups, second_moment
from models.rods.pg import RodPG

ALPHA0_SEED = 7.837   # thesis (3.36), 4 digits


def test_alpha0_two_routes_and_seed_value():
    assert abs(alpha0_shooting() - alpha0_bessel()) < 1e-11 * alpha0_bessel()
    assert abs(alpha0() - ALPHA0_SEED) < 5e-4
    assert abs(float(alpha0_bessel(30)) - alpha0_bessel()) < 1e-14 * alpha0_bessel()


def test_critical_length_table_3_1():
    ell_c = critical_length(10e6, 0.5e-3, 1000.0, 9.81)
    # y(ℓc) = q ℓc³/(EI) = α0 by definition
    q = 1000.0 * 9.81 * math.pi * 0.5e-3 ** 2
    assert abs(q * ell_c ** 3 / (10e6 * second_moment(0.5e-3)) - alpha0()) < 1e-12
    assert abs(ell_c - 0.0793) < 1e-4      # 0.895 ℓc ≈ 7.1 cm (seed)


def test_groups():
    groups = dimensionless_groups(0.07, 72000.0, 720.0, 720.0, 0.5e-3, 10e6, 1000.0, 9.81)
    assert groups["tau1"] == 1.0 and abs(groups["tau2"] - 0.01) < 1e-15
    assert abs(groups["mu"] - 140.0) < 1e-12


def test_alias_and_equation_parameter_mapping():
    model = RodGravi(ell_over_ell_c=0.5, E="20MPa")
    assert abs(model.values["ell"] - 0.5 * model.ell_c) < 1e-15
    assert abs(model.characteristic().values["ell_over_ell_c"] - 0.5) < 1e-14
    mapping = RodPG().equation_parameter("ell")
    assert mapping.equation_name == "ell_over_ell_c"
    assert abs(mapping.to_equation(RodPG().ell_c) - 1.0) < 1e-15
    assert RodPG().default_hopf_parameter == "ell_over_ell_c"
    with pytest.raises(ValueError, match="not a parameter of its characteristic equation"):
        RodGravi().equation_parameter("eta")


def test_bad_input_names_parameter_and_range():
    with pytest.raises(ValueError, match=r"tau_g must be in \(0, inf\) s; got -1"):
        RodPG(tau_g=-1.0)
    with pytest.raises(ValueError, match="unknown parameter 'eta' for model rod-gravi"):
        RodGravi(eta=1.0)
