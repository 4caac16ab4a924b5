"""Textbook delay equations with closed-form or independent references.

Each test names the equation and the reference: Lambert W (roots of s − a − b e^{−sτ} are
a + W_k(bτ e^{−aτ})/τ), eigenvalues of the ODE system matrix, or a dense-sampled winding number.
"""
import math

import numpy as np
import pytest
from scipy.special import lambertw

from continuation.certificates.argument import count_unstable
from continuation.certificates.certify import certify
from continuation.certificates.pontryagin import pontryagin
from continuation.equation.characteristic import CharacteristicEquation
from continuation.equation.quasipolynomial import QuasiPolynomial


def hayes_roots(a, b, tau, branches=range(-40, 41)):
    """Roots of s = a + b e^{−sτ}: s = a + W_k(bτ e^{−aτ})/τ (all of them, over the branches k)."""
    return np.array([a + lambertw(b * tau * math.exp(-a * tau), k) / tau for k in branches])


def hayes_quasi(a, b, tau):
    """ω − aτ − bτ e^{−ω} in the time unit τ (ω = sτ): coefficients of the quasi-polynomial."""
    return QuasiPolynomial({(1, 0): 1.0, (0, 0): -a * tau, (0, -1): -b * tau},
                           name=f"Hayes a={a}, b={b}, tau={tau}")


# ---- Pontryagin's criterion on stable equations -------------------------------------------

@pytest.mark.parametrize("a, b, tau", [(-1.0, -1.0, 2.0), (-1.0, 0.9, 50.0), (-1.0, -0.9, 50.0),
                                       (-3.0, 2.5, 1.0)])
def test_pontryagin_on_stable_hayes_equations(a, b, tau):
    """s + 1 + e^{−2s} and x' = −x + 0.9x(t − 50) are stable (Lambert W: every root has
    Re s < 0); the interlacing check compared F's and G's zeros on strips with different
    offsets and refused them.  Now compared on the common strip."""
    assert np.max(hayes_roots(a, b, tau).real) < 0
    cert = pontryagin(hayes_quasi(a, b, tau))
    assert cert.unstable_roots == 0 and cert.method == "pontryagin"
    assert cert.evidence["interlacing"] is True
    lo, hi = cert.evidence["interlacing_window"]
    assert lo < hi


@pytest.mark.parametrize("a, b, tau", [(0.5, -0.2, 1.0), (-1.0, -3.0, 2.0)])
def test_unstable_hayes_count_against_lambert_w(a, b, tau):
    expected = int(np.sum(hayes_roots(a, b, tau).real > 0))
    assert expected > 0
    assert count_unstable(quasi=hayes_quasi(a, b, tau)).unstable_roots == expected
    assert pontryagin(hayes_quasi(a, b, tau)).unstable_roots == expected


# ---- equations without delay --------------------------------------------------------------

def chain_trick(b, stages=3, rate=3.0):
    """x' = −x + b y_n, y_1' = r(x − y_1), y_j' = r(y_{j−1} − y_j): the system matrix and its
    characteristic polynomial det(ωI − A) = (ω + 1)(ω + r)^n − b r^n (no delay)."""
    n = stages + 1
    A = np.zeros((n, n))
    A[0, 0], A[0, -1] = -1.0, b
    A[1, 0], A[1, 1] = rate, -rate
    for j in range(2, n):
        A[j, j - 1], A[j, j] = rate, -rate
    poly = np.polymul([1.0, 1.0], np.poly1d([1.0, rate]) ** stages)
    poly = np.polysub(poly, [b * rate ** stages])
    return A, np.asarray(poly)


@pytest.mark.parametrize("b", [0.5, -2.0, 3.0, 20.0, -20.0])
def test_polynomial_route_for_a_chain_trick_system(b):
    """Without delay Pontryagin's criterion refused ("N = 0"); the Routh-Hurwitz criterion
    confirms the argument principle.  Reference: eigenvalues of the system matrix."""
    A, poly = chain_trick(b)
    expected = int(np.sum(np.linalg.eigvals(A).real > 0))
    degree = len(poly) - 1
    coefficients = {(degree - i, 0): float(c) for i, c in enumerate(poly)}
    equation = CharacteristicEquation(
        "chain trick", (), {}, f=lambda w: np.polyval(poly, w),
        df_domega=lambda w: np.polyval(np.polyder(poly), w), kind="quasi-polynomial",
        quasi_coefficients=lambda: coefficients)
    cert = certify(equation.bind())
    assert cert.unstable_roots == expected
    if expected == 0:
        assert cert.method == "argument-principle+routh-hurwitz"
    assert pontryagin(QuasiPolynomial(coefficients)).method == "routh-hurwitz"


def test_routh_array_refuses_a_root_on_the_axis():
    """ω² + 1 (roots ±i): the first column has a zero; the criterion says so."""
    from continuation.errors import NumericalFailure
    from continuation.certificates.routh_hurwitz import routh_hurwitz
    with pytest.raises(NumericalFailure, match="imaginary axis"):
        routh_hurwitz(QuasiPolynomial({(2, 0): 1.0, (0, 0): 1.0}))


# ---- incommensurate delays ----------------------------------------------------------------

def _dense_count(f, box, per_edge=20_000):
    """Reference: winding of f on the rectangle, sampled densely and unwrapped."""
    re0, re1, im0, im1 = box
    corners = [complex(re0, im0), complex(re1, im0), complex(re1, im1), complex(re0, im1), complex(re0, im0)]
    z = np.concatenate([a + (b - a) * np.linspace(0, 1, per_edge, endpoint=False)
                        for a, b in zip(corners[:-1], corners[1:])] + [np.array(corners[-1:])])
    return int(round(np.sum(np.diff(np.unwrap(np.angle(f(z))))) / (2 * math.pi)))


@pytest.mark.parametrize("a, b1, b2, expected_sign", [(-2.0, 0.5, 0.7, 0), (0.5, 0.1, 0.1, 1),
                                                        (0.2, -1.5, -1.0, 1)])
def test_incommensurate_delays_certified(a, b1, b2, expected_sign):
    """x' = a x + b1 x(t − 1) + b2 x(t − √2): D(ω) = ω − a − b1 e^{−ω} − b2 e^{−√2ω}.  On
    Re ω ≥ 0 a root has |ω| ≤ |a| + |b1| + |b2| (closed form), so the dense-sampled winding on
    [0, R]×[−R, R] with R above that is the reference; the certificate's radius comes from
    |P| > Σ|Q_k| and must be at least as large."""
    from continuation.equation.quasipolynomial import ExponentialPolynomial
    tau2 = math.sqrt(2)
    ep = ExponentialPolynomial({(1, 0.0): 1.0, (0, 0.0): -a, (0, 1.0): -b1, (0, tau2): -b2})
    closed = abs(a) + abs(b1) + abs(b2)
    assert ep.unstable_radius() >= closed * (1 - 1e-12)
    f = lambda w: w - a - b1 * np.exp(-w) - b2 * np.exp(-tau2 * w)
    expected = _dense_count(f, (1e-9, 1.5 * closed, -1.5 * closed, 1.5 * closed))
    assert (expected > 0) == bool(expected_sign)
    cert = count_unstable(quasi=ep)
    assert cert.unstable_roots == expected and cert.proof
    ball = count_unstable(quasi=ep, exact=True)
    assert ball.unstable_roots == expected and ball.method == "argument-principle-ball"
    # through certify(): quasi coefficients with a non-integer exponent
    coefficients = {(1, 0): 1.0, (0, 0): -a, (0, -1): -b1, (0, -tau2): -b2}
    equation = CharacteristicEquation("two delays", (), {}, f=f, df_domega=lambda w: 1 + b1 * np.exp(-w)
                                      + tau2 * b2 * np.exp(-tau2 * w), kind="quasi-polynomial",
                                      quasi_coefficients=lambda: coefficients)
    assert certify(equation.bind()).unstable_roots == expected


def test_root_radius_with_margin_bounds_every_root_right_of_the_line():
    """Hayes at a = −3, b = −40: roots s = a + W_k(b e^{−a}); every one with Re s ≥ −ε has
    |s| below the proven radius (ε = 2)."""
    a, b = -3.0, -40.0
    roots = hayes_roots(a, b, 1.0, branches=range(-200, 201))
    radius = hayes_quasi(a, b, 1.0).root_radius(2.0)
    right = roots[roots.real >= -2.0]
    assert len(right) > 0 and np.all(np.abs(right) < radius)


# ---- crossings above the search box -------------------------------------------------------

def hayes_equation(a=-3.0):
    """Hayes' equation x' = a x + b x(t − 1): Δ(ω) = ω − a − b e^{−ω}, parameter b."""
    import cmath

    import mpmath
    return CharacteristicEquation(
        "Hayes", ("a", "b"), {"a": a, "b": -10.0},
        f=lambda w, a, b: w - a - b * cmath.exp(-w), df_domega=lambda w, a, b: 1 + b * cmath.exp(-w),
        f_mp=lambda w, a, b: w - a - b * mpmath.exp(-w),
        df_domega_mp=lambda w, a, b: 1 + b * mpmath.exp(-w),
        df_dparams={"b": lambda w, a, b: -cmath.exp(-w)}, kind="quasi-polynomial",
        quasi_coefficients=lambda a, b: {(1, 0): 1.0, (0, 0): -a, (0, -1): -b})


def test_hayes_every_hopf_crossing_found():
    """a = −3, b ∈ [−45, −3.5]: seven Hopf points, at ξ with tan ξ = −ξ/3 in ((2k + ½)π, (2k+1)π)
    and b = 3/cos ξ (from iξ = a + b e^{−iξ}); the default box (Im ω ≤ 20) held three of them.
    The box is raised above the proven bound on |ω| of roots with Re ω ≥ 0."""
    from scipy.optimize import brentq

    from continuation.branches.hopf import hopf_points
    reference = []
    for k in range(10):
        xi = brentq(lambda x: math.tan(x) + x / 3, (2 * k + 0.5) * math.pi + 1e-9, (2 * k + 1) * math.pi - 1e-9,
                    xtol=1e-15)
        if -45 < 3 / math.cos(xi) < -3.5:
            reference.append((3 / math.cos(xi), xi))
    reference.sort()
    points = hopf_points(hayes_equation(), "b", (-45.0, -3.5))
    assert len(reference) == 7 and len(points) == 7
    for point, (b, xi) in zip(points, reference):
        assert abs(point.value - b) < 1e-9 * abs(b) and abs(point.omega - xi) < 1e-9 * xi


def test_roots_command_says_whether_the_search_was_complete(capsys):
    """`motility roots pendulum --json`: the default box is raised above the proven bound and
    the output says `complete: true`; a box below the bound gives `complete: false` with the
    box used; a function without a bound (a typed expression) is never called complete."""
    import json

    from continuation.cli import main

    def run(*argv):
        assert main(list(argv) + ["--json"]) == 0
        return json.loads(capsys.readouterr()[0])
    full = run("roots", "pendulum")
    assert full["complete"] is True and full["box"][3] >= full["height_bound"] > 0
    partial = run("roots", "pendulum", "--box", "-6,1,0,1")
    assert partial["complete"] is False and partial["box"][3] < partial["height_bound"]
    assert run("roots", "--expr", "s + exp(-s)")["complete"] is False


# ---- near-double roots: precision escalates by itself --------------------------------------

KNOBS = ("raise precision", "lower min_box", "max_depth", "max_newton", "newton_tol",
         "max_phase_step", "initial_samples", "raise max_evaluations")


def _expr_roots(text, box=(-3, 3, -3, 3)):
    from continuation.equation.expr import parse_expression
    from continuation.roots.box import roots_in_box
    return roots_in_box(parse_expression(text).bind(), box)


@pytest.mark.parametrize("gap", [1e-7, 1e-9, 1e-12])
def test_two_real_roots_closer_than_double_precision_separates(gap):
    """(s − 1)(s − 1 − δ): double precision sees one cluster; the box is searched again with Δ
    in mpmath at twice the digits.  Both roots, to 1e-15."""
    roots = sorted(_expr_roots(f"(s-1)*(s-1-{gap!r})").omegas, key=lambda z: z.real)
    assert len(roots) == 2
    assert abs(roots[0] - 1) < 1e-15 and abs(roots[1] - (1 + gap)) < 1e-15


def test_complex_pair_split_by_1e_8():
    """(s − 1)² + 1e-16: roots 1 ± 1e-8 i."""
    roots = sorted(_expr_roots("(s-1)**2 + 1e-16").omegas, key=lambda z: z.imag)
    assert len(roots) == 2
    assert abs(roots[0] - (1 - 1e-8j)) < 1e-15 and abs(roots[1] - (1 + 1e-8j)) < 1e-15


def test_exact_double_root_of_lambert_type():
    """s e^s + e^{−1}: the double root s = W_0(−1/e) = W_{−1}(−1/e) = −1 (Lambert W's branch
    point), reported once with multiplicity 2, not as an error asking for a knob."""
    import mpmath
    (root,) = _expr_roots("s*exp(s) + exp(-1)").roots
    with mpmath.workdps(40):
        exact = complex(mpmath.lambertw(-mpmath.exp(-1), 0))
        assert abs(exact - complex(mpmath.lambertw(-mpmath.exp(-1), -1))) < 1e-15
    assert root.multiplicity == 2
    assert abs(root.omega - exact) < 1e-15


@pytest.mark.parametrize("factor", [1.0, 1 - 1e-14, 1 + 1e-13])
def test_hayes_near_double_real_root(factor):
    """Hayes s = a + b e^{−s} near b = −e^{a−1}, where b e^{−a} = −1/e and the two real roots
    a + W_0, a + W_{−1} merge at s = a − 1.  With b a double next to that value they are
    ~1e-8 apart (or a pair ~1e-7 off the axis): double precision cannot split them, mpmath
    at raised precision does.  Reference: mpmath's Lambert W at 40 digits, b taken exactly."""
    import mpmath
    from continuation.roots.box import roots_in_box
    a = -3.0
    b = -math.exp(a - 1) * factor
    found = sorted(roots_in_box(hayes_equation(a).bind(b=b), (-6, 0, -1, 1)),
                   key=lambda r: (r.omega.real, r.omega.imag))
    with mpmath.workdps(40):
        exact = sorted((complex(a + mpmath.lambertw(mpmath.mpf(b) * mpmath.exp(-a), k)) for k in (0, -1)),
                       key=lambda z: (z.real, z.imag))
    assert sum(r.multiplicity for r in found) == 2
    if len(found) == 2:
        for root, z in zip(found, exact):
            assert abs(root.omega - z) < 1e-14
    else:   # closer than double precision can write: one zero of multiplicity 2
        assert abs(found[0].omega - exact[0]) < 1e-7


def test_failures_do_not_ask_for_options_the_command_line_lacks():
    """The messages the root finder raises name what happened, not an option to turn (the
    command line has none of them)."""
    import ast
    import inspect

    import continuation.roots.box as box
    texts = []
    for node in ast.walk(ast.parse(inspect.getsource(box))):
        if isinstance(node, ast.Raise) and node.exc is not None:
            texts.extend(c.value for c in ast.walk(node.exc)
                         if isinstance(c, ast.Constant) and isinstance(c.value, str))
    messages = " ".join(texts)
    assert "argument principle" in messages   # the walk sees the messages
    for knob in KNOBS:
        assert knob not in messages, knob


def test_ikeda_type_hopf_points_are_certified():
    """x' = −x + μ sin x(t − 1), linearised at 0: Δ = ω + 1 − μ e^{−ω} (Hayes, a = −1, b = μ).
    Hopf points at μ = 1/cos ξ, tan ξ = −ξ (ξ in ((2k + ½)π, (2k + 1)π)); each is certified by
    the counts on either side, whose stable side goes through Pontryagin's criterion with
    its interlacing check."""
    from scipy.optimize import brentq

    from continuation.branches.hopf import hopf_points
    from continuation.certificates.certify import certify_hopf_points
    equation = hayes_equation(-1.0)
    points = certify_hopf_points(equation, hopf_points(equation, "b", (-12.0, -1.2)))
    reference = []
    for k in range(4):
        xi = brentq(lambda x: math.tan(x) + x, (2 * k + 0.5) * math.pi + 1e-9, (2 * k + 1) * math.pi - 1e-9,
                    xtol=1e-15)
        if -12 < 1 / math.cos(xi) < -1.2:
            reference.append(1 / math.cos(xi))
    reference.sort()
    assert len(points) == len(reference) >= 1
    for point, b in zip(points, reference):
        assert point.certified and abs(point.value - b) < 1e-9 * abs(b)
