"""A nonlinear system with discrete delays, as the time stepper and the normal-form code see it.

    x'(t) = rhs(t, x(t), [x(t - τ_1), ..., x(t - τ_k)])

Exponential memory kernels are expected to have been turned into auxiliary ODEs already
(thesis (B.58)-(B.59)); the model layer does that.  Derivatives at the equilibrium are optional
and used by the normal-form (criticality) code:

- ``jacobians[j]`` = ∂rhs/∂x(t − τ_j) at the equilibrium, j = 0..k (τ_0 = 0), shape (n, n);
- ``second(u, v)``: the symmetric bilinear form D²rhs[u, v] at the equilibrium, where
  ``u`` and ``v`` have shape (k + 1, n) — row j is the argument's value at lag τ_j;
- ``third(u, v, w)``: the trilinear form D³rhs[u, v, w], same convention.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np


@dataclass(frozen=True)
class DelaySystem:
    """x'(t) = rhs(t, x, x_delayed) with ``x_delayed`` of shape (k, n).

    Parameters
    ----------
    name : str
    state_names : tuple of str
        Names of the n state components (e.g. ``("theta", "theta_dot")``).
    delays : tuple of float
        τ_1..τ_k > 0 in the system's time unit.
    rhs : callable
        ``rhs(t, x, x_delayed) -> ndarray (n,)``.
    equilibrium : ndarray (n,)
    time_unit : float
        Seconds per unit of the system's time (1.0 when the system is in SI already).
    jacobians, second, third : optional
        Derivatives at the equilibrium, see the module docstring.
    observables : mapping of str to callable
        Scalar functions of the state used for analysis (e.g. the tip angle).
    """

    name: str
    state_names: tuple[str, ...]
    delays: tuple[float, ...]
    rhs: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
    equilibrium: np.ndarray
    time_unit: float = 1.0
    jacobians: tuple[np.ndarray, ...] | None = None
    second: Callable | None = None
    third: Callable | None = None
    observables: Mapping[str, Callable[[np.ndarray], float]] = field(default_factory=dict)

    def __post_init__(self):
        if any(not (tau > 0) for tau in self.delays):
            raise ValueError(f"delays must all be > 0; got {self.delays}")
        if len(self.equilibrium) != len(self.state_names):
            raise ValueError("equilibrium and state_names must have the same length")
        if self.jacobians is not None and len(self.jacobians) != len(self.delays) + 1:
            raise ValueError("jacobians must hold one matrix per lag, the undelayed one first")

    @property
    def dimension(self) -> int:
        return len(self.state_names)

    @property
    def max_delay(self) -> float:
        return max(self.delays) if self.delays else 0.0

    def characteristic_matrix(self, omega: complex) -> np.ndarray:
        """Δ(ω) = ω I − Σ_j A_j e^{−ω τ_j} (τ_0 = 0), from ``jacobians``."""
        if self.jacobians is None:
            raise ValueError(f"{self.name}: no jacobians given")
        lags = (0.0,) + tuple(self.delays)
        matrix = omega * np.eye(self.dimension, dtype=complex)
        for tau, a in zip(lags, self.jacobians):
            matrix = matrix - np.asarray(a, dtype=complex) * np.exp(-omega * tau)
        return matrix
