"""Natural-parameter tracking of roots: predictor, corrector, step control, failure as data."""
import cmath
import math

import mpmath
import numpy as np
import pytest

from continuation.equation.characteristic import CharacteristicEquation
from continuation.errors import NumericalFailure
from continuation.branches.tracking import Branch, Tracker, TrackerOptions, TrackingProblem, track


def lambert_equation():
    """Δ(ω; p) = ω e^ω − p: the roots are the branches W_k(p) of Lambert's function."""
    return CharacteristicEquation(
        "lambert", ("p",), {"p": 0.5},
        f=lambda w, p: w * cmath.exp(w) - p, df_domega=lambda w, p: (1 + w) * cmath.exp(w),
        df_dparams={"p": lambda w, p: -1.0},
        f_mp=lambda w, p: w * mpmath.exp(w) - p, df_domega_mp=lambda w, p: (1 + w) * mpmath.exp(w))


def test_tracker_follows_lambert_branches():
    fn = lambert_equation().bind(p=0.5)
    start = [complex(mpmath.lambertw(0.5, k)) for k in (0, 1, 2)]
    problem = TrackingProblem(fn, "p", 0.5, 6.0, roots=start)
    tracker = Tracker(problem, TrackerOptions())
    points = list(tracker)
    assert tracker.status == "completed" and points[-1].value == 6.0
    worst = 0.0
    for point in points:
        for k, root in zip((0, 1, 2), point.roots):
            exact = complex(mpmath.lambertw(point.value, k))
            worst = max(worst, abs(root.omega - exact) / abs(exact))
    assert worst < 1e-13
    assert tracker.steps < 60   # adaptive steps: grows on easy steps


def test_track_collects_a_branch():
    fn = lambert_equation().bind()
    branch = track(TrackingProblem(fn, "p", 0.5, 0.1, roots=[complex(mpmath.lambertw(0.5))]))
    assert isinstance(branch, Branch) and branch.status == "completed"
    assert branch.roots.shape == (len(branch), 1)
    assert np.all(np.diff(branch.values) < 0) and branch.values[-1] == 0.1
    assert abs(branch.roots[-1, 0] - complex(mpmath.lambertw(0.1))) < 1e-14


def square_root_equation():
    """Δ(ω; p) = ω² − p: the roots ±√p collide at p = 0."""
    return CharacteristicEquation("square", ("p",), {"p": 1.0},
                                  f=lambda w, p: w * w - p, df_domega=lambda w, p: 2 * w,
                                  df_dparams={"p": lambda w, p: -1.0})


def test_collision_ends_as_failed_status_with_message():
    fn = square_root_equation().bind()
    tracker = Tracker(TrackingProblem(fn, "p", 1.0, -1.0, roots=[1.0, -1.0]),
                      TrackerOptions(min_step=1e-8))
    points = list(tracker)
    assert tracker.status == "failed"
    assert "min_step=1e-08" in tracker.message and "last good point p=" in tracker.message
    assert 0 < points[-1].value < 1e-3   # stopped just before the collision at p = 0


def test_collision_raises_when_asked():
    fn = square_root_equation().bind()
    with pytest.raises(NumericalFailure, match="smallest step min_step"):
        list(Tracker(TrackingProblem(fn, "p", 1.0, -1.0, roots=[1.0, -1.0]),
                     TrackerOptions(min_step=1e-8, on_failure="raise")))


def noisy_equation():
    """Δ(ω; p) = ω − p + (rounding-like noise of size 1e-9) in double; exact ω − p in mpmath.

    The noise varies on a 1e-12 scale, like cancellation error, so double-precision Newton
    stalls at the 1e-9 level and the tracker must switch to mpmath.
    """
    return CharacteristicEquation(
        "noisy", ("p",), {"p": 1.0},
        f=lambda w, p: w - p + 1e-9 * (math.fmod(abs(w.real) * 1.2345678e12, 1.0) - 0.5), df_domega=lambda w, p: 1.0,
        df_dparams={"p": lambda w, p: -1.0},
        f_mp=lambda w, p: w - p, df_domega_mp=lambda w, p: mpmath.mpf(1))


def test_switches_to_mpmath_when_double_stalls():
    fn = noisy_equation().bind()
    tracker = Tracker(TrackingProblem(fn, "p", 1.0, 2.0, roots=[1.0]), TrackerOptions())
    points = list(tracker)
    assert tracker.status == "completed" and tracker.mp_steps > 0
    assert all(p.roots[0].precision == "mp30" for p in points[1:])
    assert max(abs(p.roots[0].omega - p.value) for p in points) < 1e-15


def test_jump_to_another_branch_is_rejected():
    # a huge first step would land the W_0 root near another one; the tracker must refine
    fn = lambert_equation().bind()
    start = complex(mpmath.lambertw(0.5, 1))
    tracker = Tracker(TrackingProblem(fn, "p", 0.5, 50.0, roots=[start]),
                      TrackerOptions(step=40.0, max_step=49.5))
    points = list(tracker)
    assert tracker.status == "completed"
    assert abs(points[-1].roots[0].omega - complex(mpmath.lambertw(50.0, 1))) < 1e-12


@pytest.mark.parametrize("kwargs, message", [
    (dict(step=1.0, max_step=0.5), r"need 0 < min_step <= step <= max_step; got step=1.0, max_step=0.5"),
    (dict(min_step=0.1, step=0.01), r"need 0 < min_step <= step <= max_step; got min_step=0.1, step=0.01"),
    (dict(step=-1.0), r"step must be in \(0, inf\); got -1.0"),
    (dict(shrink=1.5), r"shrink must be in \(0, 1\); got 1.5"),
    (dict(max_newton=0), r"max_newton must be an integer in \[1, 1000\]; got 0"),
])
def test_bad_options(kwargs, message):
    with pytest.raises(ValueError, match=message):
        TrackerOptions(**kwargs)


def test_bad_problem():
    fn = lambert_equation().bind()
    with pytest.raises(ValueError, match="unknown parameter 'q'; valid: p"):
        TrackingProblem(fn, "q", 0.0, 1.0, roots=[0.0])
    with pytest.raises(ValueError, match="stop: must differ from start=1.0; got 1.0"):
        TrackingProblem(fn, "p", 1.0, 1.0, roots=[0.0])


def test_bad_start_root_is_reported():
    fn = lambert_equation().bind()
    tracker = Tracker(TrackingProblem(fn, "p", 0.5, 1.0, roots=[3.0 + 3j]))
    assert list(tracker) == [] and tracker.status == "failed"
    assert "starting root #0" in tracker.message
