"""The planar rod's shapes along a run start Newton from the quadratic extrapolation of the
last shapes: the sampled tip angles are those of shapes solved from the straight rod, in
fewer iterations than from the last shape alone (measured 4.0 a solve before, 3.0 after)."""
import numpy as np

from models.rods.simulate_planar import simulate_planar_rod


def test_extrapolated_warm_starts_give_the_same_shapes_in_fewer_iterations():
    run = simulate_planar_rod(0.91, 10 * 3600.0, n_nodes=8, perturbation=0.3)
    rod = run.rod
    assert rod.newton_iterations / rod.solves < 3.5
    states = run.result.sample(run.t / run.time_unit)
    cold = np.array([rod.solve(x[:8])[-1] for x in states[::25]])   # from the straight rod
    np.testing.assert_allclose(run.tip_angle[::25], cold, rtol=0, atol=1e-12)
