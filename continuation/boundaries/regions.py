"""Stability regions of a grid of two parameters (thesis Fig. 3.1b's three regions): stable
node, stable spiral, unstable, by the rightmost root at each point; and the drawing of boundary
curves over them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from continuation.boundaries.problem import BoundaryProblem
from continuation.boundaries.tracer import BoundaryCurve
from continuation.equation.characteristic import BoundCharacteristic
from continuation.errors import NumericalFailure

__all__ = ["RegionMap", "REGION_NAMES", "classify", "classify_regions", "plot_boundary"]

#: Labels of :class:`RegionMap` codes 0, 1, 2 (thesis Fig. 3.1b).
REGION_NAMES = ("stable node", "stable spiral", "unstable")


@dataclass(frozen=True)
class RegionMap:
    """Labels of a grid: ``labels[j, i]`` for (x[i], y[j]), codes into :data:`REGION_NAMES`.

    ``rightmost[j, i]`` is the rightmost root found there.
    """

    x_name: str
    y_name: str
    x: np.ndarray
    y: np.ndarray
    labels: np.ndarray
    rightmost: np.ndarray
    names: tuple[str, ...] = REGION_NAMES

    def fraction(self, name: str) -> float:
        return float(np.mean(self.labels == self.names.index(name)))


def classify(root: complex, real_tol: float = 1e-8) -> int:
    """0 stable node (rightmost root real, Re < 0), 1 stable spiral, 2 unstable (Re ≥ 0)."""
    root = complex(root)
    if not (math.isfinite(root.real) and math.isfinite(root.imag)):
        raise NumericalFailure(f"classify: rightmost root is not finite ({root})")
    if root.real >= 0:
        return 2
    return 0 if abs(root.imag) <= real_tol * max(1.0, abs(root.real)) else 1


def classify_regions(problem: BoundaryProblem, rightmost: Callable[[BoundCharacteristic], complex],
                     *, nx: int = 60, ny: int = 60, x_values: Sequence[float] | None = None,
                     y_values: Sequence[float] | None = None,
                     real_tol: float = 1e-8,
                     unstable: Callable[[BoundCharacteristic, complex], bool] | None = None
                     ) -> RegionMap:
    """Stable node / stable spiral / unstable on a grid of the problem's box (Fig. 3.1b).

    ``rightmost(fn) -> complex`` returns the rightmost root of ``fn`` (a BoundCharacteristic);
    it is what makes this model-agnostic.  A root with ``|Im| <= real_tol * max(1, |Re|)``
    counts as real.  ``unstable(fn, root) -> bool``, when given, is asked where the rightmost
    root found is stable: a search box can miss an unstable root, which a count does not.
    """
    xs = np.linspace(problem.x.lo, problem.x.hi, nx) if x_values is None else np.asarray(
        x_values, dtype=float)
    ys = np.linspace(problem.y.lo, problem.y.hi, ny) if y_values is None else np.asarray(
        y_values, dtype=float)
    labels = np.empty((len(ys), len(xs)), dtype=int)
    roots = np.empty((len(ys), len(xs)), dtype=complex)
    for j, yv in enumerate(ys):
        for i, xv in enumerate(xs):
            try:
                root = complex(rightmost(problem.bind(xv, yv)))
            except NumericalFailure:   # e.g. Δ beyond double range there: left unclassified (-1)
                roots[j, i] = complex("nan")
                labels[j, i] = -1
                continue
            roots[j, i] = root
            labels[j, i] = classify(root, real_tol)
            if labels[j, i] < 2 and unstable is not None and unstable(problem.bind(xv, yv), root):
                labels[j, i] = 2
    return RegionMap(problem.x.name, problem.y.name, xs, ys, labels, roots)


def plot_boundary(curves: Sequence[BoundaryCurve] | BoundaryCurve, regions: RegionMap | None = None,
                  *, path, labels: Sequence[str] | None = None, title: str | None = None,
                  xlabel: str | None = None, ylabel: str | None = None, dpi: int = 120) -> None:
    """Draw boundary curves (and optionally the regions of :func:`classify_regions`) to a PNG
    (:func:`continuation.plotting.plot_boundary`, in the project's palette)."""
    from continuation.plotting import plot_boundary as draw
    draw(curves, regions, path=path, labels=labels, title=title, xlabel=xlabel, ylabel=ylabel, dpi=dpi)
