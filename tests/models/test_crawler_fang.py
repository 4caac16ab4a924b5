"""Fig. 1.10: the eigen-optimum (1.97)-(1.98) beats Fang's optimised phases (1.92)."""
import pytest

from models.crawler.fang import compare_with_eigen_optimum


def _check(N, p):
    r = compare_with_eigen_optimum(N, p)
    assert r.eigen_small > r.fang_small > 0
    assert r.eigen_nonlinear > r.fang_nonlinear > 0
    # small amplitude a = 2^-10: the nonlinear u_s is close to the small-deformation one
    assert r.eigen_nonlinear == pytest.approx(r.eigen_small, rel=2e-3)
    return r


@pytest.mark.parametrize("p", [0.0, 100.0])
def test_fig_1_10_quick(p):
    _check(25, p)


@pytest.mark.slow
@pytest.mark.parametrize("N", [25, 50, 100, 150, 200])
@pytest.mark.parametrize("p", [0.0, 100.0])
def test_fig_1_10_full(N, p):
    _check(N, p)
