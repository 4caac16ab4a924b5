"""Near y*, the simulated limit cycle's amplitude matches the normal-form prediction."""
import math

import numpy as np
import pytest

from continuation.certificates.certify import classify_hopf_points
from continuation.branches.hopf import hopf_points
from continuation.normal_form import first_lyapunov
from models.pendulum.model import Pendulum, hopf_closed_form


@pytest.fixture(scope="module")
def onset():
    eq = Pendulum().characteristic()
    (point,) = hopf_points(eq, "y", (0.5, 0.999))
    system_at = lambda v: Pendulum(y=v).rhs()   # noqa: E731
    nf = first_lyapunov(system_at(point.value), point.omega, parameter="y", value=point.value,
                        system_at=system_at, bracket=point.bracket)
    return point, nf


def test_supercritical_with_certified_sign(onset):
    point, nf = onset
    assert nf.sign_certified and nf.criticality == "supercritical"
    low, high = nf.lyapunov_interval
    assert high < 0
    (classified,) = classify_hopf_points([point], lambda v: Pendulum(y=v).rhs())
    assert classified.criticality == "supercritical"


def test_amplitude_at_5e_4_above_onset_within_10_percent(onset):
    point, nf = onset
    y = point.value + 5e-4
    run = Pendulum(y=y).simulate(t_end=4000.0, history_theta=0.01)
    assert run.analysis.verdict == "limit_cycle"
    predicted = nf.predicted_amplitude(y)
    assert abs(run.analysis.amplitude - predicted) <= 0.10 * predicted
    xi = hopf_closed_form(1.0, 0.01, 0.8)[1]
    assert run.analysis.period == pytest.approx(2 * math.pi / xi, rel=5e-3)
    assert np.isfinite(run.analysis.period_spread)
