"""Pictures of the engine's results: one palette, one module (optional: needs matplotlib).

Everything here draws a record the engine returned (:class:`~continuation.roots.box.RootSet`,
:class:`~continuation.branches.tracking.Branch`, boundary curves and region maps,
:class:`~continuation.dde.simulation.Simulation`); the one computation, in
:func:`hopf_scan_figure`, tracks roots for the picture only and says when tracking stopped.  Units
come from the records or the caller; the engine knows no rod or plant, so a model that wants
centimetres or named directions passes them in (``Simulation.extra``).

The palette is Okabe and Ito's, safe for the common colour-vision deficiencies.  The three
dynamical regimes of the thesis' root-locus figures keep the thesis' hues (light blue: decay
without oscillation, orange: damped oscillation, green: growing oscillation) in their
colour-blind-safe versions, everywhere the same.
"""
from __future__ import annotations

import io
from typing import Sequence

import numpy as np

#: Okabe–Ito colours by name
OKABE_ITO = {"black": "#000000", "orange": "#E69F00", "sky_blue": "#56B4E9", "green": "#009E73",
             "yellow": "#F0E442", "blue": "#0072B2", "vermillion": "#D55E00", "purple": "#CC79A7"}

#: line colours in the order series are drawn (matplotlib's "C0", "C1", ... under :func:`style`)
SERIES = tuple(OKABE_ITO[k] for k in ("blue", "vermillion", "green", "purple", "orange", "sky_blue",
                                      "black", "yellow"))

#: the regimes of Figs. 3.1b, 3.3b, 3.4, 3.6 (also the labels of RegionMap.names)
REGIME_COLOURS = {"stable node": OKABE_ITO["sky_blue"], "stable spiral": OKABE_ITO["orange"],
                  "unstable": OKABE_ITO["green"]}

#: stable (type not told) and unstable roots, sides of a boundary: the hues of the regimes
STABLE, UNSTABLE = OKABE_ITO["blue"], REGIME_COLOURS["unstable"]

#: how a shaded region is drawn (light enough for curves on top to read)
REGION_ALPHA = 0.35

#: the thesis' printed value, where a figure marks it
THESIS_MARK = {"color": OKABE_ITO["black"], "marker": "D", "mfc": "none", "ms": 7, "mew": 1.3, "ls": "none"}

RC = {"image.cmap": "viridis", "legend.fontsize": 7, "legend.framealpha": 0.85,
      "axes.titlesize": 9, "axes.labelsize": 9, "xtick.labelsize": 8, "ytick.labelsize": 8,
      "savefig.dpi": 110}


def rc() -> dict:
    """matplotlib settings of the palette (line colours, colour map, font sizes)."""
    from cycler import cycler
    return {**RC, "axes.prop_cycle": cycler(color=list(SERIES))}


def style():
    """A context in which figures use the project's palette: ``with style(): ...``."""
    import matplotlib
    return matplotlib.rc_context(rc())


def _pyplot():
    import matplotlib
    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo") and not _interactive():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _interactive() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    return get_ipython() is not None


def png_bytes(fig, dpi: int = 90) -> bytes:
    """The figure as PNG bytes (closed afterwards): what ``_repr_png_`` returns."""
    buffer = io.BytesIO()
    with style():
        fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight")
    _pyplot().close(fig)
    return buffer.getvalue()


def save(fig, path, dpi: int = 120) -> None:
    """Write the figure to ``path`` (format from the suffix) and close it."""
    with style():
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
    _pyplot().close(fig)


def shade_regions(ax, spans, orientation: str = "x") -> None:
    """Shade parameter intervals by regime: ``spans`` of dicts with kind, from, to."""
    for span in spans:
        colour = REGIME_COLOURS[span["kind"]]
        if orientation == "x":
            ax.axvspan(span["from"], span["to"], color=colour, alpha=REGION_ALPHA, lw=0, label=span["kind"])
        else:
            ax.axhspan(span["from"], span["to"], color=colour, alpha=REGION_ALPHA, lw=0, label=span["kind"])


def mark_thesis_value(ax, x: float, y: float = 0.0, label: str | None = None) -> None:
    """Mark the number the thesis prints (a hollow black diamond)."""
    ax.plot([x], [y], label=label or f"thesis: {x:g}", zorder=5, **THESIS_MARK)


def tidy_3d(ax, nticks: int = 4) -> None:
    """Fewer ticks and padded labels on a 3D axes, so labels and tick labels do not collide."""
    from matplotlib.ticker import MaxNLocator
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(nticks))
    ax.tick_params(labelsize=7, pad=1)
    ax.xaxis.labelpad = ax.yaxis.labelpad = ax.zaxis.labelpad = 4


# ---------------------------------------------------------------------------------------------
# roots


def roots_figure(roots, *, title: str | None = None, unit: str = "dimensionless",
                 unstable_marked: bool = False):
    """The roots of a :class:`~continuation.roots.box.RootSet` in the complex plane, with the box
    whose boundary carried the winding count (the contour) and the leaf boxes that held roots.

    ``unstable_marked``: roots with Re ω > 0 drawn in the unstable colour and counted in the
    legend (``motility check --plot``)."""
    plt = _pyplot()
    from matplotlib.patches import Rectangle
    with style():
        fig, ax = plt.subplots(figsize=(5.6, 4.4))
        re0, re1, im0, im1 = roots.box
        ax.add_patch(Rectangle((re0, im0), re1 - re0, im1 - im0, fill=False, lw=1.2, ec=OKABE_ITO["black"],
                               label=f"contour: box boundary (winding {roots.count})"))
        for k, (sub, _count) in enumerate(roots.boxes):
            ax.add_patch(Rectangle((sub[0], sub[2]), sub[1] - sub[0], sub[3] - sub[2], fill=False, lw=0.5,
                                   ec="0.6", ls=":", label="boxes holding roots" if k == 0 else None))
        omegas = np.array([r.omega for r in roots.roots], dtype=complex)
        unstable = omegas.real > 0
        if unstable_marked:
            ax.plot(omegas[~unstable].real, omegas[~unstable].imag, "o", color=STABLE, ms=5,
                    label=f"Re ω ≤ 0: {int((~unstable).sum())}")
            ax.plot(omegas[unstable].real, omegas[unstable].imag, "X", color=UNSTABLE, ms=8,
                    label=f"Re ω > 0 (unstable): {int(unstable.sum())}")
        else:
            ax.plot(omegas.real, omegas.imag, "o", color=STABLE, ms=5, label=f"roots: {len(omegas)}")
        ax.axvline(0, color="k", lw=0.6)
        ax.axhline(0, color="k", lw=0.4)
        pad_re, pad_im = 0.05 * (re1 - re0), 0.05 * (im1 - im0)
        ax.set_xlim(re0 - pad_re, re1 + pad_re)
        ax.set_ylim(im0 - pad_im, im1 + pad_im)
        if im0 >= 0:   # the box holds the upper half plane only: conjugates are not drawn
            ax.plot([], [], " ", label="Im ω ≥ 0 shown; conjugates not drawn")
        ax.set_xlabel(f"Re ω ({unit})")
        ax.set_ylabel(f"Im ω ({unit})")
        if title:
            ax.set_title(title)
        ax.legend(loc="best")
        fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------------
# branches


def branch_figure(branch, ax=None, *, unit: str = "dimensionless", crossings: Sequence[float] = (),
                  real_parts_only: bool = False):
    """Re ω (solid) and Im ω (dashed) of each tracked root against the parameter; the
    parameter values in ``crossings`` (Hopf points) marked by vertical lines."""
    plt = _pyplot()
    with style():
        if ax is None:
            fig, ax = plt.subplots(figsize=(6.0, 3.8))
        else:
            fig = ax.figure
        for k in range(branch.roots.shape[1]):
            colour = SERIES[k % len(SERIES)]
            ax.plot(branch.values, branch.roots[:, k].real, "-", color=colour, lw=1.4, label=f"Re ω (root {k + 1})")
            if not real_parts_only:
                ax.plot(branch.values, branch.roots[:, k].imag, "--", color=colour, lw=1.0,
                        label=f"Im ω (root {k + 1})")
        ax.axhline(0, color="k", lw=0.6)
        for j, value in enumerate(crossings):
            ax.axvline(value, color=UNSTABLE, ls=":", lw=1.2, label="crossing (Hopf)" if j == 0 else None)
        ax.set_xlabel(f"{branch.parameter} (model units)")
        ax.set_ylabel(f"Re ω{'' if real_parts_only else ', Im ω'} ({unit})")
        ax.legend(loc="best")
        fig.tight_layout()
    return fig


def hopf_figure(groups, points, *, unit: str = "dimensionless", notes: Sequence[str] = ()):
    """Real parts of tracked roots against the parameter, the Hopf points (Re ω = 0) marked and
    the unstable side (Re ω > 0) shaded.

    ``groups``: a Branch, or a list of lists of Branches — the branches of one group are pieces
    of the same roots (e.g. tracked from a crossing to either end) and share their colours.
    ``notes`` (e.g. where tracking stopped) go in the axes' title."""
    plt = _pyplot()
    if hasattr(groups, "roots"):
        groups = [[groups]]
    branches = [b for group in groups for b in group]
    with style():
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        k = 0
        for group in groups:
            width = max(b.roots.shape[1] for b in group)
            for branch in group:
                for j in range(branch.roots.shape[1]):
                    first = branch is group[0]
                    ax.plot(branch.values, branch.roots[:, j].real, "-", color=SERIES[(k + j) % len(SERIES)],
                            lw=1.4, label=f"Re ω (root {k + j + 1})" if first else None)
            k += width
        tops = [float(np.nanmax(b.roots.real)) for b in branches if b.roots.size]
        top = max(tops + [0.0])
        if top > 0:
            ax.axhspan(0, top * 1.05, color=REGIME_COLOURS["unstable"], alpha=REGION_ALPHA, lw=0,
                       label="Re ω > 0: unstable")
        ax.axhline(0, color="k", lw=0.6)
        for j, p in enumerate(points):
            ax.plot([p.value], [0.0], "o", color=OKABE_ITO["black"], ms=7, mfc="none", mew=1.5,
                    label="Hopf point" if j == 0 else None)
            ax.annotate(f"{p.value:.6g}", (p.value, 0.0), textcoords="offset points", xytext=(4, 6), fontsize=7)
        parameter = branches[0].parameter if branches else (points[0].parameter if points else "parameter")
        ax.set_xlabel(f"{parameter} (model units)")
        ax.set_ylabel(f"Re ω ({unit})")
        if notes:
            ax.set_title("\n".join(notes), fontsize=7)
        ax.legend(loc="best")
        fig.tight_layout()
    return fig


def hopf_scan_figure(equation, parameter: str, interval, points, box, *, roots: int = 2):
    """``motility hopf --plot``: each Hopf point's critical root ±iξ tracked from the crossing
    to both ends of the range (or, without Hopf points, the ``roots`` rightmost roots in
    ``box`` from the range's start), with the crossings marked.

    The tracked roots are for the picture; the Hopf points are those the scan found.  Where a
    tracker stopped early (e.g. the pair meets the real axis) the picture ends there and the
    title says so."""
    from continuation.branches.tracking import TrackingProblem, track
    from continuation.roots.box import roots_in_box
    lo, hi = interval
    starts = [(p.value, (1j * p.omega,)) for p in points]
    if not starts:
        found = roots_in_box(equation.bind({parameter: lo}), box).rightmost(roots)
        if not found:
            from continuation.errors import NumericalFailure
            raise NumericalFailure(f"{equation.name}: no root in box {tuple(box)} at {parameter} = {lo:g} to draw")
        starts = [(lo, tuple(r.omega for r in found))]
    groups, notes = [], [f"{equation.name}: {len(points)} Hopf point(s) in {parameter} ∈ [{lo:g}, {hi:g}]"]
    for value, omegas in starts:
        fn = equation.bind({parameter: value})
        group = []
        for end in (lo, hi):
            if end == value:
                continue
            branch = track(TrackingProblem(fn, parameter, value, end, omegas))
            if len(branch):
                group.append(branch)
            if branch.status != "completed" and len(branch):
                notes.append(f"tracking from {value:.6g} stopped at {parameter} = {branch.values[-1]:.6g}")
        if group:
            groups.append(group)
    return hopf_figure(groups, points, notes=notes)


def curves_figure(x, curves, *, xlabel: str, ylabel: str, title: str | None = None, marks=None):
    """Named curves against one parameter (``curves``: label → values), with vertical lines at
    ``marks`` (label → parameter value): for result types with one picture of their own, such
    as branches of periodic orbits (period or amplitude against the parameter).  ``xlabel``
    and ``ylabel`` carry their units."""
    plt = _pyplot()
    with style():
        fig, ax = plt.subplots(figsize=(6.0, 3.8))
        for k, (label, values) in enumerate(curves.items()):
            ax.plot(x, values, color=SERIES[k % len(SERIES)], lw=1.4, label=label)
        for k, (label, value) in enumerate((marks or {}).items()):
            ax.axvline(value, color=SERIES[(k + 1) % len(SERIES)], ls=":", lw=1.2, label=label)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        if title:
            ax.set_title(title)
        ax.legend(loc="best")
        fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------------
# boundaries


#: the stable region of :func:`continuation.boundaries.stable_region.stable_region`
STABLE_REGION = {"color": STABLE, "alpha": REGION_ALPHA, "lw": 0}


def shade_stable_region(ax, pieces, *, label: str | None = "stable (no root with Re ω > 0)",
                        transpose: bool = False, x_scale: float = 1.0, y_scale: float = 1.0,
                        color: str = STABLE, hatched: bool = False):
    """Shade the pieces ``{"x", "y_lower", "y_upper"}`` of a stable region (its
    ``as_json()["pieces"]``, or in ``color=UNSTABLE`` its ``unstable_pieces``); ``transpose``
    draws x upwards (a region computed in (x, y) on axes (y, x)); the scales divide the
    values (e.g. seconds to hours); ``hatched`` draws hatching and an outline instead of a fill
    (over another shading).  The first piece carries ``label`` for the legend; returns a
    legend handle too (None without pieces)."""
    from matplotlib.patches import Patch
    style_ = ({"facecolor": "none", "edgecolor": color, "hatch": "//", "lw": 1.0} if hatched
              else {**STABLE_REGION, "color": color})
    first = True
    for piece in pieces:
        x = np.asarray(piece["x"], dtype=float) / x_scale
        lower = np.asarray(piece["y_lower"], dtype=float) / y_scale
        upper = np.asarray(piece["y_upper"], dtype=float) / y_scale
        named = {"label": label} if first and label else {}
        first = False
        if transpose:
            ax.fill_betweenx(x, lower, upper, **style_, **named)
        else:
            ax.fill_between(x, lower, upper, **style_, **named)
    return Patch(**{k: v for k, v in style_.items() if k != "lw"}, label=label) \
        if pieces and label else None


def boundary_figure(curves, regions=None, *, labels: Sequence[str] | None = None, title: str | None = None,
                    xlabel: str | None = None, ylabel: str | None = None, ax=None, stable_region=None):
    """Boundary curves, over the regimes of a region map when one is given, and the stable
    region (a :class:`~continuation.boundaries.stable_region.StableRegion`) shaded."""
    plt = _pyplot()
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch
    if hasattr(curves, "x_name"):
        curves = [curves]
    with style():
        if ax is None:
            fig, ax = plt.subplots(figsize=(5.6, 4.3))
        else:
            fig = ax.figure
        handles = []
        if regions is not None:
            colours = [REGIME_COLOURS[n] for n in regions.names]
            ax.pcolormesh(regions.x, regions.y, np.ma.masked_less(regions.labels, 0), cmap=ListedColormap(colours),
                          vmin=-0.5, vmax=len(colours) - 0.5, shading="nearest", alpha=0.6)
            handles += [Patch(color=c, alpha=0.6, label=n) for c, n in zip(colours, regions.names)]
        if stable_region is not None:
            handle = shade_stable_region(ax, stable_region.pieces, hatched=regions is not None)
            handles += [handle] if handle is not None else []
        for k, curve in enumerate(curves):
            label = labels[k] if labels and k < len(labels) else None
            (line,) = ax.plot(curve.x, curve.y, lw=1.6, label=label,
                              color=OKABE_ITO["black"] if len(curves) == 1 else SERIES[k % len(SERIES)])
            if label:
                handles.append(line)
        names = (curves[0].x_name, curves[0].y_name) if curves else (
            (regions.x_name, regions.y_name) if regions is not None else ("x", "y"))
        ax.set_xlabel(xlabel or f"{names[0]} (model units)")
        ax.set_ylabel(ylabel or f"{names[1]} (model units)")
        if title:
            ax.set_title(title)
        if handles:
            ax.legend(handles=handles, loc="best")
        fig.tight_layout()
    return fig


def plot_boundary(curves, regions=None, *, path, labels=None, title=None, xlabel=None, ylabel=None,
                  dpi: int = 120, stable_region=None) -> None:
    """Draw boundary curves (and optionally the regions of ``classify_regions`` and the stable
    region) to ``path``."""
    save(boundary_figure(curves, regions, labels=labels, title=title, xlabel=xlabel, ylabel=ylabel,
                         stable_region=stable_region), path, dpi)


# ---------------------------------------------------------------------------------------------
# simulations


def simulation_figure(sim):
    """A run in the thesis' kinds of panel, each drawn when ``sim.extra`` has it.

    - time series (always);
    - phase portrait: ``extra["phase"]`` = dict(x, y, xlabel, ylabel);
    - superposed shapes: ``extra["shapes"]``, centre lines (N, 3) in the model's length unit,
      drawn scaled by ``extra["length_unit"]`` = (name, factor) (default ("m", 1)) — in the
      first two coordinates when planar, else in 3D with ``extra["tip"]`` (M, 3) and its
      projections; ``extra["axis_names"]`` names the three coordinates (default x1, x2, x3);
    - orbit: ``extra["orbit"]`` = dict(x, y, xlabel, ylabel), a projection of the trajectory
      with the orbit classification in the title.
    """
    plt = _pyplot()
    extra = sim.extra
    unit, scale = extra.get("length_unit", ("m", 1.0))
    names = extra.get("axis_names", ("x1", "x2", "x3"))
    shapes = [np.asarray(x, float) for x in extra.get("shapes", ())]
    planar = all(np.max(np.abs(x[:, 2])) == 0 for x in shapes)
    kinds = ["series"] + (["phase"] if "phase" in extra else []) \
        + (["shapes"] if shapes else []) + (["orbit"] if "orbit" in extra else [])
    with style():
        fig = plt.figure(figsize=(4.6 * len(kinds), 3.9))
        for k, kind in enumerate(kinds, start=1):
            three_d = kind == "shapes" and not planar
            ax = fig.add_subplot(1, len(kinds), k, projection="3d" if three_d else None)
            if kind == "series":
                ax.plot(sim.t, sim.observable, lw=1)
                ax.set_xlabel(f"t ({sim.units})")
                ax.set_ylabel(sim.observable_name)
                ax.set_title(f"{sim.model}: {sim.analysis.verdict}")
            elif kind == "phase":
                phase = extra["phase"]
                ax.plot(phase["x"], phase["y"], lw=0.6)
                ax.set_xlabel(phase["xlabel"])
                ax.set_ylabel(phase["ylabel"])
                ax.set_title("phase portrait")
            elif kind == "shapes" and planar:
                cmap = plt.get_cmap("viridis")
                for j, x in enumerate(shapes):
                    ax.plot(scale * x[:, 0], scale * x[:, 1], color=cmap(j / max(1, len(shapes) - 1)))
                ax.set_title("superposed shapes")
                _equal_when_comparable(ax, np.concatenate([x[:, 0] for x in shapes]),
                                       np.concatenate([x[:, 1] for x in shapes]))
                ax.set_xlabel(f"{names[0]} ({unit})")
                ax.set_ylabel(f"{names[1]} ({unit})")
            elif kind == "shapes":
                _shapes_3d(ax, shapes, np.asarray(extra.get("tip", np.empty((0, 3))), float), scale, unit, names)
            else:
                orbit = extra["orbit"]
                ax.plot(orbit["x"], orbit["y"], lw=0.8)
                ax.set_title(f"orbit: {sim.analysis.orbit}")
                _equal_when_comparable(ax, orbit["x"], orbit["y"])
                ax.set_xlabel(orbit["xlabel"])
                ax.set_ylabel(orbit["ylabel"])
        fig.tight_layout()
    return fig


def _shapes_3d(ax, shapes, tip, scale, unit, names) -> None:
    """Superposed 3D shapes (second coordinate up) with the tip trajectory and its projections."""
    for x in shapes:
        ax.plot(scale * x[:, 0], scale * x[:, 2], scale * x[:, 1], color=SERIES[2], lw=0.8)
    if len(tip):
        p = scale * tip
        ax.plot(p[:, 0], p[:, 2], p[:, 1], color=SERIES[1], lw=0.6)
        lo = np.min(np.vstack([p] + [scale * x for x in shapes]), axis=0)
        hi = np.max(np.vstack([p] + [scale * x for x in shapes]), axis=0)
        grey = dict(color="0.55", lw=0.4)
        ax.plot(p[:, 0], p[:, 2], np.full(len(p), lo[1]), **grey)      # on the (x1, x3) floor
        ax.plot(p[:, 0], np.full(len(p), hi[2]), p[:, 1], **grey)      # on the (x1, x2) wall
        ax.plot(np.full(len(p), lo[0]), p[:, 2], p[:, 1], **grey)      # on the (x3, x2) wall
    ax.set_xlabel(f"{names[0]} ({unit})")
    ax.set_ylabel(f"{names[2]} ({unit})")
    ax.set_zlabel(f"{names[1]} ({unit})")
    ax.set_title("shapes and tip trajectory")
    tidy_3d(ax)


def _equal_when_comparable(ax, x, y) -> None:
    """Equal axis scales unless one extent is below a tenth of the other (then each axis is
    scaled to its data and the title says so).  The axes box keeps its size (the data limits
    adjust), so a narrow extent does not shrink the panel onto its labels."""
    dx, dy = float(np.ptp(x)), float(np.ptp(y))
    if min(dx, dy) >= 0.1 * max(dx, dy):
        ax.set_aspect("equal", adjustable="datalim")
    else:
        ax.set_title(ax.get_title() + " (axes not to scale)", fontsize=9)
