"""Natural-parameter continuation of roots of Δ(ω; p) = 0.

Problem, method and result are three objects: :class:`TrackingProblem` (what: the
characteristic function, the parameter, the path, the starting roots), :class:`TrackerOptions`
(how: steps, tolerances, precision) and :class:`Branch` (what came out).
:class:`Tracker` is an iterator over :class:`TrackPoint` s; :func:`track` collects them.

Each step predicts with the implicit-function theorem, dω/dp = −Δ_p/Δ_ω, corrects with
Newton, and is rejected (step halved) when Newton is slow or fails, when a corrected root lies
too far from its prediction (a jump to another branch), or when two tracked roots collapse onto
one.  When Newton stalls at rounding level in double precision, the step is redone in mpmath.
Non-convergence at ``min_step`` ends the iteration with ``status == "failed"`` and a message,
or raises :class:`NumericalFailure` if ``on_failure="raise"``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterator, Sequence

import numpy as np

from continuation.errors import NumericalFailure
from continuation.roots.newton import newton, newton_mp
from continuation.validation import check_choice, check_int, check_real, check_step_factors, check_steps, finite
from continuation.roots.precision import Precision
from continuation.records import Root


@dataclass(frozen=True)
class TrackingProblem:
    """Follow ``roots`` of ``fn`` as ``parameter`` goes from ``start`` to ``stop``.

    Parameters
    ----------
    fn : BoundCharacteristic
        The characteristic function; its value of ``parameter`` is replaced by ``start``.
    parameter : str
    start, stop : float
    roots : sequence of complex or Root
        Roots of Δ(·; start) to follow (dimensionless ω).
    """

    fn: object
    parameter: str
    start: float
    stop: float
    roots: tuple = ()

    def __post_init__(self):
        self.fn.param(self.parameter)  # ValueError naming the valid parameters
        start = finite("start", self.start)
        stop = finite("stop", self.stop)
        if start == stop:
            raise ValueError(f"stop: must differ from start={start}; got {stop}")
        roots = tuple(complex(r.omega if isinstance(r, Root) else r) for r in self.roots)
        if not roots:
            raise ValueError("roots: need at least one starting root; got none")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "stop", stop)
        object.__setattr__(self, "roots", roots)

    def at(self, value: float):
        """The characteristic function at parameter ``value``."""
        return self.fn.with_param(self.parameter, value)


@dataclass(frozen=True)
class TrackerOptions:
    """How the tracker steps.

    Parameters
    ----------
    step, min_step, max_step : float or None
        Initial, smallest and largest parameter step (absolute, > 0).  None: 1/50, 1e-10 and
        1/4 of |stop − start|.  Must satisfy ``min_step <= step <= max_step``.
    grow, shrink : float
        Step factor after an easy step (> 1) and after a rejected one (in (0, 1)).
    easy_iterations : int
        A step whose Newton needed at most this many iterations for every root is "easy".
    max_newton : int
        Newton iterations allowed per root per step.
    newton_tol : float
        Relative tolerance on the Newton correction.
    jump_tol : float
        Reject when |corrected − predicted| > jump_tol·|predicted − previous| + jump_abs·max(1,|ω|).
    jump_abs : float
    max_move : float
        Reject when a root would move (predicted or corrected) by more than
        max_move·max(1, |ω|) in one step: near a collision the predictor slope blows up.
    collapse_tol : float
        Reject when two tracked roots come within collapse_tol·max(1, |ω|) of each other.
    precision : Precision
        Precision of the mpmath corrector when double precision stalls (DOUBLE: never switch).
    on_failure : {"raise", "stop"}
        Raise :class:`NumericalFailure` instead of ending with ``status == "failed"``.
    """

    step: float | None = None
    min_step: float | None = None
    max_step: float | None = None
    grow: float = 1.6
    shrink: float = 0.5
    easy_iterations: int = 4
    max_newton: int = 10
    newton_tol: float = 1e-13
    jump_tol: float = 0.5
    jump_abs: float = 1e-4
    max_move: float = 0.05
    collapse_tol: float = 1e-6
    precision: Precision = Precision(30)
    on_failure: str = "stop"

    def __post_init__(self):
        check_steps(self.min_step, self.step, self.max_step, optional=True)
        check_step_factors(self.grow, self.shrink)
        check_int("easy_iterations", self.easy_iterations, 1, 100)
        check_int("max_newton", self.max_newton, 1, 1000)
        for name in ("newton_tol", "jump_tol", "jump_abs", "collapse_tol", "max_move"):
            check_real(name, getattr(self, name), 0.0, low_open=True)
        if not isinstance(self.precision, Precision):
            raise ValueError(f"precision must be a Precision (DOUBLE for double only); got {self.precision!r}")
        check_choice("on_failure", self.on_failure, ("raise", "stop"))

    def resolved(self, span: float) -> tuple[float, float, float]:
        """(step, min_step, max_step) for a path of length ``span``."""
        max_step = self.max_step if self.max_step is not None else span / 4
        min_step = self.min_step if self.min_step is not None else min(span * 1e-10, max_step)
        step = self.step if self.step is not None else min(max(span / 50, min_step), max_step)
        if not min_step <= step <= max_step:
            raise ValueError(f"min_step <= step <= max_step required; got min_step={min_step}, "
                             f"step={step}, max_step={max_step} (for |stop - start| = {span})")
        return step, min_step, max_step


@dataclass(frozen=True)
class TrackPoint:
    """Roots at one parameter value along the path."""

    value: float
    roots: tuple
    step: float = 0.0

    @property
    def omegas(self) -> tuple:
        return tuple(r.omega for r in self.roots)


@dataclass(frozen=True)
class Branch:
    """A tracked path: ``values`` (n,) and ``roots`` (n, m) complex, with the final status."""

    parameter: str
    values: np.ndarray
    roots: np.ndarray
    status: str = "completed"
    message: str = ""
    precisions: tuple = ()

    @classmethod
    def from_points(cls, points: Sequence[TrackPoint], parameter: str, status: str = "completed",
                    message: str = "") -> "Branch":
        values = np.array([p.value for p in points], dtype=float)
        m = len(points[0].roots) if points else 0
        roots = np.array([[r.omega for r in p.roots] for p in points], dtype=complex).reshape(len(points), m)
        precisions = tuple(tuple(r.precision for r in p.roots) for p in points)
        return cls(parameter, values, roots, status, message, precisions)

    def __len__(self) -> int:
        return len(self.values)

    def __repr__(self) -> str:
        if not len(self):
            return f"Branch({self.parameter}: empty, {self.status})"
        return (f"Branch({self.parameter} from {self.values[0]:.6g} to {self.values[-1]:.6g}, "
                f"{len(self)} points, {self.roots.shape[1]} root(s), {self.status})")

    def plot(self, ax=None):
        """Re ω (solid) and Im ω (dashed) of each tracked root against the parameter
        (:func:`continuation.plotting.branch_figure`); returns the axes."""
        from continuation.plotting import branch_figure
        fig = branch_figure(self, ax)
        return fig.axes[0] if ax is None else ax

    def _repr_html_(self) -> str:
        from continuation.records import format_complex, html_table
        rows = [("parameter", self.parameter), ("points", len(self)), ("status", self.status)]
        if len(self):
            rows += [("from", f"{self.values[0]:.6g}"), ("to", f"{self.values[-1]:.6g}")]
            rows += [(f"root {k + 1} at the end", format_complex(complex(self.roots[-1, k])))
                     for k in range(self.roots.shape[1])]
        if self.message:
            rows.append(("message", self.message))
        return html_table("Tracked branch", rows)

    def _repr_png_(self) -> bytes | None:
        if not len(self):
            return None
        from continuation.plotting import branch_figure, png_bytes
        return png_bytes(branch_figure(self))


class Tracker:
    """Iterator over :class:`TrackPoint` from ``problem.start`` to ``problem.stop``.

    The first point yielded is the (re-polished) start.  After the iteration ``status`` is
    ``"completed"`` or ``"failed"`` (with ``message``); ``steps``, ``rejections`` and
    ``mp_steps`` count what happened.
    """

    def __init__(self, problem: TrackingProblem, options: TrackerOptions = TrackerOptions()):
        self.problem = problem
        self.options = options
        self.step, self.min_step, self.max_step = options.resolved(abs(problem.stop - problem.start))
        self.status = "pending"
        self.message = ""
        self.steps = 0
        self.rejections = 0
        self.mp_steps = 0
        self._precision = options.precision if options.precision.dps is not None else None

    # -- one corrector ------------------------------------------------------------------
    def _correct(self, fn, z):
        o = self.options
        result = newton(fn.f, fn.df, z, tol=o.newton_tol, max_iter=o.max_newton)
        if result.status == "stalled" or (result.status == "max_iter" and result.step < 1e-6 * max(1, abs(z))):
            if self._precision is not None and fn.has_mp:
                mp = newton_mp(fn, result.omega, self._precision, max_iter=o.max_newton)
                if mp.status in ("converged", "stalled"):
                    self.mp_steps += 1
                    return mp, mp.iterations
            if result.status == "stalled":
                return result, result.iterations
            return None, o.max_newton
        if not result.converged:
            return None, result.iterations
        return result, result.iterations

    def _root(self, result) -> Root:
        d = result.derivative
        return Root(omega=result.omega, residual=result.residual,
                    condition=1.0 / abs(d) if d != 0 else math.inf, precision=result.precision)

    def _fail(self, message):
        self.status = "failed"
        self.message = message
        if self.options.on_failure == "raise":
            raise NumericalFailure(message)

    def __iter__(self) -> Iterator[TrackPoint]:
        problem, o = self.problem, self.options
        name = problem.parameter
        p = problem.start
        direction = 1.0 if problem.stop > problem.start else -1.0
        fn = problem.at(p)
        self.status = "running"
        roots = []
        for k, z in enumerate(problem.roots):
            result, _ = self._correct(fn, z)
            if result is None or abs(result.omega - z) > 1e-4 * max(1.0, abs(z)):
                self._fail(f"tracker: starting root #{k} ω={z} is not a root at {name}={p} "
                           "(Newton moved it or did not converge)")
                return
            roots.append(result)
        omegas = [r.omega for r in roots]
        yield TrackPoint(p, tuple(self._root(r) for r in roots), 0.0)
        h = self.step
        while direction * (problem.stop - p) > 0:
            h = min(h, abs(problem.stop - p))
            last = abs(problem.stop - p) <= h * (1 + 1e-12)
            p_new = problem.stop if last else p + direction * h
            ok, reason, new, iterations = self._attempt(fn, p, p_new, omegas)
            if not ok:
                self.rejections += 1
                if h <= self.min_step * (1 + 1e-12):
                    self._fail(f"tracker: {reason} at {name}={p_new} with the smallest step "
                               f"min_step={self.min_step}; last good point {name}={p}")
                    return
                h = max(h * o.shrink, self.min_step)
                continue
            p = p_new
            fn = problem.at(p)
            omegas = [r.omega for r in new]
            self.steps += 1
            yield TrackPoint(p, tuple(self._root(r) for r in new), h)
            if iterations <= o.easy_iterations:
                h = min(h * o.grow, self.max_step)
        self.status = "completed"

    def _attempt(self, fn, p, p_new, omegas):
        o = self.options
        name = self.problem.parameter
        dp = p_new - p
        fn_new = self.problem.at(p_new)
        results = []
        worst = 0
        for k, z in enumerate(omegas):
            dw = fn.df(z)
            if dw == 0:
                return False, f"Δ_ω = 0 at root #{k} ω={z}", None, 0
            slope = -fn.dp(name, z) / dw
            predicted = z + slope * dp
            limit = o.max_move * max(1.0, abs(z))
            if not abs(predicted - z) <= limit:
                return False, (f"root #{k} would move by {abs(predicted - z):.3g} > max_move "
                               f"(predicted ω={predicted})"), None, 0
            result, iterations = self._correct(fn_new, predicted)
            if result is None:
                return False, f"Newton did not converge for root #{k} (predicted ω={predicted})", None, 0
            worst = max(worst, iterations)
            jump = abs(result.omega - predicted)
            if jump > o.jump_tol * abs(predicted - z) + o.jump_abs * max(1.0, abs(z)):
                return False, (f"root #{k} jumped: corrected ω={result.omega} is {jump:.3g} from the "
                               f"predicted {predicted}"), None, 0
            if not abs(result.omega - z) <= limit:
                return False, f"root #{k} moved by {abs(result.omega - z):.3g} > max_move", None, 0
            results.append(result)
        for i in range(len(results)):
            for j in range(i):
                if abs(results[i].omega - results[j].omega) <= o.collapse_tol * max(1.0, abs(results[i].omega)):
                    return False, f"roots #{j} and #{i} collapsed onto ω={results[i].omega}", None, 0
        return True, "", results, worst


def track(problem: TrackingProblem, options: TrackerOptions = TrackerOptions()) -> Branch:
    """Run a :class:`Tracker` to the end and collect its points into a :class:`Branch`."""
    tracker = Tracker(problem, options)
    points = list(tracker)
    return Branch.from_points(points, problem.parameter, tracker.status, tracker.message)
