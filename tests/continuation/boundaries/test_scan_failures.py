"""Scans report failures as failures: never an empty list or None that reads as "none"."""
import cmath
import math

import pytest

from continuation.boundaries.scan import point_analysis, stability_boundary
from continuation.equation.characteristic import from_callables
from continuation.errors import NumericalFailure


def _hayes(fail_when=lambda a, b: False):
    """Hayes' equation x' = a x + b x(t − 1): Δ(ω) = ω − a − b e^{−ω}; ``fail_when(a, b)``
    makes every evaluation there raise NumericalFailure (a stand-in for overflow)."""
    def f(w, a, b):
        if fail_when(a, b):
            raise NumericalFailure(f"cannot evaluate at a = {a}, b = {b}")
        return w - a - b * cmath.exp(-w)

    def df(w, a, b):
        if fail_when(a, b):
            raise NumericalFailure(f"cannot evaluate at a = {a}, b = {b}")
        return 1 + b * cmath.exp(-w)
    return from_callables(f, df, name="hayes", parameters=("a", "b"), values={"a": -0.5, "b": -1.0})


def test_a_scan_whose_every_line_failed_raises_instead_of_returning_no_boundary():
    """Before: every Hopf search raised, each was skipped, and [] came back ("no boundary")."""
    equation = _hayes(fail_when=lambda a, b: True)
    with pytest.raises(NumericalFailure, match=r"hayes: no boundary found, and 10 scan line\(s\) failed"):
        stability_boundary(equation, ("a", -1.0, 0.5), ("b", -3.0, -1.5), box=(-3.0, 1.0, 0.1, 6.0), scan=5)


def test_a_scan_with_some_failed_lines_lists_them_with_the_curves(monkeypatch):
    """The Hopf search on the scan line a = 0.5 fails; the curve through the other lines is
    still traced, and the failed line is listed (the curves are possibly not all)."""
    import continuation.boundaries.scan as scan
    search = scan.hopf_points

    def failing_at_half(equation, name, interval, values=None, **kw):
        if values and values.get("a") == 0.5:
            raise NumericalFailure("Newton did not converge")
        return search(equation, name, interval, values=values, **kw)
    monkeypatch.setattr(scan, "hopf_points", failing_at_half)
    curves = stability_boundary(_hayes(), ("a", -1.0, 0.5), ("b", -3.0, -1.0), box=(-3.0, 1.0, 0.1, 6.0),
                                points=20, scan=4)
    assert len(curves) >= 1 and not curves.complete
    assert curves.failures == ["Hopf search in b ∈ [-3, -1] at a = 0.5: Newton did not converge"]
    # the traced points satisfy Hayes' Hopf curve: Δ(iξ) = 0 ⇔ a = −b cos ξ, ξ = −b sin ξ
    import math
    c = curves[0]
    for a, b, xi in zip(c.x, c.y, c.xi):
        assert a == pytest.approx(-b * math.cos(xi), abs=1e-8)
        assert xi == pytest.approx(-b * math.sin(xi), abs=1e-8)


def test_a_clean_scan_is_complete():
    curves = stability_boundary(_hayes(), ("a", -1.0, 0.5), ("b", -3.0, -1.0), box=(-3.0, 1.0, 0.1, 6.0),
                                points=20, scan=3)
    assert curves and curves.complete and curves.failures == []


def test_point_analysis_with_no_root_in_the_box_says_the_search_failed():
    """Before: the caught NumericalFailure became spectral_abscissa None with nothing to tell
    it from a point without roots."""
    import dataclasses
    # Δ = ω + 1 + 0.5 e^{−ω}: on Re ω ≥ 0, |ω + 1| > 0.5 ≥ |0.5 e^{−ω}| once |ω| > 1.5, so 2 bounds
    # the unstable roots (there are none)
    equation = dataclasses.replace(
        from_callables(lambda w: w + 1 + 0.5 * cmath.exp(-w), lambda w: 1 - 0.5 * cmath.exp(-w), name="stable"),
        unstable_radius=lambda *args: 2.0)
    failed = point_analysis(equation, {}, box=(1.0, 2.0, 1.0, 2.0))
    assert failed["rightmost_failure"].startswith("rightmost root not found: stable: no root in box")
    assert failed["spectral_abscissa"] is None and failed["unstable_roots"] == 0
    row = point_analysis(equation, {}, box=(-6.0, 1.0, -10.0, 10.0))
    assert row["rightmost_failure"] is None
    # (ω + 1) e^{ω + 1} = −e/2: the rightmost roots are W0(−e/2) − 1 and its conjugate (Lambert W)
    from scipy.special import lambertw
    expected = complex(lambertw(-math.e / 2, 0)) - 1
    assert row["spectral_abscissa"] == pytest.approx(expected.real, abs=1e-10)
    assert row["rightmost_im"] == pytest.approx(abs(expected.imag), abs=1e-10)
