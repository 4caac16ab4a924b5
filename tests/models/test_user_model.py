"""A user's own model in a few lines: (B.25) as a system, Lemma B.2.12 recovered."""
import math

import pytest
import sympy
from scipy.optimize import brentq

from models.compile import OMEGA
from models.delay import Memory, is_constant_multiple, t
from models.user import define_model

x, v = sympy.Function("x"), sympy.Function("v")
a, b = sympy.symbols("a b", positive=True)


def b25(**values):
    return define_model("b25", states=[x, v], rhs=[v(t), -a * v(t) - b * x(t - 1)],
                        values={"a": 0.5, "b": 0.8, **values})


def test_generated_equation_is_b28():
    expr = b25().equations.characteristic_expression()
    assert is_constant_multiple(expr, (OMEGA ** 2 + a * OMEGA) * sympy.exp(OMEGA) + b)


def test_hopf_in_a_is_lemma_b212():
    from continuation.branches.hopf import hopf_points
    bv = 0.8
    xi = brentq(lambda s: s * s - bv * math.cos(s), 1e-12, math.pi / 2)
    a_b = bv * math.sin(xi) / xi
    points = hopf_points(b25().characteristic(), "a", (0.05, 2.0))
    assert len(points) == 1
    assert points[0].value == pytest.approx(a_b, rel=1e-12)
    assert points[0].omega == pytest.approx(xi, rel=1e-12)
    assert points[0].crossing == "to_stable"


def test_memory_kernel_model_and_missing_defaults():
    u = sympy.Function("u")
    k, tm = sympy.symbols("k tm", positive=True)
    m = define_model("kernel", states=[u], rhs=[-k * Memory(u(t), tm, 1)], values={"k": 1.0, "tm": 0.5})
    expr = m.equations.characteristic_expression()
    assert is_constant_multiple(expr, OMEGA * (1 + OMEGA * tm) * sympy.exp(OMEGA) + k)
    with pytest.raises(ValueError, match="values: no default for parameter"):
        define_model("bad", states=[u], rhs=[-k * u(t - 1)], values={})
