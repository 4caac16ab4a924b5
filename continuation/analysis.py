"""Per-point analyses that combine the engine's parts: certified root counts, and Hopf points
checked against certificates and classified by their first Lyapunov coefficient."""
from __future__ import annotations

from dataclasses import replace
from typing import Callable, Sequence

from continuation.certificates import count_unstable, pontryagin, verify_hopf
from continuation.errors import CertificateDisagreement, NumericalFailure
from continuation.quasipolynomial import QuasiPolynomial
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
    if exact:
        return count_unstable(fn, radius=radius, exact=True, f_acb=fn.f_acb)
    return count_unstable(fn, radius=radius)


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
