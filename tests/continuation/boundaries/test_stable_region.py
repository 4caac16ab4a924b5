"""The stable region from boundary curves and counts (continuation/boundaries/stable_region.py),
against Hayes' closed form for Δ(ω) = ω + p + q e^{−ω} (x' = −p x(t) − q x(t − 1)).

All roots have Re ω < 0 exactly when p > −1, q > −p (the real root through 0 is at p + q = 0)
and q < ξ/sin ξ, ξ ∈ (0, π) the root of ξ cot ξ = −p (the first Hopf curve).  The curves
come from the engine's scan; the counts here are the argument principle on the box
0 ≤ Re ω ≤ R, |Im ω| ≤ R, R = |p| + |q| + 1 (no root with Re ω ≥ 0 has |ω| > |p| + |q|).
"""
from __future__ import annotations

import cmath
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from continuation.boundaries.problem import BoundaryProblem
from continuation.boundaries.scan import stability_boundary
from continuation.boundaries.stable_region import stable_region
from continuation.equation.characteristic import from_callables
from continuation.roots.box import roots_in_box

HAYES = from_callables(lambda w, p, q: w + p + q * cmath.exp(-w),
                       lambda w, p, q: 1 - q * cmath.exp(-w), name="Hayes",
                       parameters=("p", "q"), values={"p": 0.5, "q": 0.5})
P_RANGE, Q_RANGE = (-0.9, 2.0), (-2.0, 3.5)


def hopf_q(p):
    """q on the first Hopf curve at p (closed form)."""
    xi = brentq(lambda x: x * math.cos(x) / math.sin(x) + p, 1e-9, math.pi - 1e-9, xtol=1e-15)
    return xi / math.sin(xi)


def stable_closed_form(p, q):
    return p > -1 and q > -p and q < hopf_q(p)


def box_count(fn):
    p, q = fn.args
    radius = abs(p) + abs(q) + 1
    n = roots_in_box(fn, (0.0, radius, -radius - 0.0137, radius + 0.0113)).count
    return {"unstable_roots": n, "lower_bound": False, "certified": False}


@pytest.fixture(scope="module")
def curves():
    scan = stability_boundary(HAYES, ("p",) + P_RANGE, ("q",) + Q_RANGE, box=(-4.0, 3.0, -0.37, 12.0))
    assert scan.complete and sorted(c.kind for c in scan) == ["hopf", "real"]
    return list(scan)


def _problem():
    return BoundaryProblem(HAYES, x=("p",) + P_RANGE, y=("q",) + Q_RANGE)


def test_region_matches_the_closed_form(curves):
    counted = []

    def count(fn):
        counted.append(fn.args)
        return box_count(fn)
    region = stable_region(_problem(), curves, count=count, columns=30)
    assert region.complete and not region.count_disagreements and region.unknown == 0
    # a handful of counts decide all 30 columns (the crossing directions do the rest)
    assert len(counted) <= 8
    # grid points farther than 0.05 from both curves: in the region exactly when stable
    tested = 0
    for p in region.columns[::3]:
        for q in np.linspace(*Q_RANGE, 23)[1:-1]:
            if abs(q + p) < 0.05 or abs(q - hopf_q(p)) < 0.05:
                continue
            assert region.contains(p, q) == stable_closed_form(p, q), (p, q)
            tested += 1
    assert tested > 60
    # one piece, from the real-root line (or the bottom edge) to the Hopf curve: the ends
    # are crossings of the traced polylines, 3e-4 from the closed form (measured 2.5e-4)
    (piece,) = region.pieces
    assert piece["x"][0] == P_RANGE[0] and piece["x"][-1] == P_RANGE[1]   # to the box's edges
    assert np.allclose(piece["x"][1:-1], region.columns)
    p = np.array(piece["x"][1:-1])
    assert np.allclose(piece["y_lower"][1:-1], np.maximum(-p, Q_RANGE[0]), atol=1e-12)
    assert np.allclose(piece["y_upper"][1:-1], [hopf_q(v) for v in p], atol=3e-4)
    # the unstable side: below the real-root line and above the Hopf curve
    assert len(region.unstable_pieces) == 2
    data = region.as_json()
    assert data["complete"] and data["pieces"][0]["x"] == piece["x"]
    assert all((c["unstable_roots"] == 0) == stable_closed_form(c["x"], c["y"]) for c in data["counts"])


@pytest.mark.parametrize("dropped", ["hopf", "real"])
def test_a_missing_curve_is_found_by_the_second_counts(curves, dropped):
    """Without the Hopf curve the stable set would reach the top edge; without the real-root
    line, the bottom: a second count of that set, in its farthest column, disagrees."""
    kept = [c for c in curves if c.kind != dropped]
    region = stable_region(_problem(), kept, count=box_count, columns=30)
    assert not region.complete and region.disagreements
    assert "a boundary curve is missing" in region.disagreements[0]
    assert not region.pieces                  # the set is undecided: nothing is shaded


def test_bad_columns_and_checks_are_refused(curves):
    with pytest.raises(ValueError, match=r"columns must be an integer in \[2, 2000\]; got 1"):
        stable_region(_problem(), curves, count=box_count, columns=1)
    with pytest.raises(ValueError, match="checks must be an integer ≥ 0; got -1"):
        stable_region(_problem(), curves, count=box_count, checks=-1)


def test_a_curve_given_twice_counts_once(curves):
    region = stable_region(_problem(), curves + curves[:1], count=box_count, columns=12)
    assert region.complete and len(region.pieces) == 1


def test_columns_can_be_given(curves):
    """Geometric columns (as for a growth time on a log axis), and bad ones refused."""
    at = np.geomspace(0.1, 1.9, 7) - 1.0
    region = stable_region(_problem(), curves, count=box_count, at=at)
    assert np.allclose(region.columns, at) and region.complete
    for p in at:
        assert region.contains(p, 0.5 * (max(-p, -2.0) + hopf_q(p)))
    with pytest.raises(ValueError, match=r"at must be 2 to 2000 increasing values in \[-0.9, 2\] \(p\)"):
        stable_region(_problem(), curves, count=box_count, at=[0.5, 0.2])


def _witness(calls):
    def witness(fn):
        calls.append(fn.args)
        p, q = fn.args
        radius = abs(p) + abs(q) + 1
        roots = roots_in_box(fn, (0.0, radius, -radius - 0.0137, radius + 0.0113)).omegas
        return roots[0] if roots else None
    return witness


def test_a_witness_leaves_the_region_unchanged(curves):
    """With a witness (here: the box search for a root with Re ω > 0) the region is the same;
    the second counts of the unstable sets are the witness' roots, the stable set is counted."""
    calls = []
    plain = stable_region(_problem(), curves, count=box_count, columns=20)
    region = stable_region(_problem(), curves, count=box_count, columns=20, witness=_witness(calls))
    assert region.complete and list(region.stable) == list(plain.stable)
    assert calls
    for row in region.counts:
        assert ("unstable_root" in row) == (not stable_closed_form(row["x"], row["y"])
                                            and "unstable_roots" not in row)
    assert all(row["unstable_roots"] == 0 for row in region.counts if "unstable_roots" in row
               and stable_closed_form(row["x"], row["y"]))


def test_a_witness_finds_a_set_the_crossings_call_stable_unstable():
    """p in (−0.9, 0), q in (−3, 3.5), without the Hopf curve: the widest interval, below the
    real-root line, counts 1, the crossing of the line gives 0 above it; the witness finds the
    root above the missing Hopf curve: that set is unstable, and the contradiction is
    reported."""
    q_range = ("q", -3.0, 3.5)
    problem = BoundaryProblem(HAYES, x=("p", -0.9, 0.0), y=q_range)
    scan = stability_boundary(HAYES, ("p", -0.9, 0.0), q_range, box=(-4.0, 3.0, -0.37, 12.0))
    real = [c for c in scan if c.kind == "real"]
    calls = []
    region = stable_region(problem, real, count=box_count, columns=12, checks=0,
                           witness=_witness(calls))
    assert calls and not region.pieces and not region.complete
    assert "a boundary curve is missing" in region.disagreements[0]
    rows = [row for row in region.counts if "unstable_root" in row]
    assert rows and all(not stable_closed_form(row["x"], row["y"]) for row in rows)
