"""All zeros of Δ(ω) in a rectangle: argument principle, subdivision, Newton, mp confirmation.

The number of zeros in a box is the winding number of Δ along its boundary (argument
principle, thesis Theorem B.2.11 / Rouché).  The phase is followed by the one winding core,
:mod:`continuation.roots.winding`: a segment is split until the phase change between
consecutive samples is small, agrees with the change predicted by Δ'/Δ at both ends, and
(default) Δ stays close to its log-linear model on the segment — a guard against zeros next to
the boundary whose phase changes cancel, which matters where |Δ| spans many orders.  A boundary
passing too close to a zero is nudged and the count redone.  Boxes are bisected until each
holds at most one zero (a split cuts the parent's edges from their accepted partitions and
refines only the new line; the lines of one level of the subdivision are refined together,
through the model's array form of Δ where it has one); each zero is polished by Newton in
double precision and, if the characteristic function has an mpmath evaluator, confirmed by
Newton at higher precision.
The count and the polished zeros must agree, or :class:`NumericalFailure` names the box.
"""
from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field, replace
from typing import Iterator

import numpy as np

from continuation.errors import NumericalFailure
from continuation.roots.newton import newton, newton_mp
from continuation.roots.precision import DOUBLE, Precision
from continuation.validation import check_choice, check_int, check_real
from continuation.records import Root
from continuation.roots.winding import LogLinearTest, Partition, PhaseTest, Unresolved, refine

Box = tuple  # (re0, re1, im0, im1)

SEGMENT_TESTS = ("log-linear", "phase")
_SPLIT_FRACTIONS = (0.5 + 0.0137, 0.5 - 0.0731, 0.5 + 0.1123, 0.5 - 0.1871, 0.5 + 0.2311)


@dataclass(frozen=True)
class RootOptions:
    """How :func:`roots_in_box` counts and polishes.

    Parameters
    ----------
    max_phase_step : float
        Largest phase change (rad) accepted between consecutive boundary samples; in (0, π/2].
    segment_test : {"log-linear", "phase"}
        When a boundary segment is accepted (:mod:`continuation.roots.winding`):
        ``"log-linear"`` (default) also bounds the derivative of Δ relative to its log-linear
        model on the segment, so that zeros next to the boundary are seen however fast |Δ|
        grows; ``"phase"`` checks only the phase step and its prediction from Δ'/Δ.
    initial_samples : int
        Samples per box edge before adaptive refinement.
    edge_clearance : float
        A boundary sample whose Newton distance |Δ/Δ'| is below ``edge_clearance`` times the
        box diameter counts as "on a zero": the edge is nudged and the count redone.
    max_depth : int
        Maximum bisection depth (the default lets ``min_box`` decide: a box shrinks by at
        least 0.73 per split).
    min_box : float
        A box smaller than ``min_box`` times the initial diameter that still holds ≥ 2 zeros
        is searched again with Δ evaluated in mpmath at twice ``precision`` digits (and so
        on, up to ``MAX_ESCALATED_DPS``): near-multiple zeros separate by themselves; what
        is still one cluster then is reported as one zero of that multiplicity.
    newton_tol, max_newton : float, int
        Double-precision Newton polishing.
    precision : Precision
        Precision of mpmath confirmation (DOUBLE: double precision only).
    imaginary_axis_tol : float
        A root is flagged ``on_imaginary_axis`` when |Re ω| ≤ tol · max(1, |ω|) after polishing.
    max_evaluations : int
        Budget of Δ evaluations (each sample evaluates Δ and Δ').
    """

    max_phase_step: float = math.pi / 4
    segment_test: str = "log-linear"
    initial_samples: int = 8
    edge_clearance: float = 1e-9
    max_depth: int = 200
    min_box: float = 1e-10
    newton_tol: float = 1e-14
    max_newton: int = 60
    precision: Precision = Precision(30)
    imaginary_axis_tol: float = 1e-12
    max_evaluations: int = 500_000

    def __post_init__(self):
        check_real("max_phase_step", self.max_phase_step, 0.0, math.pi / 2, low_open=True)
        check_choice("segment_test", self.segment_test, SEGMENT_TESTS)
        check_int("initial_samples", self.initial_samples, 1, 10_000)
        check_real("edge_clearance", self.edge_clearance, 0.0, 1e-2, low_open=True)
        check_int("max_depth", self.max_depth, 1, 200)
        check_real("min_box", self.min_box, 0.0, 1e-2, low_open=True)
        check_real("newton_tol", self.newton_tol, 0.0, 1e-4, low_open=True)
        check_int("max_newton", self.max_newton, 1, 10_000)
        if not isinstance(self.precision, Precision):
            raise ValueError(f"precision must be a Precision (DOUBLE for double only); got {self.precision!r}")
        if self.precision.dps is not None:   # a confirmation below double precision confirms nothing
            check_int("precision.dps", self.precision.dps, 17, 10_000)
        check_real("imaginary_axis_tol", self.imaginary_axis_tol, 0.0, 1e-2, low_open=True)
        check_int("max_evaluations", self.max_evaluations, 100, 10**9)



@dataclass(frozen=True)
class RootSet:
    """The zeros of Δ in a box, with the evidence for the count.

    Attributes
    ----------
    box : tuple
        ``(re0, re1, im0, im1)`` actually used (after any nudge of the boundary).
    roots : tuple of Root
        Sorted by decreasing real part.
    count : int
        Winding number of Δ on the boundary of ``box`` (zeros counted with multiplicity).
    evaluations : int
        Number of (Δ, Δ') evaluations in double precision.
    boxes : tuple
        ``(sub_box, count)`` for each leaf box that held a root.
    """

    box: tuple
    roots: tuple
    count: int
    evaluations: int = 0
    boxes: tuple = field(default=(), repr=False)

    def __len__(self) -> int:
        return len(self.roots)

    def __iter__(self) -> Iterator[Root]:
        return iter(self.roots)

    def __getitem__(self, index) -> Root:
        return self.roots[index]

    @property
    def omegas(self) -> list[complex]:
        return [r.omega for r in self.roots]

    def rightmost(self, n: int = 1, *, upper_half: bool = True) -> list[Root]:
        """The ``n`` zeros with largest real part; with ``upper_half``, only Im ω ≥ 0 (for
        real equations, whose zeros come in conjugate pairs)."""
        check_int("n", n, 1, 10**6)
        return [r for r in self.roots
                if not upper_half or r.omega.imag >= -1e-12 * max(1.0, abs(r.omega))][:n]

    @property
    def spectral_abscissa(self) -> float:
        """max Re ω over the roots in the box (−inf if there are none)."""
        return max((r.omega.real for r in self.roots), default=-math.inf)

    def _repr_html_(self) -> str:
        from continuation.records import format_complex, html_table
        rows = [("box (Re0, Re1, Im0, Im1)", self.box), ("winding count", self.count),
                ("evaluations", self.evaluations)]
        rows += [(f"root {k + 1}", f"{format_complex(r.omega)}  (multiplicity {r.multiplicity}, "
                                   f"|Δ| = {r.residual:.1e})") for k, r in enumerate(self.roots)]
        return html_table(f"{len(self.roots)} root(s) in the box", rows)

    def _repr_png_(self) -> bytes:
        from continuation.plotting import png_bytes, roots_figure
        return png_bytes(roots_figure(self))


class _EdgeHit(Exception):
    def __init__(self, z):
        super().__init__(z)
        self.z = z


#: the fewest points :meth:`_Counter.sample_many` evaluates by the array form
ARRAY_FROM = 16


class _Counter:
    """Phase of Δ along segments by the winding core (:func:`continuation.roots.winding.refine`)
    with the segment test of the options; counts evaluations."""

    def __init__(self, f, df, options: RootOptions, diameter: float, many=None):
        self.f = f
        self.df = df
        #: ``many(z) -> (Δ, Δ')`` on an array, or None (then every sample is a call of f, df)
        self.many = many
        test = {"log-linear": LogLinearTest, "phase": PhaseTest}[options.segment_test]
        self.test = test(self.evaluate, options.max_phase_step)
        self.clearance = options.edge_clearance * diameter
        self.min_segment = 1e-3 * self.clearance
        self.samples = options.initial_samples
        self.budget = options.max_evaluations
        self.evaluations = 0

    def evaluate(self, z):
        self.evaluations += 1
        if self.evaluations > self.budget:
            raise NumericalFailure(
                f"argument principle: more than max_evaluations={self.budget} evaluations of Δ; "
                "use a smaller box")
        try:
            fz = self.f(z)
            dfz = self.df(z)
        except (OverflowError, ZeroDivisionError) as exc:
            raise NumericalFailure(f"argument principle: Δ cannot be evaluated at ω={z} ({exc}); "
                                   "use a smaller box or an mpmath-safe formulation") from None
        if fz == 0 or not (cmath.isfinite(fz) and cmath.isfinite(dfz)):
            raise _EdgeHit(z)
        if dfz != 0 and abs(fz) < self.clearance * abs(dfz):
            raise _EdgeHit(z)
        return fz, dfz / fz

    def phase(self, a: complex, b: complex) -> float:
        """Continuous change of arg Δ from a to b along the straight segment."""
        return self.path(a, b).total

    def path(self, a: complex, b: complex) -> "_Edge":
        """The accepted partition of the segment from a to b, as an :class:`_Edge`."""
        n = self.samples
        points = [a + (b - a) * (k / n) for k in range(n + 1)]
        try:
            part = refine(points, self.test, min_step=self.min_segment, max_rounds=200)
        except Unresolved as why:
            raise _EdgeHit(why.z) from None
        return _Edge.from_partition(a, b, part, self.reusable)

    def _one_by_one(self, z: list) -> list:
        out = []
        for w in z:
            try:
                out.append(self.evaluate(w))
            except _EdgeHit:
                out.append(None)
        return out

    def sample_many(self, z: list) -> list:
        """:meth:`evaluate` at the points ``z`` in one call of the array form; None in place
        of a sample where :meth:`evaluate` would raise _EdgeHit (a zero on the point).
        Fewer than ARRAY_FROM points are evaluated one by one (an array call costs a few
        hundred µs whatever its size: the rods' scalar route is cheaper below ~16 points)."""
        if len(z) < ARRAY_FROM:
            return self._one_by_one(z)
        self.evaluations += len(z)
        if self.evaluations > self.budget:
            raise NumericalFailure(
                f"argument principle: more than max_evaluations={self.budget} evaluations of Δ; "
                "use a smaller box")
        try:
            values, slopes = self.many(np.array(z, dtype=complex))
        except (OverflowError, ZeroDivisionError, NumericalFailure):
            # a point the array form cannot take: the points one by one, as without it
            self.evaluations -= len(z)
            return self._one_by_one(z)
        out = []
        clearance = self.clearance
        for fz, dfz in zip(values.tolist(), slopes.tolist()):
            if fz == 0 or not (cmath.isfinite(fz) and cmath.isfinite(dfz)) or \
                    (dfz != 0 and abs(fz) < clearance * abs(dfz)):
                out.append(None)
            else:
                out.append((fz, dfz / fz))
        return out

    def paths(self, pairs: list) -> list:
        """:meth:`path` for each segment (a, b) of ``pairs``, None where it hits a zero.

        With an array form the segments are refined together, round by round (the rounds
        of :func:`continuation.roots.winding.refine`, with this counter's segment test,
        shortest segment and depth): one call of the array form per round for all of them,
        where one at a time each sample would be a Python call."""
        if self.many is None:
            out = []
            for a, b in pairs:
                try:
                    out.append(self.path(a, b))
                except _EdgeHit:
                    out.append(None)
            return out
        n = self.samples
        starts = [[a + (b - a) * (k / n) for k in range(n + 1)] for a, b in pairs]
        values = self.sample_many([z for points in starts for z in points])
        lines, at = [], 0
        for points in starts:
            samples, at = values[at:at + len(points)], at + len(points)
            if any(v is None for v in samples):
                lines.append(None)
                continue
            lines.append({"pending": [((k,), points[k], samples[k], points[k + 1], samples[k + 1])
                                      for k in range(n)],
                          "accepted": [], "end": (points[-1], samples[-1])})
        accept = self.test.accept
        while True:
            halves = []          # (line index, rejected segment)
            for i, line in enumerate(lines):
                if line is None:
                    continue
                for segment in line["pending"]:
                    key, z1, s1, z2, s2 = segment
                    change = accept(z1, s1, z2, s2)
                    if change is not None:
                        line["accepted"].append((key, z1, s1, change))
                    elif abs(z2 - z1) < self.min_segment or len(key) > 200:
                        lines[i] = None          # a zero next to the segment: as _EdgeHit
                        break
                    else:
                        halves.append((i, segment))
                if lines[i] is not None:
                    line["pending"] = []
            halves = [(i, segment) for i, segment in halves if lines[i] is not None]
            if not halves:
                break
            mids = [0.5 * (segment[1] + segment[3]) for _, segment in halves]
            for (i, (key, z1, s1, z2, s2)), zm, sm in zip(halves, mids, self.sample_many(mids)):
                if lines[i] is None:
                    continue
                if sm is None:
                    lines[i] = None
                    continue
                lines[i]["pending"] += [(key + (0,), z1, s1, zm, sm), (key + (1,), zm, sm, z2, s2)]
        out = []
        for (a, b), line in zip(pairs, lines):
            if line is None:
                out.append(None)
                continue
            accepted = sorted(line["accepted"], key=lambda item: item[0])
            end, last = line["end"]
            part = Partition([x[1] for x in accepted] + [end], [x[2] for x in accepted] + [last],
                             [x[3] for x in accepted])
            out.append(_Edge.from_partition(a, b, part, self.reusable))
        return out

    @property
    def reusable(self) -> bool:
        """Can the part of an accepted segment be followed without refining it again?  Yes
        for the log-linear test (see :class:`_Edge`), not for the phase test alone."""
        return isinstance(self.test, LogLinearTest)


class _Edge:
    """A box edge from ``start`` to ``end`` with its accepted partition: the pieces
    ``(u, sample at u, v, sample at v, change of arg, c)`` in order, c the log-linear
    parameter that accepted the segment the piece belongs to.

    A segment [z1, z2] accepted by :class:`~continuation.roots.winding.LogLinearTest` has
    g(z) = Δ(z) e^{−c(z − z1)} inside a disc about g(z1) that does not contain 0, all along
    it.  So for any u, w on it the change of arg Δ from u to w is
    Im c(w − u) + Arg(g(w)/g(u)) (principal: both values lie in that disc), known from Δ(w)
    alone: a split of the box through the segment needs one evaluation at the split point
    instead of a new refinement of both halves of the edge.  (``pieces`` is None for a test
    without that guarantee; the halves are then refined again.)
    """

    __slots__ = ("start", "end", "pieces", "total")

    def __init__(self, start: complex, end: complex, pieces, total: float):
        self.start, self.end, self.pieces, self.total = start, end, pieces, total

    @classmethod
    def from_partition(cls, start, end, part, reusable: bool) -> "_Edge":
        if not reusable:
            return cls(start, end, None, part.total)
        z, values, darg = part.points, part.samples, part.darg
        pieces = [(z[i], values[i], z[i + 1], values[i + 1], darg[i],
                   0.5 * (values[i][1] + values[i + 1][1])) for i in range(len(darg))]
        return cls(start, end, pieces, part.total)

    def __neg__(self) -> "_Edge":
        pieces = None if self.pieces is None else \
            [(v, sv, u, su, -d, c) for u, su, v, sv, d, c in reversed(self.pieces)]
        return _Edge(self.end, self.start, pieces, -self.total)

    def split(self, counter: "_Counter", w: complex) -> tuple["_Edge", "_Edge"]:
        """The edge cut at ``w`` (a point on it) into [start, w] and [w, end]."""
        if self.pieces is None:
            return counter.path(self.start, w), counter.path(w, self.end)
        direction = self.end - self.start
        position = ((w - self.start) / direction).real
        pieces = self.pieces
        i = 0
        while i < len(pieces) - 1 and ((pieces[i][2] - self.start) / direction).real <= position:
            i += 1
        u, su, v, sv, d, c = pieces[i]
        if w == u or w == v:
            cut = i if w == u else i + 1
            first, second = pieces[:cut], pieces[cut:]
        else:
            sw = counter.evaluate(w)
            predicted = (c * (w - u)).imag
            # Arg(g(w)/g(u)) with g = Δ e^{−cz}: principal (see the class docstring)
            turn = _principal(cmath.phase(sw[0] / su[0]) - predicted)
            d_uw = predicted + turn
            first = pieces[:i] + [(u, su, w, sw, d_uw, c)]
            second = [(w, sw, v, sv, d - d_uw, c)] + pieces[i + 1:]
        return (_Edge(self.start, w, first, math.fsum(p[4] for p in first)),
                _Edge(w, self.end, second, math.fsum(p[4] for p in second)))


def _principal(angle: float) -> float:
    """``angle`` reduced to (−π, π]."""
    return angle - 2 * math.pi * math.ceil((angle - math.pi) / (2 * math.pi))


def _winding(phases) -> int:
    total = sum(p.total if isinstance(p, _Edge) else p for p in phases) / (2 * math.pi)
    n = round(total)
    if abs(total - n) > 0.05:
        raise NumericalFailure(f"argument principle: winding number {total:.4f} is not an integer; "
                               "the phase of Δ varies too fast along the boundary to be followed")
    return int(n)


def _box_edges(counter: _Counter, box):
    """The four edges of ``box`` (bottom, right, top, left: counter-clockwise) as
    :class:`_Edge` objects."""
    re0, re1, im0, im1 = box
    c00, c10, c11, c01 = complex(re0, im0), complex(re1, im0), complex(re1, im1), complex(re0, im1)
    edges = counter.paths([(c00, c10), (c10, c11), (c11, c01), (c01, c00)])
    for edge, corner in zip(edges, (c00, c10, c11, c01)):
        if edge is None:
            raise _EdgeHit(corner)
    return edges


def _split(counter: _Counter, box, edges, vertical: bool, fraction: float):
    """Split ``box`` at ``fraction`` along Re (vertical line) or Im: the parent's edges are
    cut at the line (one evaluation each, :meth:`_Edge.split`), the line itself refined."""
    (a, b), assemble = _split_parts(counter, box, edges, vertical, fraction)
    return assemble(counter.path(a, b))


def _split_parts(counter: _Counter, box, edges, vertical: bool, fraction: float):
    """The first half of :func:`_split`: the parent's edges cut at the split line, and
    ``((a, b), assemble)`` with the line from a to b still to be refined and
    ``assemble(line) -> (first, second)`` the two halves ``(box, edges)``."""
    re0, re1, im0, im1 = box
    bottom, right, top, left = edges
    if vertical:
        s = re0 + fraction * (re1 - re0)
        bottom_left, bottom_right = bottom.split(counter, complex(s, im0))
        top_right, top_left = top.split(counter, complex(s, im1))

        def assemble(line):
            return (((re0, s, im0, im1), [bottom_left, line, top_left, left]),
                    ((s, re1, im0, im1), [bottom_right, right, top_right, -line]))
        return (complex(s, im0), complex(s, im1)), assemble
    s = im0 + fraction * (im1 - im0)
    right_low, right_high = right.split(counter, complex(re1, s))
    left_high, left_low = left.split(counter, complex(re0, s))

    def assemble(line):
        return (((re0, re1, im0, s), [bottom, right_low, line, left_low]),
                ((re0, re1, s, im1), [-line, right_high, top, left_high]))
    return (complex(re1, s), complex(re0, s)), assemble


def _inside(z: complex, box, slack: float) -> bool:
    re0, re1, im0, im1 = box
    return re0 - slack <= z.real <= re1 + slack and im0 - slack <= z.imag <= im1 + slack


def _validate_box(box) -> tuple:
    try:
        re0, re1, im0, im1 = (float(v) for v in box)
    except (TypeError, ValueError):
        raise ValueError(f"box must be (re0, re1, im0, im1) with re0 < re1, im0 < im1; got {box!r}") from None
    if not all(math.isfinite(v) for v in (re0, re1, im0, im1)) or not (re0 < re1 and im0 < im1):
        raise ValueError(f"box must be finite (re0, re1, im0, im1) with re0 < re1, im0 < im1; got {box!r}")
    return re0, re1, im0, im1


def _nudged(box, amount: float, attempt: int) -> tuple:
    re0, re1, im0, im1 = box
    d = amount * (1 + attempt) * (1 + 0.37 * attempt)
    return re0 - d, re1 + 0.61 * d, im0 - 0.83 * d, im1 + 0.71 * d


def _count_box(counter, box, options) -> tuple[tuple, list, int]:
    """Winding number on ``box``, nudging the boundary outward if it passes through a zero."""
    re0, re1, im0, im1 = box
    diameter = math.hypot(re1 - re0, im1 - im0)
    for attempt in range(6):
        try:
            edges = _box_edges(counter, box)
            return box, edges, _winding(edges)
        except _EdgeHit:
            box = _nudged(box, 1e-6 * diameter, attempt)
    raise NumericalFailure(f"argument principle: the boundary of box {box} passes through a zero "
                           "of Δ even after nudging; move the box")


def count_roots(fn, box, options: RootOptions = RootOptions()) -> int:
    """Number of zeros of Δ in ``box`` (with multiplicity), by the argument principle.

    The boundary is nudged outward (by ~1e-6 of the diameter) if it passes through a zero.
    """
    box = _validate_box(box)
    re0, re1, im0, im1 = box
    counter = _Counter(fn.f, fn.df, options, math.hypot(re1 - re0, im1 - im0))
    return _count_box(counter, box, options)[2]


def _check_analytic(fn, box) -> None:
    """A function that knows where it is not analytic (a typed expression's branch cuts,
    :class:`continuation.equation.expr.ExpressionEquation`) refuses a box that meets them."""
    check = getattr(fn.equation, "check_box", None)
    if check is not None:
        check(box)


def _refuse_common_zeros(fn, roots, options) -> None:
    """When ``fn`` is the numerator N of a meromorphic Δ = N/D (the equation carries D as
    ``denominator``), a zero of N at which D vanishes too may be a zero of Δ, a removable
    point or a pole: refuse to decide it (ValueError) rather than list it."""
    denominator = getattr(fn.equation, "denominator", None)
    if denominator is None:
        return
    d = denominator.bind()
    local = RootOptions(precision=DOUBLE, max_evaluations=options.max_evaluations)
    for root in roots:
        z = root.omega
        r = 1e-6 * max(1.0, abs(z))
        if count_roots(d, (z.real - r, z.real + r, z.imag - r, z.imag + r), local) > 0:
            raise ValueError(f"expr: the numerator and the denominator of {fn.equation.expression!r} "
                             f"both vanish at ω ≈ {z:.10g}: a removable point, a pole or a zero "
                             "there cannot be told apart numerically; cancel the common factor")


#: confirmation and near-multiple zeros escalate to at most this many digits
MAX_ESCALATED_DPS = 120


def _ladder(precision: Precision):
    """The precisions tried in turn: the options' digits, then doubled up to MAX_ESCALATED_DPS."""
    current = precision
    while True:
        yield current
        if current.dps >= MAX_ESCALATED_DPS:
            return
        current = Precision(min(MAX_ESCALATED_DPS, 2 * current.dps), current.guard_digits)


def _confirm(fn, z, leaf, multiplicity, precision: Precision, slack: float):
    """Newton in mpmath from the double-precision zero, at rising precision until it converges
    inside its leaf box near ``z`` (a zero close to another needs more digits)."""
    last = None
    for level in _ladder(precision):
        confirmed = newton_mp(fn, z, level, multiplicity=multiplicity)
        if confirmed.status in ("converged", "stalled") and _inside(confirmed.omega, leaf, slack) \
                and abs(confirmed.omega - z) <= 1e-6 * max(1.0, abs(z)):
            return confirmed
        last = confirmed
    raise NumericalFailure(f"roots: Newton in mpmath did not confirm the zero {z} of box {leaf} "
                           f"up to {last.precision} (status {last.status}, last iterate {last.omega})")


class _AtPrecision:
    """``fn`` evaluated in mpmath at a given precision and rounded to complex128: the search
    in a tiny box then sees Δ without the cancellation of its double-precision formula."""

    has_mp = True

    def __init__(self, fn, precision: Precision):
        self._fn = getattr(fn, "_fn", fn)
        self.precision = precision
        self.equation = self._fn.equation

    def f(self, z):
        with self.precision.guard():
            return complex(self._fn.f_mp(z))

    def df(self, z):
        with self.precision.guard():
            return complex(self._fn.df_mp(z))

    def f_mp(self, z):
        return self._fn.f_mp(z)

    def df_mp(self, z):
        return self._fn.df_mp(z)


def _at_higher_precision(fn, box, n, options) -> "RootSet | None":
    """The zeros of a leaf box that double precision cannot split any further, searched again
    with Δ evaluated in mpmath at twice the digits (recursively up to MAX_ESCALATED_DPS).
    None when there is no mpmath evaluator or the digits are exhausted."""
    if options.precision.dps is None or not fn.has_mp:
        return None
    re0, re1, im0, im1 = box
    scale = max(1.0, abs(complex(re0, im0)), abs(complex(re1, im1)))
    if math.hypot(re1 - re0, im1 - im0) < 1e-13 * scale:
        return None   # the box's corners are double numbers: nothing smaller can be searched
    current = getattr(fn, "precision", None)
    digits = 2 * (current.dps if current is not None else options.precision.dps)
    if digits > MAX_ESCALATED_DPS:
        return None
    inner = replace(options, precision=Precision(digits))
    result = roots_in_box(_AtPrecision(fn, Precision(digits)), box, inner)
    if result.count != n:
        raise NumericalFailure(f"roots: box {box} holds {n} zeros in double precision but "
                               f"{result.count} at {digits} digits")
    return result


def roots_in_box(fn, box, options: RootOptions = RootOptions()) -> RootSet:
    """All zeros of a characteristic function in a rectangle of the complex ω-plane.

    Parameters
    ----------
    fn : BoundCharacteristic
        ω ↦ Δ(ω) with ``f`` and ``df`` (and optionally ``f_mp``/``df_mp``).
    box : tuple of float
        ``(re0, re1, im0, im1)``, dimensionless ω.
    options : RootOptions

    Returns
    -------
    RootSet
        Every zero in the box, once, with multiplicity, residual |Δ|, condition 1/|Δ'| and
        the precision that confirmed it.

    Notes
    -----
    Zeros closer than double precision separates are searched again in mpmath at raised
    precision (``min_box``); the mp confirmation raises its digits the same way.  A typed
    expression (:class:`continuation.equation.expr.ExpressionEquation`) brings its
    denominator and branch cuts: ``fn`` is then the cleared numerator, a box meeting a cut
    and a zero shared with the denominator are refused (ValueError).

    Raises
    ------
    NumericalFailure
        If the winding number is not an integer, a polished zero leaves its box, two boxes
        give the same zero, or the mp confirmation moves a zero: the message names the box.
    ValueError
        A box meeting a branch cut of a typed expression; a zero of its numerator where the
        denominator vanishes too.
    """
    box = _validate_box(box)
    _check_analytic(fn, box)
    return _BoxSearch(fn, box, options).run()


class _BoxSearch:
    """One search of :func:`roots_in_box`: the count on the outer box, then bisection into
    leaves of at most one zero (or an unsplittable cluster), Newton polishing in each leaf,
    mpmath confirmation, and the checks that count and zeros agree.

    Holds ``fn``, the options, the phase counter (with its evaluation budget) and what the
    leaves have found so far.
    """

    def __init__(self, fn, box, options: RootOptions):
        self.fn = fn
        self.options = options
        re0, re1, im0, im1 = box
        self.diameter0 = math.hypot(re1 - re0, im1 - im0)
        from continuation.equation.characteristic import array_form
        self.counter = _Counter(fn.f, fn.df, options, self.diameter0, many=array_form(fn))
        self.box, self.edges, self.total = _count_box(self.counter, box, options)
        if self.total < 0:
            raise NumericalFailure(f"argument principle: negative winding number {self.total} on box "
                                   f"{self.box}: Δ has a pole there (not an entire function?)")
        self.found = []   # (omega, multiplicity, NewtonResult, leaf box)
        self.ready = []   # Roots already confirmed at a raised precision (near-multiple zeros)
        self.leaves = []
        self.escalated_evaluations = 0

    def run(self) -> RootSet:
        self.subdivide()
        self.check_distinct()
        roots = [self.confirm(z, multiplicity, result, leaf)
                 for z, multiplicity, result, leaf in self.found]
        roots.extend(self.ready)
        roots.sort(key=lambda r: (-r.omega.real, r.omega.imag))
        _refuse_common_zeros(self.fn, roots, self.options)
        if sum(r.multiplicity for r in roots) != self.total:
            raise NumericalFailure(f"roots: {len(roots)} zeros polished but {self.total} counted "
                                   f"in box {self.box}")
        return RootSet(box=self.box, roots=tuple(roots), count=self.total,
                       evaluations=self.counter.evaluations + self.escalated_evaluations,
                       boxes=tuple(self.leaves))

    def subdivide(self) -> None:
        """Bisect from the outer box until every leaf is polished or escalated, level by
        level: the split lines of all the boxes of a level are refined together
        (:meth:`_Counter.paths`, one call of an array form per round for all of them)."""
        level = [(self.box, self.edges, self.total, 0)]
        while level:
            level = self.split_all([box for box in level if box[2] and not self.settle(*box)])

    def _geometry(self, current):
        """(diameter, centre, slack) of a box: a zero on the boundary belongs to the box, but
        in a tiny box the slack must not reach the next zero."""
        b0, b1, c0, c1 = current
        diameter = math.hypot(b1 - b0, c1 - c0)
        center = complex(0.5 * (b0 + b1), 0.5 * (c0 + c1))
        return diameter, center, min(1e-12 * self.diameter0, 1e-2 * diameter)

    def settle(self, current, edges, n: int, depth: int) -> bool:
        """Settle a box holding ``n`` zeros without splitting it, if it can be: one zero that
        Newton from the centre polishes inside it (a leaf), or a box too deep or too small to
        split (escalated).  False when the box must be split."""
        options = self.options
        diameter, center, slack = self._geometry(current)
        if n == 1:
            result = self.polish(center)
            if result is not None and _inside(result.omega, current, slack):
                self.found.append((result.omega, 1, result, current))
                self.leaves.append((current, 1))
                return True
        if depth >= options.max_depth or diameter < options.min_box * self.diameter0:
            self.escalate(current, n, center, slack, diameter, f"depth {depth}, diameter {diameter:.3g}")
            return True
        return False

    def split_all(self, boxes: list) -> list:
        """The halves of each box (``(box, edges, n, depth)``), split at the first of
        _SPLIT_FRACTIONS whose line passes no zero; a box that every fraction fails is
        escalated."""
        children = []
        pending = [(box, 0) for box in boxes]
        while pending:
            lines, waiting, retry = [], [], []
            for box, k in pending:
                current, edges, n, depth = box
                b0, b1, c0, c1 = current
                try:
                    line, assemble = _split_parts(self.counter, current, edges,
                                                  b1 - b0 >= c1 - c0, _SPLIT_FRACTIONS[k])
                except _EdgeHit:
                    retry.append((box, k + 1))
                    continue
                lines.append(line)
                waiting.append((box, k, assemble))
            for (box, k, assemble), line in zip(waiting, self.counter.paths(lines)):
                current, edges, n, depth = box
                if line is None:
                    retry.append((box, k + 1))
                    continue
                first, second = assemble(line)
                n1, n2 = _winding(first[1]), _winding(second[1])
                if n1 + n2 != n or n1 < 0 or n2 < 0:
                    raise NumericalFailure(f"argument principle: sub-box counts {n1} + {n2} differ "
                                           f"from {n} in box {current}; the phase of Δ varies too "
                                           "fast there to be followed")
                children += [(first[0], first[1], n1, depth + 1), (second[0], second[1], n2, depth + 1)]
            pending = []
            for box, k in retry:
                if k < len(_SPLIT_FRACTIONS):
                    pending.append((box, k))
                    continue
                current, edges, n, depth = box
                diameter, center, slack = self._geometry(current)
                self.escalate(current, n, center, slack, diameter,
                              "every split line passes next to a zero")
        return children

    def polish(self, z, multiplicity: int = 1):
        """Newton in double precision from ``z``; None unless it converged (or stalled)."""
        result = newton(self.fn.f, self.fn.df, z, tol=self.options.newton_tol,
                        max_iter=self.options.max_newton, multiplicity=multiplicity)
        if result.status in ("converged", "stalled"):
            return result
        return None

    def escalate(self, current, n: int, center, slack: float, diameter: float, why: str) -> None:
        """The box cannot be split further here: search it at raised precision, else
        report its zeros as one cluster of multiplicity n, else fail."""
        escalated = _at_higher_precision(self.fn, current, n, self.options)
        if escalated is not None:   # the zeros separated (or confirmed as one) in mpmath
            self.ready.extend(escalated.roots)
            self.leaves.extend(escalated.boxes)
            self.escalated_evaluations += escalated.evaluations
            return
        if n == 1:
            raise NumericalFailure(f"roots: Newton did not converge to the zero counted in box "
                                   f"{current} ({why})")
        result = self.polish(center, multiplicity=n)
        if result is None or not _inside(result.omega, current, max(slack, diameter)):
            raise NumericalFailure(f"roots: a cluster of {n} zeros in box {current} could not be "
                                   f"separated ({why}) at the highest precision available")
        self.found.append((result.omega, n, result, current))
        self.leaves.append((current, n))

    def check_distinct(self) -> None:
        """A zero must not be found from two boxes."""
        omegas = [z for z, *_ in self.found]
        boxes_of = [leaf for *_, leaf in self.found]
        for root in self.ready:
            # zeros separated at raised precision may be closer than the double tolerance
            if any(abs(root.omega - z) <= 1e-10 * max(1.0, abs(z)) for z in omegas):
                raise NumericalFailure(f"roots: the zero {root.omega} was reached twice")

        def size(leaf):
            return math.hypot(leaf[1] - leaf[0], leaf[3] - leaf[2])
        for i in range(len(omegas)):
            for j in range(i):
                # zeros in two tiny leaves may be closer than 1e-10 and still distinct
                close = min(1e-10 * max(1.0, abs(omegas[i])),
                            1e-3 * min(size(boxes_of[i]), size(boxes_of[j])))
                if abs(omegas[i] - omegas[j]) <= close:
                    raise NumericalFailure(f"roots: the zero {omegas[i]} was reached from boxes "
                                           f"{boxes_of[j]} and {boxes_of[i]}")

    def confirm(self, z, multiplicity: int, result, leaf) -> Root:
        """The Root of one polished zero: confirmed by Newton in mpmath when ``fn`` has an
        mpmath evaluator and the options a precision, else as polished in double."""
        options = self.options
        label = "double"
        residual = result.residual
        derivative = result.derivative
        if options.precision.dps is not None and self.fn.has_mp:
            leaf_diameter = math.hypot(leaf[1] - leaf[0], leaf[3] - leaf[2])
            confirmed = _confirm(self.fn, z, leaf, multiplicity, options.precision,
                                 min(1e-9 * self.diameter0, 1e-2 * leaf_diameter))
            z = confirmed.omega
            residual = confirmed.residual
            derivative = confirmed.derivative
            label = confirmed.precision
        condition = 1.0 / abs(derivative) if derivative != 0 else math.inf
        on_axis = abs(z.real) <= options.imaginary_axis_tol * max(1.0, abs(z))
        return Root(omega=z, multiplicity=multiplicity, residual=residual,
                    condition=condition, precision=label, on_imaginary_axis=on_axis)
