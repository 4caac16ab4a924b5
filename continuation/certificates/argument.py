"""Number of roots in Re ω > 0 by the argument principle, with error control.

The roots of Δ in the closed right half-plane lie in |ω| < R (a proven bound, below).  The
number of roots in Re ω > 0 is then the winding number of Δ along the boundary of the
rectangle {0 ≤ Re ω ≤ R, |Im ω| ≤ R}, traversed counter-clockwise.

Bound R
    For a retarded quasi-polynomial in delay form D(ω) = p_M0 ω^M + Σ p_mk ω^m e^{−kω},
    |D − p_M0 ω^M| ≤ Σ |p_mk||ω|^m on Re ω ≥ 0, which is < |p_M0||ω|^M for |ω| ≥ R
    (:meth:`QuasiPolynomial.unstable_radius`; Rouché, thesis Theorem B.2.11, as in the proof of
    Lemma B.2.12(iv)).  For general transcendental functions (Airy determinants of the rod
    models) the model supplies ``radius``.

Winding with error control
    The contour is split into segments [z1, z2].  A segment is accepted when
    (a) |Arg(Δ(z2)/Δ(z1))| < π/4 and (b) L·|z2 − z1| < |Δ(z1)|, with L an upper bound of |Δ'|
    on the segment.  (b) keeps Δ(z) for every z on the segment inside the disc of centre Δ(z1)
    and radius < |Δ(z1)|, which lies in an open half-plane not containing 0; hence the change
    of arg Δ along the segment is exactly Arg(Δ(z2)/Δ(z1)) and no winding is missed.  For
    quasi-polynomials L is a proven coefficient bound; for general functions L is estimated
    from |Δ'| at the segment ends and middle times a safety factor (then the count is not a
    proof: use the ball-arithmetic mode, :mod:`continuation.certificates.ball`).
    Failing segments are bisected (the one winding core, :mod:`continuation.roots.winding`,
    with its :class:`~continuation.roots.winding.LipschitzTest`); the total change of argument
    divided by 2π must be within 1e-6 of an integer, else :class:`NumericalFailure`.

Logarithmic mode
    Where |Δ| may be beyond double range on the contour (the rods' Airy determinants at small
    τg, thesis (3.35), (3.60), are differences of products ~ e^{1000} … e^{20000} near the notch
    at ω = 0, although |Δ| itself stayed below e^{64} wherever measured), the model's
    log Δ and Δ'/Δ are followed instead (``log_f``, ``dlog_f``): the change of argument along
    a segment is Im(log Δ(z2) − log Δ(z1)) reduced to (−π, π], and (a), (b) are the same tests
    written as ratios, (b) as L·|z2 − z1| / |Δ(z1)| < 1 with |Δ'(z)|/|Δ(z1)| =
    |Δ'/Δ|(z) · exp(Re log Δ(z) − Re log Δ(z1)).  Neither needs Δ itself.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from continuation.errors import NumericalFailure
from continuation.equation.quasipolynomial import ExponentialPolynomial, QuasiPolynomial
from continuation.records import Certificate
from continuation.roots.winding import (LipschitzTest, LogLipschitzTest, Unresolved, partition,
                                        refine, vectorised, winding_turns)

#: samples per contour edge that a winding starts from (a power of two, so that an edge and
#: its mirror image get conjugate points).  The segment test bisects where the argument
#: moves fast, so the start only has to resolve where it is slow: on the rods' contours a
#: start of 64 per edge is three times what the test needs (it accepts nearly every first
#: segment), and from 16 the rod-gravi atlas of the benchmarks counts the same at every point.
INITIAL_POINTS = 16


@dataclass(frozen=True)
class Winding:
    """Result of :func:`winding_number`: the count and the accepted partition of the contour."""

    count: int
    raw: float
    points: np.ndarray
    values: np.ndarray
    min_abs: float
    proven_lipschitz: bool
    #: log Δ at ``points`` in logarithmic mode (then ``values`` = exp of it, inf where |Δ| is
    #: beyond double range), else None
    log_values: np.ndarray | None = None

    @property
    def log_min_abs(self) -> float:
        """min log|Δ| over the samples (finite even where ``min_abs`` overflows)."""
        if self.log_values is not None:
            return float(np.min(self.log_values.real))
        return math.log(self.min_abs) if self.min_abs > 0 else -math.inf


def rectangle(re0: float, re1: float, im0: float, im1: float) -> np.ndarray:
    """Vertices of a counter-clockwise rectangle, closed (first vertex repeated)."""
    return np.array([re0 + 1j * im0, re1 + 1j * im0, re1 + 1j * im1, re0 + 1j * im1, re0 + 1j * im0])


def _vectorised(func: Callable) -> Callable:
    def failure(x, exc):
        return NumericalFailure(f"the function cannot be evaluated in double precision at "
                                f"ω = {complex(x):.6g} ({type(exc).__name__}: {exc}); "
                                "supply log_f for functions beyond double range")
    return vectorised(func, on_failure=failure)


def winding_number(f: Callable, vertices: np.ndarray, *, df: Callable | None = None,
                   lipschitz: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
                   initial_points: int = INITIAL_POINTS, max_points: int = 200_000,
                   what: str = "Δ", log_f: Callable | None = None,
                   dlog_f: Callable | None = None,
                   log_f_and_dlog: Callable | None = None, mirror: bool = False) -> Winding:
    """Winding number of ``f`` around 0 along the closed polygon ``vertices``.

    The partition is refined by the one winding core (:func:`continuation.roots.winding.refine`)
    with the Lipschitz segment test (module docstring).

    Parameters
    ----------
    f : callable or None
        ω ↦ Δ(ω), vectorised or scalar (unused, may be None, when ``log_f`` is given).
    vertices : ndarray of complex
        Closed polygon (last vertex equal to the first), counter-clockwise for a positive
        count of enclosed zeros.
    df : callable, optional
        Δ'(ω); used for a (non-proven) Lipschitz estimate when ``lipschitz`` is None.
    lipschitz : callable, optional
        ``lipschitz(z1, z2) -> L`` with |Δ'| ≤ L on each segment [z1, z2] (proven bound).
    initial_points, max_points : int
        Samples per edge to start with; cap on the total before giving up.
    log_f, dlog_f : callable, optional
        ω ↦ log Δ(ω) (any branch) and ω ↦ Δ'(ω)/Δ(ω): logarithmic mode (module docstring),
        for Δ beyond double range.  ``dlog_f`` takes the place of ``df``; ``lipschitz`` still
        bounds |Δ'| itself.
    log_f_and_dlog : callable, optional
        ``z -> (log Δ(z), Δ'/Δ(z))`` on an array of points at once (the same functions as
        ``log_f``, ``dlog_f``, both required with it, which then serve as its scalar forms):
        each sample is one call for the whole batch of a refinement round.
    mirror : bool
        Δ(ω̄) = conj Δ(ω) (the equation's declared ``conjugate_symmetric``): with
        ``log_f_and_dlog``, points below the real axis take the conjugates of their mirror
        images' values instead of being evaluated.

    Raises
    ------
    NumericalFailure
        When the partition cannot be refined to meet both criteria (a zero on or very near
        the contour), or the count is not within 1e-6 of an integer.
    """
    if initial_points < 2:
        raise ValueError(f"initial_points must be >= 2; got {initial_points}")
    if log_f is not None:
        test = LogLipschitzTest(_vectorised(log_f),
                                dlog_f=_vectorised(dlog_f) if dlog_f is not None else None,
                                lipschitz=lipschitz, what=f"log|{what}|",
                                log_f_and_dlog=log_f_and_dlog,
                                mirror=mirror and log_f_and_dlog is not None)
    elif f is None:
        raise ValueError("f: give the characteristic function (or log_f for logarithmic mode)")
    else:
        test = LipschitzTest(_vectorised(f), df=_vectorised(df) if df is not None else None,
                             lipschitz=lipschitz, what=f"|{what}|")
    part = _refine(partition(vertices, initial_points), test, max_points)
    count, raw = _integer(part, test.what)
    samples = np.array(part.samples, dtype=complex)
    points = np.array(part.points, dtype=complex)
    if log_f is None:
        return Winding(count, raw, points, samples, float(np.min(np.abs(samples))),
                       lipschitz is not None)
    logs = samples
    with np.errstate(over="ignore"):
        values = np.exp(logs)
    min_log = float(np.min(logs.real))
    min_abs = math.exp(min_log) if min_log < 709.7 else math.inf   # beyond double range
    return Winding(count, raw, points, values, min_abs, lipschitz is not None, logs)


def _refine(z, test, max_points: int = 200_000):
    try:
        return refine(z, test, max_points=max_points)
    except Unresolved as why:
        tail = ("a root is on or next to the contour — move the parameter or raise max_points"
                if why.reason == "max_points" else
                "refinement did not converge — a root is on or next to the contour")
        raise NumericalFailure(f"argument principle: the function nearly vanishes on the contour "
                               f"near ω = {why.z:.8g} ({test.what} = {why.size:.4g}); {tail}") from None


def _integer(part, what: str) -> tuple[int, float]:
    try:
        return winding_turns(part.total, 1e-6)
    except ValueError:
        raise NumericalFailure(f"winding of {what} = {part.total / (2 * math.pi):.9f} is not an "
                               "integer") from None


def log_route(fn) -> dict:
    """``{"log_f": ..., "dlog_f": ...}`` for :func:`winding_number` when ``fn`` (a
    BoundCharacteristic) has the model's log Δ, else ``{}`` (Δ itself is followed).

    When the model's ``log_f`` has an array form (``log_f.many(omegas, *params) -> (log Δ,
    Δ'/Δ)``, the rods' vectorised Airy determinants) it is passed as ``log_f_and_dlog``; that
    form remembers its values, so the windings of one certificate that share edges (the
    notch of :func:`continuation.certificates.certify.notched_contour` at R and at 2R)
    evaluate them once."""
    if getattr(fn, "has_log", False):
        route = {"log_f": fn.log_f, "dlog_f": fn.dlog_f}
        many = getattr(fn.equation.log_f, "many", None)
        if many is not None:
            route["log_f_and_dlog"] = _RememberedPairs(many, fn.args)
            route["mirror"] = bool(fn.equation.conjugate_symmetric)
        return route
    return {}


class _RememberedPairs:
    """``z -> (log Δ(z), Δ'/Δ(z))`` on arrays through the model's ``many(z, *args)``, each
    point evaluated once however often it is asked for (for one bound function: the values
    depend on ω alone)."""

    def __init__(self, many: Callable, args: tuple):
        self.many, self.args = many, args
        self.values: dict = {}

    def __call__(self, z):
        z = np.asarray(z, dtype=complex)
        keys = z.tolist()
        values = self.values
        fresh = [w for w in dict.fromkeys(keys) if w not in values]
        if fresh:
            logs, slopes = self.many(np.array(fresh, dtype=complex), *self.args)
            values.update(zip(fresh, zip(np.asarray(logs).tolist(), np.asarray(slopes).tolist())))
        pairs = [values[w] for w in keys]
        return (np.array([p[0] for p in pairs], dtype=complex),
                np.array([p[1] for p in pairs], dtype=complex))


def quasi_lipschitz(quasi: QuasiPolynomial) -> Callable:
    """Proven |D'| bound on segments in Re ω ≥ 0 for the delay form of ``quasi``."""
    def bound(z1, z2):
        r = np.maximum(np.abs(z1), np.abs(z2))
        return quasi.derivative_bound(r) * (1 + 1e-12)
    return bound


def _check_same_function(fn, quasi) -> None:
    """``fn`` must equal c·e^{sω}·quasi for a constant c ≠ 0 and an integer s (a real s for
    an :class:`ExponentialPolynomial`)."""
    if isinstance(quasi, ExponentialPolynomial):
        x = np.array([0.3, 0.5])
        r = np.array([fn.f(complex(w)) for w in x]) / quasi.delay_form(x)
        shift = math.log(abs(r[1] / r[0])) / (x[1] - x[0]) if np.all(r != 0) else 0.0
        points = np.array([0.31 + 0.17j, 0.77 - 0.45j, 0.12 + 1.3j])
        scaled = np.array([fn.f(complex(w)) for w in points]) / quasi.delay_form(points) \
            * np.exp(-shift * points)
        if np.allclose(scaled, scaled[0], rtol=1e-8, atol=0) and scaled[0] != 0:
            return
        raise ValueError("quasi: the exponential polynomial given does not match the characteristic "
                         "function (ratio not c·e^{sω}); pass the one of this function")
    points = np.array([0.31 + 0.17j, 0.77 - 0.45j, 0.12 + 1.3j])
    ratio = np.array([fn.f(complex(w)) for w in points]) / quasi.evaluate(points)
    for s in range(-quasi.N - 2, quasi.N + 3):
        scaled = ratio * np.exp(-s * points)
        if np.allclose(scaled, scaled[0], rtol=1e-8, atol=0) and scaled[0] != 0:
            return
    raise ValueError("quasi: the quasi-polynomial given does not match the characteristic "
                     "function (ratio not c·e^{sω}); pass the quasi-polynomial of this function")


def count_unstable(fn=None, *, radius: float | None = None, quasi: QuasiPolynomial | None = None,
                   exact: bool = False, f_acb: Callable | None = None,
                   initial_points: int = INITIAL_POINTS) -> Certificate:
    """Number of roots with Re ω > 0, by the argument principle (thesis Theorem B.2.11).

    Parameters
    ----------
    fn : BoundCharacteristic or QuasiPolynomial, optional
        The characteristic function (with ``f`` and ``df``).  May be omitted when ``quasi`` is
        given.
    radius : float, optional
        Proven bound: no root with Re ω ≥ 0 has |ω| ≥ radius.  Required for non-quasi
        functions; for quasi-polynomials it is computed from the coefficients.
    quasi : QuasiPolynomial or ExponentialPolynomial, optional
        The same function as a retarded quasi-polynomial (checked against ``fn`` up to a
        factor c·e^{sω}); gives the radius and a proven derivative bound.  An
        :class:`ExponentialPolynomial` has any non-negative real delays: the radius follows
        from |P| > Σ|Q_k| on Re ω ≥ 0.
    exact : bool
        Re-run the count in python-flint ball arithmetic (a proof); see
        :mod:`continuation.certificates.ball`.
    f_acb : callable, optional
        ``f_acb(acb) -> acb`` ball evaluator of Δ for ``exact=True`` with a non-quasi function.

    Returns
    -------
    Certificate
        ``method`` is "argument-principle" (or "argument-principle-ball"); ``proof`` is True
        for ball arithmetic, and for double precision with a quasi-polynomial (proven radius
        and derivative bound; rounding errors are far below the accepted margins, which the
        evidence reports as ``min_abs``).
    """
    if isinstance(fn, (QuasiPolynomial, ExponentialPolynomial)):
        quasi, fn = fn, None
    if fn is None and quasi is None:
        raise ValueError("fn: give a characteristic function or quasi=QuasiPolynomial")
    if quasi is not None:
        if fn is not None:
            _check_same_function(fn, quasi)
        # a larger user radius is harmless; a smaller one is not trusted
        bound = max(quasi.unstable_radius(), float(radius or 0.0))
        f, df, lip = quasi.delay_form, quasi.delay_form_derivative, quasi_lipschitz(quasi)
        what = "D"
    else:
        if radius is None or not (radius > 0 and math.isfinite(radius)):
            raise ValueError(f"radius must be a finite number > 0 for a non-quasi-polynomial "
                             f"function (the model's bound on unstable roots); got {radius}")
        bound = float(radius)
        f, df, lip = fn.f, fn.df, None
        what = "Δ"
    box = rectangle(0.0, bound, -bound, bound)
    logs = log_route(fn) if quasi is None else {}
    wind = winding_number(f, box, df=df, lipschitz=lip, initial_points=initial_points, what=what,
                          **logs)
    if wind.count < 0:
        raise NumericalFailure(f"argument principle gave a negative count {wind.count}")
    evidence = {"contour": "rectangle 0 ≤ Re ω ≤ R, |Im ω| ≤ R", "radius": bound,
                "radius_source": "coefficients (Rouché)" if quasi is not None else "supplied",
                "winding": wind.raw, "segments": len(wind.points) - 1,
                "min_abs": wind.min_abs, "lipschitz": "proven" if wind.proven_lipschitz else "sampled"}
    if logs:
        evidence["log_min_abs"] = wind.log_min_abs
        evidence["evaluation"] = "log Δ (model's log_f)"
    if exact:
        from continuation.certificates.ball import ball_winding
        count, detail = ball_winding(box, quasi=quasi, f_acb=f_acb, start=wind.points)
        if count != wind.count:
            raise NumericalFailure(f"ball arithmetic count {count} differs from the double "
                                   f"precision count {wind.count}")
        evidence["ball"] = detail
        # with a supplied radius the proof is conditional on that bound (see evidence)
        return Certificate(count, "argument-principle-ball", True, evidence)
    return Certificate(wind.count, "argument-principle", quasi is not None, evidence)


def log_arg_change(vertices: np.ndarray, *, log_f: Callable, dlog_f: Callable,
                   log_f_and_dlog: Callable | None = None, initial_points: int = INITIAL_POINTS,
                   max_points: int = 200_000, what: str = "Δ",
                   mirror: bool = False) -> tuple[float, np.ndarray]:
    """The change of arg Δ along the *open* polyline ``vertices`` (logarithmic mode, the
    segment test of :func:`winding_number`, ``mirror`` as there: a polyline symmetric about
    the real axis is then evaluated on its upper half), and the accepted partition.

    For a contour made of pieces some of which are followed by other means (a closed form,
    e.g. :mod:`continuation.certificates.singular`)."""
    test = LogLipschitzTest(_vectorised(log_f), dlog_f=_vectorised(dlog_f), lipschitz=None,
                            what=f"log|{what}|", log_f_and_dlog=log_f_and_dlog,
                            mirror=mirror and log_f_and_dlog is not None)
    part = _refine(partition(vertices, initial_points), test, max_points)
    return float(part.total), np.array(part.points, dtype=complex)
