"""Per-point analyses that combine the engine's parts: certified root counts, and Hopf points
checked against certificates and classified by their first Lyapunov coefficient."""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Sequence

from continuation.certificates import count_unstable, pontryagin, verify_hopf
from continuation.errors import CertificateDisagreement, NumericalFailure
from continuation.equation.quasipolynomial import QuasiPolynomial
from continuation.records import Certificate, HopfPoint


def certify(fn, *, exact: bool = False, method: str = "auto") -> Certificate:
    """Certified number of roots of ``fn`` (a BoundCharacteristic) with Re ω > 0.

    Quasi-polynomials: the argument principle with a radius proven from the coefficients
    (``method="argument-principle"``) or Pontryagin's criterion (``"pontryagin"``); ``"auto"``
    uses the argument principle and, when it says stable, confirms with Pontryagin.
    Transcendental functions: the argument principle inside the model's proven
    ``unstable_radius``.  ``exact=True`` evaluates the contour in ball arithmetic.
    """
    if method not in ("auto", "argument-principle", "pontryagin"):
        raise ValueError(f"method must be auto, argument-principle or pontryagin; got {method!r}")
    coefficients = fn.quasi_coefficients()
    if coefficients is not None:
        quasi = QuasiPolynomial(coefficients, name=fn.equation.name)
        if method == "pontryagin":
            return pontryagin(quasi)
        cert = count_unstable(fn, quasi=quasi, exact=exact)
        if method == "auto" and cert.unstable_roots == 0:
            second = pontryagin(quasi)
            if second.unstable_roots != 0:
                raise CertificateDisagreement(
                    f"{fn.equation.name}: argument principle says stable, Pontryagin's criterion "
                    f"finds {second.unstable_roots} unstable roots at {fn.values}")
            evidence = dict(cert.evidence, pontryagin=second.evidence)
            cert = Certificate(0, cert.method + "+pontryagin", cert.proof, evidence)
        return cert
    radius = fn.unstable_radius()
    if radius is None:
        raise ValueError(f"{fn.equation.name}: no proven bound on unstable roots (the model supplies "
                         "quasi-polynomial coefficients or unstable_radius)")
    if any(abs(z) < 1e-12 for z in fn.singular_points()):
        return notched_count(fn, radius, exact=exact)
    if exact:
        return count_unstable(fn, radius=radius, exact=True, f_acb=fn.f_acb)
    return count_unstable(fn, radius=radius)


def notched_contour(radius: float, notch: float):
    """The rectangle [0, R] × [−R, R] with the square [0, δ] × [−δ, δ] cut out (counter-clockwise)."""
    import numpy as np
    r, d = float(radius), float(notch)
    return np.array([-1j * r, r - 1j * r, r + 1j * r, 1j * r, 1j * d, d + 1j * d, d - 1j * d, -1j * d, -1j * r])


#: how much of the notch [0, δ] × [−δ, δ] the box search covers: Im ω ≥ NOTCH_FLOOR·δ above
#: (and its mirror image), and the strip Re ω ≥ NOTCH_FLOOR·δ, |Im ω| ≤ NOTCH_FLOOR·δ around
#: the real axis; the corner next to the singularity stays unsearched (there |Δ| leaves the
#: double range and roots accumulate without end: the rods' near-zero family)
NOTCH_FLOOR = 0.2


def notched_count(fn, radius: float, *, notch: float = 0.25, exact: bool = False) -> Certificate:
    """Roots with Re ω > 0 for Δ with an essential singularity at ω = 0 (the rod models' Airy
    determinants): winding number on :func:`notched_contour`, repeated at twice the radius,
    plus the roots that a box search finds inside the notch.

    The square of half-width ``notch`` around ω = 0 is not enclosed by the contour: roots can
    accumulate at an essential singularity (thesis (3.35) has a family of them, unstable at
    small τg).  Its parts away from the singularity are searched by
    :func:`continuation.roots.box.roots_in_box` (:func:`notch_roots`) and every root found
    there with Re ω > 0 is counted; the corner next to ω = 0 is not searched.  So the count
    is a lower bound, never a proof (``proof=False``, ``evidence["count_is_lower_bound"]``),
    even in ball arithmetic, and the radius is the model's estimate; the evidence records
    what was excluded and what was searched.

    When the model supplies log Δ (``log_f``, e.g. the rods' normalised Airy determinants of
    (3.35), (3.60), formed from Airy products of size up to e^{20000} at τg ≈ 1 h) the winding
    is Σ ΔIm log Δ / 2π with the same partition tests (logarithmic mode of
    :func:`continuation.certificates.argument.winding_number`); the evidence then also
    records ``log_min_abs_at_R`` (min log|Δ| on the contour).
    """
    from continuation.certificates.argument import log_route, winding_number
    counts, evidence = [], {"notch": notch, "radius": radius, "excluded": f"[0, {notch}] x [-{notch}, {notch}]"}
    partitions = []
    logs = log_route(fn)
    if logs:
        evidence["evaluation"] = "log Δ (model's log_f)"
    for r in (radius, 2 * radius):
        w = winding_number(fn.f, notched_contour(r, notch), df=fn.df, **logs)
        counts.append(w.count)
        partitions.append(w.points)
        evidence[f"count_at_{r:g}"] = w.count
        evidence[f"min_abs_at_{r:g}"] = w.min_abs
        if logs:
            evidence[f"log_min_abs_at_{r:g}"] = w.log_min_abs
    if counts[0] != counts[1]:
        raise NumericalFailure(f"{fn.equation.name}: unstable-root count {counts[0]} inside radius {radius:g} "
                               f"but {counts[1]} inside {2 * radius:g}; the model's radius is too small")
    method = "argument-principle (notched contour)"
    if exact:
        from continuation.certificates.ball import ball_winding
        ball_count, ball_evidence = ball_winding(notched_contour(radius, notch), f_acb=fn.f_acb,
                                                 start=partitions[0])
        if ball_count != counts[0]:
            raise CertificateDisagreement(f"{fn.equation.name}: ball arithmetic counts {ball_count} unstable "
                                          f"roots, double precision {counts[0]}")
        evidence["ball"] = {k: str(v) for k, v in ball_evidence.items()}
        method = "argument-principle-ball (notched contour)"
    inside = notch_roots(fn, notch)
    unstable = [z for z in inside.roots if z.real > 0]
    evidence["contour_count"] = counts[0]
    evidence["notch_search"] = inside.evidence()
    evidence["notch_unstable_roots"] = [{"re": z.real, "im": z.imag} for z in unstable]
    evidence["notch_proven_empty"] = False
    evidence["count_is_lower_bound"] = True
    return Certificate(counts[0] + len(unstable), method, False, evidence)


@dataclass(frozen=True)
class NotchSearch:
    """Roots found in the notch [0, δ] × [−δ, δ] by :func:`notch_roots`, and where it looked.

    ``searched`` and ``failed`` are boxes (re0, re1, im0, im1); ``roots`` holds every root
    found, conjugates included (searched or mirrored), with multiplicity repeated."""

    roots: tuple
    searched: tuple
    failed: tuple
    mirrored: bool

    def evidence(self) -> dict:
        return {"searched": [list(b) for b in self.searched],
                "failed": [{"box": list(b), "reason": why} for b, why in self.failed],
                "mirrored": self.mirrored, "roots_found": len(self.roots),
                "not_searched": "the rest of the notch, next to the singularity"}


def _real_symmetric(fn) -> bool:
    """Δ(conj ω) = conj Δ(ω) (real coefficients), checked at two points of the notch."""
    try:
        return all(abs(fn.f(z.conjugate()) - fn.f(z).conjugate()) <= 1e-9 * abs(fn.f(z))
                   for z in (0.137 + 0.291j, 0.311 + 0.173j))
    except (NumericalFailure, ArithmeticError):
        return False


def notch_roots(fn, notch: float, floor: float = NOTCH_FLOOR) -> NotchSearch:
    """Roots of ``fn`` in the notch [0, δ] × [−δ, δ] away from the singularity at ω = 0.

    Boxes searched by :func:`continuation.roots.box.roots_in_box`: [0, δ] × [fδ, δ] (and
    [0, δ] × [−δ, −fδ], or its roots mirrored when Δ is real on the real axis) and the strip
    [fδ, δ] × [−fδ, fδ] around the real axis (where a real root such as the buckled rod's of
    (3.35) at ℓ > ℓc lies).  A box whose search fails numerically is listed in ``failed``
    with the reason; its roots are then missing from the count (which says it is a lower
    bound in any case).
    """
    from continuation.roots.box import roots_in_box
    d, h = float(notch), float(floor) * float(notch)
    mirrored = _real_symmetric(fn)
    boxes = [(0.0, d, h, d)] + ([] if mirrored else [(0.0, d, -d, -h)]) + [(h, d, -h, h)]
    roots, searched, failed = [], [], []
    for box in boxes:
        try:
            found = roots_in_box(fn, box)
        except NumericalFailure as exc:
            failed.append((box, str(exc)[:200]))
            continue
        searched.append(box)
        for root in found.roots:
            z = root.omega
            copies = [z, z.conjugate()] if mirrored and box[2] > 0 else [z]
            roots.extend(copies * root.multiplicity)
    return NotchSearch(tuple(roots), tuple(searched), tuple(failed), mirrored)


def certify_hopf_points(equation, points: Sequence[HopfPoint], *, values=None,
                        enforce: bool = True) -> list[HopfPoint]:
    """Each Hopf point gets ``certified`` = the certified count changes by two across it, in
    the reported direction.  With ``enforce``, a disagreement raises CertificateDisagreement."""
    out = []
    base = equation.bind(values)
    for point in points:
        def at(v, name=point.parameter):
            return base.with_param(name, v)
        ok, certs = verify_hopf(at, point, point.parameter, counter=lambda fn: certify(fn))
        if enforce and not ok:
            raise CertificateDisagreement(
                f"Hopf point {point.parameter} = {point.value:.12g} ({point.crossing}): certified unstable "
                f"roots {certs[0].unstable_roots} before and {certs[1].unstable_roots} after")
        out.append(replace(point, certified=ok, certificates=tuple(certs)))
    return out


def classify_hopf_points(points: Sequence[HopfPoint], system_at: Callable) -> list[HopfPoint]:
    """Fill ``criticality`` and ``lyapunov`` from the first Lyapunov coefficient.

    ``system_at(value) -> DelaySystem`` at the bifurcation parameter's value.  A point whose
    sign is not certified keeps ``criticality=None``.
    """
    from continuation.normal_form import first_lyapunov
    out = []
    for point in points:
        try:
            nf = first_lyapunov(system_at(point.value), point.omega, parameter=point.parameter,
                                value=point.value, system_at=system_at, bracket=point.bracket)
        except NumericalFailure:
            out.append(point)
            continue
        criticality = nf.criticality if nf.sign_certified else None
        out.append(replace(point, criticality=criticality, lyapunov=nf.lyapunov))
    return out
