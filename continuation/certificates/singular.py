"""Root counts that are proofs for Δ with an essential singularity on the imaginary axis.

The rods' Airy determinants (thesis (3.35), (3.60)) are singular at ω = 0, where a family of
roots can accumulate, and no bound on their roots follows from coefficients.  A model that can
prove three facts supplies them as a :class:`SingularProofs` object (the equation's
``proofs`` hook); the count is then the winding number, around the rectangle
[0, R] × [−R, R] with the square [0, δ] × [−δ, δ] cut out, of a *reduced* function D that
has the same zeros as Δ there:

- ``notch()``: no root of Δ in the square (with ``delta`` = δ);
- ``radius()``: no root with Re ω ≥ 0 outside |ω| < R (with ``radius`` = R);
- ``preconditions()``: what makes the zeros of D and Δ the same inside the contour (e.g. a
  certified count of the zeros of a factor);
- optionally ``ball_refusal()``: why the ball-arithmetic winding would take too long here
  (None when it is attempted); the count is then returned in double precision, not proven;
- optionally ``axis_family()``: a piece of the imaginary axis along which the model follows
  D itself with a proven enclosure of its change of arg (None where the winding passes
  everything), for a root family too dense to wind past;
- D itself: ``log_d`` and ``dlog_d`` (double precision, logarithmic mode of the winding;
  optionally ``log_d_and_dlog_many``, both on an array) and ``d_acb`` (an enclosure of D over
  a ball, for the ball-arithmetic winding).

Each claim raises :class:`NumericalFailure` with the reason when it is not proven; the caller
(:func:`continuation.certificates.certify.certify`) then falls back to a count that says it is
a lower bound.
"""
from __future__ import annotations

import math
from typing import Any, Protocol

from continuation.errors import CertificateDisagreement, NumericalFailure
from continuation.records import Certificate
from continuation.roots.winding import winding_turns


class SingularProofs(Protocol):
    """What :func:`proven_count` asks of a model (see the module docstring)."""

    def notch(self) -> Any: ...

    def radius(self) -> Any: ...

    def preconditions(self) -> dict: ...

    def log_d(self, omega: complex) -> complex: ...

    def dlog_d(self, omega: complex) -> complex: ...

    def d_acb(self, omega): ...


def proven_count(fn, proofs: SingularProofs, *, exact: bool = False) -> Certificate:
    """Number of roots of ``fn`` with Re ω > 0 from the model's proven facts.

    With ``exact`` the winding of D is taken in ball arithmetic (python-flint) and checked
    against the double-precision one: the count is then a proof (``proof=True``).  Without it
    the notch and the radius are still proven, but the winding is not (rounding and the
    sampled segment test are not enclosed): ``proof=False`` with that reason.

    Raises
    ------
    NumericalFailure
        When a claim is not proven (the message says which and why) or a winding fails.
    CertificateDisagreement
        When ball and double precision give different counts.
    """
    from continuation.certificates.argument import winding_number
    from continuation.certificates.certify import notched_contour
    notch = proofs.notch()
    radius = proofs.radius()
    pre = proofs.preconditions()
    if not notch.delta < radius.radius:
        raise NumericalFailure(f"{fn.equation.name}: the proven notch {notch.delta:g} is not "
                               f"inside the proven radius {radius.radius:g}")
    contour = notched_contour(radius.radius, notch.delta, (0j,))
    many = getattr(proofs, "log_d_and_dlog_many", None)
    axis = getattr(proofs, "axis_family", lambda: None)()
    if axis is not None:
        return _count_with_axis_family(fn, proofs, notch, radius, pre, axis, exact)
    wind = winding_number(None, contour, log_f=proofs.log_d, dlog_f=proofs.dlog_d, what="D",
                          log_f_and_dlog=many,
                          mirror=bool(getattr(proofs, "conjugate_symmetric", False)))
    if wind.count < 0:
        raise NumericalFailure(f"{fn.equation.name}: the winding of D is negative ({wind.count})")
    evidence = {"contour": f"[0, R] x [-R, R] without [0, δ] x [-δ, δ], R = {radius.radius:.6g}, "
                           f"δ = {notch.delta:.6g}",
                "function": "reduced determinant D = Δ e^{-b/(2a)}/a (same zeros inside the contour)",
                "radius": radius.radius, "radius_proof": radius.evidence(),
                "notch": notch.delta, "notch_proof": notch.evidence(),
                "preconditions": pre, "winding": wind.raw, "segments": len(wind.points) - 1,
                "log_min_abs": wind.log_min_abs, "notch_proven_empty": True,
                "count_is_lower_bound": False}
    refusal = getattr(proofs, "ball_refusal", lambda: None)() if exact else None
    if not exact or refusal:
        evidence["not_proven"] = ("the winding is taken in double precision (rounding and the "
                                  "segment test are not enclosed); the exact count proves it"
                                  if not exact else f"ball winding not attempted: {refusal}")
        return Certificate(wind.count, "argument-principle (reduced determinant, proven notch "
                                       "and radius)", False, evidence)
    from continuation.certificates.ball import ball_winding
    count, detail = ball_winding(contour, f_acb=proofs.d_acb, start=wind.points)
    if count != wind.count:
        raise CertificateDisagreement(f"{fn.equation.name}: ball arithmetic counts {count} unstable "
                                      f"roots, double precision {wind.count}")
    evidence["ball"] = {k: str(v) for k, v in detail.items()}
    return Certificate(count, "argument-principle-ball (reduced determinant, proven notch and "
                              "radius)", True, evidence)


def _count_with_axis_family(fn, proofs, notch, radius, pre, axis, exact: bool) -> Certificate:
    """The count when the model follows D itself along the imaginary axis from iδ to i·top
    (``axis.t_from``, ``axis.t_to``: a proven enclosure ``axis.turn()`` of the change of arg
    D there, e.g. through a root family too dense to wind past).  D is real on the real axis
    (``axis`` asserts the symmetry D(conj ω) = conj D(ω)), so the mirror piece from −iδ to
    −i·top turns by the same amount as i·top → iδ; the rest of the contour is wound as usual,
    as two open paths."""
    from continuation.certificates.argument import log_arg_change
    import numpy as np
    r, d, top = radius.radius, notch.delta, axis.t_to
    outer = np.array([-1j * top, -1j * r, r - 1j * r, r + 1j * r, 1j * r, 1j * top])
    inner = np.array([1j * d, d + 1j * d, d - 1j * d, -1j * d])
    # both paths are symmetric about the real axis: their lower halves take the conjugates
    route = {"log_f": proofs.log_d, "dlog_f": proofs.dlog_d,
             "log_f_and_dlog": getattr(proofs, "log_d_and_dlog_many", None), "what": "D",
             "mirror": bool(getattr(proofs, "conjugate_symmetric", False))}
    turn = axis.turn()
    pieces = [log_arg_change(path, **route) for path in (outer, inner)]
    total = pieces[0][0] + pieces[1][0] - 2 * float(turn.total.mid())
    # the axis piece is an enclosure: its midpoint may be off by its radius
    slack = 1e-5 + 2 * float(turn.total.rad()) / (2 * math.pi)
    try:
        count, raw = winding_turns(total, slack)
    except ValueError:
        raise NumericalFailure(f"{fn.equation.name}: the winding of D is "
                               f"{total / (2 * math.pi):.9f}, not an integer") from None
    evidence = {"contour": f"[0, R] x [-R, R] without [0, δ] x [-δ, δ], R = {r:.6g}, "
                           f"δ = {d:.6g}; D followed along the axis for δ ≤ |Im ω| ≤ {top:.6g}",
                "function": "reduced determinant D = Δ e^{-b/(2a)}/a (same zeros inside the contour)",
                "radius": r, "radius_proof": radius.evidence(),
                "notch": d, "notch_proof": notch.evidence(), "preconditions": pre,
                "axis_family": turn.evidence(), "winding": raw,
                "segments": len(pieces[0][1]) + len(pieces[1][1]) - 2,
                "notch_proven_empty": True, "count_is_lower_bound": False}
    refusal = getattr(proofs, "ball_refusal", lambda: None)() if exact else None
    if not exact or refusal:
        evidence["not_proven"] = ("the winding off the axis piece is taken in double precision "
                                  "(rounding and the segment test are not enclosed); the exact "
                                  "count proves it" if not exact
                                  else f"ball winding not attempted: {refusal}")
        return Certificate(count, "argument-principle (reduced determinant, proven notch, "
                                  "radius and axis piece)", False, evidence)
    from continuation.certificates.ball import _flint, ball_arg_change
    flint_total = -2 * turn.total
    details = []
    for path, (_, points) in zip((outer, inner), pieces):
        change, detail = ball_arg_change(path, proofs.d_acb, start=points)
        flint_total += change
        details.append(detail)
    turns = flint_total / (2 * _flint().arb.pi())
    low, high = math.ceil(float(turns.lower())), math.floor(float(turns.upper()))
    if low != high:
        raise NumericalFailure(f"{fn.equation.name}: the ball winding of D, {turns}, holds no "
                               "unique integer")
    if low != count:
        raise CertificateDisagreement(f"{fn.equation.name}: ball arithmetic counts {low} unstable "
                                      f"roots, double precision {count}")
    evidence["ball"] = {"turns": str(turns), "outer": {k: str(v) for k, v in details[0].items()},
                        "inner": {k: str(v) for k, v in details[1].items()}}
    return Certificate(count, "argument-principle-ball (reduced determinant, proven notch, "
                              "radius and axis piece)", True, evidence)
