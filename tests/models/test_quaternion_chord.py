"""The quaternion rod's fused chord step (QuaternionRod.solve) against the plain chord
iteration of QuasiStatic3DRod.solve run on the same quaternion map: same iterates (same
number of iterations and Jacobians), same shapes to rounding."""
import numpy as np
import pytest

from continuation.errors import NumericalFailure
from models.rods.quasistatic3d import QuasiStatic3DRod
from models.rods.quaternion_rod import QuaternionRod


def _path(rod, steps):
    """Slowly turning spontaneous curvatures, as a run's delayed states are."""
    s = rod.nodes
    for k in range(steps):
        phase = 0.07 * k
        yield (0.6 * np.cos(phase) * (1 + 0.3 * s), 0.6 * np.sin(phase) * (1 - 0.2 * s ** 2))


@pytest.mark.parametrize("growing", [False, True])
def test_fused_chord_steps_repeat_the_plain_iteration(growing):
    fused, plain = QuaternionRod(6.0, 12), QuaternionRod(6.0, 12)
    extra = {}
    if growing:   # a growing shoot's stretch and lignified stiffness (Fig. 3.9)
        extra = {"stretch": 1.0 + 0.3 * fused.nodes, "stiffness": 1.0 + 2.0 * fused.nodes ** 2}
    q_fused = q_plain = None
    for k1, k2 in _path(fused, 60):
        q_fused = fused.solve(k1, k2, q_fused, **extra)
        q_plain = QuasiStatic3DRod.solve(plain, k1, k2, q_plain, **extra)
        np.testing.assert_allclose(q_fused, q_plain, rtol=0, atol=1e-13)
        residual = fused.residual(q_fused, k1, k2, **extra)
        assert np.abs(residual).max() < 1e-10
    assert (fused.newton_iterations, fused.jacobians) == (plain.newton_iterations, plain.jacobians)
    assert fused.jacobians < fused.solves   # the chord steps were exercised


def test_non_finite_start_is_refused_as_the_plain_iteration_refuses_it():
    rod = QuaternionRod(6.0, 12)
    k1, k2 = next(_path(rod, 1))
    q = rod.solve(k1, k2)
    bad = q.copy()
    bad[0, 3] = np.nan
    with pytest.raises(NumericalFailure, match="fell below 1/2"):
        rod.solve(k1, k2, bad)
    with pytest.raises(NumericalFailure, match="fell below 1/2"):
        QuasiStatic3DRod.solve(QuaternionRod(6.0, 12), k1, k2, bad)
