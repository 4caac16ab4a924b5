"""Report builders of the rods' linear analysis (thesis Figs. 3.3b, 3.6, 3.7)."""
import json
import math

import matplotlib
import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import jv

matplotlib.use("Agg")

from reports.builders import rods_linear  # noqa: E402  (registers the builders)
from reports.registry import FIGURES, VALUES  # noqa: E402

assert rods_linear.PG_CASES
LOCUS = ["fig3_3b", "fig3_6a", "fig3_6b", "fig3_6c", "fig3_6d"]
# published ℓ*/ℓc (thesis Figs. 3.3b, 3.6a-d), 3 digits
PUBLISHED_STAR = {"fig3_3b": 0.895, "fig3_6a": 0.827, "fig3_6b": 0.896, "fig3_6c": 0.838, "fig3_6d": 0.883}


@pytest.mark.parametrize("fid", LOCUS)
def test_root_locus_builders(fid):
    import matplotlib.pyplot as plt
    data = FIGURES[fid].compute(True)
    json.dumps(data)
    assert abs(data["hopf"][0] - PUBLISHED_STAR[fid]) < 5e-4
    if fid != "fig3_6a":   # (12, 12) min: complex roots already at ℓ = 0.05 ℓc
        assert len(data["merger"]) == 1 and data["merger"][0] < data["hopf"][0]
        lo, hi = data["merger_bracket_from_tracking"]
        assert lo - 1e-9 <= data["merger"][0] <= hi + 1e-9   # second route: the root locus itself
    # growing oscillation beyond ℓ*, damped before it
    re = [math.nan if v is None else v for v in data["branches"][0]["re"]]
    for x, r in zip(data["x"], re):
        if math.isfinite(r) and abs(x - data["hopf"][0]) > 0.02:
            assert (r > 0) == (x > data["hopf"][0])
    fig = FIGURES[fid].plot(data)
    assert fig.axes[0].lines
    plt.close(fig)


def test_boundaries_fig3_7():
    import matplotlib.pyplot as plt
    data = FIGURES["fig3_7c"].compute(True)
    json.dumps(data)
    assert abs(data["micro_tau_g_star_h"] - 3.52) < 5e-3
    assert abs(data["micro_tau_g_star_h"] - data["micro_closed_form_h"]) < 1e-8
    assert len(data["gravi"]) == 1 and len(data["pg"]) == 1
    assert data["b54_max_difference_h"] < 1e-6    # second route (B.54)
    # the red dot is ℓ = 6.59 cm (Fig. 3.5) in units of ℓc = (α0 EI/q)^(1/3), α0 from Greenhill's
    # condition J_{-1/3}(2√α0/3) = 0 and Table 3.1 (E = 10 MPa, r = 0.5 mm, ρ = 1000, g = 9.81)
    x0 = brentq(lambda x: jv(-1 / 3, x), 1.0, 2.5)
    alpha0 = 9 / 4 * x0 ** 2
    E, r, rho, g = 10e6, 0.5e-3, 1000.0, 9.81
    ell_c = (alpha0 * E * math.pi * r ** 4 / 4 / (rho * g * math.pi * r ** 2)) ** (1 / 3)
    assert data["red_dot"]["ell_over_ell_c"] == pytest.approx(0.0659 / ell_c, rel=1e-9)
    # the rod-pg curve crosses τg = 20 h at ℓ* ≈ 0.827 ℓc (Fig. 3.6a), just below the red dot
    curve = data["pg"][0]
    order = np.argsort(curve["tau_g_h"])
    ell_at_20h = np.interp(20.0, np.asarray(curve["tau_g_h"])[order],
                           np.asarray(curve["ell_over_ell_c"])[order])
    assert abs(ell_at_20h - 0.827) < 2e-3
    assert ell_at_20h < data["red_dot"]["ell_over_ell_c"]
    for panel in ("fig3_7a", "fig3_7b", "fig3_7c"):
        fig = FIGURES[panel].plot(data)
        assert fig.axes[0].lines
        plt.close(fig)


@pytest.mark.parametrize("vid", ["ell_star_gravi", "ell_star_gravi_cm", "ell_star_pg_a", "ell_star_pg_b",
                                 "ell_star_pg_c", "ell_star_pg_d", "ell_star_pg_cm", "alpha0"])
def test_values_agree(vid):
    spec = VALUES[vid]
    c = spec.compute(True)
    tol = spec.implied_tolerance()
    assert abs(c.value / spec.scale - float(spec.published)) <= tol
    assert c.second_value is not None and abs(c.second_value - c.value) <= 1e-6 * abs(c.value)
