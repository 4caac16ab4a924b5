"""Users' own delay models in a few lines.

    import sympy
    from models.user import define_model
    from models.delay import t, Memory

    x, v = sympy.Function("x"), sympy.Function("v")
    a, b = sympy.symbols("a b", positive=True)
    model = define_model("b25", states=[x, v],
                         rhs=[v(t), -a * v(t) - b * x(t - 1)],        # (B.26)
                         values={"a": 0.5, "b": 0.8})
    model.characteristic()      # ∝ (ω² + aω)e^ω + b   (B.28)

Parameters are the free symbols of the right-hand sides; ``values`` gives each a default.
Delays may be numbers or parameters; ``Memory(g, tau_m, tau_r)`` is an exponential kernel.
The equilibrium (default x = 0; solved for by sympy when x = 0 is none and no
``equilibrium`` is given; it may be an expression of the parameters) is checked to satisfy
rhs(x*) = 0 whenever the model is linearised.  Neutral terms (derivatives of delayed states)
are refused.
"""
from __future__ import annotations

import math
from typing import Mapping, Sequence

import sympy

from models.base import Model, Parameter
from models.delay import DelayEquations, t


class UserModel(Model):
    """A model made by :func:`define_model`."""

    #: the equations of the class :func:`define_model` built (so that the class alone, as
    #: registered under the ``motility.models`` entry point, makes the model)
    defined_equations: DelayEquations | None = None

    def __init__(self, equations: DelayEquations | None = None, **overrides):
        self.equations = equations if equations is not None else type(self).defined_equations
        if self.equations is None:
            raise ValueError(f"{type(self).__name__}: no equations (build models with define_model)")
        super().__init__(**overrides)

    def with_values(self, **values) -> "UserModel":
        return type(self)(self.equations, **{**self.values, **values})

    def characteristic(self):
        return self.equations.characteristic(self.values, name=f"{self.name} (generated)",
                                             time_unit=lambda v: self.time_unit)

    def rhs(self):
        return self.equations.delay_system(self.values, name=self.name, time_unit=self.time_unit)

    #: the default end time of :meth:`simulate`, in the model's time unit
    t_end_default: float = 200.0
    time_dimension = "1"

    def simulate(self, t_end: float | None = None, *, perturbation: float = 0.01, rtol: float = 1e-8):
        """Run the nonlinear equations from the equilibrium with its first state displaced by
        ``perturbation`` (constant history; memory kernels start at their equilibrium values).

        The first state is analysed (:func:`continuation.dde.limit_cycle.analyse_time_series`
        about its equilibrium value).  ``t_end`` is in the model's time unit.
        """
        import numpy as np

        from continuation.dde import solve_dde
        from continuation.dde.limit_cycle import analyse_time_series
        from continuation.dde.simulation import Simulation
        t_end = self.t_end_default if t_end is None else float(t_end)
        if not (t_end > 0 and math.isfinite(t_end)):
            raise ValueError(f"t_end must be a finite number > 0; got {t_end}")
        system = self.rhs()
        history = np.array(system.equilibrium, dtype=float)
        history[0] += perturbation
        result = solve_dde(system, history, (0.0, t_end), rtol=rtol, atol=1e-10, on_failure="raise")
        times = np.linspace(0.0, t_end, int(20 * t_end) + 1)
        observable = result.sample(times)[:, 0]
        analysis = analyse_time_series(times, observable, equilibrium=float(system.equilibrium[0]))
        name = self.equations.state_names[0]
        return Simulation(model=self.name, t=times, observable=observable, observable_name=name,
                          analysis=analysis, time_unit=self.time_unit,
                          units=f"model time ({self.time_unit:g} s each)", parameters=dict(self.values),
                          stepper={"method": "DP5", "rtol": rtol, "steps": result.n_accepted,
                                   "nfev": result.nfev})

    def derivation_checks(self):
        from continuation.records import DerivationCheck
        residual = self.equations.check_equilibrium()
        return [DerivationCheck("equilibrium", "rhs(x*) = 0", all(r == 0 for r in residual),
                                detail=f"residuals {residual}")]


def define_model(name: str, states: Sequence, rhs: Sequence[sympy.Expr], values: Mapping[str, float],
                 *, equilibrium: Mapping[str, float] | None = None, time_unit: float = 1.0,
                 ranges: Mapping[str, tuple[float, float]] | None = None,
                 description: str = "user-defined delay model") -> UserModel:
    """A :class:`Model` from sympy right-hand sides ``x_i' = rhs_i`` (see the module docstring)."""
    symbols = sorted({s for e in rhs for s in sympy.sympify(e).free_symbols} - {t}, key=lambda s: s.name)
    missing = [s.name for s in symbols if s.name not in values]
    if missing:
        raise ValueError(f"values: no default for parameter(s) {', '.join(missing)}")
    extra = set(values) - {s.name for s in symbols}
    if extra:
        raise ValueError(f"values: {', '.join(sorted(extra))} do not appear in the equations")
    ranges = dict(ranges or {})
    params = tuple(Parameter(s.name, "1", float(values[s.name]), *ranges.get(s.name, (-math.inf, math.inf)),
                             description="user parameter") for s in symbols)
    equations = DelayEquations(states=list(states), rhs=list(rhs), parameters=symbols,
                               equilibrium=dict(equilibrium or {}))
    if equilibrium is None and any(r != 0 for r in equations.check_equilibrium()):
        # x = 0 is no equilibrium: linearise about the one the equations have (or refuse)
        equations = DelayEquations(states=list(states), rhs=list(rhs), parameters=symbols,
                                   equilibrium=equations.solve_equilibrium())
    equations.require_equilibrium(values)
    cls = type(f"UserModel_{name}", (UserModel,), {"name": name, "description": description,
                                                   "reference": "user", "parameters": params,
                                                   "time_unit": time_unit,
                                                   "defined_equations": equations})
    return cls(equations)
