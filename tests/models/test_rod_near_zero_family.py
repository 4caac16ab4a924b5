"""A second root family of rod-gravi (3.35), accumulating at the essential singularity ω̂ = 0,
which is unstable at small τg: there the Hopf curve of Fig. 3.7 is not the stability boundary.

F depends on ω̂ only through b = K e^{−ω̂}/(ω̂(ω̂ + τ1)) (τ1 = τr/τm = 1), so the roots near 0
are ω̂_n with b(ω̂_n) = b_n, the large zeros of F(1, b, y).  For large b_n, e^{−b_n} ≈ −b_n³/y
and, with κ = β (ℓ/r) τr/τg,

    Re ω̂_n ≈ (Im ω̂_n)² (2 − L_n/κ),   L_n = 3 ln(κ / Im ω̂_n) − ln y,          (*)

so the tail (ω̂ → 0) is always stable, but when 2κ is large (small τg) the top members of the
family, Im ω̂ ≈ 0.3-0.5, are unstable while the flutter pair (Im ω̂ ≈ 0.8) is still stable.
Three routes: the Airy determinant, shooting of the boundary-value problem, the time stepper.
"""
import functools
import math

import numpy as np
import pytest

from continuation.roots.shooting import confirm_root, shooting_characteristic
from continuation.dde.limit_cycle import growth_rate
from continuation.roots.box import roots_in_box
from models.rods import gravi
from models.rods import parameters as P
from models.rods.critical import newton_root
from models.rods.gravi import RodGravi
from models.rods.greenhill import alpha0

HOUR = 3600.0
TAU_R = P.TAU_R.default          # Table 3.1: 12 min, the unit of ω̂


def _bound(tau_g_h, ell):
    return RodGravi().characteristic().bind(tau_g=tau_g_h * HOUR, ell_over_ell_c=ell)


@functools.lru_cache(maxsize=None)
def _hopf_box_roots(tau_g_h, ell):
    return tuple(r.omega for r in roots_in_box(_bound(tau_g_h, ell), RodGravi.hopf_box).roots)


def _shooting(bound):
    def coeff(w):
        return gravi.coefficients(w, *bound.args)[:3]
    return shooting_characteristic(coeff, lambda w: (1.0, 0.0),
                                   lambda w: (coeff(w)[1], coeff(w)[0]))


def test_small_tau_g_rightmost_root_is_not_the_flutter_pair():
    """τg = 1 h, ℓ = 0.3 ℓc: the rightmost root in the Hopf box is a member of the near-zero
    family (measured 0.05431 + 0.49289i), unstable, while the flutter root near 0.82i is
    stable; the shooting route confirms both to 1e-8."""
    bound = _bound(1.0, 0.3)
    found = _hopf_box_roots(1.0, 0.3)
    rightmost = max(found, key=lambda w: w.real)
    flutter = max(found, key=lambda w: w.imag)
    assert rightmost.real > 0.04 and rightmost.imag < 0.6
    assert abs(rightmost - (0.05431 + 0.49289j)) < 1e-4          # independent mpmath polish
    assert flutter.real < 0 and flutter.imag > 0.75
    shooting = _shooting(bound)
    for root in (rightmost, flutter):
        confirm_root(shooting, root, rtol=1e-8)


def test_tail_of_the_family_follows_the_asymptotic_law():
    """A deep member (Im ω̂ ≈ 0.01) at τg = 1 h, ℓ = 0.3 ℓc: Newton on F from a guess, then
    its real part against (*) from its imaginary part (measured: 4 digits)."""
    bound = _bound(1.0, 0.3)
    root = newton_root(bound, -8.2e-5 + 0.01004j)
    p = dict(zip(bound.equation.parameters, bound.args))
    ell = 0.3 * RodGravi().ell_c
    kappa = p["beta"] * (ell / p["r"]) * p["tau_r"] / p["tau_g"]
    y = alpha0() * 0.3 ** 3
    predicted = root.imag ** 2 * (2 - (3 * math.log(kappa / root.imag) - math.log(y)) / kappa)
    assert root.real < 0                                          # the tail is stable
    assert root.real == pytest.approx(predicted, rel=2e-3)


@pytest.mark.parametrize("tau_g_h, unstable", [(2.5, True), (3.5, False)])
def test_family_switches_side_near_the_measured_tau_g(tau_g_h, unstable):
    """At ℓ = 0.5 ℓc the family's top turns unstable below τg ≈ 2.91 h (found by bisection);
    the flutter pair stays stable at both τg."""
    found = _hopf_box_roots(tau_g_h, 0.5)
    family = [w for w in found if w.imag < 0.6]
    flutter = max(found, key=lambda w: w.imag)
    assert family and flutter.real < 0
    assert (max(w.real for w in family) > 0) is unstable


def test_time_stepper_grows_at_the_family_rate_though_the_flutter_root_is_stable():
    """The planar rod (3.22) at τg = 1 h, ℓ = 0.3 ℓc from a 1e-9 perturbation (linear to the
    end: |θ| ≤ 0.051 rad at 48 h): after the beating of several family members (Re ω̂ 0.054, 0.037,
    0.023, …) dies out, the envelope grows at Re ω̂ of the rightmost root (measured 0.2738/h
    over 30-48 h against 0.2715/h, n = 16 and 24 alike) and oscillates at its frequency."""
    from models.rods.simulate_planar import simulate_planar_rod
    run = simulate_planar_rod(0.3, 48 * HOUR, n_nodes=16, perturbation=1e-9, tau_g=HOUR,
                              rtol=1e-8, atol=1e-16)
    rate_per_hour = growth_rate(run.t, run.tip_angle, (30 * HOUR, 48 * HOUR)) * HOUR
    rightmost = max(_hopf_box_roots(1.0, 0.3), key=lambda w: w.real)
    assert np.max(np.abs(run.tip_angle)) < 0.1                   # linear regime
    assert rate_per_hour == pytest.approx(rightmost.real / TAU_R * HOUR, rel=0.02)
    assert run.analysis.period == pytest.approx(2 * math.pi / rightmost.imag * TAU_R, rel=0.02)
