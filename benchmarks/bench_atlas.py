"""The (τg, ℓ/ℓc) atlas of rod-gravi: points per second, serial vs processes vs dask.

Per point: :func:`continuation.cli.atlas.sweep_point` (what ``motility sweep`` runs: the
notched-contour unstable-root count and the rightmost root in the model's Hopf box) over
``grid(tau_g=(3600, 180000, n), ell_over_ell_c=(0.3, 0.97, n))``, rows written as JSON lines to
a temporary directory.  The cases use 20 x 20 and 40 x 40 and report the rate (the full
100 x 100 atlas is ~6 times the 40 x 40 case); ``on_failure="record"``, and the summary counts
rows that failed, so a fast run that fails shows.

A revision of the engine can be timed beside the current one on the same 20 x 20 grid, in the
same run: with ``MOTILITY_BENCH_ATLAS_REVISION=<git revision>`` the group ``rod-gravi atlas
20x20 vs revision`` runs that revision (``git archive`` into a temporary directory, swept in a
child process with the revision first on ``sys.path``) and the current code the same way,
serial and with 2 processes, interleaved; the summary of each gives the rows' digest, so
that two revisions that differ in a row show it.

Every case is one timed run without a warm-up (they are long; the revision cases start a
fresh process anyway), and the in-process cases start cold (:func:`cold`: the evaluators'
remembered values of an earlier case are forgotten, else a second sweep of the same grid, and
the workers forked after it, would read them back).  The summaries give the CPU seconds of
the sweep (its process and its workers): on a machine shared with other jobs the wall time of
two processes depends on the share of the cores the scheduler gives them, the CPU time per
point much less.

Run: ``.venv/bin/python benchmarks/bench_atlas.py`` — or through the harness.
"""
from __future__ import annotations

import atexit
import functools
import importlib.util
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

try:
    from harness import Case
except ImportError:  # pragma: no cover - imported as benchmarks.bench_atlas
    from benchmarks.harness import Case

from continuation.cli.atlas import sweep_point
from continuation.atlas.sweep import grid, sweep

ANALYSIS = functools.partial(sweep_point, "rod-gravi", (),
                             (("tau_g", "tau_g"), ("ell_over_ell_c", "ell_over_ell_c")))
HAVE_DASK = importlib.util.find_spec("dask") is not None and importlib.util.find_spec("distributed") is not None
_OUT: list[Path] = []


def out_dir() -> Path:
    """A temporary directory for the rows, made on first use (not by worker imports)."""
    if not _OUT:
        _OUT.append(Path(tempfile.mkdtemp(prefix="motility-bench-atlas-")))
    return _OUT[0]


def points(n: int):
    return grid(tau_g=(3600.0, 180000.0, n), ell_over_ell_c=(0.3, 0.97, n))


def cold() -> None:
    """Forget the values the model's evaluators remember (scalar, mpmath and log caches), so
    that a run after another in the same process (and the workers forked from it) computes
    every point afresh instead of reading the earlier run's values back."""
    from continuation.cli.atlas import _equation_for
    _, equation = _equation_for("rod-gravi", ())
    clear = getattr(equation.log_f, "cache_clear", None)
    if clear is not None:
        clear()


def cpu_seconds() -> float:
    """CPU time of this process and of its finished children (user + system)."""
    own, children = (resource.getrusage(who) for who in (resource.RUSAGE_SELF,
                                                          resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def run(n: int, executor: str):
    def call():
        cold()
        start = cpu_seconds()
        result = sweep(points(n), ANALYSIS, executor=executor, max_workers=2,
                       on_failure="record", out=out_dir() / f"atlas-{n}-{executor}.jsonl",
                       resume=False, progress=False)
        return result, cpu_seconds() - start
    return call


def summary(outcome) -> str:
    result, cpu = outcome
    failed = [row for row in result.rows if row.get("error")]
    rows = [row for row in result.rows if not row.get("error")]
    unstable = [row["unstable_roots"] for row in rows if row["unstable_roots"]]
    lower = sum(bool(row.get("unstable_roots_lower_bound")) for row in rows)
    return (f"{result.total} points, {result.rate:.1f} pt/s, {cpu:.1f} s CPU "
            f"({result.total / cpu:.1f} pt per CPU s); rows: {len(rows) - len(unstable)} stable, "
            f"{len(unstable)} unstable (up to {max(unstable, default=0)} roots), {lower} of them "
            f"lower bounds, {len(failed)} failed")


ROOT = Path(__file__).resolve().parents[1]
#: a git revision to time beside the current code (environment), or None
REVISION = os.environ.get("MOTILITY_BENCH_ATLAS_REVISION") or None
#: the sweep a child process runs: grid, executor and output from argv, rows digested
_CHILD = """
import functools, hashlib, json, resource, sys
from continuation.cli.atlas import sweep_point
from continuation.atlas.sweep import grid, sweep
n, executor = int(sys.argv[1]), sys.argv[2]
analysis = functools.partial(sweep_point, "rod-gravi", (),
                             (("tau_g", "tau_g"), ("ell_over_ell_c", "ell_over_ell_c")))
result = sweep(grid(tau_g=(3600.0, 180000.0, n), ell_over_ell_c=(0.3, 0.97, n)), analysis,
               executor=executor, max_workers=2, on_failure="record", progress=False)
keys = ("unstable_roots", "unstable_roots_lower_bound", "certified", "error")
rows = [[r.get(k) for k in keys] + [None if r.get("spectral_abscissa") is None
                                    else round(r["spectral_abscissa"], 10)] for r in result.rows]
cpu = sum(u.ru_utime + u.ru_stime for u in (resource.getrusage(resource.RUSAGE_SELF),
                                            resource.getrusage(resource.RUSAGE_CHILDREN)))
print(json.dumps({"points": result.total, "failed": sum(bool(r.get("error")) for r in result.rows),
                  "digest": hashlib.sha256(json.dumps(rows).encode()).hexdigest()[:12],
                  "cpu": cpu}))
"""


def _source_tree(revision: str | None) -> Path:
    """The engine at ``revision`` (git archive into a temporary directory), or this checkout."""
    if revision is None:
        return ROOT
    target = Path(tempfile.mkdtemp(prefix="motility-bench-revision-"))
    atexit.register(shutil.rmtree, target, ignore_errors=True)
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", revision],
                             capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(target)], input=archive, check=True)
    return target


def run_in_child(tree: Path, n: int, executor: str):
    """The 20 x 20 sweep of the engine in ``tree``, in a fresh process (its own imports)."""
    def call():
        env = dict(os.environ, PYTHONPATH=str(tree))
        out = subprocess.run([sys.executable, "-c", _CHILD, str(n), executor], env=env,
                             capture_output=True, text=True, check=True, cwd=tempfile.gettempdir())
        return json.loads(out.stdout.strip().splitlines()[-1])
    return call


def child_summary(result) -> str:
    return (f"{result['points']} points, {result['failed']} failed, rows digest "
            f"{result['digest']}, {result['cpu']:.1f} s CPU (imports and workers included)")


def _revision_cases():
    if REVISION is None:
        return []
    trees = {"current": ROOT, REVISION: _source_tree(REVISION)}
    cases = []
    for executor in ("serial", "processes"):
        for label, tree in trees.items():
            cases.append(Case("rod-gravi atlas 20x20 vs revision",
                              f"{label}, {executor}" + (" (2)" if executor == "processes" else ""),
                              run_in_child(tree, 20, executor),
                              baseline=label == REVISION and executor == "serial",
                              summary=child_summary, repeats=1, warmup=0))
    return cases


def _cases():
    cases = _revision_cases()
    for n, executors in ((20, ("serial", "processes", "dask")), (40, ("serial", "processes", "dask"))):
        for executor in executors:
            if executor == "dask" and not HAVE_DASK:
                continue
            label = {"serial": "serial", "processes": "processes (2)",
                     "dask": "dask LocalCluster per call (2 workers)"}[executor]
            cases.append(Case(f"rod-gravi atlas {n}x{n}", label, run(n, executor),
                              baseline=executor == "serial", summary=summary, repeats=1,
                              warmup=0))
    return cases


CASES = _cases()


def main(skip: tuple = ()) -> int:
    from harness import table, time_case
    results = [time_case(c, c.repeats or 1, warmup=0) for c in CASES
               if (c.group, c.name) not in skip]
    print(table(results))
    print(f"\nrows in {out_dir()}\npoints per second (whole call) and speed-up over serial:")
    serial = {r.case.group: r.median for r in results if r.case.baseline}
    for r in results:
        n = len(points(int(r.case.group.split()[-1].split("x")[0])))
        base = serial.get(r.case.group)
        print(f"  {r.case.group:20s} {r.case.name:40s} {n / r.median:6.1f} pt/s"
              + (f"  x{base / r.median:.2f}" if base else ""))
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    skip = (("rod-gravi atlas 40x40", "serial"),) if "--skip-serial-40" in sys.argv else ()
    sys.exit(main(skip))
