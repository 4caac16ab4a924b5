"""Branches of periodic orbits: onset against the normal form and closed forms, a fold of cycles,
and a period doubling with its branch switch, each checked against the time stepper."""
import math

import numpy as np
import pytest

from continuation.branches.periodic import CollocationOptions, solve_orbit
from continuation.branches.periodic.branch import (BranchOptions, orbits_from_hopf,
                                                   orbits_from_period_doubling)
from tests.continuation.branches.periodic_reference import (cubic_quintic, mackey_glass,
                                                            mackey_glass_hopf, stepper_cycle, wright)
from tests.continuation.pendulum_fixture import pendulum_system, xi_star, y_star

FINE = BranchOptions(collocation=CollocationOptions(intervals=20, degree=4), initial_amplitude=1e-3,
                     step=1e-3, max_points=30)


def landed(branch):
    return sorted((o for o in branch.orbits if o.evidence.get("landed")), key=lambda o: o.value)


def test_wright_onset_matches_the_closed_form_amplitude_and_period():
    """Wright's equation at α = π/2 + ε: amplitude (half of max − min) → sqrt(40ε/(3π − 2))
    (Chow & Mallet-Paret's expansion) and period → 4, with errors O(ε)."""
    a0 = math.pi / 2
    eps = (1e-2, 1e-3, 1e-4)
    branch = orbits_from_hopf(wright, "alpha", a0, a0, FINE, bounds=(1.5, a0 + 0.011),
                              at=[a0 + e for e in eps])
    orbits = {round(o.value - a0, 8): o for o in landed(branch)}
    errors = []
    for e in eps:
        orbit = orbits[round(e, 8)]
        closed = math.sqrt(40 * e / (3 * math.pi - 2))
        errors.append(abs(orbit.amplitude["x"] / 2 / closed - 1))
        assert abs(orbit.period / 4 - 1) < 0.3 * e      # measured 0.17 ε
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-4                              # measured 4.8e-5 at ε = 1e-4


def test_pendulum_onset_ratio_to_the_normal_form_tends_to_one():
    """Pendulum (3.6) near y*: collocation amplitude / normal-form amplitude → 1 and the
    period → 2π/ξ* of (3.10) (closed form, independent of both codes)."""
    ys = y_star()
    deltas = (1e-4, 1e-5, 1e-6)
    branch = orbits_from_hopf(pendulum_system, "y", ys, xi_star(), FINE, bounds=(0.99, ys + 1.1e-4),
                              at=[ys + d for d in deltas])
    nf = branch.normal_form
    assert branch.origin["criticality"] == "supercritical"
    ratios, period_errors = [], []
    for orbit in landed(branch)[:3][::-1]:           # largest δ first
        ratios.append(abs(orbit.amplitude["theta"] / 2 / nf.predicted_amplitude(orbit.value) - 1))
        period_errors.append(abs(orbit.period * xi_star() / (2 * math.pi) - 1))
    assert ratios[0] > ratios[1] > ratios[2]
    assert ratios[2] < 2e-4                              # measured 7e-5 at δ = 1e-6
    assert period_errors[2] < 1e-6 and period_errors[0] < 1e-5


def test_cubic_quintic_fold_of_cycles_is_detected_refined_and_checked_by_the_stepper():
    """x' = −αx(t−1) + x³ − x⁵: subcritical Hopf at π/2, unstable orbits turning back at a fold
    of cycles.  At the fold the second multiplier is 1; the orbits before it are unstable and
    after it stable.  The stepper agrees: below the fold every start decays to 0; between the
    fold and π/2 a large start settles on the stable orbit of the branch."""
    options = BranchOptions(collocation=CollocationOptions(intervals=30, degree=4), max_points=40)
    branch = orbits_from_hopf(cubic_quintic, "alpha", math.pi / 2, math.pi / 2, options, bounds=(1.0, 1.7),
                              at=(1.5,))
    assert branch.origin["criticality"] == "subcritical"
    folds = [p for p in branch.special_points if p.kind == "fold"]
    assert len(folds) == 1
    fold = folds[0]
    # a turning point: the parameter is smallest there, below both orbits that bracket it
    assert fold.refined and fold.value <= min(min(fold.bracket), min(branch.values))
    assert min(fold.bracket) - fold.value < abs(fold.bracket[1] - fold.bracket[0]) + 1e-3
    assert abs(fold.multiplier - 1) < 1e-4
    amplitude_at_fold = fold.orbit.amplitude["x"]
    for orbit in branch.orbits:
        if abs(orbit.amplitude["x"] - amplitude_at_fold) < 0.05:
            continue
        assert orbit.stable is (orbit.amplitude["x"] > amplitude_at_fold)
    # the time stepper on both sides of the fold
    below = fold.value - 0.02
    run = stepper_cycle(cubic_quintic(below), np.array([1.2]), 200.0, rtol=1e-9, atol=1e-12)[3]
    assert np.abs(run.sample(np.linspace(190, 200, 50))).max() < 1e-3
    stable_at = [o for o in landed(branch) if o.value == 1.5 and o.stable]
    assert len(stable_at) == 1
    period, amplitude, _, _ = stepper_cycle(cubic_quintic(1.5), np.array([1.2]), 300.0)
    assert abs(period / stable_at[0].period - 1) < 1e-6
    assert abs(amplitude / stable_at[0].amplitude["x"] - 1) < 1e-6


@pytest.mark.slow
def test_mackey_glass_period_doubling_is_detected_switched_and_checked_by_the_stepper():
    """Mackey–Glass (β = 2, γ = 1, τ = 2) continued in n from its Hopf point: a real multiplier
    reaches −1 (period doubling) near n = 7.40; the orbits are stable before, unstable after.
    The branch switched there has period ≈ 2T; the stepper just past the point settles on a
    cycle of two unequal crossing intervals whose sum is that period."""
    n0, xi = mackey_glass_hopf()
    options = BranchOptions(collocation=CollocationOptions(intervals=40, degree=4), max_points=200, max_step=2.0)
    branch = orbits_from_hopf(mackey_glass, "n", n0, xi, options, bounds=(4.0, 7.6))
    doublings = [p for p in branch.special_points if p.kind == "period_doubling"]
    assert len(doublings) == 1
    pd = doublings[0]
    assert pd.refined and abs(pd.multiplier + 1) < 1e-8
    for orbit in branch.orbits:
        if abs(orbit.value - pd.value) > 0.05:
            assert orbit.stable is (orbit.value < pd.value)
    target = round(pd.value + 0.05, 3)
    doubled = orbits_from_period_doubling(mackey_glass, pd, BranchOptions(
        collocation=CollocationOptions(intervals=40, degree=4), max_points=12, step=0.01),
        bounds=(pd.value - 0.1, 7.6), at=(target,), amplitude=0.01)
    on_target = [o for o in landed(doubled) if o.value == target]
    assert len(on_target) == 1 and on_target[0].stable is True
    assert abs(on_target[0].period / (2 * pd.period) - 1) < 0.01
    period, _, intervals, _ = stepper_cycle(mackey_glass(target), np.array([0.5]), 1500.0, level=1.0)
    assert abs(intervals[-1] - intervals[-2]) > 1e-4          # two unequal half-periods
    assert abs((intervals[-1] + intervals[-2]) / on_target[0].period - 1) < 1e-6
    # before the doubling the stepper's alternation dies out
    _, _, before, _ = stepper_cycle(mackey_glass(pd.value - 0.1), np.array([0.5]), 1500.0, level=1.0)
    assert abs(before[-1] - before[-2]) < 1e-7


def test_branch_options_refuse_bad_input():
    with pytest.raises(ValueError, match=r"steps: need 0 < min_step <= step <= max_step; got step=1.0, max_step=0.5"):
        BranchOptions(step=1.0, max_step=0.5)
    with pytest.raises(ValueError, match=r"max_points must be an integer in \[1, 100000\]; got 0"):
        BranchOptions(max_points=0)


def test_a_branch_joining_two_hopf_points_stops_at_the_second():
    """Orbits r² = μ(1 − μ) between Hopf points at μ = 0 and 1: the branch from μ = 0 follows
    the closed-form amplitude and ends at μ = 1 ("hopf"), with no turning point reported where
    it would pass through zero amplitude."""
    from tests.continuation.branches.periodic_reference import hopf_to_hopf
    options = BranchOptions(collocation=CollocationOptions(intervals=20, degree=4), max_points=200)
    branch = orbits_from_hopf(hopf_to_hopf, "mu", 0.0, 1.0, options, bounds=(-0.5, 1.5))
    assert branch.status == "hopf", branch.message
    assert branch.special_points == []
    assert 0.99 < branch.values[-1] < 1.0
    for orbit in branch.orbits:
        closed = 2 * math.sqrt(orbit.value * (1 - orbit.value))
        assert abs(orbit.amplitude["x"] - closed) < 1e-8 * max(1.0, closed) + 1e-9
        assert abs(orbit.period - 2 * math.pi) < 1e-9


def test_torus_bifurcation_is_refined_where_the_closed_form_puts_it():
    """Two uncoupled oscillators: along μ the orbit |z1| = 1, z2 = 0 keeps T = 2π while its
    multiplier pair e^{2π(μ ± iω2)} crosses the unit circle at μ = 0 — a torus point with the
    pair at e^{±2πiω2}; stable before, unstable after."""
    from continuation.branches.periodic import orbits_from_orbit
    from tests.continuation.branches.periodic_reference import two_oscillators
    options = CollocationOptions(intervals=20, degree=4)
    start = solve_orbit(two_oscillators, -0.2, lambda t: np.c_[np.cos(t), np.sin(t), 0 * t, 0 * t],
                        6.0, options, parameter="mu")
    branch = orbits_from_orbit(two_oscillators, start, BranchOptions(collocation=options, step=0.05,
                                                                     max_step=0.1, max_points=20),
                               bounds=(-0.2, 0.2))
    tori = [p for p in branch.special_points if p.kind == "torus"]
    assert len(tori) == 1 and tori[0].refined
    assert abs(tori[0].value) < 1e-8
    assert abs(tori[0].multiplier - np.exp(2j * math.pi * 0.37)) < 1e-7
    for orbit in branch.orbits:
        if abs(orbit.value) > 1e-3:
            assert orbit.stable is (orbit.value < 0)
            pair = [m for m in orbit.multipliers if m.imag > 1e-6][0]
            assert abs(pair - np.exp(2 * math.pi * (orbit.value + 0.37j))) < 1e-7
