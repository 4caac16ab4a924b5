"""Certificate benchmarks: root counts for the pendulum (3.11) at y = y* + 1e-3, and ℓ1.

Targets: one certificate (Pontryagin, or argument principle in double precision) ≤ 50 ms.
Baseline: a naive argument principle (Δ'/Δ integrated by the trapezoidal rule on 20 000
uniform points of the same rectangle, no error control).  Ball arithmetic (python-flint) is
timed separately; so is the first Lyapunov coefficient (the normal form with the model's
symbolic multilinear forms vs finite-difference forms).  The delay systems are built once
(sympy's derivation and code generation are not timed: a model is compiled once and used
many times), so the Lyapunov cases time the normal-form computation alone.
"""
from __future__ import annotations

import functools
import math

import numpy as np
from scipy.optimize import brentq

try:
    from harness import Case
except ImportError:  # pragma: no cover - imported as benchmarks.bench_certificates
    from benchmarks.harness import Case

from continuation.certificates import count_unstable, pontryagin
from continuation.certificates.argument import rectangle
from continuation.equation.delay_system import DelaySystem
from continuation.normal_form import first_lyapunov, numerical_multilinear
from continuation.equation.quasipolynomial import QuasiPolynomial

TAU1, TAU2, BETA = 1.0, 0.01, 0.8
XI = brentq(lambda x: x - TAU1 / math.tan(x), 1e-9, math.pi / 2 - 1e-12, xtol=1e-16)
Y_STAR = 1 - BETA * TAU2 / TAU1 * math.sin(XI) / XI
Y = Y_STAR + 1e-3
QUASI = QuasiPolynomial({(2, 1): 1 - Y, (1, 1): TAU1 * (1 - Y), (0, 0): BETA * TAU2})


def naive_count(points: int = 20_000) -> int:
    R = QUASI.unstable_radius()
    box = rectangle(0.0, R, -R, R)
    z = np.concatenate([a + (b - a) * np.linspace(0, 1, points // 4, endpoint=False)
                        for a, b in zip(box[:-1], box[1:])] + [box[-1:]])
    ratio = QUASI.delay_form_derivative(z) / QUASI.delay_form(z)
    integral = np.sum(0.5 * (ratio[1:] + ratio[:-1]) * np.diff(z))
    return int(round((integral / (2j * math.pi)).real))


@functools.lru_cache(maxsize=None)
def pendulum_system(y: float) -> DelaySystem:
    """(3.5) with its memory as an auxiliary state, generated symbolically by models.pendulum.model."""
    from models.pendulum.model import Pendulum
    return Pendulum(y=y, tau1=TAU1, tau2=TAU2, beta=BETA).rhs()


def lyapunov_symbolic():
    return first_lyapunov(pendulum_system(Y_STAR), XI, parameter="y", value=Y_STAR,
                          system_at=pendulum_system, bracket=(Y_STAR - 1e-12, Y_STAR + 1e-12))


@functools.lru_cache(maxsize=None)
def _finite_difference_system() -> DelaySystem:
    base = pendulum_system(Y_STAR)
    forms = numerical_multilinear(base.rhs, np.zeros(2), (1.0,))
    return DelaySystem("fd", base.state_names, base.delays, base.rhs, base.equilibrium,
                       jacobians=forms.jacobians, second=forms.second, third=forms.third)


def lyapunov_numerical():
    return first_lyapunov(_finite_difference_system(), XI)


def _count(cert):
    return f"{cert.unstable_roots} unstable ({cert.method}, proof={cert.proof})"


def _ell(nf):
    low, high = nf.lyapunov_interval
    return f"l1 = {nf.lyapunov:.10g} in [{low:.10g}, {high:.10g}] {nf.criticality}"


CASES = [
    Case("certificate", "naive trapezoid 20k", naive_count, baseline=True,
         summary=lambda n: f"{n} unstable (no error control)"),
    Case("certificate", "pontryagin", lambda: pontryagin(QUASI), summary=_count, target=0.05),
    Case("certificate", "argument principle", lambda: count_unstable(quasi=QUASI), summary=_count,
         target=0.05),
    Case("certificate", "argument principle + ball", lambda: count_unstable(quasi=QUASI, exact=True),
         summary=_count),
    Case("lyapunov", "normal form, symbolic forms from models.pendulum.model", lyapunov_symbolic, baseline=True, summary=_ell),
    Case("lyapunov", "normal form, finite-difference forms", lyapunov_numerical, summary=_ell),
]
