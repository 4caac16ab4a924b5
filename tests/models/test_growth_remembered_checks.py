"""The growth law's parameter checks are remembered per distinct arguments, never at the cost
of a refusal: a bad value is refused every time, whatever was accepted before."""
import numpy as np
import pytest

from models.growth.lignification import young_modulus_material
from models.growth.motion import exit_time, shoot_length


def test_a_value_accepted_before_does_not_let_a_bad_one_through():
    assert float(shoot_length(0.0, 0.068, 0.07, 1.0)) == pytest.approx(0.068, rel=1e-15)
    for bad in (True, -0.068, float("nan")):
        with pytest.raises(ValueError, match=r"ell_0 must be in \(0, inf\)"):
            shoot_length(0.0, bad, 0.07, 1.0)
    with pytest.raises(ValueError, match=r"tau_g must be in \(0, inf\)"):
        exit_time(0.01, 0.068, 0.07, 0.0)
    with pytest.raises(ValueError, match=r"E_1 must be in \[2, inf\)"):   # E_1 ≥ E_0
        young_modulus_material(1.0, 0.0, 2.0, 1.0, 5.0)
    young_modulus_material(1.0, 0.0, 1.0, 2.0, 5.0)
    with pytest.raises(ValueError, match=r"E_1 must be in \[2, inf\)"):   # still refused
        young_modulus_material(1.0, 0.0, 2.0, 1.0, 5.0)


def test_remembered_checks_give_the_formulas_values():
    """(B.56): t*(S) = τg ln(ℓg/(ℓ0 − S)); (2.72) at age τℓ: E1 − (E1 − E0)/e."""
    S = np.array([0.0, 0.01, 0.03])
    for _ in range(2):
        np.testing.assert_allclose(exit_time(S, 0.068, 0.07, 10.0), 10.0 * np.log(0.07 / (0.068 - S)), rtol=1e-15)
        assert float(young_modulus_material(6.0, 1.0, 1.0, 200.0, 5.0)) == pytest.approx(200 - 199 / np.e, rel=1e-14)
    with pytest.raises(ValueError, match="tau_ell"):
        young_modulus_material(1.0, 0.0, 1.0, 2.0, np.array([5.0]))   # unhashable: checked, refused
