"""Every registered model's derivation checks pass, as the full report runs them (a quick
report leaves them out)."""
import pytest

from models.registry import all_models


@pytest.mark.parametrize("name", sorted(all_models()))
def test_the_derivation_checks_of_each_model_pass(name):
    checks = all_models()[name]().derivation_checks()   # rod-3d and shoot have none of their own
    assert all(c.passed for c in checks), [c.line() for c in checks if not c.passed]
