"""Growing shoot (3.16): growth motion, lignification, statoliths."""
import math

import numpy as np
import pytest

from models.growth.motion import shoot_motion
from models.rods.shoot import ShootGeometry, shoot_system, simulate_shoot

HOUR, MINUTE, DAY = 3600.0, 60.0, 86400.0


def _geometry(n=12, ell_0=0.068, ell_g=0.07):
    from models.rods.quasistatic import chebyshev_nodes
    return ShootGeometry(chebyshev_nodes(n), ell_0, ell_g, 40 * HOUR, 6 * DAY, 200.0)


@pytest.mark.parametrize("ell_0", [0.068, 0.09])
def test_stretch_is_the_derivative_of_the_motion(ell_0):
    """λ = ∂s/∂S against a centred difference of (B.55); ∫ λ dS = ℓ(t) of (B.56)."""
    geo = _geometry(ell_0=ell_0)
    S = geo.sigma * ell_0
    for t in (0.5 * HOUR, 5 * HOUR, 30 * HOUR):
        lam, grow, stiff, ell = geo.at(t)
        h = 1e-7
        inner = (S > h) & (S < ell_0 - h)
        fd = (shoot_motion(S[inner] + h, t, ell_0, 0.07, 40 * HOUR)
              - shoot_motion(S[inner] - h, t, ell_0, 0.07, 40 * HOUR)) / (2 * h)
        near_kink = np.abs(lam[inner] - fd) > 1e-5
        assert near_kink.sum() == 0, (t, lam[inner], fd)
        # (B.56) written out: a shoot shorter than ℓg grows whole until ℓ = ℓg at
        # t0 = τg ln(ℓg/ℓ0), then (as a longer one from the start) by ℓg per τg
        t0 = max(0.0, 40 * HOUR * math.log(0.07 / ell_0))
        closed = (ell_0 * math.exp(t / (40 * HOUR)) if t <= t0
                  else max(ell_0, 0.07) + 0.07 * (t - t0) / (40 * HOUR))
        assert ell == pytest.approx(closed, rel=1e-14)
        assert np.all(stiff[grow == 1] == 1.0) and np.all(stiff >= 1.0)


def test_lignification_of_base():
    geo = _geometry()
    t = 30 * HOUR
    t_star = geo.exit_times()[0]
    stiff = geo.at(t)[2][0]
    assert stiff == pytest.approx(200 - 199 * math.exp(-(t - t_star) / (6 * DAY)), rel=1e-12)


def test_bad_input():
    with pytest.raises(ValueError, match=r"stiffening must be in \[1, inf\); got 0.5"):
        shoot_system(stiffening=0.5)
    with pytest.raises(ValueError, match=r"tau_a must be in \(0, inf\); got 0.0"):
        shoot_system(tau_a=0.0)


def test_shoot_smoke_endogenous_period_first_hours():
    """Fast smoke: 3 h of the shoot (n = 8): the length follows (B.56) (second route ∫ λ),
    the statoliths stay unit vectors, and the endogenous period τe = 24 min dominates."""
    run = simulate_shoot(3 * HOUR, n_nodes=8, window=1.5 * HOUR)
    np.testing.assert_allclose(run.length, run.length_check, rtol=2e-3)
    n = 8
    h = run.result.y[:, 6 * n:9 * n].reshape(-1, 3, n)
    np.testing.assert_allclose(np.linalg.norm(h, axis=1), 1.0, atol=1e-6)
    assert np.all(np.abs(run.window_periods / MINUTE - 24.0) < 0.05 * 24.0)


def test_quasi_steady_statoliths_match_dynamic_ones_smoke():
    """τa = 2 min ≪ τr: (3.16f) and the quasi-steady h = e2 give nearly the same tip."""
    a = simulate_shoot(2 * HOUR, n_nodes=8, window=1 * HOUR)
    b = simulate_shoot(2 * HOUR, n_nodes=8, window=1 * HOUR, statoliths=False)
    scale = np.max(np.abs(a.tip[:, [0, 2]]))
    assert np.max(np.abs(a.tip[:, [0, 2]] - b.tip[:, [0, 2]])) < 0.2 * scale


@pytest.mark.slow
def test_shoot_period_moves_from_endogenous_to_flutter():
    """Fig. 3.9: as the shoot grows past ℓ* the windowed dominant period moves from τe
    (24 min) towards the flutter period (≈ 88 min at ℓ*, rod-pg linear theory)."""
    run = simulate_shoot(20 * HOUR, n_nodes=12, window=3 * HOUR)
    p = run.window_periods / MINUTE
    assert abs(p[0] - 24.0) < 0.05 * 24.0
    assert p[-1] > 60.0


@pytest.mark.slow
def test_shoot_runs_past_the_horizontal_tangent_with_quaternions():
    """With the parameters of Fig. 3.9 the flutter of the growing shoot turns its tip tangent
    horizontal after ~22 h, the singular shape of the Euler frames (3.17): that run stops
    with NumericalFailure, the quaternion run reaches 40 h (ℓ = 13.8 cm).  Second route where
    both exist: the tips agree (measured 3.6e-7 m to 5 h, 6e-5 m to 20 h; the motion is
    strongly amplifying, so the n = 12 discretisation difference grows)."""
    quat = simulate_shoot(40 * HOUR, n_nodes=12, window=3 * HOUR)
    assert quat.t[-1] == pytest.approx(40 * HOUR)
    tangent_e2 = np.array([quat.rod.directors(q)[2][-1, 1] for q in quat.frames])
    assert tangent_e2.min() < 0.05                       # the tip tangent reaches the horizontal
    # ℓ0 < ℓg: the whole shoot grows until ℓ = ℓg at t0 = τg ln(ℓg/ℓ0), then ℓ grows linearly,
    # ℓ = ℓg (1 + (t − t0)/τg) (B.56); second route: ℓ0 ∫ λ dσ over the nodes
    t0 = 40 * HOUR * math.log(0.07 / 0.068)
    assert quat.length[-1] == pytest.approx(0.07 * (1 + (40 * HOUR - t0) / (40 * HOUR)), rel=1e-12)
    # Chebyshev quadrature of λ(σ), kinked at the growth-zone boundary, at 12 nodes: measured
    # 1.5e-4 at 3 h, 4.9e-3 at most over 40 h (algebraic, not spectral, convergence)
    np.testing.assert_allclose(quat.length_check, quat.length, rtol=1e-2)
    assert abs(quat.window_periods[0] / MINUTE - 24.0) < 0.05 * 24.0
    assert np.all(quat.window_periods[quat.window_centres > 16 * HOUR] / MINUTE > 60.0)
    euler = simulate_shoot(23 * HOUR, n_nodes=12, window=3 * HOUR, representation="euler",
                           on_failure="stop")
    assert euler.result.status == "failed" and "Euler-angle singularity" in euler.result.message
    assert 18 * HOUR < euler.t[-1] < 23 * HOUR
    # where the Euler run stops, the quaternion shape's tangent is near the chart's pole ±e3
    k = int(np.searchsorted(quat.t, euler.t[-1]))
    near_pole = max(np.max(np.abs(quat.rod.directors(quat.frames[j])[2][:, 2]))
                    for j in range(k - 3, k + 1))
    assert near_pole > 0.95
    # same sample times (6 per τr from t = 0) where the Euler run succeeds
    euler = simulate_shoot(20 * HOUR, n_nodes=12, window=3 * HOUR, representation="euler")
    m = len(euler.t)
    np.testing.assert_allclose(euler.t, quat.t[:m], rtol=1e-13)
    early = euler.t <= 5 * HOUR
    assert np.max(np.abs(euler.tip[early] - quat.tip[:m][early])) < 1e-6
    assert np.max(np.abs(euler.tip - quat.tip[:m])) < 1e-3          # 1 mm on a 10 cm shoot
