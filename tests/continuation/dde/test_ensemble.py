"""Ensembles of one delay system in one vectorised integration (continuation/dde/ensemble.py)."""
import numpy as np
import pytest

from continuation.dde import solve_dde
from continuation.dde.ensemble import ensemble_system, solve_ensemble
from pendulum_fixture import pendulum_system

TAU1, TAU2, BETA = 1.0, 0.01, 0.8
T_END = 200.0
GRID = np.arange(5.0, T_END, 0.25)


def _pendulum_rhs(y):
    """(3.6) vectorised over members: y of shape (M,)."""
    def rhs(t, X, X_delayed):
        theta, omega = X
        forcing = y * omega * omega * np.sin(theta) + BETA * TAU2 * np.sin(X_delayed[0, 0])
        return np.array([omega, -TAU1 * omega - forcing / (1.0 - y * np.cos(theta))])
    return rhs


def _reference(y, theta0=0.01):
    run = solve_dde(pendulum_system(y), [theta0, 0.0], (0.0, T_END), rtol=1e-12, atol=1e-14,
                    method="DOP853", on_failure="raise")
    return run.sample(GRID)[:, 0]


def test_every_member_as_accurate_as_its_own_run():
    ys = np.linspace(0.99, 0.997, 12)
    run = solve_ensemble(_pendulum_rhs(ys), np.array([0.01, 0.0]), (0.0, T_END),
                         state_names=("theta", "theta_dot"), delays=(1.0,), members=len(ys),
                         rtol=1e-8, atol=1e-10, method="DOP853", on_failure="raise")
    theta = run.sample(GRID)[:, 0, :]
    for m in (0, 5, 11):
        single = solve_dde(pendulum_system(ys[m]), [0.01, 0.0], (0.0, T_END), rtol=1e-8,
                           atol=1e-10, method="DOP853", on_failure="raise")
        ref = _reference(ys[m])
        own_error = np.max(np.abs(single.sample(GRID)[:, 0] - ref))
        # global errors of equal local control differ by a small factor (phase error)
        assert np.max(np.abs(theta[:, m] - ref)) <= max(5 * own_error, 1e-10), m


@pytest.mark.parametrize("method", ["DP5", "DOP853"])
def test_error_norm_is_the_largest_member_norm(method):
    """The step control sees each member's own norm (not the RMS over the ensemble, which
    would let one member's error through √M times larger)."""
    from continuation.dde.stepper import RungeKuttaDDE
    from continuation.dde.tableau import TABLEAUX
    members, per = 4, 2
    system = ensemble_system("p", ("theta", "theta_dot"), (1.0,), _pendulum_rhs(np.full(4, 0.99)),
                             members)
    solver = RungeKuttaDDE(system, np.zeros(per * members), 0.0, 1.0, TABLEAUX[method],
                           members=members)
    rng = np.random.default_rng(3)
    est = rng.normal(size=(len(solver._E), per * members))
    h = 0.1
    by_member = []
    for m in range(members):
        e = est[:, m::members]      # component-major layout: member m at i·M + m
        err2 = float(e[0] @ e[0])
        if len(est) == 1:
            by_member.append(h * np.sqrt(err2 / per))
        else:
            by_member.append(h * err2 / np.sqrt((err2 + 0.01 * float(e[1] @ e[1])) * per))
    assert solver._ensemble_norm(est, h) == pytest.approx(max(by_member), rel=1e-14)


def test_members_may_differ_in_their_histories():
    theta0 = np.array([0.001, 0.01, 0.05])
    history = np.vstack([theta0, np.zeros(3)])
    ys = np.full(3, 0.995)
    run = solve_ensemble(_pendulum_rhs(ys), history, (0.0, T_END),
                         state_names=("theta", "theta_dot"), delays=(1.0,), members=3,
                         rtol=1e-9, atol=1e-11, method="DOP853", on_failure="raise")
    theta = run.sample(GRID)[:, 0, :]
    for m, start in enumerate(theta0):
        assert np.max(np.abs(theta[:, m] - _reference(0.995, start))) < 1e-6


def test_bad_input_names_the_parameter():
    rhs = _pendulum_rhs(np.ones(2) * 0.99)
    with pytest.raises(ValueError, match="members must be an integer >= 1; got 0"):
        ensemble_system("p", ("theta", "theta_dot"), (1.0,), rhs, 0)
    with pytest.raises(ValueError, match=r"history must have shape \(2,\) or \(2, 2\); got \(3,\)"):
        solve_ensemble(rhs, np.zeros(3), (0.0, 1.0), state_names=("theta", "theta_dot"),
                       delays=(1.0,), members=2)
    with pytest.raises(ValueError, match="members must be an integer >= 1 dividing the dimension 2; got 3"):
        solve_dde(pendulum_system(0.99), [0.01, 0.0], (0.0, 1.0), members=3)
