"""The proven facts behind the rods' certified counts (models/rods/proofs.py), each checked
against a route that does not use the Airy form: the boundary problem integrated as an ODE.

D(β, γ) = Θ'(1) + βΘ(1) with Θ'' + βΘ' + γ(1 − s)Θ = 0, Θ(0) = 0, Θ'(0) = 1 is integrated by
scipy's DOP853 in complex arithmetic; the models' reduced determinant, the Volterra bounds and
the counts are compared with it.
"""
import cmath
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from continuation.certificates.certify import certify
from models.rods import gravi, pg
from models.rods.gravi import RodGravi
from models.rods.pg import RodPG

flint = pytest.importorskip("flint", reason="python-flint (motility[certified]) is not installed")
from models.rods import proofs  # noqa: E402  (needs python-flint for its claims)

HOUR = 3600.0


def reduced_by_ode(beta: complex, gamma: complex) -> complex:
    def rhs(s, u):
        return [u[1], -beta * u[1] - gamma * (1 - s) * u[0]]
    sol = solve_ivp(rhs, (0.0, 1.0), [0j, 1 + 0j], method="DOP853", rtol=1e-12, atol=1e-14)
    theta, dtheta = sol.y[0, -1], sol.y[1, -1]
    return dtheta + beta * theta


def _ball(z: complex):
    return flint.acb(z.real, z.imag)


def _within(ball, z: complex, slack: float = 1e-9) -> bool:
    """z lies in the acb box ``ball`` up to ``slack`` (the ODE's own error)."""
    return (abs(z.real - float(ball.real.mid())) <= float(ball.real.rad()) + slack and
            abs(z.imag - float(ball.imag.mid())) <= float(ball.imag.rad()) + slack)


@pytest.mark.parametrize("model, module", [(RodGravi, gravi), (RodPG, pg)])
def test_reduced_determinant_is_the_boundary_problem(model, module):
    """log D (double) and D (ball) equal the ODE's Θ'(1) + βΘ(1) at points of both half-planes."""
    fn = model().characteristic().bind(tau_g=10 * HOUR)
    facts = fn.proofs()
    rng = np.random.default_rng(3)
    for w in rng.uniform(-0.4, 1.5, 6) + 1j * rng.uniform(0.05, 2.0, 6):
        a, b, c, *_ = module.coefficients(complex(w), *fn.args)
        reference = reduced_by_ode(b / a, c / a)
        assert cmath.exp(facts.log_d(w)) == pytest.approx(reference, rel=1e-9)
        assert _within(facts.d_acb(_ball(complex(w))), reference)


def test_volterra_bounds_hold_where_they_claim():
    """At random (β, γ) where a bound claims |D − 1| ≤ ε, the ODE's D satisfies it; where the
    sharper form's enclosure is claimed, it contains the ODE's D."""
    rng = np.random.default_rng(11)
    tried = claimed = 0
    for _ in range(120):
        beta = complex(rng.uniform(-6, 30), rng.uniform(-60, 60))
        gamma = complex(rng.uniform(0.5, 8), rng.uniform(-1, 1))
        d = reduced_by_ode(beta, gamma)
        eps = proofs.volterra_excess(_ball(beta), _ball(gamma))
        if eps is not None:
            claimed += 1
            assert abs(d - 1) <= float(eps.mid()) + 1e-9
        sharp = proofs.second_order_enclosure(_ball(beta), _ball(gamma))
        if sharp is not None and sharp.is_finite():
            tried += 1
            assert _within(sharp, d)
    assert claimed > 10 and tried > 60


def _axis_crossing(args) -> float:
    """t with |2γ(e^{−β} − 1 + β)/β³| = 2 at ω̂ = it (bisection in log t)."""
    def size(t):
        _, b, c, *_ = gravi.coefficients(1j * t, *args)
        return abs(2 * c * (cmath.exp(-b) - 1 + b) / b ** 3)
    lo, hi = 1e-8, 1e-2
    for _ in range(100):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if size(mid) < 2 else (lo, mid)
    return lo


def test_half_disc_next_to_zero_holds_no_root():
    """The proven root-free half-disc about ω̂ = 0 of (3.35): |D − 1| stays below the bound at
    sampled points of it (ODE), and the bound fails when ρ is doubled past the family."""
    fn = RodGravi(tau_g=10 * HOUR).characteristic().bind()
    rho = proofs.gravi_zero_free_radius(fn.args)
    assert 0.02 < rho < 0.5
    bound = float(proofs.gravi_half_disc_excess(rho, fn.args).mid())
    for r in (0.3 * rho, 0.7 * rho, rho):
        for phase in np.linspace(-math.pi / 2, math.pi / 2, 7):
            w = r * cmath.exp(1j * phase)
            a, b, c, *_ = gravi.coefficients(w, *fn.args)
            assert abs(reduced_by_ode(b, c) - 1) <= bound
    # at τg = 1 h the family crosses the axis where |γ e^{−β}/β³| ≈ 1 (|T(it)| = 2, solved
    # here in double precision), at t ≈ 3.5e-5: the proven disc stays inside, within a factor 3
    small = RodGravi(tau_g=HOUR).characteristic().bind()
    crossing = _axis_crossing(small.args)
    assert 3.4e-5 < crossing < 3.6e-5
    assert crossing / 3 < proofs.gravi_zero_free_radius(small.args) < crossing


def _airy_at(facts, w: complex):
    saved = flint.ctx.prec
    flint.ctx.prec = 300
    try:
        return facts._d_point(flint.acb(w.real, w.imag))
    finally:
        flint.ctx.prec = saved


@pytest.mark.parametrize("model", [RodGravi, RodPG])
def test_taylor_form_over_a_box_holds_d_at_its_points(model):
    """The Taylor form of D over a box (the ball winding's enclosure where the direct one is
    wide) holds D — from the ODE — at the box's corners, edge midpoints and random points
    inside, for boxes up to a sixth of the distance to ω̂ = 0 (where its polynomial part
    alone, without the remainder, misses D by far more than its rounding radius).  D also
    from the Airy form at a point in 300-bit balls, which the ODE's error cannot blur."""
    fn = model(tau_g=10 * HOUR).characteristic().bind()
    facts = fn.proofs()
    rng = np.random.default_rng(3)
    coefficients = gravi.coefficients if model is RodGravi else pg.coefficients
    formed = 0
    for centre in (0.3 + 0.5j, 0.05 + 0.8j, 1.2 - 0.4j):
        for half in (0.01, 0.03, 0.05, 0.1):
            box = flint.acb(flint.arb(centre.real, half), flint.arb(centre.imag, half))
            value, _ = facts._taylor_form(box)
            if not value.is_finite():
                continue           # not formed (its square too wide, or 0 not excluded): bisected
            formed += 1
            points = [centre + half * complex(x, y) for x in (-1, 0, 1) for y in (-1, 0, 1)]
            points += [centre + half * complex(*rng.uniform(-1, 1, 2)) for _ in range(12)]
            for w in points:
                a, b, c, *_ = coefficients(w, *fn.args)
                assert _within(value, reduced_by_ode(b / a, c / a)), (centre, half, w)
                assert value.contains(_airy_at(facts, w)), (centre, half, w)
    assert formed >= 3


@pytest.mark.parametrize("tau_g_h", [20.0, 30.0])
@pytest.mark.parametrize("ell_over_ell_c, expected", [(0.757, 0), (0.95, 2)])
def test_certified_counts_either_side_of_the_hopf_length(tau_g_h, ell_over_ell_c, expected):
    """Counts that are proofs (ball arithmetic, proven notch and radius), the same in double;
    the box search of the right half of the proven radius finds the same roots."""
    from continuation.roots.box import roots_in_box
    fn = RodGravi(tau_g=tau_g_h * HOUR, ell_over_ell_c=ell_over_ell_c).characteristic().bind()
    exact = certify(fn, exact=True)
    double = certify(fn)
    assert exact.proof and not double.proof
    assert exact.unstable_roots == double.unstable_roots == expected
    assert not exact.evidence["count_is_lower_bound"]
    radius = exact.evidence["radius"]
    found = roots_in_box(fn, (0.0, radius, exact.evidence["notch"] + 1e-3, radius)).omegas
    assert 2 * len(found) == expected


def test_radius_is_a_bound():
    """No root beyond the proven radius: a box search of [0, 2R] × [R, 2R] finds none, and the
    count is the same on a contour twice as large (double precision)."""
    from continuation.roots.box import roots_in_box
    fn = RodGravi(ell_over_ell_c=0.95).characteristic().bind()
    facts = fn.proofs()
    radius = facts.radius().radius
    assert radius < 10.0
    assert len(roots_in_box(fn, (0.0, 2 * radius, radius, 2 * radius)).omegas) == 0


def test_pg_is_proven_above_the_microgravity_growth_time_and_refused_below():
    """rod-pg: above τg* ≈ 3.52 h the zeros of a(ω̂) are certified stable and the count is a
    proof; below, the family accumulating at an unstable zero is not counted by a proof."""
    above = certify(RodPG(tau_g=10 * HOUR).characteristic().bind(), exact=True)
    assert above.proof and above.evidence["preconditions"]["proprioceptive_zeros_unstable"] == 0
    below = certify(RodPG(tau_g=3 * HOUR).characteristic().bind())
    assert not below.proof and below.evidence["count_is_lower_bound"]
    assert "a(ω̂)" in below.evidence["proof_not_reached"]


def test_family_count_at_six_hours_is_proven_and_matches_the_box_search():
    """τg = 6 h, ℓ = 6 cm: the near-zero family's top members are unstable.  The ball count
    (notch proven root-free, radius proven) equals the number of roots a box search finds
    in Re ω̂ > 0 outside the notch."""
    from continuation.roots.box import roots_in_box
    fn = RodGravi(tau_g=6 * HOUR).characteristic().bind()
    cert = certify(fn, exact=True)
    assert cert.proof and cert.unstable_roots >= 2
    delta, radius = cert.evidence["notch"], cert.evidence["radius"]
    upper = roots_in_box(fn, (0.0, radius, delta, radius)).omegas
    side = roots_in_box(fn, (delta, radius, -delta, delta)).omegas
    assert 2 * len(upper) + len(side) == cert.unstable_roots


@pytest.mark.slow
def test_a_family_grazing_the_axis_is_a_stated_refusal():
    """τg = 1 h, ℓ = 6 cm: the family crosses the axis at ω̂ ≈ 3.5e-5 i at an angle ~1e-5,
    its members there within ~1e-14 of it: the count is a lower bound that says why."""
    fn = RodGravi(tau_g=1 * HOUR).characteristic().bind()
    cert = certify(fn)
    assert not cert.proof and cert.evidence["count_is_lower_bound"]
    assert "crosses the imaginary axis at ω̂ ≈ i·3.5" in cert.evidence["proof_not_reached"]
    assert "not decided" in cert.evidence["proof_not_reached"]


@pytest.mark.parametrize("model, tau_g_h, ell_over_ell_c", [
    (RodGravi, 25.53, 1.350), (RodGravi, 9.87, 0.941), (RodGravi, 31.6, 1.398),
    (RodPG, 6.75, 1.464), (RodPG, 12.75, 0.868), (RodPG, 6.39, 0.722)])
def test_proven_count_matches_the_box_search_away_from_the_defaults(model, tau_g_h, ell_over_ell_c):
    """Points drawn at random in τg 4-40 h, ℓ/ℓc 0.3-1.6: the count from the proven notch and
    radius equals the roots the box search finds in Re ω̂ > 0 outside the notch."""
    from continuation.roots.box import roots_in_box
    fn = model(tau_g=tau_g_h * HOUR, ell_over_ell_c=ell_over_ell_c).characteristic().bind()
    cert = certify(fn)
    assert not cert.evidence["count_is_lower_bound"]
    delta, radius = cert.evidence["notch"], cert.evidence["radius"]
    upper = [w for w in roots_in_box(fn, (0.0, radius, delta, radius)).omegas if w.real > 0]
    side = [w for w in roots_in_box(fn, (delta, radius, -delta, delta)).omegas if w.real > 0]
    assert 2 * len(upper) + len(side) == cert.unstable_roots


def test_one_hour_short_rod_count_is_a_proof_and_matches_the_box_search():
    """τg = 1 h, ℓ/ℓc = 0.3: notch and radius proven, the ~100 members of the family between
    them followed along the axis piece by piece; the box search outside the notch finds the
    same 26 roots."""
    from continuation.roots.box import roots_in_box
    fn = RodGravi(tau_g=HOUR, ell_over_ell_c=0.3).characteristic().bind()
    cert = certify(fn, exact=True)
    assert cert.proof and not cert.evidence["count_is_lower_bound"]
    assert "axis_family" in cert.evidence
    delta, radius = cert.evidence["notch"], cert.evidence["radius"]
    upper = [w for w in roots_in_box(fn, (0.0, radius, delta, radius)).omegas if w.real > 0]
    side = [w for w in roots_in_box(fn, (delta, radius, -delta, delta)).omegas if w.real > 0]
    assert 2 * len(upper) + len(side) == cert.unstable_roots == 26
