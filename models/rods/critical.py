"""Critical lengths: Hopf points of the rod characteristic equations in ℓ/ℓc (or τg, ...).

The independent second route to the engine's Hopf search (``continuation.branches.hopf``,
which counts roots in a box by the argument principle and follows all of them): this module
follows a single root ω(p) of Δ(ω; p) = 0 from a guess by plain Newton continuation across a
parameter bracket, detects the sign change of Re ω, and solves the two real equations
Re Δ(iξ; p) = Im Δ(iξ; p) = 0 for (ξ, p) by Newton's method; the crossing direction comes
from dω/dp = −Δ_p/Δ_ω.  It shares no code with the engine's search beyond the model's
evaluators, so the two agreeing on ℓ* (the report's values, the tests of Figs. 3.3b, 3.6) is
a check of either; it is kept small on purpose and is not meant for general use.
"""
from __future__ import annotations

import numpy as np

from continuation.equation.characteristic import BoundCharacteristic
from continuation.errors import NumericalFailure
from continuation.records import HopfPoint


def newton_root(bound: BoundCharacteristic, omega0: complex, tol: float = 1e-13,
                max_iter: int = 50) -> complex:
    """A root of Δ(ω) near ``omega0`` by Newton's method (double precision evaluators).

    Raises NumericalFailure if ``|Δω| ≤ tol (1 + |ω|)`` is not reached in ``max_iter`` steps.
    """
    omega = complex(omega0)
    for _ in range(max_iter):
        step = bound.f(omega) / bound.df(omega)
        omega -= step
        if abs(step) <= tol * (1.0 + abs(omega)):
            return omega
    raise NumericalFailure(f"Newton from omega={omega0} did not converge in {max_iter} "
                           "steps; start closer or raise max_iter")


def track_root(bound: BoundCharacteristic, parameter: str, values, omega0: complex):
    """Follow a root along ``values`` of ``parameter``; returns the list of roots."""
    return [omega for _, omega in iter_roots(bound, parameter, values, omega0)]


def iter_roots(bound: BoundCharacteristic, parameter: str, values, omega0: complex,
               max_halvings: int = 20):
    """Iterate over ``(value, root)`` following a root along ``values`` of ``parameter``.

    Each step is predicted with dω/dp = −Δ_p/Δ_ω and corrected by Newton; a corrected root
    that lands farther than a quarter of the distance to the previous root's neighbourhood is
    rejected by halving the step (at most 20 halvings).
    """
    values = list(values)
    omega = newton_root(bound.with_param(parameter, values[0]), omega0)
    yield values[0], omega
    p = values[0]
    for target in values[1:]:
        while p != target:
            h = target - p
            for _ in range(max_halvings):
                here = bound.with_param(parameter, p)
                slope = -here.dp(parameter, omega) / here.df(omega)
                predicted = omega + slope * h
                try:
                    corrected = newton_root(bound.with_param(parameter, p + h), predicted,
                                            max_iter=20)
                except NumericalFailure:
                    corrected = None
                if corrected is not None and abs(corrected - predicted) <= \
                        0.25 * max(abs(slope * h), 1e-3 * (1 + abs(omega))):
                    break
                h /= 2
            else:
                raise NumericalFailure(f"root tracking in {parameter} stalled at {p}")
            p = target if h == target - p else p + h
            omega = corrected
        yield target, omega


def hopf_newton(bound: BoundCharacteristic, parameter: str, xi0: float, p0: float,
                tol: float = 1e-14, max_iter: int = 50) -> tuple[float, float]:
    """Solve Δ(iξ; p) = 0 for real (ξ, p) by Newton's method on (Re Δ, Im Δ)."""
    xi, p = float(xi0), float(p0)
    for _ in range(max_iter):
        here = bound.with_param(parameter, p)
        omega = 1j * xi
        F = here.f(omega)
        F_xi = 1j * here.df(omega)
        F_p = here.dp(parameter, omega)
        J = np.array([[F_xi.real, F_p.real], [F_xi.imag, F_p.imag]])
        d_xi, d_p = np.linalg.solve(J, [-F.real, -F.imag])
        xi += d_xi
        p += d_p
        if abs(d_xi) <= tol * (1 + abs(xi)) and abs(d_p) <= tol * (1 + abs(p)):
            return xi, p
    raise NumericalFailure(f"Hopf Newton in {parameter} from (xi={xi0}, p={p0}) did not "
                           f"converge in {max_iter} steps")


def critical_point(bound: BoundCharacteristic, parameter: str, bracket: tuple[float, float],
                   omega0: complex, steps: int = 20) -> HopfPoint:
    """The Hopf point of the root continued from ``omega0`` at ``bracket[0]``.

    Parameters
    ----------
    bound : BoundCharacteristic
        The characteristic function with every other parameter fixed.
    parameter : str
        The parameter varied (e.g. ``"ell_over_ell_c"``).
    bracket : (float, float)
        Interval scanned for the sign change of Re ω.
    omega0 : complex
        A guess of the root (upper half plane) at ``bracket[0]``.

    Raises
    ------
    NumericalFailure
        If Re ω does not change sign in the bracket.
    """
    grid = np.linspace(bracket[0], bracket[1], steps + 1)
    previous = None
    for p1, root1 in iter_roots(bound, parameter, grid, omega0):
        if previous is not None:
            p0, root0 = previous
            r0, r1 = root0.real, root1.real
            if r0 == 0 or r0 * r1 < 0:
                t = r0 / (r0 - r1) if r0 != r1 else 0.0
                p_guess = p0 + t * (p1 - p0)
                xi_guess = abs(root0.imag + t * (root1.imag - root0.imag))
                xi, p = hopf_newton(bound, parameter, xi_guess, p_guess)
                here = bound.with_param(parameter, p)
                omega = 1j * xi
                slope = -here.dp(parameter, omega) / here.df(omega)
                return HopfPoint.from_crossing(parameter, p, xi, slope.real,
                                               (float(p0), float(p1)),
                                               residual=abs(here.f(omega)))
        previous = (p1, root1)
    raise NumericalFailure(f"no crossing of the imaginary axis for {parameter} in {bracket} "
                           f"(root followed from omega={omega0}); widen the bracket")
