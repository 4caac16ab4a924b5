"""One derivation of the pendulum's stepper system per process, evaluated at any values.

The derivatives come from the symbolic form derived once with the parameters symbolic; they
are checked against the closed-form derivatives of (3.5) with its memory kernel as the
auxiliary state M' = τ1 (sin θ(t − 1) − M), at two parameter sets served by the same
derivation.
"""
from __future__ import annotations

import numpy as np
import pytest

from models.pendulum.model import MEMORY, Pendulum


def _unit(index: int) -> np.ndarray:
    e = np.zeros(4)   # (θ(t), M(t), θ(t − 1), M(t − 1))
    e[index] = 1.0
    return e


@pytest.mark.parametrize("values", [dict(y=0.5, tau1=1.0, tau2=0.01, beta=0.8),
                                    dict(y=0.93, tau1=2.5, tau2=0.3, beta=1.7)])
def test_derivatives_match_the_closed_form(values):
    system = Pendulum(**values).rhs()
    y, tau1, tau2, beta = (values[k] for k in ("y", "tau1", "tau2", "beta"))
    c = beta * tau2 / tau1                      # θ' = −c M / (1 − y cos θ)
    now, lagged = system.jacobians
    np.testing.assert_allclose(now, [[0.0, -c / (1 - y)], [0.0, -tau1]], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(lagged, [[0.0, 0.0], [tau1, 0.0]], rtol=1e-14, atol=1e-15)
    # ∂²θ'/∂θ∂M = −c·∂θ(1 − y cos θ)⁻¹ = 0 at θ = 0; ∂³θ'/∂θ²∂M = c y/(1 − y)²
    assert np.allclose(system.second(_unit(0), _unit(1)), 0.0, atol=1e-15)
    np.testing.assert_allclose(system.third(_unit(0), _unit(0), _unit(1))[0], c * y / (1 - y) ** 2,
                               rtol=1e-13)
    # M' = τ1 (sin θ(t − 1) − M): third derivative −τ1 cos 0
    np.testing.assert_allclose(system.third(_unit(2), _unit(2), _unit(2))[1], -tau1, rtol=1e-14)
    np.testing.assert_allclose(system.rhs(0.0, np.array([0.3, 0.1]), np.array([[0.2, 0.0]])),
                               [-c * 0.1 / (1 - y * np.cos(0.3)), tau1 * (np.sin(0.2) - 0.1)],
                               rtol=1e-14)


def test_instances_share_one_derivation():
    """Every instance is served by one compiled derivation per process (from the disk cache or
    derived once), whatever the parameter values."""
    first, second = Pendulum(y=0.5), Pendulum(y=0.7)
    assert first.equations is second.equations
    assert MEMORY.compiled() is MEMORY.compiled()
    assert first.characteristic().f is second.characteristic().f
    assert first.rhs().jacobians is not None and second.rhs().third is not None
    assert first.equations.characteristic_expression() is second.equations.characteristic_expression()
