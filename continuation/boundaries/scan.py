"""Stability boundaries and per-point stability analyses built from the engine's parts.

- :func:`stability_boundary`: find a Hopf point on the box edge (or inside) and trace the
  boundary Δ(iξ; p1, p2) = 0 through it by pseudo-arclength (Fig. 3.7);
- :func:`point_analysis`: at one parameter point, the certified number of unstable roots, the
  spectral abscissa and the rightmost root (the sweep's per-point analysis).
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from continuation.boundaries.tracer import BoundaryOptions, BoundaryProblem, classify_regions, trace_boundary
from continuation.errors import CertificateDisagreement, NumericalFailure
from continuation.branches.hopf import hopf_points
from continuation.roots.box import rightmost_roots

DEFAULT_BOX = (-3.0, 3.0, -0.25, 12.0)


def rightmost_root(fn, box=DEFAULT_BOX) -> complex:
    """The rightmost root of ``fn`` in ``box``, and on the real segment [re0, re1] when the box
    keeps away from the real axis (functions with essential singularities on it, like the rods'
    Airy determinants: real roots are then found by sign changes, ≥ 0.02 from the singularities)."""
    candidates = [r.omega for r in rightmost_roots(fn, box, 1)]
    if box[2] > 0:
        candidates += _real_roots(fn, box[0], box[1])
    if not candidates:
        raise NumericalFailure(f"{fn.equation.name}: no root in box {box} at {fn.values}; widen the box")
    return max(candidates, key=lambda w: w.real)


def _real_roots(fn, lo: float, hi: float, n: int = 200) -> list[complex]:
    from continuation.roots.newton import newton
    singular = [z.real for z in fn.singular_points() if abs(z.imag) < 1e-12]
    xs = [x for x in np.linspace(lo, hi, n) if all(abs(x - s) >= 0.02 for s in singular)]
    values = []
    for x in xs:
        try:
            v = fn.f(complex(x))
        except (NumericalFailure, OverflowError, ZeroDivisionError):
            v = complex("nan")
        values.append(v)
    if any(abs(v.imag) > 1e-8 * max(1.0, abs(v)) for v in values if v == v):
        return []    # not real on the real axis: no sign-change search
    roots = []
    for (x0, v0), (x1, v1) in zip(zip(xs, values), zip(xs[1:], values[1:])):
        if v0 == v0 and v1 == v1 and v0.real * v1.real < 0 and x1 - x0 < 2 * (hi - lo) / n:
            guess = x0 - v0.real * (x1 - x0) / (v1.real - v0.real)
            result = newton(fn.f, fn.df, complex(guess), tol=1e-13, max_iter=30)
            if result.status == "converged" and x0 - 1e-9 <= result.omega.real <= x1 + 1e-9:
                roots.append(complex(result.omega.real, 0.0))
    return roots


def stability_boundary(equation, x: tuple[str, float, float], y: tuple[str, float, float],
                       values: Mapping[str, float] | None = None, *, box=DEFAULT_BOX,
                       points: int | None = None, scan: int = 5):
    """Trace every Hopf boundary in the box ``x × y`` that meets a scan line.

    Starting points: Hopf points along y at ``scan`` values of x, then along x at ``scan``
    values of y (a vertical boundary, like the microgravity τg*, meets only the latter).  Each
    start whose point is not already on a traced curve is traced both ways.

    ``points`` sets the step so that a curve crossing the box has about that many points.
    Returns a list of :class:`continuation.boundaries.tracer.BoundaryCurve` (empty when the box holds
    no boundary).
    """
    problem = BoundaryProblem(equation, x=x, y=y, values=dict(values or {}))
    options = BoundaryOptions() if points is None else _options_for(points)
    curves = []
    base = dict(values or {})
    for fixed, free in ((x, y), (y, x)):
        for v in np.linspace(fixed[1], fixed[2], scan):
            try:
                found = hopf_points(equation, free[0], (free[1], free[2]), values={**base, fixed[0]: float(v)},
                                    box=box)
            except NumericalFailure:
                continue
            for hp in found:
                px, py = (float(v), hp.value) if fixed is x else (hp.value, float(v))
                if any(_near(curve, px, py, problem, hp.omega) for curve in curves):
                    continue
                start = start_from_hopf_at(problem, hp, px, py)
                curves.append(trace_boundary(problem, start, options))
        if curves:
            break
    return curves


def start_from_hopf_at(problem: BoundaryProblem, hp, px: float, py: float):
    """A tracer start at the Hopf point ``hp`` found at (px, py)."""
    from continuation.boundaries.tracer import BoundaryPoint
    return BoundaryPoint(px, py, abs(hp.omega), abs(problem.bind(px, py).f(1j * abs(hp.omega))))


def _options_for(points: int) -> BoundaryOptions:
    if not (2 <= points <= 100000):
        raise ValueError(f"points must be in [2, 100000]; got {points}")
    h = 1.5 / points
    return BoundaryOptions(step=h, max_step=h, min_step=min(1e-7, h / 10))


def _near(curve, px, py, problem, xi) -> bool:
    """Is (px, py) with frequency ξ on ``curve``?  Distance to its polyline in box-scaled units
    below 5e-3 (chords of a curved boundary miss it by ~h²κ/8) and the same ξ to 1e-3."""
    sx = problem.x.hi - problem.x.lo
    sy = problem.y.hi - problem.y.lo
    pts = np.column_stack([curve.x / sx, curve.y / sy])
    p = np.array([px / sx, py / sy])
    if np.min(np.abs(curve.xi - xi)) > 1e-3 * max(1.0, abs(xi)):
        return False
    if len(pts) == 1:
        return bool(np.hypot(*(pts[0] - p)) < 5e-3)
    a, b = pts[:-1], pts[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
    d = np.hypot(*(a + t[:, None] * ab - p).T)
    return bool(d.min() < 5e-3)


def regions(equation, x, y, values=None, *, n: int = 24, box=DEFAULT_BOX):
    """Stable node / stable spiral / unstable on an n × n grid (plots of Figs. 3.1b, 3.3b)."""
    problem = BoundaryProblem(equation, x=x, y=y, values=dict(values or {}))
    return classify_regions(problem, lambda fn: rightmost_root(fn, box), nx=n, ny=n)


def point_analysis(equation, point: Mapping[str, float], *, box=DEFAULT_BOX) -> dict:
    """Certified unstable-root count, spectral abscissa and rightmost root at ``point``.

    The spectral abscissa is that of the roots in ``box`` (None when the box holds none)."""
    from continuation.certificates.certify import certify
    fn = equation.bind(dict(point))
    cert = certify(fn, method="argument-principle")
    try:
        root = rightmost_root(fn, box)
    except NumericalFailure:   # no root in the box (e.g. the rods' box excludes the real axis)
        root = None
    # roots the certificate found outside the box (in the notch around an essential
    # singularity) belong to the spectrum too
    extra = [complex(z["re"], z["im"]) for z in cert.evidence.get("notch_unstable_roots", ())]
    candidates = ([] if root is None else [root]) + extra
    if candidates:
        root = max(candidates, key=lambda w: w.real)
    if root is not None and root.real > 0 and cert.unstable_roots == 0:
        raise CertificateDisagreement(f"{fn.equation.name}: a root {root:.6g} with Re ω > 0 beside "
                                      f"an unstable-root count 0 at {dict(point)}")
    return {**{k: float(v) for k, v in point.items()}, "unstable_roots": cert.unstable_roots,
            "unstable_roots_lower_bound": bool(cert.evidence.get("count_is_lower_bound")),
            "spectral_abscissa": None if root is None else root.real,
            "rightmost_re": None if root is None else root.real,
            "rightmost_im": None if root is None else abs(root.imag),
            "certified": bool(cert.proof), "method": cert.method, "box": list(box)}


__all__ = ["stability_boundary", "regions", "point_analysis", "rightmost_root", "math"]
