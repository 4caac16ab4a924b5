"""Special points of a one-parameter family Δ(ω; p): Hopf crossings and real-root mergers.

Hopf points (thesis Theorem B.2.8): a pair of simple roots ±iξ crosses the imaginary axis.
They are detected by tracking the roots with Im ω > 0 found in a box at the start of the
parameter interval, with recounts by the argument principle at checkpoints so that roots
entering the box are not missed, and refined as the solution of the two real equations
Re Δ(iξ; p) = Im Δ(iξ; p) = 0 in (ξ, p) (Newton in double precision, polished in mpmath).

Mergers (thesis Lemma B.2.13, (B.40)): two real roots meet and become a complex pair; refined
from Δ(ω; p) = Δ_ω(ω; p) = 0 on the real axis.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import mpmath

from continuation.equation.characteristic import DEFAULT_SEARCH_BOX
from continuation.errors import NumericalFailure
from continuation.roots.newton import newton2
from continuation.roots.precision import DOUBLE, Precision
from continuation.validation import check_int, check_real
from continuation.records import HopfPoint, MergerPoint
from continuation.roots.box import RootOptions, _validate_box, count_roots, roots_in_box
from continuation.roots.brent import brentq
from continuation.branches.tracking import Tracker, TrackerOptions, TrackingProblem

#: the engine's default search box (for equations that carry none)
DEFAULT_BOX = DEFAULT_SEARCH_BOX


@dataclass(frozen=True)
class HopfOptions:
    """How :func:`hopf_points` searches and refines.

    Parameters
    ----------
    checkpoints : int
        Number of sub-intervals of [a, b]; the roots in the box are recounted at each end.
    tracker : TrackerOptions
    roots : RootOptions
        For the recounts (double precision by default: the Hopf point itself is polished).
    precision : Precision
        Precision of the mpmath polish of (ξ, p) (DOUBLE: double precision only).
    resonance_orders : int
        K in the non-resonance check: no root at i·kξ for k = 0, 2, …, K.
    resonance_radius : float
        Half-width of the boxes of that check, relative to max(1, ξ).
    real_tol : float
        A root with Im ω ≤ real_tol·max(1, |ω|) is real (not tracked for Hopf).
    merger_checkpoints, merger_grid : int
        Scan for real-root mergers in each sub-interval (see :func:`merger_points`): a
        complex pair born there is followed from its birth.
    unstable_extent : float
        Right edge of the box (0, max(re1, unstable_extent)) × (0, im1) in which roots with
        Re > 0 are counted at every checkpoint (the second route for the crossings).
    max_bisections : int
        A sub-interval whose count change is not explained by tracked crossings is bisected
        at most this many times, then :class:`NumericalFailure` is raised.
    real_grid : int
        Samples of Δ(0; p) per sub-interval in the scan for real roots through ω = 0
        (0: no such scan).  Two crossings closer than a sample spacing cancel out.
    """

    checkpoints: int = 4
    tracker: TrackerOptions = field(default_factory=lambda: TrackerOptions(max_newton=8))
    roots: RootOptions = field(default_factory=lambda: RootOptions(precision=DOUBLE))
    precision: Precision = Precision(30)
    resonance_orders: int = 4
    resonance_radius: float = 1e-3
    real_tol: float = 1e-7
    merger_checkpoints: int = 6
    merger_grid: int = 200
    unstable_extent: float = 20.0
    max_bisections: int = 8
    real_grid: int = 16

    def __post_init__(self):
        check_int("real_grid", self.real_grid, 0, 100_000)
        check_int("checkpoints", self.checkpoints, 1, 10_000)
        check_int("resonance_orders", self.resonance_orders, 0, 100)
        check_real("resonance_radius", self.resonance_radius, 0.0, 0.1, low_open=True)
        check_real("real_tol", self.real_tol, 0.0, 1e-2, low_open=True)
        if not isinstance(self.precision, Precision):
            raise ValueError(f"precision must be a Precision (DOUBLE for double only); got {self.precision!r}")


def _interval(parameter, interval):
    try:
        a, b = (float(v) for v in interval)
    except (TypeError, ValueError):
        raise ValueError(f"{parameter} range must be (a, b) with a < b; got {interval!r}") from None
    if not (math.isfinite(a) and math.isfinite(b) and a < b):
        raise ValueError(f"{parameter} range must be finite (a, b) with a < b; got {interval!r}")
    return a, b


def _mp_args(fn, parameter, value):
    index = fn.equation.parameters.index(parameter)
    args = [mpmath.mpf(v) for v in fn.args]
    args[index] = mpmath.mpf(value)
    return args


# ---------------------------------------------------------------------------------- Hopf

class _Follow:
    """One root followed over [p0, p1] (either direction); records sign changes of Re ω."""

    def __init__(self, fn, parameter, p0, p1, z, box, options: HopfOptions):
        self.crossings = []   # (p_left, ω_left, p_right, ω_right)
        self.state = "completed"
        self.end = None
        #: "bottom"/"top" when the root left through that edge of the box (state "left_box")
        self.edge = None
        self.last_inside = None   # the root's last position inside the box
        self.box = box
        re0, re1, im0, im1 = box
        margin = 1e-9 * math.hypot(re1 - re0, im1 - im0)
        tracker = Tracker(TrackingProblem(fn, parameter, p0, p1, (z,)), options.tracker)
        previous = None
        for point in tracker:
            w = point.roots[0].omega
            if previous is None and abs(w - z) <= 1e-9 * max(1.0, abs(z)):
                # the caller's root, whose side of the axis the caller has counted (the
                # re-polished copy may fall on the other side when |Re ω| is at rounding level)
                w = complex(z)
            if previous is not None and (previous[1].real < 0) != (w.real < 0):
                (pa, wa), (pb, wb) = sorted([previous, (point.value, w)], key=lambda t: t[0])
                self.crossings.append((pa, wa, pb, wb))
            previous = (point.value, w)
            if (w.real < re0 - margin or w.real > re1 + margin or w.imag > im1 + margin
                    or (im0 > 0 and w.imag < im0 - margin)):
                self.state = "left_box"
                if re0 - margin <= w.real <= re1 + margin:
                    self.edge = "top" if w.imag > im1 + margin else "bottom"
                break
            self.last_inside = w
            if w.imag <= options.real_tol * max(1.0, abs(w)):
                self.state = "became_real"
                break
        else:
            if tracker.status == "failed":
                if previous is None:   # lost before the first point: nothing to classify
                    raise NumericalFailure(f"hopf: {tracker.message} (root {z} at "
                                           f"{parameter} = {p0:.12g}, before the first step)")
                w = previous[1]
                if abs(w.imag) <= 1e-3 * max(1.0, abs(w)):
                    self.state = "became_real"   # met its conjugate on the real axis
                elif im0 > 0 and w.imag < im0 + 0.1 * (im1 - im0) and w.real < 0:
                    # lost at a branch point just above a bottom edge that excludes the real
                    # axis: the root leaves the box; checkpoint recounts confirm the crossings
                    self.state = "left_box"
                else:
                    raise NumericalFailure(f"hopf: {tracker.message} (root {w})")
        self.end = previous


def _through_count_edge(follow: _Follow, upper) -> bool:
    """Whether ``follow``'s root left the box through an edge it shares with the count strip
    ``upper`` (Im ω = im0 or im1) on the right of the imaginary axis: that changes the number
    of roots with Re ω > 0 in the strip without a crossing of the axis.  The root must be on
    the right of the axis, by more than 1e-3, at its last step inside the box and at its first
    outside (so the step's chord meets the edge there); otherwise the recounts judge it."""
    if follow.edge is None or follow.last_inside is None:
        return False
    _, _, im0, im1 = follow.box
    shared = upper[3] == im1 if follow.edge == "top" else upper[2] == im0
    _, w = follow.end
    return shared and all(u.real > 1e-3 * max(1.0, abs(u)) for u in (w, follow.last_inside))


def _inside(w, box, margin):
    re0, re1, im0, im1 = box
    return re0 + margin < w.real < re1 - margin and im0 + margin < w.imag < im1 - margin


def _unstable_count(fn, upper, known, options):
    """Roots with Re ω > 0 in the strip ``upper`` = (0, re1, im0, im1), also when a root
    lies within rounding of the imaginary axis (at a range end placed on a crossing).

    A winding number along Re ω = 0 cannot tell on which side a root at distance 1e-10
    lies.  The count is taken along Re ω = e instead, with e a small abscissa chosen as far
    as possible from the ``known`` roots (every root of the Hopf box, refined), and the known
    roots with 0 ≤ Re ω < e are added: their side is decided by their refined real parts,
    the same values the crossings are read from.
    """
    _, re1, im0, im1 = upper
    # no root with Re ω ≥ 0 lies beyond a proven radius: the strip stops there, which also
    # keeps e^{ωτ} of a long delay τ in double range on its right edge
    radius = fn.unstable_radius()
    if radius is not None and math.isfinite(radius):
        re1 = min(re1, 1.05 * radius + 0.1)
    eta = 1e-6 * max(1.0, im1)
    near = [w.real for w in known if im0 < w.imag < im1 and abs(w.real) < 10 * eta]
    edge = max((k * eta for k in (1, 2, 3, 5, 8)),
               key=lambda e: min((abs(e - x) for x in near), default=math.inf))
    count = count_roots(fn, (edge, re1, im0, im1), options.roots)
    return count + sum(1 for w in known if im0 < w.imag < im1 and not w.real < 0 and w.real < edge)


def _complex_roots(fn, box, options):
    rs = roots_in_box(fn, box, options.roots)
    return [r.omega for r in rs if r.omega.imag > options.real_tol * max(1.0, abs(r.omega))]


def _polish_2x2_mp(residual_mp, jacobian, x, y, dps: int, max_iter: int, what: str):
    """Chord Newton in mpmath for two real equations in (x, y), with the double-precision
    Jacobian at the starting point (the Hopf and merger refinements both end with this)."""
    (a11, a12), (a21, a22) = jacobian(x, y)
    det = a11 * a22 - a12 * a21
    u, v = mpmath.mpf(x), mpmath.mpf(y)
    tol = mpmath.mpf(10) ** (-dps)
    for _ in range(max_iter):
        r1, r2 = residual_mp(u, v)
        du = (r1 * a22 - a12 * r2) / det
        dv = (a11 * r2 - a21 * r1) / det
        u -= du
        v -= dv
        if abs(du) <= tol * max(1, abs(u)) and abs(dv) <= tol * max(1, abs(v)):
            return u, v
    raise NumericalFailure(f"{what}: mp{dps} polish did not converge near ({x}, {y}); raise precision")


def _refine_hopf(fn0, parameter, xi, p, options: HopfOptions):
    """Solve Δ(iξ; p) = 0 for (ξ, p): Newton in double, then mp polish with a double Jacobian."""
    equation = fn0.equation

    def residual(x, y):
        g = fn0.with_param(parameter, y).f(1j * x)
        return g.real, g.imag

    def jacobian(x, y):
        fn = fn0.with_param(parameter, y)
        dw = 1j * fn.df(1j * x)
        dp = fn.dp(parameter, 1j * x)
        return (dw.real, dp.real), (dw.imag, dp.imag)

    xi, p, status, _ = newton2(residual, jacobian, xi, p)
    if status not in ("converged", "stalled"):
        raise NumericalFailure(f"hopf: Newton on Δ(iξ; {parameter}) = 0 did not converge "
                               f"({status}) from ξ={xi}, {parameter}={p}")
    fn = fn0.with_param(parameter, p)
    residual_value = abs(fn.f(1j * xi))
    label = "double"
    if options.precision.dps is not None and fn0.has_mp:
        precision = options.precision
        with precision.guard():
            def residual_mp(u, v):
                g = equation.f_mp(mpmath.mpc(0, u), *_mp_args(fn0, parameter, v))
                return g.real, g.imag
            x, y = _polish_2x2_mp(residual_mp, jacobian, xi, p, options.precision.dps, 12,
                                  f"hopf (ξ={xi}, {parameter}={p})")
            residual_value = float(abs(equation.f_mp(mpmath.mpc(0, x), *_mp_args(fn0, parameter, y))))
            if abs(float(x) - xi) > 1e-8 * max(1.0, xi) or abs(float(y) - p) > 1e-8 * max(1.0, abs(p)):
                raise NumericalFailure(f"hopf: double and {options.precision.label} Hopf points differ "
                                       f"(ξ {xi} vs {float(x)}, {parameter} {p} vs {float(y)})")
            xi, p = float(x), float(y)
        label = precision.label
    return xi, p, residual_value, label


def _nonresonant(fn, xi, options: HopfOptions) -> bool:
    """Theorem B.2.8(i): ±iξ simple, and no root at i·kξ for k = 0, 2, …, K."""
    r = options.resonance_radius * max(1.0, xi)
    box_options = options.roots
    if count_roots(fn, (-r, r, xi - r, xi + r), box_options) != 1:
        return False
    singular = fn.singular_points()
    for k in [0] + list(range(2, options.resonance_orders + 1)):
        c = k * xi
        if any(abs(1j * c - s) < 2 * r for s in singular):
            continue   # an essential singularity of Δ (e.g. ω = 0 for the Airy determinants) is no root
        if count_roots(fn, (-r, r, c - r, c + r), box_options) != 0:
            return False
    return True


def _real_on_axis(fn, re0, re1) -> bool:
    """Whether Δ is real on the real axis (checked at two points of [re0, re1])."""
    for t in (0.3127, 0.7813):
        value = fn.f(re0 + t * (re1 - re0))
        if abs(value.imag) > 1e-12 * max(1.0, abs(value)):
            return False
    return True


def _births(fn0, parameter, p0, p1, box, options: HopfOptions):
    """(p, ω) just after each merger of two real roots in (p0, p1) into a pair with Im ω > 0.

    Such a pair can cross the imaginary axis and leave the box before the next checkpoint,
    so it is followed from its birth.
    """
    re0, re1, _, _ = box
    found = merger_points(fn0.equation, parameter, (p0, p1), values=fn0.values,
                          real_range=(re0, re1),
                          options=MergerOptions(checkpoints=options.merger_checkpoints,
                                                grid=options.merger_grid, precision=DOUBLE))
    starts = []
    for m in found:
        if m.direction != "real_to_complex":
            continue
        delta = 1e-7 * (p1 - p0)
        p = m.value + delta
        if not p0 < p < p1:
            continue
        rho = 1e-2 * max(1.0, abs(m.omega))
        local = roots_in_box(fn0.with_param(parameter, p), (m.omega - rho, m.omega + rho, -rho, rho),
                             options.roots)
        born = [r.omega for r in local if r.omega.imag > options.real_tol * max(1.0, abs(r.omega))]
        if len(born) != 1:
            raise NumericalFailure(f"hopf: expected one root with Im > 0 born at the merger "
                                   f"{parameter}={m.value}, ω={m.omega}; found {len(born)}")
        starts.append((p, born[0]))
    return starts


def _zero_crossings(fn0, parameter, a, b, samples: int) -> list[HopfPoint]:
    """Real roots through ω = 0 for p in [a, b]: sign changes of Δ(0; p), refined by Brent's
    method (Δ real on the real axis).  Returned as points of kind ``"real"`` with ξ = 0 and
    transversality dω/dp = −Δ_p(0)/Δ_ω(0); a root of Δ_ω(0) there too (a double root at 0)
    raises NumericalFailure rather than being called a simple crossing."""

    def g(p):
        return fn0.with_param(parameter, p).f(0.0).real

    ps = [a + (b - a) * k / samples for k in range(samples + 1)]
    values = [g(p) for p in ps]
    found = []
    k = 0
    while k < samples:
        v0 = values[k]
        if v0 == 0.0 and k == 0:
            # on the range's start: a crossing there belongs to a range that contains it
            k += 1
            continue
        j = k + 1
        while j < samples and values[j] == 0.0:
            j += 1   # skip samples exactly on a crossing: the sign either side decides
        v1 = values[j]
        if v0 != 0.0 and v1 != 0.0 and (v0 < 0) != (v1 < 0):
            if j == k + 1:
                p = brentq(g, ps[k], ps[j], xtol=1e-15 * max(1.0, abs(ps[k])), rtol=1e-15)
            else:
                p = ps[k + 1]
            found.append((p, (ps[k], ps[j])))
        k = j
    points = []
    for p, bracket in found:
        fn = fn0.with_param(parameter, p)
        d_omega = fn.df(0.0).real
        d_p = fn.dp(parameter, 0.0).real
        if not abs(d_omega) > 1e-10 * max(1.0, abs(d_p)):
            raise NumericalFailure(f"hopf: at {parameter}={p} ω = 0 is a double root (Δ = Δ_ω = 0): "
                                   "not a simple real crossing")
        slope = -d_p / d_omega
        points.append(HopfPoint(parameter=parameter, value=p, omega=0.0,
                                crossing="to_unstable" if slope > 0 else "to_stable",
                                transversality=slope, bracket=bracket, nonresonant=None,
                                residual=abs(fn.f(0.0)), precision="double", kind="real"))
    return points


def _distinct(crossings):
    """Drop repeated detections of one crossing (same frequency, overlapping brackets)."""
    out = []
    for c in crossings:
        pa, wa, pb, wb = c
        if not any(qa <= pb and pa <= qb and abs(wa.imag - va.imag) <= 1e-3 * max(1.0, abs(wa))
                   for qa, va, qb, _ in out):
            out.append(c)
    return out


def _proven_height(fn0, parameter, a, b, checkpoints):
    """Largest proven bound on |ω| of the roots with Re ω ≥ 0 over the checkpoints of [a, b],
    for an equation with retarded quasi-polynomial coefficients (None otherwise): a Hopf
    frequency is below it (:func:`continuation.equation.bounds.retarded_radius`)."""
    from continuation.equation.quasipolynomial import root_radius_from_coefficients
    heights = []
    for k in range(checkpoints + 1):
        coefficients = fn0.with_param(parameter, a + (b - a) * k / checkpoints).quasi_coefficients()
        if coefficients is None:
            return None
        try:
            heights.append(root_radius_from_coefficients(coefficients))
        except ValueError:   # not retarded: no bound
            return None
    return max(heights)


def hopf_points(equation, parameter: str, interval, values: Mapping[str, float] | None = None,
                box=None, options: HopfOptions = HopfOptions()) -> list[HopfPoint]:
    """Hopf points of Δ(ω; p) = 0 for ``parameter`` in ``interval``.

    Parameters
    ----------
    equation : CharacteristicEquation
    parameter : str
        The bifurcation parameter (one of ``equation.parameters``).
    interval : (float, float)
        ``(a, b)`` with a < b.
    values : mapping, optional
        Values of the other parameters (defaults: ``equation.values``).
    box : tuple, optional
        ``(re0, re1, im0, im1)``: the region where roots are followed (default: the
        equation's search box, :attr:`CharacteristicEquation.box`).  It must hold every root
        that can reach the imaginary axis in the interval with Im ω in (0, im1), i.e. re1 > 0,
        re0 < 0 and im1 above the Hopf frequencies; roots entering through the left edge are
        picked up at checkpoints.  When neither the call nor the equation gives a box:
        :data:`DEFAULT_BOX`, and for an equation with retarded quasi-polynomial coefficients
        its im1 raised, where needed, above the proven
        bound on |ω| of the roots with Re ω ≥ 0 at every checkpoint, so that no crossing
        passes above the box.
    options : HopfOptions

    Returns
    -------
    list of HopfPoint
        Sorted by parameter value.  Each has the frequency ξ, crossing direction,
        transversality dRe ω/dp = Re(−Δ_p/Δ_ω) at (iξ, p), the bracket in which it was detected,
        the non-resonance flag of Theorem B.2.8(i), residual and precision.  When the box
        holds the real axis and Δ is real there, real roots crossing ω = 0 are listed too,
        with ``kind="real"``, ξ = 0 and dω/dp (a fold, transcritical or pitchfork point of
        the equilibrium: one root changes side, not a pair).

    Raises
    ------
    NumericalFailure
        If tracking fails away from the real axis, a recount disagrees with the tracked roots,
        or the refinement does not converge inside its bracket.
    """
    return _HopfScan(equation, parameter, interval, values, box, options).run()


class HopfScanResult(list):
    """The special points of :func:`hopf_points` (a list), with what the scan could see.

    Attributes
    ----------
    box : tuple
        The search box used.
    complete : bool or None
        True when the proven bound on |ω| of the roots with Re ω ≥ 0 (at every checkpoint)
        lies below the box's top, so no crossing passed above it; False when it does not (a
        box given by the caller or the equation is searched as given: crossings with
        Im ω above it are not listed); None when the equation has no such bound.
    height_bound : float or None
        That bound.
    """

    def __init__(self, points=(), *, box, complete, height_bound):
        super().__init__(points)
        self.box, self.complete, self.height_bound = tuple(box), complete, height_bound


class _HopfScan:
    """One search of :func:`hopf_points`: the box and checkpoints set up once, roots followed
    across each checkpoint interval with recounts (bisected until the count of roots with
    Re ω > 0 is explained by the tracked crossings), then each crossing refined."""

    def __init__(self, equation, parameter: str, interval, values, box, options: HopfOptions):
        a, b = _interval(parameter, interval)
        chosen = box is None and equation.search_box is None
        box = _validate_box(equation.box if box is None else box)
        re0, re1, im0, im1 = box
        if not (re0 < 0 < re1):
            raise ValueError(f"box: must straddle the imaginary axis (re0 < 0 < re1); got {box}")
        fn0 = equation.bind(values)
        fn0.param(parameter)
        height = _proven_height(fn0, parameter, a, b, options.checkpoints)
        if chosen and height is not None and height >= im1:   # crossings above the box would be missed
            box = (re0, re1, im0, 1.05 * height + 1.0)
            re0, re1, im0, im1 = box
        #: True: no crossing can pass above the box (proven bound below im1); False: one can
        #: (a box given by the caller or the equation is not raised); None: no bound is known
        self.height = height
        self.complete = None if height is None else bool(height < im1)
        self.parameter, self.options, self.fn0, self.box = parameter, options, fn0, box
        self.a, self.b = a, b
        self.margin = 1e-6 * math.hypot(re1 - re0, im1 - im0)
        self.match_tol = 1e-6
        self.grid = [a + (b - a) * k / options.checkpoints for k in range(options.checkpoints + 1)]
        # births of complex pairs from real roots are looked for only when the box holds the real axis
        self.real = im0 <= 0 and _real_on_axis(fn0.with_param(parameter, a), re0, re1)
        # second route: the number of roots with Re > 0 and Im in (0, im1), by the argument
        # principle, must change across each sub-interval by the crossings tracked in it
        # (a box with im0 > 0 keeps the count away from the real axis, e.g. from the essential
        # singularity at ω = 0 of the rod models' Airy determinants)
        self.upper = (0.0, max(re1, options.unstable_extent), max(1e-6 * max(1.0, im1), im0), im1)

    def run(self) -> "HopfScanResult":
        fn0, parameter, options = self.fn0, self.parameter, self.options
        a, b, real = self.a, self.b, self.real
        points = self.refine(self.crossings())
        if real and options.real_grid and not any(abs(z) < 1e-12 for z in fn0.singular_points()):
            points.extend(_zero_crossings(fn0, parameter, a, b, options.real_grid * options.checkpoints))
        points.sort(key=lambda q: q.value)
        return HopfScanResult(points, box=self.box, complete=self.complete, height_bound=self.height)



    def unstable(self, p, known):
        return _unstable_count(self.fn0.with_param(self.parameter, p), self.upper, known, self.options)

    def follow(self, p0, p1, current):
        """Crossings in (p0, p1) of the roots ``current`` at p0, of pairs born inside, and of
        roots entering the box; the recount of complex roots at p1."""
        fn0, parameter, options, box = self.fn0, self.parameter, self.options, self.box
        real, margin, match_tol, upper = self.real, self.margin, self.match_tol, self.upper
        starts = [(p0, z) for z in current]
        if real:   # complex pairs born from real roots inside (p0, p1), thesis Lemma B.2.13
            starts.extend(_births(fn0, parameter, p0, p1, box, options))
        found, ends, through_edges = [], [], []
        for p_start, z in starts:
            follow = _Follow(fn0, parameter, p_start, p1, z, box, options)
            found.extend(follow.crossings)
            if follow.state == "completed":
                ends.append(follow.end[1])
            elif _through_count_edge(follow, upper):
                through_edges.append((-1, follow))    # left the counted strip
        recount = _complex_roots(fn0.with_param(parameter, p1), box, options)
        unmatched = list(recount)
        for w in ends:
            best = min(unmatched, key=lambda u: abs(u - w), default=None)
            if best is not None and abs(best - w) <= match_tol * max(1.0, abs(w)):
                unmatched.remove(best)
            elif _inside(w, box, margin):
                raise NumericalFailure(f"hopf: tracked root {w} at {parameter}={p1} is not among the "
                                       f"roots counted in box {box}; lower the tracker step")
        for w in unmatched:   # entered the box (or was born on the real axis) in (p0, p1)
            back = _Follow(fn0, parameter, p1, p0, w, box, options)
            found.extend(back.crossings)
            if back.state == "completed" and _inside(back.end[1], box, margin):
                raise NumericalFailure(f"hopf: root {back.end[1]} at {parameter}={p0} was missed by the "
                                       f"count in box {box}; lower max_phase_step")
            if _through_count_edge(back, upper):
                through_edges.append((+1, back))      # entered the counted strip
        return _distinct(found), recount, through_edges

    def explained(self, p0, p1, current, n0, depth):
        """:meth:`follow` on (p0, p1), bisected until the change of the unstable count from
        ``n0`` equals the net number of tracked crossings."""
        parameter, options, box, upper = self.parameter, self.options, self.box, self.upper
        found, recount, through_edges = self.follow(p0, p1, current)
        n1 = self.unstable(p1, recount)
        net = sum(1 if wb.real > wa.real else -1 for _, wa, _, wb in found)
        if n1 - n0 == net:
            return found, recount, n1
        edge_net = sum(sign for sign, _ in through_edges)
        if edge_net != 0 and n1 - n0 - net == edge_net:
            # the unexplained change is roots with Re > 0 crossing the strip's lower or upper
            # edge, not the imaginary axis: bisecting only narrows the interval around them
            # and ends in the failure below, so it is raised now
            follow = through_edges[0][1]
            p_edge, w_edge = follow.end
            raise NumericalFailure(
                f"hopf: between {parameter}={p0} and {p1} the roots with Re > 0 in {upper} went from "
                f"{n0} to {n1}, but the tracked crossings explain {net:+d}; roots cross outside box "
                f"{box}: the root {w_edge:.6g} leaves through its {follow.edge} edge with Re ω > 0 "
                f"at {parameter}≈{p_edge:.6g} (move that edge)")
        if depth >= options.max_bisections:
            raise NumericalFailure(
                f"hopf: between {parameter}={p0} and {p1} the roots with Re > 0 in {upper} went from "
                f"{n0} to {n1}, but the tracked crossings explain {net:+d}; roots cross outside box "
                f"{box} (enlarge it) or raise checkpoints")
        mid = 0.5 * (p0 + p1)
        left, middle, n_mid = self.explained(p0, mid, current, n0, depth + 1)
        right, end, n_end = self.explained(mid, p1, middle, n_mid, depth + 1)
        return left + right, end, n_end

    def crossings(self) -> list:
        """(p_left, ω_left, p_right, ω_right) of every crossing over the checkpoint grid."""
        fn0, parameter, options, box, grid = self.fn0, self.parameter, self.options, self.box, self.grid
        current = _complex_roots(fn0.with_param(parameter, self.a), box, options)
        count = self.unstable(self.a, current)
        candidates = []
        for p0, p1 in zip(grid, grid[1:]):
            found, current, count = self.explained(p0, p1, current, count, 0)
            candidates.extend(found)
        return candidates

    def refine(self, candidates) -> list[HopfPoint]:
        """Each crossing refined to a HopfPoint inside (a width of) its bracket, once."""
        fn0, parameter, options = self.fn0, self.parameter, self.options
        points = []
        for pa, wa, pb, wb in candidates:
            t = wa.real / (wa.real - wb.real)
            p_guess = pa + t * (pb - pa)
            xi_guess = wa.imag + t * (wb.imag - wa.imag)
            xi, p, residual, label = _refine_hopf(fn0, parameter, xi_guess, p_guess, options)
            width = pb - pa
            if not (pa - width - 1e-12 * max(1.0, abs(pa)) <= p <= pb + width + 1e-12 * max(1.0, abs(pb))):
                raise NumericalFailure(f"hopf: crossing detected in [{pa}, {pb}] refined to "
                                       f"{parameter}={p} outside it; lower the tracker max_step")
            if any(abs(q.value - p) <= 1e-9 * max(1.0, abs(p)) and abs(q.omega - xi) <= 1e-9 * max(1.0, xi)
                   for q in points):
                continue
            fn = fn0.with_param(parameter, p)
            omega = 1j * xi
            transversality = (-fn.dp(parameter, omega) / fn.df(omega)).real
            tracked = "to_unstable" if wb.real > wa.real else "to_stable"
            point = HopfPoint.from_crossing(parameter, p, xi, transversality, (pa, pb),
                                            nonresonant=_nonresonant(fn, xi, options),
                                            residual=residual, precision=label)
            if point.crossing != tracked:
                raise NumericalFailure(f"hopf: at {parameter}={p} the tracked roots cross {tracked} but "
                                       f"dRe ω/d{parameter} = {transversality:.3g}; the crossing is not transversal")
            points.append(point)
        return points


# ------------------------------------------------------------------------------ mergers

@dataclass(frozen=True)
class MergerOptions:
    """How :func:`merger_points` scans the real axis.

    Parameters
    ----------
    checkpoints : int
        Number of parameter sub-intervals.
    grid : int
        Samples of Δ_ω on the real interval at each checkpoint (critical points of Δ).
    precision : Precision
        Precision of the mpmath polish.
    """

    checkpoints: int = 24
    grid: int = 400
    precision: Precision = Precision(30)

    def __post_init__(self):
        check_int("checkpoints", self.checkpoints, 1, 100_000)
        check_int("grid", self.grid, 8, 10**7)
        if not isinstance(self.precision, Precision):
            raise ValueError(f"precision must be a Precision (DOUBLE for double only); got {self.precision!r}")


def _critical_points(fn, lo, hi, n):
    """Real x in [lo, hi] where Re Δ_ω changes sign, with the value Re Δ(x) and the curvature sign."""
    xs = [lo + (hi - lo) * k / n for k in range(n + 1)]
    ds = [fn.df(x).real for x in xs]
    out = []
    for k in range(n):
        d0, d1 = ds[k], ds[k + 1]
        if d0 == 0 or (d0 < 0) != (d1 < 0):
            x0, x1 = xs[k], xs[k + 1]
            for _ in range(60):   # bisection on Re Δ_ω (no second derivative needed)
                xm = 0.5 * (x0 + x1)
                dm = fn.df(xm).real
                if (dm < 0) == (d0 < 0) and dm != 0:
                    x0 = xm
                else:
                    x1 = xm
            x = 0.5 * (x0 + x1)
            out.append((x, fn.f(x).real, 1 if d1 > d0 else -1))
    return out


def _refine_merger(fn0, parameter, x, p, options: MergerOptions):
    """Solve Δ = Δ_ω = 0 for real (ω, p)."""
    equation = fn0.equation

    def residual(u, v):
        fn = fn0.with_param(parameter, v)
        return fn.f(u).real, fn.df(u).real

    def jacobian(u, v):
        fn = fn0.with_param(parameter, v)
        hx = 1e-6 * max(1.0, abs(u))
        hp = 1e-6 * max(1.0, abs(v))
        d2 = (fn.df(u + hx).real - fn.df(u - hx).real) / (2 * hx)
        dwp = (fn0.with_param(parameter, v + hp).df(u).real
               - fn0.with_param(parameter, v - hp).df(u).real) / (2 * hp)
        return (fn.df(u).real, fn.dp(parameter, u).real), (d2, dwp)

    x, p, status, _ = newton2(residual, jacobian, x, p)
    if status not in ("converged", "stalled"):
        raise NumericalFailure(f"merger: Newton on Δ = Δ_ω = 0 did not converge ({status}) near "
                               f"ω={x}, {parameter}={p}")
    if options.precision.dps is not None and fn0.has_mp:
        precision = options.precision
        with precision.guard():
            def residual_mp(a, b):
                args = _mp_args(fn0, parameter, b)
                return (equation.f_mp(mpmath.mpf(a), *args).real,
                        equation.df_domega_mp(mpmath.mpf(a), *args).real)
            u, v = _polish_2x2_mp(residual_mp, jacobian, x, p, options.precision.dps, 40,
                                  f"merger (ω={x}, {parameter}={p})")
            if abs(float(u) - x) > 1e-6 * max(1.0, abs(x)) or abs(float(v) - p) > 1e-8 * max(1.0, abs(p)):
                raise NumericalFailure(f"merger: double and mp polish differ (ω {x} vs {float(u)}, "
                                       f"{parameter} {p} vs {float(v)})")
            x, p = float(u), float(v)
    return x, p


def merger_points(equation, parameter: str, interval, values: Mapping[str, float] | None = None,
                  real_range=(-5.0, 5.0), options: MergerOptions = MergerOptions()) -> list[MergerPoint]:
    """Parameter values where two real roots of Δ meet (and become a complex pair, or back).

    A merger is a double real root: Δ(ω; p) = Δ_ω(ω; p) = 0 with ω real (thesis Lemma B.2.13,
    (B.40)).  At each checkpoint the critical points of ω ↦ Δ(ω; p) on ``real_range`` are
    found; a merger lies where the value of Δ at a critical point changes sign.  Two real
    roots exist near a critical point x_c exactly when Δ(x_c)·Δ_ωω(x_c) < 0.

    Parameters
    ----------
    equation : CharacteristicEquation
        Must be real on the real axis.
    parameter : str
    interval : (float, float)
    values : mapping, optional
    real_range : (float, float)
        The part of the real ω-axis searched.
    options : MergerOptions

    Returns
    -------
    list of MergerPoint
        ``direction`` is ``"real_to_complex"`` when the two real roots exist below the merger
        value and a complex pair above it, ``"complex_to_real"`` otherwise.
    """
    a, b = _interval(parameter, interval)
    lo, hi = _interval("real_range", real_range)
    fn0 = equation.bind(values)
    fn0.param(parameter)
    probe = fn0.with_param(parameter, a).f(0.5 * (lo + hi) + 0.1234 * (hi - lo))
    if abs(probe.imag) > 1e-10 * max(1.0, abs(probe)):
        raise ValueError(f"equation: merger_points needs Δ real on the real axis; "
                         f"Im Δ = {probe.imag:.3g} at a real ω")
    grid = [a + (b - a) * k / options.checkpoints for k in range(options.checkpoints + 1)]
    spacing = (hi - lo) / options.grid
    previous = _critical_points(fn0.with_param(parameter, a), lo, hi, options.grid)
    found = []
    for p0, p1 in zip(grid, grid[1:]):
        now = _critical_points(fn0.with_param(parameter, p1), lo, hi, options.grid)
        for x0, g0, c0 in previous:
            match = min(now, key=lambda t: abs(t[0] - x0), default=None)
            if match is None or match[2] != c0 or abs(match[0] - x0) > 0.25 * (hi - lo) + spacing:
                continue
            x1, g1, _ = match
            if (g0 < 0) == (g1 < 0):
                continue
            t = g0 / (g0 - g1)
            x, p = _refine_merger(fn0, parameter, x0 + t * (x1 - x0), p0 + t * (p1 - p0), options)
            width = p1 - p0
            if not (p0 - width <= p <= p1 + width):
                raise NumericalFailure(f"merger: detected in [{p0}, {p1}] but refined to {parameter}={p}; "
                                       "raise checkpoints")
            if any(abs(m.value - p) <= 1e-9 * max(1.0, abs(p)) for m in found):
                continue
            direction = "real_to_complex" if g0 * c0 < 0 else "complex_to_real"
            found.append(MergerPoint(parameter=parameter, value=p, omega=x, bracket=(p0, p1),
                                     direction=direction, kind=direction))
        previous = now
    found.sort(key=lambda m: m.value)
    return found
