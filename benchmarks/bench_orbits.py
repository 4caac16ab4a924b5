"""Periodic orbits: a pendulum branch with multipliers, and the cost of one orbit against mesh size.

Goal (the reference run of DDE-BIFTOOL 3.2a under Octave took 11.7 s for 5 pendulum orbits,
y = 0.9932-0.996, degree 4): 20 pendulum orbits with Floquet multipliers in ≤ 1 s.  The
pendulum is (3.6) written by hand as a DelaySystem (as DDE-BIFTOOL's ``sys_rhs`` is); the same
branch from the symbolic model (``models.pendulum``, the right-hand side regenerated at every
parameter value) is timed alongside.  Baseline: the time stepper run to the limit cycle at 5 y
(what motility had before: period and amplitude, no multipliers).

Run with ``OPENBLAS_NUM_THREADS=1`` on a shared machine: threaded BLAS on 2 busy cores made a
178 × 178 eigenvalue problem 70× slower (2 s instead of 27 ms) in the measurements here.
"""
from __future__ import annotations

import math

import numpy as np

try:
    from harness import Case
except ImportError:  # pragma: no cover - imported as benchmarks.bench_orbits
    from benchmarks.harness import Case

from continuation.branches.periodic import CollocationOptions, solve_orbit
from continuation.branches.periodic.branch import BranchOptions, orbits_from_hopf
from continuation.dde import solve_dde
from continuation.equation.delay_system import DelaySystem

TAU1, TAU2, BETA = 1.0, 0.01, 0.8


def pendulum(y: float) -> DelaySystem:
    """(3.6), dimensionless: θ'' = −τ1 θ' − [y θ'² sin θ + β τ2 sin θ(t − 1)]/(1 − y cos θ)."""
    sin, cos = math.sin, math.cos

    def rhs(t, x, x_delayed):
        forcing = y * x[1] * x[1] * sin(x[0]) + BETA * TAU2 * sin(x_delayed[0, 0])
        return np.array([x[1], -TAU1 * x[1] - forcing / (1.0 - y * cos(x[0]))])
    a0 = np.array([[0.0, 1.0], [0.0, -TAU1]])
    a1 = np.array([[0.0, 0.0], [-BETA * TAU2 / (1.0 - y), 0.0]])
    return DelaySystem(name="pendulum", state_names=("theta", "theta_dot"), delays=(1.0,), rhs=rhs,
                       equilibrium=np.zeros(2), jacobians=(a0, a1))


def hopf_point() -> tuple[float, float]:
    """(3.10): y* and ξ*, ξ = τ1 cot ξ."""
    from scipy.optimize import brentq
    xi = brentq(lambda x: x * math.sin(x) - TAU1 * math.cos(x), 1e-12, math.pi / 2)
    return 1 - BETA * TAU2 / TAU1 * math.sin(xi) / xi, xi


Y_STAR, XI_STAR = hopf_point()
#: fixed steps of 0.009 (weighted norm) give about 20 orbits from y* to the range end 0.996
BRANCH = BranchOptions(collocation=CollocationOptions(intervals=20, degree=4), max_points=40,
                       step=0.009, max_step=0.009)
#: the same without the error estimates of the multipliers (a second solve on a refined mesh)
BRANCH_NO_ERRORS = BranchOptions(collocation=CollocationOptions(intervals=20, degree=4), max_points=40,
                                 step=0.009, max_step=0.009, multiplier_errors=False)


def hand_written_branch(options=BRANCH):
    return orbits_from_hopf(pendulum, "y", Y_STAR, XI_STAR, options, bounds=(0.99, 0.996))


def model_branch():
    from continuation.branches.periodic.branch import hopf_normal_form
    from continuation.branches.periodic.collocation import SystemFamily
    from models.pendulum.model import Pendulum
    model = Pendulum(tau1=TAU1, tau2=TAU2, beta=BETA)
    equations, unit = model.equations, model.tau_r

    def fast(value):
        return equations.delay_system(model.with_values(y=value).values, name="pendulum", time_unit=unit,
                                      derivatives=False)
    nf = hopf_normal_form(SystemFamily(model.system_at("y"), "y"), Y_STAR, XI_STAR)
    return orbits_from_hopf(fast, "y", Y_STAR, XI_STAR, BRANCH, bounds=(0.99, 0.996), normal_form=nf)


def branch_summary(branch) -> str:
    worst = max(o.trivial_error for o in branch.orbits)
    return (f"{len(branch.orbits)} orbits, y {branch.values[0]:.5f}-{branch.values[-1]:.5f}, "
            f"T {branch.periods[0]:.5f}-{branch.periods[-1]:.5f}, max |mu_triv - 1| {worst:.1e}, "
            f"all stable: {all(s is True for s in branch.stable)}")


def stepper_cycles(count: int = 5):
    """Baseline: DOP853 (rtol 1e-10) to t = 600 at ``count`` y, period from the last upward
    crossings of θ = 0."""
    periods = []
    for y in np.linspace(0.9935, 0.996, count):
        result = solve_dde(pendulum(float(y)), np.array([0.1, 0.0]), (0.0, 600.0), rtol=1e-10,
                           atol=1e-12, method="DOP853")
        t = np.linspace(500.0, 600.0, 20001)
        theta = result.sample(t)[:, 0]
        up = t[1:][(theta[:-1] < 0) & (theta[1:] >= 0)]
        periods.append(float(up[-1] - up[-2]))
    return periods


def one_orbit(intervals: int):
    guess = lambda t: np.c_[0.2 * np.sin(XI_STAR * t), 0.2 * XI_STAR * np.cos(XI_STAR * t)]
    return solve_orbit(pendulum, 0.995, guess, 2 * math.pi / XI_STAR,
                       CollocationOptions(intervals=intervals, degree=4, adapt=False))


def orbit_summary(orbit) -> str:
    return (f"T {orbit.period:.10f}, |mu_triv - 1| {orbit.trivial_error:.1e}, "
            f"monodromy order {orbit.evidence['monodromy_size']}")


CASES = [
    Case("pendulum branch, 20 orbits + multipliers", "hand-written (3.6), N=20, m=4", hand_written_branch,
         summary=branch_summary, repeats=3),
    Case("pendulum branch, 20 orbits + multipliers", "hand-written (3.6), N=20, m=4, no multiplier errors",
         lambda: hand_written_branch(BRANCH_NO_ERRORS), summary=branch_summary, target=1.0, repeats=3),
    Case("pendulum branch, 20 orbits + multipliers", "symbolic model, rhs rebuilt per value", model_branch,
         summary=branch_summary, repeats=3),
    Case("pendulum branch, 20 orbits + multipliers", "baseline: stepper limit cycles at 5 y", stepper_cycles,
         baseline=True, summary=lambda p: f"{len(p)} periods {min(p):.5f}-{max(p):.5f}", repeats=3),
]
for _n in (10, 20, 40, 80, 160):
    CASES.append(Case("one pendulum orbit (y = 0.995) against mesh size", f"N = {_n}, m = 4, with multipliers",
                      (lambda n=_n: one_orbit(n)), baseline=(_n == 20), summary=orbit_summary, repeats=3))
