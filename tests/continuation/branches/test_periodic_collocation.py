"""Collocation of periodic orbits against independent references: the DDE time stepper, a closed
form (the Hopf normal-form ODE), and the mesh-convergence order."""
import math

import numpy as np
import pytest

from continuation.branches.periodic import CollocationOptions, Mesh, solve_orbit
from continuation.branches.periodic.branch import BranchOptions, orbits_from_hopf
from continuation.errors import NumericalFailure
from tests.continuation.branches.periodic_reference import hopf_ode, stepper_cycle, wright
from tests.continuation.pendulum_fixture import pendulum_system, xi_star, y_star


def rel(a, b):
    return abs(a - b) / abs(b)


# ---------------------------------------------------------------------------- closed form
def test_hopf_ode_orbit_period_amplitude_and_multiplier_match_the_closed_form():
    """x' = μx − y − x r², y' = x + μy − y r²: r = √μ, T = 2π, multipliers 1, e^{−4πμ}."""
    mu = 0.3
    orbit = solve_orbit(hopf_ode, mu, lambda t: np.c_[0.5 * np.cos(t), 0.5 * np.sin(t)], 6.0,
                        CollocationOptions(intervals=40, degree=5))
    assert rel(orbit.period, 2 * math.pi) < 1e-10
    assert rel(orbit.amplitude["x"], 2 * math.sqrt(mu)) < 1e-9
    assert orbit.trivial_error < 1e-9
    assert rel(abs(orbit.multipliers[1]), math.exp(-4 * math.pi * mu)) < 1e-8
    assert orbit.stable is True


# ---------------------------------------------------------------------------- time stepper
@pytest.mark.parametrize("alpha", [2.0, 2.5])
def test_wright_orbit_agrees_with_the_time_stepper(alpha):
    """Wright's equation at α > π/2: the collocation orbit has the stepper's period and
    amplitude to 1e-6 relative (measured ~1e-10).  Newton starts from an early, unsettled
    stretch of the run (t = 10, one rounded period) — a guess, not the answer."""
    period, amplitude, intervals, run = stepper_cycle(wright(alpha), np.array([0.5]), 300.0)
    assert np.ptp(intervals[-5:]) < 1e-9 * period           # the stepper has settled
    rough = round(float(intervals[0]), 1)
    orbit = solve_orbit(wright, alpha, lambda t: run.sample(10.0 + t), rough,
                        CollocationOptions(intervals=40, degree=5))
    assert rel(orbit.period, period) <= 1e-6
    assert rel(orbit.amplitude["x"], amplitude) <= 1e-6
    assert orbit.stable is True and orbit.trivial_error < 1e-6


def test_pendulum_orbits_landed_on_the_hopf_branch_agree_with_the_time_stepper():
    """The pendulum (3.6) branch from y* landed at three y: period and amplitude of θ agree with
    the stepper's limit cycle to 1e-6 relative; the dominant non-trivial multiplier agrees with
    the rate at which the stepper's cycle lengths converge."""
    targets = (0.9935, 0.9945, 0.9955)
    branch = orbits_from_hopf(pendulum_system, "y", y_star(), xi_star(),
                              BranchOptions(collocation=CollocationOptions(intervals=40, degree=5)),
                              bounds=(0.99, 0.996), at=targets)
    landed = {round(o.value, 6): o for o in branch.orbits if o.evidence.get("landed")}
    assert set(targets) <= set(landed)
    for y in targets:
        period, amplitude, intervals, _ = stepper_cycle(pendulum_system(y), np.array([0.1, 0.0]), 800.0,
                                                        crossings_from=0.02)
        orbit = landed[y]
        assert orbit.value == y
        assert rel(orbit.period, period) <= 1e-6
        assert rel(orbit.amplitude["theta"], amplitude) <= 1e-6
        assert orbit.stable is True
        # the cycle-length defects shrink by the dominant multiplier per period
        defects = intervals - period
        usable = np.nonzero(np.abs(defects) > 1e-7 * period)[0]
        ratios = defects[usable[1:]] / defects[usable[:-1]]
        assert abs(np.median(ratios[-5:]) - orbit.multipliers[1].real) < 2e-3


# ---------------------------------------------------------------------------- mesh
@pytest.mark.parametrize("degree", [3, 4])
def test_period_converges_at_least_at_order_m_plus_1(degree):
    """Wright (α = 2) on uniform meshes: the period error falls at least like N^{-(m+1)}
    (measured: about N^{-2m} for m = 3, 4), against a degree-7 reference."""
    ref = solve_orbit(wright, 2.0, lambda t: np.c_[1.5 * np.sin(2 * math.pi * t / 4.4)], 4.4,
                      CollocationOptions(intervals=60, degree=7, adapt=False)).period
    errors = []
    sizes = (8, 16, 32)
    for n_int in sizes:
        orbit = solve_orbit(wright, 2.0, lambda t: np.c_[1.5 * np.sin(2 * math.pi * t / 4.4)], 4.4,
                            CollocationOptions(intervals=n_int, degree=degree, adapt=False))
        errors.append(abs(orbit.period - ref))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders >= degree + 1 - 0.3), orders


def test_trivial_multiplier_is_within_1e8_of_one_on_fine_meshes():
    for degree, n_int in ((4, 80), (6, 40)):
        orbit = solve_orbit(wright, 2.0, lambda t: np.c_[1.5 * np.sin(2 * math.pi * t / 4.4)], 4.4,
                            CollocationOptions(intervals=n_int, degree=degree))
        assert orbit.trivial_error < 1e-8
    orbit = solve_orbit(pendulum_system, 0.9945, lambda t: np.c_[0.1 * np.sin(0.86 * t), 0.086 * np.cos(0.86 * t)],
                        7.3, CollocationOptions(intervals=80, degree=5))
    assert orbit.trivial_error < 1e-8


def test_adapted_mesh_reduces_the_error_of_a_steep_orbit():
    """Pendulum at y = 0.9975 (a steep profile): with 40 intervals the adapted mesh gives a
    trivial multiplier at least 10× closer to 1 than the uniform one."""
    guess = solve_orbit(pendulum_system, 0.9975, lambda t: np.c_[0.18 * np.sin(0.856 * t), 0.15 * np.cos(0.856 * t)],
                        7.34, CollocationOptions(intervals=160, degree=4))
    uniform = solve_orbit(pendulum_system, 0.9975, guess, guess.period,
                          CollocationOptions(intervals=40, degree=4, adapt=False))
    adapted = solve_orbit(pendulum_system, 0.9975, guess, guess.period,
                          CollocationOptions(intervals=40, degree=4, adapt=True))
    assert adapted.trivial_error * 10 < uniform.trivial_error
    assert rel(adapted.period, guess.period) < rel(uniform.period, guess.period)


def test_mesh_and_options_refuse_bad_input():
    with pytest.raises(ValueError, match=r"degree must be an integer in \[3, 7\]; got 8"):
        Mesh.uniform(10, 8)
    with pytest.raises(ValueError, match=r"intervals must be an integer in \[2, 100000\]; got 1"):
        CollocationOptions(intervals=1)
    with pytest.raises(ValueError, match=r"period must be a finite number > 0; got -1"):
        solve_orbit(wright, 2.0, lambda t: np.c_[np.sin(t)], -1.0)


def test_newton_from_the_equilibrium_is_a_clear_failure():
    """A constant guess has no orbit nearby: the collocation matrix is singular (the phase
    condition vanishes) — a NumericalFailure, never an orbit of zero amplitude."""
    with pytest.raises(NumericalFailure):
        solve_orbit(wright, 2.0, lambda t: np.zeros((len(t), 1)), 4.4)


def test_a_state_the_equations_ignore_is_a_neutral_direction_not_a_failure():
    """Wright's equation with z' = x added: f does not depend on z, so z + c is an orbit for
    every c (∫x = 0 over a period).  Regression: the collocation matrix was singular and
    Newton stalled on such a non-isolated orbit (the planar rod's nodal curvatures have one
    combination its shape ignores).  Now z is pinned by ∫⟨u − u_ref, e_z⟩ = 0, the period and
    multipliers are Wright's, and the exact multiplier 1 of the neutral mode is set apart."""
    from continuation.equation.delay_system import DelaySystem

    def augmented(alpha):
        def rhs(t, x, x_delayed):
            return np.array([-alpha * x_delayed[0, 0] * (1.0 + x[0]), x[0]])
        return DelaySystem(name="wright+z", state_names=("x", "z"), delays=(1.0,), rhs=rhs,
                           equilibrium=np.zeros(2))

    options = CollocationOptions(intervals=40, degree=5)
    plain = solve_orbit(wright, 2.0, lambda t: np.c_[1.5 * np.sin(2 * math.pi * t / 4.4)], 4.4, options)
    guess = lambda t: np.c_[plain(t)[:, 0], 0.3 + 0.2 * np.cos(2 * math.pi * t / 4.4)]
    orbit = solve_orbit(augmented, 2.0, guess, 4.4, options)
    assert rel(orbit.period, plain.period) < 1e-10
    assert orbit.evidence["structural_multipliers"] == 1
    assert orbit.trivial_error < 1e-8
    assert abs(orbit.multipliers[1] - plain.multipliers[1]) < 1e-8
    assert orbit.stable is True


# ---------------------------------------------------------------------------- multiplier errors
@pytest.mark.parametrize("intervals, degree", [(6, 3), (10, 3), (8, 4)])
def test_multiplier_error_estimate_bounds_the_closed_form_error(intervals, degree):
    """Hopf normal-form ODE on coarse meshes: the estimate of each multiplier bounds its
    distance from the closed form (1 and e^{−4πμ}) and is not vacuous (within 20× of it)."""
    mu = 0.3
    orbit = solve_orbit(hopf_ode, mu, lambda t: np.c_[0.5 * np.cos(t), 0.5 * np.sin(t)], 6.0,
                        CollocationOptions(intervals=intervals, degree=degree, adapt=False))
    exact = [1.0, math.exp(-4 * math.pi * mu)]
    for multiplier, error, truth in zip(orbit.multipliers[:2], orbit.multiplier_errors[:2], exact):
        true_error = abs(multiplier - truth)
        assert true_error <= error <= 20 * true_error + 1e-13, (multiplier, error, true_error)


def test_multiplier_error_estimate_bounds_the_error_on_wright_at_two_resolutions():
    """Wright's equation (α = 2): the estimates on two coarse meshes bound the distance of the
    dominant multipliers from those of a much finer mesh (N = 60, m = 6), and shrink with
    the mesh."""
    guess = lambda t: np.c_[1.5 * np.sin(2 * math.pi * t / 4.4)]
    reference = solve_orbit(wright, 2.0, guess, 4.4, CollocationOptions(intervals=60, degree=6))
    ref = np.array(reference.multipliers)
    largest = []
    for intervals in (8, 16):
        orbit = solve_orbit(wright, 2.0, guess, 4.4, CollocationOptions(intervals=intervals, degree=3, adapt=False))
        for multiplier, error in zip(orbit.multipliers[:3], orbit.multiplier_errors[:3]):
            true_error = float(np.min(np.abs(ref - multiplier)))
            assert true_error <= error, (intervals, multiplier, error, true_error)
        largest.append(max(orbit.multiplier_errors[:3]))
    assert largest[1] < largest[0] / 4
