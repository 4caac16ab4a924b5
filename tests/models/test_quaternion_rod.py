"""Quaternion shape solver of the 3D rod ("directors / quaternions if you
show they are better"): same shapes as the Euler angles (3.17) where both apply, and shapes
through the horizontal tangent where the Euler chart is singular."""
import math

import numpy as np
import pytest

from continuation.errors import NumericalFailure
from models.rods.quasistatic3d import QuasiStatic3DRod
from models.rods.quaternion_rod import QuaternionRod, quaternion_directors, shape_solver


def _data(rod):
    return 0.4 + 0.3 * rod.nodes, -0.5 * rod.nodes ** 2


@pytest.mark.parametrize("n_nodes, tol", [(16, 1e-10), (24, 1e-14)])
def test_same_shape_as_euler_angles(n_nodes, tol):
    """Two discretisations of one balance: the difference is the spatial error, spectral in N
    (measured 2.8e-12 at 16 nodes, 3e-16 at 24)."""
    euler, quat = QuasiStatic3DRod(6.5, n_nodes), QuaternionRod(6.5, n_nodes)
    k1, k2 = _data(euler)
    a, q = euler.solve(k1, k2), quat.solve(k1, k2)
    for d_e, d_q in zip(euler.directors(a), quat.directors(q)):
        np.testing.assert_allclose(d_q, d_e, atol=100 * tol)
    np.testing.assert_allclose(quat.tip_position(q), euler.tip_position(a), atol=tol)
    np.testing.assert_allclose(quat.curvatures(q, k1, k2), euler.curvatures(a, k1, k2),
                               atol=100 * tol)
    assert np.max(np.abs(np.sum(q * q, axis=0) - 1)) < 100 * tol   # |q| = 1 is conserved


def test_frame_equations_hold():
    """Second route: differentiate the interpolated directors and compare with λ u × d_k."""
    rod = QuaternionRod(5.0, 20)
    k1, k2 = _data(rod)
    stretch = 1.0 + 0.2 * rod.nodes
    q = rod.solve(k1, k2, stretch=stretch)
    d = rod.directors(q)
    u1, u2, u3 = rod.curvatures(q, k1, k2, stretch=stretch)
    u = u1[:, None] * d[0] + u2[:, None] * d[1] + u3[:, None] * d[2]
    x = 2 * rod.nodes - 1
    cheb = np.polynomial.chebyshev
    for dk in d:
        np.testing.assert_allclose(np.einsum("ni,ni->n", dk, dk), 1.0, atol=1e-14)
        deriv = np.stack([2 * cheb.chebval(x, cheb.chebder(cheb.chebfit(x, dk[:, i], 19)))
                          for i in range(3)], axis=1)
        np.testing.assert_allclose(deriv, stretch[:, None] * np.cross(u, dk), atol=1e-8)
    np.testing.assert_allclose(np.cross(d[0], d[1]), d[2], atol=1e-14)


def test_through_the_horizontal_tangent():
    """Bending the rod until its tip points below the horizontal: the Euler solver stops at
    |sin ψ| < 1e-3 (tangent ±e3), the quaternion solver continues and keeps the balance."""
    n = 16
    quat, euler = QuaternionRod(2.0, n), QuasiStatic3DRod(2.0, n)
    q = a = None
    failed_at = None
    for amp in np.linspace(0.0, 4.0, 41):
        q = quat.solve(np.zeros(n), np.full(n, amp), q)
        if failed_at is None:
            try:
                a = euler.solve(np.zeros(n), np.full(n, amp), a)
            except NumericalFailure:
                failed_at = amp
    assert failed_at is not None and failed_at < 4.0
    tip_tangent = quat.directors(q)[2][-1]
    assert tip_tangent[1] < 0 and abs(tip_tangent[2]) > 0.5      # past the horizontal, along e3
    assert np.max(np.abs(quat.residual(q, np.zeros(n), np.full(n, 4.0)))) < 1e-12


def test_directors_of_a_known_rotation():
    """q = (cos γ/2, 0, 0, sin γ/2) turns the base frame by γ about e3 (planar bending)."""
    g = 0.7
    q = np.array([[math.cos(g / 2)], [0.0], [0.0], [math.sin(g / 2)]])
    d1, d2, d3 = quaternion_directors(q)
    np.testing.assert_allclose(d3[0], [-math.sin(g), math.cos(g), 0.0], atol=1e-15)
    np.testing.assert_allclose(d1[0], [0.0, 0.0, -1.0], atol=1e-15)
    np.testing.assert_allclose(d2[0], [-math.cos(g), -math.sin(g), 0.0], atol=1e-15)
    # scaling q leaves the frame unchanged (homogeneous R)
    np.testing.assert_allclose(quaternion_directors(3 * q)[2], d3, atol=1e-15)


def test_bad_representation():
    with pytest.raises(ValueError, match="representation must be 'quaternion' or 'euler'; "
                                         "got 'angles'"):
        shape_solver(1.0, 8, torsion_ratio=1.0, representation="angles")
