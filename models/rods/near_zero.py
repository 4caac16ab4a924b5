"""The rods' root families at essential singularities of their Airy determinants.

Both determinants F(a, b, c) of :mod:`models.rods.evaluate` are entire in (a, b, c) for a ≠ 0
but carry the factor e^{b/(2a)}: they have an essential singularity wherever b/a is infinite,
and roots accumulate there (a singular perturbation of a Θ'' + b Θ' + c (1 − s) Θ = 0 as
a/b → 0).

- rod-gravi (3.35), a = 1: b = β μ τ2 e^{−ω̂}/(ω̂(ω̂ + τ1)) is infinite at ω̂ = 0 and ω̂ = −τ1.
  The *near-zero family* accumulates at ω̂ = 0; its top members are unstable at small τg.
- rod-pg (3.60): a(ω̂) = ω̂ + η (τr/τg) e^{−ω̂ τ̄r/τr}/(ω̂ τ̄m/τr + 1) is the proprioceptive
  factor, whose zeros are the roots of the microgravity equation (3.47) (rod-micro, q = 0);
  b is finite at ω̂ = 0 (c = ω̂ y vanishes there, which F tolerates).  The family accumulates
  at each zero of a(ω̂), so below the microgravity critical growth time τg* ≈ 3.52 h, where a
  zero of a has Re ω̂ > 0, infinitely many roots of (3.60) are unstable.
- rod-micro is the quasi-polynomial (3.47) itself: no essential singularity, no such family.

:func:`pg_singular_points` lists the singular points of (3.60) that contours must avoid (the
model's ``singular_points``).
"""
from __future__ import annotations

import functools
import math

from continuation.equation.characteristic import CharacteristicEquation
from continuation.roots.box import RootOptions, roots_in_box
from continuation.roots.precision import DOUBLE


def _proprioceptive(omega, eta_gamma, rrp, rmp):
    """(ω(rmp ω + 1) + ηγ e^{−rrp ω}, its ω-derivative): a(ω) times (rmp ω + 1)."""
    import cmath
    e = eta_gamma * cmath.exp(-rrp * omega)
    return omega * (rmp * omega + 1.0) + e, 2.0 * rmp * omega + 1.0 - rrp * e


@functools.lru_cache(maxsize=256)
def proprioceptive_zeros(tau_g: float, tau_r: float, tau_rp: float, tau_mp: float,
                         eta: float, re_min: float = -1.0) -> tuple[complex, ...]:
    """Zeros ω̂ of a(ω̂) of (3.59) with Re ω̂ ≥ ``re_min`` (τs = τr), conjugates included.

    a(ω̂)(ω̂ τ̄m/τr + 1) = ω̂(ω̂ τ̄m/τr + 1) + η (τr/τg) e^{−ω̂ τ̄r/τr} is the microgravity
    characteristic function (3.47).  On Re ω̂ ≥ re_min its exponential term is at most
    A = η (τr/τg) e^{−re_min τ̄r/τr}, so a zero has |ω̂|(|ω̂| τ̄m/τr − 1) ≤ A, which bounds the
    box searched (all zeros in it are found by :func:`continuation.roots.box.roots_in_box`).
    """
    if eta == 0:
        return ()
    eta_gamma = eta * tau_r / tau_g
    rrp, rmp = tau_rp / tau_r, tau_mp / tau_r
    bound = eta_gamma * math.exp(-re_min * rrp)
    if rmp > 0:
        radius = (1.0 + math.sqrt(1.0 + 4.0 * rmp * bound)) / (2.0 * rmp)
    else:
        radius = bound
    radius = 1.05 * radius + 0.1
    equation = CharacteristicEquation(
        name="proprioceptive factor of (3.59)", parameters=(), values={},
        f=lambda w: _proprioceptive(complex(w), eta_gamma, rrp, rmp)[0],
        df_domega=lambda w: _proprioceptive(complex(w), eta_gamma, rrp, rmp)[1])
    # a box edge on the real axis would halve real zeros: the box is shifted off it
    box = (re_min, radius, -radius - 0.0137, radius + 0.0113)
    return tuple(r.omega for r in roots_in_box(equation.bind(), box).roots
                 for _ in range(r.multiplicity))


def pg_singular_points(ell_over_ell_c, tau_g, tau_r, tau_m, tau_rp, tau_mp, beta, eta, *rest):
    """Singular points of (3.60) in ω̂: ω̂ = 0 (where the Airy form has c = 0), the poles of b
    and a (ω̂ = −τr/τm, −τr/τ̄m) and the zeros of a(ω̂) with Re ω̂ ≥ −1 (essential
    singularities, where roots accumulate)."""
    poles = (0.0, -tau_r / tau_m) + ((-tau_r / tau_mp,) if tau_mp > 0 else ())
    return poles + proprioceptive_zeros(float(tau_g), float(tau_r), float(tau_rp),
                                        float(tau_mp), float(eta))


# ---------------------------------------------------------------------------------------------
# the family's stability boundary


def family_window(equation, fn) -> tuple[float, float, float, float]:
    """The box (re0, re1, im0, im1) of ω̂ where the top members of the family lie.

    rod-gravi: below the flutter pair (Im ω̂ ≈ 0.8) and above the dense tail,
    0.15 ≤ Im ω̂ ≤ 0.7 (measured: the rightmost member has Im ω̂ 0.16-0.57 for
    ℓ/ℓc 0.3-0.97, τg 2-6 h).  rod-pg: right of and below the zero s of a(ω̂) in the upper
    half-plane, Re s + 0.012 ≤ Re ω̂ ≤ Re s + 0.05, Im s − 0.05 ≤ Im ω̂ ≤ Im s (measured: the
    rightmost members at τg 3.6-4 h lie there, 0.02-0.04 from s; closer to s they are too
    dense to separate).  NumericalFailure for rod-pg where a(ω̂) has no such zero (large τg).
    """
    if equation.name.startswith("rod-pg"):
        tops = [z for z in fn.singular_points() if z.imag > 0.05]
        if not tops:
            from continuation.errors import NumericalFailure
            raise NumericalFailure(f"{equation.name}: a(ω̂) has no zero with Im ω̂ > 0.05 at "
                                   f"{fn.values}: no window of the family there")
        s = max(tops, key=lambda z: z.real)
        return (s.real + 0.0123, s.real + 0.05, s.imag - 0.05, s.imag - 0.0011)
    return (-0.15, 0.5, 0.15, 0.7)


#: the window's searches polish in double precision, without the mpmath confirmation of
#: each zero (90-95 % of their cost): in the window, |ω̂| ≥ 0.15 from the singularity, the
#: double-precision determinant gives the zeros that mpmath confirms to 1e-14 (measured for
#: rod-gravi ℓ/ℓc 0.3-0.97, τg 1-8.5 h, and rod-pg τg 3.6-4.2 h); the zeros found are only
#: starting guesses of the Hopf solver and signs of Re ω̂ at a 2 % margin in τg
WINDOW_OPTIONS = RootOptions(precision=DOUBLE)


def _family_roots(equation, fn) -> list[complex]:
    """Every zero in :func:`family_window` (winding count and Newton in double precision)."""
    return list(roots_in_box(fn, family_window(equation, fn), WINDOW_OPTIONS).omegas)


def _unstable_roots(equation, fn) -> list[complex]:
    """The zeros in :func:`family_window` with Re ω̂ > 0: those of its right part alone.

    The window reaches left into the family's dense members; a question about unstable
    members needs only the box's part right of the imaginary axis, where there are few or no
    zeros to count and polish (a fifth to a half of the window's cost, measured on the
    stable-region witnesses and envelope checks of Figs. 3.7a and 3.7c)."""
    re0, re1, im0, im1 = family_window(equation, fn)
    if re1 <= 0:
        return []
    box = (max(re0, 0.0), re1, im0, im1)
    return [w for w in roots_in_box(fn, box, WINDOW_OPTIONS).omegas if w.real > 0]


def unstable_member(equation, fn) -> complex | None:
    """The rightmost root in :func:`family_window` when it has Re ω̂ > 0, else None (a
    witness of instability; None says nothing about stability)."""
    return max(_unstable_roots(equation, fn), key=lambda w: w.real, default=None)


#: rounds of tracing the members found unstable above the envelope (rod-pg at ℓ = 0.3 ℓc needs
#: a few: each round's new member lies a little higher, 3.85, 3.92, 4.02 h, ...)
ROUNDS = 4


class NearZeroCurves(list):
    """The family's curves; ``unresolved`` names the members still unstable above their
    envelope after the last round (empty: the envelope passed every check)."""

    unresolved: tuple = ()

    @property
    def complete(self) -> bool:
        return not self.unresolved


def near_zero_boundary(equation, x: tuple[str, float, float], y: tuple[str, float, float],
                       values=None, *, x0: float | None = None, scan: int = 7,
                       scan_range: tuple[float, float] | None = None, members: int = 4,
                       checks: int = 5, options=None):
    """Hopf curves of the family's top members in the plane x × y (e.g. ℓ/ℓc × τg).

    At ``x0`` (default: the middle of the x range) the free parameter y is scanned at
    ``scan`` values (over ``scan_range``, default the y range: small τg, where the window
    holds many roots, is the costly end); where the rightmost root in :func:`family_window` changes the sign of
    its real part, the crossing is refined (:func:`continuation.boundaries.start.find_start`)
    and, from the roots of the window there, the crossings of up to ``members`` − 1 further
    members.  Each is traced by the engine's pseudo-arclength tracer
    (:func:`continuation.boundaries.tracer.trace_boundary`).  The family is stable above the
    upper envelope of the curves in y (for y = τg: larger growth times) — see
    :func:`envelope`.  The envelope is then checked at ``checks`` values of x: 2 % above it
    every root in the window must have Re ω̂ < 0; a member found unstable there is traced
    too (from its own crossing at that x), and the check repeated, ROUNDS times at most.

    Returns
    -------
    NearZeroCurves
        A list of distinct BoundaryCurve, first the one of the rightmost member at ``x0``;
        ``unresolved`` says where a member is still unstable above their envelope after
        ROUNDS rounds (the envelope is then too low there).

    Raises
    ------
    NumericalFailure
        When no member of the family crosses Re ω̂ = 0 in the y range at ``x0``.
    """
    import numpy as np
    from continuation.boundaries.problem import BoundaryOptions, BoundaryProblem
    from continuation.boundaries.start import find_start
    from continuation.boundaries.tracer import trace_boundary
    from continuation.errors import NumericalFailure
    problem = BoundaryProblem(equation, x=x, y=y, values=dict(values or {}))
    x0 = 0.5 * (problem.x.lo + problem.x.hi) if x0 is None else float(x0)
    options = options or BoundaryOptions(step=0.05, max_step=0.1, on_failure="stop")
    lo, hi = (problem.y.lo, problem.y.hi) if scan_range is None else map(float, scan_range)
    ys = np.geomspace(lo, hi, scan) if lo > 0 else np.linspace(lo, hi, scan)
    rightmost = []
    for v in ys:
        try:
            found = _family_roots(equation, problem.bind(x0, float(v)))
        except NumericalFailure:
            found = []
        rightmost.append(max(found, key=lambda w: w.real) if found else None)
    starts = []
    for k in range(scan - 1):
        a, b = rightmost[k], rightmost[k + 1]
        if a is None or b is None or (a.real > 0) == (b.real > 0):
            continue
        t = a.real / (a.real - b.real)
        guess = (abs(a.imag + t * (b.imag - a.imag)), ys[k] + t * (ys[k + 1] - ys[k]))
        try:
            starts.append(find_start(problem, x=x0, guess=guess))
        except NumericalFailure:
            continue
        break
    if not starts:
        raise NumericalFailure(f"{equation.name}: no member of the root family crosses Re ω̂ = 0 "
                               f"for {problem.y.name} in [{problem.y.lo:g}, {problem.y.hi:g}] at "
                               f"{problem.x.name} = {x0:g}")
    first = starts[0]
    others = sorted(_family_roots(equation, problem.bind(first.x, first.y)),
                    key=lambda w: -w.real)
    for w in others:
        if len(starts) >= members:
            break
        if abs(w.imag - first.xi) < 1e-3 or w.real < -0.1:
            continue
        try:
            start = find_start(problem, x=x0, guess=(w.imag, first.y))
        except NumericalFailure:
            continue
        if all(abs(start.xi - s.xi) > 1e-4 for s in starts):
            starts.append(start)
    curves = [trace_boundary(problem, s, options) for s in starts]
    checked = {}
    for attempt in range(ROUNDS + 1):
        missed = _unstable_above(equation, problem, curves, checks, checked)
        if not missed:
            break
        if attempt == ROUNDS:
            # the curves must not read as the whole boundary: say where they fall short
            out = NearZeroCurves(curves)
            out.unresolved = tuple(
                f"a member of the root family, ω̂ = {w:.6g}, is unstable at {problem.x.name} = "
                f"{x_value:g}, {problem.y.name} = {y_value:g}, above the envelope of the curves "
                f"traced (its crossing not traced after {ROUNDS} rounds)" for x_value, y_value, w in missed)
            return out
        for x_value, y_value, w in missed:
            try:
                start = find_start(problem, x=x_value, guess=(w.imag, y_value))
            except NumericalFailure:
                continue
            curves.append(trace_boundary(problem, start, options))
    return NearZeroCurves(curves)


def _unstable_above(equation, problem, curves, checks: int, checked: dict) -> list:
    """(x, y, root) where a family root has Re ω̂ > 0 at 1.02 × the envelope's y.

    ``checked`` maps (x, y) to the unstable roots found there: a point of an earlier round
    whose envelope value no newly traced curve raised is not searched again."""
    import numpy as np
    from continuation.errors import NumericalFailure
    if checks < 1:
        return []
    xs = np.linspace(problem.x.lo, problem.x.hi, checks)
    ys = envelope(curves, xs)
    missed = []
    for x_value, y_value in zip(xs, ys):
        if not np.isfinite(y_value) or 1.02 * y_value > problem.y.hi:
            continue
        key = (float(x_value), 1.02 * float(y_value))
        if key not in checked:
            try:
                checked[key] = _unstable_roots(equation, problem.bind(*key))
            except NumericalFailure:
                continue
        bad = checked[key]
        if bad:
            missed.append((float(x_value), 1.02 * float(y_value), max(bad, key=lambda w: w.real)))
    return missed


def envelope(curves, x_values):
    """The upper envelope max over ``curves`` of y at each x (NaN where no curve reaches x):
    for y = τg the growth time below which the family has an unstable member."""
    import numpy as np
    out = np.full(len(x_values), np.nan)
    for c in curves:
        order = np.argsort(c.x)
        cx, cy = c.x[order], c.y[order]
        inside = (x_values >= cx[0]) & (x_values <= cx[-1])
        y = np.interp(x_values, cx, cy)
        out = np.where(inside, np.fmax(out, y), out)
    return out


def extra_boundaries(model, equation, x, y, values=None) -> list[tuple[str, list, str]]:
    """``[(kind, curves, note)]`` for ``motility boundary``: the family's curves, kind
    ``"near_zero"`` (an empty list and the reason when no member crosses in the box)."""
    from continuation.errors import NumericalFailure
    where = ("accumulates at ω̂ = 0" if model.name == "rod-gravi" else
             "accumulates at the zeros of a(ω̂), the microgravity equation (3.47)")
    try:
        curves = near_zero_boundary(equation, x, y, values)
    except NumericalFailure as exc:
        return [("near_zero", [], f"root family that {where}: {exc}")]
    note = f"Hopf curves of the top members of the root family that {where}"
    if curves.unresolved:
        note += "; incomplete: " + "; ".join(curves.unresolved)
    return [("near_zero", curves, note)]


#: rod-gravi: Hopf curves with every ξ below this are the family's (the flutter pair has
#: ξ ≈ 0.86 at ℓ*; the family's top members ξ ≤ 0.57 where measured, τg 1-12 h)
GRAVI_FAMILY_XI_MAX = 0.7


def curve_kind(model, equation, curve, values=None) -> str:
    """``"near_zero"`` for a Hopf curve of a member of the root family, else ``"flutter"``.

    rod-gravi: ξ < GRAVI_FAMILY_XI_MAX all along.  rod-pg: ξ within 0.06 of Im s, s the zero
    of a(ω̂) in the upper half-plane at the curve's first point (the members lie 0.02-0.04
    from s)."""
    import numpy as np
    if model.name == "rod-pg":
        point = {curve.x_name: float(curve.x[0]), curve.y_name: float(curve.y[0])}
        fn = equation.bind(dict(values or {}), **point)
        tops = [z.imag for z in fn.singular_points() if z.imag > 0.05]
        near = tops and min(abs(curve.xi[0] - t) for t in tops) < 0.06
        return "near_zero" if near else "flutter"
    return "near_zero" if float(np.max(curve.xi)) < GRAVI_FAMILY_XI_MAX else "flutter"


# ---------------------------------------------------------------------------------------------
# the tail of rod-gravi's family: an estimate (not a proof) of how many members are unstable


def gravi_family_law(fn) -> dict:
    """The asymptotic law of rod-gravi's family near ω̂ = 0 (an estimate, not a bound).

    F depends on ω̂ only through b = K e^{−ω̂}/(ω̂(ω̂ + τ1)), K = β μ τ2 (3.29); for large b the
    zeros b_n of F(1, b, y) have e^{−b_n} ≈ −b_n³/y, so Im b_n ≈ 2πn and the members lie at
    Im ω̂_n ≈ K/(2π n τ1) with

        Re ω̂_n ≈ (Im ω̂_n)² (2 − L_n/κ),   L_n = 3 ln(κ/Im ω̂_n) − ln y,   κ = β (ℓ/r) τr/τg.

    Members are unstable from the top down to Im ω̂* = κ exp(−(2κ + ln y)/3), where the
    bracket changes sign.  Returns ``kappa``, ``K``, ``y``, ``im_star`` and the function
    ``members_between(im_lo, im_hi)`` ≈ K/(2π τ1) (1/im_lo − 1/im_hi) (per half-plane).
    """
    from models.rods.greenhill import alpha0
    from models.rods.parameters import critical_length
    p = fn.values
    ell = p["ell_over_ell_c"] * critical_length(p["E"], p["r"], p["rho"], p["g"])
    mu = ell / p["r"]
    tau1 = p["tau_r"] / p["tau_m"]
    K = p["beta"] * mu * p["tau_r"] ** 2 / (p["tau_g"] * p["tau_m"])
    kappa = p["beta"] * mu * p["tau_r"] / p["tau_g"]
    y = alpha0() * p["ell_over_ell_c"] ** 3
    im_star = kappa * math.exp(-(2 * kappa + math.log(y)) / 3)

    def members_between(im_lo: float, im_hi: float) -> float:
        return K / (2 * math.pi * tau1) * (1.0 / im_lo - 1.0 / im_hi)

    return {"kappa": kappa, "K": K, "y": y, "im_star": im_star, "members_between": members_between}
