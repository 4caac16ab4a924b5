"""Proprio-graviceptive rod (α = 0, β, η > 0) — thesis Section 3.3.3, (3.52)-(3.63).

With the time scale τs = τr (ω̂ = ω τr), modes Θ(ŝ) e^{ω t̂} of (3.56)-(3.57) solve

    a Θ'' + b Θ' + c (1 − ŝ) Θ = 0,   Θ(0) = 0,   a Θ'(1) + b Θ(1) = 0,        (3.58)

    a = ω + η τs² e^{−ω τ̄r/τs} / (τg (τ̄m ω + τs)),
    b = β (ℓ/r) τs² e^{−ω τr/τs} / (τg (τm ω + τs)),      c = ω q ℓ³/(E I),     (3.59)

(the second boundary condition is (3.57) after substitution; it is derived from (3.52) and
(3.23) in :mod:`models.rods.checks`).  The characteristic function is the normalised
determinant F = π/(2k) × (3.60), k³ = c/a, independent of the cube-root branch.  For η = 0 it
is ω times rod-gravi's F; for q = 0, β = 0 it reduces to a(ω), the quasi-polynomial (3.47).
"""
from __future__ import annotations

import mpmath

from continuation.equation.characteristic import CharacteristicEquation
from models.rods import parameters as P
from models.rods.common import RodModel
from models.rods.evaluate import exp, make_evaluators, robust_partials
from models.rods import ball
from models.rods.proofs import pg_proofs, pg_unstable_radius
from models.rods.greenhill import alpha0, alpha0_bessel
from models.rods.near_zero import pg_singular_points

EQUATION_PARAMETERS = ("ell_over_ell_c", "tau_g", "tau_r", "tau_m", "tau_rp", "tau_mp", "beta",
                       "eta", "r", "E", "rho", "g")


def coefficients(omega, ell_over_ell_c, tau_g, tau_r, tau_m, tau_rp, tau_mp, beta, eta, r, E,
                 rho, g):
    """(a, b, c) of (3.59) with τs = τr, and their ω-derivatives (double precision)."""
    y = alpha0() * ell_over_ell_c ** 3
    mu = ell_over_ell_c * P.critical_length(E, r, rho, g) / r
    gamma = tau_r / tau_g
    rm, rmp, rrp = tau_m / tau_r, tau_mp / tau_r, tau_rp / tau_r
    den_p = rmp * omega + 1.0
    prop = eta * gamma * exp(-rrp * omega) / den_p
    den_g = rm * omega + 1.0
    b = beta * mu * gamma * exp(-omega) / den_g
    a = omega + prop
    da = 1.0 - prop * (rrp + rmp / den_p)
    db = -b * (1.0 + rm / den_g)
    return a, b, omega * y, da, db, y


def coefficients_mp(omega, ell_over_ell_c, tau_g, tau_r, tau_m, tau_rp, tau_mp, beta, eta, r,
                    E, rho, g):
    """:func:`coefficients` in mpmath at the working precision."""
    a0 = alpha0_bessel(mpmath.mp.dps + 5)
    ell_c = mpmath.cbrt(a0 * E * r ** 2 / (4 * rho * g))
    y = a0 * ell_over_ell_c ** 3
    mu = ell_over_ell_c * ell_c / r
    gamma = tau_r / tau_g
    rm, rmp, rrp = tau_m / tau_r, tau_mp / tau_r, tau_rp / tau_r
    den_p = rmp * omega + 1
    prop = eta * gamma * mpmath.exp(-rrp * omega) / den_p
    den_g = rm * omega + 1
    b = beta * mu * gamma * mpmath.exp(-omega) / den_g
    return (omega + prop, b, omega * y, 1 - prop * (rrp + rmp / den_p),
            -b * (1 + rm / den_g), y)


def _df_dell_over_ell_c(omega, ell_over_ell_c, *rest):
    a, b, c, *_ = coefficients(complex(omega), ell_over_ell_c, *rest)
    _, _, Fb, Fc = robust_partials(a, b, c)
    return (Fb * b + 3.0 * Fc * c) / ell_over_ell_c


def _df_dtau_g(omega, ell_over_ell_c, tau_g, *rest):
    omega = complex(omega)
    a, b, c, *_ = coefficients(omega, ell_over_ell_c, tau_g, *rest)
    _, Fa, Fb, _ = robust_partials(a, b, c)
    return -(Fa * (a - omega) + Fb * b) / tau_g


f, df_domega, f_mp, df_domega_mp, log_f, dlog_f_domega = make_evaluators(
    coefficients, coefficients_mp, coeff_many=coefficients)


class RodPG(RodModel):
    """Proprio-graviceptive rod model ``rod-pg`` (thesis 3.3.3, (3.52)-(3.63), B.2.7)."""

    name = "rod-pg"
    description = ("proprio-graviceptive rod (α = 0, β, η > 0): flutter at a critical length "
                   "that proprioceptive delay and memory shift")
    reference = "thesis Section 3.3.3, (3.52)-(3.63), Fig. 3.6, Fig. 3.7c, Appendix B.2.7"
    parameters = (P.ELL, P.TAU_G, P.TAU_R, P.TAU_M, P.TAU_RP, P.TAU_MP, P.BETA, P.ETA,
                  P.RADIUS, P.YOUNG, P.DENSITY, P.GRAVITY)
    equation_parameters = EQUATION_PARAMETERS

    def characteristic(self) -> CharacteristicEquation:
        """Normalised Airy determinant π/(2k) × (3.60), k³ = c/a, of ω̂ = ω τr."""
        return self._equation(
            name="rod-pg (3.60)", f=f, df_domega=df_domega, f_mp=f_mp,
            df_domega_mp=df_domega_mp, log_f=log_f, dlog_f_domega=dlog_f_domega,
            f_and_df=f.both, f_and_df_mp=f_mp.both, log_f_and_dlog=log_f.both,
            df_dparams={"ell_over_ell_c": _df_dell_over_ell_c, "tau_g": _df_dtau_g},
            proofs=pg_proofs, f_acb=ball.pg_acb, unstable_radius=pg_unstable_radius, radius_estimate=ball.pg_radius_estimate, singular_points=pg_singular_points,
            expression=("pi/(2k) [Ai(x0)(b Bi(x1) + 2 a k Bi'(x1)) - "
                        "Bi(x0)(b Ai(x1) + 2 a k Ai'(x1))], k^3 = c/a, "
                        "x1 = b^2/(4 a^2 k^2), x0 = x1 - k, (a, b, c) of (3.59), tau_s = tau_r"))

    def simulate(self, t_end: float | None = None):
        """3D nonlinear rod (3.20)-(3.21) with α = 0 from a near-planar start (Fig. 3.5)."""
        from models.rods.simulation_models import PHYSICAL_PG, rod3d_simulation
        return rod3d_simulation(self, t_end, PHYSICAL_PG)

    def derivation_checks(self):
        from models.rods.checks import pg_checks
        return pg_checks()
