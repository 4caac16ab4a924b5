"""Per-point analyses that combine the engine's parts: certified root counts, and Hopf points
checked against certificates and classified by their first Lyapunov coefficient."""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Sequence

from continuation.certificates import count_unstable, pontryagin, verify_hopf
from continuation.errors import CertificateDisagreement, NumericalFailure
from continuation.equation.quasipolynomial import ExponentialPolynomial, QuasiPolynomial
from continuation.records import Certificate, HopfPoint


def certify(fn, *, exact: bool = False, method: str = "auto") -> Certificate:
    """Certified number of roots of ``fn`` (a BoundCharacteristic) with Re ω > 0.

    Quasi-polynomials: the argument principle with a radius proven from the coefficients
    (coefficients ``{(m, n): p}`` of ω^m e^{nω} with non-integer n — incommensurate delays —
    give an :class:`ExponentialPolynomial`, certified by the argument principle alone)
    (``method="argument-principle"``) or Pontryagin's criterion (``"pontryagin"``); ``"auto"``
    uses the argument principle and, when it says stable, confirms with Pontryagin (with the
    Routh-Hurwitz criterion for a polynomial, an equation without delay).
    Transcendental functions: the argument principle inside the model's proven
    ``unstable_radius``.  ``exact=True`` evaluates the contour in ball arithmetic.
    """
    if method not in ("auto", "argument-principle", "pontryagin"):
        raise ValueError(f"method must be auto, argument-principle or pontryagin; got {method!r}")
    coefficients = fn.quasi_coefficients()
    if coefficients is not None and any(float(n) != int(n) for _, n in coefficients):
        # incommensurate delays: the argument principle with the radius from |P| > Σ|Q_k|
        # (Pontryagin's criterion needs commensurate delays)
        if method == "pontryagin":
            raise ValueError(f"method: Pontryagin's criterion needs commensurate delays; "
                             f"{fn.equation.name} has incommensurate ones (use argument-principle)")
        quasi = ExponentialPolynomial.from_exponents(coefficients, name=fn.equation.name)
        return count_unstable(fn, quasi=quasi, exact=exact)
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
            # a polynomial (no delay) is confirmed by the Routh-Hurwitz criterion instead
            second_name = "routh-hurwitz" if second.method == "routh-hurwitz" else "pontryagin"
            evidence = dict(cert.evidence, **{second_name.replace("-", "_"): second.evidence})
            cert = Certificate(0, f"{cert.method}+{second_name}", cert.proof, evidence)
        return cert
    centres = tuple(z for z in fn.singular_points() if z.real > -0.25)
    radius = fn.unstable_radius()
    if radius is None and not (centres and fn.radius_estimate() is not None):
        raise ValueError(f"{fn.equation.name}: no proven bound on unstable roots (the model supplies "
                         "quasi-polynomial coefficients or unstable_radius)")
    # essential singularities on or near the imaginary axis, or right of it, are notched out
    if centres:
        proofs = fn.proofs()
        reason = "the model supplies no proofs for its singular points"
        if proofs is not None:
            from continuation.certificates.singular import proven_count
            try:
                return proven_count(fn, proofs, exact=exact)
            except ImportError as exc:
                reason = str(exc)
            except NumericalFailure as exc:
                reason = str(exc)
        proven = radius is not None
        cert = notched_count(fn, radius if proven else fn.radius_estimate(), exact=exact,
                             centres=centres)
        return replace(cert, evidence=dict(cert.evidence, proof_not_reached=reason,
                                           radius_source="proven" if proven else "the model's estimate"))
    if exact:
        return count_unstable(fn, radius=radius, exact=True, f_acb=fn.f_acb)
    return count_unstable(fn, radius=radius)


def notched_contour(radius: float, notch: float, centres=(0j,)):
    """The rectangle [0, R] × [−R, R] with a notch cut out at each singular point (counter-clockwise).

    The notch about s is [0, max(Re s, 0) + δ] × [Im s − δ, Im s + δ] (:func:`notches`: the
    square [0, δ] × [−δ, δ] for s = 0); overlapping notches are merged."""
    import numpy as np
    r = float(radius)
    path = [-1j * r, r - 1j * r, r + 1j * r, 1j * r]
    for re1, lo, hi in sorted(notches(centres, notch), key=lambda n: -n[2]):
        path += [1j * hi, re1 + 1j * hi, re1 + 1j * lo, 1j * lo]
    return np.array(path + [-1j * r])


def notches(centres, notch: float) -> list[tuple[float, float, float]]:
    """(Re extent, Im low, Im high) of the notches about ``centres``, merged where they overlap."""
    spans = sorted((max(z.real, 0.0) + notch, z.imag - notch, z.imag + notch) for z in centres)
    spans.sort(key=lambda n: n[1])
    merged = []
    for re1, lo, hi in spans:
        if merged and lo <= merged[-1][2]:
            m = merged[-1]
            merged[-1] = (max(m[0], re1), m[1], max(m[2], hi))
        else:
            merged.append((re1, lo, hi))
    return merged


#: how much of a notch the box search covers: all of it but the square of half-width
#: NOTCH_FLOOR·δ about the singular point (there |Δ| leaves the double range and roots
#: accumulate without end: the rods' near-zero family)
NOTCH_FLOOR = 0.2


def notched_count(fn, radius: float, *, notch: float = 0.25, exact: bool = False,
                  centres=(0j,)) -> Certificate:
    """Roots with Re ω > 0 for Δ with essential singularities in Re ω ≥ −δ (the rod models'
    Airy determinants): winding number on :func:`notched_contour`, repeated at twice the
    radius, plus the roots that a box search finds inside the notches.

    The notches about the singular points ``centres`` (ω = 0 for (3.35); for (3.60) also the
    zeros of its proprioceptive factor a(ω̂), in Re ω̂ > 0 below the microgravity τg*) are not
    enclosed by the contour: roots can accumulate at an essential singularity (thesis (3.35)
    has such a family, unstable at small τg).  Their parts away from the singular point are
    searched by :func:`continuation.roots.box.roots_in_box` (:func:`notch_roots`) and every
    root found there with Re ω > 0 is counted; the square next to each singular point is not
    searched.  So the count is a lower bound, never a proof (``proof=False``,
    ``evidence["count_is_lower_bound"]``), even in ball arithmetic (the radius is proven where
    the model proves one, else its estimate); the evidence records what was excluded and what
    was searched.

    When the model supplies log Δ (``log_f``, e.g. the rods' normalised Airy determinants of
    (3.35), (3.60), formed from Airy products of size up to e^{20000} at τg ≈ 1 h) the winding
    is Σ ΔIm log Δ / 2π with the same partition tests (logarithmic mode of
    :func:`continuation.certificates.argument.winding_number`); the evidence then also
    records ``log_min_abs_at_R`` (min log|Δ| on the contour).
    """
    from continuation.certificates.argument import log_route, winding_number
    cuts = notches(centres, notch)
    counts, evidence = [], {"notch": notch, "radius": radius,
                            "excluded": "; ".join(f"[0, {re1:.6g}] x [{lo:.6g}, {hi:.6g}]"
                                                  for re1, lo, hi in cuts),
                            "singular_points": [{"re": z.real, "im": z.imag} for z in centres]}
    partitions = []
    logs = log_route(fn)
    if logs:
        evidence["evaluation"] = "log Δ (model's log_f)"
    for r in (radius, 2 * radius):
        if any(hi >= r or -lo >= r or re1 >= r for re1, lo, hi in cuts):
            raise NumericalFailure(f"{fn.equation.name}: a singular point lies outside the model's "
                                   f"radius {r:g}; the radius is too small")
        w = winding_number(fn.f, notched_contour(r, notch, centres), df=fn.df, **logs)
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
        # a model's reduced function has the same zeros inside the contour and does not turn
        # with the essential singularity's factor: far fewer segments than Δ itself
        proofs = fn.proofs()
        reduced = getattr(proofs, "d_acb", None) if proofs is not None else None
        ball_count, ball_evidence = ball_winding(notched_contour(radius, notch, centres),
                                                 f_acb=reduced or fn.f_acb, start=partitions[0])
        if ball_count != counts[0]:
            raise CertificateDisagreement(f"{fn.equation.name}: ball arithmetic counts {ball_count} unstable "
                                          f"roots, double precision {counts[0]}")
        evidence["ball"] = {k: str(v) for k, v in ball_evidence.items()}
        method = "argument-principle-ball (notched contour)"
    inside = notch_roots(fn, notch, centres)
    unstable = [z for z in inside.roots if z.real > 0]
    evidence["contour_count"] = counts[0]
    evidence["notch_search"] = inside.evidence()
    evidence["notch_unstable_roots"] = [{"re": z.real, "im": z.imag} for z in unstable]
    evidence["notch_proven_empty"] = False
    evidence["count_is_lower_bound"] = True
    evidence["not_proven"] = ("the square next to each singular point is not searched (roots can "
                              "accumulate there without end)")
    return Certificate(counts[0] + len(unstable), method, False, evidence)


@dataclass(frozen=True)
class NotchSearch:
    """Roots found in the notches by :func:`notch_roots`, and where it looked.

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
                "not_searched": "the square next to each singular point"}


def _notch_boxes(re1: float, lo: float, hi: float, hole) -> list[tuple]:
    """The notch [0, re1] × [lo, hi] minus the square ``hole`` = (x0, x1, y0, y1), as boxes."""
    x0, x1, y0, y1 = hole
    x0, x1 = max(x0, 0.0), min(x1, re1)
    y0, y1 = max(y0, lo), min(y1, hi)
    boxes = [(0.0, re1, y1, hi), (0.0, re1, lo, y0), (0.0, x0, y0, y1), (x1, re1, y0, y1)]
    return [b for b in boxes if b[1] - b[0] > 1e-12 and b[3] - b[2] > 1e-12]


def notch_roots(fn, notch: float, centres=(0j,), floor: float = NOTCH_FLOOR) -> NotchSearch:
    """Roots of ``fn`` in the notches of :func:`notched_contour`, away from the singular points.

    Each notch minus the square of half-width ``floor``·δ about its singular point is tiled by
    boxes searched with :func:`continuation.roots.box.roots_in_box`; for ω = 0 this is
    [0, δ] × [fδ, δ], its mirror image and the strip [fδ, δ] × [−fδ, fδ] about the real axis
    (where a real root such as the buckled rod's of (3.35) at ℓ > ℓc lies).  When Δ is real on
    the real axis, boxes in the lower half-plane are not searched: the roots found above are
    mirrored.  A box whose search fails numerically is listed in ``failed`` with the reason;
    its roots are then missing from the count (which says it is a lower bound in any case).
    """
    from continuation.roots.box import roots_in_box
    g = float(floor) * float(notch)
    mirrored = bool(fn.equation.conjugate_symmetric)
    boxes = []
    for re1, lo, hi in notches(centres, notch):
        holes = [z for z in centres if lo <= z.imag <= hi]
        z = min(holes, key=abs)
        for box in _notch_boxes(re1, lo, hi, (z.real - g, z.real + g, z.imag - g, z.imag + g)):
            if mirrored and box[3] <= 0:
                continue
            if mirrored and box[2] < 0 < box[3] and box[2] != -box[3]:
                box = (box[0], box[1], min(box[2], -box[3]), max(box[3], -box[2]))
            boxes.append(box)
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
            mirror = mirrored and box[2] >= 0 and abs(z.imag) > 1e-12
            roots.extend(([z, z.conjugate()] if mirror else [z]) * root.multiplicity)
    return NotchSearch(tuple(roots), tuple(searched), tuple(failed), mirrored)


def certify_hopf_points(equation, points: Sequence[HopfPoint], *, values=None,
                        enforce: bool = True) -> list[HopfPoint]:
    """Each Hopf point gets ``certified`` = the certified count changes by two across it, in
    the reported direction.  With ``enforce``, a disagreement raises CertificateDisagreement.

    The counts are taken at value ± δ close enough that no other crossing lies in between
    (see :func:`certification_offset`)."""
    out = []
    base = equation.bind(values)
    for point in points:
        def at(v, name=point.parameter):
            return base.with_param(name, v)
        delta = certification_offset(point, points)
        if point.kind == "real":
            # one real root through ω = 0: the count changes by one
            certs = (certify(at(point.value - delta)), certify(at(point.value + delta)))
            change = certs[1].unstable_roots - certs[0].unstable_roots
            ok = change == (1 if point.crossing == "to_unstable" else -1)
        else:
            ok, certs = verify_hopf(at, point, point.parameter, counter=lambda fn: certify(fn),
                                    delta=delta)
        if enforce and not ok:
            raise CertificateDisagreement(
                f"Hopf point {point.parameter} = {point.value:.12g} ({point.crossing}): certified unstable "
                f"roots {certs[0].unstable_roots} before and {certs[1].unstable_roots} after")
        out.append(replace(point, certified=ok, certificates=tuple(certs)))
    return out


def certification_offset(point: HopfPoint, points: Sequence[HopfPoint]) -> float:
    """δ for the counts at value ± δ that certify ``point``.

    Near the crossing Re ω ≈ (dRe ω/dp)·(p − value), so δ = 1e-4·max(1, ξ)/|dRe ω/dp| moves
    the crossing pair well off the axis (by 1e-4 relative to its frequency) while staying
    close to the crossing; δ is also below a third of the distance to any other listed
    crossing in the same parameter and never above the bracket-based default of
    :func:`continuation.certificates.hopf.verify_hopf`.  With many crossings close together
    (the discrete pendulum near y = 1 has one at every c = π/2 + 2πk) each point is thus
    certified between its neighbours.
    """
    width = abs(point.bracket[1] - point.bracket[0]) if point.bracket else 0.0
    delta = max(2 * width, 1e-5 * (1 + abs(point.value)))
    slope = abs(point.transversality)
    if slope > 0 and slope == slope:
        delta = min(delta, 1e-4 * max(1.0, point.omega) / slope)
    gaps = [abs(q.value - point.value) for q in points
            if q is not point and q.parameter == point.parameter and q.value != point.value]
    if gaps:
        delta = min(delta, min(gaps) / 3)
    return max(delta, 1e-12 * max(1.0, abs(point.value)))


def classify_hopf_points(points: Sequence[HopfPoint], system_at: Callable) -> list[HopfPoint]:
    """Fill ``criticality`` and ``lyapunov`` from the first Lyapunov coefficient (for points
    of kind ``"real"``, ``criticality`` is ``"transcritical"`` or ``"pitchfork"``).

    ``system_at(value) -> DelaySystem`` at the bifurcation parameter's value.  A point whose
    sign is not certified keeps ``criticality=None``.
    """
    from continuation.normal_form import first_lyapunov, zero_eigenvalue_kind
    out = []
    for point in points:
        if point.kind == "real":   # ω = 0 crossing: transcritical or pitchfork, from the forms
            try:
                out.append(replace(point, criticality=zero_eigenvalue_kind(system_at(point.value))))
            except NumericalFailure:
                out.append(point)
            continue
        try:
            nf = first_lyapunov(system_at(point.value), point.omega, parameter=point.parameter,
                                value=point.value, system_at=system_at, bracket=point.bracket)
        except NumericalFailure:
            out.append(point)
            continue
        criticality = nf.criticality if nf.sign_certified else None
        out.append(replace(point, criticality=criticality, lyapunov=nf.lyapunov))
    return out
