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
- D itself: ``log_d`` and ``dlog_d`` (double precision, logarithmic mode of the winding;
  optionally ``log_d_and_dlog_many``, both on an array) and ``d_acb`` (an enclosure of D over
  a ball, for the ball-arithmetic winding).

Each claim raises :class:`NumericalFailure` with the reason when it is not proven; the caller
(:func:`continuation.certificates.certify.certify`) then falls back to a count that says it is
a lower bound.
"""
from __future__ import annotations

from typing import Any, Protocol

from continuation.errors import CertificateDisagreement, NumericalFailure
from continuation.records import Certificate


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
    wind = winding_number(None, contour, log_f=proofs.log_d, dlog_f=proofs.dlog_d, what="D",
                          log_f_and_dlog=many)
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
