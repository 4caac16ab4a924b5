"""A small side-by-side timing harness.

A benchmark module ``benchmarks/bench_*.py`` defines ``CASES``: a list of :class:`Case`.
Cases with the same ``group`` are timed in the same run and compared with the case of that
group marked ``baseline=True``; the table reports each case's median time, the ratio to the
baseline median, and a short summary of what the case returned (so that a fast wrong answer
is visible).

Run::

    python benchmarks/harness.py                 # every benchmarks/bench_*.py
    python benchmarks/harness.py foundation -n 9 # benchmarks/bench_foundation.py, 9 repeats
    python -m benchmarks.harness foundation
"""
from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

HERE = Path(__file__).resolve().parent


@dataclass(frozen=True)
class Case:
    """One timed callable.

    Parameters
    ----------
    group : str
        Cases in a group are compared with each other.
    name : str
    run : callable
        ``run()`` does the work and returns something to summarise.
    baseline : bool
        The reference of its group (ratio 1).
    summary : callable, optional
        ``summary(result) -> str`` for the table (default: ``str(result)``).
    repeats : int or None
        Overrides the command-line repeat count (for slow baselines).
    target : float or None
        Target median in seconds (shown, never asserted).
    """

    group: str
    name: str
    run: Callable[[], Any]
    baseline: bool = False
    summary: Callable[[Any], str] | None = None
    repeats: int | None = None
    target: float | None = None


@dataclass(frozen=True)
class Result:
    case: Case
    times: tuple
    summary: str

    @property
    def median(self) -> float:
        return statistics.median(self.times)


def time_case(case: Case, repeats: int, warmup: int = 1) -> Result:
    """Run ``case`` ``warmup`` times untimed, then ``repeats`` times timed."""
    value = None
    for _ in range(warmup):
        value = case.run()
    times = []
    for _ in range(case.repeats or repeats):
        start = time.perf_counter()
        value = case.run()
        times.append(time.perf_counter() - start)
    text = case.summary(value) if case.summary else str(value)
    return Result(case, tuple(times), text)


def run_cases(cases: list[Case], repeats: int = 7, warmup: int = 1) -> list[Result]:
    return [time_case(c, repeats, warmup) for c in cases]


def _format_time(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:8.1f} us"
    if seconds < 1:
        return f"{seconds * 1e3:8.2f} ms"
    return f"{seconds:8.3f} s "


def table(results: list[Result]) -> str:
    """A text table: group, case, median, ratio to the group's baseline, target, summary."""
    baselines = {r.case.group: r.median for r in results if r.case.baseline}
    rows = [("group", "case", "median", "x baseline", "target", "n", "result")]
    for r in results:
        base = baselines.get(r.case.group)
        ratio = f"{r.median / base:.3g}" if base else "-"
        target = _format_time(r.case.target).strip() if r.case.target else "-"
        rows.append((r.case.group, r.case.name + (" [baseline]" if r.case.baseline else ""),
                     _format_time(r.median).strip(), ratio, target, str(len(r.times)), r.summary))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def load_cases(names: list[str]) -> list[Case]:
    """The ``CASES`` of ``benchmarks/bench_<name>.py`` for each name (all files if none)."""
    if str(HERE) not in sys.path:
        sys.path.insert(0, str(HERE))
    sys.modules.setdefault("harness", sys.modules[__name__])
    files = sorted(HERE.glob("bench_*.py")) if not names else [HERE / f"bench_{n}.py" for n in names]
    cases = []
    for path in files:
        if not path.exists():
            raise SystemExit(f"benchmark: no file {path.name} (available: "
                             f"{', '.join(p.stem[6:] for p in sorted(HERE.glob('bench_*.py')))})")
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        cases.extend(module.CASES)
    return cases


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="side-by-side timings with ratios to a baseline")
    parser.add_argument("names", nargs="*", help="benchmark files bench_<name>.py (default: all)")
    parser.add_argument("-n", "--repeats", type=int, default=7)
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error(f"--repeats must be >= 1; got {args.repeats}")
    results = run_cases(load_cases(args.names), repeats=args.repeats)
    print(table(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
