"""Build the report: figures (PNG + SVG + data), values.json, derivation checks, index.html.

Each build is written into a folder of its own and published in one atomic step
(:mod:`reports.publish`), so a build killed at any moment, or ended by a full or read-only
disk, leaves the previous report whole.  ``--only`` rebuilds some items of the current report
(the others are carried over), so a partial build never replaces a complete report.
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


def build_figures(folder: Path, quick: bool, only) -> list[dict]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = []
    for fid in EXPECTED_FIGURES + tuple(sorted(set(FIGURES) - set(EXPECTED_FIGURES))):
        if only and fid not in only:
            continue
        spec = FIGURES.get(fid)
        if spec is None:
            rows.append({"id": fid, "status": "missing", "seconds": 0.0})
            continue
        start = time.perf_counter()
        _progress(f"{fid}: {spec.title}")
        try:
            data, hit = _cached("figure", fid, quick, lambda: spec.compute(quick))
            from continuation.plotting import style
            with style():   # colours named "C0", "C1", ... resolve when the figure is written
                fig = spec.plot(data)
                fig.savefig(folder / f"{fid}.png", dpi=110, bbox_inches="tight")
                fig.savefig(folder / f"{fid}.svg", bbox_inches="tight")
            plt.close(fig)
            (folder / f"{fid}.json").write_text(json.dumps(data, default=_jsonable))
            rows.append({"id": fid, "status": "built", "title": spec.title, "caption": spec.caption_for(data),
                         "method": spec.method, "cached": hit,
                         "seconds": round(time.perf_counter() - start, 3)})
        except OSError:  # the disk, not the builder: the whole build stops, the old report stays
            raise
        except Exception as exc:  # a failed builder is reported, never hidden
            rows.append({"id": fid, "status": "failed", "title": spec.title, "error": f"{type(exc).__name__}: {exc}",
                         "traceback": traceback.format_exc(limit=5),
                         "seconds": round(time.perf_counter() - start, 3)})
            _progress(f"{fid}: FAILED {type(exc).__name__}: {exc}")
    return rows


def draw(spec, data):
    """The figure of ``spec`` for ``data``, drawn in the project's palette (continuation.plotting);
    write it inside ``continuation.plotting.style()`` too, where "C0", "C1", ... are resolved."""
    from continuation.plotting import style
    with style():
        return spec.plot(data)


def build_values(quick: bool, only) -> list[dict]:
    rows = []
    for vid, spec in VALUES.items():
        if only and vid not in only:
            continue
        start = time.perf_counter()
        _progress(f"value {vid}")
        try:
            data, hit = _cached("value", vid, quick, lambda: _computed_json(spec.compute(quick)))
            computed = data["value"] / spec.scale
            published = float(spec.published)
            tolerance = spec.implied_tolerance()
            agrees = bool(math.isfinite(computed) and abs(computed - published) <= tolerance)
            second = data.get("second_value")
            rows.append({"id": vid, "status": "computed", "description": spec.description,
                         "published": spec.published, **_reference_columns(spec),
                         "computed": computed, "unit": spec.unit, "tolerance": tolerance,
                         "agrees": agrees, "reference": spec.reference, "method": data["method"],
                         "second_value": None if second is None else second / spec.scale,
                         "second_method": data.get("second_method", ""), "note": data.get("note", ""),
                         "reason": spec.reason if not agrees else "", "cached": hit,
                         "seconds": round(time.perf_counter() - start, 3)})
        except OSError:
            raise
        except Exception as exc:
            rows.append({"id": vid, "status": "failed", "description": spec.description,
                         "published": spec.published, **_reference_columns(spec),
                         "computed": None, "unit": spec.unit, "tolerance": spec.implied_tolerance(),
                         "agrees": False, "reference": spec.reference, "method": "", "reason": "",
                         "error": f"{type(exc).__name__}: {exc}",
                         "seconds": round(time.perf_counter() - start, 3)})
            _progress(f"value {vid}: FAILED {exc}")
    return rows


def _reference_columns(spec) -> dict:
    """Where the reference number comes from, in separate fields: printed in the thesis, or the
    thesis' closed form evaluated (None in the field that does not apply)."""
    return {"source": spec.source, "printed_in_thesis": spec.printed, "closed_form_evaluated": spec.closed_form,
            "headline": spec.headline, "figure": spec.figure}


def _computed_json(c) -> dict:
    return {"value": c.value, "method": c.method, "second_value": c.second_value,
            "second_method": c.second_method, "note": c.note}


def build_checks() -> list[dict]:
    from models.registry import all_models
    rows = []
    for name, cls in sorted(all_models().items()):
        start = time.perf_counter()
        _progress(f"derivation checks: {name}")
        try:
            checks = cls().derivation_checks()
        except Exception as exc:
            rows.append({"model": name, "name": "derivation_checks()", "identity": "", "passed": False,
                         "detail": f"{type(exc).__name__}: {exc}", "reference": ""})
            continue
        for c in checks:
            rows.append({"model": name, "name": c.name, "identity": c.identity, "passed": c.passed,
                         "detail": c.detail, "reference": c.reference,
                         "seconds": round(time.perf_counter() - start, 3)})
    return rows


def _jsonable(obj):
    """``json.dumps``' fallback: the project's one serialiser (numpy values, complex numbers
    as ``{"re": …, "im": …}``)."""
    from continuation.records import to_jsonable
    value = to_jsonable(obj)
    if value is obj:
        raise TypeError(f"not JSON serialisable: {type(obj).__name__}")
    return value


def environment() -> dict:
    import matplotlib
    import mpmath
    import numpy
    import scipy
    import sympy
    env = {"python": platform.python_version(), "platform": platform.platform(),
           "numpy": numpy.__version__, "scipy": scipy.__version__, "sympy": sympy.__version__,
           "mpmath": mpmath.__version__, "matplotlib": matplotlib.__version__,
           "cpus": os.cpu_count(), "code_version": cache.code_version()}
    try:
        import flint
        env["python-flint"] = flint.__version__
    except ImportError:
        env["python-flint"] = None
    return env


def check_only(only) -> None:
    """Refuse unknown ``--only`` ids, naming the valid ones (before any work)."""
    valid = set(EXPECTED_FIGURES) | set(FIGURES) | set(VALUES)
    unknown = sorted(set(only) - valid)
    if unknown:
        raise ValueError(f"--only: unknown id {', '.join(unknown)}; valid: {', '.join(sorted(valid))}")


def build_report(out: str, quick: bool = False, only=()) -> int:
    """Build into ``out`` and publish atomically.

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
            figures = build_figures(build, quick, set(only))
            values = build_values(quick, set(only))
            checks = build_checks() if not only else []
            if merge:
                figures, values, checks = _merged(target.current(), figures, values)
            summary = {"quick": quick, "seconds": round(time.perf_counter() - started, 2),
                       "environment": environment(), "figures": figures, "values": values,
                       "derivation_checks": checks}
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
              f"{len(checks) - len(failed_checks)}/{len(checks)} derivation checks pass")
    for label, items in (("computations failed", failed), ("figures not built", missing),
                         ("values disagreeing without a stated reason", disagree),
                         ("derivation checks failing", failed_checks)):
        if items:
            _progress(f"{label}: {', '.join(items)}")
    if failed:
        return 3
    return 0 if not (missing or disagree or failed_checks) else 1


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
