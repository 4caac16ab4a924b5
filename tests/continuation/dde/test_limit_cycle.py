"""Limit-cycle analysis on synthetic signals and on the spring-pendulum (3.6), thesis Fig. 3.1."""
import json

import numpy as np
import pytest

from continuation.dde import solve_dde
from continuation.dde.limit_cycle import (analyse_time_series, classify_orbit,
                                      windowed_dominant_period)
from pendulum_fixture import pendulum_system, rightmost_root, xi_star, y_star


def _run(y, t_end, theta0=0.01, rtol=1e-7, atol=1e-10, dt=0.05):
    r = solve_dde(pendulum_system(y), [theta0, 0.0], (0.0, t_end), rtol=rtol, atol=atol,
                  on_failure="raise")
    t = np.arange(0.0, t_end, dt)
    return t, r.sample(t)[:, 0]


# -- synthetic signals ------------------------------------------------------------------------
def test_synthetic_sine_period_amplitude():
    t = np.linspace(0, 100, 20001)
    a = analyse_time_series(t, 0.3 * np.sin(2 * np.pi * t / 7.0 + 0.4))
    assert a.verdict == "limit_cycle" and a.settled and a.oscillates
    assert abs(a.period - 7.0) < 1e-6 * 7 and a.period_spread < 1e-5
    assert abs(a.amplitude - 0.3) < 1e-5
    assert abs(a.growth_rate) < 1e-4
    json.dumps(a.to_json())


@pytest.mark.parametrize("sigma", [-0.05, 0.03])
def test_synthetic_growth_rate(sigma):
    t = np.linspace(0, 120, 24001)
    x = 1e-3 * np.exp(sigma * t) * np.cos(1.3 * t)
    a = analyse_time_series(t, x, growth_window=(10, 100))
    assert abs(a.growth_rate - sigma) < 1e-3 * abs(sigma)
    # growth far below ``blowup`` is "growing" (not settled), not "diverges"
    assert a.verdict == ("decays" if sigma < 0 else "growing")
    if sigma > 0:
        assert not a.settled and a.amplitude_trend > 0


def test_monotone_decay_does_not_oscillate():
    t = np.linspace(0, 50, 5001)
    a = analyse_time_series(t, 0.01 * np.exp(-0.2 * t), growth_window=(5, 40))
    assert a.verdict == "decays" and not a.oscillates
    assert abs(a.growth_rate + 0.2) < 1e-6


def test_orbit_classification():
    s = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    assert classify_orbit(np.cos(s), 0.02 * np.sin(s))[0] == "pendular"
    assert classify_orbit(np.cos(s), 0.5 * np.sin(s))[0] == "elliptic"
    label, ratio = classify_orbit(np.cos(s), np.sin(s))
    assert label == "circular" and abs(ratio - 1) < 1e-12
    t = np.linspace(0, 70, 7001)
    a = analyse_time_series(t, np.cos(t), tip=(np.cos(t), 0.5 * np.sin(t)))
    assert a.orbit == "elliptic" and abs(a.axis_ratio - 0.5) < 1e-2


def test_windowed_dominant_period():
    t = np.linspace(0, 400, 40001)
    period = np.where(t < 200, 8.0, 5.0)
    phase = np.cumsum(2 * np.pi / period) * (t[1] - t[0])
    centres, periods = windowed_dominant_period(t, np.sin(phase), 80.0)
    early = periods[centres + 40 <= 200]
    late = periods[centres - 40 >= 200]
    assert np.all(np.abs(early - 8.0) < 0.02 * 8) and np.all(np.abs(late - 5.0) < 0.02 * 5)


def test_bad_input_names_parameter():
    t = np.linspace(0, 10, 100)
    with pytest.raises(ValueError, match=r"cycle_tol must be in \(0, 1\); got 2"):
        analyse_time_series(t, np.sin(t), cycle_tol=2)
    with pytest.raises(ValueError, match="t and x must be 1-D arrays of equal length"):
        analyse_time_series(t, np.sin(t)[:50])
    with pytest.raises(ValueError, match=r"window must be in"):
        windowed_dominant_period(t, np.sin(t), 100.0)


# -- the spring-pendulum, thesis Fig. 3.1c ------------------------------------------------------
def test_pendulum_y09_decays_without_oscillation():
    t, theta = _run(0.9, 100.0)
    a = analyse_time_series(t, theta, growth_window=(20, 90))
    assert a.verdict == "decays" and not a.oscillates
    # rightmost root is real here: Newton from a real guess
    root = rightmost_root(0.9, guess=-0.1)
    assert abs(root.imag) < 1e-12
    assert abs(a.growth_rate - root.real) < 0.02 * abs(root.real)


def test_pendulum_y099_decays_with_oscillation_at_linear_rate():
    t, theta = _run(0.99, 200.0)
    a = analyse_time_series(t, theta, growth_window=(20, 150))
    assert a.verdict == "decays" and a.oscillates
    root = rightmost_root(0.99)
    assert root.real < 0 < root.imag
    assert abs(a.growth_rate - root.real) < 0.02 * abs(root.real)


def test_pendulum_y0995_limit_cycle():
    t, theta = _run(0.995, 300.0, rtol=1e-6, atol=1e-9)
    a = analyse_time_series(t, theta, cycles=5)
    assert a.verdict == "limit_cycle" and a.settled
    assert a.period_spread < 1e-3 * a.period
    assert 0.05 < a.amplitude < 0.5


def test_pendulum_early_growth_matches_rightmost_root():
    """Second route: Re ω from Newton on (3.11) vs the slope of the simulated envelope."""
    y = 0.995
    t, theta = _run(y, 70.0, theta0=1e-7)
    a = analyse_time_series(t, theta, growth_window=(8.0, 65.0))
    root = rightmost_root(y)
    assert root.real > 0
    assert abs(a.growth_rate - root.real) < 0.02 * root.real
    assert abs(a.period - 2 * np.pi / root.imag) < 0.02 * a.period


@pytest.mark.slow
def test_pendulum_supercritical_scaling_near_y_star():
    """Amplitude² ∝ (y − y*) and period → 2π/ξ* (supercritical Hopf at (3.10))."""
    ys = y_star()
    assert abs(ys - 0.993) < 5e-4                    # thesis: y* ≃ 0.993
    deltas = np.array([2e-4, 4e-4, 6e-4])
    amps, periods = [], []
    for d in deltas:
        t, theta = _run(ys + d, 3000.0, theta0=0.03, rtol=1e-8, atol=1e-11)
        a = analyse_time_series(t, theta, cycles=8, cycle_tol=2e-3)
        assert a.verdict == "limit_cycle", a
        amps.append(a.amplitude)
        periods.append(a.period)
    slope = np.array(amps) ** 2 / deltas
    assert np.ptp(slope) < 0.05 * slope.mean(), slope
    target = 2 * np.pi / xi_star()
    errors = np.abs(np.array(periods) - target) / target
    assert errors[0] < 2e-3 and errors[0] <= errors[-1], errors


# -- measures from the dense output; the settled verdict ------------------------------------------
def _neutral_sine_run(rtol):
    """x' = −(π/2) x(t − 1) with history sin(πt/2): the solution is sin(πt/2) exactly
    (amplitude 1, period 4), a neutral cycle, so the only error is the integration's."""
    import math
    from continuation.equation.delay_system import DelaySystem
    system = DelaySystem(name="neutral sine", state_names=("x",), delays=(1.0,),
                         rhs=lambda t, x, xd: np.array([-(math.pi / 2) * xd[0, 0]]),
                         equilibrium=np.zeros(1))
    run = solve_dde(system, lambda t: np.array([math.sin(math.pi * t / 2)]), (0.0, 200.0),
                    rtol=rtol, atol=rtol * 1e-2, initial_value=[0.0], method="DOP853",
                    on_failure="raise")
    fine = np.linspace(0.0, 200.0, 100_001)
    integration_error = np.max(np.abs(run.sample(fine)[:, 0] - np.sin(np.pi * fine / 2)))
    return run, integration_error


@pytest.mark.parametrize("rtol", [1e-8, 1e-10])
def test_dense_amplitude_and_period_carry_only_the_integration_error(rtol):
    run, integration_error = _neutral_sine_run(rtol)
    t = np.arange(0.013, 200.0, 0.05)     # samples that miss the extrema (t = 1 + 2k)
    x = run.sample(t)[:, 0]
    dense = analyse_time_series(t, x, solution=run.solution)
    sampled = analyse_time_series(t, x)
    assert dense.dense and dense.verdict == "limit_cycle" and dense.settled
    assert abs(dense.amplitude - 1.0) <= max(integration_error, 1e-12)
    assert abs(dense.period - 4.0) <= max(integration_error, 1e-12)
    # the sampled max − min misses the peak by ~(π/2 · 0.05)²/8 · ... : far above rtol
    assert abs(sampled.amplitude - 1.0) > 1e-5


def test_dense_extrema_and_crossings_are_roots_of_the_interpolant():
    from continuation.dde.limit_cycle import dense_crossings, dense_extrema
    run, _ = _neutral_sine_run(1e-10)
    ups = dense_crossings(run.solution, 0, 0.0, 0.5, 40.0)
    assert np.allclose(ups, 4.0 * np.arange(1, 10), atol=1e-8)
    times, values = dense_extrema(run.solution, 0, 0.5, 40.0)
    assert np.allclose(times, 1.0 + 2.0 * np.arange(20), atol=1e-6)
    assert np.allclose(values, np.where(np.arange(20) % 2 == 0, 1.0, -1.0), atol=1e-9)
    with pytest.raises(ValueError, match=r"component must be in \[0, 1\); got 3"):
        dense_crossings(run.solution, 3, 0.0, 0.5, 40.0)


def test_growing_amplitude_is_not_called_a_limit_cycle():
    """Regression: the verdict looked only at the change per cycle over the last cycles; on
    the pendulum 2e-4 above y*, started at θ = 1e-3, the amplitude at t = 600 changes by
    0.5 % a cycle (below cycle_tol) but is still 3 % short of the cycle it reaches later,
    and was called a limit cycle."""
    y = y_star() + 2e-4
    run = solve_dde(pendulum_system(y), [1e-3, 0.0], (0.0, 2000.0), rtol=1e-8, atol=1e-11,
                    on_failure="raise")
    early_t = np.arange(0.0, 600.0, 0.05)
    early = analyse_time_series(early_t, run.sample(early_t)[:, 0], solution=run.solution)
    assert early.amplitude_change_per_cycle < 1e-2      # the old rule's test passes
    assert early.verdict == "growing" and not early.settled
    assert early.amplitude_trend > 0 and early.projected_change > 1e-2
    t = np.arange(0.0, 2000.0, 0.05)
    late = analyse_time_series(t, run.sample(t)[:, 0], solution=run.solution)
    assert late.verdict == "limit_cycle" and late.settled
    assert late.projected_change < 1e-6
    assert early.amplitude < 0.98 * late.amplitude


def test_amplitude_decreasing_towards_a_cycle_is_not_settled():
    t = np.linspace(0.0, 300.0, 60_001)
    x = (1.0 + 0.5 * np.exp(-t / 3000.0)) * np.sin(t)
    a = analyse_time_series(t, x)
    assert a.amplitude_change_per_cycle < 1e-2
    assert a.verdict == "not_settled" and not a.settled and a.amplitude_trend < 0
    settled = analyse_time_series(t, (1.0 + 0.5 * np.exp(-t / 20.0)) * np.sin(t))
    assert settled.verdict == "limit_cycle" and settled.settled
