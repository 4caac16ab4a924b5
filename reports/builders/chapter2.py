"""Figs. 2.2 and 2.3 (tip growth, thesis section 2.4) and the numbers of Examples 1, 2 and 5.

The field s_v(S, t) of 17 material points is computed by the scheme (2.31)
(:func:`models.growth.kinematics.simulate_tip_growth`) and compared with the closed forms
(2.36), (2.46) (Examples 1-2) and with ℓ_v(t) from the length equation (2.29) (all examples).

The 17 material points are nodes of the material grid (:func:`models.growth.figures.grid_nodes`).
"""
from __future__ import annotations

import numpy as np


from reports.builders.chapter1 import json_ready
from reports.registry import Computed, figure, value

from models.growth.figures import example_field as _example_field, grid_nodes as _grid_nodes


def _panel(ax, d, title):
    import matplotlib.pyplot as plt
    t = np.asarray(d["t"])
    s_v = np.asarray(d["s_v"], dtype=float)
    colours = plt.cm.viridis(np.linspace(0, 0.9, s_v.shape[1]))
    for i in range(s_v.shape[1]):
        ax.plot(t, s_v[:, i], color=colours[i], lw=1.0)
    if "s_v_closed" in d:
        closed = np.asarray(d["s_v_closed"], dtype=float)
        for i in range(closed.shape[1]):
            ax.plot(t, closed[:, i], ":", color="C3", lw=0.9, label="closed form" if i == 0 else None)
    ex_t = np.asarray(d["exit_t"], dtype=float)
    ax.plot(ex_t, np.asarray(d["exit_s_v"], dtype=float), "k-", lw=1.6, label="exit curve t*(S)")
    ax.plot(t, np.asarray(d["ell_v_ode"]), "--", color="0.5", lw=0.8, label="ℓv from (2.29)")
    ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("t (h)")
    ax.set_ylabel("s_v (cm)")
    ax.set_title(title, fontsize=8)
    ax.legend(fontsize=6, loc="upper left")


PANEL_TITLES = {"a": "(a) F = k", "b": "(b) F = k + (k1 − k) H(ζ − (ℓg − ℓ1))",
                "c": "(c) F = 2kζ/ℓg", "d": "(d) F = k(1 − cos 2πζ/ℓg)"}


def fig2_2_plot(data):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(8.0, 6.0))
    for ax, panel in zip(axes.ravel(), "abcd"):
        _panel(ax, data[panel], PANEL_TITLES[panel])
    fig.tight_layout()
    return fig


@figure("fig2_2", "Virtual arc length s_v(S, t) of 17 material points, Examples 1-4",
        "s_v(S, t) of 17 equally spaced material points for the growth functions (2.25) of Examples 1-4: "
        "(a) F = k, (b) piecewise constant k, k1, (c) linear, (d) 1 − cos; ℓ0 = 1 cm, ℓg = 3 cm, ℓ1 = 2 cm, "
        "k1 = 0.05 h⁻¹, k = 1/12 h⁻¹ (the caption's k ≃ 0.083). Black: the exit curve (t*(S), s_v(S, t*(S))), "
        "after which a point stops growing.", fig2_2_plot,
        method="explicit scheme (2.31) on a material grid (uniform half + geometric refinement at the tip), "
               "h = 0.05 h (quick) / 0.01 h; second routes: closed forms (2.36) and (2.46) for (a), (b) (dotted), "
               "and ℓv(t) from the length equation (2.29) integrated by DOP853 (grey dashed) for all panels; "
               "largest differences are recorded in the data", cost=2.5)
def fig2_2(quick: bool) -> dict:
    return json_ready({panel: _example_field(ex, 60.0, quick) for panel, ex in zip("abcd", (1, 2, 3, 4))})


def fig2_3_plot(data):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    _panel(ax, data, "F = (2k/ℓg)[1 − cos(2πζ/ℓg)] ζ, ℓ0 = 0.9 cm, ℓg = 3 cm, k = 0.05 h⁻¹")
    fig.tight_layout()
    return fig


@figure("fig2_3", "Virtual arc length s_v(S, t) of 17 material points, Example 5",
        "s_v(S, t) of 17 equally spaced material points for F(ζ) = (2k/ℓg)[1 − cos(2πζ/ℓg)]ζ, ℓ0 = 0.9 cm, "
        "ℓg = 3 cm, k = 0.05 h⁻¹; black: the exit curve t*(S).", fig2_3_plot,
        method="explicit scheme (2.31), h = 0.05 h (quick) / 0.01 h; second route: ℓv(t) from (2.29) "
               "(DOP853), whose slope after t*(0) is ℓg k (2.49)")
def fig2_3(quick: bool) -> dict:
    return json_ready(_example_field(5, 80.0, quick))


# -- published values ---------------------------------------------------------------------
def _late_slope(example: int, t0: float, t1: float, quick: bool):
    """(slope of ℓ_v by the scheme (2.31) on [t0, t1], the same from the length equation (2.29))."""
    from models.growth.examples import example_parameters, example_profile
    from models.growth.kinematics import length_ode, simulate_tip_growth
    pr = example_parameters(example)
    prof = example_profile(example, pr["k"], pr["ell_g"], pr.get("ell_1"), pr.get("k_1"))
    h = 0.05 if quick else 0.01
    sol = simulate_tip_growth(prof, pr["ell_0"], t1, h, nodes=_grid_nodes(quick), t_out=[t1])
    i0 = int(round(t0 / h))
    scheme = (sol.ell_v[-1] - sol.ell_v[i0]) / (sol.t[-1] - sol.t[i0])
    ode = length_ode(prof, pr["ell_0"], np.array([0.0, t0, t1]))
    return float(scheme), float((ode[2] - ode[1]) / (t1 - t0))


@value("ch2_ex5_growth_rate", "Example 5: growth rate dℓv/dt after t*(0) (ℓ0 = 0.9 cm, ℓg = 3 cm, k = 0.05 h⁻¹)",
       "0.15", "cm/h", "(2.49): ℓv = ℓ0 + ℓg k t", source="closed_form",
       figure="fig2_3")
def ch2_ex5_growth_rate(quick: bool) -> Computed:
    scheme, ode = _late_slope(5, 60.0, 80.0, quick)
    return Computed(scheme, "slope of ℓv(t) computed by the scheme (2.31) on t ∈ [60, 80] h", ode,
                    "slope of ℓv(t) from the length equation (2.29) on the same interval",
                    note="closed form ℓg k of (2.49) evaluated (3 cm × 0.05 h⁻¹); the thesis prints the formula")


@value("ch2_ex2_growth_rate", "Example 2: growth rate dℓv/dt after t*(0) (Fig. 2.2b parameters)",
       "0.1833", "cm/h", "(2.45): (ℓg − ℓ1)k + ℓ1 k1", source="closed_form",
       figure="fig2_2")
def ch2_ex2_growth_rate(quick: bool) -> Computed:
    scheme, ode = _late_slope(2, 40.0, 60.0, quick)
    return Computed(scheme, "slope of ℓv(t) by the scheme (2.31) on t ∈ [40, 60] h", ode,
                    "slope from the length equation (2.29)",
                    note="(2.45) evaluated with k = 1/12 h⁻¹ (caption: k ≃ 0.083): 1/12 + 2·0.05 = 0.18333…")


@value("ch2_ex1_t_star_0", "Example 1: time t*(0) at which the base S = 0 leaves the growth zone (Fig. 2.2a)",
       "13.18", "h", "(2.33): t*(S) = (1/k) ln(ℓg/(ℓ0 − S))",
       source="closed_form", figure="fig2_2")
def ch2_ex1_t_star_0(quick: bool) -> Computed:
    from scipy.optimize import brentq

    from models.growth.examples import example_parameters, example_profile
    from models.growth.kinematics import length_ode, simulate_tip_growth
    pr = example_parameters(1)
    prof = example_profile(1, pr["k"], pr["ell_g"])
    ode_root = brentq(lambda t: length_ode(prof, pr["ell_0"], np.array([0.0, t]))[-1] - pr["ell_g"],
                      1.0, 30.0, xtol=1e-10)
    h = 0.05 if quick else 0.01
    sol = simulate_tip_growth(prof, pr["ell_0"], 20.0, h, nodes=_grid_nodes(quick), t_out=[20.0])
    j = int(np.searchsorted(sol.ell_v, pr["ell_g"]))
    scheme = sol.t[j - 1] + h * (pr["ell_g"] - sol.ell_v[j - 1]) / (sol.ell_v[j] - sol.ell_v[j - 1])
    return Computed(float(ode_root), "root of ℓv(t) = ℓg with ℓv from the length equation (2.29) (DOP853 + Brent)",
                    float(scheme), "crossing ℓv = ℓg of the scheme (2.31), linear interpolation between steps",
                    note="(2.33) at S = 0 evaluated with k = 1/12 h⁻¹: 12 ln 3 = 13.183 h "
                         "(with k = 0.083 exactly it would be 13.24 h)")
