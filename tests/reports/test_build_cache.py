"""What an unchanged rebuild reuses and what an edit invalidates (reports/cache.py), and how
the build spreads its items over worker processes (reports/parallel.py), with stand-in
figures, values and models so that a build takes a second."""
from __future__ import annotations

import json
import os
import time
from pathlib import Path

import pytest

import reports.build as build
from reports import cache, parallel
from reports.registry import Computed, FigureSpec, ValueSpec

COUNTS: dict[str, int] = {}


def _count(name: str) -> None:
    COUNTS[name] = COUNTS.get(name, 0) + 1


def _compute(k):
    def run(quick):
        _count(f"compute f{k}")
        return {"k": k, "x": list(range(3 + k))}
    return run


def _plot(data):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    _count("plot")
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot(data["x"])
    return fig


class _Model:
    """A model whose derivation checks count how often they run."""

    def derivation_checks(self):
        from continuation.records import DerivationCheck
        _count("checks")
        return [DerivationCheck("identity", "1 = 1", True, "exact", "(0.0)")]


@pytest.fixture
def stand_in(monkeypatch, tmp_path):
    import models.registry
    monkeypatch.setattr(build, "EXPECTED_FIGURES", ("f1", "f2", "f3"))
    monkeypatch.setattr(build, "FIGURES", {f"f{k}": FigureSpec(f"f{k}", f"figure {k}", "", _compute(k), _plot)
                                           for k in (1, 2, 3)})
    monkeypatch.setattr(build, "VALUES", {"v1": ValueSpec("v1", "one", "1.0", "1", "here",
                                                          lambda quick: (_count("value"), Computed(1.0, "counted"))[1])})
    monkeypatch.setattr(build, "load_all", lambda: None)
    monkeypatch.setattr(models.registry, "all_models", lambda: {"stand-in": _Model})
    monkeypatch.setenv("MOTILITY_CACHE", str(tmp_path / "cache"))
    monkeypatch.chdir(tmp_path)
    COUNTS.clear()
    return tmp_path


def _files(out: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in out.iterdir() if p.suffix in (".png", ".svg", ".json")
            and p.name not in ("report.json", "values.json")}


def test_an_unchanged_rebuild_computes_draws_and_checks_nothing(stand_in):
    """Before: a second build redrew all 27 figures (PNG and SVG) and reran every model's
    sympy derivation checks, 56 s on a busy machine with every number cached."""
    out = stand_in / "report"
    assert build.build_report(str(out), jobs=1) == 0
    assert COUNTS == {"compute f1": 1, "compute f2": 1, "compute f3": 1, "plot": 3, "value": 1, "checks": 1}
    first = _files(out)
    COUNTS.clear()
    assert build.build_report(str(out), jobs=1) == 0
    assert COUNTS == {}
    assert _files(out) == first   # the same PNG, SVG and data bytes
    summary = json.loads((out / "report.json").read_text())
    assert all(f["cached"] for f in summary["figures"]) and all(v["cached"] for v in summary["values"])
    assert [c["name"] for c in summary["derivation_checks"]] == ["identity"]


def test_a_changed_source_file_invalidates_every_entry(stand_in, monkeypatch):
    """The key hashes the sources of continuation/, models/ and reports/: one edited file and
    nothing of the previous build is reused."""
    root = stand_in / "tree"
    for package in ("continuation", "models", "reports"):
        (root / package).mkdir(parents=True)
        (root / package / "a.py").write_text(f"# {package}\n")
    monkeypatch.setattr(cache, "ROOT", root)
    cache.code_version.cache_clear()
    try:
        out = stand_in / "report"
        build.build_report(str(out), jobs=1)
        COUNTS.clear()
        build.build_report(str(out), jobs=1)
        assert COUNTS == {}
        (root / "models" / "a.py").write_text("# models, edited\n")
        cache.code_version.cache_clear()
        build.build_report(str(out), jobs=1)
        assert COUNTS == {"compute f1": 1, "compute f2": 1, "compute f3": 1, "plot": 3, "value": 1, "checks": 1}
    finally:
        cache.code_version.cache_clear()


@pytest.mark.parametrize("quick, kind, head", [(True, "png", b"\x89PNG"), (False, "svg", b"<?xml")])
def test_a_drawing_missing_from_the_cache_is_drawn_again(stand_in, quick, kind, head):
    """Each image a build draws (the PNG of a quick build, and the SVG of a full one) is
    cached, and one missing from the cache is drawn again from the cached data."""
    out = stand_in / "report"
    build.build_report(str(out), quick=quick, jobs=1)
    assert {p.suffix for p in out.iterdir() if p.stem == "f2"} == {".json", ".png"} | (
        set() if quick else {".svg"})
    next((stand_in / "cache").glob(f"figure-f2-*.{kind}")).unlink()
    COUNTS.clear()
    build.build_report(str(out), quick=quick, jobs=1)
    assert COUNTS == {"plot": 1}
    assert (out / f"f2.{kind}").read_bytes().lstrip().startswith(head)


def test_worker_processes_build_the_same_report(stand_in):
    one, two = stand_in / "one", stand_in / "two"
    assert build.build_report(str(one), jobs=1) == 0
    os.environ["MOTILITY_CACHE"] = str(stand_in / "other-cache")
    assert build.build_report(str(two), jobs=2) == 0
    a, b = _files(one), _files(two)   # the drawings carry their time of drawing: compare the data
    assert sorted(a) == sorted(b) and all(a[k] == b[k] for k in a if k.endswith(".json"))
    rows = [json.loads((d / "report.json").read_text()) for d in (one, two)]
    strip = ("seconds", "cpu_seconds", "cached")
    for key in ("figures", "values", "derivation_checks"):
        assert ([{k: v for k, v in r.items() if k not in strip} for r in rows[0][key]]
                == [{k: v for k, v in r.items() if k not in strip} for r in rows[1][key]])


def test_jobs_must_be_a_positive_integer(stand_in, monkeypatch):
    with pytest.raises(ValueError, match=r"jobs must be >= 1; got 0"):
        build.build_report(str(stand_in / "report"), quick=True, jobs=0)
    monkeypatch.setenv("MOTILITY_REPORT_JOBS", "two")
    with pytest.raises(ValueError, match=r"MOTILITY_REPORT_JOBS must be an integer >= 1; got 'two'"):
        parallel.default_jobs()
    monkeypatch.setenv("MOTILITY_REPORT_JOBS", "3")
    assert parallel.default_jobs() == 3


def test_measured_seconds_are_kept_for_the_next_schedule(stand_in):
    build.build_report(str(stand_in / "report"), quick=True, jobs=1)
    build.build_report(str(stand_in / "report"), jobs=1)
    measured = cache.timings()
    assert {"figure:f1:quick", "figure:f2:quick", "figure:f3:quick", "value:v1:quick",
            "figure:f1:full", "value:v1:full", "checks:stand-in:full"} <= set(measured)
    assert all(seconds >= 0 for seconds in measured.values())


# -- the scheduler -------------------------------------------------------------------------
def _started(folder: str, name: str, seconds: float) -> str:
    Path(folder, name).write_text(repr(time.time()))
    time.sleep(seconds)
    Path(folder, f"{name}.done").write_text("")
    return name


def _dies(folder: str, name: str, seconds: float) -> str:
    os._exit(1)


def _disk_full(folder: str, name: str, seconds: float) -> str:
    time.sleep(seconds)
    raise OSError(28, "No space left on device")


def test_a_disk_error_stops_the_other_workers_before_it_is_reported(tmp_path):
    """A full disk in one item: the build ended with the error, but the other worker went on
    and printed its progress after the error line (and wrote into the discarded build)."""
    tasks = [(5.0, _started, (str(tmp_path), "late", 1.5)), (1.0, _disk_full, (str(tmp_path), "full", 0.2))]
    with pytest.raises(OSError, match="No space left"):
        parallel.run_longest_first(tasks, 2, lambda args, exc: None)
    # the long item was stopped, not waited for: it never finishes, however long we wait
    time.sleep(3.0)
    assert not Path(tmp_path, "late.done").exists()
    time.sleep(1.6)
    assert (tmp_path / "late").exists() and not (tmp_path / "late.done").exists()   # started, stopped


def test_the_longest_tasks_start_first_and_results_keep_their_order(tmp_path):
    """Three short items and two long ones on 2 workers: the long ones start at once."""
    costs = {"a": 0.05, "b": 0.05, "long1": 0.6, "c": 0.05, "long2": 0.5}
    tasks = [(cost, _started, (str(tmp_path), name, cost)) for name, cost in costs.items()]
    results = parallel.run_longest_first(tasks, 2, lambda args, exc: None)
    assert results == list(costs)
    start = {name: float((tmp_path / name).read_text()) for name in costs}
    assert all((tmp_path / f"{name}.done").exists() for name in costs)
    assert max(start["long1"], start["long2"]) < min(start["a"], start["b"], start["c"])


def test_a_dead_worker_fails_its_task_only(tmp_path):
    tasks = [(1.0, _started, (str(tmp_path), "fine", 0.0)), (2.0, _dies, (str(tmp_path), "dead", 0.0))]
    failed = []
    results = parallel.run_longest_first(tasks, 2, lambda args, exc: failed.append(args[1]) or "failed")
    assert results[1] == "failed" and failed[0] == "dead"
    assert results[0] in ("fine", "failed")   # a broken pool may take the other one down too


def _blas_threads() -> list[int]:
    import ctypes
    counts = []
    with open("/proc/self/maps") as maps:
        paths = {line.split()[-1] for line in maps if "openblas" in line.lower() and "/" in line}
    for path in sorted(paths):
        lib = ctypes.CDLL(path)
        for name in ("scipy_openblas_get_num_threads64_", "scipy_openblas_get_num_threads",
                     "openblas_get_num_threads64_", "openblas_get_num_threads"):
            getter = getattr(lib, name, None)
            if getter is not None:
                counts.append(getter())
                break
    return counts


def test_workers_keep_one_blas_thread():
    import numpy  # noqa: F401  (loads numpy's OpenBLAS before the workers fork)
    if not _blas_threads():
        pytest.skip("no OpenBLAS in this process")
    results = parallel.run_longest_first([(1.0, _blas_threads, ()), (1.0, _blas_threads, ())], 2,
                                         lambda args, exc: None)
    assert all(counts and set(counts) == {1} for counts in results), results


def test_a_quick_build_leaves_the_derivation_checks_out(stand_in):
    """A quick build computes and draws the figures and values but runs no derivation check;
    its summary and page say so, and it passes (exit 0)."""
    out = stand_in / "report"
    assert build.build_report(str(out), quick=True, jobs=1) == 0
    assert COUNTS == {"compute f1": 1, "compute f2": 1, "compute f3": 1, "plot": 3, "value": 1}
    summary = json.loads((out / "report.json").read_text())
    assert summary["derivation_checks"] == [] and summary["derivation_checks_run"] is False
    assert "derivation checks not run" in (out / "index.html").read_text()
