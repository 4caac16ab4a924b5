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
    python -m benchmarks.run [NAME ...]          # what ``make bench`` runs: --save --readme

No regression goes unnoticed: ``--save`` keeps each case's median in
``benchmarks/last_medians.json`` (merged: files not run keep their entries) and every run
prints the ratio of the new median to the stored one ("x last"); ``--readme`` rewrites the
tables of ``benchmarks/README.md`` between ``<!-- bench:NAME -->`` and ``<!-- /bench:NAME -->``
from the run, so that no number there is typed by hand.
"""
from __future__ import annotations

import argparse
import dataclasses
import datetime
import importlib.util
import json
import os
import re
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

HERE = Path(__file__).resolve().parent
#: last medians per case (``--save``), compared with by every run
LAST = HERE / "last_medians.json"
README = HERE / "README.md"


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
    warmup : int or None
        Overrides the untimed warm-up runs (e.g. 0 for a case that starts a fresh process
        each time, where a warm-up warms nothing and doubles the cost).
    source : str
        The benchmark file's short name (``fig37`` for ``bench_fig37.py``), set on loading.
    """

    group: str
    name: str
    run: Callable[[], Any]
    baseline: bool = False
    summary: Callable[[Any], str] | None = None
    repeats: int | None = None
    target: float | None = None
    warmup: int | None = None
    source: str = ""

    @property
    def key(self) -> str:
        """The case's name in ``last_medians.json``."""
        return f"{self.source}: {self.group} / {self.name}"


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
    return run_cases([case], repeats, warmup)[0]


def run_cases(cases: list[Case], repeats: int = 7, warmup: int = 1) -> list[Result]:
    """Time every case, the cases of a group interleaved: after the warm-ups, round r runs
    each case of the group once (a case with fewer ``repeats`` drops out after its last), so
    that a change of the machine's load falls on all of them alike and their ratios hold.
    Results in the order of ``cases``."""
    groups: dict[tuple, list[int]] = {}
    for i, case in enumerate(cases):
        groups.setdefault((case.source, case.group), []).append(i)
    times: list[list[float]] = [[] for _ in cases]
    values: list[Any] = [None] * len(cases)
    for members in groups.values():
        for i in members:
            for _ in range(warmup if cases[i].warmup is None else cases[i].warmup):
                values[i] = cases[i].run()
        rounds = max(cases[i].repeats or repeats for i in members)
        for r in range(rounds):
            for i in members:
                if r < (cases[i].repeats or repeats):
                    start = time.perf_counter()
                    values[i] = cases[i].run()
                    times[i].append(time.perf_counter() - start)
    return [Result(case, tuple(t), case.summary(v) if case.summary else str(v))
            for case, t, v in zip(cases, times, values)]


def _format_time(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:8.1f} us"
    if seconds < 1:
        return f"{seconds * 1e3:8.2f} ms"
    return f"{seconds:8.3f} s "


def _rows(results: list[Result], last: dict | None):
    baselines = {(r.case.source, r.case.group): r.median for r in results if r.case.baseline}
    header = ["group", "case", "median", "x baseline", "x last", "target", "n", "result"]
    rows = []
    for r in results:
        base = baselines.get((r.case.source, r.case.group))
        ratio = f"{r.median / base:.3g}" if base else "-"
        before = (last or {}).get(r.case.key)
        vs_last = f"{r.median / before['median_s']:.3g}" if before else "-"
        target = _format_time(r.case.target).strip() if r.case.target else "-"
        rows.append([r.case.group, r.case.name + (" [baseline]" if r.case.baseline else ""),
                     _format_time(r.median).strip(), ratio, vs_last, target,
                     str(len(r.times)), r.summary])
    return header, rows


def table(results: list[Result], last: dict | None = None) -> str:
    """A text table: group, case, median, ratio to the group's baseline, ratio to the last
    stored median, target, repeats, summary."""
    header, rows = _rows(results, last)
    rows = [header] + rows
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def markdown_table(results: list[Result], last: dict | None = None) -> str:
    """The same table in Markdown, for the README."""
    header, rows = _rows(results, last)
    def cell(text):
        return text.replace("|", "\\|")
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def load_last(path: Path = LAST) -> dict:
    """``{case key: {"median_s", "n", "saved"}}`` from the last ``--save`` (empty if none)."""
    if not path.exists():
        return {}
    return json.loads(path.read_text())["cases"]


def save_last(results: list[Result], path: Path = LAST) -> None:
    """Merge this run's medians into ``path`` (cases not run keep their entries)."""
    cases = load_last(path)
    saved = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load = round(os.getloadavg()[0], 2) if hasattr(os, "getloadavg") else None
    for r in results:
        cases[r.case.key] = {"median_s": r.median, "n": len(r.times), "saved": saved,
                             "load_average": load}
    path.write_text(json.dumps({"cases": dict(sorted(cases.items()))}, indent=1) + "\n")


def _conditions() -> str:
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return f"{when}, {os.cpu_count()} cores, load average {load:.1f} at the end of the run"


def update_readme(results: list[Result], last: dict, path: Path = README) -> list[str]:
    """Replace the text between ``<!-- bench:NAME -->`` and ``<!-- /bench:NAME -->`` by the
    table of the cases of ``bench_NAME.py`` in ``results``; returns the names rewritten."""
    text = path.read_text()
    done = []
    for source in sorted({r.case.source for r in results}):
        pattern = re.compile(rf"(<!-- bench:{source} -->\n).*?(<!-- /bench:{source} -->)", re.S)
        if not pattern.search(text):
            continue
        mine = [r for r in results if r.case.source == source]
        body = (f"Generated by `make bench` ({_conditions()}; medians, ratios from the same "
                f"run):\n\n{markdown_table(mine, last)}\n")
        text = pattern.sub(lambda m: m.group(1) + body + m.group(2), text)
        done.append(source)
    path.write_text(text)
    return done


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
        cases.extend(dataclasses.replace(c, source=path.stem[6:]) for c in module.CASES)
    return cases


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="side-by-side timings with ratios to a baseline")
    parser.add_argument("names", nargs="*", help="benchmark files bench_<name>.py (default: all)")
    parser.add_argument("-n", "--repeats", type=int, default=7)
    parser.add_argument("--save", action="store_true",
                        help=f"store the medians in {LAST.name} for the next run's 'x last'")
    parser.add_argument("--readme", action="store_true",
                        help="rewrite the generated tables of benchmarks/README.md")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error(f"--repeats must be >= 1; got {args.repeats}")
    last = load_last()
    results = run_cases(load_cases(args.names), repeats=args.repeats)
    print(table(results, last))
    if args.readme:
        done = update_readme(results, last)
        print(f"\nREADME tables rewritten: {', '.join(done) or 'none'}")
    if args.save:
        save_last(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
