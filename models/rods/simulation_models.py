"""Time-stepper entry points of the rod models (``motility simulate``), and the two models that
exist only as nonlinear simulations: ``rod-3d`` (reduced 3D rod (3.20)-(3.21) with the
endogenous oscillator α, τe) and ``shoot`` (the growing shoot (3.16)).

Defaults: rod-gravi planar at ℓ = 0.91 ℓc (Fig. 3.3c-d); rod-pg in 3D at ℓ = 6.59 cm from a
near-planar start (Fig. 3.5); rod-3d at ℓ = 6.565 cm with α = 0.3 (Fig. 3.8); shoot with the
parameters of Fig. 3.9.
"""
from __future__ import annotations

import math

import numpy as np

from continuation.dde.simulation import Simulation
from models.base import Model, Parameter
from models.rods import parameters as P
from models.rods.common import RodModel

MINUTE, HOUR, DAY = 60.0, 3600.0, 86400.0

#: how the engine's plots (continuation.plotting.simulation_figure) draw a rod: centimetres,
#: the thesis' directors e1, e2 (up), e3
ROD_DRAWING = {"length_unit": ("cm", 100.0), "axis_names": ("e1", "e2", "e3")}


def _tip_orbit(tip) -> dict:
    """The tip's projection on the (e1, e3) plane, in cm, for the orbit panel."""
    return {"x": 100.0 * tip[:, 0], "y": 100.0 * tip[:, 2], "xlabel": "tip e1 (cm)", "ylabel": "tip e3 (cm)"}


PHYSICAL = ("tau_g", "tau_r", "tau_m", "beta", "r", "E", "rho", "g")
PHYSICAL_PG = PHYSICAL + ("tau_rp", "tau_mp", "eta")


def planar_simulation(model: RodModel, t_end: float | None) -> Simulation:
    """rod-gravi: the planar quasi-static rod (3.22)-(3.24) from a small uniform curvature."""
    from models.rods.simulate_planar import simulate_planar_rod
    t_end = 40 * HOUR if t_end is None else t_end
    ell_over = model.values["ell"] / model.ell_c
    run = simulate_planar_rod(ell_over, t_end, **{k: model.values[k] for k in PHYSICAL})
    return Simulation(model=model.name, t=run.t, observable=run.tip_angle, observable_name="tip angle θ(ℓ) (rad)",
                      analysis=run.analysis, time_unit=1.0, units="s", parameters=dict(model.values),
                      extra={**ROD_DRAWING, "tip_x": run.tip_x.tolist(), "shapes": run.last_period_shapes(9, 0.5),
                             "phase": {"x": run.tip_angle, "y": np.gradient(run.tip_angle, run.t / MINUTE),
                                       "xlabel": "tip angle θ(ℓ) (rad)", "ylabel": "dθ(ℓ)/dt (rad/min)"}},
                      stepper={"steps": run.result.n_accepted, "nfev": run.result.nfev})


def rod3d_simulation(model: Model, t_end: float | None, names, **extra) -> Simulation:
    """3D quasi-static rod (3.20)-(3.21) from a near-planar start; orbit classified on (e1, e3).

    Default t_end 300 h: 30 cm of tip path near ℓ* takes a few hundred hours to go circular."""
    from models.rods.simulate3d import simulate_rod3d
    t_end = 300 * HOUR if t_end is None else t_end
    # near-pendular start: an elliptic swirl with axis ratio 0.1 (a planar start stays planar by
    # symmetry), turning at the linear flutter period 2πτr/ξ, ξ tan ξ = τr/τm (separated modes, B.51)
    run = simulate_rod3d(model.values["ell"], t_end, perturbation=(0.01, 0.001), swirl_period=_flutter_period(model),
                         **{k: model.values[k] for k in names}, **extra)
    return Simulation(model=model.name, t=run.t, observable=run.tip[:, 0], observable_name="tip · e1 (m)",
                      analysis=run.analysis, time_unit=1.0, units="s", parameters={**model.values, **extra},
                      extra={**ROD_DRAWING, "orbit": _tip_orbit(run.tip), "max_twist": run.max_twist,
                             "tip": run.tip, "shapes": run.last_period_shapes()},
                      stepper={"steps": run.result.n_accepted, "nfev": run.result.nfev})


def _flutter_period(model) -> float:
    from scipy.optimize import brentq
    ratio = model.values["tau_r"] / model.values["tau_m"]
    xi = brentq(lambda x: x * math.tan(x) - ratio, 1e-9, math.pi / 2 - 1e-9)
    return 2 * math.pi * model.values["tau_r"] / xi


class Rod3D(Model):
    """Reduced nonlinear 3D rod with gravitropism, proprioception and an endogenous oscillator."""

    name = "rod-3d"
    description = "reduced nonlinear 3D rod (3.20)-(3.21) with endogenous oscillator α, τe (simulation only)"
    reference = "thesis Sections 3.3.3-3.3.4, Figs. 3.5, 3.8"
    parameters = (
        Parameter("ell", "m", 0.06565, 0.0, math.inf, "shoot length", "ℓ", low_open=True),
        P.TAU_G, P.TAU_R, P.TAU_M, P.TAU_RP, P.TAU_MP, P.BETA, P.ETA, P.RADIUS, P.YOUNG, P.DENSITY, P.GRAVITY,
        Parameter("alpha", "1", 0.3, 0.0, math.inf, "endogenous sensitivity", "α"),
        Parameter("tau_e", "s", 20 * MINUTE, 0.0, math.inf, "endogenous period", "τe", low_open=True),
    )
    aliases = (P.ell_alias(),)

    def simulate(self, t_end: float | None = None) -> Simulation:
        return rod3d_simulation(self, t_end, PHYSICAL_PG + ("alpha", "tau_e"))


class Shoot(Model):
    """The growing shoot (3.16): tip growth, lignification, statolith dynamics."""

    name = "shoot"
    description = "growing shoot (3.16): tip growth, lignification, statoliths (simulation only)"
    reference = "thesis Section 3.4, appendix B.3, Fig. 3.9"
    parameters = (
        Parameter("ell_0", "m", 0.068, 0.0, math.inf, "initial length", "ℓ0", low_open=True),
        Parameter("ell_g", "m", 0.07, 0.0, math.inf, "growth zone", "ℓg", low_open=True),
        Parameter("alpha", "1", 0.2, 0.0, math.inf, "endogenous sensitivity", "α"),
        Parameter("tau_e", "s", 24 * MINUTE, 0.0, math.inf, "endogenous period", "τe", low_open=True),
        Parameter("tau_g", "s", 40 * HOUR, 0.0, math.inf, "growth time", "τg", low_open=True),
        Parameter("tau_a", "s", 2 * MINUTE, 0.0, math.inf, "statolith avalanche time", "τa", low_open=True),
        Parameter("tau_ell", "s", 6 * DAY, 0.0, math.inf, "lignification time", "τℓ", low_open=True),
        Parameter("stiffening", "1", 200.0, 1.0, math.inf, "E1/E0", "E1/E0"),
    )

    def simulate(self, t_end: float | None = None) -> Simulation:
        from models.rods.shoot import simulate_shoot
        run = simulate_shoot(40 * HOUR if t_end is None else t_end, **self.values)
        from continuation.dde.limit_cycle import analyse_time_series
        analysis = analyse_time_series(run.t, run.tip[:, 0] - np.mean(run.tip[:, 0]))
        return Simulation(model=self.name, t=run.t, observable=run.tip[:, 0], observable_name="tip · e1 (m)",
                          analysis=analysis, time_unit=1.0, units="s", parameters=dict(self.values),
                          extra={**ROD_DRAWING, "orbit": _tip_orbit(run.tip), "tip": run.tip,
                                 "shapes": run.shapes_over_run(12)},
                          measurements={"window_centres_s": run.window_centres.tolist(),
                                        "window_periods_s": run.window_periods.tolist(),
                                        "length_start_m": float(run.length[0]),
                                        "length_end_m": float(run.length[-1])},
                          stepper={"steps": run.result.n_accepted})
