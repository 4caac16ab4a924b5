"""Root finding in a box: argument principle, subdivision, Newton, mp confirmation."""
import cmath
import math

import mpmath
import pytest

from continuation.equation.characteristic import from_callables
from continuation.errors import NumericalFailure
from continuation.roots.precision import DOUBLE, Precision
from continuation.roots.box import RootOptions, count_roots, roots_in_box


def qpmr_equation():
    """QPmR's classic h(s) = s + (1 + s)e^{-s} + e^{-2s} = (s + e^{-s})(1 + e^{-s})."""
    def h(s):
        e = cmath.exp(-s)
        return s + (1 + s) * e + e * e

    def dh(s):
        e = cmath.exp(-s)
        return 1 + e - (1 + s) * e - 2 * e * e

    def h_mp(s):
        e = mpmath.exp(-s)
        return s + (1 + s) * e + e * e

    def dh_mp(s):
        e = mpmath.exp(-s)
        return 1 + e - (1 + s) * e - 2 * e * e

    return from_callables(h, dh, name="QPmR example", f_mp=h_mp, df_mp=dh_mp,
                          kind="quasi-polynomial")


def qpmr_reference(box):
    """Closed forms: s = W_k(-1) (from s e^s = -1) and s = i(2k+1)π (from e^{-s} = -1)."""
    re0, re1, im0, im1 = box
    inside = lambda z: re0 <= z.real <= re1 and im0 <= z.imag <= im1
    with mpmath.workdps(30):
        lambert = [complex(mpmath.lambertw(-1, k)) for k in range(-40, 40)]
    axis = [complex(0, (2 * k + 1) * math.pi) for k in range(-40, 40)]
    return [z for z in lambert if inside(z)], [z for z in axis if inside(z)]


def test_qpmr_box_all_roots_match_closed_forms():
    box = (-6.0, 1.0, 0.0, 60.0)
    roots = roots_in_box(qpmr_equation().bind(), box)
    lambert, axis = qpmr_reference(box)
    reference = lambert + axis
    assert roots.count == len(roots) == len(reference) == 20
    matched = set()
    for r in roots:
        errors = [abs(r.omega - z) for z in reference]
        k = min(range(len(reference)), key=errors.__getitem__)
        assert errors[k] <= 1e-12 * max(1.0, abs(reference[k])), (r, reference[k])
        assert k not in matched
        matched.add(k)
        assert r.on_imaginary_axis == (reference[k] in axis)
        assert r.multiplicity == 1 and r.precision == "mp30"
        assert r.residual < 1e-25
    # second route: the count alone, by the argument principle without subdivision
    assert count_roots(qpmr_equation().bind(), box) == 20


def test_qpmr_double_only_matches_too():
    box = (-6.0, 1.0, 0.0, 60.0)
    roots = roots_in_box(qpmr_equation().bind(), box, RootOptions(precision=DOUBLE))
    lambert, axis = qpmr_reference(box)
    assert len(roots) == 20
    for r in roots:
        assert r.precision == "double"
        assert min(abs(r.omega - z) for z in lambert + axis) <= 1e-12 * abs(r.omega)


def test_edge_through_a_root_is_nudged():
    # re0 = 0 passes exactly through the roots i(2k+1)π
    box = (0.0, 1.0, 0.0, 10.0)
    roots = roots_in_box(qpmr_equation().bind(), box)
    assert roots.box != box and roots.box[0] < 0
    assert sorted(round(r.omega.imag / math.pi) for r in roots) == [1, 3]
    assert all(r.on_imaginary_axis for r in roots)


def polynomial(coefficients_roots):
    def f(z):
        out = 1
        for r in coefficients_roots:
            out *= z - r
        return out

    def df(z):
        total = 0
        for i in range(len(coefficients_roots)):
            term = 1
            for j, r in enumerate(coefficients_roots):
                if j != i:
                    term *= z - r
            total += term
        return total

    return from_callables(f, df, f_mp=f, df_mp=df).bind()


def test_double_root_reported_with_multiplicity():
    fn = polynomial([1.0, 1.0, -2.0, 0.5 + 3j])
    roots = roots_in_box(fn, (-3.1, 3.3, -1.7, 3.9))
    assert roots.count == 4
    multiple = [r for r in roots if r.multiplicity == 2]
    assert len(multiple) == 1 and abs(multiple[0].omega - 1) < 1e-12
    assert sum(r.multiplicity for r in roots) == 4


def test_roots_of_unity_and_rightmost():
    fn = from_callables(lambda z: z ** 5 - 1, lambda z: 5 * z ** 4,
                        f_mp=lambda z: z ** 5 - 1, df_mp=lambda z: 5 * z ** 4).bind()
    roots = roots_in_box(fn, (-2, 2, -2, 2))
    exact = [cmath.exp(2j * math.pi * k / 5) for k in range(5)]
    assert len(roots) == 5
    for r in roots:
        assert min(abs(r.omega - z) for z in exact) < 1e-14
    assert abs(roots.spectral_abscissa - 1) < 1e-14
    top = roots.rightmost(2)
    assert abs(top[0].omega - 1) < 1e-14 and abs(top[1].omega - exact[1]) < 1e-14


def test_empty_box():
    roots = roots_in_box(qpmr_equation().bind(), (0.5, 1.0, 0.0, 60.0))
    assert len(roots) == 0 and roots.count == 0 and roots.spectral_abscissa == -math.inf


@pytest.mark.parametrize("kwargs, message", [
    (dict(max_phase_step=0.0), r"max_phase_step must be in \(0, 1.5708\]; got 0.0"),
    (dict(initial_samples=0), r"initial_samples must be an integer in \[1, 10000\]; got 0"),
    (dict(precision=Precision(5)), r"precision.dps must be an integer in \[17, 10000\]; got 5"),
])
def test_bad_options(kwargs, message):
    with pytest.raises(ValueError, match=message):
        RootOptions(**kwargs)


def test_bad_box():
    with pytest.raises(ValueError, match=r"box must be finite \(re0, re1, im0, im1\) with re0 < re1"):
        roots_in_box(qpmr_equation().bind(), (1.0, 0.0, 0.0, 1.0))


def test_evaluation_budget_raises_numerical_failure():
    with pytest.raises(NumericalFailure, match="max_evaluations=100"):
        roots_in_box(qpmr_equation().bind(), (-6.0, 1.0, 0.0, 60.0), RootOptions(max_evaluations=100))


@pytest.mark.parametrize("segment_test", ["log-linear", "phase"])
def test_split_edges_follow_the_parent_partition(segment_test):
    """A split of a box cuts its edges at the split line: with the log-linear test the halves'
    changes of arg come from the parent edge's accepted partition and one evaluation at the
    cut (:class:`continuation.roots.box._Edge`), with the phase test by refining the halves
    again.  Either way each half's change of arg is that of a fresh refinement of the half
    (to rounding), on an edge passing 0.01 from the zero s = W_0(-1) of the QPmR example."""
    from continuation.roots import box as box_module
    fn = qpmr_equation().bind()
    root = complex(mpmath.lambertw(-1, 0))
    options = RootOptions(segment_test=segment_test)
    counter = box_module._Counter(fn.f, fn.df, options, 10.0)
    a, b = complex(-2.0, root.imag + 0.01), complex(1.0, root.imag + 0.01)
    edge = counter.path(a, b)
    for fraction in (0.137, 0.5 - 0.0731, 0.5 + 0.0137, 0.91):
        w = a + fraction * (b - a)
        first, second = edge.split(counter, w)
        fresh = (counter.phase(a, w), counter.phase(w, b))
        assert abs(first.total - fresh[0]) < 1e-12 and abs(second.total - fresh[1]) < 1e-12
        assert abs(first.total + second.total - edge.total) < 1e-12
        # a piece of a piece: the halves split again
        for half, (start, end) in ((first, (a, w)), (second, (w, b))):
            v = start + 0.3 * (end - start)
            left, right = half.split(counter, v)
            assert abs(left.total - counter.phase(start, v)) < 1e-12
            assert abs((-right).total - counter.phase(end, v)) < 1e-12


def test_roots_of_a_dense_cluster_with_reused_edges(monkeypatch):
    """Δ = ω − a e^{−ω} with a = 50 has its zeros W_k(a) along a curve: the box search
    (edges cut at each split, not refined again) finds each of them once, as Lambert W gives
    them, and evaluates Δ fewer times than refining every half edge again, which finds the
    same zeros."""
    from scipy.special import lambertw
    a = 50.0
    eq = from_callables(lambda w: w - a * cmath.exp(-w), lambda w: 1 + a * cmath.exp(-w),
                        name="w - a e^-w", f_mp=lambda w: w - a * mpmath.exp(-w),
                        df_mp=lambda w: 1 + a * mpmath.exp(-w))
    box = (-4.0, 4.0, 0.5, 120.0)
    found = roots_in_box(eq.bind(), box)
    reference = [complex(lambertw(a, k)) for k in range(0, 40)]
    reference = [z for z in reference if box[0] <= z.real <= box[1] and box[2] <= z.imag <= box[3]]
    assert len(reference) >= 15 and found.count == len(found) == len(reference)
    for z in reference:
        assert min(abs(r.omega - z) for r in found) < 1e-12 * abs(z)
    from continuation.roots import box as box_module
    monkeypatch.setattr(box_module._Counter, "reusable", property(lambda self: False))
    again = roots_in_box(eq.bind(), box)
    assert again.count == found.count
    assert max(abs(r.omega - q.omega) for r, q in zip(found, again)) < 1e-13 * 120
    assert found.evaluations < 0.8 * again.evaluations


def test_array_form_refines_the_split_lines_together_with_the_same_roots(monkeypatch):
    """A model whose double evaluator has an array form (``f.many(z, *args) -> (Δ, Δ')``,
    the rods' Airy determinants) gets the split lines of each level of the subdivision
    refined together, one array call per round: the zeros of ω − a e^{−ω} (a = 50) are those
    of Lambert W and of the search without the array form, found with fewer calls of Δ."""
    from scipy.special import lambertw
    import numpy as np
    from continuation.equation import characteristic
    a = 50.0
    calls = {"scalar": 0, "array": 0}

    def f(w):
        calls["scalar"] += 1
        return w - a * cmath.exp(-w)

    def many(z):
        calls["array"] += 1
        e = a * np.exp(-z)
        return z - e, 1 + e

    f.many = many
    eq = from_callables(f, lambda w: 1 + a * cmath.exp(-w), name="w - a e^-w",
                        f_mp=lambda w: w - a * mpmath.exp(-w), df_mp=lambda w: 1 + a * mpmath.exp(-w))
    box = (-4.0, 4.0, 0.5, 120.0)
    batched = roots_in_box(eq.bind(), box)
    array_calls, scalar_calls = calls["array"], calls["scalar"]
    monkeypatch.setattr(characteristic, "array_form", lambda fn: None)
    calls.update(scalar=0, array=0)
    plain = roots_in_box(eq.bind(), box)
    assert calls["array"] == 0 and array_calls > 0
    reference = [complex(lambertw(a, k)) for k in range(0, 40)]
    reference = [z for z in reference if box[0] <= z.real <= box[1] and box[2] <= z.imag <= box[3]]
    assert batched.count == plain.count == len(batched) == len(reference) >= 15
    for z in reference:
        assert min(abs(r.omega - z) for r in batched) < 1e-12 * abs(z)
    assert sorted(r.omega.imag for r in batched) == pytest.approx(
        sorted(r.omega.imag for r in plain), rel=1e-13)
    assert array_calls + scalar_calls < 0.6 * calls["scalar"]
