"""Report builders of chapters 1-2: every figure computes JSON-ready data in quick
mode and draws it; every published value of chapters 1-2 agrees at its stated tolerance."""
import json
import re

import matplotlib
import numpy as np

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


def _cited_equations(text: str) -> list[str]:
    return re.findall(r"\((\d\.\d+)\)", text)


def _numbers(tree, out: set) -> set:
    """Every number of a JSON tree, rounded to 9 digits."""
    if isinstance(tree, dict):
        for v in tree.values():
            _numbers(v, out)
    elif isinstance(tree, list):
        for v in tree:
            _numbers(v, out)
    elif isinstance(tree, (int, float)) and not isinstance(tree, bool):
        out.add(round(float(tree), 9))
    return out


@pytest.mark.parametrize("fid", FIGURE_IDS)
def test_builder_caption_cites_equations_of_its_chapter(fid):
    """A builder registered under Fig. c.n describes chapter c's equations (a caption or
    method copied from another figure's chapter fails)."""
    spec = FIGURES[fid]
    cited = _cited_equations(spec.caption + " " + spec.method)
    assert cited, spec.caption
    chapter = fid[3]
    assert any(e.split(".")[0] == chapter for e in cited), (fid, cited)


@pytest.mark.parametrize("fid", FIGURE_IDS)
def test_plot_draws_the_computed_data(fid, quick_data):
    """The lines drawn are the data's numbers (after a JSON round trip, as the build plots
    cached data): at least one, and at least half of all lines; guides may be extra."""
    data = json.loads(json.dumps(quick_data[fid], allow_nan=False))
    numbers = _numbers(data, set())
    fig = FIGURES[fid].plot(data)
    try:
        lines = [ln for ax in fig.axes for ln in ax.lines]
        from_data = [ln for ln in lines
                     if np.size(ln.get_ydata()) and all(round(float(v), 9) in numbers
                                                        for v in np.asarray(ln.get_ydata(), float)
                                                        if np.isfinite(v))]
        assert from_data and 2 * len(from_data) >= len(lines), (len(from_data), len(lines))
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


@pytest.mark.parametrize("vid", VALUE_IDS)
def test_value_cites_an_equation_of_its_chapter(vid):
    """Each value names where the thesis states it, in its own chapter."""
    cited = _cited_equations(VALUES[vid].reference)
    assert cited, VALUES[vid].reference
    assert all(e.split(".")[0] == vid[2] for e in cited), (vid, cited)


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
