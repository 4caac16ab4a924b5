"""The models' generated right-hand sides are FloatKernels that compute the model's formula.

The reference is the pendulum (3.5) written out by hand (its memory kernel as the auxiliary
state M, thesis (B.58)-(B.59)): θ' = −(β τ2/τ1) M / (1 − y cos θ), M' = τ1 (sin θ(t − 1) − M),
and for the trajectory scipy's solve_ivp one delay interval at a time (method of steps).
"""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from continuation.dde import DOP853, RungeKuttaDDE, solve_dde
from continuation.dde.kernel import FloatKernel
from models.derived import _kernel_factory, float_kernel
from models.registry import get

VALUES = {"y": 0.995, "tau1": 1.0, "tau2": 0.01, "beta": 0.8}


def _by_hand(x, x_delayed, y, tau1, tau2, beta):
    theta, memory = x
    return [-(beta * tau2 / tau1) * memory / (1 - y * math.cos(theta)),
            tau1 * (math.sin(x_delayed[0]) - memory)]


def test_pendulum_rhs_is_a_float_kernel_of_its_formula():
    system = get("pendulum", **VALUES).rhs()
    assert isinstance(system.rhs, FloatKernel) and system.rhs.dimension == 2
    # the generated body re-bound (cached or fresh derivation), not the forwarding closure
    assert system.rhs.kernel.__code__.co_filename == "<generated kernel>"
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, xd = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, (1, 2))
        expected = _by_hand(x, xd[0], **VALUES)
        np.testing.assert_allclose(system.rhs.kernel(0.0, x.tolist(), xd.tolist()), expected,
                                   rtol=1e-14)
        np.testing.assert_allclose(system.rhs(0.0, x, xd), expected, rtol=1e-14)


def test_pendulum_simulation_against_method_of_steps():
    """The generated kernel, stepped by DOP853, against solve_ivp on [0, 3] (θ = 0.01 and
    M = 0 on t ≤ 0; each interval's delayed term from the previous interval's dense output)."""
    previous = lambda t: 0.01  # noqa: E731
    pieces, state = [], [0.01, 0.0]
    for k in range(3):
        def rhs(t, x, previous=previous):
            return _by_hand(x, [previous(t - 1)], **VALUES)
        sol = solve_ivp(rhs, (k, k + 1), state, method="DOP853", rtol=1e-12, atol=1e-14,
                        dense_output=True)
        pieces.append(sol.sol)
        state = sol.y[:, -1]
        previous = (lambda s: lambda t: s(t)[0])(sol.sol)
    system = get("pendulum", **VALUES).rhs()
    # the stepper writes the generated statements into its stage code
    assert RungeKuttaDDE(system, [0.01, 0.0], 0.0, 3.0, DOP853).inlined
    r = solve_dde(system, [0.01, 0.0], (0.0, 3.0), rtol=1e-10, atol=1e-12, method="DOP853")
    assert r.success
    tt = np.linspace(0.0, 3.0 - 1e-9, 601)
    exact = np.array([pieces[min(int(t), 2)](t) for t in tt])
    assert np.max(np.abs(r.sample(tt) - exact)) < 1e-9


@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_float_kernel_passes_every_lag_in_order(k):
    """Argument order: the n states now, then n at each of the k delays, then parameters."""
    n = 2
    seen = []
    kernel = float_kernel(lambda *a: seen.append(a) or [0.0] * n, n, k, [7.0, 8.0])
    x = [1.0, 2.0]
    delayed = [[10.0 * (j + 1), 10.0 * (j + 1) + 1] for j in range(k)]
    kernel.kernel(0.0, x, delayed)
    assert seen[0] == (1.0, 2.0, *[v for row in delayed for v in row], 7.0, 8.0)


@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_rebound_kernel_computes_what_the_lambdified_function_does(k):
    """The kernel re-binds the lambdified function's body (states unpacked from lists,
    parameters as constants): the same values as calling the function with every argument."""
    import sympy
    n = 2
    z = [[sympy.Symbol(f"z_{j}_{i}") for i in range(n)] for j in range(k + 1)]
    a, b = sympy.symbols("a b", positive=True)
    flat = [s for row in z for s in row]
    exprs = [a * sympy.sin(z[0][0]) + sum(z[j][1] ** 2 for j in range(k + 1)) / (1 + b),
             -b * z[0][1] + sum((j + 1) * sympy.cos(z[j][0]) for j in range(k + 1))]
    fn = sympy.lambdify(flat + [a, b], exprs, modules="math")
    assert _kernel_factory(fn, n, k, 2) is not None   # not the forwarding fallback
    kernel = float_kernel(fn, n, k, [0.3, 0.7])
    rng = np.random.default_rng(k)
    for _ in range(10):
        x, xd = rng.uniform(-1, 1, n).tolist(), rng.uniform(-1, 1, (k, n)).tolist()
        expected = fn(*x, *[v for row in xd for v in row], 0.3, 0.7)
        assert list(kernel.kernel(0.0, x, xd)) == expected


def test_division_by_zero_is_a_non_finite_value():
    """Float arithmetic raises on 1/0 where numpy gives inf: the ndarray call is then NaN
    (what a caller checks with isfinite), never an exception the ndarray form would not raise."""
    kernel = float_kernel(lambda x, m, xd, md, y: [m / (1 - y * math.cos(x)), 0.0], 2, 1, [1.0])
    out = kernel(0.0, np.zeros(2), np.zeros((1, 2)))
    assert out.shape == (2,) and np.all(np.isnan(out))
