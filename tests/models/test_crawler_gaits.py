"""Optimal gaits: symmetry (1.71)-(1.72), Euler–Lagrange (1.52), periodic crawler (1.80)-(1.88)."""
import numpy as np
import pytest

from models.crawler.cli import gait
from models.crawler.discrete import displacement
from models.crawler.gaits import (euler_lagrange_residual, ipd_fit, optimal_gait,
                                  symmetry_errors)
from models.crawler.matrices import G_closed, V_closed
from models.crawler.periodic import (fourier_eigenvalues, fourier_eigenvalues_closed,
                                     periodic_optimal_gait, wavenumber_law)


def test_fig_1_5_gait_symmetry_and_euler_lagrange():
    V, G = V_closed(15, 100.0), G_closed(15, 1.0)
    g = optimal_gait(V, B=G, T=1.0)
    err = symmetry_errors(g)
    assert err["moduli"] < 1e-12 and err["phase_differences"] < 1e-12
    assert euler_lagrange_residual(g, V, B=G) < 1e-12
    # second route for μ: generalized Hermitian eigenproblem (iV, G)
    import scipy.linalg as sla
    assert g.mu_max == pytest.approx(sla.eigh(-1j * V, G, eigvals_only=True).max(), rel=1e-12)
    # 𝒱/ℰ = λ = μT/2π by time quadrature of the gait
    t = np.linspace(0, 1, 128, endpoint=False)
    e, ed = g.strain(t), g.strain_rate(t)
    VV = np.mean(np.einsum("ti,ij,tj->t", ed, V, e))
    EE = np.mean(np.einsum("ti,ij,tj->t", ed, G, ed))
    assert VV / EE == pytest.approx(g.multiplier, rel=1e-12)
    fit = ipd_fit(g.moduli, g.phases)
    assert fit.theta_star > 0                       # wave opposite to motion: retrograde (p > 1)
    assert fit.modulus_relative_error.max() < 0.05  # (1.73) approximately constant


def test_case_B_zero():
    V, A = V_closed(7, 5.0), np.diag(np.linspace(1, 2, 7))
    g = optimal_gait(V, A=A, T=2.0)
    assert euler_lagrange_residual(g, V, A=A) < 1e-12


def test_small_deformation_optimum_is_displacement_to_leading_order():
    """𝒟 of (1.37) for a tiny gait ≈ 𝒱 = λ c."""
    N, p = 6, 3.0
    g = optimal_gait(V_closed(N, p), B=G_closed(N, 1.0), T=1.0)
    t = np.linspace(0, 1, 256, endpoint=False)
    c = 1e-8
    D = displacement(g.strain(t, c), g.strain_rate(t, c), t, p, periodic=True)
    assert D == pytest.approx(g.multiplier * c, rel=1e-3)


def test_periodic_exact_peristalsis_and_wavenumber():
    pg = periodic_optimal_gait(15, 100.0, 1.0, 1.0, 1.0)
    e = pg.gait.e
    assert np.ptp(np.abs(e)) < 1e-12 * np.abs(e).max()
    steps = e[1:] / e[:-1]
    k_mode = pg.wavenumber if pg.direction > 0 else 15 - pg.wavenumber
    assert np.allclose(steps / np.abs(steps), np.exp(2j * np.pi * k_mode / 15), atol=1e-12)
    law = wavenumber_law(15, 1.0)
    assert pg.wavenumber in (int(np.floor(law)), int(np.ceil(law)))


@pytest.mark.parametrize("N", [3, 8, 15, 40])
@pytest.mark.parametrize("w", [0.0, 0.1, 1.0, 10.0, 1e4])
def test_wavenumber_follows_law(N, w):
    pg = periodic_optimal_gait(N, 100.0, w)
    law = wavenumber_law(N, w)
    assert pg.wavenumber in {max(1, int(np.floor(law))), max(1, int(np.ceil(law)))}
    assert 1 <= pg.wavenumber <= N // 2


def test_wavenumber_limits():
    assert periodic_optimal_gait(30, 100.0, 1e6).wavenumber == 1
    assert wavenumber_law(30, 0.0) == pytest.approx(10.0, rel=1e-12)
    assert periodic_optimal_gait(30, 100.0, 0.0).wavenumber == 10


def test_fourier_eigenvalues_two_routes():
    v, g = fourier_eigenvalues(11, 4.0, 0.5, 0.8)
    vc, gc = fourier_eigenvalues_closed(11, 4.0, 0.5, 0.8)
    assert np.allclose(v, vc, atol=1e-13) and np.allclose(g, gc, atol=1e-13)


def test_cli_gait_json_and_validation():
    r = gait(15, 100, 1, periodic=True)
    assert isinstance(r["wavenumber"], int) and 1 <= r["wavenumber"] <= 7
    assert r["mu_max"] == pytest.approx(r["mu_max_fourier"], rel=1e-9)
    r = gait(10, 0.5, 2.0)
    assert r["motion"] == "prograde" and len(r["moduli"]) == 10
    for kwargs, name in [(dict(N=1, p=2, w=1), "N"), (dict(N=2, p=2, w=1, periodic=True), "N"),
                         (dict(N=5, p=-1, w=1), "p"), (dict(N=5, p=1, w=1), "p"),
                         (dict(N=5, p=2, w=-1), "w"), (dict(N=5, p=2, w=1, T=0), "T")]:
        with pytest.raises(ValueError, match=name):
            gait(**kwargs)
