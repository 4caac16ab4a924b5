"""The collocation matrices are factored without the exact zeros of the Jacobian blocks: the
same matrix (entry by entry), far fewer stored entries for a discretised model, and the same
Newton steps and Floquet multipliers to rounding."""
import numpy as np
import scipy.sparse as sp

from continuation.branches.periodic import Mesh
from continuation.branches.periodic.collocation import linearise
from continuation.branches.periodic.floquet import floquet_multipliers
from models.rods.simulate_planar import planar_rod_system


def _planar_linearisation(nodes=6):
    """The planar rod (2N states, ∂f/∂x(t) two diagonals) on a rough profile of a swing."""
    system, _ = planar_rod_system(0.91, n_nodes=nodes)
    mesh = Mesh.uniform(8, 3)
    phase = 2 * np.pi * mesh.nodes[:, None]
    profile = np.hstack([0.3 * np.cos(phase) * np.ones((1, nodes)), 0.2 * np.sin(phase) * np.ones((1, nodes))])
    return linearise(system, mesh, profile, 7.3)


def test_nonzero_entries_make_the_same_matrix_with_far_fewer_entries():
    lin = _planar_linearisation()
    size = lin.mesh.n_nodes * lin.residual.shape[1]
    r, c, v = lin.profile_entries(periodic=True)
    rn, cn, vn = lin.profile_nonzeros(periodic=True)
    shape = (lin.residual.size, size)
    dense = sp.coo_matrix((v, (r, c)), shape=shape).toarray()
    sparse = sp.coo_matrix((vn, (rn, cn)), shape=shape).toarray()
    np.testing.assert_array_equal(dense, sparse)
    assert np.all(vn != 0)
    assert len(vn) < 0.5 * len(v)       # most stored entries of the blocks were zeros


def test_floquet_multipliers_do_not_depend_on_the_stored_zeros(monkeypatch):
    """The monodromy matrix from the nonzeros against one built with every entry kept."""
    lin = _planar_linearisation()
    mu = floquet_multipliers(lin).all_multipliers
    import continuation.branches.periodic.floquet as floquet
    kept = {}
    original = floquet.spla.splu

    def splu_with_zeros(matrix, *args, **kwargs):
        kept["nnz"] = matrix.nnz
        return original(matrix, *args, **kwargs)
    monkeypatch.setattr(floquet.spla, "splu", splu_with_zeros)
    floquet_multipliers(lin)
    r, c, v = lin.profile_entries(periodic=False)
    assert kept["nnz"] <= np.count_nonzero(v) and kept["nnz"] < 0.5 * len(v)
    # the reference: the same monodromy built densely from every entry
    n, nm = lin.residual.shape[1], lin.mesh.n_nodes
    e0 = min(int(c.min() // n), 0)
    hist = -e0 + 1
    full = sp.coo_matrix((v, (r, c - e0 * n)), shape=(nm * n, (hist + nm) * n)).toarray()
    period_map = -np.linalg.solve(full[:, hist * n:], full[:, : hist * n])
    mono = np.zeros((hist * n, hist * n))
    for e in range(e0, 1):
        row, source = (e - e0) * n, e + nm
        if source <= 0:
            mono[row: row + n, (source - e0) * n: (source - e0 + 1) * n] = np.eye(n)
        else:
            mono[row: row + n] = period_map[(source - 1) * n: source * n]
    reference = np.linalg.eigvals(mono)
    big = np.sort_complex(reference[np.abs(reference) > 1e-6])
    ours = np.sort_complex(np.asarray(mu)[np.abs(mu) > 1e-6])
    assert len(big) == len(ours)
    np.testing.assert_allclose(ours, big, rtol=1e-9, atol=1e-9)


def test_points_evaluated_at_once_give_the_point_by_point_linearisation():
    """The planar rod's ``evaluate_many`` (its M delayed shapes solved side by side) against
    the same system evaluated one collocation point at a time."""
    import dataclasses
    system, _ = planar_rod_system(0.91, n_nodes=6)
    one_by_one = dataclasses.replace(system, evaluate_many=None)
    mesh = Mesh.uniform(8, 3)
    phase = 2 * np.pi * mesh.nodes[:, None]
    profile = np.hstack([0.3 * np.cos(phase) * np.ones((1, 6)), 0.2 * np.sin(phase) * np.ones((1, 6))])
    together, alone = linearise(system, mesh, profile, 7.3), linearise(one_by_one, mesh, profile, 7.3)
    np.testing.assert_allclose(together.rates, alone.rates, rtol=0, atol=1e-13)
    np.testing.assert_allclose(together.residual, alone.residual, rtol=0, atol=1e-12)
    np.testing.assert_allclose(together.jacobians, alone.jacobians, rtol=0, atol=1e-12)
    assert linearise(system, mesh, profile, 7.3, jacobian=False).jacobians is None
