"""Stability boundaries in a plane of two parameters: two-parameter Hopf continuation.

The boundary Δ(iξ; x, y) = 0 of :mod:`continuation.boundaries.problem` (its equations (*)) is
traced by pseudo-arclength continuation with both parameters free:

- unknowns are scaled, v = (ξ/sξ, x/Lx, y/Ly) with Lx, Ly the widths of the parameter box and
  sξ the starting frequency, so that one step length means the same in any units;
- the tangent is the null vector of the 2×3 Jacobian of (*) (the cross product of its rows),
  with ∂Δ(iξ)/∂ξ = i Δ'(iξ) and ∂Δ/∂p from :meth:`BoundCharacteristic.dp`;
- the predictor steps along the tangent; the corrector is a chord Newton iteration on (*)
  augmented by the arclength condition t·(v − v_pred) = 0, reusing the Jacobian of the last
  accepted point (one evaluation of Δ per iteration);
- the step grows when the corrector converges easily and shrinks when it is slow, fails, jumps
  (correction larger than the step) or turns too sharply;
- the trace stops at the edge of the box (the last point is solved exactly on the edge), when
  ξ falls to zero (the Hopf curve meets a real-root curve), or after ``max_points``.

:class:`BoundaryTracer` is an iterator over :class:`BoundaryPoint`; :func:`trace_boundary`
collects both directions from a starting point into a :class:`BoundaryCurve`.  Starting points
come from :func:`find_start` (a scan of the spectral abscissa along one axis, or a guess) or
:func:`start_from_hopf` (:mod:`continuation.boundaries.start`); :func:`write_csv` writes curves.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from typing import Callable, Iterator, Sequence

import numpy as np

from continuation.boundaries.problem import (BoundaryOptions, BoundaryPoint, BoundaryProblem, _Evaluator,
                                             _solve_fixed)
from continuation.boundaries.start import start_from_hopf
from continuation.errors import NumericalFailure
from continuation.records import HopfPoint

__all__ = ["BoundaryTracer", "BoundaryCurve", "trace_boundary", "write_csv"]


def _tangent(J: np.ndarray) -> np.ndarray:
    t = np.cross(J[0], J[1])
    n = np.linalg.norm(t)
    if not (n > 1e-14 * np.linalg.norm(J[0]) * np.linalg.norm(J[1])) or not np.isfinite(n):
        raise NumericalFailure("boundary: the 2x3 Jacobian of Δ(iξ) is singular (double root "
                               "or ξ = 0); the curve cannot be continued here")
    return t / n


class BoundaryTracer:
    """Iterator over the points of a Hopf boundary, from ``start`` in one direction.

    Parameters
    ----------
    problem : BoundaryProblem
    start : BoundaryPoint
        A point on the boundary (:func:`find_start`, :func:`start_from_hopf`).
    options : BoundaryOptions, optional
    direction : +1 or -1
        +1 moves first towards increasing values of whichever parameter changes faster (in box
        units) at the start; -1 the other way.

    After iteration, ``status`` is one of ``"box"``, ``"xi_to_zero"``, ``"max_points"``,
    ``"closed"`` or ``"failed"`` (with ``message``); ``evaluations`` counts calls of Δ, Δ' and
    symbolic ∂Δ/∂p (finite-difference ∂Δ/∂p count as calls of Δ).
    """

    def __init__(self, problem: BoundaryProblem, start: BoundaryPoint,
                 options: BoundaryOptions | None = None, direction: int = 1):
        if direction not in (1, -1):
            raise ValueError(f"direction must be +1 or -1; got {direction}")
        if not isinstance(start, BoundaryPoint):
            raise ValueError(f"start must be a BoundaryPoint; got {type(start).__name__}")
        self.problem = problem
        self.options = options or BoundaryOptions()
        self.direction = direction
        self.start = start
        self.status = "running"
        self.message = ""
        self.points = 0
        self._ev = _Evaluator(problem)
        self._scale = np.array([max(abs(start.xi), 1e-12), problem.x.width, problem.y.width])
        self._h = self.options.step
        self._v = None
        self._curvature = None

    @property
    def evaluations(self) -> int:
        return self._ev.total

    @property
    def counts(self) -> dict:
        return dict(self._ev.counts)

    def __iter__(self) -> Iterator[BoundaryPoint]:
        return self

    def __next__(self) -> BoundaryPoint:
        if self.status != "running":
            raise StopIteration
        if self._v is not None and self.points >= self.options.max_points:
            return self._stop("max_points", f"{self.points} points")
        try:
            return self._first() if self._v is None else self._step()
        except NumericalFailure as exc:
            if self.options.on_failure == "raise":
                self.status, self.message = "failed", str(exc)
                raise
            return self._stop("failed", str(exc))

    # -- internals ------------------------------------------------------------------------

    def _stop(self, status: str, message: str = ""):
        self.status, self.message = status, message
        raise StopIteration

    def _u(self, v: np.ndarray) -> np.ndarray:
        return v * self._scale

    def _jac_scaled(self, u: np.ndarray) -> np.ndarray:
        return self._ev.jacobian(*u) * self._scale

    def _factor(self, Jv: np.ndarray, t: np.ndarray) -> np.ndarray:
        A = np.vstack([Jv, t])
        try:
            return np.linalg.inv(A)
        except np.linalg.LinAlgError:
            raise NumericalFailure("boundary: singular augmented Jacobian") from None

    def _first(self) -> BoundaryPoint:
        s = self.start
        u = np.array([s.xi, s.x, s.y])
        if not self.problem.inside(s.x, s.y):
            raise ValueError(f"start ({self.problem.x.name}, {self.problem.y.name}) = "
                             f"({s.x:g}, {s.y:g}) must lie in the box [{self.problem.x.lo:g}, "
                             f"{self.problem.x.hi:g}] x [{self.problem.y.lo:g}, {self.problem.y.hi:g}]")
        Jv = self._jac_scaled(u)
        t = _tangent(Jv)
        lead = 1 if abs(t[1]) >= abs(t[2]) else 2
        if t[lead] < 0:
            t = -t
        self._t = self.direction * t
        self._v = u / self._scale
        self._v0 = self._v.copy()
        self._Ainv = self._factor(Jv, self._t)
        self.points = 1
        return s

    def _chord(self, v_pred: np.ndarray) -> tuple[np.ndarray | None, float, int]:
        """Quasi-Newton from the predictor: the last point's Jacobian, improved by Broyden's
        rank-one updates; one evaluation of Δ per iteration.

        Returns (v, |Δ| at v, iterations) once the next correction would be below ``newton_tol``
        (v is the iterate at which Δ was evaluated, so the residual is exact), or
        (None, nan, iterations) when the iteration is slow or diverges.
        """
        opts = self.options
        v = v_pred.copy()
        B = self._Ainv.copy()
        prev = math.inf
        G_old = s_old = None
        for k in range(1, opts.max_newton + 1):
            F = self._ev.residual(*self._u(v))
            G = np.array([F[0], F[1], float(self._t @ (v - v_pred))])
            if G_old is not None:
                yk = G - G_old
                By = B @ yk
                denom = float(s_old @ By)
                if denom != 0 and math.isfinite(denom):
                    B = B + np.outer(s_old - By, s_old @ B) / denom
            delta = -(B @ G)
            nrm = float(np.max(np.abs(delta)))
            if not math.isfinite(nrm):
                return None, math.nan, k
            if nrm <= opts.newton_tol:
                return v, float(np.hypot(F[0], F[1])), k
            if k > 1 and nrm > 0.5 * prev:
                # slow or diverging: accept only at the noise floor
                if nrm <= 1e3 * opts.newton_tol:
                    return v, float(np.hypot(F[0], F[1])), k
                return None, math.nan, k
            v = v + delta
            prev, G_old, s_old = nrm, G, delta
        return None, math.nan, opts.max_newton

    def _step(self) -> BoundaryPoint:
        opts = self.options
        v_old, t_old = self._v, self._t
        while True:
            h = self._h
            if h < opts.min_step:
                xi_small = self._v[0] < 1e-2  # ξ below 1 % of its start: the BT-like end
                if xi_small:
                    return self._stop("xi_to_zero", "step underflow as xi -> 0")
                raise NumericalFailure(
                    f"boundary: step fell below min_step={opts.min_step:g} at "
                    f"({self.problem.x.name}, {self.problem.y.name}) = "
                    f"({self._u(v_old)[1]:.6g}, {self._u(v_old)[2]:.6g}); lower min_step or "
                    "raise max_newton")
            v_pred = v_old + h * t_old
            if self._curvature is not None:
                v_pred = v_pred + 0.5 * h * h * self._curvature
            v_new, res, its = self._chord(v_pred)
            if v_new is None or np.max(np.abs(v_new - v_pred)) > 0.5 * h + 10 * opts.newton_tol:
                self._h = h * opts.shrink
                continue
            u_new = self._u(v_new)
            if u_new[0] <= opts.xi_min * self._scale[0]:
                # ξ → 0: the Hopf curve ends on a curve of real roots; approach it by halving
                if h <= 1e-3 or v_old[0] <= 1e-3:
                    return self._stop("xi_to_zero", f"xi = {self._u(v_old)[0]:.3g} at the end")
                self._h = h * opts.shrink
                continue
            if not self.problem.inside(u_new[1], u_new[2]):
                return self._clip(v_old, v_new)
            Jv = self._jac_scaled(u_new)
            t_new = _tangent(Jv)
            if t_new @ t_old < 0:
                t_new = -t_new
            if t_new @ t_old < math.cos(opts.max_angle):
                self._h = h * opts.shrink
                continue
            break
        # closed curve: the step passed by the start point again
        if self.points >= 3 and _segment_distance(self._v0, v_old, v_new) < 0.25 * h:
            return self._stop("closed", "the boundary closed on its start point")
        arc = float(np.linalg.norm(v_new - v_old))
        self._curvature = (t_new - t_old) / arc if arc > 0 else None
        self._v, self._t = v_new, t_new
        self._Ainv = self._factor(Jv, t_new)
        if its <= 5:
            self._h = min(h * opts.grow, opts.max_step)
        elif its >= 7:
            self._h = max(h * 0.7, opts.min_step)
        self.points += 1
        return BoundaryPoint(float(u_new[1]), float(u_new[2]), float(u_new[0]), res)

    def _clip(self, v_old: np.ndarray, v_new: np.ndarray) -> BoundaryPoint:
        """Last point: the crossing of the box edge, solved exactly on the edge."""
        p = self.problem
        u_old, u_new = self._u(v_old), self._u(v_new)
        crossings = []
        for idx, axis in ((1, p.x), (2, p.y)):
            for edge in (axis.lo, axis.hi):
                if (u_old[idx] - edge) * (u_new[idx] - edge) < 0 or (
                        not axis.contains(u_new[idx]) and u_old[idx] == edge):
                    lam = (edge - u_old[idx]) / (u_new[idx] - u_old[idx])
                    crossings.append((lam, idx, edge))
        crossings.sort()
        for lam, idx, edge in crossings:
            u = u_old + lam * (u_new - u_old)
            u[idx] = edge
            if lam <= 1e-12:
                return self._stop("box", "started on the box edge")
            try:
                u, res = _solve_fixed(self._ev, u, idx, self._scale)
            except NumericalFailure:
                continue
            if p.inside(u[1], u[2]) and u[0] > 0:
                self.points += 1
                self.status, self.message = "box", f"{'x' if idx == 1 else 'y'} = {edge:g}"
                return BoundaryPoint(float(u[1]), float(u[2]), float(u[0]), float(res))
        raise NumericalFailure("boundary: could not solve the last point on the box edge")


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    d = b - a
    lam = float(np.clip((p - a) @ d / max(d @ d, 1e-300), 0.0, 1.0))
    return float(np.linalg.norm(a + lam * d - p))


# ---------------------------------------------------------------------------------------------
# curves


@dataclass(frozen=True)
class BoundaryCurve:
    """A traced boundary: points ordered along the curve.

    ``status`` holds the stop reason of each direction traced; ``evaluations`` the number of
    calls of Δ, Δ' and ∂Δ/∂p spent on tracing (not on finding the start).
    """

    x_name: str
    y_name: str
    x: np.ndarray
    y: np.ndarray
    xi: np.ndarray
    residual: np.ndarray
    status: tuple[str, ...] = ()
    evaluations: int = 0
    #: "hopf" (Δ(iξ; x, y) = 0, ξ > 0) or "real" (a real root through ω = 0: Δ(0; x, y) = 0)
    kind: str = "hopf"

    @classmethod
    def from_points(cls, problem: BoundaryProblem, points: Sequence[BoundaryPoint],
                    status: tuple[str, ...] = (), evaluations: int = 0) -> "BoundaryCurve":
        arr = np.array([[q.x, q.y, q.xi, q.residual] for q in points], dtype=float).reshape(-1, 4)
        return cls(problem.x.name, problem.y.name, arr[:, 0], arr[:, 1], arr[:, 2], arr[:, 3],
                   tuple(status), int(evaluations))

    def __len__(self) -> int:
        return len(self.x)

    @property
    def points(self) -> list[BoundaryPoint]:
        return [BoundaryPoint(*map(float, row))
                for row in zip(self.x, self.y, self.xi, self.residual)]

    @property
    def evaluations_per_point(self) -> float:
        return self.evaluations / max(len(self), 1)

    def _repr_html_(self) -> str:
        from continuation.records import html_table
        rows = [("axes", f"{self.x_name} × {self.y_name}"), ("points", len(self)), ("stop reasons", self.status)]
        if len(self):
            rows += [(f"{self.x_name} range", f"[{np.min(self.x):.6g}, {np.max(self.x):.6g}]"),
                     (f"{self.y_name} range", f"[{np.min(self.y):.6g}, {np.max(self.y):.6g}]"),
                     ("ξ range", f"[{np.min(self.xi):.6g}, {np.max(self.xi):.6g}]"),
                     ("largest |Δ(iξ)|", f"{np.max(self.residual):.2e}")]
        return html_table("Stability boundary curve", rows)

    def _repr_png_(self) -> bytes | None:
        if not len(self):
            return None
        from continuation.plotting import boundary_figure, png_bytes
        return png_bytes(boundary_figure(self))

    def to_csv(self, path) -> None:
        """Columns: x name, y name, xi, residual (:func:`write_csv` for several curves)."""
        write_csv([self], path)

    def as_json(self) -> dict:
        return {"kind": self.kind, "x": self.x_name, "y": self.y_name, "status": list(self.status),
                "evaluations": self.evaluations,
                "points": [{self.x_name: float(a), self.y_name: float(b), "xi": float(c),
                            "residual": float(d)}
                           for a, b, c, d in zip(self.x, self.y, self.xi, self.residual)]}


def write_csv(curves: Sequence["BoundaryCurve"], path, *, kinds: Sequence[str] | None = None,
              time_unit: Callable[[float, float], float] | None = None) -> None:
    """The points of ``curves``, one row each, values written to round-trip (repr).

    Columns: ``curve`` (its index, when there are several curves or ``kinds`` are given), the
    x and y names, ``xi`` (dimensionless frequency), ``omega_rad_per_s`` (when ``time_unit(x, y)``
    gives the seconds per model time unit there), ``residual``, and last ``kind`` (with
    ``curve``).
    """
    several = len(curves) != 1 or kinds is not None
    first = curves[0] if curves else None
    names = [first.x_name, first.y_name] if first is not None else ["x", "y"]
    header = (["curve"] if several else []) + names + ["xi"] \
        + (["omega_rad_per_s"] if time_unit is not None else []) + ["residual"] \
        + (["kind"] if several else [])
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for k, curve in enumerate(curves):
            kind = kinds[k] if kinds is not None else curve.kind
            for xv, yv, xi, res in zip(curve.x, curve.y, curve.xi, curve.residual):
                row = ([k] if several else []) + [repr(float(xv)), repr(float(yv)), repr(float(xi))]
                if time_unit is not None:
                    row.append(repr(float(xi) / time_unit(float(xv), float(yv))))
                writer.writerow(row + [repr(float(res))] + ([kind] if several else []))


def trace_boundary(problem: BoundaryProblem, start: BoundaryPoint | HopfPoint,
                   options: BoundaryOptions | None = None, *,
                   both_directions: bool = True) -> BoundaryCurve:
    """Trace the boundary through ``start`` (both ways by default) into a :class:`BoundaryCurve`.

    ``start`` is a :class:`BoundaryPoint` or a :class:`HopfPoint` (see :func:`start_from_hopf`).
    Points run from the end reached with direction -1 to the end reached with +1.
    """
    if isinstance(start, HopfPoint):
        start = start_from_hopf(problem, start)
    forward = BoundaryTracer(problem, start, options, direction=1)
    ahead = list(forward)
    statuses = [forward.status]
    evaluations = forward.evaluations
    behind: list[BoundaryPoint] = []
    if both_directions and forward.status != "closed":
        backward = BoundaryTracer(problem, start, options, direction=-1)
        behind = list(backward)[1:]
        statuses.insert(0, backward.status)
        evaluations += backward.evaluations
    return BoundaryCurve.from_points(problem, behind[::-1] + ahead, tuple(statuses), evaluations)
