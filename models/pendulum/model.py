"""The gravitropic spring-pendulum (thesis section 3.1) and its discrete-delay variant.

Physical model (3.1)-(3.3): a bar of length ℓ under a distributed load q, a torsional spring
of stiffness B with rest angle θ0, and the rest-angle law with delay τr and memory τm,

    B(θ − θ0) = ½ q ℓ² sin θ,      θ0' = −(β/τg) Memory(sin θ, τm, τr).

Differentiating the balance gives (3.5); in the dimensionless variables (3.8)
y = qℓ²/(2B), τ1 = τr/τm, τ2 = τr²/(τg τm), time unit τr, the model is

    θ'(1 − y cos θ) = −(β τ2/τ1) Memory(sin θ, 1/τ1, 1)                (3.5), scaled

whose characteristic equation is (3.11): (1 − y)(ω² + τ1 ω) e^{ω} + β τ2 = 0.

The discrete-delay variant (3.12): θ'(1 − y cos θ) = −(β/τg) sin θ(t − τr), dimensionless
θ'(1 − y cos θ) = −(β τ2/τ1) sin θ(t − 1).
"""
from __future__ import annotations

import math
from functools import cache
from typing import TYPE_CHECKING, Mapping

from models.base import Model, Parameter
from models.derived import Derivation

if TYPE_CHECKING:
    from models.delay import DelayEquations

#: the dimensionless parameters of (3.8) and their sympy assumptions: the equations are
#: symbolic in them, and a derivation kept on disk is found from these names without sympy
SYMBOLS = ("y", "tau1", "tau2", "beta")
ASSUMPTIONS = (("positive", True),)

MINUTE, HOUR = 60.0, 3600.0

DIMENSIONLESS = (
    Parameter("y", "1", 0.9, 0.0, 1.0, "loading parameter q ℓ²/(2B) = (ℓ/ℓc)² (3.8)", "y",
              high_open=True),
    Parameter("tau1", "1", 1.0, 0.0, math.inf, "τr/τm (3.8)", "τ1", low_open=True),
    Parameter("tau2", "1", 0.01, 0.0, math.inf, "τr²/(τg τm) (3.8)", "τ2", low_open=True),
    Parameter("beta", "1", 0.8, 0.0, math.inf, "gravitropic sensitivity", "β"),
)

#: τ1 of the distributed-memory pendulum, whose certificates hold for τ1 ≤ 50 only: in (3.11)
#: the factor ω² + τ1 ω vanishes at ω = −τ1, so Pontryagin's strip for Δ(iβ) must reach
#: |Im β| > τ1, where e^{|Im β|} leaves double precision's range near 700 and the strip
#: height search (up to 60) ends first.
TAU1_CERTIFIED = Parameter("tau1", "1", 1.0, 0.0, 50.0,
                           "τr/τm (3.8); at most 50: above, the stability certificate of (3.11) "
                           "needs a Pontryagin strip higher than τ1 (ω + τ1 vanishes at ω = −τ1), "
                           "beyond what it resolves", "τ1", low_open=True)

#: physical parameters (3.1)-(3.3); give (q, ell, B) together to set y
PHYSICAL = (
    Parameter("q", "1", 7.70e-3, 0.0, math.inf, "distributed load, N/m", "q", low_open=True),
    Parameter("ell", "m", 0.07, 0.0, math.inf, "pendulum length", "ℓ", low_open=True),
    Parameter("B", "1", 2e-5, 0.0, math.inf, "torsional spring stiffness, N m", "B", low_open=True),
    Parameter("tau_g", "s", 20 * HOUR, 0.0, math.inf, "growth time", "τg", low_open=True),
    Parameter("tau_r", "s", 12 * MINUTE, 0.0, math.inf, "gravitropic delay", "τr", low_open=True),
    Parameter("tau_m", "s", 12 * MINUTE, 0.0, math.inf, "gravitropic memory", "τm", low_open=True),
    Parameter("ell_over_ell_c", "1", math.sqrt(0.9), 0.0, 1.0, "ℓ/ℓc with ℓc = sqrt(2B/q) (3.4)",
              "ℓ/ℓc", high_open=True),
)


class _PendulumBase(Model):
    """Shared parameter handling: dimensionless (y, τ1, τ2, β) or physical values."""

    parameters = DIMENSIONLESS
    default_hopf_parameter = "y"
    search_box = default_box = (-6.0, 1.0, 0.0, 40.0)
    time_dimension = "1"

    def resolve(self, overrides: Mapping[str, str | float]) -> dict[str, float]:
        physical = {p.name: p for p in PHYSICAL}
        given_physical = {k: physical[k].parse(v) for k, v in overrides.items() if k in physical}
        rest = {k: v for k, v in overrides.items() if k not in physical}
        values = super().resolve(rest)
        self.tau_r = given_physical.get("tau_r", physical["tau_r"].default)
        times = {"tau_g", "tau_r", "tau_m"} & set(given_physical)
        if times:
            if {"tau1", "tau2"} & set(rest):
                raise ValueError("tau1/tau2: give either tau1, tau2 or the times tau_g, tau_r, tau_m, not both")
            t_g = given_physical.get("tau_g", physical["tau_g"].default)
            t_m = given_physical.get("tau_m", physical["tau_m"].default)
            values["tau1"] = self.parameter_map["tau1"].validate(self.tau_r / t_m)
            values["tau2"] = self.tau_r ** 2 / (t_g * t_m)
        loads = {"q", "ell", "B"} & set(given_physical)
        if loads or "ell_over_ell_c" in given_physical:
            if "y" in rest:
                raise ValueError("y: give either y or the physical q, ell, B (or ell_over_ell_c), not both")
            if "ell_over_ell_c" in given_physical:
                values["y"] = given_physical["ell_over_ell_c"] ** 2
            else:
                missing = {"q", "ell", "B"} - loads
                if missing:
                    raise ValueError(f"{sorted(missing)[0]}: to set y from physical parameters give "
                                     f"q, ell and B together (missing {', '.join(sorted(missing))})")
                values["y"] = DIMENSIONLESS[0].validate(
                    given_physical["q"] * given_physical["ell"] ** 2 / (2 * given_physical["B"]))
        return values

    def describe_parameters(self) -> list[dict]:
        rows = super().describe_parameters()
        for p in PHYSICAL:
            rows.append({"name": p.name, "symbol": p.symbol, "unit": p.unit, "default": p.default,
                         "range": p.range_text, "description": p.description + " (physical)"})
        return rows

    def _time_unit(self, values) -> float:
        return self.tau_r


def _simulate(model, t_end, history_theta, memory0, rtol):
    """Constant history θ = ``history_theta`` for t ≤ 0 (Fig. 3.1c); θ(t) analysed."""
    import numpy as np

    from continuation.dde import solve_dde
    from continuation.dde.limit_cycle import analyse_time_series
    from continuation.dde.simulation import Simulation
    system = model.rhs()
    history = np.array([history_theta] + [memory0] * (system.dimension - 1))
    result = solve_dde(system, history, (0.0, t_end), rtol=rtol, atol=1e-10, on_failure="raise")
    t = np.linspace(0.0, t_end, int(20 * t_end) + 1)
    theta = result.sample(t)[:, 0]
    analysis = analyse_time_series(t, theta, solution=result.solution, component=0)
    phase = {"x": theta, "y": np.gradient(theta, t), "xlabel": "θ (rad)",
             "ylabel": "dθ/dt̂ (centred differences)"}
    return Simulation(model=model.name, t=t, observable=theta, observable_name="θ (rad)", analysis=analysis,
                      extra={"phase": phase},
                      time_unit=model.tau_r, units="dimensionless (t/τr)", parameters=dict(model.values),
                      stepper={"method": "DP5", "rtol": rtol, "steps": result.n_accepted, "nfev": result.nfev})


class Pendulum(_PendulumBase):
    name = "pendulum"
    description = "gravitropic spring-pendulum with delay and exponential memory"
    reference = "thesis (3.1)-(3.11), Corollary B.2.15"
    parameters = (DIMENSIONLESS[0], TAU1_CERTIFIED, *DIMENSIONLESS[2:])

    @property
    def equations(self) -> DelayEquations:
        """(3.5) in dimensionless form (time unit τr): one state θ and one memory kernel.

        Symbolic in the parameters, so one object serves every instance: its derivations
        (characteristic function, stepper derivatives) are done once per process, and kept
        on disk (:data:`MEMORY`), so that :meth:`characteristic` and :meth:`rhs` in a fresh
        process need neither sympy nor a derivation."""
        return MEMORY.equations()

    def characteristic(self):
        return MEMORY.compiled().characteristic(self.values, name="pendulum (3.11)",
                                                time_unit=self._time_unit)

    def rhs(self):
        """(3.5) with its memory kernel as an auxiliary ODE (equivalent to (3.6))."""
        return MEMORY.compiled().delay_system(self.values, name=self.name, time_unit=self.tau_r)

    def simulate(self, t_end: float | None = None, *, history_theta: float = 0.01, rtol: float = 1e-8):
        """(3.5) from θ = ``history_theta`` for t ≤ 0.  The memory starts at 0, which is θ'(0) = 0:
        the same initial data as (3.6) with a constant history (Fig. 3.1c)."""
        return _simulate(self, 2000.0 if t_end is None else t_end, history_theta, 0.0, rtol)

    def derivation_checks(self):
        from models.pendulum.checks import pendulum_checks
        return pendulum_checks(self)


class PendulumDiscrete(_PendulumBase):
    name = "pendulum-discrete"
    description = "first-order discrete-delay spring-pendulum (τm → 0 limit)"
    reference = "thesis (3.12)-(3.13)"

    @property
    def equations(self) -> DelayEquations:
        """(3.12) in dimensionless form: θ'(1 − y cos θ) = −(β τ2/τ1) sin θ(t − 1) (one
        object for every instance, kept on disk as :data:`DISCRETE`, as for :class:`Pendulum`)."""
        return DISCRETE.equations()

    def characteristic(self):
        return DISCRETE.compiled().characteristic(self.values, name="pendulum-discrete (3.12)",
                                                  time_unit=self._time_unit)

    def rhs(self):
        return DISCRETE.compiled().delay_system(self.values, name=self.name, time_unit=self.tau_r)

    def simulate(self, t_end: float | None = None, *, history_theta: float = 0.01, rtol: float = 1e-8):
        """(3.12) from θ = ``history_theta`` for t ≤ 0."""
        return _simulate(self, 500.0 if t_end is None else t_end, history_theta, 0.0, rtol)

    def derivation_checks(self):
        from models.pendulum.checks import discrete_checks
        return discrete_checks(self)


def _symbols():
    """The dimensionless symbols (3.8) and the state θ."""
    import sympy
    return (*sympy.symbols(SYMBOLS, **dict(ASSUMPTIONS)), sympy.Function("theta"))


@cache
def _memory_equations() -> DelayEquations:
    import sympy

    from models.delay import DelayEquations, Memory, t
    y, tau1, tau2, beta, theta = _symbols()
    rhs = -(beta * tau2 / tau1) * Memory(sympy.sin(theta(t)), 1 / tau1, 1) / (1 - y * sympy.cos(theta(t)))
    return DelayEquations(states=[theta], rhs=[rhs], parameters=[y, tau1, tau2, beta])


@cache
def _discrete_equations() -> DelayEquations:
    import sympy

    from models.delay import DelayEquations, t
    y, tau1, tau2, beta, theta = _symbols()
    rhs = -(beta * tau2 / tau1) * sympy.sin(theta(t - 1)) / (1 - y * sympy.cos(theta(t)))
    return DelayEquations(states=[theta], rhs=[rhs], parameters=[y, tau1, tau2, beta])


#: (3.5) and (3.12), derived once per machine (:mod:`models.derived`)
MEMORY = Derivation("pendulum (3.5)", _memory_equations, __name__, SYMBOLS, ASSUMPTIONS)
DISCRETE = Derivation("pendulum-discrete (3.12)", _discrete_equations, __name__, SYMBOLS, ASSUMPTIONS)


def hopf_closed_form(tau1_value: float, tau2_value: float, beta_value: float) -> tuple[float, float]:
    """(3.10): (y*, ξ*) with ξ* the root of ξ = τ1 cot ξ in (0, π/2)."""
    from scipy.optimize import brentq
    xi = brentq(lambda x: x * math.sin(x) - tau1_value * math.cos(x), 1e-15, math.pi / 2)
    return 1 - beta_value * tau2_value / tau1_value * math.sin(xi) / xi, xi


def merger_closed_form(tau1_value: float, tau2_value: float, beta_value: float) -> float:
    """(B.40): the y above which (3.11) has no real roots."""
    w = math.sqrt(1 + (tau1_value / 2) ** 2) - (1 + tau1_value / 2)
    return 1 - beta_value * tau2_value * math.exp(-w) / (2 * w + tau1_value)


def discrete_hopf_closed_form(tau1_value: float, tau2_value: float, beta_value: float) -> float:
    """(3.13): y0* = 1 − (2/π)(τ2/τ1) β."""
    return 1 - 2 / math.pi * tau2_value / tau1_value * beta_value
