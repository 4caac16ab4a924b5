"""Quasi-static planar graviceptive rod (3.22)-(3.24): shape solver and nonlinear dynamics."""
import cmath

import numpy as np
import pytest
from scipy.special import airy

from models.rods import parameters as P
from models.rods.quasistatic import QuasiStaticPlanarRod, chebyshev_nodes, integration_matrices
from models.rods.simulate_planar import planar_rod_system, simulate_planar_rod

HOUR, MINUTE = 3600.0, 60.0


def test_integration_matrices_exact_on_polynomials():
    nodes = chebyshev_nodes(12)
    c0, w = integration_matrices(nodes)
    f = 3 * nodes ** 5 - nodes ** 2 + 1
    np.testing.assert_allclose(c0 @ f, 0.5 * nodes ** 6 - nodes ** 3 / 3 + nodes, atol=1e-14)
    assert abs(w @ f - (0.5 - 1 / 3 + 1)) < 1e-14


def test_shape_without_load_and_small_load_limit():
    rod0 = QuasiStaticPlanarRod(0.0, 16)
    kappa = 0.2 * np.cos(rod0.nodes)
    np.testing.assert_allclose(rod0.solve(kappa), 0.2 * np.sin(rod0.nodes), atol=1e-13)
    # residual of the static balance (3.22a) in ŝ: (θ' − κ)' = −y(1 − ŝ) sin θ, checked by a
    # finer interpolant's derivative (second route: differentiate instead of integrate)
    rod = QuasiStaticPlanarRod(5.0, 24)
    theta = rod.solve(np.full(24, 0.3))
    x = 2 * rod.nodes - 1
    coef = np.polynomial.chebyshev.chebfit(x, theta, 23)
    d1 = 2 * np.polynomial.chebyshev.chebval(x, np.polynomial.chebyshev.chebder(coef))
    d2 = 4 * np.polynomial.chebyshev.chebval(x, np.polynomial.chebyshev.chebder(coef, 2))
    np.testing.assert_allclose(d2, -5.0 * (1 - rod.nodes) * np.sin(theta), atol=1e-8)
    assert abs(theta[0]) < 1e-14 and abs(d1[-1] - 0.3) < 1e-9


def _rightmost_root_airy(ell_over_ell_c, guess=0.05 + 0.9j):
    """Newton on the Airy determinant (3.35), written out here from scipy.special.airy."""
    ell = ell_over_ell_c * P.critical_length(10e6, 0.5e-3, 1000.0, 9.81)
    g = P.dimensionless_groups(ell, 20 * HOUR, 12 * MINUTE, 12 * MINUTE, 0.5e-3, 10e6,
                               1000.0, 9.81)
    y, mu, tau1, tau2, beta = g["y"], g["mu"], g["tau1"], g["tau2"], 0.8

    def det(w):
        c = beta * mu * tau2 * cmath.exp(-w) / (w * w + tau1 * w)
        a0, _, b0, _ = airy((c * c / 4 - y) / y ** (2 / 3))
        a1, ap1, b1, bp1 = airy((c * c / 4) / y ** (2 / 3))
        y3 = y ** (1 / 3)
        return a0 * (c * b1 + 2 * y3 * bp1) - b0 * (c * a1 + 2 * y3 * ap1)

    w = complex(guess)
    for _ in range(50):
        h = 1e-7
        step = det(w) / ((det(w + h) - det(w - h)) / (2 * h))
        w -= step
        if abs(step) < 1e-13:
            return w
    raise RuntimeError("Newton on (3.35) did not converge")


def test_discrete_linearisation_matches_airy_root():
    """Linearised semi-discrete rod: ω(ω + τ1)e^ω = −β μ τ2 λ, λ eigenvalue of
    (I − B)^{-1} C0; its rightmost root equals the Airy determinant's."""
    root = _rightmost_root_airy(0.91)
    system, rod = planar_rod_system(0.91, n_nodes=20)
    m = np.linalg.solve(np.eye(20) - rod.b, rod.c0)
    lam = max(np.linalg.eigvals(m), key=abs).real
    ell = 0.91 * P.critical_length(10e6, 0.5e-3, 1000.0, 9.81)
    gain = 0.8 * (ell / 0.5e-3) * 0.01
    w = root + 1e-3
    for _ in range(30):
        e = cmath.exp(w)
        w -= (w * (w + 1) * e + gain * lam) / (((2 * w + 1) + w * (w + 1)) * e)
    assert abs(w - root) < 1e-10
    assert root.real > 0


def test_rod_088_decays():
    run = simulate_planar_rod(0.88, 40 * HOUR, n_nodes=12)
    assert run.analysis.verdict == "decays"


def test_rod_091_limit_cycle_period_88_min():
    run = simulate_planar_rod(0.91, 40 * HOUR, n_nodes=16)
    a = run.analysis
    assert a.verdict == "limit_cycle" and a.settled
    assert abs(a.period / MINUTE - 88.0) < 0.05 * 88.0      # thesis Fig. 3.3: ≈ 88 min
    assert a.period_spread < 1e-3 * a.period


def test_rod_early_growth_matches_airy_root():
    root = _rightmost_root_airy(0.91)
    run = simulate_planar_rod(0.91, 25 * HOUR, n_nodes=16, perturbation=1e-6,
                              growth_window=(2 * HOUR, 24 * HOUR))
    rate = run.analysis.growth_rate * 12 * MINUTE          # in units of 1/τr
    assert abs(rate - root.real) < 0.02 * root.real


def test_rod_spatial_convergence_of_period():
    periods = [simulate_planar_rod(0.91, 40 * HOUR, n_nodes=n).analysis.period
               for n in (6, 10, 16)]
    assert abs(periods[2] - periods[1]) < 5e-3 * periods[2], periods
