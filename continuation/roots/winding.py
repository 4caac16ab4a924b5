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
- :class:`LipschitzTest` (double precision or log Δ): L·|z2 − z1| < |Δ(z1)| with L ≥ |Δ'| on
  the segment, proven (quasi-polynomials) or sampled.
- ball arithmetic (:mod:`continuation.certificates.ball`): the enclosure of Δ over the
  segment excludes 0.

All tests share one fact: if every value of Δ on a segment lies in a disc of centre Δ(z1) and
radius < |Δ(z1)| (or in any convex set avoiding 0), the change of arg Δ along it is the
principal Arg(Δ(z2)/Δ(z1)).  The tests differ in how much of that they prove.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from continuation.errors import NumericalFailure

#: multiplies a sampled derivative size when no proven bound exists
SAFETY = 4.0
#: the same for :class:`LogLinearTest`, whose derivative g' = (Δ'/Δ − c)·g vanishes for a pure
#: exponential and is linear in z for a quadratic g, where the end values bound it exactly;
#: 2 leaves a margin for the middle of the segment at 2-5 % more samples than the phase test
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
    """What a client supplies to :func:`refine`."""

    def sample(self, z: np.ndarray) -> np.ndarray:
        """Samples at the points ``z`` (a 1-d array; rows of the result follow ``z``)."""

    def judge(self, z: np.ndarray, samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(darg, ok)`` for the ``len(z) − 1`` segments: change of arg and acceptance."""

    def size(self, samples: np.ndarray) -> np.ndarray:
        """The size of Δ at the samples, for messages (|Δ| or log|Δ|)."""


@dataclass(frozen=True)
class Partition:
    """An accepted partition of a polyline: points, samples and each segment's change of arg."""

    points: np.ndarray
    samples: np.ndarray
    darg: np.ndarray

    @property
    def total(self):
        """The change of arg Δ along the polyline (a float, or an enclosure for ball tests)."""
        return sum(self.darg.tolist()) if self.darg.dtype == object else float(np.sum(self.darg))


def refine(points: np.ndarray, test: SegmentTest, *, max_points: int | None = None,
           min_step: float = 0.0, max_rounds: int = 60) -> Partition:
    """Bisect the segments of the polyline ``points`` that ``test`` rejects until all pass.

    Parameters
    ----------
    points : ndarray of complex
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
    z = np.asarray(points, dtype=complex)
    samples = test.sample(z)
    for _ in range(max_rounds):
        darg, ok = test.judge(z, samples)
        if ok.all():
            return Partition(z, samples, darg)
        bad = np.nonzero(~ok)[0]
        if min_step > 0:
            short = np.abs(z[bad + 1] - z[bad]) < min_step
            if short.any():
                i = bad[np.argmax(short)]
                raise Unresolved(z[i], float(test.size(samples[i:i + 1])[0]), "min_step")
        if max_points is not None and len(z) + len(bad) > max_points:
            small = test.size(samples[:-1][bad])
            i = int(np.argmin(small))
            raise Unresolved(z[bad[i]], float(small[i]), "max_points")
        mids = 0.5 * (z[bad] + z[bad + 1])
        z = np.insert(z, bad + 1, mids)
        samples = np.insert(samples, bad + 1, test.sample(mids), axis=0)
    small = test.size(samples)
    i = int(np.argmin(small))
    raise Unresolved(z[i], float(small[i]), "rounds")


def partition(vertices, per_edge: int) -> np.ndarray:
    """``per_edge`` equally spaced points on each edge of the polygon ``vertices`` (closed:
    the last vertex is appended once)."""
    vertices = np.asarray(vertices, dtype=complex)
    if per_edge < 1:
        raise ValueError(f"per_edge must be >= 1; got {per_edge}")
    pieces = [a + (b - a) * np.linspace(0.0, 1.0, per_edge, endpoint=False)
              for a, b in zip(vertices[:-1], vertices[1:])]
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
    """Samples rows (Δ, Δ'/Δ) from scalar callables; ``check(z, f, d)`` may raise to flag a
    point on a zero (used by the box counter for its edge clearance and budget)."""

    def __init__(self, evaluate: Callable[[complex], tuple[complex, complex]]):
        self.evaluate = evaluate

    def sample(self, z: np.ndarray) -> np.ndarray:
        out = np.empty((len(z), 2), dtype=complex)
        for i, x in enumerate(z.tolist()):
            out[i] = self.evaluate(x)
        return out

    def size(self, samples: np.ndarray) -> np.ndarray:
        return np.abs(samples[:, 0])


class PhaseTest(_PointSamples):
    """Accept when the phase step is at most ``max_phase_step`` and agrees (to half of it) with
    the step predicted by the trapezoid rule on Δ'/Δ.

    Cheap, but blind to a pair of zeros next to a long segment (their phase changes cancel
    modulo 2π and Δ'/Δ at the ends does not see them): kept as an option for comparison.
    """

    def __init__(self, evaluate, max_phase_step: float):
        super().__init__(evaluate)
        self.max_phase_step = float(max_phase_step)

    def judge(self, z, samples):
        f, d = samples[:, 0], samples[:, 1]
        dz = z[1:] - z[:-1]
        actual = np.angle(f[1:] / f[:-1])
        predicted = (0.5 * (d[:-1] + d[1:]) * dz).imag
        mps = self.max_phase_step
        ok = (np.abs(actual) <= mps) & (np.abs(predicted) <= mps) & (np.abs(actual - predicted) <= 0.5 * mps)
        return actual, ok


class LogLinearTest(PhaseTest):
    """:class:`PhaseTest` and a derivative test relative to the log-linear model of Δ.

    On a segment [z1, z2] write Δ(z) = e^{c(z − z1)} g(z), c = (d1 + d2)/2 the mean of
    d = Δ'/Δ at the ends.  g has the zeros of Δ, and the change of arg Δ is that of g plus
    Im c(z2 − z1).  g' = (d − c) g, so a sampled bound of |g'| on the segment is
    L = LOG_LINEAR_SAFETY·|d2 − d1|/2·max(|g(z1)|, |g(z2)|), and L·h < |g(z1)| (h = |z2 − z1|) keeps g
    inside a disc around g(z1) not containing 0: no winding is missed.  Dividing out the
    exponential makes the test blind to the size of Δ — an e^{6ω} factor costs nothing — but
    a zero at distance δ from the segment is seen as soon as h ≳ δ, whatever the phase does.
    The bound is sampled, not proven (proofs: :class:`LipschitzTest` with a proven L, or ball
    arithmetic).
    """

    def judge(self, z, samples):
        actual, ok = super().judge(z, samples)
        f, d = samples[:, 0], samples[:, 1]
        dz = z[1:] - z[:-1]
        c = 0.5 * (d[:-1] + d[1:])
        with np.errstate(over="ignore", invalid="ignore"):
            # |g(z2)/g(z1)| = |Δ(z2)/Δ(z1)| e^{−Re c(z2 − z1)}
            growth = np.abs(f[1:] / f[:-1]) * np.exp(-(c * dz).real)
            spread = LOG_LINEAR_SAFETY * 0.5 * np.abs(d[1:] - d[:-1]) * np.maximum(1.0, growth) * np.abs(dz)
        return actual, ok & (spread < 1.0)


# ---- vectorised tests on Δ (or log Δ) with a Lipschitz bound ----------------------------------

def vectorised(func: Callable, *, on_error: Callable[[complex, ArithmeticError], Exception]):
    """``func`` applied to an array: one vectorised call when it accepts arrays, else a loop
    (an ArithmeticError at a point becomes ``on_error(z, exc)``)."""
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
                raise on_error(x, exc) from exc
        return out
    return call


def _finite(values: np.ndarray, z: np.ndarray, what: str) -> np.ndarray:
    if not np.all(np.isfinite(values)):
        bad = z[~np.isfinite(values)][0]
        raise NumericalFailure(f"{what} is not finite at ω = {bad:.6g} on the contour; "
                               "reduce the radius or use higher precision")
    return values


class LipschitzTest:
    """Accept [z1, z2] when L·|z2 − z1| < |Δ(z1)| (then |Arg(Δ(z2)/Δ(z1))| < π/2 is the
    change of arg along the segment).

    L bounds |Δ'| on the segment: ``lipschitz(z1, z2)`` (proven, e.g. from the coefficients of
    a quasi-polynomial), else SAFETY × the largest sampled |Δ'| (ends and middle), else
    SAFETY × the secant slopes of the samples.
    """

    def __init__(self, f: Callable, *, df: Callable | None = None,
                 lipschitz: Callable | None = None, what: str = "|Δ|"):
        self.f, self.df, self.lipschitz, self.what = f, df, lipschitz, what

    def sample(self, z):
        return _finite(self.f(z), z, self.what)

    def size(self, samples):
        return np.abs(samples)

    def judge(self, z, values):
        z1, z2, f1, f2 = z[:-1], z[1:], values[:-1], values[1:]
        with np.errstate(divide="ignore", invalid="ignore"):
            darg = np.angle(f2 / f1)
        h = np.abs(z2 - z1)
        if self.lipschitz is not None:
            bound = self.lipschitz(z1, z2)
        elif self.df is not None:
            d_mid = np.abs(self.df(0.5 * (z1 + z2)))
            d_end = np.abs(self.df(z))
            bound = SAFETY * np.maximum(d_mid, np.maximum(d_end[:-1], d_end[1:]))
        else:
            slope = np.abs(f2 - f1) / np.where(h > 0, h, 1.0)
            bound = SAFETY * np.maximum(slope, np.concatenate([slope[1:], slope[-1:]]))
        return darg, (bound * h < np.abs(f1)) & (np.abs(f1) > 0)


class LogLipschitzTest:
    """:class:`LipschitzTest` on log Δ, for Δ beyond double range: the change of argument is
    Im(log Δ(z2) − log Δ(z1)) reduced to (−π, π], and L·h < |Δ(z1)| is tested as a ratio,
    |Δ'(z)|/|Δ(z1)| = |Δ'/Δ|(z)·exp(Re log Δ(z) − Re log Δ(z1)).  Neither needs Δ itself."""

    def __init__(self, log_f: Callable, *, dlog_f: Callable | None = None,
                 lipschitz: Callable | None = None, what: str = "log|Δ|"):
        self.log_f, self.dlog_f, self.lipschitz, self.what = log_f, dlog_f, lipschitz, what

    def sample(self, z):
        return _finite(self.log_f(z), z, self.what)

    def size(self, samples):
        return samples.real

    def judge(self, z, logs):
        z1, z2, l1, l2 = z[:-1], z[1:], logs[:-1], logs[1:]
        darg = np.remainder(l2.imag - l1.imag + math.pi, 2 * math.pi) - math.pi
        h = np.abs(z2 - z1)
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            if self.lipschitz is not None:
                # L h < |Δ(z1)|  ⇔  log(L h) < log|Δ(z1)|
                return darg, np.log(self.lipschitz(z1, z2) * h) < l1.real
            if self.dlog_f is not None:
                mid = 0.5 * (z1 + z2)
                d_mid = np.abs(self.dlog_f(mid)) * np.exp(self.log_f(mid).real - l1.real)
                d_end = np.abs(self.dlog_f(z))
                ratio = SAFETY * np.maximum(d_mid, np.maximum(
                    d_end[:-1], d_end[1:] * np.exp(l2.real - l1.real)))
            else:
                # secant estimate, relative to |Δ(z1)|: |Δ(z2)/Δ(z1) − 1| / h and the next one
                step = np.where(h > 0, h, 1.0)
                slope = np.abs(np.exp(l2 - l1) - 1.0) / step
                nxt = np.abs(np.exp(logs[2:] - l1[:-1]) - np.exp(l2[:-1] - l1[:-1])) / step[1:]
                ratio = SAFETY * np.maximum(slope, np.concatenate([nxt, slope[-1:]]))
        return darg, ratio * h < 1.0
