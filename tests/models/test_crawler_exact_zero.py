"""The crawler's derivation checks decide "entry = 0" exactly: expansion for the polynomial
entries, ``cancel`` for any other, so a rational identity is still recognised and a wrong
closed form (off by one part in 10⁹, or by a term in 1/ℓ) is still caught."""
import sympy as sp

from models.crawler import symbolic
from models.crawler.symbolic import ell, p, w


def test_rational_identities_that_expansion_leaves_are_decided_by_cancel():
    assert symbolic._zero((ell ** 2 - 1) / (ell - 1) - (ell + 1))
    assert not symbolic._zero((ell ** 2 - 1) / (ell - 1) - ell)
    assert symbolic._zero(sp.expand((p - 1) ** 3) - (p - 1) ** 3)


def test_wrong_closed_forms_of_the_energy_matrices_are_caught():
    """E_V = JᵀVJ − J_pᵀVJ_p has 1/ℓ entries: a closed form with a wrong power of ℓ fails."""
    N = 3
    V, _ = symbolic.V_symbolic(N)
    J, Jp = symbolic._J(N), symbolic._J(N, True)
    EV = (J.T * V * J - Jp.T * V * Jp).applyfunc(sp.expand)
    assert symbolic._zero(EV[0, N - 1] - (N - 1) * (p - 1) / (2 * N ** 2 * ell))
    assert not symbolic._zero(EV[0, N - 1] - (N - 1) * (p - 1) / (2 * N ** 2 * ell ** 2))
    G = symbolic.G_symbolic(N)
    assert symbolic._is_zero(G - symbolic._closed_G(N))
    assert not symbolic._is_zero(G - symbolic._closed_G(N) + sp.eye(N) * w * sp.Rational(1, 10 ** 9))
