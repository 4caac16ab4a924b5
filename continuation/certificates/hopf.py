"""Agreement between a reported Hopf point and the certified root counts on either side.

At a Hopf point (thesis Theorem B.2.8) a pair of simple roots ±iξ crosses the imaginary axis,
so the number of roots in Re ω > 0 changes by exactly two: +2 for a crossing "to_unstable"
as the parameter increases, −2 for "to_stable".
"""
from __future__ import annotations

import math
from typing import Callable

from continuation.certificates.argument import count_unstable
from continuation.equation.characteristic import CharacteristicEquation
from continuation.errors import CertificateDisagreement
from continuation.equation.quasipolynomial import QuasiPolynomial
from continuation.records import Certificate, HopfPoint


def _default_counter(radius):
    def counter(fn) -> Certificate:
        if isinstance(fn, QuasiPolynomial):
            return count_unstable(quasi=fn)
        return count_unstable(fn, radius=radius)
    return counter


def _at(equation, parameter: str, value: float):
    if isinstance(equation, CharacteristicEquation):
        return equation.bind(**{parameter: value})
    if callable(equation):
        return equation(value)
    raise ValueError("equation must be a CharacteristicEquation or a callable value -> function; "
                     f"got {type(equation).__name__}")


def verify_hopf(equation, hopf_point: HopfPoint, parameter: str | None = None, *,
                delta: float | None = None, counter: Callable | None = None,
                radius: float | None = None) -> tuple[bool, tuple[Certificate, Certificate]]:
    """Certify that the unstable-root count changes by two across ``hopf_point``.

    Parameters
    ----------
    equation : CharacteristicEquation or callable
        Either the equation (bound with ``parameter = value``) or ``value -> fn`` returning
        what ``counter`` takes (a BoundCharacteristic or a QuasiPolynomial).
    hopf_point : HopfPoint
        The tracker's report (``value``, ``crossing``, ``bracket``).
    parameter : str, optional
        Defaults to ``hopf_point.parameter``.
    delta : float, optional
        Counts are taken at value − delta and value + delta.  Default: the larger of twice
        the bracket width and 1e-5·(1 + |value|).
    counter : callable, optional
        ``counter(fn) -> Certificate``; default: :func:`count_unstable` (with ``radius`` for
        non-quasi functions).

    Returns
    -------
    (bool, (Certificate, Certificate))
        Whether the change is +2 ("to_unstable") or −2 ("to_stable"), and the two certificates.
    """
    parameter = parameter or hopf_point.parameter
    value = float(hopf_point.value)
    if delta is None:
        width = abs(hopf_point.bracket[1] - hopf_point.bracket[0]) if hopf_point.bracket else 0.0
        delta = max(2 * width, 1e-5 * (1 + abs(value)))
    if not (delta > 0 and math.isfinite(delta)):
        raise ValueError(f"delta must be a finite number > 0; got {delta}")
    if hopf_point.crossing not in ("to_unstable", "to_stable"):
        raise ValueError(f"hopf_point.crossing must be 'to_unstable' or 'to_stable'; "
                         f"got {hopf_point.crossing!r}")
    counter = counter or _default_counter(radius)
    before = counter(_at(equation, parameter, value - delta))
    after = counter(_at(equation, parameter, value + delta))
    expected = 2 if hopf_point.crossing == "to_unstable" else -2
    return after.unstable_roots - before.unstable_roots == expected, (before, after)


def enforce_hopf_agreement(equation, hopf_point: HopfPoint, parameter: str | None = None,
                           **options) -> tuple[Certificate, Certificate]:
    """:func:`verify_hopf`, raising :class:`CertificateDisagreement` when it fails.

    The message names the parameter, the Hopf value, δ, both counts and the crossing.
    """
    parameter = parameter or hopf_point.parameter
    certified, (before, after) = verify_hopf(equation, hopf_point, parameter, **options)
    if not certified:
        delta = options.get("delta")
        where = f"{parameter} = {hopf_point.value:.12g}"
        raise CertificateDisagreement(
            f"Hopf point at {where} (ω = {hopf_point.omega:.8g}, crossing {hopf_point.crossing}): "
            f"certified unstable-root counts are {before.unstable_roots} before and "
            f"{after.unstable_roots} after ({before.method}"
            + (f", δ = {delta:g}" if delta else "") + "); the tracker and the certificate disagree"
            f" — expected a change of {'+2' if hopf_point.crossing == 'to_unstable' else '−2'}")
    return before, after
