"""Data for Figs. 2.2 and 2.3: s_v(S, t) of 17 material points and the exit curve t*(S)."""
from __future__ import annotations

import numpy as np

from models.growth.examples import (example1_s_v, example1_t_star, example2_s_v,
                                    example2_t_star, example_parameters, example_profile)
from models.growth.kinematics import simulate_tip_growth

__all__ = ["figure_data_2_2", "figure_data_2_3", "example_field"]


def example_field(example: int, t_end: float = 60.0, quick: bool = False, points: int = 17,
                  **overrides) -> dict:
    """s_v(S_i, t) for ``points`` material points (scheme (2.31); closed form too for 1-2)."""
    pr = {**example_parameters(example), **overrides}
    prof = example_profile(example, pr["k"], pr["ell_g"], pr.get("ell_1"), pr.get("k_1"))
    h = 0.1 if quick else 0.01
    nodes = (points - 1) * (25 if quick else 125) + 1
    t_out = np.linspace(0.0, t_end, 61 if quick else 241)
    sol = simulate_tip_growth(prof, pr["ell_0"], t_end, h, nodes=nodes, t_out=t_out)
    pick = np.linspace(0, nodes - 1, points).astype(int)
    out = {"example": example, "params": pr, "profile": prof.name, "S": sol.S[pick],
           "t": sol.t_out, "s_v": sol.s_v[:, pick], "t_star": sol.t_star[pick],
           "ell_v": sol.ell_v[:: max(1, len(sol.t) // 600)],
           "t_ell": sol.t[:: max(1, len(sol.t) // 600)], "h": h}
    if example in (1, 2):
        args = ((pr["ell_0"], pr["ell_g"], pr["k"]) if example == 1 else
                (pr["ell_0"], pr["ell_g"], pr["ell_1"], pr["k"], pr["k_1"]))
        s_fn, t_fn = (example1_s_v, example1_t_star) if example == 1 else (example2_s_v, example2_t_star)
        out["s_v_closed"] = s_fn(out["S"][None, :], out["t"][:, None], *args)
        out["t_star_closed"] = t_fn(out["S"], *args)
    return out


def figure_data_2_2(quick: bool = False) -> dict:
    """Fig. 2.2 (a)-(d): Examples 1-4 with ℓ_0 = 1, ℓ_g = 3, ℓ_1 = 2 cm, k_1 = 0.05, k = 1/12 h⁻¹."""
    return {panel: example_field(ex, quick=quick) for panel, ex in zip("abcd", (1, 2, 3, 4))}


def figure_data_2_3(quick: bool = False) -> dict:
    """Fig. 2.3: Example 5 with ℓ_0 = 0.9, ℓ_g = 3 cm, k = 0.05 h⁻¹."""
    return example_field(5, t_end=80.0, quick=quick)
