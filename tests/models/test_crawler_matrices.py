"""V, G, E_V, E_G from their definitions against (1.49), (1.70), (1.87); structure."""
import numpy as np
import pytest

from models.crawler import matrices as mx
from models.crawler.discrete import dissipation_matrix, dissipation_rate_quadrature
from models.crawler.symbolic import derivation_checks

CASES = [(100.0, 1.0, 1.0), (0.0, 10.0, 1.0), (2.5, 0.3, 0.6)]


@pytest.mark.parametrize("N", range(1, 13))
def test_definitions_equal_closed_forms(N):
    for p, w, ell in CASES:
        scale = max(1.0, abs(p - 1))
        assert np.abs(mx.V_from_definition(N, p, ell) - mx.V_closed(N, p, ell)).max() < 1e-14 * scale
        assert np.abs(mx.G_from_definition(N, w, ell) - mx.G_closed(N, w, ell)).max() < 1e-13 * (1 + w)
        assert np.abs(mx.E_V_from_definition(N, p, ell) - mx.E_V_closed(N, p, ell)).max() < 1e-13 * scale
        assert np.abs(mx.E_G_from_definition(N, w, ell) - mx.E_G_closed(N, w, ell)).max() < 1e-12 * (1 + w)


@pytest.mark.parametrize("N", range(1, 13))
def test_structure(N):
    V, G = mx.V_closed(N, 3.0), mx.G_closed(N, 0.7)
    assert mx.is_toeplitz(V) and mx.is_skew_centrosymmetric(V) and np.allclose(V, -V.T)
    assert mx.is_bisymmetric(G)
    if N >= 3:
        Jp = mx.Jp_matrix(N)
        assert mx.is_circulant(Jp.T @ V @ Jp) and mx.is_circulant(Jp.T @ G @ Jp)
        assert np.allclose(Jp.T @ V @ Jp, mx.Vu_star_closed(N, 3.0), atol=1e-13)
        assert np.allclose(Jp.T @ G @ Jp, mx.Gu_star_closed(N, 0.7), atol=1e-13)


def test_dissipation_quadratic_form_matches_quadrature():
    rng = np.random.default_rng(1)
    for N in (1, 4, 9):
        eps = rng.uniform(-0.4, 0.4, N)
        eps_dot = rng.normal(size=N)
        for p in (0.0, 3.0):
            q = eps_dot @ dissipation_matrix(eps, p, 0.8) @ eps_dot
            assert q == pytest.approx(dissipation_rate_quadrature(eps, eps_dot, p, 0.8), rel=1e-12)


def test_derivation_checks_pass():
    checks = derivation_checks(n_symbolic=4, n_numeric=8)
    failed = [c.line() for c in checks if not c.passed]
    assert not failed, failed


def test_the_symbolic_zero_test_sees_a_relative_change_of_1e9():
    """The derivation checks decide V − (1.49) = 0 and G − (A.59) = 0 by ``cancel`` (exact
    for rational functions); a closed form off by one part in 10⁹ is not zero."""
    import sympy as sp
    from models.crawler import symbolic
    V, _ = symbolic.V_symbolic(3)
    assert symbolic._is_zero(V - symbolic._closed_V(3))
    assert not symbolic._is_zero(V - symbolic._closed_V(3) * (1 + sp.Rational(1, 10 ** 9)))
    G = symbolic.G_symbolic(3)
    assert symbolic._is_zero(G - symbolic._closed_G(3))
    assert not symbolic._is_zero(G - symbolic._closed_G(3) - sp.eye(3) * symbolic.w / 10 ** 12)
