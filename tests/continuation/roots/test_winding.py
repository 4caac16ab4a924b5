"""The one winding core (continuation.roots.winding) and its segment tests."""
import math

import numpy as np
import pytest

from continuation.equation.characteristic import from_callables
from continuation.equation.expr import parse_expression
from continuation.roots.box import RootOptions, count_roots, roots_in_box
from continuation.roots.winding import (LipschitzTest, LogLinearTest, PhaseTest, Unresolved,
                                        partition, refine)


def _product(zeros):
    """Δ(ω) = Π (ω − a) and Δ' for explicit zeros (the reference count is known exactly)."""
    def f(w):
        return complex(np.prod([w - a for a in zeros]))

    def df(w):
        return complex(sum(np.prod([w - b for j, b in enumerate(zeros) if j != i])
                           for i in range(len(zeros))))
    return from_callables(f, df).bind()


def _dense_winding(f, box, per_edge=40_000):
    """Reference count: arg Δ sampled densely on the boundary, unwrapped (no adaptivity)."""
    z = partition(np.array([complex(box[0], box[2]), complex(box[1], box[2]),
                            complex(box[1], box[3]), complex(box[0], box[3]),
                            complex(box[0], box[2])]), per_edge)
    values = np.array([f(complex(x)) for x in z])
    return np.sum(np.diff(np.unwrap(np.angle(values)))) / (2 * math.pi)


@pytest.mark.parametrize("centre", [0.2, 0.37, 0.43, 0.61])
@pytest.mark.parametrize("samples", [1, 2, 4, 8])
def test_pair_of_zeros_below_an_edge_is_not_counted(centre, samples):
    """Two zeros 5e-4 outside the bottom edge, 6e-3 apart, one zero inside: their phase changes
    (≈ −π each) cancel modulo 2π and Δ'/Δ at distant samples does not see them, so a phase-step
    test counts 2.  The log-linear test counts 1, the number of zeros given."""
    fn = _product([centre + 0.003 - 0.0005j, centre - 0.003 - 0.0005j, 0.5 + 0.5j])
    options = RootOptions(initial_samples=samples)
    assert count_roots(fn, (0.0, 1.0, 0.0, 1.0), options) == 1


def test_phantom_cluster_where_delta_spans_many_orders():
    """(((s + 0.5)e^{1.5s} + 1)² e^{0.4s} − 2.19795 e^{3s}) e^{3s} on [0,10]×[2e-5,20]: |Δ| goes
    from 1e-2 to e^{60} and the left edge passes near zeros just outside; the phase-step test
    lost two turns there and reported "a cluster of 2 zeros" that does not exist.  Reference:
    the dense-sampled winding number and mpmath's residual at the root."""
    import mpmath
    text = "(((s + 0.5)*exp(1.5*s) + 1)**2*exp(0.4*s) - 2.19795*exp(3*s))*exp(3*s)"
    fn = parse_expression(text).bind()
    box = (0.0, 10.0, 2e-5, 20.0)
    reference = _dense_winding(fn.f, box)
    assert abs(reference - 1) < 1e-3
    result = roots_in_box(fn, box)
    assert result.count == 1 and len(result.roots) == 1
    s = mpmath.mpc(result.roots[0].omega)
    with mpmath.workdps(30):
        value = ((s + 0.5) * mpmath.exp(1.5 * s) + 1) ** 2 * mpmath.exp(0.4 * s) - 2.19795 * mpmath.exp(3 * s)
    assert abs(value) < 1e-12


def test_refine_reports_a_zero_on_the_segment():
    fn = _product([0.5 + 0.0j])
    test = PhaseTest(lambda z: (fn.f(z), fn.df(z) / fn.f(z)), math.pi / 4)
    with pytest.raises(Unresolved) as caught:
        refine(np.array([0.0 + 0j, 0.5 + 1e-12j, 1.0 + 0j]), test, min_step=1e-6)
    assert abs(caught.value.z - 0.5) < 1e-5 or caught.value.reason == "min_step"


def test_log_linear_test_accepts_a_pure_exponential_in_one_segment():
    """Δ = e^{6ω}: the log-linear model is exact, one segment per edge suffices (the size of
    Δ costs nothing), and the change of arg on [0, 10] + 20i − [0, 10] is exact."""
    test = LogLinearTest(lambda z: (complex(np.exp(6 * z)), 6.0 + 0j), math.pi / 4)
    part = refine(np.array([0.0 + 0.1j, 10.0 + 0.1j]), test)
    assert len(part.points) == 2 and part.total == pytest.approx(0.0, abs=1e-12)


def test_lipschitz_test_winding_of_a_cubic():
    """z³ − 1 on the square |Re|, |Im| ≤ 2 winds 3 times (all three cube roots of 1 inside)."""
    test = LipschitzTest(lambda z: z ** 3 - 1, df=lambda z: 3 * z ** 2)
    square = np.array([-2 - 2j, 2 - 2j, 2 + 2j, -2 + 2j, -2 - 2j])
    part = refine(partition(square, 8), test)
    assert part.total / (2 * math.pi) == pytest.approx(3.0, abs=1e-9)
