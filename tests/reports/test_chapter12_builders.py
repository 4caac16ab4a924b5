"""Report builders of chapters 1-2: every figure computes JSON-ready data in quick
mode and draws it; every published value of chapters 1-2 agrees at its stated tolerance."""
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

import reports.builders.chapter1  # noqa: E402,F401  (registers)
import reports.builders.chapter2  # noqa: E402,F401
from reports.registry import FIGURES, VALUES  # noqa: E402

FIGURE_IDS = ("fig1_3", "fig1_5", "fig1_6", "fig1_8", "fig1_9", "fig1_10", "fig2_2", "fig2_3")
VALUE_IDS = tuple(v for v in VALUES if v.startswith(("ch1_", "ch2_")))

#: values whose second route is not expected to meet the published number's tolerance, and why
SECOND_ROUTE_EXEMPT = {
    "ch1_wavenumber_w0": "second route is the real number (1.88), compared with an integer at tolerance 0",
    "ch1_wavenumber_w_large": "(1.88) tends to 0⁺; only the integer wavenumber tends to 1",
}
#: a looser check for second routes that are first-order schemes: (published tolerance, slack)
SECOND_ROUTE_SLACK = {"ch2_ex1_t_star_0": 0.05}   # scheme (2.31), h = 0.05 h in quick mode


@pytest.fixture(scope="module")
def quick_data():
    return {fid: FIGURES[fid].compute(True) for fid in FIGURE_IDS}


def _axes_with_data(fig):
    return [ax for ax in fig.axes if ax.lines or ax.collections or ax.patches or ax.images]


@pytest.mark.parametrize("fid", FIGURE_IDS)
def test_builder_is_registered_with_caption_and_method(fid):
    spec = FIGURES[fid]
    assert spec.title and spec.caption and spec.method


@pytest.mark.parametrize("fid", FIGURE_IDS)
def test_quick_data_is_json_and_plot_has_data(fid, quick_data):
    data = quick_data[fid]
    text = json.dumps(data, allow_nan=False)
    fig = FIGURES[fid].plot(json.loads(text))     # the build plots cached (JSON round-tripped) data
    try:
        assert _axes_with_data(fig)
    finally:
        plt.close(fig)


def test_second_routes_of_the_figures_agree(quick_data):
    assert quick_data["fig1_3"]["second_route_max_difference"] < 1e-8
    for fid in ("fig1_5", "fig1_6"):
        assert quick_data[fid]["second_route_max_difference"] < 1e-10, fid
    d8 = quick_data["fig1_8"]
    assert d8["second_route_max_difference_general"] < 1e-10
    assert d8["second_route_max_difference_periodic"] < 1e-10
    for check in quick_data["fig1_9"]["spot_checks"]:
        assert check["k_eigenvector"] == check["k_fourier"], check
    for row in quick_data["fig1_10"]["by_p"].values():
        # (1.98) gives 'a slight increment' over the phase optimum (text after (1.98))
        assert all(1.0 < r < 1.05 for r in row["ratio_nonlinear"])
    panels = [quick_data["fig2_2"][p] for p in "abcd"] + [quick_data["fig2_3"]]
    for panel in panels:
        assert panel["ell_v_ode_max_difference"] < 0.02 * max(panel["ell_v_ode"])
    for panel in panels[:2]:
        assert panel["closed_form_max_difference"] < 0.02 * max(panel["ell_v_ode"])


def test_value_ids_cover_chapters_1_and_2():
    assert sum(v.startswith("ch1_") for v in VALUE_IDS) >= 10
    assert sum(v.startswith("ch2_") for v in VALUE_IDS) >= 2


@pytest.mark.parametrize("vid", VALUE_IDS)
def test_value_agrees_with_published(vid):
    spec = VALUES[vid]
    computed = spec.compute(True)
    published = float(spec.published)
    tolerance = spec.implied_tolerance()
    assert abs(computed.value / spec.scale - published) <= tolerance, (computed, spec.published, tolerance)
    assert computed.method and computed.second_method
    if vid not in SECOND_ROUTE_EXEMPT:
        slack = SECOND_ROUTE_SLACK.get(vid, 0.0)
        assert abs(computed.second_value / spec.scale - published) <= tolerance + slack, computed
