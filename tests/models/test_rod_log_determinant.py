"""log F of the rods' Airy determinant (models/rods/evaluate.py make_evaluators: log_f,
dlog_f_domega) and the certificates that use it at small τg (thesis (3.35), (3.60))."""
import cmath
import functools
import math

import mpmath
import numpy as np
import pytest

from continuation.certificates.certify import certify, notched_contour
from continuation.certificates.argument import winding_number
from continuation.roots.box import roots_in_box
from models.rods.gravi import RodGravi
from models.rods.pg import RodPG

HOUR = 3600.0
POINTS = [(20 * HOUR, 0.85), (3 * HOUR, 0.5), (HOUR, 0.97), (HOUR, 0.3), (60.0, 0.5)]


def _wrap(d):
    return complex(d.real, (d.imag + math.pi) % (2 * math.pi) - math.pi)


def _omegas(radius, n, seed):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        z = complex(rng.uniform(0.0, radius), rng.uniform(-radius, radius))
        if not (z.real < 0.25 and abs(z.imag) < 0.25):
            out.append(z)
    return out


@pytest.mark.parametrize("model", [RodGravi, RodPG])
@pytest.mark.parametrize("tau_g, ell", POINTS)
def test_log_f_agrees_with_f_and_with_mpmath(model, tau_g, ell):
    fn = model().characteristic().bind(tau_g=tau_g, ell_over_ell_c=ell)
    assert fn.has_log
    for z in _omegas(3.0, 6, seed=int(tau_g) + int(100 * ell)):
        log_f = fn.log_f(z)
        value, slope = fn.f(z), fn.df(z)     # representable here (|F| < e^150)
        # f is good to 1e-10 of the Newton scale max(|F|, |F'|(1 + |ω|)), log_f to 1e-10 of F
        scale = max(abs(value), abs(slope) * (1 + abs(z)))
        assert abs(cmath.exp(log_f) - value) < 1e-9 * scale
        with mpmath.workdps(30):
            F_mp, dF_mp = fn.equation.f_mp.both(mpmath.mpc(z), *[mpmath.mpf(v) for v in fn.args])
            ref, ref_dlog = complex(mpmath.log(F_mp)), complex(dF_mp / F_mp)
        # τg = 60 s (far below the thesis' 1 h): the rounding of x1 and k in double, which F
        # amplifies by its cancellation and the error estimate does not see, leaves 1.3e-8
        assert abs(_wrap(log_f - ref)) < (1e-10 if tau_g >= HOUR else 5e-8)
        assert abs(fn.dlog_f(z) - ref_dlog) < 1e-8 * max(1.0, abs(ref_dlog))


def test_log_f_next_to_a_root_is_accurate_or_from_mpmath():
    """Next to a root F cancels; log F must still be good to 1e-10 (the winding uses arg F),
    not merely small against the Newton step."""
    fn = RodGravi().characteristic().bind(tau_g=20 * HOUR, ell_over_ell_c=0.95)
    found = roots_in_box(fn, RodGravi.hopf_box)   # the flutter pair's upper root
    assert len(found) > 0
    root = found.roots[0].omega
    for d in (1e-6, 1e-8, 1e-10):
        z = root + d * (1 + 1j) / math.sqrt(2)
        with mpmath.workdps(40):
            ref = complex(mpmath.log(fn.f_mp(z)))
        assert abs(_wrap(fn.log_f(z) - ref)) < 1e-10, d


def test_log_f_finite_where_f_is_beyond_double_range():
    # τg = 8 s: |F| ~ e^770 at ω = 0.26 + 0.3i; f refuses, log_f and mpmath agree
    from continuation.errors import NumericalFailure
    fn = RodGravi().characteristic().bind(tau_g=8.0, ell_over_ell_c=0.5)
    z = 0.26 + 0.3j
    log_f = fn.log_f(z)
    assert log_f.real > 710
    with pytest.raises(NumericalFailure):
        fn.f(z)
    with mpmath.workdps(20):
        ref = complex(mpmath.log(fn.f_mp(z)))
    assert abs(_wrap(log_f - ref)) < 1e-8 * abs(ref)


def _mp_route(fn):
    """log F and F'/F from the model's mpmath evaluator (unbounded exponent)."""
    both = fn.equation.f_mp.both

    @functools.lru_cache(maxsize=None)
    def ev(z):
        with mpmath.workdps(20):
            F, dF = both(mpmath.mpc(z), *[mpmath.mpf(a) for a in fn.args])
            return complex(mpmath.log(F)), complex(dF / F)
    return (lambda z: ev(complex(z))[0]), (lambda z: ev(complex(z))[1])


def _check_against_mp(tau_g, ell):
    """The winding of the count that excludes a 0.25 notch (the route taken where no proof is
    reached), in log arithmetic, against the same winding from the mpmath evaluator."""
    from continuation.certificates.certify import notched_count
    fn = RodGravi().characteristic().bind(tau_g=tau_g, ell_over_ell_c=ell)
    radius = fn.radius_estimate()
    cert = notched_count(fn, radius, centres=(0j,))
    assert cert.evidence["evaluation"].startswith("log")
    log_f, dlog_f = _mp_route(fn)
    wind = winding_number(None, notched_contour(radius, 0.25), log_f=log_f,
                          dlog_f=dlog_f)
    assert wind.count == cert.evidence["contour_count"]
    return cert.evidence["contour_count"]


def test_count_at_one_hour_agrees_with_mpmath_route():
    assert _check_against_mp(HOUR, 0.3) == 6


@pytest.mark.slow
@pytest.mark.parametrize("tau_g, ell, expected", [(HOUR, 0.5, 14), (HOUR, 0.97, 26),
                                                   (0.5 * HOUR, 0.5, 24), (HOUR, 0.25, 4),
                                                   (2 * HOUR, 0.3, 0)])
def test_counts_at_small_tau_g_agree_with_mpmath_route(tau_g, ell, expected):
    assert _check_against_mp(tau_g, ell) == expected


def test_count_changes_where_roots_cross_at_one_hour():
    """τg = 1 h: between ℓ/ℓc = 0.24 and 0.25 two root pairs cross Re ω = 0 (the root finder
    sees them, Im ω ≈ 0.32 and 0.45); the certificate goes 0 → 4."""
    eq = RodGravi().characteristic()
    box = (0.0, 1.0, 0.25, 4.0)
    below = eq.bind(tau_g=HOUR, ell_over_ell_c=0.24)
    above = eq.bind(tau_g=HOUR, ell_over_ell_c=0.25)
    assert certify(below).unstable_roots == 0 and len(roots_in_box(below, box)) == 0
    crossed = roots_in_box(above, box)
    assert certify(above).unstable_roots == 2 * len(crossed) == 4
    assert all(0 < r.omega.real < 0.01 for r in crossed)


@pytest.mark.slow
def test_count_zero_and_two_across_hopf_point_at_two_hours():
    from continuation.branches.hopf import hopf_points
    eq = RodGravi().characteristic()
    (point,) = hopf_points(eq, "ell_over_ell_c", (0.2, 0.45), values={"tau_g": 2 * HOUR},
                           box=RodGravi.hopf_box)
    assert point.crossing == "to_unstable"
    assert certify(eq.bind(tau_g=2 * HOUR, ell_over_ell_c=point.value - 0.005)).unstable_roots == 0
    assert certify(eq.bind(tau_g=2 * HOUR, ell_over_ell_c=point.value + 0.005)).unstable_roots == 2


def test_sweep_over_grid_with_one_hour_has_no_failures(tmp_path):
    from continuation.cli.atlas import sweep_point
    from continuation.atlas.sweep import grid, sweep
    analysis = functools.partial(sweep_point, "rod-gravi", (),
                                 (("tau_g", "tau_g"), ("ell_over_ell_c", "ell_over_ell_c")))
    result = sweep(grid(tau_g=[HOUR, 2 * HOUR], ell_over_ell_c=[0.3, 0.6]), analysis,
                   out=tmp_path / "atlas.jsonl", on_failure="record")
    assert not [r for r in result.rows if r.get("error")]
    counts = {(r["tau_g"], r["ell_over_ell_c"]): r["unstable_roots"] for r in result.rows}
    # at 1 h, 6 on the notched contour and 20 members of the near-zero family inside the notch
    assert counts[(HOUR, 0.3)] == 26 and counts[(2 * HOUR, 0.3)] == 0


def test_windings_of_one_certificate_share_the_notch_samples(monkeypatch):
    """The R and 2R windings of the notched count share the notch's three edges: through one
    log_route their points are evaluated once (the counts and partitions are unchanged)."""
    from continuation.certificates.argument import INITIAL_POINTS, log_route, winding_number
    from continuation.certificates.certify import notched_contour
    from models.rods.gravi import RodGravi
    fn = RodGravi().characteristic().bind(tau_g=50000.0, ell_over_ell_c=0.9)
    evaluated = []
    many = fn.equation.log_f.many
    monkeypatch.setattr(fn.equation.log_f, "many",
                        lambda z, *a: evaluated.append(len(z)) or many(z, *a))
    radius = fn.unstable_radius()

    def both(route_for):
        return [winding_number(None, notched_contour(r, 0.25), **route_for())
                for r in (radius, 2 * radius)]

    evaluated.clear()
    separate = both(lambda: log_route(fn))
    alone = sum(evaluated)
    shared_route = log_route(fn)
    evaluated.clear()
    shared = both(lambda: shared_route)
    assert [w.count for w in shared] == [w.count for w in separate]
    assert all(np.array_equal(a.points, b.points) for a, b in zip(shared, separate))
    # the notch edges' starting samples at least
    assert sum(evaluated) <= alone - 3 * INITIAL_POINTS
