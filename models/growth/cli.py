"""Plain functions behind ``motility simulate growth`` / ``motility derive growth``."""
from __future__ import annotations

import numpy as np

from continuation.records import to_jsonable
from continuation.validation import check_int, check_real
from models.growth.examples import (example1_ell_v, example2_ell_v, example_parameters,
                                    example_profile)
from models.growth.kinematics import length_ode, monotonicity_report, simulate_tip_growth

__all__ = ["simulate_growth", "derive"]

CM, HOUR = 0.01, 3600.0


def simulate_growth(example: int, t_end: float = 60 * HOUR, h: float = 0.05 * HOUR,
                    nodes: int = 2001, ell_0: float | None = None, ell_g: float | None = None,
                    ell_1: float | None = None, k: float | None = None,
                    k_1: float | None = None) -> dict:
    """Tip growth of Example 1-5 (thesis 2.4) by the scheme (2.31), summarised.

    Inputs are SI (m, s, 1/s); defaults are Figs. 2.2-2.3.  Returns ``t`` (s), ``ell_v`` (m),
    ``P`` (m) on ≤ 201 times, ``t_star_0`` (s, when the base leaves the growth zone),
    ``growth_rate_late`` (m/s, slope of ℓ_v after t*(0), law (2.30): ∫F), ``ell_v_ode_error``
    (scheme vs (2.29) solved as an ODE), ``ell_v_closed_error`` (Examples 1-2) and the
    monotonicity checks of Theorem 2.4.1.  Hour/centimetre companions end in ``_h``/``_cm``.
    """
    example = check_int("example", example, 1, 5)
    t_end = check_real("t_end", t_end, 0.0, low_open=True)
    h = check_real("h", h, 0.0, t_end, low_open=True)
    pr = example_parameters(example)
    given = {"ell_0": ell_0, "ell_g": ell_g, "ell_1": ell_1, "k": k, "k_1": k_1}
    for name, value in given.items():
        if value is None:
            continue
        if name not in pr:
            raise ValueError(f"{name} is not a parameter of Example {example}; valid: {', '.join(pr)}")
        value = check_real(name, value, 0.0, low_open=True)
        pr[name] = value / CM if name.startswith("ell") else value * HOUR
    prof = example_profile(example, pr["k"], pr["ell_g"], pr.get("ell_1"), pr.get("k_1"))
    sol = simulate_tip_growth(prof, pr["ell_0"], t_end / HOUR, h / HOUR, nodes=nodes)
    ode = length_ode(prof, pr["ell_0"], sol.t)
    stride = max(1, len(sol.t) // 200)
    late_rate = prof.integral(0.0, prof.ell_g)
    out = {"example": example, "profile": prof.name,
           "params_cm_h": pr,
           "t": (sol.t[::stride] * HOUR).tolist(), "ell_v": (sol.ell_v[::stride] * CM).tolist(),
           "P": (sol.P[::stride] * CM).tolist(),
           "t_star_0": float(sol.t_star[0] * HOUR), "t_star_0_h": float(sol.t_star[0]),
           "growth_rate_late": late_rate * CM / HOUR, "growth_rate_late_cm_per_h": late_rate,
           "ell_v_final": float(sol.ell_v[-1] * CM),
           "ell_v_ode_error": float(np.abs(sol.ell_v - ode).max() * CM),
           "monotonicity": monotonicity_report(sol), "h": h, "nodes": nodes}
    if example == 1:
        closed = example1_ell_v(sol.t, pr["ell_0"], pr["ell_g"], pr["k"])
    elif example == 2:
        closed = example2_ell_v(sol.t, pr["ell_0"], pr["ell_g"], pr["ell_1"], pr["k"], pr["k_1"])
    else:
        closed = None
    if closed is not None:
        out["ell_v_closed_error"] = float(np.abs(sol.ell_v - closed).max() * CM)
    return to_jsonable(out)


def derive() -> dict:
    """``motility derive growth``: the chapter-2 derivation checks."""
    from models.growth.symbolic import derivation_checks
    checks = derivation_checks()
    return {"model": "growth", "passed": all(c.passed for c in checks),
            "checks": [to_jsonable(c) for c in checks]}
