"""The stable region of a plane of two parameters, from its boundary curves and root counts.

The number of roots with Re ω > 0 changes only across a boundary curve: by two across a Hopf
curve (a pair crosses Re ω = 0 at ±iξ), by one across a curve of real roots through ω = 0;
between the curves it is constant.  So on each line x = const (a *column*) the curves cut the
y range into intervals, and going up the column the count changes at each crossing by ±2
(±1), the sign that of d Re ω/dy = −Re(∂Δ/∂y / ∂Δ/∂ω) at the crossing root.

Intervals of neighbouring columns are one open set of the plane when both columns cross the
same curves in the same order (each on the same x-monotone piece of its curve) and no curve
turns back between them; when they differ only by curves that end between them, the
intervals bounded by the same two other curves are (a curve's end inside a set does not cut
it).  Then:

1. one count, in the widest interval (farthest from the curves, where the roots nearest
   Re ω = 0 are best separated from it), and the crossing directions give every set a count;
2. second counts — that set again, in the interval farthest from the first in x, and
   ``checks`` further sets — must agree with what the crossings give them;
3. a set is called stable only by a count of its own: every set the crossings bring to 0, or
   do not reach, is counted (or, with a ``witness``, first searched cheaply for a root with
   Re ω > 0, which decides it unstable).

Counts made outweigh counts propagated, which come from the nearest counted set.  The region
is only as complete as the curves: a missing curve shows as a disagreement (``disagreements``
when the verdicts differ, ``count_disagreements`` when only the numbers do), or not at all when
no count falls on both its sides; the caller says whether its scan of the plane was complete.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

from continuation.boundaries.problem import BoundaryProblem
from continuation.errors import NumericalFailure

__all__ = ["StableRegion", "stable_region", "certified_count"]

#: second counts are made only in intervals at least this fraction of the y range wide
CHECK_WIDTH = 0.02

#: one count: {"unstable_roots": int, "lower_bound": bool, "certified": bool}
Count = Mapping[str, object]


def certified_count(fn) -> dict:
    """The count of ``motility check``: :func:`continuation.certificates.certify.certify`."""
    from continuation.certificates.certify import certify
    cert = certify(fn)
    return {"unstable_roots": int(cert.unstable_roots),
            "lower_bound": bool(cert.evidence.get("count_is_lower_bound")),
            "certified": bool(cert.proof)}


@dataclass(frozen=True)
class StableRegion:
    """Where the count of roots with Re ω > 0 is zero, column by column.

    Attributes
    ----------
    x_name, y_name : str
    columns : ndarray, shape (n,)
        The x values of the columns (cell centres of the x range: no column on its edges).
    stable : tuple of tuples of (y_lo, y_hi)
        The stable intervals of each column, bottom to top.
    pieces : tuple of dict
        Runs of stable intervals of neighbouring columns that overlap, each
        ``{"x": [...], "y_lower": [...], "y_upper": [...]}`` (what ``fill_between`` draws;
        between two columns the ends are joined linearly; the first and last x are the
        edges of the end columns' cells, where the end columns' values are held).
    counts : tuple of dict
        Every count made: ``x``, ``y``, ``unstable_roots``, ``lower_bound``, ``certified``
        (or ``error`` when the count failed), and the set it decided.
    disagreements : tuple of str
        Counts of one set that disagree on its stability (one zero, one not), or a negative
        count: a boundary curve that separates stable from unstable is missing.
    count_disagreements : tuple of str
        Counts of one set that differ but agree that it is unstable (e.g. a curve of roots
        crossing inside the unstable part is missing); the verdicts stand, the counts made
        outweigh those propagated.
    unknown : int
        Intervals left undecided (their count failed, or two counts disagree on their set's
        stability); they are in neither kind of piece.
    unstable_pieces : tuple of dict
        The runs of intervals with an unstable root, as ``pieces``.
    """

    x_name: str
    y_name: str
    x_range: tuple[float, float]
    y_range: tuple[float, float]
    columns: np.ndarray
    stable: tuple
    pieces: tuple
    counts: tuple
    disagreements: tuple = ()
    count_disagreements: tuple = ()
    unknown: int = 0
    notes: tuple = field(default=())
    unstable_pieces: tuple = ()

    @property
    def complete(self) -> bool:
        """Every interval decided and no two counts of one set disagreeing on its stability."""
        return not self.disagreements and self.unknown == 0

    @property
    def certified(self) -> bool:
        """Every count that decided a set is a proof (not a lower bound)."""
        return all(c.get("certified") and not c.get("lower_bound") for c in self.counts)

    def contains(self, x: float, y: float) -> bool:
        """Whether (x, y) lies in a stable interval of the column nearest to x."""
        i = int(np.argmin(np.abs(self.columns - x)))
        return any(lo < y < hi for lo, hi in self.stable[i])

    def as_json(self) -> dict:
        return {"x": self.x_name, "y": self.y_name, "x_range": list(self.x_range),
                "y_range": list(self.y_range), "columns": self.columns.tolist(),
                "stable_intervals": [[list(s) for s in col] for col in self.stable],
                "pieces": [dict(p) for p in self.pieces],
                "unstable_pieces": [dict(p) for p in self.unstable_pieces],
                "counts": [dict(c) for c in self.counts],
                "complete": self.complete, "certified": self.certified,
                "disagreements": list(self.disagreements),
                "count_disagreements": list(self.count_disagreements),
                "unknown_intervals": self.unknown,
                "definition": ("stable: no root with Re ω > 0 — counted once in each connected "
                               "set the boundary curves leave, between the curves"),
                "notes": list(self.notes)}


def _pieces_of(x: np.ndarray) -> np.ndarray:
    """Piece number of each segment of a polyline: a new piece where x turns back."""
    dx = np.sign(np.diff(x))
    for k in range(1, len(dx)):        # a segment along the column keeps its neighbour's sign
        if dx[k] == 0:
            dx[k] = dx[k - 1]
    turns = np.concatenate([[0], (dx[1:] * dx[:-1] < 0).astype(int)])
    return np.cumsum(turns)


@dataclass(frozen=True)
class _Polyline:
    x: np.ndarray
    y: np.ndarray
    xi: np.ndarray
    kind: str
    pieces: np.ndarray


def _polyline(curve) -> _Polyline:
    x = np.asarray(curve.x, dtype=float)
    return _Polyline(x, np.asarray(curve.y, dtype=float), np.asarray(curve.xi, dtype=float),
                     getattr(curve, "kind", "hopf"), _pieces_of(x) if len(x) > 1 else np.zeros(0, int))


def _crossings(curves: Sequence[_Polyline], c: float, y_scale: float) -> list[tuple]:
    """(y, ξ, kind, (curve, piece)) where the polylines cross the line x = c, bottom to top;
    a crossing of a second curve at the same (y, ξ) (to 1e-7) is the same curve given twice
    and is dropped."""
    out = []
    for index, curve in enumerate(curves):
        x = curve.x
        for k in range(len(x) - 1):
            a, b = x[k], x[k + 1]
            if (a <= c < b) or (b <= c < a):
                t = (c - a) / (b - a)
                y = float(curve.y[k] + t * (curve.y[k + 1] - curve.y[k]))
                xi = float(curve.xi[k] + t * (curve.xi[k + 1] - curve.xi[k]))
                out.append((y, xi, curve.kind, (index, int(curve.pieces[k]))))
    out.sort(key=lambda item: item[0])
    kept = []
    for item in out:
        if any(o[3][0] != item[3][0] and abs(o[0] - item[0]) <= 1e-7 * y_scale
               and abs(o[1] - item[1]) <= 1e-7 * max(1.0, abs(o[1])) for o in kept):
            continue
        kept.append(item)
    return kept


def _step(problem: BoundaryProblem, x: float, y: float, xi: float, kind: str):
    """The change of the count going up in y across the crossing at (x, y): ±2 for a Hopf
    pair at ±iξ, ±1 for a real root at 0; None when d Re ω/dy is too small to tell its sign."""
    fn = problem.bind(x, y)
    omega = 0.0 if kind == "real" else 1j * xi
    derivative = fn.df(omega)
    if derivative == 0:
        return None
    rate = -(fn.dp(problem.y.name, omega) / derivative).real
    # the crossing point is interpolated between traced points: a tiny rate means the curve is
    # nearly parallel to the column there, and its sign is not to be trusted
    if not np.isfinite(rate) or abs(rate) * (problem.y.hi - problem.y.lo) < 1e-6 * max(1.0, xi):
        return None
    return (1 if kind == "real" else 2) * (1 if rate > 0 else -1)


def _features_between(curves, a: float, b: float) -> tuple[bool, set]:
    """(whether a curve turns back in x strictly between the columns x = a and x = b, the
    curves that end there or lie there wholly): across those the crossings of the two columns
    do not tell the sets apart."""
    turning, ending = False, set()
    for index, curve in enumerate(curves):
        x = curve.x
        if len(x) == 0:
            continue
        inside = (x > a) & (x < b)
        if inside[0] or inside[-1] or np.all(inside):
            ending.add(index)
        turns = np.nonzero(np.diff(curve.pieces))[0] + 1   # point where a new piece starts
        turning = turning or bool(np.any(inside[turns]))
    return turning, ending


def _connect(left, right, ending: set) -> list[tuple[int, int]]:
    """Pairs (k, k') of intervals of two neighbouring columns that are one set.

    With the same crossings in both columns, all of them.  When the columns differ only by
    crossings of curves that end between them, the intervals bounded by the same two other
    curves (or edges) in both: a curve end inside a set does not cut it, and any other
    difference (two curves crossing between the columns) keeps the sets apart."""
    tags_left, tags_right = left[-1][2][0], right[-1][2][0]
    if tags_left == tags_right:
        return [(k, k) for k in range(len(left))]
    if [t for t in tags_left if t[0] not in ending] != [t for t in tags_right if t[0] not in ending]:
        return []

    def bounds(tags, k):
        return (tags[k - 1] if k > 0 else "bottom", tags[k] if k < len(tags) else "top")
    pairs = []
    for k in range(len(left)):
        lower, upper = bounds(tags_left, k)
        if any(t not in ("bottom", "top") and t[0] in ending for t in (lower, upper)):
            continue
        for k2 in range(len(right)):
            if bounds(tags_right, k2) == (lower, upper):
                pairs.append((k, k2))
    return pairs


class _Sets:
    """Union-find over the intervals (column, k)."""

    def __init__(self):
        self.parent = {}

    def find(self, key):
        self.parent.setdefault(key, key)
        while self.parent[key] != key:
            self.parent[key] = self.parent[self.parent[key]]
            key = self.parent[key]
        return key

    def union(self, a, b):
        self.parent[self.find(a)] = self.find(b)


def stable_region(problem: BoundaryProblem, curves: Sequence, *,
                  count: Callable[[object], Count] = certified_count, columns: int = 40,
                  at: Sequence[float] | None = None, checks: int = 2,
                  witness: Callable[[object], complex | None] | None = None,
                  start: tuple[float, float] | None = None,
                  notes: Sequence[str] = ()) -> StableRegion:
    """The stable region of ``problem``'s box from its boundary ``curves`` and counts.

    Parameters
    ----------
    problem : BoundaryProblem
        The plane (x, y) and the other parameters' values.
    curves : sequence of BoundaryCurve
        Every boundary curve in the box, in ``problem``'s axes (Hopf curves of all kinds and
        curves of real roots through 0; anything with ``x``, ``y``, ``xi`` and ``kind``).
    count : callable
        ``count(fn) -> {"unstable_roots", "lower_bound", "certified"}`` at a bound
        characteristic function; default: the certified count of ``motility check``.
    columns : int
        Number of columns, in [2, 2000], at the cell centres of the x range.
    at : sequence of float, optional
        The columns' x values instead (increasing, inside the x range; e.g. geometric).
    witness : callable, optional
        ``witness(fn) -> root or None``: a cheap search for a root with Re ω > 0.  A set the
        crossings would make stable (or do not reach) is then first searched for one: a
        root found decides it unstable without a count (its count stays unknown, and
        nothing is propagated from it); a second count of a set the crossings make unstable
        is replaced by that search when it finds one (the verdicts agree).
    start : (x, y), optional
        The first count is made in the set holding this point (e.g. where counting is cheap),
        at its widest interval; default: the widest interval of all.
    checks : int
        Number of further sets counted, in their widest interval and in the one farthest
        from it in x, and compared with the counts propagated to them (≥ 0); the first set
        is counted a second time in the same way.

    Returns
    -------
    StableRegion
    """
    if at is not None:
        xs = np.asarray(at, dtype=float)
        if xs.ndim != 1 or not 2 <= len(xs) <= 2000 or np.any(np.diff(xs) <= 0) \
                or xs[0] < problem.x.lo or xs[-1] > problem.x.hi:
            raise ValueError(f"at must be 2 to 2000 increasing values in [{problem.x.lo:g}, "
                             f"{problem.x.hi:g}] ({problem.x.name}); got {list(at)[:5]}...")
        columns = len(xs)
    elif not 2 <= int(columns) <= 2000:
        raise ValueError(f"columns must be an integer in [2, 2000]; got {columns}")
    else:
        xs = problem.x.lo + (problem.x.hi - problem.x.lo) * (np.arange(columns) + 0.5) / columns
    if int(checks) < 0:
        raise ValueError(f"checks must be an integer ≥ 0; got {checks}")
    polylines = [_polyline(c) for c in curves]
    lo, hi = problem.y.lo, problem.y.hi
    intervals, steps = [], []     # per column: [(y_lo, y_hi, signature)], [step at each crossing]
    for c in xs:
        cross = [item for item in _crossings(polylines, float(c), hi - lo) if lo < item[0] < hi]
        ends = [lo] + [item[0] for item in cross] + [hi]
        tags = tuple(item[3] for item in cross)
        intervals.append([(ends[k], ends[k + 1], (tags, k)) for k in range(len(ends) - 1)])
        steps.append([_step(problem, float(c), y, xi, kind) for y, xi, kind, _ in cross])
    sets = _Sets()
    for i in range(columns):
        for k in range(len(intervals[i])):
            sets.find((i, k))
    for i in range(columns - 1):
        turning, ending = _features_between(polylines, xs[i], xs[i + 1])
        if turning:
            continue
        for k, k2 in _connect(intervals[i], intervals[i + 1], ending):
            sets.union((i, k), (i + 1, k2))
    members = {}
    for key in list(sets.parent):
        members.setdefault(sets.find(key), []).append(key)

    def width(key):
        y0, y1, _ = intervals[key[0]][key[1]]
        return y1 - y0

    widest = {root: max(keys, key=width) for root, keys in members.items()}
    order = sorted(members, key=lambda root: -width(widest[root]))
    counts, disagreements, count_disagreements = [], [], []

    def measure(key):
        i, k = key
        y0, y1, _ = intervals[i][k]
        row = {"x": float(xs[i]), "y": float(0.5 * (y0 + y1))}
        try:
            result = count(problem.bind(row["x"], row["y"]))
            row.update({"unstable_roots": int(result["unstable_roots"]),
                        "lower_bound": bool(result["lower_bound"]),
                        "certified": bool(result["certified"])})
        except NumericalFailure as exc:
            row["error"] = str(exc)
        counts.append(row)
        return row.get("unstable_roots")

    # counted sets: their counts stand; every other set takes the count of the nearest counted
    # set (fewest crossings) changed by the crossings' steps on the way
    sources, undecided, witnessed, value = {}, set(), set(), {}

    def propagate():
        value.clear()
        queue = deque()
        for root, n in sources.items():
            value[root] = n
            queue.append(root)
        while queue:
            here = queue.popleft()
            for i, k in members[here]:
                for dk in (-1, 1):
                    j = k + dk
                    if not 0 <= j < len(intervals[i]) or steps[i][min(k, j)] is None:
                        continue
                    there = sets.find((i, j))
                    if there not in value and there not in undecided | witnessed:
                        value[there] = value[here] + (1 if dk > 0 else -1) * steps[i][min(k, j)]
                        queue.append(there)

    def count_set(root, key):
        measured = measure(key)
        if measured is None:
            return
        row = counts[-1]
        expected = sources.get(root, value.get(root))
        if root not in sources and root in value:
            row["propagated"] = expected
        if expected is not None and measured != expected:
            message = (f"the count at {problem.x.name} = {row['x']:.6g}, {problem.y.name} = "
                       f"{row['y']:.6g} is {measured}, the crossings and the other counts give "
                       f"{expected} (a boundary curve is missing or crossed in the other direction)")
            if (measured == 0) != (expected == 0):
                disagreements.append(message)
                if root in sources:          # its own two counts disagree: undecided
                    undecided.add(root)
                    del sources[root]
                    return
            else:
                count_disagreements.append(message)
        if root not in sources and root not in undecided:
            sources[root] = measured

    # 1. the widest set a count decides (or the one holding ``start``) starts the propagation
    if start is not None:
        i = int(np.argmin(np.abs(xs - start[0])))
        k = next((k for k, iv in enumerate(intervals[i]) if iv[0] <= start[1] <= iv[1]), None)
        if k is not None:
            first = sets.find((i, k))
            order = [first] + [root for root in order if root != first]
    for root in order:
        count_set(root, widest[root])
        if root in sources:
            break
    propagate()
    # 2. second counts: the first set at its interval farthest (in x) from the one counted;
    # ``checks`` further sets at their widest interval and at the farthest one (not in
    # intervals narrower than CHECK_WIDTH of the y range: between two curves that close,
    # their polylines' interpolation errors are comparable with the width)
    wide = CHECK_WIDTH * (hi - lo)
    others = [root for root in order if root not in sources and root in value
              and width(widest[root]) >= wide][:checks]
    for root in list(sources) + others:
        i0 = widest[root][0]
        keys = [] if root in sources else [widest[root]]
        far = max(members[root], key=lambda key: (abs(key[0] - i0), width(key) >= wide, width(key)))
        if far[0] != i0 and width(far) >= wide:
            keys.append(far)
        for key in keys:
            if witness is not None and (value.get(root) or 0) > 0 and root not in sources and \
                    _witnessed(problem, witness, xs, intervals, key, counts):
                counts[-1]["propagated"] = value[root]
                continue
            count_set(root, key)
    propagate()
    # 3. a set is stable only by a count of its own: every set the crossings bring to 0, and
    # every set they do not reach, is counted
    tried = set(sources) | undecided
    while True:
        todo = [root for root in order if root not in tried and value.get(root) in (None, 0)]
        if not todo:
            break
        for root in todo:
            tried.add(root)
            if witness is not None and _witnessed(problem, witness, xs, intervals, widest[root],
                                                  counts):
                if value.get(root) == 0:       # the crossings said stable
                    row = counts[-1]
                    disagreements.append(
                        f"at {problem.x.name} = {row['x']:.6g}, {problem.y.name} = {row['y']:.6g} "
                        f"a root {complex(*row['unstable_root']):.6g} has Re ω > 0, the crossings "
                        "and the counts give 0 (a boundary curve is missing)")
                witnessed.add(root)
                value.pop(root, None)
                continue
            count_set(root, widest[root])
        propagate()
    stable, unknown = [], 0
    decided = {root: (False if root in witnessed else
                      None if root in undecided or value.get(root) is None else value[root] == 0)
               for root in members}
    for i in range(columns):
        column = []
        for k, (y0, y1, _) in enumerate(intervals[i]):
            verdict = decided[sets.find((i, k))]
            unknown += verdict is None
            if verdict:
                column.append((float(y0), float(y1)))
        stable.append(tuple(column))
    known = [v for v in value.values() if v is not None]
    if known and min(known) < 0:
        disagreements.append(f"a negative count ({min(known)}) propagated from the "
                             "first: a boundary curve is missing or crossed in the other direction")
    return StableRegion(problem.x.name, problem.y.name, (problem.x.lo, problem.x.hi), (lo, hi), xs,
                        tuple(stable), _join(xs, intervals, sets, decided, True, (problem.x.lo, problem.x.hi)), tuple(counts),
                        tuple(dict.fromkeys(disagreements)), tuple(dict.fromkeys(count_disagreements)),
                        unknown, tuple(notes), _join(xs, intervals, sets, decided, False, (problem.x.lo, problem.x.hi)))


def _witnessed(problem, witness, xs, intervals, key, counts) -> bool:
    """Whether ``witness`` finds a root with Re ω > 0 in the interval ``key`` (recorded)."""
    i, k = key
    y = 0.5 * (intervals[i][k][0] + intervals[i][k][1])
    try:
        root = witness(problem.bind(float(xs[i]), float(y)))
    except NumericalFailure:
        return False
    if root is None or not complex(root).real > 0:
        return False
    counts.append({"x": float(xs[i]), "y": float(y),
                   "unstable_root": [complex(root).real, complex(root).imag]})
    return True


def _join(xs, intervals, sets, decided, verdict: bool, x_range) -> tuple:
    """Runs of intervals of one verdict (True: stable), for drawing: a run goes on from one
    column to the next while exactly one such interval of each overlaps the other in y
    (between the two columns the ends are joined linearly; where a curve ends between them
    the run breaks only when the overlap is not one to one).  Each run reaches on to the
    edges of its end columns' cells (half way to the next column, or the box edge), its
    ends held there."""
    edges = np.concatenate([[x_range[0]], 0.5 * (xs[1:] + xs[:-1]), [x_range[1]]])
    pieces, previous = [], []          # previous: [(y0, y1, run)] of the last column
    for i in range(len(xs)):
        here = [(y0, y1) for k, (y0, y1, _) in enumerate(intervals[i])
                if decided[sets.find((i, k))] is verdict]
        current = []
        for y0, y1 in here:
            over = [p for p in previous if p[0] < y1 and y0 < p[1]]
            back = [q for q in here if q[0] < over[0][1] and over[0][0] < q[1]] if len(over) == 1 else []
            if len(over) == 1 and len(back) == 1:
                run = over[0][2]
            else:
                run = {"x": [], "y_lower": [], "y_upper": []}
                pieces.append(run)
            run["x"].append(float(xs[i]))
            run["y_lower"].append(float(y0))
            run["y_upper"].append(float(y1))
            current.append((y0, y1, run))
        previous = current
    out = []
    for run in pieces:
        first = int(np.searchsorted(xs, run["x"][0]))
        last = int(np.searchsorted(xs, run["x"][-1]))
        out.append({"x": [float(edges[first])] + run["x"] + [float(edges[last + 1])],
                    "y_lower": run["y_lower"][:1] + run["y_lower"] + run["y_lower"][-1:],
                    "y_upper": run["y_upper"][:1] + run["y_upper"] + run["y_upper"][-1:]})
    return tuple(out)
