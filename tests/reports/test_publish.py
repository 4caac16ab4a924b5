"""Where a report build goes and how it replaces the previous one (reports/publish.py,
reports/build.py, reports/cache.py), with three stand-in figures so that a build is quick."""
from __future__ import annotations

import json
import os

import pytest

import reports.build as build
from reports import cache
from reports.publish import MARKER, ReportTarget
from reports.registry import Computed, FigureSpec, ValueSpec
from stand_in import line_plot

CALLS: list[str] = []


def _compute(k):
    def run(quick):
        CALLS.append(f"f{k}")
        return {"k": k, "x": list(range(5 * k))}
    return run


@pytest.fixture
def stand_in(monkeypatch, tmp_path):
    monkeypatch.setattr(build, "EXPECTED_FIGURES", ("f1", "f2", "f3"))
    monkeypatch.setattr(build, "FIGURES", {f"f{k}": FigureSpec(f"f{k}", f"figure {k}", "", _compute(k), line_plot)
                                           for k in (1, 2, 3)})
    monkeypatch.setattr(build, "VALUES", {"v1": ValueSpec("v1", "one", "1.0", "1", "here",
                                                          lambda quick: Computed(1.0, "counted"))})
    monkeypatch.setattr(build, "load_all", lambda: None)
    monkeypatch.setattr(build, "build_checks", lambda: [])
    monkeypatch.setenv("MOTILITY_CACHE", str(tmp_path / "cache"))
    monkeypatch.chdir(tmp_path)
    CALLS.clear()
    return tmp_path


def _marker(out):
    return json.loads((out / MARKER).read_text())


def test_a_build_is_a_link_to_its_own_folder(stand_in):
    out = stand_in / "report"
    assert build.build_report(str(out), quick=True) == 0
    assert out.is_symlink() and os.readlink(out).startswith(".report.builds/")
    assert _marker(out)["complete"] and {"f1.png", "f2.png", "f3.json", "index.html"} <= set(
        _marker(out)["files"])


def test_only_rebuilds_items_of_a_complete_report_and_keeps_the_rest(stand_in):
    """`--only fig3_1b` replaced a full report with the six files of one figure."""
    out = stand_in / "report"
    build.build_report(str(out), quick=True)
    full = sorted(p.name for p in out.iterdir())
    f1_before = (out / "f1.png").read_bytes()
    CALLS.clear()
    cache_dir = stand_in / "cache"
    for entry in cache_dir.glob("figure-f2-*"):
        entry.unlink()  # f2 is recomputed, the others would come from the cache anyway
    assert build.build_report(str(out), quick=True, only=["f2"]) == 0
    assert CALLS == ["f2"]
    assert sorted(p.name for p in out.iterdir()) == full
    assert (out / "f1.png").read_bytes() == f1_before
    summary = json.loads((out / "report.json").read_text())
    assert [f["id"] for f in summary["figures"]] == ["f1", "f2", "f3"]
    assert _marker(out)["complete"]


def test_only_into_a_new_folder_is_marked_partial_and_a_full_build_replaces_it(stand_in):
    out = stand_in / "report"
    build.build_report(str(out), quick=True, only=["f1"])
    assert not _marker(out)["complete"] and not (out / "f2.png").exists()
    build.build_report(str(out), quick=True)
    assert _marker(out)["complete"] and (out / "f2.png").exists()


@pytest.mark.parametrize("setup, message", [
    ("file", "is a file; give a folder"),
    ("foreign", "is a folder motility did not create"),
    ("link", "is a symbolic link motility did not make"),
])
def test_folders_motility_did_not_create_are_refused_untouched(stand_in, setup, message):
    out = stand_in / "report"
    if setup == "file":
        out.write_text("mine")
    elif setup == "foreign":
        out.mkdir()
        (out / "thesis.tex").write_text("mine")
    else:
        (stand_in / "elsewhere").mkdir()
        out.symlink_to(stand_in / "elsewhere")
    with pytest.raises(ValueError, match=message):
        build.build_report(str(out), quick=True)
    assert CALLS == []
    if setup == "foreign":
        assert (out / "thesis.tex").read_text() == "mine"
    assert not (stand_in / ".report.builds").exists()


def test_an_empty_folder_and_a_report_of_the_older_layout_are_taken_over(stand_in):
    empty = stand_in / "empty"
    empty.mkdir()
    build.build_report(str(empty), quick=True)
    assert empty.is_symlink() and _marker(empty)["complete"]
    older = stand_in / "older"
    older.mkdir()
    (older / "report.json").write_text(json.dumps({"figures": [], "environment": {}}))
    (older / "index.html").write_text("old")
    build.build_report(str(older), quick=True)
    assert older.is_symlink() and (older / "index.html").read_text() != "old"


def test_leftovers_of_dead_builds_are_removed(stand_in):
    out = stand_in / "report"
    build.build_report(str(out), quick=True)
    builds = stand_in / ".report.builds"
    (builds / "20260101T000000-999-1").mkdir()               # a killed build of this layout
    (builds / "20260101T000000-999-1" / "f1.png").write_text("half")
    (stand_in / ".report-ab12cd_9").mkdir()                   # the older layout's temporary
    (stand_in / ".report-old-4242").mkdir()
    (stand_in / ".report-link-77").symlink_to("nowhere")      # a link never swapped in
    (stand_in / ".reporting-notes").mkdir()                   # not ours: kept
    build.build_report(str(out), quick=True)
    assert sorted(p.name for p in builds.iterdir()) == [".lock", os.path.basename(os.readlink(out))]
    assert sorted(p.name for p in stand_in.iterdir() if p.name.startswith(".report")) == [
        ".report.builds", ".reporting-notes"]


def test_a_second_build_of_the_same_folder_is_refused_while_one_runs(stand_in):
    out = stand_in / "report"
    with ReportTarget(str(out)):
        with pytest.raises(ValueError, match=rf"another report build \(process {os.getpid()}\)"):
            build.build_report(str(out), quick=True)


@pytest.mark.parametrize("drawn", ["drawn again", "copied from the cache"])
def test_a_disk_error_while_writing_ends_the_build_and_keeps_the_report(stand_in, monkeypatch, drawn):
    """A full disk turned every figure into a "failed" row and swapped a 3-file report in
    (whether the figures are drawn or their cached drawings copied)."""
    out = stand_in / "report"
    build.build_report(str(out), quick=True)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    if drawn == "drawn again":
        monkeypatch.setenv("MOTILITY_CACHE", str(stand_in / "another-cache"))

    def full(*args, **kwargs):
        raise OSError(28, "No space left on device")
    import pathlib

    import matplotlib.figure
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", full)
    monkeypatch.setattr(pathlib.Path, "write_bytes", full)
    with pytest.raises(OSError, match="No space left"):
        build.build_report(str(out), quick=True)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert len([p for p in (stand_in / ".report.builds").iterdir() if p.name != ".lock"]) == 1


def test_cache_damaged_entries_are_dropped_and_unwritable_cache_is_skipped(stand_in, monkeypatch, capsys):
    cache.store("figure", "f1", True, {"a": 1})
    assert cache.load("figure", "f1", True) == {"a": 1}
    path = next((stand_in / "cache").glob("figure-f1-*"))
    path.write_text('{"a": ')
    assert cache.load("figure", "f1", True) is None and not path.exists()
    (stand_in / "blocked").write_text("a file where the cache folder would be")
    monkeypatch.setenv("MOTILITY_CACHE", str(stand_in / "blocked" / "cache"))
    assert cache.store("figure", "f1", True, {"a": 1}) is False
    assert "cache not written" in capsys.readouterr().err


def test_only_in_another_mode_than_the_report_is_refused(stand_in):
    """Rebuilding one item with --quick inside a full report would mix coarse and fine data."""
    out = stand_in / "report"
    build.build_report(str(out), quick=False)
    before = sorted(p.name for p in out.iterdir())
    with pytest.raises(ValueError, match=r"--only: the report in .* was built without --quick"):
        build.build_report(str(out), quick=True, only=["f2"])
    assert sorted(p.name for p in out.iterdir()) == before and _marker(out)["complete"]


def test_a_report_moved_aside_by_a_killed_build_is_shown_again(stand_in):
    """Killed between moving an older-layout report among the builds and linking the new
    one, a build left no `report/`; the next build shows the moved report again first."""
    out = stand_in / "report"
    builds = stand_in / ".report.builds"
    builds.mkdir()
    moved = builds / "previous-4242"
    moved.mkdir()
    (moved / "report.json").write_text(json.dumps({"figures": [], "environment": {}}))
    (moved / "index.html").write_text("the old report")
    with ReportTarget(str(out)):
        assert out.is_symlink() and (out / "index.html").read_text() == "the old report"


def test_a_killed_first_build_without_its_marker_is_not_shown(stand_in):
    out = stand_in / "report"
    half = stand_in / ".report.builds" / "20260101T000000-999-1"
    half.mkdir(parents=True)
    (half / "report.json").write_text(json.dumps({"figures": [], "environment": {}}))
    with ReportTarget(str(out)):
        assert not out.exists() and not half.exists()
