"""Shapes solved side by side (QuasiStatic3DRod.solve_batch, the 3D runs' output sampling)
against the same shapes solved one at a time: same tolerance on the same residual, so the
same shapes to rounding, whatever the warm starts and inverse Jacobians handed in."""
import numpy as np
import pytest

from models.rods import parameters as P
from models.rods.quasistatic3d import QuasiStatic3DRod
from models.rods.quaternion_rod import QuaternionRod
from models.rods.simulate3d import ShapeJournal, sample_run, simulate_rod3d


def _path(rod, steps, amplitude=0.6):
    """Slowly turning spontaneous curvatures (M, N) twice, as a run's samples are."""
    s = rod.nodes
    phase = 0.07 * np.arange(steps)[:, None]
    return (amplitude * np.cos(phase) * (1 + 0.3 * s), amplitude * np.sin(phase) * (1 - 0.2 * s ** 2))


def _one_at_a_time(rod, k1, k2):
    shapes, inverses, q = [], [], None
    for a, b in zip(k1, k2):
        q = rod.solve(a, b, q)
        shapes.append(q)
        inverses.append(rod.inverse_jacobian)
    return np.array(shapes), inverses


@pytest.mark.parametrize("rod_class", [QuaternionRod, QuasiStatic3DRod])
def test_side_by_side_shapes_are_the_shapes_solved_one_at_a_time(rod_class):
    rod = rod_class(6.0, 12)
    k1, k2 = _path(rod, 80)
    reference, inverses = _one_at_a_time(rod_class(6.0, 12), k1, k2)
    # warm starts a little off each shape, each with the inverse Jacobian its solve used
    guesses = reference + 1e-6 * np.sin(np.arange(reference[0].size)).reshape(reference[0].shape)
    table = np.stack(inverses)
    which = np.arange(len(k1))
    shapes = rod.solve_batch(k1, k2, guesses, table, which, block=16)
    np.testing.assert_allclose(shapes, reference, rtol=0, atol=1e-11)
    for q, a, b in zip(shapes, k1, k2):
        assert np.abs(rod.residual(q, a, b)).max() < 1e-10
    assert rod.solves == len(k1)
    # most side by side: those that fell back to a solve alone computed Jacobians of their own
    assert rod.jacobians < len(k1) / 4


def test_shapes_the_side_by_side_iteration_gives_up_on_are_solved_alone():
    """Warm starts far off (the straight rod for large curvatures) with a useless inverse
    Jacobian (the identity): the chord steps do not contract, and each shape is solved by
    ``solve`` instead, never returned unfinished."""
    rod = QuaternionRod(6.0, 12)
    k1, k2 = _path(rod, 12, amplitude=1.2)
    reference, _ = _one_at_a_time(QuaternionRod(6.0, 12), k1, k2)
    guesses = np.broadcast_to(rod.base, (len(k1),) + rod.base.shape)
    table = 0.3 * np.eye(rod.base.size)[None]
    shapes = rod.solve_batch(k1, k2, guesses, table, np.zeros(len(k1), int))
    np.testing.assert_allclose(shapes, reference, rtol=0, atol=1e-10)
    assert rod.jacobians > 0           # solved alone, with Jacobians of their own


def test_solve_batch_refuses_mismatched_shapes():
    rod = QuaternionRod(6.0, 12)
    k1, k2 = _path(rod, 3)
    with pytest.raises(ValueError, match=r"kappa1, kappa2 must be \(M, 12\)"):
        rod.solve_batch(k1[:, :5], k2, np.zeros((3, 4, 12)), np.eye(48)[None], np.zeros(3, int))


def test_journal_sampling_repeats_the_sequential_sampling_of_a_run():
    """A 12 h circular run (rod-pg, 8 nodes): tips, shapes and twist ratio sampled with the
    journal's warm starts and side by side agree with the shapes solved one at a time from
    the extrapolated last three."""
    run = simulate_rod3d(0.0659, 12 * 3600.0, n_nodes=8, eta=20.0, perturbation=(0.5, 0.5),
                         swirl_period=5000.0)
    t_hat = run.t / P.TAU_R.default                 # the run's samples, in units of τr
    tip, frames, _, twist = sample_run(run.result, run.rod, run.ell, t_hat)   # no journal: one at a time
    np.testing.assert_allclose(run.tip, tip, rtol=0, atol=1e-12 * np.abs(tip).max())
    np.testing.assert_allclose(run.frames, frames, rtol=0, atol=1e-10)
    assert run.max_twist == pytest.approx(twist, rel=1e-9)


def test_journal_covers_only_times_it_surrounds():
    journal = ShapeJournal()
    inverse = np.eye(4)
    for t in np.arange(0.0, 1.0, 0.05):
        journal.record(t, np.full((2, 2), t), inverse)
    journal.record(0.5 + 1e-6, np.full((2, 2), 0.5), inverse)   # a near repeat, thinned out
    covered, guesses, table, which = journal.warm_starts(np.array([-0.1, 0.0, 0.42, 0.9, 1.2]))
    assert covered.tolist() == [False, True, True, True, False]
    np.testing.assert_allclose(guesses[:, 0, 0], [0.0, 0.42, 0.9], atol=1e-12)   # cubic: exact on t
    assert table.shape == (1, 4, 4) and which.tolist() == [0, 0, 0]


# -- the planar rod --------------------------------------------------------------------------
def _planar_profiles(rod, count, amplitude):
    s = rod.nodes
    phase = np.linspace(0.0, 2 * np.pi, count)[:, None]
    return amplitude * np.cos(phase) * (1 + 0.5 * s) + 0.3 * amplitude * np.sin(3 * phase) * s ** 2


@pytest.mark.parametrize("ell_over_ell_c, amplitude", [(0.91, 0.5), (0.97, 2.0)])
def test_planar_shapes_side_by_side_are_the_shapes_solved_alone(ell_over_ell_c, amplitude):
    """From the linearised shapes (no warm start) and from warm starts, the same shapes as
    Newton from the straight rod one at a time: (3.22a) has one shape per κ below ℓc."""
    from models.rods.quasistatic import QuasiStaticPlanarRod
    rod = QuasiStaticPlanarRod(7.837 * ell_over_ell_c ** 3, 12)
    kappa = _planar_profiles(rod, 60, amplitude)
    alone = np.array([QuasiStaticPlanarRod(rod.y, 12).solve(k) for k in kappa])
    cold = rod.solve_batch(kappa)
    warm = rod.solve_batch(kappa, alone + 1e-5)
    np.testing.assert_allclose(cold, alone, rtol=0, atol=1e-12)
    np.testing.assert_allclose(warm, alone, rtol=0, atol=1e-12)
    residual = cold - kappa @ rod.c0.T - np.sin(cold) @ rod.b.T
    assert np.abs(residual).max() < 1e-12


def test_planar_batch_never_returns_an_unfinished_shape():
    """With one Newton iteration allowed, no shape converges side by side; each is handed to
    ``solve``, which refuses as it always has."""
    from continuation.errors import NumericalFailure
    from models.rods.quasistatic import QuasiStaticPlanarRod
    rod = QuasiStaticPlanarRod(6.0, 12, max_iter=1)
    with pytest.raises(NumericalFailure, match="did not converge in 1 iterations"):
        rod.solve_batch(_planar_profiles(rod, 5, 1.0))
    with pytest.raises(ValueError, match=r"kappa must be \(M, 12\)"):
        rod.solve_batch(np.zeros(12))


def test_sensed_signals_are_the_directors_and_curvatures():
    """QuaternionRod.sensed (the 3D right-hand side's one pass) against directors and
    curvatures of the same shape."""
    rod = QuaternionRod(6.0, 12)
    k1, k2 = _path(rod, 30)
    q = None
    for a, b in zip(k1, k2):
        q = rod.solve(a, b, q)
        d1, d2, _ = rod.directors(q)
        u1, u2, _ = rod.curvatures(q, a, b)
        for got, want in zip(rod.sensed(q, a, b), (d2[:, 1], d1[:, 1], u1, u2)):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-14)
