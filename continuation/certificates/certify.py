"""Per-point analyses that combine the engine's parts: certified root counts, and Hopf points
checked against certificates and classified by their first Lyapunov coefficient."""
from __future__ import annotations

from dataclasses import replace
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


def notched_count(fn, radius: float, *, notch: float = 0.25, exact: bool = False) -> Certificate:
    """Roots with Re ω > 0 for Δ with an essential singularity at ω = 0 (the rod models' Airy
    determinants): winding number on :func:`notched_contour`, repeated at twice the radius.

    The square of half-width ``notch`` around ω = 0 is not searched, and the radius is the
    model's estimate, so the certificate is not a proof (``proof=False``) even in ball
    arithmetic; the evidence records both.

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
    return Certificate(counts[0], method, False, evidence)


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
