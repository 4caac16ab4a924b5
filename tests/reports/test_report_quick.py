"""`motility report --quick` builds every figure and value."""
import json
import os
import subprocess
import sys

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


def test_every_figure_id_present_with_png_svg_and_data(quick_report):
    out, _ = quick_report
    summary = json.loads((out / "report.json").read_text())
    built = {f["id"] for f in summary["figures"] if f["status"] == "built"}
    assert set(EXPECTED_FIGURES) <= built, sorted(set(EXPECTED_FIGURES) - built)
    for fid in EXPECTED_FIGURES:
        for ext in ("png", "svg", "json"):
            assert (out / f"{fid}.{ext}").stat().st_size > 0


def test_values_rows_complete_and_checks_pass(quick_report):
    out, _ = quick_report
    values = json.loads((out / "values.json").read_text())
    assert values["values"]
    for row in values["values"]:
        assert {"published", "computed", "agrees"} <= set(row)
        assert row["agrees"] or row["reason"], row
    assert values["derivation_checks"]
    assert all(c["passed"] for c in values["derivation_checks"])


def test_interrupted_build_leaves_previous_report(tmp_path, monkeypatch):
    from reports import build
    out = tmp_path / "rep"
    out.mkdir()
    (out / "index.html").write_text("previous")

    def boom(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(build, "build_figures", boom)
    with pytest.raises(KeyboardInterrupt):
        build.build_report(str(out), quick=True)
    assert (out / "index.html").read_text() == "previous"
    assert [p.name for p in tmp_path.iterdir()] == ["rep"]
