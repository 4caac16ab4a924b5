"""Argument principle in ball arithmetic (python-flint ``acb``): a proof of the root count.

Each contour segment S = [z1, z2] is enclosed in a complex box (an ``acb`` ball with the
segment's midpoint and half-length radii) and Δ is evaluated on that box.  When the
resulting enclosure of Δ(S) excludes 0 it is a convex set not containing 0, so it lies in an
open half-plane through 0 and the change of arg Δ along S is exactly the principal
Arg(Δ(z2)/Δ(z1)), which is computed as an ``arb`` enclosure.  Segments whose enclosure
contains 0 are bisected (the one winding core, :func:`continuation.roots.winding.refine`, with
:class:`BallTest` as its segment test).  The sum of the enclosures divided by 2π must contain exactly one
integer: that integer is the winding number, rigorously.

python-flint is imported lazily; without it :func:`ball_winding` raises ImportError.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from continuation.errors import NumericalFailure
from continuation.equation.quasipolynomial import QuasiPolynomial
from continuation.roots.winding import refine


def _flint():
    try:
        import flint  # noqa: F401
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("ball-arithmetic certificates need python-flint "
                          "(`pip install python-flint`); use exact=False otherwise") from error
    return flint


def quasi_acb_evaluator(quasi: QuasiPolynomial) -> Callable:
    """acb evaluator of the delay form D(ω) = Σ p ω^m e^{−kω} from the coefficients."""
    flint = _flint()
    acb, arb = flint.acb, flint.arb
    terms = [(m, k, arb(p)) for m, k, p in quasi.delay_terms()]

    def evaluate(z):
        total = acb(0)
        for m, k, p in terms:
            term = acb(p) * (z ** m if m else acb(1))
            if k:
                term = term * (-k * z).exp()
            total += term
        return total
    return evaluate


def _segment_box(acb, arb, z1: complex, z2: complex):
    mid = 0.5 * (z1 + z2)
    rx = 0.5 * abs(z2.real - z1.real) * (1 + 1e-15) + 1e-300
    ry = 0.5 * abs(z2.imag - z1.imag) * (1 + 1e-15) + 1e-300
    return acb(arb(mid.real, rx), arb(mid.imag, ry))


def _point(acb, z: complex):
    return acb(z.real, z.imag)


def ball_winding(vertices, *, quasi: QuasiPolynomial | None = None, f_acb: Callable | None = None,
                 start: np.ndarray | None = None, prec: int = 53, max_segments: int = 200_000):
    """Rigorous winding number of Δ around 0 along the closed polygon ``vertices``.

    Parameters
    ----------
    vertices : ndarray of complex
        Closed polygon (last = first).
    quasi, f_acb :
        The function: a quasi-polynomial (its delay form is evaluated) or an acb callable.
    start : ndarray of complex, optional
        An initial partition (e.g. the double-precision one); must begin and end at the first
        vertex and contain all vertices.
    prec : int
        Working precision in bits (raised automatically on failure up to 4×).

    Returns
    -------
    (int, dict)
        The winding number and evidence (segments, bisections, enclosure of the sum).
    """
    flint = _flint()
    acb, arb, ctx = flint.acb, flint.arb, flint.ctx
    if f_acb is None:
        if quasi is None:
            raise ValueError("ball_winding needs quasi=QuasiPolynomial or f_acb=callable")
        f_acb = quasi_acb_evaluator(quasi)
    if start is None:
        vertices = np.asarray(vertices, dtype=complex)
        start = np.concatenate([a + (b - a) * np.linspace(0, 1, 32, endpoint=False)
                                for a, b in zip(vertices[:-1], vertices[1:])] + [vertices[-1:]])
    old = ctx.prec
    try:
        precisions = (prec, 2 * prec, 4 * prec, 8 * prec)
        for attempt_prec in precisions:
            ctx.prec = attempt_prec
            try:
                result = _wind(acb, arb, f_acb, list(np.asarray(start, dtype=complex)), max_segments)
            except NumericalFailure:
                # cancellation (e.g. Airy products near an essential singularity) can make the
                # enclosures too wide to exclude 0: more bits, unless this was the last try
                if attempt_prec == precisions[-1]:
                    raise
                continue
            if result is not None:
                count, detail = result
                detail["prec_bits"] = attempt_prec
                return count, detail
    finally:
        ctx.prec = old
    raise NumericalFailure("ball-arithmetic winding: the enclosure of the total argument "
                           "contains no unique integer even at 8× precision")


class BallTest:
    """Segment test of the winding core in ball arithmetic: accept [z1, z2] when the enclosure
    of Δ over the segment's box excludes 0; the change of arg is the ``arb`` enclosure of
    Arg(Δ(z2)/Δ(z1))."""

    def __init__(self, acb, arb, f_acb, max_segments: int):
        self.acb, self.arb, self.f_acb = acb, arb, f_acb
        self.max_segments = max_segments
        self.bisections = 0

    def sample(self, z):
        return [self.f_acb(_point(self.acb, x)) for x in z]

    def size(self, samples):
        return [float(abs(v).mid()) if v.is_finite() else math.inf for v in samples]

    def judge(self, z1, s1, z2, s2):
        darg, ok = [], []
        for a, fa, b, fb in zip(z1, s1, z2, s2):
            image = self.f_acb(_segment_box(self.acb, self.arb, a, b))
            if image.contains(0) or not image.is_finite():
                self.bisections += 1
                if self.bisections > self.max_segments or abs(b - a) < 1e-13 * (1 + abs(a)):
                    raise NumericalFailure(f"ball arithmetic: Δ cannot be separated from 0 near "
                                           f"ω = {a:.8g}; a root is on or next to the contour")
                darg.append(None)
                ok.append(False)
                continue
            change = (fb / fa).arg()
            if not change.rad() < 1:
                # the image excludes 0 but the ratio straddles the cut of Arg: a shorter segment
                self.bisections += 1
                darg.append(None)
                ok.append(False)
                continue
            darg.append(change)
            ok.append(True)
        return darg, ok


def _wind(acb, arb, f_acb, points, max_segments):
    total, detail = _arg_sum(acb, arb, f_acb, points, max_segments)
    turns = total / (2 * arb.pi())
    low = math.ceil(float(turns.lower()))
    high = math.floor(float(turns.upper()))
    if low != high:
        return None
    detail["turns"] = str(turns)
    return low, detail


def _arg_sum(acb, arb, f_acb, points, max_segments):
    """The enclosed change of arg along the partition ``points``, refined until every
    segment passes the ball test, and the evidence."""
    test = BallTest(acb, arb, f_acb, max_segments)
    # bisection is bounded by the test itself (segment length and max_segments)
    part = refine(points, test, max_rounds=10_000)
    total = arb(0)
    for value in part.darg:
        total += value
    return total, {"segments": len(part.points) - 1, "bisections": test.bisections}


def ball_arg_change(vertices, f_acb: Callable, *, start: np.ndarray | None = None,
                    per_edge: int = 8, prec: int = 53, max_segments: int = 200_000,
                    raise_precision: bool = True):
    """An ``arb`` enclosure of the change of arg f along the open polyline ``vertices``.

    The same segment test as :func:`ball_winding` (each segment's box enclosure excludes 0,
    the change is Arg f(z2)/f(z1)); ``start`` an initial partition (containing the
    vertices), else ``per_edge`` points an edge; the working precision is raised (up to 8×)
    where the enclosures are too wide, unless ``raise_precision`` is False (for an ``f_acb``
    that raises its own where that helps).  Returns (change, evidence)."""
    flint = _flint()
    acb, arb, ctx = flint.acb, flint.arb, flint.ctx
    vertices = np.asarray(vertices, dtype=complex)
    if start is None:
        start = np.concatenate([a + (b - a) * np.linspace(0, 1, per_edge, endpoint=False)
                                for a, b in zip(vertices[:-1], vertices[1:])] + [vertices[-1:]])
    old = ctx.prec
    attempts = (prec, 2 * prec, 4 * prec, 8 * prec) if raise_precision else (prec,)
    try:
        for attempt_prec in attempts:
            ctx.prec = attempt_prec
            try:
                total, detail = _arg_sum(acb, arb, f_acb, list(start), max_segments)
            except NumericalFailure:
                if attempt_prec == attempts[-1]:
                    raise
                continue
            detail["prec_bits"] = attempt_prec
            return total, detail
    finally:
        ctx.prec = old
