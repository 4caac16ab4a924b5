"""Independent references for the periodic-orbit tests: the DDE time stepper's limit cycle, and
textbook delay equations (Wright's equation, a cubic-quintic delayed equation, Mackey–Glass)."""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from continuation.dde import solve_dde
from continuation.equation.delay_system import DelaySystem


def wright(alpha: float) -> DelaySystem:
    """Wright's equation x'(t) = −α x(t − 1)(1 + x(t)); Hopf at α = π/2, ξ = π/2."""
    def rhs(t, x, x_delayed):
        return np.array([-alpha * x_delayed[0, 0] * (1.0 + x[0])])
    return DelaySystem(name="wright", state_names=("x",), delays=(1.0,), rhs=rhs,
                       equilibrium=np.zeros(1))


def hopf_ode(mu: float) -> DelaySystem:
    """x' = μx − y − x(x² + y²), y' = x + μy − y(x² + y²) (no delay): the orbit r = √μ,
    T = 2π, multipliers 1 and e^{−4πμ}."""
    def rhs(t, x, x_delayed):
        r2 = x[0] ** 2 + x[1] ** 2
        return np.array([mu * x[0] - x[1] - x[0] * r2, x[0] + mu * x[1] - x[1] * r2])
    return DelaySystem(name="hopf-ode", state_names=("x", "y"), delays=(), rhs=rhs,
                       equilibrium=np.zeros(2))


def stepper_cycle(system: DelaySystem, history, t_end: float, *, component: int = 0,
                  level: float = 0.0, rtol: float = 1e-12, atol: float = 1e-13,
                  crossings_from: float = 0.5):
    """Period and max − min of x_component on the limit cycle reached by the time stepper.

    Upward crossings of ``level`` are located on the dense output by brentq; the period is the
    last crossing interval (crossings are collected after ``crossings_from``·t_end), the extrema of the last cycle are refined by bounded minimisation
    of the interpolant.  Returns (period, amplitude, crossing intervals, solution)."""
    result = solve_dde(system, history, (0.0, t_end), rtol=rtol, atol=atol, method="DOP853",
                       on_failure="raise")
    sol = result.solution

    def u(t):
        return float(sol(t)[component]) - level

    t = np.linspace(crossings_from * t_end, t_end, int(200 * t_end) + 1)
    x = result.sample(t)[:, component] - level
    idx = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    crossings = np.array([brentq(u, t[i], t[i + 1], xtol=1e-14, rtol=1e-15) for i in idx])
    intervals = np.diff(crossings)
    a, b = crossings[-2], crossings[-1]
    grid = np.linspace(a, b, 4001)
    values = result.sample(grid)[:, component]
    extrema = []
    for sign, i in ((1, int(np.argmin(values))), (-1, int(np.argmax(values)))):
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
        res = minimize_scalar(lambda s: sign * float(sol(s)[component]), bounds=(lo, hi),
                              method="bounded", options={"xatol": 1e-12})
        extrema.append(float(sol(res.x)[component]))
    return intervals[-1], extrema[1] - extrema[0], intervals, result


def cubic_quintic(alpha: float) -> DelaySystem:
    """x'(t) = −α x(t − 1) + x(t)³ − x(t)⁵: a subcritical Hopf point at α = π/2 (ξ = π/2) whose
    unstable orbits turn back at a fold of cycles and become stable."""
    def rhs(t, x, x_delayed):
        return np.array([-alpha * x_delayed[0, 0] + x[0] ** 3 - x[0] ** 5])
    return DelaySystem(name="cubic-quintic", state_names=("x",), delays=(1.0,), rhs=rhs,
                       equilibrium=np.zeros(1))


def mackey_glass(n: float, beta: float = 2.0, gamma: float = 1.0, tau: float = 2.0) -> DelaySystem:
    """Mackey–Glass x' = β x(t − τ)/(1 + x(t − τ)^n) − γ x; equilibrium x* = (β/γ − 1)^{1/n}."""
    def rhs(t, x, x_delayed):
        d = x_delayed[0, 0]
        return np.array([beta * d / (1.0 + abs(d) ** n) - gamma * x[0]])
    equilibrium = (beta / gamma - 1.0) ** (1.0 / n)
    return DelaySystem(name="mackey-glass", state_names=("x",), delays=(tau,), rhs=rhs,
                       equilibrium=np.array([equilibrium]))


def mackey_glass_hopf(beta: float = 2.0, gamma: float = 1.0, tau: float = 2.0) -> tuple[float, float]:
    """(n, ξ) of the first Hopf point of Mackey–Glass at x* = 1 (β = 2γ): the linearisation
    λ = −γ + a e^{−λτ} with a = β(1 − n/2)/2 has λ = iξ when a = −sqrt(γ² + ξ²) and
    ξτ = π − arctan(ξ/γ) (bisection on ξ ∈ (0, π/τ))."""
    xi = brentq(lambda w: w * tau - (math.pi - math.atan(w / gamma)), 1e-12, math.pi / tau)
    a = -math.hypot(gamma, xi)
    return 2.0 * (1.0 - 2.0 * a / beta), xi


def hopf_to_hopf(mu: float) -> DelaySystem:
    """x' = g x − y − x r², y' = x + g y − y r² with g = μ(1 − μ): Hopf points at μ = 0 and 1
    (ξ = 1) joined by the orbits r² = μ(1 − μ), T = 2π."""
    g = mu * (1.0 - mu)

    def rhs(t, x, x_delayed):
        r2 = x[0] ** 2 + x[1] ** 2
        return np.array([g * x[0] - x[1] - x[0] * r2, x[0] + g * x[1] - x[1] * r2])
    return DelaySystem(name="hopf-to-hopf", state_names=("x", "y"), delays=(), rhs=rhs,
                       equilibrium=np.zeros(2))


def two_oscillators(mu: float, omega2: float = 0.37) -> DelaySystem:
    """z1' = (1 + i) z1 − |z1|² z1,  z2' = (μ + iω2) z2 − |z2|² z2 (real coordinates): the
    orbit |z1| = 1, z2 = 0 (T = 2π) has multipliers 1, e^{−4π} and e^{2π(μ ± iω2)} — a torus
    bifurcation at μ = 0 with the pair at e^{±2πiω2}."""
    def rhs(t, x, x_delayed):
        r1, r2 = x[0] ** 2 + x[1] ** 2, x[2] ** 2 + x[3] ** 2
        return np.array([x[0] - x[1] - x[0] * r1, x[0] + x[1] - x[1] * r1,
                         mu * x[2] - omega2 * x[3] - x[2] * r2, omega2 * x[2] + mu * x[3] - x[3] * r2])
    return DelaySystem(name="two-oscillators", state_names=("x1", "y1", "x2", "y2"), delays=(), rhs=rhs,
                       equilibrium=np.zeros(4))
