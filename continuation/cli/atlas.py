"""``motility boundary`` (two-parameter Hopf continuation) and ``motility sweep`` (atlases)."""
from __future__ import annotations

import functools
import hashlib
import math
import sys
from pathlib import Path

from continuation.cli._common import (UsageError, emit_json, equation_parameter,
                                      make_model, parse_range, parse_settings)
from continuation.cli._checks import check_output_file
from continuation.cli.protocol import equation_of
from continuation.errors import NumericalFailure


def register(sub) -> None:
    p = sub.add_parser("boundary", help="stability boundary in two parameters (pseudo-arclength)")
    p.add_argument("model")
    p.add_argument("--x", required=True)
    p.add_argument("--x-range", required=True, metavar="A:B")
    p.add_argument("--y", required=True)
    p.add_argument("--y-range", required=True, metavar="C:D")
    p.add_argument("--set", action="append", metavar="K=V", default=[])
    p.add_argument("--points", type=int, help="about this many points per curve")
    p.add_argument("--csv", metavar="F")
    p.add_argument("--plot", metavar="F")
    p.add_argument("--regions", type=int, default=20, metavar="N",
                   help="N×N grid for the stable node / spiral / unstable regions of the plot (0: none)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run_boundary)

    p = sub.add_parser("sweep", help="unstable-root count over a parameter grid (resumable)")
    p.add_argument("model")
    p.add_argument("--grid", action="append", required=True, metavar="P=A:B:N")
    p.add_argument("--set", action="append", metavar="K=V", default=[])
    p.add_argument("--executor", default="serial", help="serial | processes | dask | dask:ADDRESS")
    p.add_argument("--out", metavar="F", help="JSON-lines results (resumed when it exists)")
    p.add_argument("--plot", metavar="F", help="heat map with the Hopf boundary drawn over it")
    p.add_argument("--exact", action="store_true",
                   help="count each point in ball arithmetic (python-flint): certified per point")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run_sweep)


def _axis(model, equation, name, text, option):
    lo_raw, hi_raw = parse_range(text, option)
    eq_name, (lo, hi) = equation_parameter(model, equation, name, (lo_raw, hi_raw))
    if not lo < hi:
        raise UsageError(f"{option}: need A < B for {name}, got {text!r}")
    return eq_name, lo, hi


#: the most points of a ``sweep`` grid (all axes together) and of one axis
MAX_SWEEP_POINTS = 100_000
#: largest ``--regions`` N (an N × N grid of rightmost-root computations) and ``--points``
MAX_REGIONS = 200
MAX_CURVE_POINTS = 10_000


def _check_boundary_sizes(args) -> None:
    if not 0 <= args.regions <= MAX_REGIONS:
        raise UsageError(f"--regions must be an integer in [0, {MAX_REGIONS}] (0: no regions); "
                         f"got {args.regions}")
    if args.points is not None and not 2 <= args.points <= MAX_CURVE_POINTS:
        raise UsageError(f"--points must be an integer in [2, {MAX_CURVE_POINTS}]; got {args.points}")
    for option in ("csv", "plot"):
        if getattr(args, option) is not None:
            check_output_file(getattr(args, option), f"--{option}")


def run_boundary(args) -> int:
    from continuation.boundaries.scan import covers, regions, stability_boundary
    from continuation.boundaries.problem import BoundaryProblem
    _check_boundary_sizes(args)
    model = make_model(args.model, args.set)
    equation = equation_of(model, "boundary")
    x = _axis(model, equation, args.x, args.x_range, "--x-range")
    y = _axis(model, equation, args.y, args.y_range, "--y-range")
    if x[0] == y[0]:
        raise UsageError("--x/--y: need two different parameters")
    box = equation.box
    scanned = stability_boundary(equation, x, y, box=box, points=args.points)
    curves = list(scanned)
    # a model may label its Hopf curves and know of further boundaries (the rods' flutter
    # pair and near-zero root family); stability_boundary keeps each curve once, by geometry
    kinds = ["real" if c.kind == "real" else model.boundary_kind(equation, c) for c in curves]
    notes = {}
    problem = BoundaryProblem(equation, x=x, y=y, values={})
    unresolved = []
    for kind, more, note in model.extra_boundaries(equation, x, y):
        notes[kind] = note
        # a model's boundary that knows it falls short somewhere (e.g. a family member left
        # unstable above the traced curves) makes the result incomplete
        unresolved += list(getattr(more, "unresolved", ()))
        for c in more:
            if not any(covers(d, c, problem) or covers(c, d, problem) for d in curves):
                curves = curves + [c]
                kinds.append(kind)
    region = _stable_region(problem, curves, scanned)
    region_map = None
    if args.plot and args.regions and not notes:
        # (a model with boundaries of its own, like the rods' root family, has roots outside
        # its box that the rightmost root there does not see: only the stable region is drawn)
        region_map = regions(equation, x, y, n=args.regions, box=box)
    if args.csv:
        from continuation.boundaries.tracer import write_csv
        write_csv(curves, args.csv, kinds=kinds,
                  time_unit=lambda xv, yv: equation.bind({x[0]: xv, y[0]: yv}).time_unit())
    if args.plot:
        _plot_boundary(model, curves, kinds, region_map, region, scanned, x, y, args.plot)
    payload = {"model": model.name, "x": x[0], "y": y[0], "x_range": [x[1], x[2]], "y_range": [y[1], y[2]],
               "curves": [{**c.as_json(), "kind": k} for k, c in zip(kinds, curves)],
               "evaluations_per_point": [c.evaluations_per_point for c in curves],
               "complete": scanned.complete and not unresolved,
               "failed_scan_lines": list(scanned.failures), "unresolved": unresolved,
               "partial_scan_lines": list(scanned.partial),
               "stable_region": region if isinstance(region, dict) else
               _region_json(region, scanned.complete and not unresolved)}
    if notes:
        payload["notes"] = notes
        payload["region"] = ("stable where every curve is crossed on its stable side: the flutter "
                             "pair and each member of the root family stable (the family's "
                             "curves bound it from below in growth time)")
    if args.json:
        emit_json(payload)
    else:
        print(f"{model.name}: {len(curves)} boundary curve(s) in {x[0]} × {y[0]}")
        for k, c in zip(kinds, curves):
            what = ("real root through ω = 0" if k == "real"
                    else f"ξ from {c.xi.min():.6g} to {c.xi.max():.6g}")
            print(f"  {k}: {len(c)} points, {what}, stop: {', '.join(c.status)}")
        for kind, note in notes.items():
            print(f"  {kind}: {note}")
        print(f"  stable region: {_region_line(region, scanned)}")
        for line in unresolved:
            print(f"  unresolved (the curves fall short there): {line}")
        for line in scanned.failures:
            print(f"  failed scan line (a curve may be missing): {line}")
        for line in scanned.partial:
            print(f"  partial scan line: {line}")
    return 0


def _stable_region(problem, curves, scanned):
    """The stable region from the curves and counts (StableRegion), or ``{"error": ...}``
    when its counts cannot be made for this equation."""
    from continuation.boundaries.stable_region import stable_region
    try:
        return stable_region(problem, curves)
    except (NumericalFailure, ValueError) as exc:
        return {"error": f"stable region not computed: {exc}", "complete": False}


def _region_json(region, curves_complete: bool) -> dict:
    out = region.as_json()
    # the region is only as complete as the curves: a scan line that failed may hide one
    out["curves_complete"] = bool(curves_complete)
    out["complete"] = bool(region.complete and curves_complete)
    return out


def _region_line(region, scanned) -> str:
    if isinstance(region, dict):
        return region["error"]
    made = len(region.counts)
    text = (f"{len(region.pieces)} piece(s), decided by {made} count(s) and the crossing "
            f"directions; {'complete' if region.complete and scanned.complete else 'incomplete'}")
    if not scanned.complete:
        text += " (a scan line failed: a curve may be missing)"
    if region.disagreements:
        text += f"; {len(region.disagreements)} disagreement(s): {region.disagreements[0]}"
    if region.count_disagreements:
        text += (f"; {len(region.count_disagreements)} count(s) differ inside the unstable part "
                 "(verdicts agree)")
    if not region.certified:
        text += "; the counts are not proofs (certified: false)"
    return text


def _plot_boundary(model, curves, kinds, region_map, region, scanned, x, y, path) -> None:
    """The curves, labelled by kind, over the shaded stable region."""
    from continuation.plotting import plot_boundary
    shaded = None if isinstance(region, dict) else region
    title = f"{model.name}: Hopf boundary"
    if shaded is not None:
        title += ", stable region shaded" + ("" if shaded.complete and scanned.complete
                                             else " (incomplete)")
    plot_boundary(curves, region_map, path=path, title=title, xlabel=x[0], ylabel=y[0],
                  labels=["real root at 0" if k == "real" else f"{k}, ξ ≈ {c.xi[0]:.3g}"
                          for k, c in zip(kinds, curves)], stable_region=shaded)


def _parse_grid(model, equation, text):
    if "=" not in text:
        raise UsageError(f"--grid: expected P=A:B:N, got {text!r}")
    name, spec = text.split("=", 1)
    parts = spec.split(":")
    if len(parts) != 3:
        raise UsageError(f"--grid: expected P=A:B:N, got {text!r}")
    try:
        n = int(parts[2])
    except ValueError:
        raise UsageError(f"--grid: N must be an integer in [1, {MAX_SWEEP_POINTS}] in {text!r}") from None
    if not 1 <= n <= MAX_SWEEP_POINTS:
        raise UsageError(f"--grid: N must be an integer in [1, {MAX_SWEEP_POINTS}] in {text!r}")
    parameter = model.parameter_map.get(name) or next((a.parameter for a in model.aliases if a.name == name), None)
    if parameter is None:
        raise UsageError(f"--grid: unknown parameter {name!r} for model {model.name}")
    lo, hi = parameter.parse(parts[0]), parameter.parse(parts[1])
    if n == 1 and lo != hi:
        raise UsageError(f"--grid: N = 1 is a single point; give A = B (or N ≥ 2) for {name}, "
                         f"got {text!r}")
    if n > 1 and not lo < hi:
        # reversed or empty (y=0.5:0.5:3 would be three copies of one point), as hopf refuses
        raise UsageError(f"--grid: need A < B for {name} with N = {n} points, got {text!r}")
    eq_name, _ = equation_parameter(model, equation, name, (parts[0],))
    import numpy as np   # here, not at import: `motility --help` does not load numpy
    return name, eq_name, [float(v) for v in np.linspace(lo, hi, n)]


@functools.lru_cache(maxsize=8)
def _equation_for(model_spec: str, settings: tuple):
    model = make_model(model_spec, [f"{k}={v}" for k, v in settings])
    return model, equation_of(model)


def sweep_point(model_spec: str, settings: tuple, names: tuple, point: dict, *,
                exact: bool = False) -> dict:
    """Per-point analysis of ``motility sweep`` (module level, so processes and dask can pickle it).

    ``model_spec`` is what the command line was given: a registered name or ``path.py:NAME``;
    ``exact`` counts in ball arithmetic (``sweep --exact``: ``certified`` per point)."""
    from continuation.boundaries.scan import point_analysis
    model, equation = _equation_for(model_spec, settings)
    eq_point = {}
    for cli_name, eq_name in names:
        eq_point[eq_name] = equation_parameter(model, equation, cli_name, (repr(point[cli_name]),))[1][0]
    row = point_analysis(equation, eq_point, exact=exact)
    return {k: row[k] for k in ("unstable_roots", "unstable_roots_lower_bound", "spectral_abscissa",
                                "certified", "rightmost_im", "method", "rightmost_failure")}


def _prepare_sweep_point(model_spec: str, settings: tuple, names: tuple, *,
                         exact: bool = False) -> None:
    """What every :func:`sweep_point` call of a process needs first: the engine's modules
    (scipy.optimize among them, ~1 s to import) and the model's equation, built once.  The
    sweep runs it in the parent before its workers fork (:func:`continuation.atlas.sweep.prepare`),
    so they inherit both instead of paying for them in their first task."""
    import continuation.boundaries.scan  # noqa: F401  (point_analysis and what it imports)
    import continuation.certificates.certify  # noqa: F401
    import continuation.roots.box  # noqa: F401
    _equation_for(model_spec, settings)


sweep_point.prepare = _prepare_sweep_point


def _swept_targets(model, axes) -> set[str]:
    """Every model parameter a grid axis sets: its name, its equation name, an alias' target."""
    names = set()
    for cli_name, eq_name, _ in axes:
        names |= {cli_name, eq_name}
        names |= {a.target for a in model.aliases if a.name in (cli_name, eq_name)}
    return names


def sweep_spec(model, axes, exact: bool = False) -> dict:
    """What the rows of ``motility sweep`` depend on besides the grid point (the resume key).

    The model, every fixed parameter value (SI, after --set), the per-point analysis and the
    code version of the computation: a results file written under another of these is
    refused rather than resumed.
    """
    swept = _swept_targets(model, axes)
    fixed = {k: v for k, v in sorted(model.values.items()) if k not in swept}
    return {"model": model.name, "fixed": fixed,
            "analysis": "point_analysis, ball arithmetic" if exact else "point_analysis",
            "code": code_version(type(model))}


def code_version(model_class) -> str:
    """A digest of the engine's sources and of the model's package (or its own file)."""
    import continuation
    module = sys.modules[model_class.__module__]
    roots = [Path(continuation.__file__).parent]
    top = sys.modules.get(model_class.__module__.split(".")[0])
    if top is not None and getattr(top, "__path__", None):
        roots.append(Path(list(top.__path__)[0]))
    elif getattr(module, "__file__", None):
        roots.append(Path(module.__file__))
    digest = hashlib.sha256()
    for root in roots:
        files = sorted(root.rglob("*.py")) if root.is_dir() else [root]
        for path in files:
            digest.update(path.name.encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def run_sweep(args) -> int:
    from continuation.atlas.sweep import Sweep, SweepOptions, grid
    # a point whose analysis fails numerically is recorded with its error (and redone on resume);
    # the sweep goes on, and the command exits 3 at the end naming the failed points
    options = SweepOptions(executor=args.executor, on_failure="record")  # checked before any work
    if args.out is not None:
        check_output_file(args.out, "--out")
    if args.plot is not None:
        check_output_file(args.plot, "--plot")
    model = make_model(args.model, args.set)
    equation = equation_of(model, "sweep")
    axes = [_parse_grid(model, equation, g) for g in args.grid]
    if len({a[0] for a in axes}) != len(axes):
        raise UsageError("--grid: each parameter at most once")
    settings = parse_settings(args.set)
    for cli_name, eq_name, _ in axes:
        clash = _swept_targets(model, [(cli_name, eq_name, None)]) & set(settings)
        if clash:
            raise UsageError(f"--set: {', '.join(sorted(clash))} is swept by --grid {cli_name}; "
                             f"give it in one of the two")
    total = math.prod(len(values) for _, _, values in axes)
    if total > MAX_SWEEP_POINTS:
        raise UsageError(f"--grid: at most {MAX_SWEEP_POINTS} points in all; got {total} "
                         f"({' x '.join(str(len(v)) for _, _, v in axes)}); split the sweep")
    points = grid(**{name: values for name, _, values in axes})
    if args.exact:
        from continuation.certificates.ball import _flint
        try:
            _flint()
        except ImportError as exc:
            raise UsageError(f"--exact: {exc}") from None
    analysis = functools.partial(sweep_point, args.model, tuple(sorted(settings.items())),
                                 tuple((n, e) for n, e, _ in axes), exact=args.exact)
    result = Sweep(points, analysis, options, out=args.out,
                   spec=sweep_spec(model, axes, args.exact)).run()
    if result.quarantined:
        sys.stderr.write(f"motility: sweep: {result.quarantined} damaged line(s) of {args.out} "
                         f"moved to {result.quarantine_path}\n")
    if args.plot and len(axes) == 2:
        _plot_sweep(model, equation, axes, result, args.plot)
    summary = {"model": model.name, "parameters": [a[0] for a in axes], "points": result.total,
               "computed": result.computed, "reused": result.reused, "complete": result.complete,
               "seconds": result.elapsed, "executor": args.executor, "out": args.out,
               "quarantined": result.quarantined,
               "unstable_counts": sorted({r["unstable_roots"] for r in result.rows if "unstable_roots" in r})}
    failed = [r for r in result.rows if r.get("error")]
    summary["failed"] = len(failed)
    if args.json:
        summary["rows"] = result.rows
        emit_json(summary)
    else:
        print(f"{model.name}: {result.total} points ({result.computed} computed, {result.reused} reused) "
              f"in {result.elapsed:.2f} s; unstable-root counts seen: {summary['unstable_counts']}")
    if failed:
        first = {k: failed[0][k] for k in (a[0] for a in axes)}
        raise NumericalFailure(f"{len(failed)} of {result.total} points failed (first at {first}: "
                               f"{str(failed[0]['error'])[:200]}); their rows carry the error")
    return 0


def _plot_sweep(model, equation, axes, result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from continuation.boundaries.scan import stability_boundary
    (xn, xe, xs), (yn, ye, ys) = axes
    counts = np.full((len(ys), len(xs)), np.nan)
    for row in result.rows:
        if "unstable_roots" not in row:
            continue   # failed point: left blank
        i = int(np.argmin(np.abs(np.array(xs) - row[xn])))
        j = int(np.argmin(np.abs(np.array(ys) - row[yn])))
        counts[j, i] = row["unstable_roots"]
    fig, ax = plt.subplots(figsize=(6, 4.4))
    mesh = ax.pcolormesh(xs, ys, counts, shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="unstable roots (certified)")
    x_conv = _converter(model, equation, xn)
    y_conv = _converter(model, equation, yn)
    xe_lo, xe_hi = x_conv[0](xs[0]), x_conv[0](xs[-1])
    ye_lo, ye_hi = y_conv[0](ys[0]), y_conv[0](ys[-1])
    curves = stability_boundary(equation, (xe, xe_lo, xe_hi), (ye, ye_lo, ye_hi))
    for c in curves:
        ax.plot([x_conv[1](v) for v in c.x], [y_conv[1](v) for v in c.y], "w-", lw=1.8)
    ax.set_xlabel(xn)
    ax.set_ylabel(yn)
    ax.set_title(f"{model.name}: sweep (cells) and Hopf boundary (white)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _converter(model, equation, name):
    m = model.equation_parameter(name)
    if m is not None:
        return m.to_equation, m.from_equation
    return (lambda v: v), (lambda v: v)


__all__ = ["register", "sweep_point", "sweep_spec", "code_version"]
