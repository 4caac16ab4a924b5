"""The planar rod's exact Jacobians (used by the collocation of its periodic orbits) against
central differences of its right-hand side, and the collocation's linearisation with them
against the one by difference quotients."""
import dataclasses

import numpy as np

from continuation.branches.periodic.collocation import linearise
from continuation.branches.periodic.mesh import Mesh
from models.rods.simulate_planar import planar_rod_system


def _differences(system, x, xd, lag, h=1e-6):
    n = len(x)
    out = np.empty((n, n))
    for b in range(n):
        up, down = [x.copy(), xd.copy()], [x.copy(), xd.copy()]
        if lag == 0:
            up[0][b] += h
            down[0][b] -= h
        else:
            up[1][0, b] += h
            down[1][0, b] -= h
        out[:, b] = (system.rhs(0.0, *up) - system.rhs(0.0, *down)) / (2 * h)
    return out


def test_exact_jacobians_match_central_differences():
    system, rod = planar_rod_system(0.91, n_nodes=10)
    rng = np.random.default_rng(3)
    for _ in range(3):
        x = np.concatenate([0.4 * rng.standard_normal(10), 0.3 * rng.standard_normal(10)])
        xd = np.concatenate([0.4 * rng.standard_normal(10), 0.3 * rng.standard_normal(10)])[None]
        exact = system.state_jacobians(0.0, x, xd)
        assert exact.shape == (2, 20, 20)
        for lag in (0, 1):   # central differences: error ~ h² f''' ≈ 1e-11 here
            np.testing.assert_allclose(exact[lag], _differences(system, x, xd, lag), rtol=0, atol=1e-8)


def test_collocation_uses_the_exact_jacobians_and_agrees_with_differences():
    system, rod = planar_rod_system(0.91, n_nodes=8)
    plain = dataclasses.replace(system, state_jacobians=None)   # the same system, differenced
    mesh = Mesh.uniform(6, 3)
    s = mesh.nodes
    profile = np.column_stack([0.3 * np.cos(2 * np.pi * (s + 0.1 * j)) for j in range(8)]
                              + [0.2 * np.sin(2 * np.pi * (s + 0.1 * j)) for j in range(8)])
    exact = linearise(system, mesh, profile, 7.3)
    differenced = linearise(plain, mesh, profile, 7.3)
    np.testing.assert_allclose(exact.residual, differenced.residual, rtol=0, atol=1e-12)
    np.testing.assert_allclose(exact.jacobians, differenced.jacobians, rtol=0, atol=1e-8)
    assert np.abs(exact.jacobians[:, 1]).max() > 0.1   # the delayed block is exercised
