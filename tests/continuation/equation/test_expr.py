"""The whitelist expression parser (`motility roots --expr`)."""
import cmath
import math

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


# ---- meromorphic input and branch cuts -------------------------------------------------------

def _roots(text, box):
    from continuation.roots.box import roots_in_box
    return roots_in_box(parse_expression(text, "s").bind(), box)


def test_poles_are_cleared_not_subtracted():
    """s + 1 + 2/(1+s)² has a double pole at −1 and three zeros, (s+1)³ = −2: the argument
    principle on Δ itself counts 3 − 2 = 1 and listed one root.  Reference: the three cube
    roots of −2, shifted by −1."""
    found = sorted(_roots("s + 1 + 2/(1+s)**2", (-3, 3, -3, 3)).omegas, key=lambda z: (z.real, z.imag))
    exact = sorted((-1 + 2 ** (1 / 3) * cmath.exp(1j * math.pi * (2 * k + 1) / 3) for k in range(3)),
                   key=lambda z: (z.real, z.imag))
    assert len(found) == 3
    for z, w in zip(found, exact):
        assert abs(z - w) < 1e-12


def test_pole_and_conjugate_pair():
    """s + e^{−s}/(1+s): the zeros are those of s(1+s) + e^{−s} (both of a conjugate pair);
    reference by mpmath.findroot on the cleared form at 30 digits."""
    found = _roots("s + exp(-s)/(1+s)", (-3, 3, -3, 3)).omegas
    assert len(found) == 2 and abs(found[0] - found[1].conjugate()) < 1e-12
    with mpmath.workdps(30):
        for z in found:
            w = mpmath.findroot(lambda s: s * (1 + s) + mpmath.exp(-s), mpmath.mpc(z))
            assert abs(complex(w) - z) < 1e-13


def test_zero_over_pole():
    """(s − 1)/(s + 1): one zero at 1 (the pole at −1 cancelled the count to 0 before)."""
    (root,) = _roots("(s-1)/(s+1)", (-3, 3, -3, 3)).roots
    assert abs(root.omega - 1) < 1e-14


def test_common_zero_of_numerator_and_denominator_is_refused():
    with pytest.raises(ValueError, match="both vanish at ω ≈ 1"):
        _roots("s*(s-1)/(s-1)", (-3, 3, -3, 3))


def test_entire_function_of_a_fraction_is_refused():
    with pytest.raises(ValueError, match="essential singularities"):
        parse_expression("s + exp(1/s)", "s")


def test_branch_cut_meeting_the_box_is_named():
    """sqrt(s) − 1 on a box around 0: the principal sqrt is cut along Re s ≤ 0, which used to
    surface as "the contour passes through a zero"."""
    with pytest.raises(ValueError, match=r"sqrt\(s\) has its branch cut on the ray s = \(0\+0i\) \+ t·\(-1\+0i\)"):
        _roots("sqrt(s) - 1", (-3, 3, -3, 3))


@pytest.mark.parametrize("text, exact", [("sqrt(s) - 1", 1.0), ("s**0.5 - 1", 1.0),
                                         ("log(s + 2) - 1", math.e - 2), ("2**s - 3", math.log2(3))])
def test_principal_branches_off_the_cut(text, exact):
    (root,) = _roots(text, (0.1, 3, -3, 3)).roots
    assert abs(root.omega - exact) < 1e-14


def test_branch_of_a_non_affine_argument_is_refused():
    with pytest.raises(ValueError, match="affine in the variable"):
        parse_expression("sqrt(s**2 + 1) - 2", "s")


def test_cut_geometry():
    from continuation.equation.expr import BranchCut
    cut = BranchCut("sqrt", "s", 0j, -1 + 0j)             # the negative real axis
    assert cut.meets((-1, 1, -1, 1)) and cut.meets((-3, -2, -0.5, 0.5))
    assert not cut.meets((0.1, 1, -1, 1)) and not cut.meets((-3, -2, 0.1, 1))
    assert not cut.meets((-3, -2, -1, -1e-3))


def test_constant_subexpressions_keep_mpmath_precision():
    """exp(−1) and 1/3 are evaluated by the backend, not folded into doubles: the root of
    s − exp(−1)/3 at 50 digits is e^{−1}/3 to 1e-45."""
    fn = parse_expression("s - exp(-1)/3", "s").bind()
    with mpmath.workdps(50):
        root = mpmath.findroot(fn.f_mp, mpmath.mpf("0.1"))
        assert abs(root - mpmath.exp(-1) / 3) < mpmath.mpf(10) ** -45


@pytest.mark.parametrize("argv, code, text", [
    (["roots", "--expr", "s + 1 + 2/(1+s)**2", "--box", "-3,3,-3,3"], 0, "3 root(s)"),
    (["roots", "--expr", "sqrt(s) - 1"], 2, "branch cut"),
    (["roots", "--expr", "sqrt(s) - 1", "--box", "0.5,2,-1,1"], 0, "1 root(s)"),
    (["roots", "--expr", "s*(s-1)/(s-1)", "--box", "-3,3,-3,3"], 2, "both vanish"),
    (["roots", "--expr", "exp(1/s) - 2"], 2, "essential singularities"),
])
def test_command_line_on_meromorphic_and_branch_cut_input(capsys, argv, code, text):
    from continuation.cli import main
    assert main(argv) == code
    out, err = capsys.readouterr()
    assert text in (out if code == 0 else err)
    if code:
        assert len(err.strip().splitlines()) == 1
