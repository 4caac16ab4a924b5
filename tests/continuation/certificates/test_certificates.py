"""Certificates: Pontryagin's criterion, argument principle (double and ball), Hopf agreement.

References: thesis Lemma B.2.12 (equation (B.34)), the pendulum characteristic equation (3.11)
with y* from (3.10)/(B.38).
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from continuation.certificates import count_unstable, enforce_hopf_agreement, pontryagin, verify_hopf
from continuation.certificates.argument import rectangle, winding_number
from continuation.equation.characteristic import from_callables
from continuation.errors import CertificateDisagreement, NumericalFailure
from continuation.equation.quasipolynomial import QuasiPolynomial
from continuation.records import HopfPoint

TAU1, TAU2, BETA = 1.0, 0.01, 0.8


def lemma_quasi(a, b):
    """(ω² + aω)e^ω + b, (B.34)."""
    return QuasiPolynomial({(2, 1): 1.0, (1, 1): a, (0, 0): b}, name=f"(B.34) a={a}, b={b}")


def critical_a(b):
    """a_b = b sin ξ_b / ξ_b with ξ_b² = b cos ξ_b in (0, π/2) (Lemma B.2.12)."""
    xi = brentq(lambda x: x * x - b * math.cos(x), 1e-12, math.pi / 2, xtol=1e-16)
    return b * math.sin(xi) / xi, xi


def pendulum_quasi(y):
    """(1 − y)(ω² + τ1 ω)e^ω + βτ2, (3.11)."""
    return QuasiPolynomial({(2, 1): 1 - y, (1, 1): TAU1 * (1 - y), (0, 0): BETA * TAU2},
                           name=f"pendulum (3.11) y={y}")


def pendulum_y_star():
    """y* = 1 − β τ2/τ1 sin ξ*/ξ*, ξ* = τ1 cot ξ* (3.10), computed."""
    xi = brentq(lambda x: x - TAU1 / math.tan(x), 1e-9, math.pi / 2 - 1e-12, xtol=1e-16)
    return 1 - BETA * TAU2 / TAU1 * math.sin(xi) / xi, xi


def pendulum_equation():
    def f(w, y, tau1, tau2, beta):
        return (1 - y) * (w * w + tau1 * w) * np.exp(w) + beta * tau2

    def df(w, y, tau1, tau2, beta):
        return (1 - y) * ((2 * w + tau1) + (w * w + tau1 * w)) * np.exp(w)
    return from_callables(f, df, name="pendulum (3.11)", parameters=("y", "tau1", "tau2", "beta"),
                          values={"y": 0.5, "tau1": TAU1, "tau2": TAU2, "beta": BETA},
                          kind="quasi-polynomial")


# ---- quasi-polynomials -----------------------------------------------------------------
def test_normalisation_shifts_negative_powers():
    q = QuasiPolynomial({(2, 0): 1.0, (1, 0): 0.5, (0, -1): 2.0})   # ω² + ω/2 + 2e^{−ω}
    assert q.coefficients == {(0, 0): 2.0, (1, 1): 0.5, (2, 1): 1.0}
    assert (q.M, q.N, q.shift) == (2, 1, 1) and q.is_retarded()
    w = 0.3 + 0.7j
    assert abs(q.delay_form(w) - (w * w + w / 2 + 2 * np.exp(-w))) < 1e-14
    assert abs(q.evaluate(w) - np.exp(w) * q.delay_form(w)) < 1e-14


def test_derivatives_and_mpmath_agree():
    import mpmath
    q = lemma_quasi(0.7, 1.3)
    w, h = 0.4 - 1.1j, 1e-6
    assert abs(q.derivative(w) - (q.evaluate(w + h) - q.evaluate(w - h)) / (2 * h)) < 1e-8
    assert abs(q.delay_form_derivative(w) - (q.delay_form(w + h) - q.delay_form(w - h)) / (2 * h)) < 1e-8
    with mpmath.workdps(30):
        assert abs(complex(q.evaluate_mp(w)) - q.evaluate(w)) < 1e-14
        assert abs(complex(q.derivative_mp(w)) - q.derivative(w)) < 1e-13
    eq = q.to_characteristic("lemma")
    assert eq.kind == "quasi-polynomial" and abs(eq.bind().f(w) - q.evaluate(w)) == 0


def test_bad_input_and_non_retarded():
    with pytest.raises(ValueError, match="coefficients"):
        QuasiPolynomial({(0.5, 0): 1.0})
    with pytest.raises(ValueError, match="coefficients"):
        QuasiPolynomial({(1, 0): 0.0})
    neutral = QuasiPolynomial({(1, 1): 1.0, (1, 0): 0.5, (0, 0): 1.0})
    assert not neutral.is_retarded()
    with pytest.raises(ValueError, match="retarded"):
        neutral.unstable_radius()
    no_principal = QuasiPolynomial({(2, 0): 1.0, (0, 1): 1.0})
    with pytest.raises(ValueError, match="p_MN"):
        pontryagin(no_principal)


def test_radius_bound_holds_on_sample_points():
    q = pendulum_quasi(0.995)
    R = q.unstable_radius()
    rng = np.random.default_rng(1)
    r = R * (1 + 3 * rng.random(2000))
    angle = (rng.random(2000) - 0.5) * math.pi
    w = r * np.exp(1j * angle)
    principal = (1 - 0.995) * np.abs(w) ** 2
    assert np.all(np.abs(q.delay_form(w) - (1 - 0.995) * w ** 2) < principal)


# ---- winding numbers -------------------------------------------------------------------
def test_winding_number_of_polynomial():
    f = lambda z: (z - 0.5) * (z - 1 - 1j) * (z + 2)
    df = lambda z: (z - 1 - 1j) * (z + 2) + (z - 0.5) * (z + 2) + (z - 0.5) * (z - 1 - 1j)
    assert winding_number(f, rectangle(0, 3, -3, 3), df=df).count == 2
    assert winding_number(f, rectangle(-3, 3, -3, 3), df=df).count == 3
    with pytest.raises(NumericalFailure, match="contour"):
        winding_number(f, rectangle(0.5, 3, -3, 3), df=df, max_points=5000)


# ---- Lemma B.2.12 -----------------------------------------------------------------------
@pytest.mark.parametrize("b", [0.5, 1.0, 2.5])
def test_lemma_B212_stable_iff_a_above_a_b(b):
    a_b, _ = critical_a(b)
    for a in a_b * np.array([-0.5, 0.2, 0.8, 0.97, 1.03, 1.4, 3.0]):
        assert abs(a - a_b) > 1e-6
        cert = pontryagin(lemma_quasi(a, b))
        assert cert.stable == (a > a_b), (a, b, cert)
        argument = count_unstable(quasi=lemma_quasi(a, b))
        assert argument.unstable_roots == cert.unstable_roots
        if a > 0:   # Lemma B.2.12: G has only real zeros iff a > 0
            assert cert.evidence["G"]["strip_counts"][cert.evidence["G"]["k"]]["real"] == \
                cert.evidence["G"]["strip_counts"][cert.evidence["G"]["k"]]["expected"]
        if 0 < a < a_b:
            assert cert.unstable_roots == 2 and cert.method == "pontryagin+argument-principle"
        if a > a_b:
            assert cert.method == "pontryagin" and cert.evidence["interlacing"]
            assert all(s > 0 for s in cert.evidence["G"]["signs"])


def test_lemma_B212_on_the_axis_at_a_b():
    b = 1.0
    a_b, xi_b = critical_a(b)
    q = lemma_quasi(a_b, b)
    assert abs(q.evaluate(1j * xi_b)) < 1e-14
    with pytest.raises(NumericalFailure, match="imaginary axis"):
        pontryagin(q)
    with pytest.raises(NumericalFailure):
        count_unstable(quasi=q, initial_points=16)


# ---- pendulum (3.11) -------------------------------------------------------------------
def test_pendulum_y_star_is_where_the_engine_finds_the_hopf_point():
    """The closed form (3.10) against the engine: the reference is a root on the imaginary
    axis, and ``hopf_points`` along y finds exactly that crossing, at that frequency."""
    from continuation.branches.hopf import hopf_points
    y_star, xi_star = pendulum_y_star()
    assert abs(y_star - 0.993) < 5e-4   # thesis: y* ≈ 0.993
    w = 1j * xi_star
    assert abs((1 - y_star) * (w * w + TAU1 * w) * np.exp(w) + BETA * TAU2) < 1e-15
    found = hopf_points(pendulum_equation(), "y", (0.98, 0.999), box=(-1.0, 0.5, 0.1, 3.0))
    assert len(found) == 1
    assert abs(found[0].value - y_star) < 1e-10
    assert abs(found[0].omega - xi_star) < 1e-8   # omega is ξ, the root being iξ
    assert found[0].crossing == "to_unstable"


@pytest.mark.parametrize("dy, expected", [(-0.3, 0), (-1e-3, 0), (-1e-5, 0), (1e-5, 2), (1e-3, 2),
                                          (5e-3, 2)])
def test_pendulum_counts_both_routes(dy, expected):
    y = pendulum_y_star()[0] + dy
    q = pendulum_quasi(y)
    assert pontryagin(q).unstable_roots == expected
    bound = pendulum_equation().bind(y=y)
    cert = count_unstable(bound, quasi=q)
    assert cert.unstable_roots == expected and cert.proof
    general = count_unstable(bound, radius=q.unstable_radius())   # no coefficient knowledge
    assert general.unstable_roots == expected and not general.proof


@pytest.mark.parametrize("dy, expected", [(-1e-4, 0), (1e-4, 2)])
def test_pendulum_ball_arithmetic_agrees(dy, expected):
    pytest.importorskip("flint", reason="python-flint not installed")
    q = pendulum_quasi(pendulum_y_star()[0] + dy)
    cert = count_unstable(quasi=q, exact=True)
    assert cert.unstable_roots == expected
    assert cert.method == "argument-principle-ball" and cert.proof


def test_ball_arithmetic_general_function():
    flint = pytest.importorskip("flint", reason="python-flint not installed")
    y = pendulum_y_star()[0] + 1e-3
    q = pendulum_quasi(y)
    f_acb = lambda z: flint.acb(1 - y) * (z * z + z) + flint.acb(BETA * TAU2) * (-z).exp()
    cert = count_unstable(pendulum_equation().bind(y=y), radius=q.unstable_radius(), exact=True,
                          f_acb=f_acb)
    assert cert.unstable_roots == 2


def test_general_function_needs_radius_and_matching_quasi():
    bound = pendulum_equation().bind(y=0.5)
    with pytest.raises(ValueError, match="radius"):
        count_unstable(bound)
    with pytest.raises(ValueError, match="quasi"):
        count_unstable(bound, quasi=lemma_quasi(1.0, 1.0))


# ---- Hopf agreement --------------------------------------------------------------------
def _pendulum_hopf(value, crossing="to_unstable"):
    y_star, xi = pendulum_y_star()
    return HopfPoint(parameter="y", value=value, omega=xi, crossing=crossing,
                     transversality=1.0 if crossing == "to_unstable" else -1.0,
                     bracket=(value - 1e-9, value + 1e-9))


def test_verify_hopf_pendulum():
    y_star, _ = pendulum_y_star()
    counter = lambda bound: count_unstable(bound, quasi=pendulum_quasi(bound.param("y")))
    certified, (before, after) = verify_hopf(pendulum_equation(), _pendulum_hopf(y_star), counter=counter)
    assert certified and (before.unstable_roots, after.unstable_roots) == (0, 2)
    # the callable form with quasi-polynomials and Pontryagin's criterion
    certified, _ = verify_hopf(pendulum_quasi, _pendulum_hopf(y_star), counter=pontryagin)
    assert certified


@pytest.mark.parametrize("shift, crossing", [(0.003, "to_unstable"), (-0.003, "to_unstable"),
                                             (0.0, "to_stable")])
def test_wrong_hopf_input_is_caught(shift, crossing):
    y_star, _ = pendulum_y_star()
    hopf = _pendulum_hopf(y_star + shift, crossing)
    certified, _ = verify_hopf(pendulum_quasi, hopf)
    assert not certified
    with pytest.raises(CertificateDisagreement, match="y = "):
        enforce_hopf_agreement(pendulum_quasi, hopf)


def test_verify_hopf_bad_delta():
    with pytest.raises(ValueError, match="delta"):
        verify_hopf(pendulum_quasi, _pendulum_hopf(0.99), delta=-1.0)


def test_pontryagin_with_coefficients_of_very_different_scales_finishes():
    """The discrete pendulum at τ1 = 1e10: F's real-zero search would examine millions of
    cells (its derivative bound is ~1e20 times the function); it stops at a budget and says
    F is inconclusive, and the verdict rests on G and the argument principle, which agree."""
    from continuation.certificates.certify import certify
    from models.pendulum.model import PendulumDiscrete
    fn = PendulumDiscrete(tau1=1e10).characteristic().bind()
    cert = certify(fn)
    assert cert.proof and cert.unstable_roots == 0
    pont = cert.evidence["pontryagin"]
    assert "more than" in pont["F"]["inconclusive"] and pont["verdict"] == "stable"
