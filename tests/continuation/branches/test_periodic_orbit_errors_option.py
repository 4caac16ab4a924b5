"""solve_orbit(errors=False): the same orbit and multipliers without their error estimates
(which solve the orbit again on the halved mesh)."""
import math

import numpy as np

from continuation.branches.periodic import CollocationOptions, solve_orbit
from tests.continuation.branches.periodic_reference import hopf_ode


def test_without_error_estimates_the_orbit_and_multipliers_are_unchanged():
    mu = 0.3
    options = CollocationOptions(intervals=20, degree=4)
    guess = lambda t: np.c_[0.5 * np.cos(t), 0.5 * np.sin(t)]  # noqa: E731
    with_errors = solve_orbit(hopf_ode, mu, guess, 6.0, options)
    without = solve_orbit(hopf_ode, mu, guess, 6.0, options, errors=False)
    assert without.multiplier_errors is None and with_errors.multiplier_errors is not None
    assert without.period == with_errors.period
    np.testing.assert_array_equal(without.multipliers, with_errors.multipliers)
    assert abs(abs(without.multipliers[1]) - math.exp(-4 * math.pi * mu)) < 1e-6   # closed form
