"""`motility report --quick` builds every figure and value."""
import json
import os
import signal
import struct
import subprocess
import sys
from xml.etree import ElementTree

import pytest

from reports.registry import EXPECTED_FIGURES


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "report"
    env = dict(os.environ, MOTILITY_CACHE=str(out.parent / "cache"))
    proc = subprocess.run([sys.executable, "-m", "continuation.cli", "report", "--quick", "--out", str(out)],
                          capture_output=True, text=True, env=env, timeout=600)
    return out, proc


def test_quick_report_builds(quick_report):
    out, proc = quick_report
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (out / "index.html").exists()


def _png_size(path) -> tuple[int, int]:
    """Width and height from a PNG's IHDR chunk; fails on anything that is not a PNG."""
    data = path.read_bytes()[:24]
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", path
    return struct.unpack(">II", data[16:24])


def test_every_figure_id_present_with_png_and_data(quick_report):
    """Each figure is a real PNG and the JSON data its plot was drawn from; the page shows
    every PNG.  A quick build draws no SVG, and the page links none."""
    out, _ = quick_report
    summary = json.loads((out / "report.json").read_text())
    built = {f["id"] for f in summary["figures"] if f["status"] == "built"}
    assert set(EXPECTED_FIGURES) <= built, sorted(set(EXPECTED_FIGURES) - built)
    index = (out / "index.html").read_text()
    for fid in EXPECTED_FIGURES:
        width, height = _png_size(out / f"{fid}.png")
        assert width >= 200 and height >= 150, (fid, width, height)
        data = json.loads((out / f"{fid}.json").read_text())
        assert isinstance(data, dict) and data, fid
        assert f"{fid}.png" in index, fid
        assert not (out / f"{fid}.svg").exists() and f"{fid}.svg" not in index, fid


def test_every_figure_draws_as_svg_from_its_data(quick_report, tmp_path):
    """The full build's SVG of each figure, drawn from the data the quick build wrote (the
    drawing a full build adds): an SVG document with the figure's text in it."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from continuation.plotting import style
    from reports.registry import FIGURES, load_all
    load_all()
    out, _ = quick_report
    for fid in EXPECTED_FIGURES:
        data = json.loads((out / f"{fid}.json").read_text())
        with style():
            fig = FIGURES[fid].plot(data)
            fig.savefig(tmp_path / f"{fid}.svg", bbox_inches="tight")
        plt.close(fig)
        root = ElementTree.parse(tmp_path / f"{fid}.svg").getroot()
        assert root.tag.endswith("svg"), fid
        assert len(root.findall(".//{http://www.w3.org/2000/svg}path")) > 10, fid


def test_values_rows_complete_and_the_checks_left_out_said(quick_report):
    """Every value row is complete and agrees (or says why not); the derivation checks are
    not run in a quick build, and the page and the summary say so (the test suite runs
    them model by model, the full build runs them all)."""
    out, proc = quick_report
    values = json.loads((out / "values.json").read_text())
    assert values["values"]
    for row in values["values"]:
        assert {"published", "computed", "agrees"} <= set(row)
        assert row["agrees"] or row["reason"], row
    summary = json.loads((out / "report.json").read_text())
    assert values["derivation_checks"] == [] and summary["derivation_checks_run"] is False
    assert "derivation checks not run (--quick)" in proc.stderr
    assert "derivation checks not run" in (out / "index.html").read_text()


def test_killed_build_leaves_the_previous_report(quick_report, tmp_path):
    """A second build of the same report, killed with SIGKILL a few seconds in, leaves the
    first one whole (same files, same bytes) and its half-built folder is removed by the
    next build."""
    out, proc = quick_report
    assert proc.returncode == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    env = dict(os.environ, MOTILITY_CACHE=str(tmp_path / "cold-cache"))
    build = subprocess.Popen([sys.executable, "-m", "continuation.cli", "report", "--quick",
                              "--out", str(out)], env=env, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    try:
        build.wait(timeout=4)
    except subprocess.TimeoutExpired:
        build.send_signal(signal.SIGKILL)
        build.wait(timeout=30)
    assert build.returncode == -signal.SIGKILL, "the build ended before it was killed"
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    builds = out.parent / f".{out.name}.builds"
    assert len([p for p in builds.iterdir() if p.name != ".lock"]) == 2  # the killed one stays
    from reports.publish import ReportTarget
    with ReportTarget(str(out)):  # what the next build does first
        pass
    assert [p.name for p in builds.iterdir() if p.name != ".lock"] == [os.path.basename(os.readlink(out))]
