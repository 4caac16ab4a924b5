"""Items that share a computation (``shares``) are built by one worker, so the computation
runs once; the rows keep the registry's order and a dead worker fails each of them."""
from __future__ import annotations

import functools
import json
import os
import time
from pathlib import Path

import pytest

import reports.build as build
from reports.registry import Computed, FigureSpec, ValueSpec
from stand_in import line_plot

LOG = "shared-runs.log"


@functools.lru_cache(maxsize=2)
def _shared(quick: bool) -> int:
    """The shared computation: logs the process that ran it (and takes long enough that the
    other worker would take the next item meanwhile)."""
    time.sleep(0.5)
    with open(LOG, "a") as log:
        log.write(f"{os.getpid()}\n")
    return os.getpid()


def _panel(k):
    return lambda quick: {"k": k, "pid": _shared(quick), "x": [0, k]}


def _alone(k):
    return lambda quick: {"k": k, "pid": os.getpid(), "x": [k, 0]}


@pytest.fixture
def shared_build(monkeypatch, tmp_path):
    import models.registry
    figures = {"f1": FigureSpec("f1", "panel 1", "", _panel(1), line_plot, shares="pair"),
               "f2": FigureSpec("f2", "alone", "", _alone(2), line_plot),
               "f3": FigureSpec("f3", "panel 3", "", _panel(3), line_plot, shares="pair"),
               "f4": FigureSpec("f4", "alone", "", _alone(4), line_plot)}
    monkeypatch.setattr(build, "EXPECTED_FIGURES", tuple(figures))
    monkeypatch.setattr(build, "FIGURES", figures)
    monkeypatch.setattr(build, "VALUES", {"v1": ValueSpec("v1", "one", "1.0", "1", "here",
                                                          lambda quick: Computed(float(_shared(quick) > 0), "shared"),
                                                          shares="pair")})
    monkeypatch.setattr(build, "load_all", lambda: None)
    monkeypatch.setattr(models.registry, "all_models", lambda: {})
    monkeypatch.setenv("MOTILITY_CACHE", str(tmp_path / "cache"))
    monkeypatch.chdir(tmp_path)
    _shared.cache_clear()
    return tmp_path


def test_items_sharing_a_computation_run_it_once_in_one_worker(shared_build):
    out = shared_build / "report"
    assert build.build_report(str(out), quick=True, jobs=2) == 0
    runs = Path(shared_build, LOG).read_text().split()
    assert len(runs) == 1                       # two panels and a value: one computation
    data = {fid: json.loads((out / f"{fid}.json").read_text()) for fid in ("f1", "f3")}
    assert data["f1"]["pid"] == data["f3"]["pid"] == int(runs[0]) != os.getpid()
    summary = json.loads((out / "report.json").read_text())
    assert [f["id"] for f in summary["figures"]] == ["f1", "f2", "f3", "f4"]
    assert [v["id"] for v in summary["values"]] == ["v1"] and summary["values"][0]["agrees"]


def test_without_shares_every_item_is_a_unit_of_its_own():
    tasks = [(1.0, None, ("build_figure", (None, True, "x"))), (2.0, None, ("build_value", (True, "y")))]
    assert build._together(tasks, [0, 1]) == [[0], [1]]


def test_a_dead_worker_fails_every_item_of_its_unit(shared_build):
    rows = build._died("build_together", ((("build_figure", (shared_build, True, "f1")),
                                           ("build_value", (True, "v1"))),), RuntimeError("gone"))
    assert [r["id"] for r in rows] == ["f1", "v1"]
    assert all(r["status"] == "failed" and "worker process died: gone" in r["error"] for r in rows)
