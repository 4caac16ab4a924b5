"""Report build benchmark: ``motility report`` as a user runs it (a fresh process).

    .venv/bin/python benchmarks/harness.py report -n 3
    .venv/bin/python benchmarks/bench_report.py          # one timed run of each case

Cases (targets on an idle 2-core machine): the full build into a temporary folder with an
empty cache, in worker processes (target 30 s; the baseline); ``--quick`` with an empty cache
(target 10 s; PNG drawings only, no derivation checks); and an unchanged rebuild over the
cache the full build left (target 3 s).
With ``BENCH_REPORT_SEQUENTIAL=1`` also the full build in one process
(``MOTILITY_REPORT_JOBS=1``), which doubles the benchmark's cost.  Summaries count the
figures built, the values that agree and the derivation checks that pass, from the report
the run wrote, so a fast incomplete build shows, and give the CPU seconds of the build's
processes (on a shared machine the wall clock measures the other jobs too).
"""
from __future__ import annotations

import atexit
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def build(quick: bool = False, jobs: int | None = None, cache: Path | None = None) -> dict:
    """One ``motility report`` process into a temporary folder; its cache is ``cache`` (kept
    by the caller) or a fresh one.  Returns the report's counts."""
    scratch = Path(tempfile.mkdtemp(prefix="bench-report-"))
    try:
        env = dict(os.environ, MOTILITY_CACHE=str(cache or scratch / "cache"))
        if jobs is not None:
            env["MOTILITY_REPORT_JOBS"] = str(jobs)
        command = [sys.executable, "-m", "continuation.cli", "report", "--out", str(scratch / "report")]
        proc = subprocess.run(command + (["--quick"] if quick else []), cwd=ROOT, env=env,
                              capture_output=True, text=True, timeout=1800)
        if proc.returncode != 0:
            raise RuntimeError(f"motility report exited {proc.returncode}: {proc.stderr[-2000:]}")
        summary = json.loads((scratch / "report" / "report.json").read_text())
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    figures, values, checks = summary["figures"], summary["values"], summary["derivation_checks"]
    return {"figures": (sum(f["status"] == "built" for f in figures), len(figures)),
            "values": (sum(bool(v["agrees"]) for v in values), len(values)),
            "checks": (sum(bool(c["passed"]) for c in checks), len(checks)),
            "cached": sum(bool(f.get("cached")) for f in figures),
            "checks_run": summary.get("derivation_checks_run", True),
            "cpu_seconds": summary.get("cpu_seconds"), "load_average": (summary.get("load_average") or [None])[0]}


_WARM = Path(tempfile.gettempdir()) / f"bench-report-cache-{os.getpid()}"
atexit.register(shutil.rmtree, _WARM, True)


def full() -> dict:
    """The full build with an empty cache, which it leaves filled for :func:`rebuild`."""
    shutil.rmtree(_WARM, ignore_errors=True)
    return build(cache=_WARM)


def rebuild() -> dict:
    """The full build again over the cache of the last :func:`full` (the first call fills it
    when there is none)."""
    return build(cache=_WARM)


def _summary(counts: dict) -> str:
    (f, nf), (v, nv), (c, nc) = counts["figures"], counts["values"], counts["checks"]
    checks = f"{c}/{nc} checks pass" if counts["checks_run"] else "checks not run (--quick)"
    return (f"{f}/{nf} figures, {v}/{nv} values agree, {checks}, {counts['cached']} figures cached; "
            f"{counts['cpu_seconds']} CPU s in all processes, load {counts['load_average']} at its end")


try:
    from benchmarks.harness import Case
except ImportError:  # run as a script
    try:
        from harness import Case
    except ImportError:
        Case = None
if Case is not None:
    GROUP = "motility report, fresh process"
    # a build is a fresh process: nothing to warm up; the rebuild's cache is filled by the
    # full case, which runs before it in the first round (the harness interleaves a group);
    # three full builds, as this machine's speed can change by a third within a minute
    CASES = [Case(GROUP, "full, empty cache, worker processes", full, baseline=True, summary=_summary,
                  repeats=3, target=30.0, warmup=0),
             Case(GROUP, "--quick, empty cache", lambda: build(quick=True), summary=_summary,
                  target=10.0, warmup=0),
             Case(GROUP, "full, unchanged rebuild", rebuild, summary=_summary, target=3.0, warmup=0)]
    if os.environ.get("BENCH_REPORT_SEQUENTIAL"):   # the one-process build beside them (slow)
        CASES.insert(1, Case(GROUP, "full, empty cache, one process", lambda: build(jobs=1),
                             summary=_summary, repeats=1, warmup=0))


if __name__ == "__main__":
    for name, fn in (("full", full), ("full, one process", lambda: build(jobs=1)),
                     ("quick", lambda: build(quick=True)), ("unchanged rebuild", rebuild)):
        start = time.perf_counter()
        counts = fn()
        print(f"{name:18s} {time.perf_counter() - start:7.2f} s   {_summary(counts)}")
