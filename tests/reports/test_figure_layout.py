"""Figures that read at a glance: no text drawn over other text (window extents from the Agg
renderer), a unit on every axis, the project's palette.

The test over every report figure redraws each from the data a quick build wrote; the fast
tests draw figures whose layout went wrong before from data made here."""
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from figure_text import labels_without_units, text_overlaps  # noqa: E402
from reports.build import draw  # noqa: E402
from reports.registry import EXPECTED_FIGURES, FIGURES, load_all  # noqa: E402

load_all()


def _check(fig):
    try:
        assert text_overlaps(fig) == []
        assert labels_without_units(fig) == []
    finally:
        plt.close(fig)


@pytest.mark.slow
@pytest.mark.parametrize("fid", EXPECTED_FIGURES)
def test_every_report_figure_has_no_overlapping_text_and_units_on_its_axes(fid, quick_report_dir):
    data = json.loads((quick_report_dir / f"{fid}.json").read_text())
    _check(draw(FIGURES[fid], data))


def _shoot_data():
    """Shapes and tip path of the size of Fig. 3.9's (cm-scale circles, 7 cm tall shoot)."""
    t = np.linspace(0, 6 * np.pi, 600)
    radius = 0.004 + 0.002 * t / t[-1]
    tip = np.column_stack([radius * np.cos(t), 0.068 + 0 * t, radius * np.sin(t)])
    s = np.linspace(0, 1, 20)[:, None]
    shapes = [np.column_stack([s[:, 0] ** 2 * p[0], 0.07 * s[:, 0], s[:, 0] ** 2 * p[2]]) for p in tip[::50]]
    return {"shapes": [x.tolist() for x in shapes], "tip": tip.tolist(), "window_centres_h": [0.75, 1.5, 2.25],
            "window_periods_min": [23.98, 24.01, 23.97], "tau_e_min": 24.0, "hours": 3}


def test_fig_3_9_labels_stay_in_their_panels():
    """Before: the 3D panel's e2 label was drawn on the middle panel's e3 label."""
    _check(draw(FIGURES["fig3_9"], _shoot_data()))


def _boundaries_data():
    tau = np.linspace(1.0, 50.0, 40)
    return {"gravi": [{"tau_g_h": tau.tolist(), "ell_over_ell_c": (0.97 - 0.6 / tau ** 0.7).tolist()}],
            "pg": [{"tau_g_h": tau.tolist(), "ell_over_ell_c": (0.95 - 1.2 / tau ** 0.8).tolist()}],
            "micro_tau_g_star_h": 3.52, "red_dot": {"ell_cm": 6.59, "tau_g_h": 20.0, "ell_over_ell_c": 0.831},
            "tau_g_range_h": [1.0, 50.0], "ell_range": [0.3, 0.97], "scan_failures": []}


@pytest.mark.parametrize("fid", ["fig3_7a", "fig3_7b", "fig3_7c"])
def test_fig_3_7_shades_both_sides_of_its_boundary_and_marks_the_thesis_value(fid):
    from continuation.plotting import STABLE, THESIS_MARK, UNSTABLE
    from matplotlib.colors import to_rgb
    fig = draw(FIGURES[fid], _boundaries_data())
    ax = fig.axes[0]
    shaded = {to_rgb(c.get_facecolor()[0][:3]) for c in ax.collections} | \
             {to_rgb(p.get_facecolor()[:3]) for p in ax.patches}
    assert to_rgb(STABLE) in shaded and to_rgb(UNSTABLE) in shaded
    marks = [line for line in ax.lines if line.get_marker() == THESIS_MARK["marker"]]
    assert len(marks) == 1 and marks[0].get_label().startswith("thesis:")
    _check(fig)


def test_the_palette_is_used_for_report_figures():
    from continuation.plotting import SERIES
    data = {"x": [0.0, 1.0], "branches": [{"re": [-1, 1], "im": [0, 0]}, {"re": [-2, -1], "im": [1, 1]}],
            "hopf": [0.5], "merger": [], "regions": []}
    fig = draw(FIGURES["fig3_1b"], data)
    colours = {line.get_color() for line in fig.axes[0].lines if line.get_label().startswith("Re")}
    assert colours == {SERIES[0], SERIES[1]}
    _check(fig)


def test_the_engines_pictures_read_too():
    """The pictures behind --plot and the notebook display: no overlapping text, units on axes."""
    import cmath

    import continuation.plotting as plotting
    from continuation.boundaries.tracer import BoundaryCurve
    from continuation.branches.tracking import Branch
    from continuation.dde.limit_cycle import analyse_time_series
    from continuation.dde.simulation import Simulation
    from continuation.equation.characteristic import from_callables
    from continuation.records import HopfPoint
    from continuation.roots.box import roots_in_box
    eq = from_callables(lambda w: w + 1 + 2 * cmath.exp(-w), lambda w: 1 - 2 * cmath.exp(-w), name="toy")
    roots = roots_in_box(eq.bind(), (-6.0, 1.0, -10.0, 10.0))
    _check(plotting.roots_figure(roots, unstable_marked=True, title="toy"))
    values = np.linspace(0.0, 1.0, 30)
    branch = Branch("a", values, np.column_stack([values - 0.5 + 1j, -1 + 0.5j * values]))
    _check(plotting.branch_figure(branch))
    _check(plotting.hopf_figure(branch, [HopfPoint.from_crossing("a", 0.5, 1.0, 1.0, (0.4, 0.6))],
                                notes=["toy: 1 Hopf point"]))
    theta = np.linspace(0, 2 * np.pi, 50)
    curve = BoundaryCurve("b", "a", np.cos(theta), np.sin(theta), 0 * theta + 1, 0 * theta)
    _check(plotting.boundary_figure(curve))
    t = np.linspace(0, 60, 1201)
    shapes = [np.column_stack([np.linspace(0, 0.01 * k, 9), np.linspace(0, 0.07, 9), np.linspace(0, 0.005, 9)])
              for k in (-1, 0, 1)]
    tip = np.column_stack([0.01 * np.cos(t), 0.07 + 0 * t, 0.01 * np.sin(t)])
    run = Simulation("toy", t, np.sin(t), "x (m)", analyse_time_series(t, np.sin(t)),
                     extra={"length_unit": ("cm", 100.0), "axis_names": ("e1", "e2", "e3"), "shapes": shapes,
                            "tip": tip, "phase": {"x": np.sin(t), "y": np.cos(t), "xlabel": "x (m)",
                                                  "ylabel": "dx/dt (m/s)"},
                            "orbit": {"x": 100 * tip[:, 0], "y": 100 * tip[:, 2], "xlabel": "tip e1 (cm)",
                                      "ylabel": "tip e3 (cm)"}})
    fig = run.figure()
    assert [ax.get_xlabel() for ax in fig.axes][2:] == ["e1 (cm)", "tip e1 (cm)"]
    _check(fig)


def test_colours_named_by_cycle_index_are_written_in_the_palette(tmp_path, monkeypatch):
    """Matplotlib resolves "C3" when a figure is written: the build writes inside the palette's
    context (before, Fig. 3.5's tip path came out in matplotlib's default red)."""
    import matplotlib.image as mpimg
    from matplotlib.colors import to_rgb

    from continuation.plotting import SERIES
    from reports import build
    from reports.registry import FigureSpec

    def plot(data):
        fig, ax = plt.subplots(figsize=(2, 2))
        ax.plot([0, 1], [0.5, 0.5], color="C3", lw=60)   # a line keeps "C3" until it is drawn
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_axis_off()
        return fig
    monkeypatch.setitem(FIGURES, "palette_probe", FigureSpec("palette_probe", "t", "c", lambda q: {}, plot))
    monkeypatch.setenv("MOTILITY_CACHE", str(tmp_path / "cache"))
    rows = build.build_figures(tmp_path, True, {"palette_probe"})
    assert rows[0]["status"] == "built"
    image = mpimg.imread(tmp_path / "palette_probe.png")
    centre = image[image.shape[0] // 2, image.shape[1] // 2, :3]
    assert np.allclose(centre, to_rgb(SERIES[3]), atol=0.02)
