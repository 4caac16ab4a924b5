"""Report builders of the rods' near-zero family: the family figure and the true stability
region of Figs. 3.7a and 3.7c."""
import functools
import json

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from reports.builders import rods_linear, rods_near_zero  # noqa: E402,F401  (registers them)
from reports.registry import FIGURES  # noqa: E402

HOUR = 3600.0


def test_family_figure_roots_follow_the_asymptotic_law_in_the_tail():
    """The box search's roots against gravi_family_law (an independent asymptotic estimate):
    the deepest roots approach the law's curve (measured |Re/Im² − (2 − L/κ)| = 0.014-0.023 at
    Im ω̂ ≈ 0.08, shrinking downwards), and the number found is the law's K/(2π τ1)(1/im0 −
    1/im1) to ±2 (measured 24 / 22.4, 11 / 11.2, 7 / 7.5 at τg = 1, 2, 3 h)."""
    import matplotlib.pyplot as plt
    data = FIGURES["rods_near_zero"].compute(True)
    json.dumps(data)
    for case in data["cases"]:
        order = np.argsort(case["im"])
        gap = np.abs(np.array(case["ratio"]) - np.array(case["ratio_law"]))[order]
        assert gap[0] < 0.03 and np.all(np.diff(gap[:3]) > 0)
        assert abs(case["found"] - case["members_between"]) <= 2
        assert min(case["im"]) >= case["box"][2] and max(case["im"]) <= case["box"][3]
    from figure_text import labels_without_units, text_overlaps
    fig = FIGURES["rods_near_zero"].plot(data)
    assert len(fig.axes) == 2 and fig.axes[0].lines
    assert text_overlaps(fig) == [] and labels_without_units(fig) == []
    assert "asymptotic law" in FIGURES["rods_near_zero"].caption_for(data)
    plt.close(fig)


@functools.lru_cache(maxsize=1)
def _boundaries():
    return FIGURES["fig3_7a"].compute(True)


def _inside(pieces, tau_h, ell):
    """(τg, ℓ) inside a piece of the region (τg in hours), by the piece's linear joins."""
    for piece in pieces:
        x = np.array(piece["x"])
        if x[0] <= tau_h <= x[-1]:
            lower = np.interp(tau_h, x, piece["y_lower"])
            upper = np.interp(tau_h, x, piece["y_upper"])
            if lower < ell < upper:
                return True
    return False


@pytest.mark.slow
@pytest.mark.parametrize("case", ["gravi", "pg"])
def test_true_region_agrees_with_counts_either_side_of_each_boundary(case):
    """Shaded stable exactly where the certified count (as motility check) is 0, at points
    10 % either side in τg of the near-zero boundary and of the flutter curve; for rod-gravi the
    family bounds the region below ℓ ≈ 0.66 ℓc (the envelope meets the flutter curve there,
    τg ≈ 4.5 h), for rod-pg the family's boundary lies inside the flutter-unstable part."""
    from continuation.certificates.certify import certify
    data = _boundaries()
    region = data["stable_region"][case]
    assert not region["disagreements"] and region["unknown_intervals"] == 0
    model = rods_linear._gravi() if case == "gravi" else rods_linear._pg(
        tau_rp=720.0, tau_mp=720.0, tau_r=720.0, tau_m=720.0)
    eq = model.characteristic()
    over = data["near_zero"][f"{case}_takes_over_below"]
    if case == "gravi":
        assert 0.6 < over["ell_over_ell_c"] < 0.7 and 4.0 < over["tau_g_h"] < 5.0
    else:
        assert over is None
    env = data["near_zero"][f"{case}_envelope"]
    flutter = data[case][0]
    points = []
    for ell in (0.4, 0.5):                       # across the near-zero boundary
        tau_nz = float(np.interp(ell, env["ell_over_ell_c"], env["tau_g_h"]))
        points += [(0.9 * tau_nz, ell), (1.1 * tau_nz, ell)]
    for tau in (20.0, 35.0):                     # across the flutter curve
        order = np.argsort(flutter["tau_g_h"])
        star = float(np.interp(tau, np.array(flutter["tau_g_h"])[order],
                               np.array(flutter["ell_over_ell_c"])[order]))
        points += [(tau, star - 0.04), (tau, min(star + 0.04, 0.96))]
    verdicts = []
    for tau_h, ell in points:
        count = certify(eq.bind(ell_over_ell_c=ell, tau_g=tau_h * HOUR)).unstable_roots
        stable = _inside(region["pieces"], tau_h, ell)
        assert stable == (count == 0), (tau_h, ell, count)
        assert _inside(region["unstable_pieces"], tau_h, ell) == (count > 0), (tau_h, ell)
        verdicts.append(stable)
    assert True in verdicts and False in verdicts
