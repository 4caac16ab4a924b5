"""Text of a drawn matplotlib figure: which labels overlap, and which axes lack units.

Used by the layout tests of the report's figures and of the engine's plots."""
from __future__ import annotations

import itertools
import re

#: how far (pixels, at the figure's dpi) two text boxes may intrude on each other before they
#: count as overlapping: glyph boxes include line spacing, so touching boxes are not a clash
TOLERANCE_PX = 1.0

#: a unit in parentheses or brackets at the end of a label (not an equation number such as
#: "(1.90)"), or the word "dimensionless"
UNIT = re.compile(r"\((?![\dA-B.\-–]+\))[^()]+\)\s*$|\[[^\[\]]+\]\s*$|dimensionless")


def _drawn_ticks(axis):
    """Tick labels matplotlib actually draws (those inside the view interval)."""
    labels = []
    for tick in axis._update_ticks():
        labels += [t for t in (tick.label1, tick.label2) if t.get_visible()]
    return labels


def _visible_texts(fig):
    """(content, Text) for every drawn, non-empty text of ``fig``: titles, axis labels, tick
    labels inside the view, legends, annotations and figure texts; each Text once."""
    fig.canvas.draw()
    texts = list(fig.texts)
    if getattr(fig, "_suptitle", None) is not None:
        texts.append(fig._suptitle)
    for legend in fig.legends:
        texts += list(legend.get_texts()) + [legend.get_title()]
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        texts += [ax.title, ax._left_title, ax._right_title]
        axes = [ax.xaxis, ax.yaxis] + ([ax.zaxis] if hasattr(ax, "zaxis") else [])
        for axis in axes:
            texts.append(axis.label)
            texts += _drawn_ticks(axis)
            texts.append(axis.get_offset_text())
        texts += list(ax.texts)
        legend = ax.get_legend()
        if legend is not None and legend.get_visible():
            texts += list(legend.get_texts()) + [legend.get_title()]
    out, seen = [], set()
    for text in texts:
        if id(text) in seen or not text.get_visible():
            continue
        seen.add(id(text))
        content = text.get_text()
        if isinstance(content, str) and content.strip():
            out.append((content, text))
    return out


def _inside(bbox, fig) -> bool:
    w, h = fig.canvas.get_width_height()
    return bbox.x1 > 0 and bbox.y1 > 0 and bbox.x0 < w and bbox.y0 < h


def text_overlaps(fig, tolerance: float = TOLERANCE_PX) -> list[tuple[str, str]]:
    """Pairs of visible texts whose window extents overlap by more than ``tolerance`` pixels in
    both directions (tick labels clipped away outside the figure are ignored)."""
    renderer = fig.canvas.get_renderer()
    boxes = []
    for content, text in _visible_texts(fig):
        bbox = text.get_window_extent(renderer)
        if bbox.width <= 0 or bbox.height <= 0 or not _inside(bbox, fig):
            continue
        boxes.append((content, bbox))
    clashes = []
    for (a, ba), (b, bb) in itertools.combinations(boxes, 2):
        dx = min(ba.x1, bb.x1) - max(ba.x0, bb.x0)
        dy = min(ba.y1, bb.y1) - max(ba.y0, bb.y0)
        if dx > tolerance and dy > tolerance:
            clashes.append((a, b))
    return clashes


def axis_labels(fig) -> list[str]:
    """Every axis label of every axes that shows data (x, y and, for 3D axes, z)."""
    labels = []
    for ax in fig.axes:
        getters = [ax.get_xlabel, ax.get_ylabel] + ([ax.get_zlabel] if hasattr(ax, "get_zlabel") else [])
        if _is_colorbar(ax):
            getters = [ax.get_ylabel if ax.get_ylabel() else ax.get_xlabel]
        labels.extend(g() for g in getters)
    return labels


def _is_colorbar(ax) -> bool:
    return getattr(ax, "_colorbar", None) is not None or ax.get_label() == "<colorbar>"


def labels_without_units(fig) -> list[str]:
    """Axis labels that say neither a unit "(…)" / "[…]" nor "dimensionless" / "units of"."""
    return [label for label in axis_labels(fig) if not UNIT.search(label or "")]
