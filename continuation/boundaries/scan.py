"""Stability boundaries and per-point stability analyses built from the engine's parts.

- :func:`stability_boundary`: find a Hopf point on the box edge (or inside) and trace the
  boundary Δ(iξ; p1, p2) = 0 through it by pseudo-arclength (Fig. 3.7);
- :func:`point_analysis`: at one parameter point, the certified number of unstable roots, the
  spectral abscissa and the rightmost root (the sweep's per-point analysis).
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from continuation.boundaries.real import real_on_axis, real_starts, trace_real_boundary
from continuation.boundaries.problem import BoundaryOptions, BoundaryProblem
from continuation.boundaries.regions import classify_regions
from continuation.boundaries.tracer import trace_boundary
from continuation.errors import CertificateDisagreement, NumericalFailure
from continuation.branches.hopf import hopf_points
from continuation.roots.box import roots_in_box
from continuation.roots.real_axis import real_roots

def rightmost_root(fn, box=None) -> complex:
    """The rightmost root of ``fn`` in ``box``, and on the real segment [re0, re1] when the box
    keeps away from the real axis (functions with essential singularities on it, like the rods'
    Airy determinants: real roots are then found by sign changes, ≥ 0.02 from the singularities).
    Default box: the equation's search box."""
    box = fn.equation.box if box is None else tuple(box)
    candidates = [r.omega for r in roots_in_box(fn, box).rightmost(1)]
    if box[2] > 0:
        # only a real root to the right of the box's rightmost one can be the rightmost
        above = candidates[0].real if candidates else None
        candidates += [complex(x, 0.0) for x in real_roots(fn, box[0], box[1], above=above)]
    if not candidates:
        raise NumericalFailure(f"{fn.equation.name}: no root in box {box} at {fn.values}; widen the box")
    return max(candidates, key=lambda w: w.real)


def stability_boundary(equation, x: tuple[str, float, float], y: tuple[str, float, float],
                       values: Mapping[str, float] | None = None, *, box=None,
                       points: int | None = None, scan: int = 5):
    """Trace every Hopf boundary in the box ``x × y`` that meets a scan line, and every curve
    where a real root crosses ω = 0 (kind ``"real"``, when ``box`` holds the real axis and Δ
    is real there).

    Starting points: Hopf points along y at ``scan`` values of x, then along x at ``scan``
    values of y (a vertical boundary, like the microgravity τg*, meets only the latter).  Each
    start whose point is not already on a traced curve is traced both ways; a traced curve
    that an earlier one covers (by geometry in (x, y, ξ)) is dropped.

    ``points`` sets the step so that a curve crossing the box has about that many points.

    Returns
    -------
    BoundaryScan
        A list of :class:`continuation.boundaries.tracer.BoundaryCurve`; empty only when every
        scan line was searched and none holds a Hopf point.  Scan lines whose search failed are
        listed in its ``failures`` (the curves found are then possibly not all of them).

    Raises
    ------
    NumericalFailure
        When no curve was found and some scan line failed: an empty list would read as "no
        boundary", which was not established.
    """
    box = equation.box if box is None else tuple(box)
    problem = BoundaryProblem(equation, x=x, y=y, values=dict(values or {}))
    options = BoundaryOptions() if points is None else _options_for(points)
    curves = BoundaryScan()
    base = dict(values or {})
    for fixed, free in ((x, y), (y, x)):
        for v in np.linspace(fixed[1], fixed[2], scan):
            try:
                found = hopf_points(equation, free[0], (free[1], free[2]), values={**base, fixed[0]: float(v)},
                                    box=box)
            except NumericalFailure as exc:
                curves.failures.append(f"Hopf search in {free[0]} ∈ [{free[1]:g}, {free[2]:g}] at "
                                       f"{fixed[0]} = {float(v):g}: {exc}")
                continue
            if found.complete is False:
                curves.partial.append(f"Hopf search in {free[0]} ∈ [{free[1]:g}, {free[2]:g}] at "
                                      f"{fixed[0]} = {float(v):g}: crossings with Im ω > {found.box[3]:g} "
                                      f"not searched (roots with Re ω ≥ 0 proven |ω| ≤ {found.height_bound:.6g})")
            for hp in found:
                px, py = (float(v), hp.value) if fixed is x else (hp.value, float(v))
                if any(_near(curve, px, py, problem, hp.omega) for curve in curves):
                    continue
                start = start_from_hopf_at(problem, hp, px, py)
                _add_distinct(curves, trace_boundary(problem, start, options), problem)
        if curves:
            break
    if box[2] <= 0 <= box[3] and real_on_axis(problem):
        # real roots through ω = 0 bound the stable region too (Hayes: the line b = −a)
        for px, py in real_starts(problem, scan):
            if any(c.kind == "real" and _near(c, px, py, problem, 0.0) for c in curves):
                continue
            _add_distinct(curves, trace_real_boundary(problem, (px, py), options), problem)
    if not curves and curves.failures:
        raise NumericalFailure(f"{equation.name}: no boundary found, and {len(curves.failures)} scan line(s) "
                               f"failed, so 'no boundary' is not established; first: {curves.failures[0]}")
    return curves


class BoundaryScan(list):
    """The curves of :func:`stability_boundary`, with the scan lines whose search failed."""

    def __init__(self, curves=()):
        super().__init__(curves)
        self.failures: list[str] = []
        #: scan lines searched in a box that a crossing can pass above (see HopfScanResult)
        self.partial: list[str] = []

    @property
    def complete(self) -> bool:
        """True when every scan line was searched, whole (no failure, nothing above the box)."""
        return not self.failures and not self.partial


def start_from_hopf_at(problem: BoundaryProblem, hp, px: float, py: float):
    """A tracer start at the Hopf point ``hp`` found at (px, py)."""
    from continuation.boundaries.problem import BoundaryPoint
    return BoundaryPoint(px, py, abs(hp.omega), abs(problem.bind(px, py).f(1j * abs(hp.omega))))


def _options_for(points: int) -> BoundaryOptions:
    if not (2 <= points <= 100000):
        raise ValueError(f"points must be in [2, 100000]; got {points}")
    h = 1.5 / points
    return BoundaryOptions(step=h, max_step=h, min_step=min(1e-7, h / 10))


def _near(curve, px, py, problem, xi) -> bool:
    """Is (px, py) with frequency ξ on ``curve``?  Judged by geometry in (x, y, ξ).

    The curve's points are exact solutions joined by chords, so the tolerance scales with the
    chord: within 5e-3 (box-scaled) or a quarter of the nearest chord's length of the
    polyline, and ξ within 1e-3 relative or the chord's own change of ξ of the value
    interpolated there.  A fixed ξ tolerance would reject points between two curve points
    whose ξ differ by more than it (the same curve traced again, once per scan line).
    """
    sx = problem.x.hi - problem.x.lo
    sy = problem.y.hi - problem.y.lo
    pts = np.column_stack([curve.x / sx, curve.y / sy])
    p = np.array([px / sx, py / sy])
    xi_tol = 1e-3 * max(1.0, abs(xi))
    if len(pts) == 1:
        return bool(np.hypot(*(pts[0] - p)) < 5e-3 and abs(curve.xi[0] - xi) <= xi_tol)
    a, b = pts[:-1], pts[1:]
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(length2, 1e-300), 0, 1)
    d = np.hypot(*(a + t[:, None] * ab - p).T)
    xi_a, xi_b = curve.xi[:-1], curve.xi[1:]
    xi_at = xi_a + t * (xi_b - xi_a)
    close = d < np.maximum(5e-3, 0.25 * np.sqrt(length2))
    same_xi = np.abs(xi_at - xi) <= np.maximum(xi_tol, np.abs(xi_b - xi_a))
    return bool(np.any(close & same_xi))


def covers(curve, other, problem) -> bool:
    """Whether every point of ``other`` lies on ``curve`` (in the sense of :func:`_near`)."""
    return all(_near(curve, px, py, problem, xi) for px, py, xi in zip(other.x, other.y, other.xi))


def _add_distinct(curves: list, new, problem) -> None:
    """Append ``new`` unless a curve already covers it; replace the curves it covers."""
    if any(covers(curve, new, problem) for curve in curves):
        return
    curves[:] = [c for c in curves if not covers(new, c, problem)]
    curves.append(new)


def regions(equation, x, y, values=None, *, n: int = 24, box=None):
    """Stable node / stable spiral / unstable on an n × n grid (plots of Figs. 3.1b, 3.3b)."""
    problem = BoundaryProblem(equation, x=x, y=y, values=dict(values or {}))
    return classify_regions(problem, lambda fn: rightmost_root(fn, box), nx=n, ny=n,
                            unstable=lambda fn, root: _unstable_outside(fn, box))


def _unstable_outside(fn, box) -> bool:
    """Whether ``fn`` has a root with Re ω > 0 that the search ``box`` cannot hold: never when
    the box covers [0, R] × [−R, R] (R the proven radius of unstable roots), else by the
    certified count."""
    from continuation.certificates.certify import certify
    re0, re1, im0, im1 = fn.equation.box if box is None else tuple(box)
    radius = fn.unstable_radius()
    if radius is not None and re1 >= radius and im1 >= radius and im0 <= (
            0.0 if fn.quasi_coefficients() is not None else -radius):
        return False    # real coefficients: the roots are symmetric about the real axis
    return certify(fn, method="argument-principle").unstable_roots > 0


def point_analysis(equation, point: Mapping[str, float], *, box=None, exact: bool = False) -> dict:
    """Certified unstable-root count, spectral abscissa and rightmost root at ``point``.

    The spectral abscissa is that of the roots in ``box`` (default: the equation's search
    box; and on its real segment when the box keeps off the real axis, see
    :func:`rightmost_root`).  When that search fails (e.g. the box holds no root there) the row
    says so in ``rightmost_failure`` (the message; None when the search succeeded) and the
    three root fields are None: a failed search, not "no root".  The certified count does not
    depend on the box; its failure raises.  ``exact`` takes the count in ball arithmetic (a
    proof where the certificate says so)."""
    box = equation.box if box is None else tuple(box)
    from continuation.certificates.certify import certify
    fn = equation.bind(dict(point))
    cert = certify(fn, method="argument-principle", exact=exact)
    try:
        root, failure = rightmost_root(fn, box), None
    except NumericalFailure as exc:
        root, failure = None, f"rightmost root not found: {exc}"
    # roots the certificate found outside the box (in the notch around an essential
    # singularity) belong to the spectrum too
    extra = [complex(z["re"], z["im"]) for z in cert.evidence.get("notch_unstable_roots", ())]
    if root is not None and extra:
        root = max([root] + extra, key=lambda w: w.real)
    if cert.unstable_roots == 0 and any(w.real > 0 for w in extra + ([] if root is None else [root])):
        worst = max(extra + ([] if root is None else [root]), key=lambda w: w.real)
        raise CertificateDisagreement(f"{fn.equation.name}: a root {worst:.6g} with Re ω > 0 beside "
                                      f"an unstable-root count 0 at {dict(point)}")
    return {**{k: float(v) for k, v in point.items()}, "unstable_roots": cert.unstable_roots,
            "unstable_roots_lower_bound": bool(cert.evidence.get("count_is_lower_bound")),
            "spectral_abscissa": None if root is None else root.real,
            "rightmost_im": None if root is None else abs(root.imag),
            "rightmost_failure": failure,
            "certified": bool(cert.proof), "method": cert.method, "box": list(box)}


__all__ = ["stability_boundary", "BoundaryScan", "regions", "point_analysis", "rightmost_root"]
