"""``motility boundary`` (two-parameter Hopf continuation) and ``motility sweep`` (atlases)."""
from __future__ import annotations

import functools
import math

import numpy as np

from continuation.cli._common import (UsageError, emit_json, equation_parameter, load_models,
                                      make_model, parse_range, parse_settings)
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
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run_sweep)


def _axis(model, equation, name, text, option):
    lo_raw, hi_raw = parse_range(text, option)
    eq_name, (lo, hi) = equation_parameter(model, equation, name, (lo_raw, hi_raw))
    if not lo < hi:
        raise UsageError(f"{option}: need A < B for {name}, got {text!r}")
    return eq_name, lo, hi


def run_boundary(args) -> int:
    from continuation.boundaries.scan import regions, stability_boundary
    model = make_model(args.model, args.set)
    equation = model.characteristic()
    x = _axis(model, equation, args.x, args.x_range, "--x-range")
    y = _axis(model, equation, args.y, args.y_range, "--y-range")
    if x[0] == y[0]:
        raise UsageError("--x/--y: need two different parameters")
    box = getattr(model, "hopf_box", None) or _default_box()
    curves = stability_boundary(equation, x, y, box=box, points=args.points)
    # a model may label its Hopf curves and know of further boundaries (the rods' flutter
    # pair and near-zero root family); a curve found twice is kept once
    unique = []
    for c in curves:
        if not any(_same_curve(c, d) or _same_curve(d, c) for d in unique):
            unique.append(c)
    curves = unique
    label = getattr(model, "boundary_kind", None)
    kinds = [label(equation, c) if label else "hopf" for c in curves]
    extra = getattr(model, "extra_boundaries", None)
    notes = {}
    for kind, more, note in (extra(equation, x, y) if extra is not None else ()):
        notes[kind] = note
        for c in more:
            if not any(_same_curve(c, d) or _same_curve(d, c) for d in curves):
                curves = curves + [c]
                kinds.append(kind)
    region_map = None
    if args.plot and args.regions:
        region_map = regions(equation, x, y, n=args.regions, box=box)
    if args.csv:
        with open(args.csv, "w") as fh:
            fh.write(f"curve,{x[0]},{y[0]},xi,omega_rad_per_s,residual\n")
            for k, c in enumerate(curves):
                for xv, yv, xi, res in zip(c.x, c.y, c.xi, c.residual):
                    unit = equation.bind({x[0]: xv, y[0]: yv}).time_unit()
                    fh.write(f"{k},{float(xv)!r},{float(yv)!r},{float(xi)!r},{float(xi) / unit!r},{float(res)!r}\n")
    if args.plot:
        from continuation.boundaries.tracer import plot_boundary
        plot_boundary(curves, region_map, path=args.plot, title=f"{model.name}: Hopf boundary",
                      xlabel=x[0], ylabel=y[0],
                      labels=[f"{k}, ξ ≈ {c.xi[0]:.3g}" for k, c in zip(kinds, curves)])
    payload = {"model": model.name, "x": x[0], "y": y[0], "x_range": [x[1], x[2]], "y_range": [y[1], y[2]],
               "curves": [{**c.as_json(), "kind": k} for k, c in zip(kinds, curves)],
               "evaluations_per_point": [c.evaluations_per_point for c in curves]}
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
            print(f"  {k}: {len(c)} points, ξ from {c.xi.min():.6g} to {c.xi.max():.6g}, stop: {', '.join(c.status)}")
        for kind, note in notes.items():
            print(f"  {kind}: {note}")
    return 0


def _same_curve(a, b) -> bool:
    """Is one traced curve a piece of the other?  Every point of ``a`` lies on the polyline
    of ``b`` to 1e-3 of the box (x, y scaled by their spans) with the same frequency to 1e-3."""
    sx = max(float(np.ptp(np.r_[a.x, b.x])), 1e-300)
    sy = max(float(np.ptp(np.r_[a.y, b.y])), 1e-300)
    q = np.column_stack([b.x / sx, b.y / sy])
    if len(q) < 2:
        q = np.vstack([q, q])
    p0, seg = q[:-1], q[1:] - q[:-1]
    length2 = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-300)
    for px, py, pxi in zip(a.x, a.y, a.xi):
        p = np.array([px / sx, py / sy])
        t = np.clip(np.einsum("ij,ij->i", p - p0, seg) / length2, 0.0, 1.0)
        d = np.hypot(*(p0 + t[:, None] * seg - p).T)
        k = int(np.argmin(d))
        xi = b.xi[k] + t[k] * (b.xi[min(k + 1, len(b.xi) - 1)] - b.xi[k])
        if d[k] > 1e-3 or abs(xi - pxi) > 1e-3 * max(abs(pxi), 1e-3):
            return False
    return True


def _default_box():
    from continuation.boundaries.scan import DEFAULT_BOX
    return DEFAULT_BOX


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
        raise UsageError(f"--grid: N must be an integer ≥ 1 in {text!r}") from None
    if n < 1:
        raise UsageError(f"--grid: N must be an integer ≥ 1 in {text!r}")
    parameter = model.parameter_map.get(name) or next((a.parameter for a in model.aliases if a.name == name), None)
    if parameter is None:
        raise UsageError(f"--grid: unknown parameter {name!r} for model {model.name}")
    lo, hi = parameter.parse(parts[0]), parameter.parse(parts[1])
    eq_name, _ = equation_parameter(model, equation, name, (parts[0],))
    return name, eq_name, [float(v) for v in np.linspace(lo, hi, n)]


@functools.lru_cache(maxsize=8)
def _equation_for(model_name: str, settings: tuple):
    model = load_models()[model_name](**dict(settings))
    return model, model.characteristic()


def sweep_point(model_name: str, settings: tuple, names: tuple, point: dict) -> dict:
    """Per-point analysis of ``motility sweep`` (module level, so processes and dask can pickle it)."""
    from continuation.boundaries.scan import point_analysis
    model, equation = _equation_for(model_name, settings)
    eq_point = {}
    for cli_name, eq_name in names:
        eq_point[eq_name] = equation_parameter(model, equation, cli_name, (repr(point[cli_name]),))[1][0]
    row = point_analysis(equation, eq_point, box=getattr(model, "hopf_box", None) or _default_box())
    return {k: row[k] for k in ("unstable_roots", "unstable_roots_lower_bound", "spectral_abscissa",
                                "certified", "rightmost_im", "method")}


def run_sweep(args) -> int:
    from continuation.atlas.sweep import sweep
    model = make_model(args.model, args.set)
    equation = model.characteristic()
    axes = [_parse_grid(model, equation, g) for g in args.grid]
    if len({a[0] for a in axes}) != len(axes):
        raise UsageError("--grid: each parameter at most once")
    from continuation.atlas.sweep import grid
    points = grid(**{name: values for name, _, values in axes})
    settings = tuple(sorted(parse_settings(args.set).items()))
    analysis = functools.partial(sweep_point, model.name, settings, tuple((n, e) for n, e, _ in axes))
    # a point whose analysis fails numerically is recorded with its error (and redone on resume);
    # the sweep goes on, and the command exits 3 at the end naming the failed points
    result = sweep(points, analysis, executor=args.executor, out=args.out, on_error="record")
    if args.plot and len(axes) == 2:
        _plot_sweep(model, equation, axes, result, args.plot)
    summary = {"model": model.name, "parameters": [a[0] for a in axes], "points": result.total,
               "computed": result.computed, "reused": result.reused, "complete": result.complete,
               "seconds": result.elapsed, "executor": args.executor, "out": args.out,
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
    curves = stability_boundary(equation, (xe, xe_lo, xe_hi), (ye, ye_lo, ye_hi),
                                box=getattr(model, "hopf_box", None) or _default_box())
    for c in curves:
        ax.plot([x_conv[1](v) for v in c.x], [y_conv[1](v) for v in c.y], "w-", lw=1.8)
    ax.set_xlabel(xn)
    ax.set_ylabel(yn)
    ax.set_title(f"{model.name}: sweep (cells) and Hopf boundary (white)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _converter(model, equation, name):
    hook = getattr(model, "equation_parameter", None)
    if hook is not None:
        m = hook(name)
        return m.to_equation, m.from_equation
    return (lambda v: v), (lambda v: v)


__all__ = ["register", "sweep_point", "math"]
