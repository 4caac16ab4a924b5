"""Quasi-static 3D rod (3.20)-(3.21): shape solver and nonlinear dynamics."""
import math

import numpy as np
import pytest

from continuation.dde.limit_cycle import classify_orbit
from models.rods import parameters as P
from models.rods.quasistatic import QuasiStaticPlanarRod
from models.rods.quasistatic3d import QuasiStatic3DRod, directors
from models.rods.simulate3d import (rod3d_system, simulate_rod3d, trochoid_signature, winding)
from models.rods.simulate_planar import simulate_planar_rod

HOUR, MINUTE = 3600.0, 60.0
ELL_C = P.critical_length(10e6, 0.5e-3, 1000.0, 9.81)


def test_planar_data_reproduce_planar_solver():
    y, n = 6.5, 16
    rod3, rod2 = QuasiStatic3DRod(y, n), QuasiStaticPlanarRod(y, n)
    kappa = 0.6 * np.cos(2 * rod3.nodes) + 0.2
    angles = rod3.solve(kappa, np.zeros(n))
    theta = rod2.solve(kappa)
    np.testing.assert_allclose(np.pi / 2 - angles[0], theta, atol=1e-11)   # θ = π/2 − φ
    np.testing.assert_allclose(angles[1], np.pi / 2, atol=1e-13)           # ψ ≡ π/2
    np.testing.assert_allclose(angles[2], 0.0, atol=1e-13)                  # χ ≡ 0
    x, z = rod2.tip_position(theta)
    np.testing.assert_allclose(rod3.tip_position(angles), [x, z, 0.0], atol=1e-11)


def test_directors_orthonormal_and_balance_residual():
    rod = QuasiStatic3DRod(5.0, 14)
    k1, k2 = 0.4 + 0.3 * rod.nodes, -0.5 * rod.nodes ** 2
    angles = rod.solve(k1, k2)
    d1, d2, d3 = directors(angles)
    np.testing.assert_allclose(np.einsum("ni,ni->n", d1, d2), 0, atol=1e-14)
    np.testing.assert_allclose(np.cross(d1, d2), d3, atol=1e-14)
    assert np.max(np.abs(rod.residual(angles, k1, k2))) < 1e-12
    # second route: the moment from the constitutive law m = Σ EI(u_j − u_j*) d_j + GJ u3 d3
    # must satisfy m' = −y(1 − σ) e2 × d3 (differentiate the interpolant) and m(1) = 0.
    u1, u2, u3 = rod.curvatures(angles, k1, k2)
    m = ((u1 - k1)[:, None] * d1 + (u2 - k2)[:, None] * d2
         + (u3 / rod.inv_gamma)[:, None] * d3)
    x = 2 * rod.nodes - 1
    dm = np.stack([2 * np.polynomial.chebyshev.chebval(
        x, np.polynomial.chebyshev.chebder(np.polynomial.chebyshev.chebfit(x, m[:, i], 13)))
        for i in range(3)], axis=1)
    load = -5.0 * (1 - rod.nodes)[:, None] * np.cross([0.0, 1.0, 0.0], d3)
    np.testing.assert_allclose(dm, load, atol=1e-7)
    np.testing.assert_allclose(m[-1], 0.0, atol=1e-12)


def test_rotation_symmetry_about_vertical():
    """Turning the spontaneous curvature by γ in the material plane turns the tip by γ about e2."""
    rod = QuasiStatic3DRod(6.0, 12)
    tip0 = rod.tip_position(rod.solve(np.full(12, 0.3), np.zeros(12)))
    g = 1.1
    tip = rod.tip_position(rod.solve(np.full(12, 0.3 * math.cos(g)), np.full(12, 0.3 * math.sin(g))))
    # κ1 bends towards +e1, κ2 towards −e3
    np.testing.assert_allclose(tip, [tip0[0] * math.cos(g), tip0[1], -tip0[0] * math.sin(g)],
                               atol=1e-12)


def test_bad_input_messages():
    with pytest.raises(ValueError, match=r"torsion_ratio must be in \(0, inf\]; got -1"):
        QuasiStatic3DRod(1.0, 8, torsion_ratio=-1.0)
    with pytest.raises(ValueError, match="endogenous_sense must be"):
        rod3d_system(0.06, endogenous_sense=2)
    with pytest.raises(ValueError, match=r"alpha must be in \[0, inf\); got -0.1"):
        rod3d_system(0.06, alpha=-0.1)


@pytest.mark.parametrize("representation, n_nodes", [("euler", 8), ("quaternion", 12)])
def test_planar_start_stays_planar_and_matches_planar_period_smoke(representation, n_nodes):
    """Fast smoke: 12 h of the graviceptive 3D rod at 0.91 ℓc from a planar start.  The Euler
    angles reduce to the planar unknowns (θ = π/2 − φ: the same discretisation, measured
    5e-7); quaternions interpolate cos, sin of θ/2 instead, a different discretisation whose
    difference is the spatial error (1e-3 at 8 nodes, 1.2e-6 at 12)."""
    run = simulate_rod3d(0.91 * ELL_C, 12 * HOUR, n_nodes=n_nodes, eta=0.0,
                         perturbation=(0.3, 0.0), representation=representation)
    assert np.max(np.abs(run.tip[:, 2])) < 1e-12 * np.max(np.abs(run.tip[:, 0]))
    planar = simulate_planar_rod(0.91, 12 * HOUR, n_nodes=n_nodes, perturbation=0.3)
    tip_planar = np.interp(run.t, planar.t, planar.tip_x)
    np.testing.assert_allclose(run.tip[:, 0], tip_planar, atol=2e-5 * np.max(np.abs(tip_planar)))


def test_endogenous_oscillator_smoke():
    """Fast smoke: α > 0 rotates the tip at τe; sense +1 turns it clockwise in (e1, e3)."""
    turns = []
    for sense in (1, -1):
        run = simulate_rod3d(0.6 * ELL_C, 3 * HOUR, n_nodes=8, eta=20.0, alpha=0.3,
                             endogenous_sense=sense, perturbation=(0.0, 0.0))
        late = run.t > 1 * HOUR
        turns.append(winding(run.tip[late, 0], run.tip[late, 2]))
    assert turns[0] == pytest.approx(-6.0, abs=0.3) and turns[1] == pytest.approx(6.0, abs=0.3)


@pytest.mark.slow
def test_gravi_3d_out_of_plane_perturbation_becomes_circular():
    """η = 0 at 0.91 ℓc: pendular start with an out-of-plane component 1/10 → circular orbit
    of the planar period (≈ 88 min, thesis Fig. 3.3)."""
    run = simulate_rod3d(0.91 * ELL_C, 60 * HOUR, n_nodes=12, eta=0.0,
                         perturbation=(0.5, 0.05), swirl_period=88 * MINUTE)
    first = run.t < 10 * HOUR
    _, ratio0 = classify_orbit(run.tip[first, 0], run.tip[first, 2])
    a = run.analysis
    assert ratio0 < 0.1 and a.orbit == "circular" and a.verdict == "limit_cycle"
    planar = simulate_planar_rod(0.91, 40 * HOUR, n_nodes=12)
    assert abs(a.period - planar.analysis.period) < 0.01 * planar.analysis.period
    assert abs(a.period / MINUTE - 88.0) < 0.05 * 88.0
    assert run.max_twist < 0.02          # twist generated, but second order


@pytest.mark.slow
def test_rod_pg_3d_pendular_unstable_circular_stable():
    """rod-pg, τg = 20 h, ℓ = 6.59 cm (ℓ* ≈ 6.56 cm, Fig. 3.5): the out-of-plane part of a
    near-pendular start grows, and an elliptic start converges to a circular orbit."""
    run = simulate_rod3d(0.0659, 60 * HOUR, n_nodes=12, eta=20.0, perturbation=(0.5, 0.05),
                         swirl_period=88 * MINUTE)
    ratios = [classify_orbit(run.tip[sel, 0], run.tip[sel, 2])[1] for sel in
              ((run.t >= a * HOUR) & (run.t < (a + 10) * HOUR) for a in (20, 50))]
    assert ratios[1] > 1.5 * ratios[0]
    run = simulate_rod3d(0.0659, 200 * HOUR, n_nodes=12, eta=20.0, perturbation=(0.5, 0.5),
                         swirl_period=88 * MINUTE)
    assert run.analysis.orbit == "circular" and run.analysis.verdict == "limit_cycle"
    assert abs(run.analysis.period / MINUTE - 87.6) < 0.02 * 87.6


@pytest.mark.slow
def test_trochoids_concordant_and_discordant():
    """α = 0.3, ℓ = 6.565 cm (Fig. 3.8): from the settled clockwise flutter, a concordant
    oscillator gives an epitrochoid, a discordant one a hypotrochoid; |z| beats at
    |1/T_f ∓ 1/τe| and the lobes per turn differ by 2."""
    base = simulate_rod3d(0.06565, 30 * HOUR, n_nodes=12, eta=20.0, perturbation=(0.5, 0.5),
                          swirl_period=88 * MINUTE)
    sig = {}
    for sense in (1, -1):
        run = simulate_rod3d(0.06565, 8 * HOUR, n_nodes=12, eta=20.0, alpha=0.3,
                             endogenous_sense=sense, previous=base)
        sel = run.t >= 2 * HOUR
        sig[sense] = trochoid_signature(run.t[sel], run.tip[sel], 20 * MINUTE,
                                        (1 / (150 * MINUTE), 1 / (50 * MINUTE)))
    assert sig[1]["kind"] == "epitrochoid" and sig[-1]["kind"] == "hypotrochoid"
    for s in sig.values():
        assert s["flutter_frequency"] < 0            # clockwise flutter kept
        assert abs(s["beat_period"] - s["beat_period_predicted"]) < 0.02 * s["beat_period_predicted"]
    assert sig[-1]["lobes_per_turn"] - sig[1]["lobes_per_turn"] == pytest.approx(2.0, abs=1e-9)
