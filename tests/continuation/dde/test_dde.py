"""The DDE stepper: tableaux, convergence order, tolerance proportionality, discontinuities."""
import math

import numpy as np
import pytest
from numpy.polynomial import Polynomial

from continuation.dde import BS3, DP5, ButcherTableau, discontinuity_points, rooted_trees, solve_dde
from continuation.dde.tableau import DOP853
from continuation.dde.tableau import order_defects, stage_weights, tree_density
from continuation.equation.delay_system import DelaySystem
from continuation.errors import NumericalFailure

LINEAR = DelaySystem("x'=-x(t-1)", ("x",), (1.0,), lambda t, x, xd: -xd[0], np.zeros(1))


def _exact_pieces(n):
    """x' = −x(t−1), x = 1 on t ≤ 0: x(k + u) = q_k(u), q_k(u) = q_{k−1}(1) − ∫_0^u q_{k−1}."""
    q = [Polynomial([1.0, -1.0])]
    for _ in range(1, n):
        q.append(q[-1](1.0) - q[-1].integ())
    return q


PIECES = _exact_pieces(10)


def exact_linear(t):
    t = np.asarray(t, float)
    k = np.minimum(np.floor(t).astype(int), 9)
    return np.array([PIECES[kk](tt - kk) for kk, tt in zip(k, t)])


def test_tree_counts():
    assert [len(rooted_trees(n)) for n in range(1, 7)] == [1, 1, 2, 4, 9, 20]


@pytest.mark.parametrize("tab", [DP5, BS3, DOP853], ids=lambda t: t.name)
def test_tableau_order_conditions(tab):
    np.testing.assert_allclose(tab.a.sum(axis=1), tab.c, atol=1e-15)
    assert abs(tab.b.sum() - 1) < 1e-15 and abs(tab.b @ tab.c - 0.5) < 1e-15
    assert max(abs(d) for _, d in order_defects(tab.a, tab.b, tab.order)) < 1e-14
    assert max(abs(d) for _, d in order_defects(tab.a, tab.b_hat, tab.error_order)) < 1e-14
    # the propagated solution is not of order p + 1 (the order is sharp)
    assert max(abs(d) for _, d in order_defects(tab.a, tab.b, tab.order + 1)) > 1e-6
    # continuous extension: b(θ)·Φ(t) = θ^|t|/γ(t) up to dense_order
    theta = 0.37
    bt = tab.dense @ theta ** np.arange(1, tab.dense.shape[1] + 1)
    for n in range(1, tab.dense_order + 1):
        for tree in rooted_trees(n):
            assert abs(bt @ stage_weights(tab.a, tree) - theta ** n / tree_density(tree)) < 1e-13
    if tab.b_hat_low is not None:
        assert max(abs(d) for _, d in order_defects(tab.a, tab.b_hat_low, tab.low_order)) < 1e-14
        assert max(abs(d) for _, d in order_defects(tab.a, tab.b_hat_low,
                                                    tab.low_order + 1)) > 1e-6


def test_dop853_structure_and_refusals():
    assert DOP853.stages == 16 and DOP853.fsal_stage == 12 and DOP853.control_order == 7
    np.testing.assert_array_equal(DOP853.b[12:], 0.0)     # FSAL and dense-only stages
    d = DOP853
    with pytest.raises(ValueError, match="extra"):          # a dense stage with weight in b
        b = d.b.copy()
        b[13], b[0] = 1e-3, b[0] - 1e-3
        ButcherTableau("x", d.c, d.a, b, d.b_hat, d.dense, 8, 5, 7, extra_stages=3,
                       b_hat_low=d.b_hat_low, low_order=3)
    with pytest.raises(ValueError, match="b_hat_low fails the order"):
        low = d.b_hat_low.copy()
        low[0], low[1] = low[0] + 1e-3, low[1] - 1e-3
        ButcherTableau("x", d.c, d.a, d.b, d.b_hat, d.dense, 8, 5, 7, extra_stages=3,
                       b_hat_low=low, low_order=3)
    with pytest.raises(ValueError, match="FSAL requires"):
        ButcherTableau("x", d.c, d.a, d.b, d.b_hat, d.dense, 8, 5, 7, extra_stages=2,
                       b_hat_low=d.b_hat_low, low_order=3)


def test_broken_tableau_refuses_to_build():
    a = DP5.a.copy()
    a[2, 1] += 1e-3
    a[2, 0] -= 1e-3          # rows still sum to c; an order condition breaks
    with pytest.raises(ValueError, match="fails the order"):
        ButcherTableau("broken", DP5.c, a, DP5.b, DP5.b_hat, DP5.dense, 5, 4, 4)
    with pytest.raises(ValueError, match="rows of A do not sum to c"):
        ButcherTableau("bad-c", DP5.c + 0.01, DP5.a, DP5.b, DP5.b_hat, DP5.dense, 5, 4, 4)


@pytest.mark.parametrize("method,order,steps", [("DP5", 5, (0.5, 0.25, 0.125)),
                                                 ("BS3", 3, (0.5, 0.25, 0.125)),
                                                 ("DOP853", 8, (1.0, 0.5, 0.25))])
def test_fixed_step_convergence_order(method, order, steps):
    errors = []
    for h in steps:
        r = solve_dde(LINEAR, 1.0, (0.0, 10.0), fixed_step=h, method=method)
        errors.append(np.max(np.abs(r.y[:, 0] - exact_linear(np.minimum(r.t, 10 - 1e-12)))))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(rates - order) < 0.35), rates


def test_smooth_exponential_solution_and_dense_output():
    # x' = −2x + e^{−1} x(t−1) has the solution e^{−t} for history e^{−t}: no discontinuity.
    system = DelaySystem("exp", ("x",), (1.0,), lambda t, x, xd: -2 * x + math.exp(-1) * xd[0],
                         np.zeros(1))
    r = solve_dde(system, lambda t: [math.exp(-t)], (0.0, 8.0), rtol=1e-9, atol=1e-12,
                  discontinuity_order=0)
    tt = np.linspace(-1.0, 8.0, 901)
    err = np.abs(r.solution(tt)[0] - np.exp(-tt)) / np.exp(-tt)
    assert err.max() < 1e-7


def test_error_proportional_to_tolerance_and_discontinuities_hit():
    tt = np.linspace(0.0, 10.0, 2001)
    ratios = []
    for tol in (1e-5, 1e-7, 1e-9):
        r = solve_dde(LINEAR, 1.0, (0.0, 10.0), rtol=tol, atol=tol)
        assert r.success
        ratios.append(np.max(np.abs(r.sample(tt)[:, 0] - exact_linear(tt))) / tol)
        breakpoints = set(r.t.tolist())
        assert {1.0, 2.0, 3.0, 4.0, 5.0} <= breakpoints       # hit exactly, bit for bit
        np.testing.assert_array_equal(r.discontinuities[:5], [1.0, 2.0, 3.0, 4.0, 5.0])
    assert all(0.05 < q < 30 for q in ratios), ratios
    assert max(ratios) / min(ratios) < 10, ratios


@pytest.mark.parametrize("method", ["DP5", "DOP853"])
def test_error_proportional_to_tolerance_smooth(method):
    # x' = −2x + e^{−1} x(t−1), history e^{−t}: solution e^{−t} (no polynomial pieces, so the
    # error is not accidentally zero for the 8th-order method).
    system = DelaySystem("exp", ("x",), (1.0,), lambda t, x, xd: -2 * x + math.exp(-1) * xd[0],
                         np.zeros(1))
    tt = np.linspace(0.0, 8.0, 801)
    ratios = []
    for tol in (1e-6, 1e-8, 1e-10):
        r = solve_dde(system, lambda t: [math.exp(-t)], (0.0, 8.0), rtol=tol, atol=1e-3 * tol,
                      method=method)
        np.testing.assert_array_equal(r.discontinuities[:5], [1.0, 2.0, 3.0, 4.0, 5.0])
        ratios.append(np.max(np.abs(r.solution(tt)[0] - np.exp(-tt)) / np.exp(-tt)) / tol)
    assert all(0.05 < q < 30 for q in ratios), ratios
    assert max(ratios) / min(ratios) < 10, ratios


def test_dop853_discontinuities_hit_and_agrees_with_dp5():
    tt = np.linspace(0.0, 10.0, 2001)
    r = solve_dde(LINEAR, 1.0, (0.0, 10.0), rtol=1e-8, atol=1e-8, method="DOP853")
    assert set(np.arange(1.0, 9.0).tolist()) <= set(r.t.tolist())    # order-8 tracking
    np.testing.assert_allclose(r.sample(tt)[:, 0], exact_linear(tt), atol=1e-8)
    r5 = solve_dde(LINEAR, 1.0, (0.0, 10.0), rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(r.sample(tt)[:, 0], r5.sample(tt)[:, 0], atol=1e-8)


def test_fast_history_lookup_matches_general_path():
    r = solve_dde(LINEAR, 1.0, (0.0, 6.0), rtol=1e-6, atol=1e-6, method="DOP853")
    sol = r.solution
    times = np.sort(np.random.default_rng(1).uniform(0.0, 6.0, 200))
    fast = sol.values_after_start(times)
    # second route: each step's own DenseOutput, found by a plain scan
    slow = np.array([sol.pieces(max(0, int(np.sum(r.t[:-1] <= s)) - 1))(s) for s in times])
    np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-13)
    np.testing.assert_allclose(fast, sol.values(times), rtol=0, atol=1e-13)


def test_discontinuity_points_two_delays():
    pts = discontinuity_points(0.0, (1.0, 1.5), 2, 10.0)
    np.testing.assert_allclose(pts, [1.0, 1.5, 2.0, 2.5, 3.0])


def test_history_initial_value_and_auxiliary_state():
    # x' = −w,  w' = (x(t−1) − w)/τm  (memory kernel as an auxiliary ODE);  w(0) given.
    tau_m = 0.5
    system = DelaySystem("aux", ("x", "w"), (1.0,),
                         lambda t, x, xd: np.array([-x[1], (xd[0, 0] - x[1]) / tau_m]),
                         np.zeros(2))
    r = solve_dde(system, [1.0, 0.0], (0.0, 1.0), initial_value=[1.0, 1.0], rtol=1e-10,
                  atol=1e-12)
    # on [0, 1]: x(t − 1) = 1, so w = 1 exactly and x = 1 − t
    np.testing.assert_allclose(r.solution(0.7), [0.3, 1.0], atol=1e-10)
    np.testing.assert_allclose(r.solution(-0.5), [1.0, 0.0])     # the history
    np.testing.assert_allclose(r.solution(np.array([-0.2, 0.5])), [[1.0, 0.5], [0.0, 1.0]],
                               atol=1e-10)


def test_failure_is_data_or_raises():
    r = solve_dde(LINEAR, 1.0, (0.0, 10.0), rtol=1e-10, max_steps=5)
    assert r.status == "failed" and "max_steps" in r.message and not r.success
    with pytest.raises(NumericalFailure, match="max_steps"):
        solve_dde(LINEAR, 1.0, (0.0, 10.0), rtol=1e-10, max_steps=5, on_failure="raise")


def test_bad_input():
    with pytest.raises(ValueError, match=r"rtol must be > 0; got -1"):
        solve_dde(LINEAR, 1.0, (0.0, 1.0), rtol=-1)
    with pytest.raises(ValueError, match=r"t_end > t0"):
        solve_dde(LINEAR, 1.0, (1.0, 0.0))
    with pytest.raises(ValueError, match=r"method must be one of"):
        solve_dde(LINEAR, 1.0, (0.0, 1.0), method="RK4")
    with pytest.raises(ValueError, match=r"fixed_step must be <= min\(max_step, min delay\)"):
        solve_dde(LINEAR, 1.0, (0.0, 3.0), fixed_step=2.0)
    with pytest.raises(ValueError, match=r"history must be a callable or an array of shape"):
        solve_dde(LINEAR, [1.0, 2.0], (0.0, 1.0))


def test_steps_never_exceed_min_delay():
    r = solve_dde(LINEAR, 1.0, (0.0, 30.0), rtol=1e-3, atol=1e-3)
    assert np.max(np.diff(r.t)) <= 1.0


@pytest.mark.parametrize("method", ["DP5", "DOP853"])
@pytest.mark.parametrize("t_end, max_step", [(9.05, math.inf), (9.08, math.inf),
                                             (9.05, 0.5)])
def test_landing_on_t_end_keeps_to_the_step_bounds(method, t_end, max_step):
    """Regression: a step that would stop within a tenth of a step short of t_end was
    stretched onto it even beyond max_step and the minimum delay (x' = −x(t − 1) to
    t = 9.05 at rtol 1e-3 ended with a step of 1.05), so its last stages read the history
    past the last computed point, an extrapolation.  The solution stays the exact one."""
    r = solve_dde(LINEAR, 1.0, (0.0, t_end), rtol=1e-3, atol=1e-3, max_step=max_step,
                  method=method)
    assert r.success and r.t[-1] == t_end
    assert np.max(np.diff(r.t)) <= min(1.0, max_step)
    tt = np.linspace(t_end - 3.0, t_end, 301)
    assert np.max(np.abs(r.sample(tt)[:, 0] - exact_linear(tt))) < 1e-3


# -- the fast paths of the stepper and of Solution (buffers, batched lookups) ----------------
TWO_DELAYS = DelaySystem("x'=-x(t-1)-0.5 x(t-0.3)+sin x2", ("x", "x2"), (1.0, 0.3),
                         lambda t, x, xd: np.array([-xd[0, 0] - 0.5 * xd[1, 1], xd[1, 0]]),
                         np.zeros(2))


def _history(t):
    return np.array([math.cos(t), math.sin(2.0 * t)])


def _reference_values(sol, times):
    """Second route for Solution.values: the history for t < t0, else the DenseOutput of the
    step found by the plain ``searchsorted(t_start, side='right') − 1`` (clipped at 0)."""
    starts = sol.breakpoints[:-1]
    out = []
    for s in times:
        if s < sol.t0:
            out.append(sol.history(s))
        else:
            out.append(sol.pieces(max(0, int(np.searchsorted(starts, s, side="right")) - 1))(s))
    return np.array(out)


@pytest.mark.parametrize("method", ["DP5", "DOP853", "BS3"])
def test_lookup_matches_plain_search_on_random_queries(method):
    r = solve_dde(TWO_DELAYS, _history, (0.0, 4.0), rtol=1e-7, atol=1e-9, method=method)
    sol = r.solution
    rng = np.random.default_rng(7)
    times = np.concatenate([rng.uniform(-1.5, 4.0, 300), r.t[:-1], [-1.0, 0.0, 4.0]])
    ref = _reference_values(sol, times)
    np.testing.assert_allclose(sol.values(times), ref, rtol=0, atol=1e-13)
    inside = times[times >= 0.0]
    np.testing.assert_allclose(sol.values_after_start(inside), _reference_values(sol, inside),
                               rtol=0, atol=1e-13)
    out = np.empty((len(inside), 1, 2))
    assert sol.values_after_start(inside, out=out) is out
    np.testing.assert_allclose(out[:, 0], sol.values_after_start(inside), rtol=0, atol=0)


def test_stage_lookup_two_delays_before_and_after_t0():
    from continuation.dde.stepper import RungeKuttaDDE
    solver = RungeKuttaDDE(TWO_DELAYS, _history, 0.0, 3.0, DOP853, rtol=1e-8, atol=1e-10)
    checked_history = checked_inside = 0
    while solver.status == "running" and solver.t < 2.5:
        t, h = solver.t, min(solver.h, solver.max_step)
        views = solver._delayed_stages(t, h)
        for i, c in enumerate(DOP853.c):
            times = t + c * h - np.array(TWO_DELAYS.delays)
            np.testing.assert_allclose(views[i], solver.solution.values(times), rtol=0,
                                       atol=1e-14)
            checked_history += int(np.any(times < 0.0))
            checked_inside += int(np.all(times >= 0.0))
        solver.step()
    assert checked_history > 0 and checked_inside > 0


def test_append_stages_equals_dense_output_append():
    from continuation.dde import DenseOutput, Solution
    rng = np.random.default_rng(3)
    K = rng.normal(size=(DOP853.stages, 3))
    y0, h = rng.normal(size=3), 0.37
    a = Solution(0.0, lambda t: y0, y0, DOP853.dense.shape[1], capacity=1)
    b = Solution(0.0, lambda t: y0, y0, DOP853.dense.shape[1], capacity=1)
    for j in range(3):   # capacity 1: the buffers grow twice
        a.append_stages(j * h, h, y0 + j, K, np.ascontiguousarray(DOP853.dense.T))
        b.append(DenseOutput(j * h, h, y0 + j, h * K.T @ DOP853.dense))
    tt = np.linspace(-0.1, 3 * h, 50)
    np.testing.assert_allclose(a.values(tt), b.values(tt), rtol=1e-12, atol=1e-12)
    assert a.n_steps == 3 and a.t_last == pytest.approx(3 * h)
    piece = a.pieces(-1)
    np.testing.assert_allclose(piece(2.5 * h), a(2.5 * h), rtol=0, atol=1e-12)
    np.testing.assert_allclose(piece.q, h * K.T @ DOP853.dense, rtol=1e-12, atol=1e-12)
    with pytest.raises(IndexError, match="index must be in"):
        a.pieces(3)


def test_step_returns_the_appended_interpolant():
    from continuation.dde.stepper import RungeKuttaDDE
    solver = RungeKuttaDDE(LINEAR, 1.0, 0.0, 2.0, DP5, rtol=1e-8, atol=1e-8)
    piece = solver.step()
    assert piece.t_old == 0.0 and piece.t == pytest.approx(solver.t)
    np.testing.assert_allclose(piece(0.5 * piece.t), solver.solution(0.5 * piece.t), atol=1e-15)
    r = solve_dde(LINEAR, 1.0, (0.0, 2.0), rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(r.y[:, 0], exact_linear(r.t), atol=1e-8)
    np.testing.assert_allclose(r.y[:-1], r.solution._y_start[: r.solution.n_steps], atol=0)
