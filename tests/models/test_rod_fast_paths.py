"""The rods' fast paths give what the plain forms give: the quaternion solver's table-driven
rates and directors against the stacked complex-step form and the closed-form directors, the
shape predictor's extrapolation against a quadratic, the planar rod's reused delayed shape
against a fresh solve."""
import numpy as np
import pytest

from models.rods.quaternion_rod import QuaternionRod, ShapePredictor, quaternion_directors


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_table_rates_equal_the_stacked_form(seed):
    """_rates_real (quadratic-form tables, real shapes) against _rates (the stacked form the
    complex-step Jacobian uses), on arbitrary non-unit quaternions, stretch and stiffness."""
    rng = np.random.default_rng(seed)
    rod = QuaternionRod(4.0, 10, torsion_ratio=2 / 3)
    q = rng.normal(size=(4, 10))
    k1, k2 = rng.normal(size=10), rng.normal(size=10)
    stretch, stiffness = 1 + rng.random(10), 1 + 3 * rng.random(10)
    load = rod.load_matrix(stretch)
    fast, (u1, u2, u3) = rod._rates_real(q, k1, k2, load, stretch, 1 / stiffness)
    plain, (v1, v2, v3) = rod._rates(q, k1, k2, load, stretch, 1 / stiffness)
    scale = float(np.abs(plain).max())
    assert np.abs(fast - plain).max() <= 1e-14 * scale
    for a, b in ((u1, v1), (u2, v2), (u3, v3)):
        assert np.abs(a - b).max() <= 1e-14 * max(1.0, float(np.abs(b).max()))


def test_table_directors_equal_the_closed_form_and_are_orthonormal():
    rng = np.random.default_rng(3)
    rod = QuaternionRod(4.0, 9)
    q = rng.normal(size=(4, 9))
    fast = rod.directors(q)
    for a, b in zip(fast, quaternion_directors(q)):
        assert np.abs(a - b).max() <= 1e-15
    frame = np.stack(fast, axis=-1)                       # (N, 3, 3), columns d1, d2, d3
    gram = np.einsum("nik,nil->nkl", frame, frame)
    assert np.abs(gram - np.eye(3)).max() <= 1e-14
    complex_q = q + 1e-30j
    assert np.abs(rod.directors(complex_q)[2] - fast[2]).max() <= 1e-15   # other dtypes: plain form


def test_predictor_is_exact_on_a_quadratic_and_falls_back_far_away():
    def shape(t):
        return np.array([1.0 + 2 * t - 3 * t * t, -t * t])
    p = ShapePredictor()
    assert p.guess(0.0) is None
    p.add(0.0, shape(0.0))
    assert np.array_equal(p.guess(0.5), shape(0.0))
    p.add(0.2, shape(0.2))
    assert np.array_equal(p.guess(0.5), shape(0.2))      # two points: the last shape
    p.add(0.3, shape(0.3))
    assert np.abs(p.guess(0.8) - shape(0.8)).max() <= 1e-13   # rounding of the Lagrange weights
    p.add(0.3, shape(0.3) + 1.0)                          # the same instant: replaced, times stay distinct
    assert p.times == [0.0, 0.2, 0.3]
    assert np.array_equal(p.guess(100.0), shape(0.3) + 1.0)   # beyond its reach: the last shape


def test_predicted_warm_starts_give_the_same_run():
    """The 3D rod over 6 h with the predictor and with the last shape as warm start: the
    shapes are solved to the same tolerance, so the tips agree far below the stepper's."""
    import models.rods.simulate3d as S
    run = S.simulate_rod3d(0.0659, 6 * 3600.0, n_nodes=8, eta=20.0, perturbation=(0.5, 0.5),
                           swirl_period=88 * 60.0)

    class LastShape(ShapePredictor):
        def guess(self, t):
            return self.shapes[-1] if self.shapes else None
    original = S.ShapePredictor
    S.ShapePredictor = LastShape
    try:
        plain = S.simulate_rod3d(0.0659, 6 * 3600.0, n_nodes=8, eta=20.0, perturbation=(0.5, 0.5),
                                 swirl_period=88 * 60.0)
    finally:
        S.ShapePredictor = original
    assert run.result.n_accepted == plain.result.n_accepted
    assert np.abs(run.tip - plain.tip).max() <= 1e-9 * np.abs(plain.tip).max()


def test_planar_rod_reuses_the_delayed_shape_only_for_the_same_curvature():
    """The right-hand side keeps the last delayed shape: calls with other undelayed states
    and the same delayed curvature equal those of a fresh system; a new delayed curvature
    is solved again."""
    from models.rods.simulate_planar import planar_rod_system
    rng = np.random.default_rng(4)
    n = 8
    kappa = 0.3 + 0.1 * rng.random(n)
    delayed = np.concatenate([kappa, rng.random(n)])[None, :]
    system, rod = planar_rod_system(0.91, n_nodes=n)
    first = system.rhs(0.0, rng.random(2 * n), delayed)
    solves = rod.solves
    x = rng.random(2 * n)
    reused = system.rhs(0.0, x, delayed.copy())
    assert rod.solves == solves
    fresh_system, _ = planar_rod_system(0.91, n_nodes=n)
    np.testing.assert_allclose(reused, fresh_system.rhs(0.0, x, delayed), rtol=0, atol=1e-14)
    other = delayed.copy()
    other[0, 3] += 1e-3
    changed = system.rhs(0.0, x, other)
    assert rod.solves == solves + 1
    np.testing.assert_allclose(changed, fresh_system.rhs(0.0, x, other), rtol=0, atol=1e-14)
    assert np.abs(changed - reused).max() > 1e-6
