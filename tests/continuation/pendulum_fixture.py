"""The gravitropic spring-pendulum (3.6) as a DelaySystem, for the stepper tests.

Dimensionless time t̂ = t/τr (delay 1); state x = (θ, θ̇):
    θ̈ = −τ1 θ̇ − [y θ̇² sin θ + β τ2 sin θ(t̂ − 1)] / (1 − y cos θ).
models/pendulum/model.py produces the same system; this copy keeps continuation's tests free of
model imports.
"""
from __future__ import annotations

import math

import numpy as np

from continuation.equation.delay_system import DelaySystem


def pendulum_system(y: float, tau1: float = 1.0, tau2: float = 0.01, beta: float = 0.8
                    ) -> DelaySystem:
    sin, cos = math.sin, math.cos

    def rhs(t, x, x_delayed):
        theta, omega = x[0], x[1]
        forcing = y * omega * omega * sin(theta) + beta * tau2 * sin(x_delayed[0, 0])
        return np.array([omega, -tau1 * omega - forcing / (1.0 - y * cos(theta))])

    a0 = np.array([[0.0, 1.0], [0.0, -tau1]])
    a1 = np.array([[0.0, 0.0], [-beta * tau2 / (1.0 - y), 0.0]])
    return DelaySystem(name="pendulum", state_names=("theta", "theta_dot"), delays=(1.0,),
                       rhs=rhs, equilibrium=np.zeros(2), jacobians=(a0, a1),
                       observables={"theta": lambda x: x[0]})


def pendulum_kernel_system(y: float, tau1: float = 1.0, tau2: float = 0.01, beta: float = 0.8
                           ) -> DelaySystem:
    """:func:`pendulum_system` with its right-hand side written on Python floats (a
    :class:`~continuation.dde.kernel.FloatKernel`): the same formula, the stepper's fastest
    route for a system this small."""
    from continuation.dde.kernel import FloatKernel
    sin, cos = math.sin, math.cos

    def kernel(t, x, x_delayed):
        theta, omega = x
        forcing = y * omega * omega * sin(theta) + beta * tau2 * sin(x_delayed[0][0])
        return omega, -tau1 * omega - forcing / (1.0 - y * cos(theta))

    system = pendulum_system(y, tau1, tau2, beta)
    return DelaySystem(name=system.name, state_names=system.state_names, delays=system.delays,
                       rhs=FloatKernel(kernel, 2), equilibrium=system.equilibrium,
                       jacobians=system.jacobians, observables=system.observables)


def xi_star(tau1: float = 1.0) -> float:
    """Root of ξ = τ1 cot ξ in (0, π/2), by bisection-safeguarded Newton."""
    from scipy.optimize import brentq
    return brentq(lambda xi: xi * math.sin(xi) - tau1 * math.cos(xi), 1e-9, math.pi / 2)


def y_star(tau1: float = 1.0, tau2: float = 0.01, beta: float = 0.8) -> float:
    """Closed form (3.10): y* = 1 − β (τ2/τ1) sin ξ*/ξ*."""
    xi = xi_star(tau1)
    return 1.0 - beta * tau2 / tau1 * math.sin(xi) / xi


def rightmost_root(y: float, tau1: float = 1.0, tau2: float = 0.01, beta: float = 0.8,
                   guess: complex | None = None) -> complex:
    """Newton on (3.11): (1−y)(ω² + τ1 ω) e^ω + β τ2 = 0, from the Hopf root iξ* shifted."""
    if guess is None:
        xi = xi_star(tau1)
        guess = complex(0.0, xi)
    w = complex(guess)
    for _ in range(100):
        e = np.exp(w)
        f = (1 - y) * (w * w + tau1 * w) * e + beta * tau2
        df = (1 - y) * ((2 * w + tau1) + (w * w + tau1 * w)) * e
        step = f / df
        w -= step
        if abs(step) < 1e-15 * max(1.0, abs(w)):
            return w
    raise RuntimeError("Newton on (3.11) did not converge")
