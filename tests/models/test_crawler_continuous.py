"""Continuous crawler: closed forms (1.21), (1.29) against quadrature of (1.11)."""
import numpy as np
import pytest

from models.crawler.continuous import (ContinuousCrawler, GeneralStrain, smooth_wave,
                                       smooth_wave_s0, square_wave, square_wave_mean_velocity,
                                       square_wave_s0, smooth_wave_mean_velocity)

T_GRID = np.linspace(0.0, 2.3, 9)


@pytest.mark.parametrize("p", [0.0, 0.5, 2.0, 5.0])
def test_smooth_wave_closed_form_matches_quadrature(p):
    crawler = ContinuousCrawler(smooth_wave(0.6, 1.5, 1.0), p=p)
    assert np.abs(crawler.s0(T_GRID) - smooth_wave_s0(T_GRID, 0.6, 1.5, p)).max() < 1e-8


def test_smooth_wave_p0_from_strain_rate_only():
    """Second route: χ̇ by quadrature of ε̇ (1.13), not the traveling-wave identity."""
    eps = lambda S, t: 0.6 * np.cos(2 * np.pi * (S - 1.5 * t))
    rate = lambda S, t: 0.6 * 2 * np.pi * 1.5 * np.sin(2 * np.pi * (S - 1.5 * t))
    crawler = ContinuousCrawler(GeneralStrain(eps, rate, 1.0), p=0.0)
    assert np.abs(crawler.s0(T_GRID) - smooth_wave_s0(T_GRID, 0.6, 1.5, 0.0)).max() < 1e-8


@pytest.mark.parametrize("p", [0.0, 0.5, 1.0, 2.0, 5.0])
def test_square_wave_closed_form_matches_quadrature(p):
    crawler = ContinuousCrawler(square_wave(0.6, 0.5, 1.5, 1.0), p=p)
    assert np.abs(crawler.s0(T_GRID) - square_wave_s0(T_GRID, 0.6, 0.5, 1.5, p)).max() < 1e-8


def test_external_force_adds_drag_term():
    F = lambda t: 0.3
    crawler = ContinuousCrawler(smooth_wave(0.0, 1.0, 2.0), p=0.0, external_force=F, mu=1.5)
    # rigid body: ṡ0 = F/(μL)
    assert crawler.velocity(0.2) == pytest.approx(0.3 / (1.5 * 2.0), rel=1e-13)


def test_mean_velocity_changes_sign_at_p_equal_one():
    for mean in (lambda p: smooth_wave_mean_velocity(0.6, 1.5, p),
                 lambda p: square_wave_mean_velocity(0.6, 0.3, 1.5, p),
                 lambda p: ContinuousCrawler(square_wave(0.6, 0.3, 1.5), p=p).mean_velocity(0, 2 / 1.5)):
        assert mean(0.9) > 0 and mean(0.0) > 0          # prograde
        assert mean(1.1) < 0 and mean(10.0) < 0         # retrograde
        assert abs(mean(1.0)) < 1e-12


def test_bad_input():
    with pytest.raises(ValueError, match="p must be"):
        ContinuousCrawler(smooth_wave(0.5, 1.0), p=-1)
    with pytest.raises(ValueError, match="eps0"):
        smooth_wave(1.2, 1.0)
    with pytest.raises(ValueError, match="xi"):
        square_wave(0.5, 1.5, 1.0, L=1.0)
