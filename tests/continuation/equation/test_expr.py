"""The whitelist expression parser (`motility roots --expr`)."""
import cmath

import mpmath
import pytest

from continuation.equation.expr import parse_expression


def test_value_and_derivative_match_closed_form():
    eq = parse_expression("s + (1+s)*exp(-s) + exp(-2*s)", "s")
    f = eq.bind()
    for z in (0.3 + 0.7j, -1.2 + 4j, 2 - 1j):
        exact = z + (1 + z) * cmath.exp(-z) + cmath.exp(-2 * z)
        slope = 1 + cmath.exp(-z) - (1 + z) * cmath.exp(-z) - 2 * cmath.exp(-2 * z)
        assert abs(f.f(z) - exact) <= 1e-15 * abs(exact)
        assert abs(f.df(z) - slope) <= 1e-14 * max(1, abs(slope))


def test_mpmath_path_runs_at_high_precision():
    f = parse_expression("z**2 - 2", "z").bind()
    with mpmath.workdps(50):
        root = mpmath.findroot(f.f_mp, mpmath.mpf(1))
        assert abs(root - mpmath.sqrt(2)) < mpmath.mpf(10) ** -45


def test_airy_derivatives_use_airy_equation():
    f = parse_expression("airyaip(s)", "s").bind()
    from scipy.special import airy
    z = 0.4 + 0.2j
    ai = airy(z)[0]
    assert abs(f.df(z) - z * ai) < 1e-14


@pytest.mark.parametrize("text", ["__import__('os').system('true')", "(lambda: 1)()", "s if s else 1",
                                  "[s]", "s @ s", "open('x')", "s.conjugate()", "exp(s, 2)", "1 + 2"])
def test_refuses_everything_outside_the_whitelist(text):
    with pytest.raises(ValueError, match="expr:"):
        parse_expression(text, "s")
