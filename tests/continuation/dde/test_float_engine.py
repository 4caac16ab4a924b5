"""The float engine (generated scalar stage code) and FloatKernel right-hand sides.

The array engine is the reference for the float engine (the same pair and control, so the
same steps up to rounding); both are checked against closed forms and a method-of-steps
solution that does not use the stepper.
"""
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.polynomial import Polynomial
from scipy.integrate import solve_ivp

from continuation.dde import DOP853, DP5, ButcherTableau, RungeKuttaDDE, solve_dde
from continuation.dde._float_stages import float_stages
from continuation.dde.kernel import FloatKernel
from continuation.dde.stepper import FLOAT_ENGINE_MAX_DIMENSION, KERNEL_ENGINE_MAX_DIMENSION
from continuation.equation.delay_system import DelaySystem

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from pendulum_fixture import pendulum_kernel_system, pendulum_system  # noqa: E402


def _linear(rhs):
    return DelaySystem("x'=-x(t-1)", ("x",), (1.0,), rhs, np.zeros(1))


LINEAR_ARRAY = _linear(lambda t, x, xd: -xd[0])
LINEAR_KERNEL = _linear(FloatKernel(lambda t, x, xd: (-xd[0][0],), 1))


def _exact_linear(t):
    """x' = −x(t−1), x = 1 on t ≤ 0, by exact integration of the pieces (method of steps)."""
    pieces = [Polynomial([1.0, -1.0])]
    for _ in range(1, 6):
        pieces.append(pieces[-1](1.0) - pieces[-1].integ())
    k = np.minimum(np.floor(t).astype(int), 5)
    return np.array([pieces[kk](tt - kk) for kk, tt in zip(k, t)])


@pytest.mark.parametrize("method", ["DP5", "DOP853"])
@pytest.mark.parametrize("system", [LINEAR_ARRAY, LINEAR_KERNEL], ids=["ndarray", "kernel"])
def test_float_engine_meets_the_closed_form(method, system):
    tt = np.linspace(0.0, 6.0, 1201)
    r = solve_dde(system, 1.0, (0.0, 6.0), rtol=1e-10, atol=1e-12, method=method)
    assert r.success
    err = np.max(np.abs(r.sample(tt)[:, 0] - _exact_linear(tt)))
    assert err < 100 * 1e-10, err


@pytest.mark.parametrize("method", ["DP5", "DOP853"])
def test_float_and_array_engines_take_the_same_steps(method):
    """Same pair, same control: the same accepted and rejected steps.  The float engine sums
    a few products in another order, and with a FloatKernel evaluates the delayed values by
    Horner's rule instead of numpy's powers; the error norm (a difference of close stage
    sums) magnifies that rounding (1e-7 relative in the first step sizes, drifting to ~1e-5
    over 800 steps, and to ~1e-2 at a few steps where the landing rule on a discontinuity
    point or an estimate near 1 tips one way), so step sizes agree closely and the states to
    a hundredth of the tolerance (the local errors of steps that differ by 1e-2)."""
    runs = {engine: solve_dde(pendulum_system(0.995), [0.01, 0.0], (0.0, 60.0), rtol=1e-8,
                              atol=1e-10, method=method, engine=engine)
            for engine in ("arrays", "floats")}
    kernel = solve_dde(pendulum_kernel_system(0.995), [0.01, 0.0], (0.0, 60.0), rtol=1e-8,
                       atol=1e-10, method=method)
    a = runs["arrays"]
    for r in (runs["floats"], kernel):
        assert (r.n_accepted, r.n_rejected) == (a.n_accepted, a.n_rejected)
        assert r.nfev == a.nfev
        np.testing.assert_allclose(np.diff(r.t), np.diff(a.t), rtol=3e-2)
        assert np.median(np.abs(np.diff(r.t) / np.diff(a.t) - 1)) < 1e-4
        tt = np.linspace(0.0, 60.0, 3001)
        assert np.max(np.abs(r.sample(tt) - a.sample(tt))) < 1e-2 * 1e-8


def _pendulum_by_steps(y, tau1, tau2, beta, intervals=3):
    """The pendulum (3.6) by the method of steps: scipy's solve_ivp on each delay interval
    [k, k + 1] with the previous interval's dense output as the delayed term (constant history
    θ = 0.01 before 0); the dense outputs, one per interval."""
    previous = lambda t: 0.01  # noqa: E731
    pieces, state = [], [0.01, 0.0]
    for k in range(intervals):
        def rhs(t, x, previous=previous):
            theta, omega = x
            forcing = y * omega ** 2 * math.sin(theta) + beta * tau2 * math.sin(previous(t - 1))
            return [omega, -tau1 * omega - forcing / (1 - y * math.cos(theta))]
        sol = solve_ivp(rhs, (k, k + 1), state, method="DOP853", rtol=1e-12, atol=1e-14,
                        dense_output=True)
        pieces.append(sol.sol)
        state = sol.y[:, -1]
        previous = (lambda s: lambda t: s(t)[0])(sol.sol)
    return pieces


def test_kernel_pendulum_against_method_of_steps():
    """The FloatKernel pendulum (3.6) against the method of steps on [0, 3]
    (:func:`_pendulum_by_steps`)."""
    y, tau1, tau2, beta = 0.995, 1.0, 0.01, 0.8
    pieces = _pendulum_by_steps(y, tau1, tau2, beta)
    r = solve_dde(pendulum_kernel_system(y), [0.01, 0.0], (0.0, 3.0), rtol=1e-10,
                  atol=1e-12, method="DOP853")
    assert r.success
    tt = np.linspace(0.0, 3.0 - 1e-9, 601)
    exact = np.array([pieces[min(int(t), 2)](t)[0] for t in tt])
    assert np.max(np.abs(r.sample(tt)[:, 0] - exact)) < 1e-9


def test_engine_choice():
    system = pendulum_system(0.995)
    assert RungeKuttaDDE(system, [0.01, 0.0], 0.0, 10.0, DOP853).engine == "floats"
    assert RungeKuttaDDE(system, [0.01, 0.0], 0.0, 10.0, DOP853,
                         engine="arrays").engine == "arrays"
    n = FLOAT_ENGINE_MAX_DIMENSION + 1
    names = tuple(f"x{i}" for i in range(n))
    big = DelaySystem("big", names, (1.0,), lambda t, x, xd: -xd[0], np.zeros(n))
    assert RungeKuttaDDE(big, np.ones(n), 0.0, 2.0, DP5).engine == "arrays"
    big_kernel = DelaySystem("big", names, (1.0,),
                             FloatKernel(lambda t, x, xd: [-v for v in xd[0]], n), np.zeros(n))
    assert RungeKuttaDDE(big_kernel, np.ones(n), 0.0, 2.0, DP5).engine == "floats"
    m = KERNEL_ENGINE_MAX_DIMENSION + 1
    huge = DelaySystem("huge", tuple(f"x{i}" for i in range(m)), (1.0,),
                       FloatKernel(lambda t, x, xd: [-v for v in xd[0]], m), np.zeros(m))
    assert RungeKuttaDDE(huge, np.ones(m), 0.0, 2.0, DP5).engine == "arrays"
    # a right-hand side returning a list is served by the array engine (it casts)
    listed = _linear(lambda t, x, xd: [-float(xd[0, 0])])
    assert RungeKuttaDDE(listed, 1.0, 0.0, 2.0, DP5).engine == "arrays"


def test_first_step_is_a_python_float():
    """Regression: the first step size came out of numpy as an np.float64, which made every
    later step's scalar arithmetic (t + c h, the stage sums) numpy-scalar arithmetic."""
    solver = RungeKuttaDDE(pendulum_system(0.995), [0.01, 0.0], 0.0, 10.0, DOP853)
    assert type(solver.h) is float
    solver.step()
    assert all(type(v) is float for v in solver._y_list)


def test_refusals():
    with pytest.raises(ValueError, match=r"engine must be one of 'auto', 'floats', 'arrays'; "
                                         r"got 'fast'"):
        solve_dde(LINEAR_ARRAY, 1.0, (0.0, 1.0), engine="fast")
    listed = _linear(lambda t, x, xd: [-float(xd[0, 0])])
    with pytest.raises(ValueError, match=r"engine='floats' needs members=1"):
        solve_dde(listed, 1.0, (0.0, 1.0), engine="floats")
    with pytest.raises(ValueError, match=r"dimension must be an integer >= 1; got 0"):
        FloatKernel(lambda t, x, xd: (), 0)
    with pytest.raises(ValueError, match=r"kernel must be callable"):
        FloatKernel(3.0, 1)
    wrong = _linear(FloatKernel(lambda t, x, xd: (1.0, 2.0), 1))
    with pytest.raises(ValueError, match=r"kernel must return 1 values; got shape \(2,\)"):
        solve_dde(wrong, 1.0, (0.0, 1.0))
    no_fsal = ButcherTableau("Heun-Euler", [0.0, 1.0], [[0, 0], [1.0, 0]], [0.5, 0.5],
                             [1.0, 0.0], [[1.0, -0.5], [0.0, 0.5]], order=2, error_order=1,
                             dense_order=2, fsal=False)
    with pytest.raises(ValueError, match=r"needs an FSAL pair"):
        float_stages(no_fsal, 1, True)
    assert RungeKuttaDDE(LINEAR_ARRAY, 1.0, 0.0, 2.0, no_fsal, rtol=1e-3).engine == "arrays"


def test_non_finite_kernel_output_fails_as_data():
    """A kernel that blows up (x' = x², x = 1/(1 − t)) shrinks the step until it gives up
    with a message, as the array engine does; the states returned are finite and stop at the
    blow-up (to the tolerance)."""
    runs = [solve_dde(_linear(rhs), 1.0, (0.0, 2.0), rtol=1e-8, atol=1e-10, engine=engine)
            for rhs, engine in ((FloatKernel(lambda t, x, xd: (x[0] * x[0],), 1), "floats"),
                                (lambda t, x, xd: x * x, "arrays"))]
    for r in runs:
        assert r.status == "failed" and "fell below the resolution" in r.message
        assert abs(r.t[-1] - 1.0) < 1e-6 and np.all(np.isfinite(r.y)) and r.y[-1, 0] > 1e6


def test_kernel_division_by_zero_fails_as_data():
    """x' = 1/(1 − t) (x = −log(1 − t)): the step that lands on the discontinuity point t = 1
    divides by zero.  Float arithmetic raises ZeroDivisionError where numpy's gives inf; the
    float engine reads it as a non-finite stage (shrink, then give up with a message), as the
    array engine reads numpy's inf, instead of letting the exception out."""
    runs = [solve_dde(_linear(rhs), 0.0, (0.0, 2.0), rtol=1e-8, atol=1e-10, engine=engine)
            for rhs, engine in ((FloatKernel(lambda t, x, xd: (1.0 / (1.0 - t),), 1), "floats"),
                                (lambda t, x, xd: np.array([np.divide(1.0, 1.0 - t)]),
                                 "arrays"))]
    for r in runs:
        assert r.status == "failed" and "fell below the resolution" in r.message
        assert 1.0 - 1e-6 < r.t[-1] < 1.0 and np.all(np.isfinite(r.y))
        tt = np.linspace(0.0, 0.999, 500)
        assert np.max(np.abs(r.sample(tt)[:, 0] + np.log1p(-tt))) < 1e-6


@pytest.mark.parametrize("engine", ["floats", "arrays"])
def test_no_step_growth_right_after_a_rejection(engine):
    """After a rejected attempt the accepted step's successor is not larger than it (Hairer's
    rule, also scipy's): the error estimate that just failed says the step is near its limit,
    and growing again is what makes the next attempt fail (the pendulum (3.6) at y = 0.995,
    where the estimate changes by 100x within a few steps near θ = 0)."""
    solver = RungeKuttaDDE(pendulum_system(0.995), [0.01, 0.0], 0.0, 100.0, DOP853,
                           rtol=1e-8, atol=1e-10, engine=engine)
    checked = 0
    while solver.status == "running":
        t_before, rejected_before = solver.t, solver.n_rejected
        solver.step()
        if solver.n_rejected > rejected_before:
            checked += 1
            assert solver.h <= (solver.t - t_before) * (1 + 1e-12)
    assert checked > 20   # the rule was exercised


@pytest.mark.parametrize("form", ["kernel", "ndarray"])
@pytest.mark.parametrize("method", ["DP5", "DOP853"])
def test_generated_lookup_gives_the_solution_values(method, form):
    """The float engine's own lookup of the delayed values (Horner on the steps kept as
    floats, a pointer per delay) against Solution.values (numpy's search and powers) at the
    arguments the right-hand side was called with (a FloatKernel, or an ndarray function,
    called with the solver's refilled arrays): two delays, one below the step sizes, so that
    both pointers walk and stage times fall on either side of step boundaries.  On a step
    boundary the two polynomials meeting there differ by the rounding of DOP853's large
    dense-output coefficients (~5e-14), and which side an argument falls on depends on the
    last bit of t + c h − τ, hence 1e-12."""
    calls = []

    def kernel(t, x, xd):
        calls.append((t, xd[0][0], xd[0][1], xd[1][0], xd[1][1]))
        return -xd[0][0] - 0.5 * xd[1][1], xd[1][0]

    def ndarray_rhs(t, x, xd):
        calls.append((t, *xd.ravel()))
        return np.array([-xd[0, 0] - 0.5 * xd[1, 1], xd[1, 0]])

    rhs = FloatKernel(kernel, 2) if form == "kernel" else ndarray_rhs
    system = DelaySystem("two delays", ("x", "x2"), (1.0, 0.3), rhs, np.zeros(2))
    r = solve_dde(system, lambda t: [math.cos(t), math.sin(2.0 * t)], (0.0, 20.0), rtol=1e-7,
                  atol=1e-9, method=method)
    assert r.success
    calls = np.array(calls)
    inside = calls[:, 0] - 1.0 >= 0.0   # the lookup's range: every argument past t0
    assert inside.sum() > 500
    t = calls[inside, 0]
    for j, delay in enumerate((1.0, 0.3)):
        expected = r.solution.values(t - delay)
        np.testing.assert_allclose(calls[inside, 1 + 2 * j: 3 + 2 * j], expected, rtol=0,
                                   atol=1e-12)


def test_pushed_steps_read_as_appended_steps():
    """Steps pushed as floats (coefficients computed when the history is read) give the
    same values, pieces and polynomials as steps appended one by one (to the rounding of
    DOP853's dense-output coefficients, hundreds in size, on values of a few units)."""
    from continuation.dde import DenseOutput, Solution
    rng = np.random.default_rng(5)
    dense_t = np.ascontiguousarray(DOP853.dense.T)
    a = Solution(0.0, lambda t: np.zeros(2), np.zeros(2), 7, capacity=1,
                 dense_transposed=dense_t)
    b = Solution(0.0, lambda t: np.zeros(2), np.zeros(2), 7, capacity=1)
    t = 0.0
    for j in range(9):
        h = float(rng.uniform(0.1, 0.5))
        y0, K = rng.normal(size=2), rng.normal(size=(DOP853.stages, 2))
        a.push_stages(t, h, t + h, y0.tolist(), tuple(K.ravel().tolist()))
        b.append(DenseOutput(t, h, y0, h * K.T @ DOP853.dense))
        t += h
        assert a.n_steps == j + 1 and a.t_last == pytest.approx(t)
        if j % 4 == 1:   # read in between: a partial flush
            np.testing.assert_allclose(a(t - 0.5 * h), b(t - 0.5 * h), rtol=0, atol=1e-12)
    tt = np.linspace(-0.2, t, 301)
    np.testing.assert_allclose(a.values(tt), b.values(tt), rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.breakpoints, b.breakpoints, rtol=0, atol=1e-15)
    np.testing.assert_allclose(a.pieces(3).q, b.pieces(3).q, rtol=0, atol=1e-12)
    for got, want in zip(a.component_polynomials(1, 0.5, 2.0), b.component_polynomials(1, 0.5, 2.0)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    # the rows of floats: [start, end, 1/h, h, y, then r_c1..r_cd per component] with
    # x_c = y_c + hθ Σ_p r_cp θ^(p−1), then a copy of the last with end +inf
    steps = a.float_steps
    assert len(steps) == 10 and steps[-1][1] == math.inf and steps[-1][2:] == steps[-2][2:]
    assert steps[-2][1] == a.t_last and steps[3][1] == steps[4][0]
    theta, row = 0.3, steps[4]
    r = np.array(row[6:]).reshape(2, 7)
    x = np.array(row[4:6]) + row[3] * theta * (r @ theta ** np.arange(7))
    np.testing.assert_allclose(x, a(row[0] + theta / row[2]), rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="steps are pushed"):
        a.append(b.pieces(0))


@pytest.mark.parametrize("method", ["DP5", "DOP853"])
def test_kernel_without_delays_meets_the_closed_form(method):
    """An ODE (no delays) as a FloatKernel: x' = −x + cos t, x(0) = 1, so
    x = (cos t + sin t)/2 + e^{−t}/2."""
    system = DelaySystem("ode", ("x",), (), FloatKernel(lambda t, x, xd: (-x[0] + math.cos(t),), 1),
                         np.zeros(1))
    r = solve_dde(system, 1.0, (0.0, 10.0), rtol=1e-10, atol=1e-12, method=method)
    assert r.success
    tt = np.linspace(0.0, 10.0, 501)
    exact = 0.5 * (np.cos(tt) + np.sin(tt)) + 0.5 * np.exp(-tt)
    assert np.max(np.abs(r.sample(tt)[:, 0] - exact)) < 100 * 1e-10


# -- kernels whose statements the stage code contains (InlineSource) -------------------------
def _inline_linear(body, arguments=("x", "xd"), parameters=("a",), namespace=None, time=None,
                   kernel=lambda t, x, xd: (-xd[0][0],)):
    from continuation.dde.kernel import InlineSource
    source = InlineSource(arguments, parameters, body, namespace or {}, time)
    return _linear(FloatKernel(kernel, 1, inline=(source, (1.0,) * len(parameters))))


@pytest.mark.parametrize("method", ["DP5", "DOP853"])
def test_inlined_kernel_meets_the_closed_form(method):
    """x' = −a x(t−1), a = 1, written as statements (a temporary, a parameter): the stage
    code contains them instead of calling the kernel, and the solution is the exact one."""
    system = _inline_linear("w = a*xd\nreturn [-w]")
    assert RungeKuttaDDE(system, 1.0, 0.0, 6.0, TABLE[method]).inlined
    tt = np.linspace(0.0, 6.0, 1201)
    r = solve_dde(system, 1.0, (0.0, 6.0), rtol=1e-10, atol=1e-12, method=method)
    assert r.success
    assert np.max(np.abs(r.sample(tt)[:, 0] - _exact_linear(tt))) < 100 * 1e-10


TABLE = {"DP5": DP5, "DOP853": DOP853}


def test_inlined_kernel_reads_time_and_globals():
    """x' = −x + cos t with t and ``cos`` read by the statements (the time name renamed per
    stage, the global from the namespace): x = (cos t + sin t)/2 + e^{−t}/2 for x(0) = 1;
    no delays."""
    from continuation.dde.kernel import InlineSource
    source = InlineSource(("x",), (), "return (-x + cos(s),)", {"cos": math.cos}, time="s")
    kernel = FloatKernel(lambda t, x, xd: (-x[0] + math.cos(t),), 1, inline=(source, ()))
    system = DelaySystem("ode", ("x",), (), kernel, np.zeros(1))
    assert RungeKuttaDDE(system, 1.0, 0.0, 10.0, DOP853).inlined
    r = solve_dde(system, 1.0, (0.0, 10.0), rtol=1e-10, atol=1e-12, method="DOP853")
    tt = np.linspace(0.0, 10.0, 501)
    exact = 0.5 * (np.cos(tt) + np.sin(tt)) + 0.5 * np.exp(-tt)
    assert np.max(np.abs(r.sample(tt)[:, 0] - exact)) < 100 * 1e-10


def test_statements_that_cannot_be_inlined_are_called():
    """Statements with a construct the inliner does not take (a comprehension), or reading a
    global that the stage code uses as a local (``h``), are not inlined: the kernel is
    called, and the result is still the exact one."""
    tt = np.linspace(0.0, 6.0, 601)
    for body, namespace in (("return [-sum([a*v for v in [xd]])]", {}),
                            ("return [-h*xd]", {"h": 1.0})):
        system = _inline_linear(body, namespace=namespace)
        assert not RungeKuttaDDE(system, 1.0, 0.0, 6.0, DOP853).inlined
        r = solve_dde(system, 1.0, (0.0, 6.0), rtol=1e-10, atol=1e-12, method="DOP853")
        assert np.max(np.abs(r.sample(tt)[:, 0] - _exact_linear(tt))) < 100 * 1e-10
    with pytest.raises(ValueError, match=r"inline needs 1 parameter values \(a\); got 0"):
        from continuation.dde.kernel import InlineSource
        FloatKernel(lambda t, x, xd: (0.0,), 1,
                    inline=(InlineSource(("x", "xd"), ("a",), "return [a]", {}), ()))


def test_inlined_pendulum_against_method_of_steps():
    """The pendulum (3.6) as statements (in the form of the models' generated code: the
    state, the delayed state, the parameters, ``**2``) against the method-of-steps solution
    (:func:`_pendulum_by_steps`), and against the same kernel called per stage."""
    from continuation.dde.kernel import InlineSource
    y, tau1, tau2, beta = 0.995, 1.0, 0.01, 0.8
    body = ("return [z_0_1, -tau1*z_0_1 - (beta*tau2*sin(z_1_0) + y*z_0_1**2*sin(z_0_0))"
            "/(-y*cos(z_0_0) + 1)]")
    source = InlineSource(("z_0_0", "z_0_1", "z_1_0", "z_1_1"), ("y", "tau1", "tau2", "beta"),
                          body, {"sin": math.sin, "cos": math.cos})
    called = pendulum_kernel_system(y, tau1, tau2, beta)
    system = DelaySystem(called.name, called.state_names, called.delays,
                         FloatKernel(called.rhs.kernel, 2, inline=(source, (y, tau1, tau2, beta))),
                         called.equilibrium)
    assert RungeKuttaDDE(system, [0.01, 0.0], 0.0, 3.0, DOP853).inlined
    pieces = _pendulum_by_steps(y, tau1, tau2, beta)
    r = solve_dde(system, [0.01, 0.0], (0.0, 3.0), rtol=1e-10, atol=1e-12, method="DOP853")
    tt = np.linspace(0.0, 3.0 - 1e-9, 601)
    exact = np.array([pieces[min(int(t), 2)](t)[0] for t in tt])
    assert np.max(np.abs(r.sample(tt)[:, 0] - exact)) < 1e-9
    long = [solve_dde(s, [0.01, 0.0], (0.0, 60.0), rtol=1e-8, atol=1e-10, method="DOP853")
            for s in (system, called)]
    assert long[0].n_accepted == long[1].n_accepted
    tt = np.linspace(0.0, 60.0, 1201)
    assert np.max(np.abs(long[0].sample(tt) - long[1].sample(tt))) < 1e-2 * 1e-8


def test_rows_older_than_the_delays_are_released(monkeypatch):
    """A long float-engine run keeps as rows of floats only the steps its lookup can still
    read (those ending less than the largest delay and a step before t_last, released in
    batches, here of 64), and the solution it returns is complete: x' = −x(t − 1) + sin t
    with a FloatKernel against the same run on the array engine."""
    from continuation.dde import solution
    monkeypatch.setattr(solution, "RELEASE_BATCH", 64)
    system = _linear(FloatKernel(lambda t, x, xd: (-xd[0][0] + math.sin(t),), 1))
    arrays = DelaySystem("x'=-x(t-1)+sin t", ("x",), (1.0,),
                         lambda t, x, xd: np.array([-xd[0, 0] + math.sin(t)]), np.zeros(1))
    r = solve_dde(system, 1.0, (0.0, 400.0), rtol=1e-10, atol=1e-12, method="DOP853")
    assert r.n_accepted > 2 * solution.RELEASE_BATCH
    rows = r.solution.float_steps
    kept = [row for row in rows if row is not None]
    released = len(rows) - len(kept)
    assert released > 0 and all(row is None for row in rows[:released])
    in_window = int(np.sum(r.t[1:] >= r.t[-1] - 2.0))   # τ_max + max_step = 2
    assert len(kept) <= 64 + in_window + 2
    a = solve_dde(arrays, 1.0, (0.0, 400.0), rtol=1e-10, atol=1e-12, method="DOP853",
                  engine="arrays")
    tt = np.linspace(0.0, 400.0, 4001)
    assert np.max(np.abs(r.sample(tt) - a.sample(tt))) < 1e-2 * 1e-10 * 100


def test_inlined_statements_step_as_their_function_does_to_the_bit():
    """The pendulum (3.6) in the form of the models' lambdified code, stepped with its
    statements inlined (parameters as locals, ``beta*tau2`` and ``-y`` computed once per
    call, ``z**2`` as ``z*z``) and by calling the same function per stage: the same steps and
    states, bit for bit (the rewriting keeps every rounding)."""
    from continuation.dde.kernel import InlineSource
    y, tau1, tau2, beta = 0.995, 1.0, 0.01, 0.8
    body = ("return [z_0_1, -tau1*z_0_1 - (beta*tau2*sin(z_1_0) + y*z_0_1**2*sin(z_0_0))"
            "/(-y*cos(z_0_0) + 1)]")
    names = ("z_0_0", "z_0_1", "z_1_0", "z_1_1")
    namespace = {"sin": math.sin, "cos": math.cos}
    exec(f"def f({', '.join(names)}, y, tau1, tau2, beta):\n    {body}", namespace)
    f = namespace["f"]

    def kernel(t, x, xd):
        return f(*x, *xd[0], y, tau1, tau2, beta)

    source = InlineSource(names, ("y", "tau1", "tau2", "beta"), body,
                          {"sin": math.sin, "cos": math.cos})
    runs = []
    for rhs in (FloatKernel(kernel, 2, inline=(source, (y, tau1, tau2, beta))),
                FloatKernel(kernel, 2)):
        system = DelaySystem("pendulum", ("theta", "theta_dot"), (1.0,), rhs, np.zeros(2))
        runs.append(solve_dde(system, [0.01, 0.0], (0.0, 60.0), rtol=1e-8, atol=1e-10,
                              method="DOP853"))
    assert RungeKuttaDDE(system, [0.01, 0.0], 0.0, 1.0, DOP853).inlined is False
    np.testing.assert_array_equal(runs[0].t, runs[1].t)
    np.testing.assert_array_equal(runs[0].y, runs[1].y)


def test_statements_assigning_an_argument_are_called():
    """A statement that assigns a parameter's (or the state's) name would, renamed per
    stage, read its own stage's value where the parameter is meant: not inlined."""
    tt = np.linspace(0.0, 6.0, 601)
    for body in ("a = 2*a\nreturn [-0.5*a*xd]", "x = xd\nreturn [-a*x]"):
        system = _inline_linear(body)
        assert not RungeKuttaDDE(system, 1.0, 0.0, 6.0, DOP853).inlined
        r = solve_dde(system, 1.0, (0.0, 6.0), rtol=1e-10, atol=1e-12, method="DOP853")
        assert np.max(np.abs(r.sample(tt)[:, 0] - _exact_linear(tt))) < 100 * 1e-10


def test_nodes_outside_the_step_keep_the_array_engine():
    """The float engine's lookup walks forward from t − τ over [t − τ, t − τ + h], so a pair
    with a node c < 0 (here an FSAL 2(1) pair with c = (0, −1, 1)) is refused by it and
    served by the array engine, which still meets the closed form of x' = −x(t − 1)."""
    negative = ButcherTableau("c = -1 pair", [0.0, -1.0, 1.0],
                              [[0, 0, 0], [-1.0, 0, 0], [1.5, -0.5, 0]], [1.5, -0.5, 0.0],
                              [1.0, 0.0, 0.0], [[1.5], [-0.5], [0.0]], order=2,
                              error_order=1, dense_order=1)
    with pytest.raises(ValueError, match=r"needs nodes c in \[0, 1\]"):
        float_stages(negative, 1, True)
    solver = RungeKuttaDDE(LINEAR_KERNEL, 1.0, 0.0, 3.0, negative, rtol=1e-6, atol=1e-8)
    assert solver.engine == "arrays"
    with pytest.raises(ValueError, match=r"needs members=1, an FSAL pair with nodes c in"):
        RungeKuttaDDE(LINEAR_KERNEL, 1.0, 0.0, 3.0, negative, engine="floats")
    r = solve_dde(LINEAR_KERNEL, 1.0, (0.0, 3.0), rtol=1e-6, atol=1e-8, method=negative)
    tt = np.linspace(0.0, 3.0, 301)
    assert r.success and np.max(np.abs(r.sample(tt)[:, 0] - _exact_linear(tt))) < 1e-4
