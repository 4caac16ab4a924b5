"""Hopf points and real-root mergers against the thesis' closed forms.

The characteristic functions are written here as plain callables (the engine never sees
models/): pendulum (3.11), discrete pendulum (3.12)-(3.13), Lemma B.2.12 (B.34).
"""
import cmath
import dataclasses
import math

import mpmath
import pytest
from hypothesis import given, settings, strategies as st, HealthCheck

from continuation.equation.characteristic import CharacteristicEquation
from continuation.branches.hopf import HopfOptions, hopf_points, merger_points
from continuation.roots.box import count_roots, roots_in_box


def pendulum(tau1=1.0, tau2=0.01, beta=0.8):
    """(3.11): Δ(ω; y) = (1 − y)(ω² + τ1 ω)e^ω + β τ2."""
    def f(w, y, tau1, tau2, beta):
        return (1 - y) * (w * w + tau1 * w) * cmath.exp(w) + beta * tau2

    def df(w, y, tau1, tau2, beta):
        return (1 - y) * (w * w + (2 + tau1) * w + tau1) * cmath.exp(w)

    def f_mp(w, y, tau1, tau2, beta):
        return (1 - y) * (w * w + tau1 * w) * mpmath.exp(w) + beta * tau2

    def df_mp(w, y, tau1, tau2, beta):
        return (1 - y) * (w * w + (2 + tau1) * w + tau1) * mpmath.exp(w)

    def df_dy(w, y, tau1, tau2, beta):
        return -(w * w + tau1 * w) * cmath.exp(w)

    return CharacteristicEquation("pendulum (3.11)", ("y", "tau1", "tau2", "beta"),
                                  {"y": 0.5, "tau1": tau1, "tau2": tau2, "beta": beta},
                                  f, df, {"y": df_dy}, f_mp, df_mp, kind="quasi-polynomial")


def pendulum_reference(tau1, tau2, beta):
    """(3.10): y* = 1 − β(τ2/τ1) sin ξ*/ξ*, ξ* = τ1 cot ξ* in (0, π/2) (30 digits)."""
    with mpmath.workdps(30):
        xi = mpmath.findroot(lambda x: x * mpmath.sin(x) - tau1 * mpmath.cos(x), (1e-12, mpmath.pi / 2),
                             solver="anderson")
        return float(1 - beta * tau2 / tau1 * mpmath.sin(xi) / xi), float(xi)


def pendulum_box(tau1):
    # Re ω ≥ −1 implies |ω||ω + τ1| ≤ c e with c = βτ2/(1 − y) ≤ 4τ1 on the ranges used
    return (-1.0, 1.0, -0.25, 2.0 + math.sqrt(12 * math.e * tau1))


def test_pendulum_hopf_matches_3_10():
    hopf = hopf_points(pendulum(), "y", (0.5, 0.999), box=(-3.0, 1.0, -0.5, 15.0))
    y_star, xi_star = pendulum_reference(1.0, 0.01, 0.8)
    assert len(hopf) == 1
    point = hopf[0]
    assert abs(point.value - y_star) <= 1e-12 * y_star
    assert abs(point.value - 0.99295) < 5e-6
    assert abs(point.omega - xi_star) <= 1e-12 * xi_star
    assert abs(point.omega * math.tan(point.omega) - 1.0) < 1e-12   # ξ tan ξ = τ1
    assert point.crossing == "to_unstable" and point.transversality > 0
    assert point.bracket[0] <= point.value <= point.bracket[1]
    assert point.nonresonant is True and point.precision == "mp30" and point.residual < 1e-25


def test_unstable_count_changes_by_two_across_hopf():
    equation = pendulum()
    point = hopf_points(equation, "y", (0.98, 0.999), box=(-3.0, 1.0, -0.5, 15.0))[0]
    right_half = (0.0, 3.0, -15.0, 15.0)
    below = count_roots(equation.bind(y=point.value - 1e-4), right_half)
    above = count_roots(equation.bind(y=point.value + 1e-4), right_half)
    assert (below, above) == (0, 2)


def test_pendulum_merger_matches_B_40():
    tau1, tau2, beta = 1.0, 0.01, 0.8
    mergers = merger_points(pendulum(), "y", (0.5, 0.999), real_range=(-3.0, 0.5))
    omega_tilde = math.sqrt(1 + (tau1 / 2) ** 2) - (1 + tau1 / 2)
    y_merge = 1 - beta * tau2 * math.exp(-omega_tilde) / (2 * omega_tilde + tau1)
    assert len(mergers) == 1
    m = mergers[0]
    assert abs(m.value - y_merge) <= 1e-12 * y_merge
    assert abs(m.omega - omega_tilde) <= 1e-12 * abs(omega_tilde)
    assert m.direction == "real_to_complex" and m.bracket[0] <= m.value <= m.bracket[1]


def test_three_regions_of_fig_3_1b_in_order():
    equation = pendulum()
    mergers = merger_points(equation, "y", (0.5, 0.999), real_range=(-3.0, 0.5))
    hopf = hopf_points(equation, "y", (0.5, 0.999), box=(-3.0, 1.0, -0.5, 15.0))
    regions = []
    ys = [0.5 + 0.499 * k / 40 for k in range(41)] + [0.9, 0.99, 0.995]
    for y in sorted(ys):
        lead = roots_in_box(equation.bind(y=y), (-3.0, 1.0, -0.5, 15.0)).rightmost(1)[0].omega
        if abs(lead.imag) < 1e-9:
            region = "node"
        else:
            region = "spiral" if lead.real < 0 else "unstable"
        regions.append((y, region))
        expected = ("node" if y < mergers[0].value else
                    "spiral" if y < hopf[0].value else "unstable")
        assert region == expected, (y, lead)
    order = [r for _, r in regions]
    assert order.index("spiral") > order.index("node")
    assert order.index("unstable") > max(i for i, r in enumerate(order) if r == "spiral")
    assert dict(regions)[0.9] == "node" and dict(regions)[0.99] == "spiral"
    assert dict(regions)[0.995] == "unstable"


@settings(max_examples=25, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(tau1=st.floats(0.1, 10.0), tau2=st.floats(1e-3, 1.0), beta=st.floats(0.1, 5.0))
def test_property_pendulum_hopf_matches_3_10(tau1, tau2, beta):
    ratio = beta * tau2 / tau1
    # 1 − y = βτ2/c with c from τ1/2 (stable) to 4τ1 (unstable): brackets y* since ξ/sin ξ ∈ (1, π/2)
    interval = (1 - 2 * ratio, 1 - ratio / 4)
    hopf = hopf_points(pendulum(tau1, tau2, beta), "y", interval, box=pendulum_box(tau1))
    y_star, xi_star = pendulum_reference(tau1, tau2, beta)
    assert len(hopf) == 1
    assert abs(hopf[0].value - y_star) <= 1e-12 * max(1.0, abs(y_star))
    assert abs(hopf[0].omega - xi_star) <= 1e-12 * xi_star
    assert hopf[0].crossing == "to_unstable"


def discrete_pendulum(tau1, tau2, beta):
    """Characteristic equation of (3.12) linearised: Δ = (1 − y) ω e^ω + β τ2/τ1."""
    return CharacteristicEquation(
        "discrete pendulum (3.12)", ("y", "tau1", "tau2", "beta"),
        {"y": 0.5, "tau1": tau1, "tau2": tau2, "beta": beta},
        f=lambda w, y, t1, t2, b: (1 - y) * w * cmath.exp(w) + b * t2 / t1,
        df_domega=lambda w, y, t1, t2, b: (1 - y) * (1 + w) * cmath.exp(w),
        f_mp=lambda w, y, t1, t2, b: (1 - y) * w * mpmath.exp(w) + b * t2 / t1,
        df_domega_mp=lambda w, y, t1, t2, b: (1 - y) * (1 + w) * mpmath.exp(w))


@settings(max_examples=25, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(tau1=st.floats(0.1, 10.0), tau2=st.floats(1e-3, 1.0), beta=st.floats(0.1, 5.0))
def test_property_discrete_pendulum_matches_3_13(tau1, tau2, beta):
    c = beta * tau2 / tau1
    hopf = hopf_points(discrete_pendulum(tau1, tau2, beta), "y", (1 - 4 * c, 1 - c / 2),
                       box=(-1.0, 1.0, -0.25, 8.0))
    y0_star = 1 - (2 / math.pi) * (tau2 / tau1) * beta
    assert len(hopf) == 1
    assert abs(hopf[0].value - y0_star) <= 1e-12 * max(1.0, abs(y0_star))
    assert abs(hopf[0].omega - math.pi / 2) <= 1e-12
    assert hopf[0].crossing == "to_unstable" and hopf[0].nonresonant


def lemma_B_2_12():
    """(B.34): Δ(ω; a) = (ω² + aω)e^ω + b."""
    return CharacteristicEquation(
        "Lemma B.2.12 (B.34)", ("a", "b"), {"a": 1.0, "b": 1.0},
        f=lambda w, a, b: (w * w + a * w) * cmath.exp(w) + b,
        df_domega=lambda w, a, b: (w * w + (2 + a) * w + a) * cmath.exp(w),
        df_dparams={"a": lambda w, a, b: w * cmath.exp(w)},
        f_mp=lambda w, a, b: (w * w + a * w) * mpmath.exp(w) + b,
        df_domega_mp=lambda w, a, b: (w * w + (2 + a) * w + a) * mpmath.exp(w))


@pytest.mark.parametrize("b", [0.3, 1.0, 2.0])
def test_lemma_B_2_12_hopf_in_a(b):
    with mpmath.workdps(30):
        xi_b = mpmath.findroot(lambda x: x * x - b * mpmath.cos(x), (1e-12, mpmath.pi / 2), solver="anderson")
        a_b = float(b * mpmath.sin(xi_b) / xi_b)
    # a_b = b sin ξ_b/ξ_b lies in (2b/π, b): the interval (b/2, 3b/2) brackets it
    hopf = hopf_points(lemma_B_2_12(), "a", (0.5 * b, 1.5 * b), values={"b": b},
                       box=(-1.0, 1.0, -0.25, 2.0 + 3 * math.sqrt(b)))
    assert len(hopf) == 1
    assert abs(hopf[0].value - a_b) <= 1e-12 * a_b
    assert abs(hopf[0].omega - float(xi_b)) <= 1e-12
    assert hopf[0].crossing == "to_stable" and hopf[0].transversality < 0
    assert hopf[0].nonresonant


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match=r"y range must be finite \(a, b\) with a < b; got \(0.9, 0.5\)"):
        hopf_points(pendulum(), "y", (0.9, 0.5))
    with pytest.raises(ValueError, match="unknown parameter 'ell'"):
        hopf_points(pendulum(), "ell", (0.5, 0.9))
    with pytest.raises(ValueError, match=r"box: must straddle the imaginary axis"):
        hopf_points(pendulum(), "y", (0.5, 0.9), box=(0.1, 1.0, 0.0, 5.0))
    with pytest.raises(ValueError, match=r"checkpoints must be an integer in \[1, 10000\]; got 0"):
        HopfOptions(checkpoints=0)


def test_roots_that_enter_and_leave_between_checkpoints_are_found():
    """Regression: pairs that cross and leave the box between two checkpoints (found while
    building the report's y0* value): the unstable count in Re > 0 must explain every change."""
    c = 0.8 * 0.01 / 1.0
    hopf = hopf_points(discrete_pendulum(1.0, 0.01, 0.8), "y", (0.5, 0.9999))
    # Δ(iξ) = 0 with cos ξ = 0, sin ξ = 1: ξ = (4k+1)π/2 and 1 − y = 2c/((4k+1)π); im1 = 20
    expected = [(1 - 2 * c / ((4 * k + 1) * math.pi), (4 * k + 1) * math.pi / 2) for k in range(3)]
    assert len(hopf) == 3
    for point, (y_k, xi_k) in zip(hopf, expected):
        assert abs(point.value - y_k) <= 1e-12 and abs(point.omega - xi_k) <= 1e-12 * xi_k
        assert point.crossing == "to_unstable"


def test_root_lost_before_the_first_step_is_a_numerical_failure():
    """A start that is not a root makes the tracker fail before its first point; the Hopf
    follower must report that as NumericalFailure (it used to raise TypeError)."""
    from continuation.errors import NumericalFailure
    from continuation.branches.hopf import _Follow
    line = CharacteristicEquation("ω − p", ("p",), {"p": 0.0},
                                  lambda w, p: w - p, lambda w, p: 1.0,
                                  {"p": lambda w, p: -1.0})
    fn = line.bind({"p": 0.0})
    with pytest.raises(NumericalFailure, match="before the first step"):
        _Follow(fn, "p", 0.0, 1.0, 5.0 + 1.0j, (-10.0, 10.0, -10.0, 10.0), HopfOptions())


@pytest.mark.parametrize("box", [None, (-6.0, 1.0, 0.0, 40.0)])
def test_narrow_range_on_the_crossing_finds_it(box):
    """Regression: y in [0.99295101177, 0.99295101179] (the critical root's Re ω goes from
    −4.6e-10 to +3.9e-10) gave 0 Hopf points, or an unexplained count change, because the
    root counts along Re ω = 0 could not tell on which side a root 1e-10 away lies."""
    y_star, xi_star = pendulum_reference(1.0, 0.01, 0.8)
    hopf = hopf_points(pendulum(), "y", (0.99295101177, 0.99295101179), box=box)
    assert len(hopf) == 1
    assert abs(hopf[0].value - y_star) <= 1e-12 and abs(hopf[0].omega - xi_star) <= 1e-12
    assert hopf[0].crossing == "to_unstable"


def test_several_hopf_points_close_together_are_each_certified():
    """Regression: the discrete pendulum has a crossing at every c = βτ2/(τ1(1 − y)) = π/2 + 2πk;
    a scan reaching close to y = 1 failed ("certified unstable roots 2 before and 6 after")
    because the counts were taken beyond the neighbouring crossings."""
    from continuation.certificates.certify import certify_hopf_points
    tau1, tau2, beta = 1.0, 0.01, 0.8
    c = beta * tau2 / tau1
    equation = dataclasses.replace(
        discrete_pendulum(tau1, tau2, beta),
        quasi_coefficients=lambda y, t1, t2, b: {(1, 1): 1 - y, (0, 0): b * t2 / t1})
    points = hopf_points(equation, "y", (0.99, 0.99972), box=(-6.0, 1.0, 0.0, 40.0))
    xi_k = [math.pi / 2 + 2 * math.pi * k for k in range(5)]
    assert [p.omega for p in points] == pytest.approx(xi_k, rel=1e-12)
    assert [p.value for p in points] == pytest.approx([1 - c / x for x in xi_k], abs=1e-13)
    certified = certify_hopf_points(equation, points)
    assert all(p.certified for p in certified)
    for p in certified:
        before, after = p.certificates
        assert after.unstable_roots - before.unstable_roots == 2
    # every root with Re ω ≥ 0 is proven to lie below the box's top here: nothing was missed
    assert points.complete is True and points.height_bound < 40.0


def test_crossings_above_a_given_box_make_the_scan_partial():
    """Regression: with the model's box (Im ω ≤ 40), a scan of the discrete pendulum reaching
    y = 0.99985 listed the seven crossings ξ_k = π/2 + 2πk < 40 and said nothing of ξ_7 ≈ 45.6
    and ξ_8 ≈ 51.8 (y ≈ 0.99982, 0.99985), which are in the range: a short list read as all."""
    tau1, tau2, beta = 1.0, 0.01, 0.8
    c = beta * tau2 / tau1
    equation = dataclasses.replace(
        discrete_pendulum(tau1, tau2, beta),
        quasi_coefficients=lambda y, t1, t2, b: {(1, 1): 1 - y, (0, 0): b * t2 / t1})
    points = hopf_points(equation, "y", (0.99, 0.99985), box=(-6.0, 1.0, 0.0, 40.0))
    xi_in_range = [x for x in (math.pi / 2 + 2 * math.pi * k for k in range(12)) if 1 - c / x <= 0.99985]
    assert len(xi_in_range) == 9
    assert [p.omega for p in points] == pytest.approx([x for x in xi_in_range if x < 40.0], rel=1e-12)
    assert points.complete is False and points.height_bound > max(xi_in_range)
    assert points.box == (-6.0, 1.0, 0.0, 40.0)
