"""More textbook delay equations against closed forms.

- An Ikeda-type equation x' = −x − a sin x(t − τ) at τ = 20, linearised at 0:
  Δ = ω + 1 + a e^{−ωτ}.  On ω = iξ, a cos ξτ = −1 and a sin ξτ = ξ, so the Hopf points are
  a_k = √(1 + ξ_k²) with tan ξ_k τ = −ξ_k, ξ_k τ in ((2k + ½)π, (2k + 1)π), one per branch k;
  in the delay at fixed a > 1, τ_n = (arccos(−1/a) + 2πn)/√(a² − 1).  Every point in the
  scanned range is listed, at its closed-form value, and certified by the counts on either
  side (taken between its neighbours).  With the other sign, a real root crosses 0 at
  a = 1 just before the first pair: both kinds are listed and certified.
- A chain of memory kernels written by hand (the inner kernel a state of its own): the
  characteristic function is the one with the product of the kernels' Laplace factors,
  ω + 1 + a e^{−2ω}/(1 + ωτ_m)²; the nested form Memory(Memory(...)) is refused in words.
"""
from __future__ import annotations

import math

import pytest
import sympy
from scipy.optimize import brentq

from continuation.branches.hopf import hopf_points
from continuation.certificates.certify import certify_hopf_points
from models.compile import OMEGA
from models.delay import Memory, t
from models.user import define_model

x, y, z = sympy.Function("x"), sympy.Function("y"), sympy.Function("z")
a_, tau_, m_ = sympy.symbols("a tau m", positive=True)

TAU = 20.0


def ikeda():
    return define_model("ikeda", states=[x], rhs=[-x(t) - a_ * sympy.sin(x(t - tau_))],
                        values={"a": 1.5, "tau": TAU})


def ikeda_hopf_in_a(a_range: tuple[float, float], tau: float = TAU) -> list[tuple[float, float]]:
    """(a_k, ξ_k) in the range, from sin ξτ + ξ cos ξτ = 0 (tan ξτ = −ξ without its poles),
    which is +1 at ξτ = (2k + ½)π and −ξ at ξτ = (2k + 1)π."""
    out, k = [], 0
    while True:
        lo, hi = (2 * k + 0.5) * math.pi / tau, (2 * k + 1) * math.pi / tau
        if math.sqrt(1 + lo * lo) > a_range[1]:
            return out
        xi = brentq(lambda w: math.sin(w * tau) + w * math.cos(w * tau), lo, hi, xtol=1e-15, rtol=1e-15)
        a = math.sqrt(1 + xi * xi)
        if a_range[0] < a < a_range[1]:
            out.append((a, xi))
        k += 1


def ikeda_hopf_in_tau(a: float, tau_range: tuple[float, float]) -> list[tuple[float, float]]:
    xi = math.sqrt(a * a - 1)
    first = math.acos(-1 / a) / xi
    period = 2 * math.pi / xi
    n = max(0, math.ceil((tau_range[0] - first) / period))
    out = []
    while first + n * period < tau_range[1]:
        out.append((first + n * period, xi))
        n += 1
    return out


@pytest.mark.parametrize("parameter, scan, fixed, reference", [
    ("a", (1.0, 4.0), {}, ikeda_hopf_in_a((1.0, 4.0))),
    ("a", (2.5, 3.7), {}, ikeda_hopf_in_a((2.5, 3.7))),
    ("tau", (5.0, 30.0), {"a": 3.0}, ikeda_hopf_in_tau(3.0, (5.0, 30.0))),
    # long delays: e^{ωτ} of the generated Δ overflows at Re ω = 20 once τ > 35; the counts
    # stop at the proven radius (regression: exit 3 at τ ≳ 36)
    ("tau", (30.0, 60.0), {"a": 2.0}, ikeda_hopf_in_tau(2.0, (30.0, 60.0))),
])
def test_ikeda_every_hopf_point_listed_and_certified(parameter, scan, fixed, reference):
    equation = ikeda().characteristic()
    values = {"a": 1.5, "tau": TAU, **fixed}
    points = hopf_points(equation, parameter, scan, values=values)
    assert len(reference) >= 3
    assert [p.kind for p in points] == ["hopf"] * len(reference)
    for point, (value, xi) in zip(points, reference):
        assert point.value == pytest.approx(value, rel=1e-10)
        assert point.omega == pytest.approx(xi, rel=1e-10)
        assert point.crossing == "to_unstable"
    certified = certify_hopf_points(equation, points, values=values)
    assert all(p.certified for p in certified)
    # each pair of counts shows exactly this crossing: 2k unstable roots before the k-th
    # point of the a-scan (k = 0, 1, ... from a = 1 where the origin is stable)
    if parameter == "a" and scan[0] == 1.0:
        for k, point in enumerate(certified):
            before, after = (c.unstable_roots for c in point.certificates)
            assert (before, after) == (2 * k, 2 * k + 2)


def test_ikeda_with_the_other_sign_lists_the_real_crossing_and_the_hopf_points_after_it():
    """x' = −x + a sin x(t − τ): Δ = ω + 1 − a e^{−ωτ}; a real root crosses 0 at a = 1, and
    pairs at a_k = √(1 + ξ_k²), a cos ξτ = 1, a sin ξτ = −ξ (ξτ in ((2k + 3/2)π, (2k + 2)π)),
    the first only 0.044 after the real crossing at τ = 20."""
    model = define_model("ikeda_plus", states=[x], rhs=[-x(t) + a_ * sympy.sin(x(t - tau_))],
                         values={"a": 0.5, "tau": TAU})
    equation = model.characteristic()
    reference = []
    for k in range(20):
        lo, hi = (2 * k + 1.5) * math.pi / TAU, (2 * k + 2) * math.pi / TAU
        # sin ξτ + ξ cos ξτ: −1 at ξτ = (2k + 3/2)π, +ξ at (2k + 2)π
        xi = brentq(lambda w: math.sin(w * TAU) + w * math.cos(w * TAU), lo, hi, xtol=1e-15, rtol=1e-15)
        if math.sqrt(1 + xi * xi) < 2.5:
            reference.append((math.sqrt(1 + xi * xi), xi))
    points = hopf_points(equation, "a", (0.5, 2.5))
    real = [p for p in points if p.kind == "real"]
    hopf = [p for p in points if p.kind == "hopf"]
    assert len(real) == 1 and real[0].value == pytest.approx(1.0, abs=1e-12)
    assert len(hopf) == len(reference) >= 5
    for point, (value, xi) in zip(hopf, reference):
        assert point.value == pytest.approx(value, rel=1e-10)
        assert point.omega == pytest.approx(xi, rel=1e-10)
    certified = certify_hopf_points(equation, points)
    assert all(p.certified for p in certified)
    counts = [tuple(c.unstable_roots for c in p.certificates) for p in certified]
    assert counts == [(0, 1)] + [(1 + 2 * k, 3 + 2 * k) for k in range(len(hopf))]


def _ratio_is_constant(expr, closed_form, parameters, samples=(0.3 + 0.7j, -0.2 + 2.1j, 1.4 - 0.5j)):
    f = sympy.lambdify([OMEGA], (expr / closed_form).xreplace(parameters), modules="mpmath")
    ratios = [complex(f(s)) for s in samples]
    return all(abs(r - ratios[0]) <= 1e-12 * abs(ratios[0]) for r in ratios) and abs(ratios[0]) > 0


def test_memory_chain_written_by_hand_has_the_product_of_laplace_factors():
    """y = Memory(x, τ_m, 1) as a state, y' = (x(t − 1) − y)/τ_m, then Memory(y, τ_m, 1):
    Δ ∝ (ω + 1)(1 + ωτ_m)² e^{2ω} + a (the two Laplace factors e^{−ω}/(1 + ωτ_m))."""
    values = {"a": 1.3, "m": 0.4}
    closed = (OMEGA + 1) * (1 + OMEGA * m_) ** 2 * sympy.exp(2 * OMEGA) + a_
    kernel = define_model("chain_kernel", states=[x, y],
                          rhs=[-x(t) - a_ * Memory(y(t), m_, 1), (x(t - 1) - y(t)) / m_], values=values)
    states = define_model("chain_states", states=[x, y, z],
                          rhs=[-x(t) - a_ * z(t), (x(t - 1) - y(t)) / m_, (y(t - 1) - z(t)) / m_],
                          values=values)
    subs = {a_: values["a"], m_: values["m"]}
    for model in (kernel, states):
        assert _ratio_is_constant(model.equations.characteristic_expression(), closed, subs)


def test_nested_memory_kernel_is_refused_naming_it():
    with pytest.raises(ValueError, match=r"nested memory kernels such as Memory\(Memory\(x\(t\), m, 1\), m, 1\)"):
        define_model("nested", states=[x], rhs=[-x(t) - a_ * Memory(Memory(x(t), m_, 1), m_, 1)],
                     values={"a": 1.0, "m": 0.5})
