"""What the report claims is what was computed: a failed value fails the build, the thesis
column holds only numbers the thesis prints, captions quote the data, simulations start from
the computed flutter period."""
import json
import math

import pytest

from reports import build
from reports.registry import FIGURES, VALUES, Computed, ValueSpec, load_all

load_all()

#: every number the report compares with as "printed in the thesis", and where it is printed
PRINTED_IN_THESIS = {
    "y_star": "0.993",            # Section 3.1, 'y* ≃ 0.993'
    "tau_g_star": "3.52",         # Section 3.3.2 and Fig. 3.4 caption
    "tau_g_tilde": "24.83",       # Fig. 3.4 caption
    "ell_star_gravi": "0.895",    # Fig. 3.3 caption
    "ell_star_gravi_cm": "7.1",   # Section 3.3.1, '≈ 7.1 cm'
    "ell_star_pg_a": "0.827", "ell_star_pg_b": "0.896", "ell_star_pg_c": "0.838", "ell_star_pg_d": "0.883",
    "ell_star_pg_cm": "6.56",     # Fig. 3.5 caption
    "alpha0": "7.837",            # after (3.36)
    "flutter_period": "88",       # Section 3.3.1, '≈ 88 min, for a full cycle'
    "ch1_wavenumber_w_large": "1",  # below (1.88), 'it tends to 1'
}


def test_only_numbers_the_thesis_prints_are_marked_printed():
    printed = {vid: spec.published for vid, spec in VALUES.items() if spec.source == "printed"}
    assert printed == PRINTED_IN_THESIS
    for vid, spec in VALUES.items():
        assert (spec.printed is None) != (spec.closed_form is None), vid


def test_a_value_whose_computation_raises_fails_the_build_with_exit_3(tmp_path, monkeypatch):
    from continuation.errors import NumericalFailure

    def broken(quick):
        raise NumericalFailure("no Hopf point in the range")
    monkeypatch.setitem(VALUES, "broken", ValueSpec("broken", "a value that cannot be computed", "1.0", "", "(0.0)",
                                                   broken))
    monkeypatch.setitem(VALUES, "fine", ValueSpec("fine", "a value that is computed", "2.0", "", "(0.0)",
                                                 lambda quick: Computed(2.0, "typed for the test")))
    monkeypatch.setenv("MOTILITY_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "report"
    assert build.build_report(str(out), quick=True, only=["broken", "fine"]) == 3
    rows = {r["id"]: r for r in json.loads((out / "values.json").read_text())["values"]}
    assert rows["broken"]["status"] == "failed" and rows["broken"]["computed"] is None
    assert rows["broken"]["error"] == "NumericalFailure: no Hopf point in the range"
    assert not rows["broken"]["agrees"] and not rows["broken"]["reason"]   # a failure is not a stated reason
    assert rows["fine"]["status"] == "computed" and rows["fine"]["agrees"]
    assert "FAILED" in (out / "index.html").read_text()


def test_the_command_line_passes_the_build_status_on(monkeypatch):
    from continuation.cli import main
    monkeypatch.setattr(build, "build_report", lambda out, quick=False, only=(): 3)
    assert main(["report", "--out", "unused", "--quick"]) == 3


@pytest.mark.parametrize("fid, key, text", [
    ("fig3_3b", {"hopf": [0.81234]}, "ℓ* = 0.8123 ℓc"),
    ("fig3_6c", {"hopf": [0.70001]}, "ℓ* = 0.7000 ℓc"),
    ("fig3_4", {"hopf": [3.25], "merger": [20.5]}, "τg* = 3.25 h"),
    ("fig3_1b", {"hopf": [0.9912], "merger": [0.5]}, "y* = 0.9912"),
    ("fig3_3c", {"period_min": 91.25, "verdict": "limit_cycle"}, "computed period 91.2 min"),
])
def test_captions_quote_the_data(fid, key, text):
    assert text in FIGURES[fid].caption_for(key)


def test_fig_3_7_caption_names_failed_scan_lines():
    data = {"micro_tau_g_star_h": 3.52, "red_dot": {"ell_cm": 6.59, "tau_g_h": 20.0, "ell_over_ell_c": 0.83},
            "scan_failures": ["rod-pg: Hopf search in ell_over_ell_c at tau_g = 3600: overflow"]}
    caption = FIGURES["fig3_7a"].caption_for(data)
    assert "1 scan line(s) failed" in caption and "overflow" in caption
    assert "failed" not in FIGURES["fig3_7a"].caption_for({**data, "scan_failures": []})


def test_the_3d_runs_start_from_the_computed_flutter_period():
    """2π/ξ at ℓ* of rod-pg (τ̄r = τ̄m = τr = τm = 12 min) against the separated-modes closed form
    (B.51): ξ tan ξ = τr/τm, period 2πτr/ξ."""
    from scipy.optimize import brentq

    from reports.builders.rod_dynamics import swirl_period
    from reports.builders.rods_linear import _pg
    model = _pg("a")
    ratio = model.values["tau_r"] / model.values["tau_m"]
    xi = brentq(lambda x: x * math.tan(x) - ratio, 1e-9, math.pi / 2 - 1e-9, xtol=1e-15)
    closed = 2 * math.pi * model.values["tau_r"] / xi
    assert swirl_period() == pytest.approx(closed, rel=1e-8)
    assert 87.0 * 60 < swirl_period() < 88.5 * 60     # the thesis' "≈ 88 min"
