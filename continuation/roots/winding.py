"""The one argument-principle core: the change of arg Δ along a polygon.

The number of zeros of an analytic Δ inside a closed contour is its winding number around 0
(argument principle, thesis Theorem B.2.11).  Every client follows the argument the same way:
the contour is cut into segments, each segment is *accepted* when a segment test says the
change of arg Δ along it is known (and gives that change), and rejected segments are bisected.
Only the test differs:

- :class:`LogLinearTest` (double precision, the default of :func:`continuation.roots.box.roots_in_box`):
  Δ is compared with its log-linear model e^{c(z − z1)} on the segment; accepted when the
  relative derivative bound of Δ·e^{−cz} keeps Δ inside a disc not containing 0.
- :class:`PhaseTest` (double precision): the phase step and its prediction from Δ'/Δ agree.
- :class:`LipschitzTest` (double precision) and :class:`LogLipschitzTest` (log Δ, for Δ beyond
  double range): L·|z2 − z1| < |Δ(z1)| with L ≥ |Δ'| on the segment, proven
  (quasi-polynomials) or sampled; used by the certificates.
- ball arithmetic (:mod:`continuation.certificates.ball`): the enclosure of Δ over the
  segment excludes 0.

All tests share one fact: if every value of Δ on a segment lies in a disc of centre Δ(z1) and
radius < |Δ(z1)| (or in any convex set avoiding 0), the change of arg Δ along it is the
principal Arg(Δ(z2)/Δ(z1)).  The tests differ in how much of that they prove.

A test judges a batch of segments at a time (``judge``; the numpy and ball tests, whose
evaluations are cheaper in bulk) or one at a time (``accept``; the box counter's tests, where
Δ is a Python callable and batching would cost as much as the evaluations): :func:`refine`
drives either, and each segment is judged once.
"""
from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from continuation.errors import NumericalFailure

#: multiplies a sampled derivative size when no proven bound exists
SAFETY = 4.0
#: the same for :class:`LogLinearTest`, whose derivative g' = (Δ'/Δ − c)·g vanishes for a pure
#: exponential and is linear in z for a quadratic g, where the end values bound it exactly;
#: 2 leaves a margin for the middle of the segment, at 0-4 % more samples than the phase test
#: on the thesis' models
LOG_LINEAR_SAFETY = 2.0


class Unresolved(Exception):
    """A segment that its test never accepted: a zero of Δ on or next to the contour.

    Attributes
    ----------
    z : complex
        Start of the offending segment.
    size : float
        The test's measure of Δ there (|Δ| or log|Δ|).
    reason : str
        ``"min_step"`` (the segment reached the smallest length allowed), ``"max_points"``
        (the partition reached its budget) or ``"rounds"`` (no convergence).
    """

    def __init__(self, z: complex, size: float, reason: str):
        super().__init__(f"segment at {z} unresolved ({reason})")
        self.z = complex(z)
        self.size = float(size)
        self.reason = reason


class SegmentTest(Protocol):
    """What a client supplies to :func:`refine`.

    Points, samples and segments travel as Python lists (cheap for the few segments of a box
    edge); a test that evaluates in numpy converts them itself.
    """

    def sample(self, z: list) -> list:
        """Samples at the points ``z`` (one per point, in order)."""

    def judge(self, z1: list, s1: list, z2: list, s2: list) -> tuple[list, list]:
        """``(darg, ok)`` for the segments [z1[i], z2[i]] with samples s1[i], s2[i]: the change
        of arg along each and whether it is accepted."""

    def size(self, samples: list) -> list:
        """The size of Δ at the samples, for messages (|Δ| or log|Δ|)."""

    # a test that judges one segment at a time defines instead (or as well)
    #   accept(z1, s1, z2, s2) -> change of arg, or None to split, and sample_one(z)


@dataclass(frozen=True)
class Partition:
    """An accepted partition of a polyline: points, samples and each segment's change of arg
    (lists, in the order of the polyline)."""

    points: list
    samples: list
    darg: list

    @property
    def total(self):
        """The change of arg Δ along the polyline (a float, or an enclosure for ball tests)."""
        if self.darg and not isinstance(self.darg[0], (float, int, np.floating)):
            total = self.darg[0]
            for value in self.darg[1:]:
                total += value
            return total
        return math.fsum(self.darg)


def refine(points, test: SegmentTest, *, max_points: int | None = None,
           min_step: float = 0.0, max_rounds: int = 60) -> Partition:
    """Bisect the segments of the polyline ``points`` that ``test`` rejects until all pass.

    Each round judges only the segments not yet accepted (all of them at first, then the
    halves of those rejected), so a segment is judged once; the accepted partition is
    returned in the order of the polyline.

    Parameters
    ----------
    points : sequence of complex
        The polyline (at least two points); a closed contour repeats its first point.
    test : SegmentTest
    max_points : int, optional
        Budget on the number of partition points.
    min_step : float
        A rejected segment shorter than this is a zero on or next to the contour.
    max_rounds : int
        Bisection rounds (each halves every rejected segment).

    Raises
    ------
    Unresolved
        On the first segment that cannot be accepted within the limits.
    """
    z = points if isinstance(points, list) else [complex(x) for x in points]
    samples = list(test.sample(z))
    if hasattr(test, "accept"):
        return _refine_one_by_one(z, samples, test, max_points, min_step, max_rounds)
    # (key, z1, s1, z2, s2): keys are paths of halvings, in the order of the polyline
    pending = [((i,), z[i], samples[i], z[i + 1], samples[i + 1]) for i in range(len(z) - 1)]
    accepted = []
    count = len(z)
    for _ in range(max_rounds):
        darg, ok = test.judge([p[1] for p in pending], [p[2] for p in pending],
                              [p[3] for p in pending], [p[4] for p in pending])
        rejected = []
        for segment, change, good in zip(pending, darg, ok):
            if good:
                accepted.append((segment[0], segment[1], segment[2], change))
            else:
                rejected.append(segment)
        if not rejected:
            accepted.sort(key=lambda item: item[0])
            return Partition([a[1] for a in accepted] + [z[-1]],
                             [a[2] for a in accepted] + [samples[-1]], [a[3] for a in accepted])
        if min_step > 0:
            for segment in rejected:
                if abs(segment[3] - segment[1]) < min_step:
                    raise Unresolved(segment[1], float(test.size([segment[2]])[0]), "min_step")
        if max_points is not None and count + len(rejected) > max_points:
            small = list(test.size([r[2] for r in rejected]))
            i = int(np.argmin(small))
            raise Unresolved(rejected[i][1], float(small[i]), "max_points")
        mids = [0.5 * (r[1] + r[3]) for r in rejected]
        values = list(test.sample(mids))
        count += len(mids)
        pending = []
        for (key, z1, s1, z2, s2), zm, sm in zip(rejected, mids, values):
            pending.append((key + (0,), z1, s1, zm, sm))
            pending.append((key + (1,), zm, sm, z2, s2))
    small = list(test.size([p[2] for p in pending]))
    i = int(np.argmin(small))
    raise Unresolved(pending[i][1], float(small[i]), "rounds")


def _refine_one_by_one(z, samples, test, max_points, min_step, max_rounds) -> Partition:
    """:func:`refine` for a test that judges one segment at a time (``test.accept``):
    depth first, left half first, so the accepted segments come out in order.  Same
    partition as the rounds of :func:`refine`, without building batches — for cheap Δ the
    bookkeeping would cost as much as the evaluations."""
    accept, sample = test.accept, test.sample_one
    stack = [(z[i], samples[i], z[i + 1], samples[i + 1], 0) for i in range(len(z) - 2, -1, -1)]
    points, values, darg = [], [], []
    count = len(z)
    while stack:
        z1, s1, z2, s2, depth = stack.pop()
        change = accept(z1, s1, z2, s2)
        if change is not None:
            points.append(z1)
            values.append(s1)
            darg.append(change)
            continue
        if min_step > 0 and abs(z2 - z1) < min_step:
            raise Unresolved(z1, float(test.size([s1])[0]), "min_step")
        if depth >= max_rounds:
            raise Unresolved(z1, float(test.size([s1])[0]), "rounds")
        count += 1
        if max_points is not None and count > max_points:
            raise Unresolved(z1, float(test.size([s1])[0]), "max_points")
        zm = 0.5 * (z1 + z2)
        sm = sample(zm)
        stack.append((zm, sm, z2, s2, depth + 1))
        stack.append((z1, s1, zm, sm, depth + 1))
    return Partition(points + [z[-1]], values + [samples[-1]], darg)


def partition(vertices, per_edge: int) -> np.ndarray:
    """``per_edge`` equally spaced points on each edge of the polygon ``vertices`` (closed:
    the last vertex is appended once)."""
    vertices = np.asarray(vertices, dtype=complex)
    if per_edge < 1:
        raise ValueError(f"per_edge must be >= 1; got {per_edge}")
    # a (1 − t) + b t: an edge and its mirror image in the real axis, traversed the other way,
    # get exactly conjugate points when t and 1 − t are exact (per_edge a power of two), so
    # that a winding of a function with Δ(ω̄) = conj Δ(ω) evaluates one half of a
    # symmetric contour only (:class:`LogLipschitzTest`)
    t = np.arange(per_edge) / per_edge
    pieces = [a * (1.0 - t) + b * t for a, b in zip(vertices[:-1], vertices[1:])]
    return np.concatenate(pieces + [vertices[-1:]])


def winding_turns(total_arg: float, tolerance: float) -> tuple[int, float]:
    """(n, raw) with raw = total_arg / 2π; raises ValueError when |raw − n| > tolerance."""
    raw = float(total_arg) / (2 * math.pi)
    n = int(round(raw))
    if abs(raw - n) > tolerance:
        raise ValueError(f"winding number {raw:.9f} is not an integer")
    return n, raw


# ---- double-precision tests on (Δ, Δ'/Δ) samples ---------------------------------------------

class _PointSamples:
    """Samples (Δ, Δ'/Δ) from a scalar ``evaluate(z)``, which may raise to flag a point on a
    zero (the box counter's edge clearance and evaluation budget).  Judges one segment at a
    time (``accept``)."""

    def __init__(self, evaluate: Callable[[complex], tuple[complex, complex]]):
        self.evaluate = evaluate
        self.sample_one = evaluate

    def sample(self, z: list) -> list:
        return [self.evaluate(x) for x in z]

    def size(self, samples: list) -> list:
        return [abs(f) for f, _ in samples]

    def judge(self, z1, s1, z2, s2):
        darg = [self.accept(*segment) for segment in zip(z1, s1, z2, s2)]
        return darg, [d is not None for d in darg]


class PhaseTest(_PointSamples):
    """Accept when the phase step is at most ``max_phase_step`` and agrees (to half of it) with
    the step predicted by the trapezoid rule on Δ'/Δ.

    Cheap, but blind to a pair of zeros next to a long segment (their phase changes cancel
    modulo 2π and Δ'/Δ at the ends does not see them): kept as an option for comparison.
    """

    def __init__(self, evaluate, max_phase_step: float):
        super().__init__(evaluate)
        self.max_phase_step = float(max_phase_step)

    def accept(self, z1, s1, z2, s2):
        """The change of arg along [z1, z2], or None when the segment must be split."""
        (f1, d1), (f2, d2) = s1, s2
        actual = _phase(f2 / f1)
        predicted = (0.5 * (d1 + d2) * (z2 - z1)).imag
        mps = self.max_phase_step
        if abs(actual) <= mps and abs(predicted) <= mps and abs(actual - predicted) <= 0.5 * mps:
            return actual
        return None


class LogLinearTest(PhaseTest):
    """:class:`PhaseTest` and a derivative test relative to the log-linear model of Δ.

    On a segment [z1, z2] write Δ(z) = e^{c(z − z1)} g(z), c = (d1 + d2)/2 the mean of
    d = Δ'/Δ at the ends.  g has the zeros of Δ, and the change of arg Δ is that of g plus
    Im c(z2 − z1).  g' = (d − c) g, so a sampled bound of |g'| on the segment is
    L = LOG_LINEAR_SAFETY·|d2 − d1|/2·max(|g(z1)|, |g(z2)|), and L·h < |g(z1)| (h = |z2 − z1|)
    keeps g inside a disc around g(z1) not containing 0: no winding is missed.  Dividing out
    the exponential makes the test blind to the size of Δ — an e^{6ω} factor costs nothing —
    but a zero at distance δ from the segment is seen as soon as h ≳ δ, whatever the phase
    does.  The bound is sampled, not proven (proofs: :class:`LipschitzTest` with a proven L,
    or ball arithmetic).
    """

    def accept(self, z1, s1, z2, s2):
        (f1, d1), (f2, d2) = s1, s2
        actual = _phase(f2 / f1)
        dz = z2 - z1
        c = 0.5 * (d1 + d2)
        mps = self.max_phase_step
        predicted = (c * dz).imag
        if not (abs(actual) <= mps and abs(predicted) <= mps and abs(actual - predicted) <= 0.5 * mps):
            return None
        spread = LOG_LINEAR_SAFETY * 0.5 * abs(d2 - d1) * abs(dz)
        if spread >= 1.0:
            return None
        # |g(z2)/g(z1)| = |Δ(z2)/Δ(z1)| e^{−Re c(z2 − z1)}
        exponent = -(c * dz).real
        growth = abs(f2 / f1) * math.exp(exponent) if exponent < 700 else math.inf
        return actual if spread * max(1.0, growth) < 1.0 else None


_phase = cmath.phase


# ---- vectorised tests on Δ (or log Δ) with a Lipschitz bound ----------------------------------

def vectorised(func: Callable, *, on_failure: Callable[[complex, ArithmeticError], Exception]):
    """``func`` applied to an array: one vectorised call when it accepts arrays, else a loop
    (an ArithmeticError at a point becomes ``on_failure(z, exc)``)."""
    def call(z: np.ndarray) -> np.ndarray:
        try:
            out = np.asarray(func(z), dtype=complex)
            if out.shape == z.shape:
                return out
        except Exception:  # scalar-only callables
            pass
        out = np.empty(len(z), dtype=complex)
        for i, x in enumerate(z.tolist()):
            try:
                out[i] = complex(func(x))
            except ArithmeticError as exc:   # e.g. OverflowError of exp beyond double range
                raise on_failure(x, exc) from exc
        return out
    return call


def _finite(values: np.ndarray, z: np.ndarray, what: str) -> list:
    if not np.all(np.isfinite(values)):
        bad = z[~np.isfinite(values)][0]
        raise NumericalFailure(f"{what} is not finite at ω = {bad:.6g} on the contour; "
                               "reduce the radius or use higher precision")
    return values.tolist()


def _arrays(*lists):
    return tuple(np.array(x, dtype=complex) for x in lists)


class LipschitzTest:
    """Accept [z1, z2] when L·|z2 − z1| < |Δ(z1)| (then |Arg(Δ(z2)/Δ(z1))| < π/2 is the
    change of arg along the segment).

    L bounds |Δ'| on the segment: ``lipschitz(z1, z2)`` (proven, e.g. from the coefficients of
    a quasi-polynomial), else SAFETY × the largest sampled |Δ'| (ends and middle), else
    SAFETY × the secant slopes of the two halves of the segment.
    """

    def __init__(self, f: Callable, *, df: Callable | None = None,
                 lipschitz: Callable | None = None, what: str = "|Δ|"):
        self.f, self.df, self.lipschitz, self.what = f, df, lipschitz, what

    def sample(self, z):
        z = np.array(z, dtype=complex)
        return _finite(self.f(z), z, self.what)

    def size(self, samples):
        return np.abs(np.array(samples, dtype=complex))

    def judge(self, z1, f1, z2, f2):
        z1, f1, z2, f2 = _arrays(z1, f1, z2, f2)
        with np.errstate(divide="ignore", invalid="ignore"):
            darg = np.angle(f2 / f1)
        h = np.abs(z2 - z1)
        mid = 0.5 * (z1 + z2)
        if self.lipschitz is not None:
            bound = self.lipschitz(z1, z2)
        elif self.df is not None:
            bound = SAFETY * np.maximum(np.abs(self.df(mid)),
                                        np.maximum(np.abs(self.df(z1)), np.abs(self.df(z2))))
        else:
            fm = np.array(self.sample(mid), dtype=complex)
            step = np.where(h > 0, 0.5 * h, 1.0)
            bound = SAFETY * np.maximum(np.abs(fm - f1), np.abs(f2 - fm)) / step
        return darg.tolist(), ((bound * h < np.abs(f1)) & (np.abs(f1) > 0)).tolist()


class LogLipschitzTest:
    """:class:`LipschitzTest` on log Δ, for Δ beyond double range: the change of argument is
    Im(log Δ(z2) − log Δ(z1)) reduced to (−π, π], and L·h < |Δ(z1)| is tested as a ratio,
    |Δ'(z)|/|Δ(z1)| = |Δ'/Δ|(z)·exp(Re log Δ(z) − Re log Δ(z1)).  Neither needs Δ itself.

    ``log_f_and_dlog`` (optional) gives both on an array in one call (the rods' vectorised
    Airy determinants): then every point is evaluated once, its Δ'/Δ kept with its log Δ;
    ``log_f`` and ``dlog_f`` stay its scalar forms, taken for a batch the array form raises
    an ArithmeticError on.
    Either way the middle of a judged segment is remembered, so bisecting the segment there
    does not evaluate it again.

    ``mirror``: Δ(ω̄) = conj Δ(ω) (real coefficients).  A point below the real axis is then
    not evaluated: its values are the conjugates of those at its mirror image, evaluated
    instead (once, for both), which halves the work on a contour symmetric about the real
    axis (log Δ's imaginary part is then another branch there, which the changes of argument,
    taken mod 2π, do not see)."""

    def __init__(self, log_f: Callable, *, dlog_f: Callable | None = None,
                 lipschitz: Callable | None = None, what: str = "log|Δ|",
                 log_f_and_dlog: Callable | None = None, mirror: bool = False):
        if log_f_and_dlog is not None and dlog_f is None:
            raise ValueError("dlog_f: give the scalar form of Δ'/Δ with log_f_and_dlog")
        self.log_f, self.dlog_f, self.lipschitz, self.what = log_f, dlog_f, lipschitz, what
        self.pair = log_f_and_dlog
        self.mirror = bool(mirror)
        #: ω -> log Δ(ω) of the points sampled so far, and ω -> Δ'/Δ where known
        self._logs: dict = {}
        self._dlogs: dict = {}

    def sample(self, z):
        logs = self._logs
        asked = z if isinstance(z, list) else z.tolist()
        if self.mirror:
            self._evaluate([w if w.imag >= 0 else w.conjugate() for w in asked])
            self._conjugates(asked)
        else:
            self._evaluate(asked)
        return [logs[w] for w in asked]

    def _conjugates(self, points: list) -> None:
        """Values below the real axis from those at the mirror images (``mirror``)."""
        logs, dlogs = self._logs, self._dlogs
        for w in points:
            if w.imag < 0 and w not in logs:
                up = w.conjugate()
                logs[w] = logs[up].conjugate()
                if up in dlogs:
                    dlogs[w] = dlogs[up].conjugate()

    def _evaluate(self, wanted: list) -> None:
        logs = self._logs
        fresh = [w for w in dict.fromkeys(wanted) if w not in logs]
        if fresh:
            points = np.array(fresh, dtype=complex)
            try:
                values, slopes = self.pair(points) if self.pair is not None else (None, None)
            except ArithmeticError:
                # a point the array form cannot take: the scalar forms say which, and why
                values = slopes = None
            if slopes is not None:
                values = np.asarray(values, dtype=complex)
                self._dlogs.update(zip(fresh, np.asarray(slopes, dtype=complex).tolist()))
            else:
                values = self.log_f(points)
                if self.pair is not None:
                    self._dlogs.update(zip(fresh, self.dlog_f(points).tolist()))
            logs.update(zip(fresh, _finite(values, points, self.what)))

    def _dlog(self, z: np.ndarray) -> np.ndarray:
        """Δ'/Δ at the points ``z`` (kept from the samples with ``log_f_and_dlog``)."""
        if self.pair is not None:
            dlogs = self._dlogs
            return np.array([dlogs[w] for w in z.tolist()], dtype=complex)
        if self.mirror:
            up = np.where(z.imag < 0, z.conj(), z)
            values = self.dlog_f(up)
            return np.where(z.imag < 0, values.conj(), values)
        return self.dlog_f(z)

    def size(self, samples):
        return np.array(samples, dtype=complex).real

    def judge(self, z1, l1, z2, l2):
        z1, l1, z2, l2 = _arrays(z1, l1, z2, l2)
        darg = np.remainder(l2.imag - l1.imag + math.pi, 2 * math.pi) - math.pi
        h = np.abs(z2 - z1)
        mid = 0.5 * (z1 + z2)
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            if self.lipschitz is not None:
                # L h < |Δ(z1)|  ⇔  log(L h) < log|Δ(z1)|
                return darg.tolist(), (np.log(self.lipschitz(z1, z2) * h) < l1.real).tolist()
            lm = np.array(self.sample(mid), dtype=complex)
            if self.dlog_f is not None or self.pair is not None:
                d_mid = np.abs(self._dlog(mid)) * np.exp(lm.real - l1.real)
                ratio = SAFETY * np.maximum(d_mid, np.maximum(
                    np.abs(self._dlog(z1)), np.abs(self._dlog(z2)) * np.exp(l2.real - l1.real)))
            else:
                # secant estimate on the two halves, relative to |Δ(z1)|
                step = np.where(h > 0, 0.5 * h, 1.0)
                ratio = SAFETY * np.maximum(np.abs(np.exp(lm - l1) - 1.0),
                                            np.abs(np.exp(l2 - l1) - np.exp(lm - l1))) / step
        return darg.tolist(), (ratio * h < 1.0).tolist()
