"""Build the report: figures (PNG + SVG + data), values.json, derivation checks, index.html.

A quick build (``--quick``: coarse grids and short runs, for CI and a first look) draws the
PNG of each figure without its SVG and leaves out the models' sympy derivation checks, which
the full build runs (and the test suite runs model by model); its page says so.

Each build is written into a folder of its own and published in one atomic step
(:mod:`reports.publish`), so a build killed at any moment, or ended by a full or read-only
disk, leaves the previous report whole.  ``--only`` rebuilds some items of the current report
(the others are carried over), so a partial build never replaces a complete report.

The items (figures, values, each model's derivation checks) are independent: those the cache
holds (:mod:`reports.cache`, drawings included) are copied, the others computed in worker
processes, the longest first (:mod:`reports.parallel`); items that share a computation (their
spec's ``shares``: the three panels of Fig. 3.7, the planar rod's run) go to one worker together,
so it runs once; rows keep the registry's order.
"""
from __future__ import annotations

import json
import math
import os
import platform
import shutil
import sys
import time
import traceback
from pathlib import Path

from reports import cache
from reports.publish import ReportTarget
from reports.registry import EXPECTED_FIGURES, FIGURES, VALUES, load_all


def _progress(message: str) -> None:
    sys.stderr.write(f"[report] {message}\n")
    sys.stderr.flush()


def _cached(kind: str, id: str, quick: bool, compute):
    data = cache.load(kind, id, quick)
    if data is not None:
        return data, True
    data = compute()
    cache.store(kind, id, quick, data)
    return data, False


def _figure_ids(only) -> list[str]:
    ids = EXPECTED_FIGURES + tuple(sorted(set(FIGURES) - set(EXPECTED_FIGURES)))
    return [fid for fid in ids if not only or fid in only]


def build_figures(folder: Path, quick: bool, only) -> list[dict]:
    """Build the figures one after the other in this process (rows in registry order)."""
    return [build_figure(folder, quick, fid) for fid in _figure_ids(only)]


def build_figure(folder: Path, quick: bool, fid: str) -> dict:
    """One figure into ``folder``: its data (cached), its images (:func:`image_kinds`; cached
    with the data: the drawing is a function of the data and of the code in the key) and the
    data as JSON."""
    spec = FIGURES.get(fid)
    if spec is None:
        return {"id": fid, "status": "missing", "seconds": 0.0}
    start, cpu = time.perf_counter(), time.process_time()   # wall and this process's CPU (the load shows)
    _progress(f"{fid}: {spec.title}")
    try:
        data, hit = _cached("figure", fid, quick, lambda: spec.compute(quick))
        kinds = image_kinds(quick)
        drawn = [cache.load_bytes("figure", fid, quick, f".{kind}") for kind in kinds] if hit else [None]
        if any(raw is None for raw in drawn):
            _draw_and_store(spec, data, folder, quick)
        else:
            for kind, raw in zip(kinds, drawn):
                (folder / f"{fid}.{kind}").write_bytes(raw)
        (folder / f"{fid}.json").write_text(json.dumps(data, default=_jsonable))
        return {"id": fid, "status": "built", "title": spec.title, "caption": spec.caption_for(data),
                "method": spec.method, "cached": hit, "images": list(kinds),
                "seconds": round(time.perf_counter() - start, 3),
                "cpu_seconds": round(time.process_time() - cpu, 3)}
    except OSError:  # the disk, not the builder: the whole build stops, the old report stays
        raise
    except Exception as exc:  # a failed builder is reported, never hidden
        _progress(f"{fid}: FAILED {type(exc).__name__}: {exc}")
        return {"id": fid, "status": "failed", "title": spec.title, "error": f"{type(exc).__name__}: {exc}",
                "traceback": traceback.format_exc(limit=5), "seconds": round(time.perf_counter() - start, 3)}


def image_kinds(quick: bool) -> tuple[str, ...]:
    """The drawn forms of a figure, written beside its JSON data: the PNG the page shows and
    the SVG it links to; a quick build draws the PNG only (the SVG takes two fifths of the
    drawing, and the drawing a third of a quick build)."""
    return ("png",) if quick else ("png", "svg")


def _draw_and_store(spec, data, folder: Path, quick: bool) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from continuation.plotting import style
    with style():   # colours named "C0", "C1", ... resolve when the figure is written
        fig = spec.plot(data)
        fig.savefig(folder / f"{spec.id}.png", dpi=110, bbox_inches="tight")
        if "svg" in image_kinds(quick):
            fig.savefig(folder / f"{spec.id}.svg", bbox_inches="tight")
    plt.close(fig)
    for kind in image_kinds(quick):
        cache.store_bytes("figure", spec.id, quick, (folder / f"{spec.id}.{kind}").read_bytes(), f".{kind}")


def draw(spec, data):
    """The figure of ``spec`` for ``data``, drawn in the project's palette (continuation.plotting);
    write it inside ``continuation.plotting.style()`` too, where "C0", "C1", ... are resolved."""
    from continuation.plotting import style
    with style():
        return spec.plot(data)


def build_values(quick: bool, only) -> list[dict]:
    """Compute the values one after the other in this process (rows in registry order)."""
    return [build_value(quick, vid) for vid in VALUES if not only or vid in only]


def build_value(quick: bool, vid: str) -> dict:
    """One published value, computed (or cached) and compared with its reference."""
    spec = VALUES[vid]
    start, cpu = time.perf_counter(), time.process_time()
    _progress(f"value {vid}")
    try:
        data, hit = _cached("value", vid, quick, lambda: _computed_json(spec.compute(quick)))
        computed = data["value"] / spec.scale
        published = float(spec.published)
        tolerance = spec.implied_tolerance()
        agrees = bool(math.isfinite(computed) and abs(computed - published) <= tolerance)
        second = data.get("second_value")
        return {"id": vid, "status": "computed", "description": spec.description,
                "published": spec.published, **_reference_columns(spec),
                "computed": computed, "unit": spec.unit, "tolerance": tolerance,
                "agrees": agrees, "reference": spec.reference, "method": data["method"],
                "second_value": None if second is None else second / spec.scale,
                "second_method": data.get("second_method", ""), "note": data.get("note", ""),
                "reason": spec.reason if not agrees else "", "cached": hit,
                "seconds": round(time.perf_counter() - start, 3), "cpu_seconds": round(time.process_time() - cpu, 3)}
    except OSError:
        raise
    except Exception as exc:
        _progress(f"value {vid}: FAILED {exc}")
        return _failed_value(spec, f"{type(exc).__name__}: {exc}", round(time.perf_counter() - start, 3))


def _failed_value(spec, error: str, seconds: float) -> dict:
    """The row of a value that could not be computed (it fails the build)."""
    return {"id": spec.id, "status": "failed", "description": spec.description,
            "published": spec.published, **_reference_columns(spec),
            "computed": None, "unit": spec.unit, "tolerance": spec.implied_tolerance(),
            "agrees": False, "reference": spec.reference, "method": "", "reason": "",
            "error": error, "seconds": seconds}


def build_items(folder: Path, quick: bool, only, jobs: int | None = None, inherited=()):
    """(figure rows, value rows, derivation-check rows), each in registry order.

    Items whose results are all in the cache are copied here; the others are computed in
    ``jobs`` worker processes, the longest first (:func:`reports.parallel.run_longest_first`),
    by the seconds they took when last computed, else their registry ``cost``; the workers
    close the descriptors ``inherited`` (the build lock).
    """
    from reports.parallel import default_jobs, run_longest_first
    jobs = default_jobs() if jobs is None else int(jobs)
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1; got {jobs}")
    figure_ids = _figure_ids(only)
    value_ids = [vid for vid in VALUES if not only or vid in only]
    measured = cache.timings()

    def cost(kind: str, id: str, hint: float, mode: bool = quick) -> float:
        return measured.get(cache.timing_key(kind, id, mode), hint)

    # a task names its function (looked up in the worker, where a test's stand-in is the one seen)
    tasks = [(cost("figure", fid, getattr(FIGURES.get(fid), "cost", 0.0)), _task, ("build_figure", (folder, quick, fid)))
             for fid in figure_ids]
    tasks += [(cost("value", vid, 0.5), _task, ("build_value", (quick, vid))) for vid in value_ids]
    checks_from = len(tasks)
    if not only and not quick:   # a quick build leaves the derivation checks out
        if build_checks is _OWN_BUILD_CHECKS:   # a task per model, so that they spread over the workers
            tasks += [(cost("checks", name, 1.0, False), _task, ("build_model_checks", (name,)))
                      for name in _model_names()]
        else:                                   # a replaced build_checks (a test's stand-in) runs whole
            tasks.append((0.0, _task, ("build_checks", ())))
    fresh = [k for k, t in enumerate(tasks) if not _all_cached(*t[2])]
    results = {k: _task(*t[2]) for k, t in enumerate(tasks) if k not in frozenset(fresh)}
    started = time.perf_counter()
    units = _together(tasks, fresh)
    computed = run_longest_first([_unit_task(tasks, unit) for unit in units], jobs,
                                 lambda args, exc: _died(*args, exc),
                                 inherited=[fd for fd in inherited if fd is not None])
    for unit, result in zip(units, computed):
        results.update(zip(unit, result if len(unit) > 1 else [result]))
    _progress(f"computed {len(fresh)} items in {time.perf_counter() - started:.1f} s "
              f"({min(jobs, max(1, len(fresh)))} processes); {len(tasks) - len(fresh)} from the cache")
    rows = [results[k] for k in range(len(tasks))]
    figures = rows[:len(figure_ids)]
    values = rows[len(figure_ids):len(figure_ids) + len(value_ids)]
    checks = [row for rows_of_model in rows[checks_from:] for row in rows_of_model]
    times = {cache.timing_key("figure", r["id"], quick): r["seconds"] for r in figures
             if r["status"] == "built" and not r.get("cached")}
    times.update({cache.timing_key("value", r["id"], quick): r["seconds"] for r in values
                  if r["status"] == "computed" and not r.get("cached")})
    for k in fresh:
        model_rows = results[k]
        if tasks[k][2][0] == "build_model_checks" and model_rows:   # rows carry the seconds since the model's start
            times[cache.timing_key("checks", model_rows[0]["model"], False)] = max(
                float(row.get("seconds", 0.0)) for row in model_rows)
    cache.store_timings(times)
    return figures, values, checks


def _task(name: str, args: tuple):
    """Run the build step ``name`` of this module (in a worker or here)."""
    return globals()[name](*args)


def _shares(name: str, args: tuple) -> str:
    """The computation a task's item shares with others (its spec's ``shares``), or ""."""
    spec = (FIGURES.get(args[-1]) if name == "build_figure" else
            VALUES.get(args[-1]) if name == "build_value" else None)
    return getattr(spec, "shares", "") or ""


def _together(tasks: list, fresh: list[int]) -> list[list[int]]:
    """The fresh tasks in units of work: the items that share a computation form one unit
    (one worker builds them one after the other, so the computation runs once there), every
    other task is a unit of its own; in the order of ``fresh``."""
    units, by_name = [], {}
    for k in fresh:
        name = _shares(*tasks[k][2])
        if not name:
            units.append([k])
        elif name in by_name:
            by_name[name].append(k)
        else:
            by_name[name] = [k]
            units.append(by_name[name])
    return units


def _unit_task(tasks: list, unit: list[int]) -> tuple:
    """(expected seconds, function, args) of a unit: a single task as it is; several as one
    ``build_together`` call, expected to take the sum of their times (the first member's
    measured time holds the shared computation)."""
    if len(unit) == 1:
        return tasks[unit[0]]
    return (sum(tasks[k][0] for k in unit), _task, ("build_together", (tuple(tasks[k][2] for k in unit),)))


def build_together(members: tuple) -> list:
    """The results of several build steps ``(name, args)``, one after the other here."""
    return [_task(name, args) for name, args in members]


def _died(name: str, args: tuple, exc: BaseException):
    """The row of a task whose worker process died (the build reports it, exit 3)."""
    if name == "build_together":
        return [_died(member, member_args, exc) for member, member_args in args[0]]
    error = f"worker process died: {exc}"
    if name in ("build_checks", "build_model_checks"):
        model = args[0] if args else "all"
        _progress(f"derivation checks: {model}: FAILED, {error}")
        return [{"model": model, "name": "derivation_checks()", "identity": "", "passed": False,
                 "detail": error, "reference": ""}]
    item = args[-1]
    _progress(f"{item}: FAILED, {error}")
    if name == "build_figure":
        return {"id": item, "status": "failed", "title": FIGURES[item].title, "error": error, "seconds": 0.0}
    return _failed_value(VALUES[item], error, 0.0)


def _all_cached(name: str, args: tuple) -> bool:
    """Whether everything the task produces is in the cache already (then it is copied in
    this process, not handed to a worker)."""
    if name == "build_figure":
        _, quick, fid = args
        return fid in FIGURES and all(cache.entry("figure", fid, quick, suffix).exists()
                                      for suffix in (".json",) + tuple(f".{k}" for k in image_kinds(quick)))
    if name == "build_value":
        quick, vid = args
        return cache.entry("value", vid, quick).exists()
    if name == "build_model_checks":
        return cache.entry("checks", args[0], False).exists()
    return False


def _reference_columns(spec) -> dict:
    """Where the reference number comes from, in separate fields: printed in the thesis, or the
    thesis' closed form evaluated (None in the field that does not apply)."""
    return {"source": spec.source, "printed_in_thesis": spec.printed, "closed_form_evaluated": spec.closed_form,
            "headline": spec.headline, "figure": spec.figure}


def _computed_json(c) -> dict:
    return {"value": c.value, "method": c.method, "second_value": c.second_value,
            "second_method": c.second_method, "note": c.note}


def build_checks() -> list[dict]:
    """Every model's derivation checks, one model after the other in this process."""
    return [row for name in _model_names() for row in build_model_checks(name)]


def _model_names() -> list[str]:
    from models.registry import all_models
    return sorted(all_models())


def build_model_checks(name: str) -> list[dict]:
    """One model's derivation checks (cached: sympy is not rerun on an unchanged build)."""
    from models.registry import all_models
    start = time.perf_counter()
    _progress(f"derivation checks: {name}")
    cached = cache.load("checks", name, False)
    if cached is not None:
        return cached
    try:
        checks = all_models()[name]().derivation_checks()
    except Exception as exc:   # not cached: a failure is retried on the next build
        return [{"model": name, "name": "derivation_checks()", "identity": "", "passed": False,
                 "detail": f"{type(exc).__name__}: {exc}", "reference": ""}]
    rows = json.loads(json.dumps([
        {"model": name, "name": c.name, "identity": c.identity, "passed": c.passed,
         "detail": c.detail, "reference": c.reference, "seconds": round(time.perf_counter() - start, 3)}
        for c in checks], default=_jsonable))
    cache.store("checks", name, False, rows)
    return rows


#: the module's own build_checks (a replaced one, e.g. a test's stand-in, is called whole)
_OWN_BUILD_CHECKS = build_checks


def _jsonable(obj):
    """``json.dumps``' fallback: the project's one serialiser (numpy values, complex numbers
    as ``{"re": …, "im": …}``)."""
    from continuation.records import to_jsonable
    value = to_jsonable(obj)
    if value is obj:
        raise TypeError(f"not JSON serialisable: {type(obj).__name__}")
    return value


def environment() -> dict:
    """Versions of Python, the platform and the numerical packages, read from the installed
    distributions' metadata (importing sympy and matplotlib here only to read their versions
    would cost the build's serial tail most of a second)."""
    from importlib.metadata import PackageNotFoundError, version

    def installed(name: str) -> str | None:
        try:
            return version(name)
        except PackageNotFoundError:
            return None
    env = {"python": platform.python_version(), "platform": platform.platform(),
           **{name: installed(name) for name in ("numpy", "scipy", "sympy", "mpmath", "matplotlib")},
           "cpus": os.cpu_count(), "code_version": cache.code_version()}
    env["python-flint"] = installed("python-flint")
    return env


def check_only(only) -> None:
    """Refuse unknown ``--only`` ids, naming the valid ones (before any work)."""
    valid = set(EXPECTED_FIGURES) | set(FIGURES) | set(VALUES)
    unknown = sorted(set(only) - valid)
    if unknown:
        raise ValueError(f"--only: unknown id {', '.join(unknown)}; valid: {', '.join(sorted(valid))}")


def build_report(out: str, quick: bool = False, only=(), jobs: int | None = None) -> int:
    """Build into ``out`` and publish atomically.

    The items are computed in ``jobs`` worker processes (default: one per core, at most 4;
    :mod:`reports.parallel`), the most expensive first; ``jobs=1`` builds in this process.

    Returns 0 when complete and consistent; 3 when a figure or value could not be computed
    (its error is in the report, and the build does not pass); 1 when a value disagrees
    without a stated reason, a figure is missing or a derivation check fails.  Raises
    ValueError (exit 2) for an ``out`` motility did not create or unknown ``only`` ids, OSError
    (exit 3) when the disk refuses the build; in both cases the previous report stays.
    """
    load_all()
    check_only(only)
    target = ReportTarget(out)
    out_path = target.out
    started = time.perf_counter()
    with target:
        previous = target.manifest()
        build = target.new_build()
        try:
            # --only over a complete report: rebuild those items, carry the rest over
            merge = bool(only) and previous is not None and previous.get("complete")
            if merge and bool(previous.get("quick")) != bool(quick):
                mode = "with" if previous.get("quick") else "without"
                raise ValueError(f"--only: the report in {out_path} was built {mode} --quick; "
                                 f"rebuild items in the same mode, or rebuild it whole")
            if merge:
                _carry_over(target.current(), build)
            figures, values, checks = build_items(build, quick, set(only), jobs,
                                                  inherited=(target.lock_descriptor,))
            if merge:
                figures, values, checks = _merged(target.current(), figures, values)
            summary = {"quick": quick, "seconds": round(time.perf_counter() - started, 2),
                       "cpu_seconds": _cpu_seconds(), "load_average": _load_average(),
                       "environment": environment(), "figures": figures, "values": values,
                       "derivation_checks": checks, "derivation_checks_run": not quick}
            (build / "values.json").write_text(json.dumps({"values": values, "derivation_checks": checks},
                                                          indent=1, default=_jsonable))
            (build / "report.json").write_text(json.dumps(summary, indent=1, default=_jsonable))
            from reports.html import render_index
            (build / "index.html").write_text(render_index(summary))
            complete = not only or bool(merge)
            target.publish(build, {"complete": complete, "quick": quick, "only": sorted(only),
                                   "code_version": cache.code_version(),
                                   "files": sorted(p.name for p in build.iterdir())})
        except BaseException:
            target.discard(build)
            raise
    missing = [f["id"] for f in figures if f["status"] != "built"]
    failed = [f["id"] for f in figures if f["status"] == "failed"] + [v["id"] for v in values if v["status"] == "failed"]
    disagree = [v["id"] for v in values if v["status"] != "failed" and not v["agrees"] and not v.get("reason")]
    failed_checks = [f"{c['model']}: {c['name']}" for c in checks if not c["passed"]]
    _progress(f"wrote {out_path}/index.html in {summary['seconds']} s: "
              f"{len(figures) - len(missing)}/{len(figures)} figures, "
              f"{sum(v['agrees'] for v in values)}/{len(values)} values agree, "
              + (f"{len(checks) - len(failed_checks)}/{len(checks)} derivation checks pass" if not quick
                 else "derivation checks not run (--quick)"))
    for label, items in (("computations failed", failed), ("figures not built", missing),
                         ("values disagreeing without a stated reason", disagree),
                         ("derivation checks failing", failed_checks)):
        if items:
            _progress(f"{label}: {', '.join(items)}")
    if failed:
        return 3
    return 0 if not (missing or disagree or failed_checks) else 1


def _cpu_seconds() -> float:
    """CPU seconds of this process and its finished workers so far (the wall-clock seconds
    of a build on a shared machine say more about the other jobs than about the build)."""
    import resource
    own, workers = (resource.getrusage(who) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
    return round(own.ru_utime + own.ru_stime + workers.ru_utime + workers.ru_stime, 2)


def _load_average() -> list[float] | None:
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except OSError:
        return None


def _carry_over(current: Path, build: Path) -> None:
    """Copy the current report's files into a new build (copies, not links: the new build
    rewrites some of them, and the current report must not change under its readers)."""
    from reports.publish import MARKER
    for path in current.iterdir():
        if path.is_file() and path.name != MARKER:
            shutil.copy2(path, build / path.name)


def _merged(current: Path, figures: list[dict], values: list[dict]):
    """The current report's rows with the rebuilt ones put in their place."""
    old = json.loads((current / "report.json").read_text())
    new_figures = {f["id"]: f for f in figures}
    new_values = {v["id"]: v for v in values}
    merged_figures = [new_figures.pop(f["id"], f) for f in old.get("figures", [])] + list(new_figures.values())
    merged_values = [new_values.pop(v["id"], v) for v in old.get("values", [])] + list(new_values.values())
    return merged_figures, merged_values, old.get("derivation_checks", [])
