"""Ball-arithmetic (python-flint ``acb``) evaluation of the rods' normalised Airy determinant,
for argument-principle counts that are proofs (``motility check rod-gravi --exact``).

F(a, b, c) = (π/(2k)) {b Ψ(x1) + 2 a k Ψ'(x1)},  p = b/(2a), k³ = c/a, x1 = p²/k², x0 = x1 − k,
Ψ(x) = Ai(x0) Bi(x) − Bi(x0) Ai(x)  — the same function as :mod:`models.rods.evaluate`
(independent of the cube root taken).  The coefficients (a, b, c) are those of (3.33) and
(3.59); α0 is enclosed from its Bessel closed form.
"""
from __future__ import annotations

import cmath
import functools
import math


def _flint():
    try:
        import flint
    except ImportError as exc:  # pragma: no cover - optional extra
        raise ImportError("ball arithmetic needs python-flint: pip install 'motility[certified]'") from exc
    return flint


def _alpha0_ball(flint):
    return flint.arb(_alpha0_digits(), 1e-30)


@functools.lru_cache(maxsize=1)
def _alpha0_digits() -> str:
    """α0 to 40 digits (its Bessel closed form, evaluated once)."""
    from models.rods.greenhill import alpha0_bessel
    return str(alpha0_bessel(40))


def _groups(flint, ell_over_ell_c, r, E, rho, g):
    arb = flint.arb
    a0 = _alpha0_ball(flint)
    ell_c = (a0 * arb(E) * arb(r) ** 2 / (4 * arb(rho) * arb(g))) ** (arb(1) / 3)
    y = a0 * arb(ell_over_ell_c) ** 3
    mu = arb(ell_over_ell_c) * ell_c / arb(r)
    return y, mu


def gravi_coefficients(omega, ell_over_ell_c, tau_g, tau_r, tau_m, beta, r, E, rho, g):
    """(a, b, c) of (3.33) at the ball ``omega``: (1, β μ τ2 e^{−ω}/(ω(ω + τ1)), y)."""
    flint = _flint()
    arb = flint.arb
    y, mu = _groups(flint, ell_over_ell_c, r, E, rho, g)
    tau1 = arb(tau_r) / arb(tau_m)
    tau2 = arb(tau_r) ** 2 / (arb(tau_g) * arb(tau_m))
    b = arb(beta) * mu * tau2 * (-omega).exp() / (omega * (omega + tau1))
    return flint.acb(1), b, flint.acb(y)


def pg_coefficients(omega, ell_over_ell_c, tau_g, tau_r, tau_m, tau_rp, tau_mp, beta, eta, r, E,
                    rho, g):
    """(a, b, c) of (3.59) (τs = τr) at the ball ``omega``."""
    flint = _flint()
    arb = flint.arb
    y, mu = _groups(flint, ell_over_ell_c, r, E, rho, g)
    gamma = arb(tau_r) / arb(tau_g)
    rm, rmp, rrp = arb(tau_m) / arb(tau_r), arb(tau_mp) / arb(tau_r), arb(tau_rp) / arb(tau_r)
    prop = arb(eta) * gamma * (-rrp * omega).exp() / (rmp * omega + 1)
    b = arb(beta) * mu * gamma * (-omega).exp() / (rm * omega + 1)
    return omega + prop, b, omega * y


def _constant(x):
    return x.coeffs()[0] if hasattr(x, "coeffs") else x


def _normalised_bracket(beta, gamma):
    """F/a = (π/(2k)) {β Ψ(x1) + 2k Ψ'(x1)} for β = b/a, γ = c/a (acb balls or ``acb_series``).

    F does not depend on the cube root k of γ; the enclosure does: where x1 = p²/k² lies
    where Ai and Bi both grow (|arg x1| > π/3) the two products cancel and the enclosure is
    wide.  The root is therefore taken, of the three, with |arg x1| smallest (x1 rotates by
    ±120° with k), chosen at the constant term."""
    acb = _flint().acb
    p = beta / 2
    k = (gamma.log() / 3).exp() if hasattr(gamma, "coeffs") else gamma ** (acb(1) / 3)
    p0, k0 = _constant(p), _constant(k)
    best, rotation = math.inf, acb(1)
    for turn in (0, 2, -2):
        r = acb.exp_pi_i(acb(turn) / 3)
        x = p0 * p0 / (k0 * r) ** 2
        angle = abs(cmath.phase(complex(float(x.real.mid()), float(x.imag.mid()))))
        if angle < best:
            best, rotation = angle, r
    k = k * rotation
    x1 = p * p / (k * k)
    x0 = x1 - k
    ai0, _, bi0, _ = x0.airy()
    ai1, aip1, bi1, bip1 = x1.airy()
    psi = ai0 * bi1 - bi0 * ai1
    dpsi = ai0 * bip1 - bi0 * aip1
    return acb.pi() / (2 * k) * (beta * psi + 2 * k * dpsi)


def determinant(a, b, c):
    """F(a, b, c) of the module docstring for acb balls a, b, c."""
    return a * _normalised_bracket(b / a, c / a)


def reduced_determinant(a, b, c):
    """D = F e^{−b/(2a)}/a (:mod:`models.rods.proofs`) for acb balls or ``acb_series`` a, b, c.

    With series arguments (power series in ω − ω0) the result is the Taylor series of D, each
    coefficient enclosed: the rods' ball winding uses it for Taylor-form enclosures over a
    segment."""
    beta = b / a
    return _normalised_bracket(beta, c / a) * (-beta / 2).exp()


def gravi_acb(omega, *params):
    """F of (3.35) (normalised) at the ball ``omega``."""
    return determinant(*gravi_coefficients(omega, *params))


def pg_acb(omega, *params):
    """F of (3.60) (normalised) at the ball ``omega``."""
    return determinant(*pg_coefficients(omega, *params))


def radius_estimate(ell_over_ell_c, tau_g, tau_r, tau_m, beta, r, E, rho, g, *more) -> float:
    """Radius outside which no root with Re ω ≥ 0 is expected (an estimate; the proven
    radius is :meth:`models.rods.proofs.RodProofs.radius`).

    For |ω| → ∞ in Re ω ≥ 0 the coupling b/a ~ βμτ2/ω² → 0 and F tends to Greenhill's
    determinant, which vanishes only at ℓ = ℓc; roots can lie far out only where
    |βμτ2/ω²| is comparable with the distance α0(1 − (ℓ/ℓc)³) from self-buckling.  This is an
    estimate, not a proven bound: certificates built on it say so (``proof=False``); the
    count is repeated at twice the radius as a check.
    """
    from models.rods.greenhill import alpha0
    from models.rods.parameters import critical_length
    a0 = alpha0()
    mu = ell_over_ell_c * critical_length(E, r, rho, g) / r
    tau2 = tau_r ** 2 / (tau_g * tau_m)
    gap = max(a0 * (1 - ell_over_ell_c ** 3), 1e-3)
    return 4.0 + 10.0 * math.sqrt(beta * mu * tau2 / gap)


def pg_radius_estimate(ell_over_ell_c, tau_g, tau_r, tau_m, tau_rp, tau_mp, beta, eta, r, E, rho, g):
    return radius_estimate(ell_over_ell_c, tau_g, tau_r, tau_m, beta, r, E, rho, g) + 2.0 * eta * tau_r / tau_g


def gravi_singular_points(ell_over_ell_c, tau_g, tau_r, tau_m, *rest):
    """Essential singularities of F: ω = 0 and ω = −τr/τm (poles of b)."""
    return (0.0, -tau_r / tau_m)


def pg_singular_points(ell_over_ell_c, tau_g, tau_r, tau_m, tau_rp, tau_mp, *rest):
    """ω = 0 (c = 0), ω = −τr/τm and ω = −τr/τ̄m (poles of b and a)."""
    return (0.0, -tau_r / tau_m, -tau_r / tau_mp)
