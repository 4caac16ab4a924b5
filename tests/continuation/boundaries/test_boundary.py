"""Two-parameter Hopf continuation (continuation/boundaries/) against closed forms.

The spring-pendulum (3.11) has the closed-form boundary (3.10): y*(τ2) = 1 − β(τ2/τ1) sin ξ*/ξ*,
ξ* the root of ξ = τ1 cot ξ in (0, π/2) (thesis (B.39)).  Characteristic functions are written
here as plain callables: the engine's tests do not import models/.
"""
from __future__ import annotations

import cmath
import csv
import itertools
import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from continuation.boundaries.problem import BoundaryOptions, BoundaryProblem
from continuation.boundaries.regions import REGION_NAMES, classify_regions, plot_boundary
from continuation.boundaries.start import find_start, start_from_hopf
from continuation.boundaries.tracer import BoundaryCurve, BoundaryTracer, trace_boundary
from continuation.equation.characteristic import from_callables
from continuation.errors import NumericalFailure
from continuation.records import HopfPoint

BETA = 0.8


# --- the pendulum (3.11) ---------------------------------------------------------------------

def pendulum_f(w, y, tau1, tau2, beta):
    return (1 - y) * (w * w + tau1 * w) * cmath.exp(w) + beta * tau2


def pendulum_df(w, y, tau1, tau2, beta):
    return (1 - y) * (2 * w + tau1 + w * w + tau1 * w) * cmath.exp(w)


PENDULUM = from_callables(pendulum_f, pendulum_df, name="pendulum (3.11)",
                          parameters=("y", "tau1", "tau2", "beta"),
                          values={"y": 0.9, "tau1": 1.0, "tau2": 0.01, "beta": BETA})


def xi_star(tau1):
    """Root of ξ = τ1 cot ξ in (0, π/2)."""
    return brentq(lambda x: x * math.sin(x) - tau1 * math.cos(x), 0.0, math.pi / 2, xtol=1e-16,
                  rtol=4 * np.finfo(float).eps)


def y_star(tau1, tau2, beta=BETA):
    """Closed form (3.10)."""
    xi = xi_star(tau1)
    return 1 - beta * tau2 / tau1 * math.sin(xi) / xi


def pendulum_rightmost(fn):
    """Rightmost root of (3.11) by multi-start Newton (an independent route, not the engine's)."""
    y, tau1, tau2, beta = fn.args
    w = (np.linspace(-3, 1, 9)[:, None] + 1j * np.linspace(0, 12, 25)[None, :]).ravel()
    with np.errstate(all="ignore"):
        for _ in range(60):
            e = np.exp(w)
            f = (1 - y) * (w * w + tau1 * w) * e + beta * tau2
            d = (1 - y) * (2 * w + tau1 + w * w + tau1 * w) * e
            w = w - f / d
        f = (1 - y) * (w * w + tau1 * w) * np.exp(w) + beta * tau2
    ok = np.isfinite(w) & (np.abs(f) < 1e-10) & (w.real > -20)
    return complex(w[ok][np.argmax(w[ok].real)])


# --- other characteristic functions with known boundaries -------------------------------------

def vertical_f(w, a, b, c):
    return (w * w + a * w) * cmath.exp(w) + b * (1 + 0 * c)


def vertical_df(w, a, b, c):
    return (2 * w + a + w * w + a * w) * cmath.exp(w)


VERTICAL = from_callables(vertical_f, vertical_df, parameters=("a", "b", "c"),
                          values={"a": 1.0, "b": 0.5, "c": 0.0})


def quadratic_f(w, p, q):
    return w * w + p * w + q


def quadratic_df(w, p, q):
    return 2 * w + p


QUADRATIC = from_callables(quadratic_f, quadratic_df, parameters=("p", "q"),
                           values={"p": 1.0, "q": 1.0})


def quadratic_rightmost(fn):
    p, q = fn.args
    disc = cmath.sqrt(p * p - 4 * q)
    roots = [(-p + disc) / 2, (-p - disc) / 2]
    root = max(roots, key=lambda r: (r.real, abs(r.imag)))
    return complex(root.real, abs(root.imag)) if abs(root.imag) > 0 else complex(root.real, 0.0)


def quadratic_abscissa(fn):
    r = quadratic_rightmost(fn)
    return r.real, r.imag


def circle_f(w, x, y):
    r = x * x + y * y - 0.25
    return w * w - 2 * r * w + r * r + 1


def circle_df(w, x, y):
    return 2 * w - 2 * (x * x + y * y - 0.25)


CIRCLE = from_callables(circle_f, circle_df, parameters=("x", "y"), values={"x": 0.0, "y": 0.0})


# --- boundaries vs closed forms ---------------------------------------------------------------

def test_pendulum_boundary_in_tau2_y_matches_closed_form():
    problem = BoundaryProblem(PENDULUM, x=("tau2", 0.001, 0.1), y=("y", 0.9, 1.0))
    start = find_start(problem, x=0.01, guess=(0.8, 0.99))
    assert start.y == pytest.approx(y_star(1.0, 0.01), abs=1e-12)
    assert abs(start.y - 0.993) < 5e-4  # the thesis' y* ≈ 0.993 (3 digits)
    curve = trace_boundary(problem, start)
    assert curve.status == ("box", "box")
    errors = [abs(y - y_star(1.0, t2)) for t2, y in zip(curve.x, curve.y)]
    assert max(errors) < 1e-10
    xi = xi_star(1.0)
    assert np.max(np.abs(curve.xi - xi)) < 1e-10
    # ends clipped exactly on the box edges, points ordered along the curve
    assert curve.x[0] == pytest.approx(0.001, abs=1e-14)
    assert curve.x[-1] == pytest.approx(0.1, abs=1e-14)
    assert np.all(np.diff(curve.x) > 0)
    assert np.max(curve.residual) < 1e-12
    assert curve.evaluations_per_point <= 20


def test_pendulum_boundary_in_tau1_y_matches_closed_form():
    problem = BoundaryProblem(PENDULUM, x=("tau1", 0.2, 5.0), y=("y", 0.9, 1.0))
    start = find_start(problem, x=1.0, guess=(0.8, 0.99))
    curve = trace_boundary(problem, start)
    assert curve.status == ("box", "box")
    assert max(abs(y - y_star(t1, 0.01)) for t1, y in zip(curve.x, curve.y)) < 1e-10
    assert max(abs(xi - xi_star(t1)) for t1, xi in zip(curve.x, curve.xi)) < 1e-10
    assert curve.x[0] == pytest.approx(0.2, abs=1e-14) and curve.x[-1] == pytest.approx(5.0)
    assert curve.evaluations_per_point <= 20


def test_vertical_boundary_is_traced():
    """Δ = (ω² + aω)e^ω + b does not depend on c: the boundary in (a, c) is a = a_b."""
    b = 0.5
    xi_b = brentq(lambda x: x * x - b * math.cos(x), 0.0, math.pi / 2, xtol=1e-16)
    a_b = xi_b * math.tan(xi_b)  # thesis Lemma B.2.12: ξ_b² = b cos ξ_b, a_b = ξ_b tan ξ_b
    problem = BoundaryProblem(VERTICAL, x=("a", 0.0, 2.0), y=("c", -1.0, 1.0), values={"b": b})
    start = find_start(problem, y=0.3, guess=(0.6, 0.5))  # x is free: scan along a
    curve = trace_boundary(problem, start)
    assert curve.status == ("box", "box")
    assert np.max(np.abs(curve.x - a_b)) < 1e-12
    assert np.max(np.abs(curve.xi - xi_b)) < 1e-12
    assert curve.y[0] == pytest.approx(-1.0, abs=1e-14) and curve.y[-1] == pytest.approx(1.0)
    assert np.all(np.diff(curve.y) > 0)


def test_vertical_boundary_from_a_spectral_abscissa_scan():
    """ω² + pω + q: Hopf at p = 0 for q > 0 (ξ = √q), ξ → 0 at q = 0 (a double zero)."""
    problem = BoundaryProblem(QUADRATIC, x=("p", -1.0, 1.0), y=("q", -1.0, 1.0))
    start = find_start(problem, y=0.5, spectral_abscissa=quadratic_abscissa)
    assert start.x == pytest.approx(0.0, abs=1e-14) and start.xi == pytest.approx(math.sqrt(0.5))
    curve = trace_boundary(problem, start)
    assert set(curve.status) == {"box", "xi_to_zero"}
    assert np.max(np.abs(curve.x)) < 1e-12
    assert np.max(np.abs(curve.xi ** 2 - curve.y)) < 1e-11
    assert curve.y.max() == pytest.approx(1.0) and curve.y.min() < 1e-3


def test_pendulum_start_by_scanning_the_spectral_abscissa():
    problem = BoundaryProblem(PENDULUM, x=("tau2", 0.001, 0.1), y=("y", 0.95, 0.999))

    def abscissa(fn):
        r = pendulum_rightmost(fn)
        return r.real, r.imag

    start = find_start(problem, x=0.01, spectral_abscissa=abscissa, n_scan=12)
    assert start.y == pytest.approx(y_star(1.0, 0.01), abs=1e-12)
    assert start.xi == pytest.approx(xi_star(1.0), abs=1e-12)


def test_start_from_hopf_point():
    problem = BoundaryProblem(PENDULUM, x=("tau2", 0.001, 0.1), y=("y", 0.9, 1.0),
                              values={"tau2": 0.02})
    hopf = HopfPoint.from_crossing("y", 0.985, 0.85, 1.0, (0.98, 0.99))  # rough
    start = start_from_hopf(problem, hopf)
    assert start.x == 0.02
    assert start.y == pytest.approx(y_star(1.0, 0.02), abs=1e-12)
    curve = trace_boundary(problem, hopf)
    assert max(abs(y - y_star(1.0, t2)) for t2, y in zip(curve.x, curve.y)) < 1e-10


def test_closed_boundary_stops_when_it_returns():
    """Δ = ω² − 2rω + r² + 1 with r = x² + y² − 1/4: roots r ± i, boundary the circle r = 0."""
    problem = BoundaryProblem(CIRCLE, x=("x", -1, 1), y=("y", -1, 1))
    start = find_start(problem, x=0.1, spectral_abscissa=lambda fn: (
        fn.args[0] ** 2 + fn.args[1] ** 2 - 0.25, 1.0))
    curve = trace_boundary(problem, start)
    assert curve.status == ("closed",)
    assert np.max(np.abs(np.hypot(curve.x, curve.y) - 0.5)) < 1e-12
    angles = np.unwrap(np.arctan2(curve.y, curve.x))
    assert abs(angles[-1] - angles[0]) > 1.8 * math.pi


def test_tracer_is_an_iterator_and_stops_at_max_points():
    problem = BoundaryProblem(PENDULUM, x=("tau1", 0.2, 5.0), y=("y", 0.9, 1.0))
    start = find_start(problem, x=1.0, guess=(0.8, 0.99))
    tracer = BoundaryTracer(problem, start, BoundaryOptions(max_points=4))
    first = list(itertools.islice(tracer, 2))
    assert first[0] == start and first[1].x > start.x
    rest = list(tracer)
    assert len(rest) == 2 and tracer.status == "max_points"
    back = BoundaryTracer(problem, start, BoundaryOptions(max_points=3), direction=-1)
    assert all(p.x < start.x for p in list(back)[1:])
    assert tracer.evaluations > 0 and set(tracer.counts) == {"f", "df", "dp"}


# --- inputs -----------------------------------------------------------------------------------

def test_bad_inputs_name_the_parameter():
    with pytest.raises(ValueError, match=r"x: unknown parameter 'ell'; valid: y, tau1, tau2, beta"):
        BoundaryProblem(PENDULUM, x=("ell", 0, 1), y=("y", 0, 1))
    with pytest.raises(ValueError, match=r"range of y: need finite lo < hi; got \[1.0, 0.5\]"):
        BoundaryProblem(PENDULUM, x=("tau2", 0, 1), y=("y", 1.0, 0.5))
    with pytest.raises(ValueError, match="x and y must be different parameters"):
        BoundaryProblem(PENDULUM, x=("y", 0, 1), y=("y", 0, 1))
    with pytest.raises(ValueError, match=r"steps: need 0 < min_step <= step <= max_step"):
        BoundaryOptions(step=0.5, max_step=0.1)
    with pytest.raises(ValueError, match=r"step must be in \(0, inf\); got None"):
        BoundaryOptions(step=None)   # the boundary tracer, unlike the tracker, has no default rule
    with pytest.raises(ValueError, match=r"shrink must be in \(0, 1\); got 1.5"):
        BoundaryOptions(shrink=1.5)
    with pytest.raises(ValueError, match=r"max_points must be an integer in \[1, inf\); got 0"):
        BoundaryOptions(max_points=0)
    problem = BoundaryProblem(PENDULUM, x=("tau2", 0.001, 0.1), y=("y", 0.9, 1.0))
    with pytest.raises(ValueError, match=r"tau2 must be in \[0.001, 0.1\]; got 0.5"):
        find_start(problem, x=0.5, guess=(0.8, 0.99))
    with pytest.raises(ValueError, match="give exactly one of x= or y="):
        find_start(problem, guess=(0.8, 0.99))
    with pytest.raises(ValueError, match=r"hopf.parameter must be one of \('tau2', 'y'\)"):
        start_from_hopf(problem, HopfPoint.from_crossing("beta", 0.8, 0.8, 1.0, (0.7, 0.9)))


def test_no_crossing_is_a_numerical_failure():
    problem = BoundaryProblem(QUADRATIC, x=("p", 0.5, 1.0), y=("q", 0.1, 1.0))
    with pytest.raises(NumericalFailure, match="no Hopf crossing found for p"):
        find_start(problem, y=0.5, spectral_abscissa=quadratic_abscissa)


# --- output -----------------------------------------------------------------------------------

def test_curve_csv_and_json(tmp_path):
    problem = BoundaryProblem(PENDULUM, x=("tau2", 0.001, 0.1), y=("y", 0.9, 1.0))
    curve = trace_boundary(problem, find_start(problem, x=0.01, guess=(0.8, 0.99)))
    path = tmp_path / "b.csv"
    curve.to_csv(path)
    rows = list(csv.reader(open(path)))
    assert rows[0] == ["tau2", "y", "xi", "residual"]
    assert [float(r[1]) for r in rows[1:]] == list(curve.y)  # repr round-trips
    data = json.loads(json.dumps(curve.as_json()))
    assert data["x"] == "tau2" and len(data["points"]) == len(curve)
    assert data["points"][0]["y"] == curve.y[0]
    again = BoundaryCurve.from_points(problem, curve.points)
    assert np.array_equal(again.y, curve.y)


def test_regions_and_plot(tmp_path):
    """ω² + pω + q: node for p > 0, 0 < q ≤ p²/4; spiral for p > 0, q > p²/4; else unstable."""
    problem = BoundaryProblem(QUADRATIC, x=("p", -1.0, 1.0), y=("q", -0.5, 1.0))
    regions = classify_regions(problem, quadratic_rightmost, nx=21, ny=16)
    P, Q = np.meshgrid(regions.x, regions.y)
    expected = np.where((P <= 0) | (Q <= 0), 2, np.where(Q > P * P / 4, 1, 0))
    clear = (np.abs(P) > 1e-9) & (np.abs(Q) > 1e-9) & (np.abs(Q - P * P / 4) > 1e-9)
    assert np.array_equal(regions.labels[clear], expected[clear])
    assert {regions.names[k] for k in np.unique(regions.labels)} == set(REGION_NAMES)
    curve = trace_boundary(problem, find_start(problem, y=0.5, spectral_abscissa=quadratic_abscissa))
    path = tmp_path / "boundary.png"
    plot_boundary([curve], regions, path=path, labels=["Hopf"])
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_pendulum_regions_match_fig_3_1b_order():
    """Along y at τ2 = 0.01: stable node, then stable spiral, then unstable past y* (Fig. 3.1b)."""
    problem = BoundaryProblem(PENDULUM, x=("tau2", 0.009, 0.011), y=("y", 0.0, 0.999))
    regions = classify_regions(problem, pendulum_rightmost, x_values=[0.01],
                               y_values=[0.0, 0.9, 0.96, 0.98, 0.999])
    assert list(regions.labels[:, 0]) == [0, 0, 1, 1, 2]  # real pair merges at y ≈ 0.950


# --- curves found from several scan lines, and real-root curves --------------------------------

def test_one_boundary_is_one_curve_however_many_scan_lines_meet_it():
    """Regression: (τ1, y) in [0.5, 3] × [0.9, 0.9999] gave 5 curves, 2 distinct (the
    ξ ≈ 0.65-1.19 curve of (3.10) and the next branch at ξ ≈ 6.4-6.7): a start on an already
    traced curve was judged new when no traced point had its ξ to 1e-3."""
    from continuation.boundaries.scan import stability_boundary
    curves = stability_boundary(PENDULUM, ("tau1", 0.5, 3.0), ("y", 0.9, 0.9999), box=(-6.0, 1.0, 0.0, 40.0))
    assert len(curves) == 2
    low = min(curves, key=lambda c: c.xi.min())
    assert low.xi.min() == pytest.approx(xi_star(0.5), rel=1e-9)
    assert low.xi.max() == pytest.approx(xi_star(3.0), rel=1e-9)
    for tau1, y in zip(low.x, low.y):
        assert y == pytest.approx(y_star(tau1, 0.01), abs=1e-10)


def hayes_f(w, a, b):
    """Hayes' equation x' = a x + b x(t − 1): Δ(ω) = ω − a − b e^{−ω}."""
    return w - a - b * cmath.exp(-w)


def hayes_df(w, a, b):
    return 1 + b * cmath.exp(-w)


HAYES = from_callables(hayes_f, hayes_df, name="Hayes", parameters=("a", "b"), values={"a": -1.0, "b": -0.5})


def test_real_root_boundary_is_traced_as_a_curve():
    """Δ(0; a, b) = −a − b: the line b = −a is half of Hayes' stability boundary; it is
    traced edge to edge (kind "real", ξ = 0), next to the Hopf curve a = ξ cot ξ, b = −ξ/sin ξ."""
    from continuation.boundaries.real import trace_real_boundary
    from continuation.boundaries.scan import stability_boundary
    problem = BoundaryProblem(HAYES, x=("a", -2.0, 0.9), y=("b", -4.0, 1.5))
    line = trace_real_boundary(problem, (0.0, 0.0))
    assert line.kind == "real" and line.status == ("box", "box")
    assert np.all(line.xi == 0) and np.max(np.abs(line.x + line.y)) < 1e-13
    ends = sorted([(line.x[0], line.y[0]), (line.x[-1], line.y[-1])])
    assert ends[0] == pytest.approx((-1.5, 1.5), abs=1e-12)
    assert ends[1] == pytest.approx((0.9, -0.9), abs=1e-12)
    curves = stability_boundary(HAYES, ("a", -2.0, 0.9), ("b", -4.0, 1.5))
    assert sorted(c.kind for c in curves) == ["hopf", "real"]
    hopf = next(c for c in curves if c.kind == "hopf")
    assert np.max(np.abs(hopf.x - hopf.xi / np.tan(hopf.xi))) < 1e-9
    assert np.max(np.abs(hopf.y + hopf.xi / np.sin(hopf.xi))) < 1e-9
    assert curves[[c.kind for c in curves].index("real")].as_json()["kind"] == "real"


def test_regions_never_call_stable_a_point_with_an_unstable_root_outside_the_box():
    """Pendulum (3.11) at y = 0.97, τ2 = 0.9 in the model's box Re ω ≤ 1: the rightmost root
    found there is stable, but the certified count finds 2 unstable roots (one at
    1.36 + 1.65i, right of the box); the map says unstable, as the count does."""
    from continuation.boundaries.scan import regions, rightmost_root
    from continuation.certificates.certify import certify
    from models.pendulum.model import Pendulum
    box = Pendulum.search_box
    assert box[1] < 1.36
    equation = Pendulum().characteristic()
    fn = equation.bind(y=0.97, tau2=0.9)
    assert rightmost_root(fn, box).real < 0 and certify(fn).unstable_roots == 2
    region = regions(equation, ("y", 0.96, 0.97), ("tau2", 0.8, 0.9), n=2, box=box)
    assert region.x[1] == 0.97 and region.y[1] == 0.9 and region.labels[1, 1] == 2
