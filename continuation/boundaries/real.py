"""Boundaries where a real root crosses ω = 0: the curve Δ(0; x, y) = 0.

Half of a stability boundary can be of this kind (Hayes' equation x' = ax + bx(t − 1): the
line b = −a, next to the Hopf curve).  Along it Δ(0; x, y) is one real equation in two
unknowns, traced by pseudo-arclength in box-scaled coordinates: a predictor along the
tangent, a Newton corrector along the gradient (orthogonal to the tangent), the step halved
when the corrector is slow or the tangent turns too fast.  Starting points are the sign
changes of Δ(0; ·) on scan lines, refined by Brent's method.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from continuation.boundaries.problem import BoundaryOptions, BoundaryPoint, BoundaryProblem
from continuation.boundaries.tracer import BoundaryCurve
from continuation.errors import NumericalFailure


def real_on_axis(problem: BoundaryProblem) -> bool:
    """Whether Δ(0; x, y) is real (checked at the box centre) and ω = 0 no singular point."""
    fn = problem.bind(0.5 * (problem.x.lo + problem.x.hi), 0.5 * (problem.y.lo + problem.y.hi))
    if any(abs(z) < 1e-12 for z in fn.singular_points()):
        return False
    value = fn.f(0.0)
    return abs(value.imag) <= 1e-12 * max(1.0, abs(value))


class _ZeroFunction:
    """g(x, y) = Re Δ(0; x, y) and its gradient, counting evaluations."""

    def __init__(self, problem: BoundaryProblem):
        self.problem = problem
        self.evaluations = 0

    def value(self, x: float, y: float) -> float:
        self.evaluations += 1
        return self.problem.bind(x, y).f(0.0).real

    def gradient(self, x: float, y: float) -> np.ndarray:
        fn = self.problem.bind(x, y)
        self.evaluations += 2
        return np.array([fn.dp(self.problem.x.name, 0.0).real, fn.dp(self.problem.y.name, 0.0).real])


def real_starts(problem: BoundaryProblem, scan: int = 5, samples: int = 64) -> list[tuple[float, float]]:
    """Points of Δ(0; x, y) = 0 on ``scan`` lines x = const and ``scan`` lines y = const."""
    g = _ZeroFunction(problem)
    starts = []
    xs = np.linspace(problem.x.lo, problem.x.hi, scan)
    ys = np.linspace(problem.y.lo, problem.y.hi, scan)
    for fixed_is_x, fixed_values, free in ((True, xs, problem.y), (False, ys, problem.x)):
        for v in fixed_values:
            def along(u, v=float(v), fixed_is_x=fixed_is_x):
                return g.value(v, u) if fixed_is_x else g.value(u, v)
            grid = np.linspace(free.lo, free.hi, samples + 1)
            values = [along(u) for u in grid]
            for u0, u1, g0, g1 in zip(grid, grid[1:], values, values[1:]):
                if g0 == 0.0:
                    root = float(u0)
                elif g0 * g1 < 0:
                    root = brentq(along, u0, u1, xtol=1e-15 * max(1.0, abs(u0)), rtol=1e-15)
                else:
                    continue
                starts.append((float(v), root) if fixed_is_x else (root, float(v)))
    return starts


def trace_real_boundary(problem: BoundaryProblem, start: tuple[float, float],
                        options: BoundaryOptions | None = None) -> BoundaryCurve:
    """The curve Δ(0; x, y) = 0 through ``start`` = (x, y), both ways to the box's edges.

    Returns a :class:`BoundaryCurve` of kind ``"real"`` (ξ = 0 at every point; ``residual``
    = |Δ(0; x, y)|).  Stops per direction: ``"box"``, ``"max_points"``, ``"closed"``, or
    ``"failed"`` (the corrector failed at ``min_step``; raises NumericalFailure when
    ``options.on_failure == "raise"``).
    """
    options = options or BoundaryOptions()
    g = _ZeroFunction(problem)
    scale = np.array([problem.x.width, problem.y.width])
    v0 = _correct(g, np.array(start, dtype=float) / scale, scale, options)
    if v0 is None:
        raise NumericalFailure(f"real boundary: no point of Δ(0; x, y) = 0 near {start}")
    halves, statuses = [], []
    for direction in (1, -1):
        points, status = _trace_one(g, problem, v0, direction, scale, options)
        halves.append(points)
        statuses.append(status)
        if status == "closed":
            break
    ahead = halves[0]
    behind = halves[1][1:] if len(halves) > 1 else []
    ordered = behind[::-1] + ahead
    pts = [BoundaryPoint(float(v[0] * scale[0]), float(v[1] * scale[1]), 0.0,
                         abs(problem.bind(v[0] * scale[0], v[1] * scale[1]).f(0.0))) for v in ordered]
    curve = BoundaryCurve.from_points(problem, pts, tuple(statuses[::-1]), g.evaluations)
    return BoundaryCurve(curve.x_name, curve.y_name, curve.x, curve.y, curve.xi, curve.residual,
                         curve.status, curve.evaluations, kind="real")


def _tangent(grad: np.ndarray) -> np.ndarray:
    t = np.array([-grad[1], grad[0]])
    norm = np.hypot(*t)
    if norm == 0:
        raise NumericalFailure("real boundary: ∇Δ(0; x, y) = 0 (a singular point of the curve)")
    return t / norm


def _scaled_gradient(g: _ZeroFunction, v: np.ndarray, scale: np.ndarray) -> np.ndarray:
    return g.gradient(*(v * scale)) * scale


def _correct(g, v, scale, options: BoundaryOptions):
    """Newton along the gradient onto g = 0 (the correction is orthogonal to the tangent)."""
    for _ in range(options.max_newton):
        value = g.value(*(v * scale))
        grad = _scaled_gradient(g, v, scale)
        norm2 = float(grad @ grad)
        if norm2 == 0 or not math.isfinite(norm2):
            return None
        step = value / norm2 * grad
        v = v - step
        if np.hypot(*step) <= options.newton_tol:
            return v
    return None


def _trace_one(g, problem, v0, direction, scale, options: BoundaryOptions):
    points = [v0]
    lo = np.array([problem.x.lo, problem.y.lo]) / scale
    hi = np.array([problem.x.hi, problem.y.hi]) / scale
    t = direction * _tangent(_scaled_gradient(g, v0, scale))
    h = options.step
    while len(points) < options.max_points:
        v = points[-1]
        corrected = _correct(g, v + h * t, scale, options)
        if corrected is not None:
            t_new = _tangent(_scaled_gradient(g, corrected, scale))
            if t_new @ t < 0:
                t_new = -t_new
            turned = math.acos(min(1.0, max(-1.0, float(t_new @ t))))
            moved = np.hypot(*(corrected - v))
            if turned <= options.max_angle and 0.5 * h <= moved <= 1.5 * h:
                if np.any(corrected < lo - 1e-12) or np.any(corrected > hi + 1e-12):
                    points.append(_to_edge(g, v, corrected, lo, hi, scale, options))
                    return points, "box"
                if len(points) > 3 and np.hypot(*(corrected - v0)) < 0.5 * h:
                    return points, "closed"
                points.append(corrected)
                t = t_new
                h = min(h * options.grow, options.max_step)
                continue
        if h <= options.min_step:
            message = f"real boundary: corrector failed at the smallest step near {v * scale}"
            if options.on_failure == "raise":
                raise NumericalFailure(message)
            return points, "failed"
        h = max(h * options.shrink, options.min_step)
    return points, "max_points"


def _to_edge(g, inside, outside, lo, hi, scale, options):
    """The curve's point on the box edge between ``inside`` and ``outside``: the chord's exit
    point, corrected onto g = 0 along the edge (Brent's method on that edge)."""
    d = outside - inside
    ts = []
    for k in range(2):
        for bound in (lo[k], hi[k]):
            if d[k] != 0:
                s = (bound - inside[k]) / d[k]
                if 0 <= s <= 1:
                    ts.append((s, k, bound))
    s, k, bound = min(ts)
    guess = inside + s * d
    other = 1 - k
    width = max(abs(d[other]), 1e-9)

    def along(u):
        v = np.empty(2)
        v[k], v[other] = bound, u
        return g.value(*(v * scale))
    a, b = guess[other] - width, guess[other] + width
    a, b = max(a, lo[other]), min(b, hi[other])
    if a < b and along(a) * along(b) < 0:
        u = brentq(along, a, b, xtol=1e-15, rtol=1e-15)
        v = np.empty(2)
        v[k], v[other] = bound, u
        return v
    return np.clip(guess, lo, hi)
