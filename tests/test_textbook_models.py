"""Textbook delay equations, defined as a user would with ``define_model``, against references
independent of the code under test: closed forms, hand-written characteristic functions solved
with scipy, and known normal-form coefficients.

- Hayes' equation x' = a x + b x(t − 1): the whole stability region, bounded by the Hopf curve
  a = ξ cot ξ, b = −ξ/sin ξ (0 < ξ < π) and by the line b = −a where a real root crosses 0.
- Wright's equation x' = −α x(t − 1)(1 + x): Hopf at α = π/2 with ξ = π/2, supercritical,
  with the orbit's amplitude ≈ √(40(α − π/2)/(3π − 2)); the same with the delay as the
  bifurcation parameter (x' = −x(t − τ)(1 + x): τ = π/2, ξ = 1).
- The delayed logistic (Hutchinson) equation x' = r x (1 − x(t − 1)/K): Hopf at r = π/2 about
  x* = K; a wrong equilibrium is refused, a missing one solved for.
- Mackey–Glass x' = β x(t − τ)/(1 + x(t − τ)^10) − γ x: Hopf in the delay at
  τ = arccos(γ/b)/√(b² − γ²), b = β(2 − n)/4 at x* = 1.
- A two-neuron network with three delays (τ1, τ2 between the cells, τs self-coupling): the
  generated characteristic function is the standard form, with no exp(ω·Max(...)) factor.
- Neutral equations are refused, never linearised without their neutral term.
"""
from __future__ import annotations

import cmath
import math

import numpy as np
import pytest
import sympy
from scipy.optimize import brentq, root

from continuation.branches.hopf import hopf_points
from continuation.certificates.certify import certify, certify_hopf_points, classify_hopf_points
from continuation.normal_form import first_lyapunov
from models.compile import OMEGA
from models.delay import t
from models.user import define_model

x = sympy.Function("x")


# --- Hayes' equation --------------------------------------------------------------------------

a_, b_ = sympy.symbols("a b")


def hayes(**values):
    return define_model("hayes", states=[x], rhs=[a_ * x(t) + b_ * x(t - 1)],
                        values={"a": -1.0, "b": -0.5, **values})


def hayes_hopf_b(a: float) -> tuple[float, float]:
    """(b, ξ) on the Hopf curve at a < 1: ξ cot ξ = a with ξ in (0, π), b = −ξ/sin ξ."""
    xi = brentq(lambda s: s * math.cos(s) - a * math.sin(s), 1e-9, math.pi - 1e-9, xtol=1e-15, rtol=1e-15)
    return -xi / math.sin(xi), xi


def test_hayes_hopf_point_and_real_crossing_in_b():
    """At a = −1 the stable interval in b is (b_H, 1): a pair crosses at b_H, a real root at
    b = −a = 1 (kind "real", one root: the certified count changes by one)."""
    model = hayes()
    equation = model.characteristic()
    points = hopf_points(equation, "b", (-3.0, 2.0))
    b_h, xi_h = hayes_hopf_b(-1.0)
    hopf = [p for p in points if p.kind == "hopf"]
    real = [p for p in points if p.kind == "real"]
    assert len(hopf) == 1 and len(real) == 1
    assert hopf[0].value == pytest.approx(b_h, rel=1e-12)
    assert hopf[0].omega == pytest.approx(xi_h, rel=1e-12)
    assert hopf[0].crossing == "to_stable"
    assert real[0].value == pytest.approx(1.0, abs=1e-13)
    # dω/db = −Δ_b/Δ_ω at ω = 0 for Δ = ω − a − b e^{−ω}: 1/(1 + b) = 1/2
    assert real[0].transversality == pytest.approx(0.5, rel=1e-12)
    assert real[0].crossing == "to_unstable"
    certified = certify_hopf_points(equation, points)
    assert all(p.certified for p in certified)


def _hayes_stable(a: float, b: float) -> bool:
    """The closed-form stability region: a < 1 and b_H(a) < b < −a."""
    return a < 1 and hayes_hopf_b(a)[0] < b < -a


def test_hayes_full_stability_region_from_boundary_and_counts():
    """The boundary in (a, b) has exactly two curves: the Hopf curve (every point on
    a = ξ cot ξ, b = −ξ/sin ξ) and the real line b = −a; certified counts agree with the
    closed-form region on a grid."""
    from continuation.boundaries.scan import stability_boundary
    equation = hayes().characteristic()
    curves = stability_boundary(equation, ("a", -2.0, 0.9), ("b", -4.0, 1.5), box=(-2.0, 2.0, -0.25, 20.0))
    kinds = sorted(c.kind for c in curves)
    assert kinds == ["hopf", "real"]
    for curve in curves:
        if curve.kind == "real":
            assert np.max(np.abs(curve.x + curve.y)) < 1e-12
            # from the top edge b = 1.5 (a = −1.5) to the right edge a = 0.9
            ends = sorted([(curve.x[0], curve.y[0]), (curve.x[-1], curve.y[-1])])
            assert ends[0] == pytest.approx((-1.5, 1.5), abs=1e-12)
            assert ends[1] == pytest.approx((0.9, -0.9), abs=1e-12)
        else:
            xi = curve.xi
            assert np.max(np.abs(curve.x - xi / np.tan(xi))) < 1e-9
            assert np.max(np.abs(curve.y + xi / np.sin(xi))) < 1e-9
    for a in (-1.8, -0.7, 0.3, 0.8):
        for b in (-3.5, -1.2, -0.2, 0.5, 1.2):
            if abs(b + a) < 1e-3 or abs(b - hayes_hopf_b(a)[0]) < 1e-3:
                continue
            fn = equation.bind({"a": a, "b": b})
            assert (certify(fn).unstable_roots == 0) == _hayes_stable(a, b), (a, b)


def test_hayes_narrow_range_around_the_hopf_point_finds_it():
    """The result must not depend on the range's width: a range of width 2e-11 around b_H."""
    b_h, xi_h = hayes_hopf_b(-1.0)
    points = hopf_points(hayes().characteristic(), "b", (b_h - 1e-11, b_h + 1e-11))
    assert len(points) == 1
    assert points[0].value == pytest.approx(b_h, abs=1e-13)
    assert points[0].omega == pytest.approx(xi_h, rel=1e-12)


# --- Wright's equation ------------------------------------------------------------------------

alpha, tau = sympy.symbols("alpha tau")
WRIGHT_AMPLITUDE = math.sqrt(40 / (3 * math.pi - 2))   # amplitude / √(α − π/2), to leading order


def wright():
    return define_model("wright", states=[x], rhs=[-alpha * x(t - tau) * (1 + x(t))],
                        values={"alpha": 1.0, "tau": 1.0})


@pytest.mark.parametrize("parameter, value, xi", [("alpha", math.pi / 2, math.pi / 2),
                                                  ("tau", math.pi / 2, 1.0)])
def test_wright_hopf_supercritical_in_alpha_and_in_the_delay(parameter, value, xi):
    """α = π/2 (ξ = π/2) and, with the delay as parameter, τ = π/2 (ξ = 1): supercritical,
    and the normal form's amplitude is the known √(40ε/(3π − 2)) (time rescaling s = t/τ
    maps one onto the other, so the coefficient is the same)."""
    model = wright()
    equation = model.characteristic()
    (point,) = hopf_points(equation, parameter, (1.0, 2.0))
    assert point.value == pytest.approx(value, rel=1e-12)
    assert point.omega == pytest.approx(xi, rel=1e-12)
    assert point.crossing == "to_unstable"
    (classified,) = classify_hopf_points(certify_hopf_points(equation, [point]), model.system_at(parameter))
    assert classified.certified and classified.criticality == "supercritical"
    system_at = model.system_at(parameter)
    nf = first_lyapunov(system_at(point.value), point.omega, parameter=parameter, value=point.value,
                        system_at=system_at)
    epsilon = 1e-4
    assert nf.predicted_amplitude(point.value + epsilon) / math.sqrt(epsilon) == pytest.approx(
        WRIGHT_AMPLITUDE, rel=1e-6)


# --- the delayed logistic equation ------------------------------------------------------------

r_, K_ = sympy.symbols("r K")


def logistic(**options):
    return define_model("logistic", states=[x], rhs=[r_ * x(t) * (1 - x(t - 1) / K_)],
                        values={"r": 1.0, "K": 2.0}, **options)


def test_logistic_hopf_about_a_parameter_dependent_equilibrium():
    """x* = K (given as an expression): Δ = ω + r e^{−ω}, Hopf at r = π/2 for every K, and K
    stays a parameter of the equation."""
    model = logistic(equilibrium={"x": K_})
    equation = model.characteristic()
    assert set(equation.parameters) == {"r", "K"}
    for k in (0.5, 2.0, 7.0):
        (point,) = hopf_points(equation, "r", (1.0, 2.0), values={"K": k})
        assert point.value == pytest.approx(math.pi / 2, rel=1e-12)
        assert point.omega == pytest.approx(math.pi / 2, rel=1e-12)


def test_logistic_wrong_equilibrium_is_refused():
    """Regression: equilibrium={"x": 2} at K = 1 was linearised as given and produced a Hopf
    point at r = 1.2092 of no meaning; rhs(x*) = 0 is now checked."""
    with pytest.raises(ValueError, match=r"equilibrium: \{'x': '3'\} is not an equilibrium at"):
        logistic(equilibrium={"x": 3})
    model = logistic(equilibrium={"x": 2})      # right at K = 2 only
    assert model.characteristic().parameters == ("r",)   # K cannot vary: x* does not follow it
    with pytest.raises(ValueError, match="is not an equilibrium"):
        model.with_values(K=3.0).characteristic()


def test_equilibrium_solved_when_zero_is_none():
    """x' = r(1 − x(t − 1)): x = 0 is no equilibrium; sympy's unique one, x* = 1, is used."""
    model = define_model("relax", states=[x], rhs=[r_ * (1 - x(t - 1))], values={"r": 1.0})
    assert model.equations.equilibrium == {"x": 1}
    (point,) = hopf_points(model.characteristic(), "r", (1.0, 2.0))
    assert point.value == pytest.approx(math.pi / 2, rel=1e-12)


# --- Mackey–Glass ---------------------------------------------------------------------------

beta_, gamma_ = sympy.symbols("beta gamma")


def mackey_glass():
    lagged = x(t - tau)
    return define_model("mackey-glass", states=[x],
                        rhs=[beta_ * lagged / (1 + lagged ** 10) - gamma_ * x(t)],
                        values={"beta": 0.2, "gamma": 0.1, "tau": 2.0},
                        equilibrium={"x": (beta_ / gamma_ - 1) ** sympy.Rational(1, 10)})


def test_mackey_glass_hopf_in_the_delay():
    """Linearised about x* = (β/γ − 1)^{1/10} = 1: λ = −γ + b e^{−λτ}, b = β(2 − n)/4 = −0.4;
    Hopf at ξ = √(b² − γ²), τ = arccos(γ/b)/ξ."""
    b = 0.2 * (2 - 10) / 4
    xi = math.sqrt(b * b - 0.01)
    tau_h = math.acos(0.1 / b) / xi
    equation = mackey_glass().characteristic()
    (point,) = hopf_points(equation, "tau", (1.0, 10.0))
    assert point.value == pytest.approx(tau_h, rel=1e-12)
    assert point.omega == pytest.approx(xi, rel=1e-12)
    assert certify_hopf_points(equation, [point])[0].certified


def test_mackey_glass_without_equilibrium_is_refused():
    """x = 0 is an equilibrium of Mackey–Glass, so it is the default; a model whose constant
    solutions are several and none is 0 must name one."""
    with pytest.raises(ValueError, match="give equilibrium="):
        define_model("two", states=[x], rhs=[1 - x(t - 1) ** 2], values={})


# --- two neurons, three delays --------------------------------------------------------------

x1, x2 = sympy.Function("x1"), sympy.Function("x2")
a11, a22, a12, a21, tau1, tau2, taus = sympy.symbols("a11 a22 a12 a21 tau1 tau2 taus")
NEURON_VALUES = {"a11": -0.5, "a22": -0.5, "a12": 1.0, "a21": -1.5, "tau1": 1.2, "tau2": 2.0, "taus": 3.2}


def neurons():
    return define_model("neurons", states=[x1, x2],
                        rhs=[-x1(t) + a11 * sympy.tanh(x1(t - taus)) + a12 * sympy.tanh(x2(t - tau2)),
                             -x2(t) + a21 * sympy.tanh(x1(t - tau1)) + a22 * sympy.tanh(x2(t - taus))],
                        values=NEURON_VALUES)


def neuron_delta(w, p):
    """Hand-written standard form: (ω + 1 − a11 e^{−ωτs})(ω + 1 − a22 e^{−ωτs}) − a12 a21 e^{−ω(τ1+τ2)}."""
    es = cmath.exp(-w * p["taus"])
    return ((w + 1 - p["a11"] * es) * (w + 1 - p["a22"] * es)
            - p["a12"] * p["a21"] * cmath.exp(-w * (p["tau1"] + p["tau2"])))


def _reference_hopf(parameter, p_guess, xi_guess):
    def residual(u):
        xi, value = u
        d = neuron_delta(1j * xi, {**NEURON_VALUES, parameter: value})
        return [d.real, d.imag]
    found = root(residual, [xi_guess, p_guess], tol=1e-14)
    xi, value = found.x
    assert abs(complex(*residual(found.x))) < 1e-13   # converged, whatever hybr's flag says
    return value, xi


def test_neurons_generated_characteristic_is_the_standard_form():
    """Regression: with three delay parameters the generated function carried a spurious
    exp(ω·Max(τ1, τ2, τs, 2τs)) on top of the cleared determinant."""
    expr = neurons().equations.characteristic_expression()
    assert not expr.has(sympy.Max)
    w = OMEGA
    es = sympy.exp(-w * taus)
    standard = (w + 1 - a11 * es) * (w + 1 - a22 * es) - a12 * a21 * sympy.exp(-w * (tau1 + tau2))
    assert sympy.simplify(sympy.expand(expr - standard, power_exp=True)) == 0


@pytest.mark.parametrize("parameter, interval", [("a21", (-3.0, -0.5)), ("taus", (0.5, 6.0))])
def test_neurons_hopf_scans_in_a_coupling_and_in_the_self_delay(parameter, interval):
    equation = neurons().characteristic()
    points = hopf_points(equation, parameter, interval)
    assert len(points) == 1
    value, xi = _reference_hopf(parameter, points[0].value + 0.01, points[0].omega * 1.01)
    assert points[0].value == pytest.approx(value, rel=1e-10)
    assert points[0].omega == pytest.approx(xi, rel=1e-10)
    assert certify_hopf_points(equation, points)[0].certified


def test_neurons_certified_count_matches_reference_roots():
    """The proven radius |P| > Σ|Q_k| on Re ω ≥ 0 certifies incommensurate delays: 2 unstable
    roots at the default values (the crossing at a21 ≈ −0.568 to_stable as a21 grows)."""
    fn = neurons().characteristic().bind()
    cert = certify(fn)
    assert cert.unstable_roots == 2
    # the reference: a root in Re ω > 0 of the hand-written Δ
    def residual(u):
        d = neuron_delta(complex(*u), NEURON_VALUES)
        return [d.real, d.imag]
    found = root(residual, [0.1, 0.7], tol=1e-14)
    assert found.success and found.x[0] > 0 and abs(neuron_delta(complex(*found.x), NEURON_VALUES)) < 1e-12


# --- neutral equations ----------------------------------------------------------------------

def test_neutral_term_is_refused_not_dropped():
    """Regression: rhs = −x(t) + c x'(t − 1) gave the characteristic ω + 1, the neutral term
    silently dropped."""
    c = sympy.Symbol("c")
    with pytest.raises(ValueError, match=r"rhs\[0\]: derivative terms such as Derivative\(x\(t - 1\), t\) "
                                         r"\(neutral equations\) are not supported"):
        define_model("neutral", states=[x], rhs=[-x(t) + c * sympy.Derivative(x(t - 1), t)],
                     values={"c": 0.5})
