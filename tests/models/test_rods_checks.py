"""Symbolic derivation checks of the rod models (models/rods/airy_reduction.py, checks.py)."""
import sympy as sp

from models.rods.airy_reduction import proportionality_factor, reduce_to_airy
from models.rods.gravi import RodGravi
from models.rods.pg import RodPG


def test_all_derivation_checks_pass():
    for model in (RodGravi(), RodPG()):
        checks = model.derivation_checks()
        assert checks, model.name
        failed = [c.line() for c in checks if not c.passed]
        assert not failed, failed


def test_expected_checks_present():
    names = {c.name for c in RodPG().derivation_checks()} | \
        {c.name for c in RodGravi().derivation_checks()}
    for name in ("airy-form", "gravi-determinant", "gravi-mode-bc", "pg-determinant",
                 "pg-mode-bc", "separated-determinant", "3d-reduction", "3d-reduction-pg",
                 "pg-to-micro"):
        assert name in names


def test_proportionality_detects_a_wrong_determinant():
    c = sp.Symbol("c")
    k = sp.Symbol("k", positive=True)
    red = reduce_to_airy(1, c, k ** 3, (1, 0), (c, 1), k=k)
    x0 = (c ** 2 / 4 - k ** 3) / k ** 2
    x1 = c ** 2 / (4 * k ** 2)
    wrong = (sp.airyai(x0) * (c * sp.airybi(x1) + k * sp.airybiprime(x1))     # 1·k, not 2·k
             - sp.airybi(x0) * (c * sp.airyai(x1) + k * sp.airyaiprime(x1)))
    assert proportionality_factor(red.determinant, wrong) is None


def test_airy_form_residual_detects_wrong_argument():
    a, b, k, s = sp.symbols("a b k s")
    theta = sp.exp(-b * s / (2 * a)) * sp.airyai((b ** 2 / (4 * a ** 2) - k ** 3 * (1 - s)) / k)
    residual = sp.simplify(a * theta.diff(s, 2) + b * theta.diff(s) + a * k ** 3 * (1 - s) * theta)
    assert residual != 0
    assert reduce_to_airy(a, b, sp.Symbol("c"), (1, 0), (0, 1)).satisfies_ode
