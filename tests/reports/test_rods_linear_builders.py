"""Report builders of the rods' linear analysis (thesis Figs. 3.3b, 3.6, 3.7)."""
import json
import math

import matplotlib
import pytest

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
    # the rod-pg curve passes below the red dot's neighbourhood at τg = 20 h: ℓ* ≈ 0.827 < 0.831
    assert data["red_dot"]["ell_over_ell_c"] == pytest.approx(0.83, abs=0.005)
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
