"""Data for Figs. 2.2 and 2.3: s_v(S, t) of 17 material points and the exit curve t*(S)."""
from __future__ import annotations

import numpy as np

from continuation.errors import NumericalFailure

__all__ = ["figure_data_2_2", "figure_data_2_3", "example_field", "grid_nodes"]

POINTS = 17


def grid_nodes(quick: bool) -> int:
    """Node count whose uniform half (nodes // 2 points) holds S_i = iℓ_0/16, i = 0..16."""
    m = 64 if quick else 128
    return 2 * (16 * m + 1)


def example_field(example: int, t_end: float = 60.0, quick: bool = False) -> dict:
    """s_v(S_i, t) of 17 material points by the scheme (2.31), the exit curve t*(S), ℓ_v from the
    length equation (2.29), and for Examples 1-2 the closed forms (2.36), (2.46)."""
    from models.growth.examples import (example1_s_v, example1_t_star, example2_s_v, example2_t_star,
                                        example_parameters, example_profile)
    from models.growth.kinematics import length_ode, simulate_tip_growth
    pr = example_parameters(example)
    prof = example_profile(example, pr["k"], pr["ell_g"], pr.get("ell_1"), pr.get("k_1"))
    h = 0.05 if quick else 0.01
    t_out = np.linspace(0.0, t_end, 121 if quick else 481)
    sol = simulate_tip_growth(prof, pr["ell_0"], t_end, h, nodes=grid_nodes(quick), t_out=t_out)
    targets = np.linspace(0.0, pr["ell_0"], POINTS)
    pick = np.array([int(np.argmin(np.abs(sol.S - s))) for s in targets])
    if np.max(np.abs(sol.S[pick] - targets)) > 1e-12 * pr["ell_0"]:
        raise NumericalFailure("the 17 material points are not nodes of the material grid; change _grid_nodes")
    # the exit curve: (t*(S), s_v(S, t*(S))) = (t*, ℓ_v(t*) − ℓ_g) over every node that exits
    exits = np.isfinite(sol.t_star) & (sol.t_star > 0)
    t_exit = np.unique(sol.t_star[exits])
    ell_v_out = sol.s_v[:, -1]
    out = {"example": example, "params": pr, "profile": prof.name, "h": h, "S": sol.S[pick],
           "t": sol.t_out, "s_v": sol.s_v[:, pick], "t_star": sol.t_star[pick],
           "exit_t": t_exit, "exit_s_v": np.interp(t_exit, sol.t, sol.ell_v) - pr["ell_g"],
           "ell_v_ode": length_ode(prof, pr["ell_0"], sol.t_out)}
    out["ell_v_ode_max_difference"] = float(np.max(np.abs(out["ell_v_ode"] - ell_v_out)))
    if example in (1, 2):
        args = ((pr["ell_0"], pr["ell_g"], pr["k"]) if example == 1 else
                (pr["ell_0"], pr["ell_g"], pr["ell_1"], pr["k"], pr["k_1"]))
        s_fn, t_fn = (example1_s_v, example1_t_star) if example == 1 else (example2_s_v, example2_t_star)
        out["s_v_closed"] = s_fn(out["S"][None, :], out["t"][:, None], *args)
        out["t_star_closed"] = t_fn(out["S"], *args)
        out["closed_form_max_difference"] = float(np.nanmax(np.abs(out["s_v_closed"] - out["s_v"])))
    return out




def figure_data_2_2(quick: bool = False) -> dict:
    """Fig. 2.2 (a)-(d): Examples 1-4 with ℓ_0 = 1, ℓ_g = 3, ℓ_1 = 2 cm, k_1 = 0.05, k = 1/12 h⁻¹."""
    return {panel: example_field(ex, quick=quick) for panel, ex in zip("abcd", (1, 2, 3, 4))}


def figure_data_2_3(quick: bool = False) -> dict:
    """Fig. 2.3: Example 5 with ℓ_0 = 0.9, ℓ_g = 3 cm, k = 0.05 h⁻¹."""
    return example_field(5, t_end=80.0, quick=quick)
