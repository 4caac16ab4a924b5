"""Graviceptive rod (α = η = 0, β > 0), planar and 3D — thesis Section 3.3.1, (3.22)-(3.42).

Time-harmonic modes θ̂ = Θ(ŝ) e^{ω t̂} (t̂ = t/τr, ŝ = s/ℓ) of (3.30)-(3.31) solve

    Θ'' + c Θ' + y (1 − ŝ) Θ = 0,   Θ(0) = 0,   Θ'(1) + c Θ(1) = 0,            (3.33)

with c = β μ τ2 e^{−ω}/(ω² + τ1 ω) and y, μ, τ1, τ2 of (3.29); in the notation of
:mod:`models.rods.evaluate` this is (a, b, c) = (1, c, y).  The characteristic function is
the normalised boundary determinant F = π/(2 y^{1/3}) × (3.35).  The 3D linearisation
(3.37)-(3.42) gives two copies of the same problem (a derivation check).
"""
from __future__ import annotations

import math

import mpmath

from continuation.equation.characteristic import CharacteristicEquation
from models.rods import parameters as P
from models.rods.common import RodModel
from models.rods.evaluate import exp, make_evaluators, robust_partials
from models.rods import ball
from models.rods.proofs import gravi_proofs, gravi_unstable_radius
from models.rods.greenhill import alpha0, alpha0_bessel

EQUATION_PARAMETERS = ("ell_over_ell_c", "tau_g", "tau_r", "tau_m", "beta", "r", "E", "rho",
                       "g")


def groups(ell_over_ell_c, tau_g, tau_r, tau_m, beta, r, E, rho, g):
    """(y, μ, τ1, τ2) of (3.29) from the equation's parameters (floats)."""
    ell = ell_over_ell_c * P.critical_length(E, r, rho, g)
    return (alpha0() * ell_over_ell_c ** 3, ell / r, tau_r / tau_m,
            tau_r ** 2 / (tau_g * tau_m))


def coefficients(omega, ell_over_ell_c, tau_g, tau_r, tau_m, beta, r, E, rho, g):
    """(a, b, c) of (3.33) in the form a Θ'' + b Θ' + c(1−ŝ)Θ = 0, and their ω-derivatives."""
    y, mu, tau1, tau2 = groups(ell_over_ell_c, tau_g, tau_r, tau_m, beta, r, E, rho, g)
    den = omega * (omega + tau1)
    b = beta * mu * tau2 * exp(-omega) / den
    db = -b * (1.0 + (2.0 * omega + tau1) / den)
    return 1.0, b, y, 0.0, db, 0.0


def coefficients_mp(omega, ell_over_ell_c, tau_g, tau_r, tau_m, beta, r, E, rho, g):
    """:func:`coefficients` in mpmath (α0 and ℓc at the working precision)."""
    a0 = alpha0_bessel(mpmath.mp.dps + 5)
    ell_c = mpmath.cbrt(a0 * E * r ** 2 / (4 * rho * g))
    y = a0 * ell_over_ell_c ** 3
    mu = ell_over_ell_c * ell_c / r
    tau1 = tau_r / tau_m
    tau2 = tau_r ** 2 / (tau_g * tau_m)
    den = omega * (omega + tau1)
    b = beta * mu * tau2 * mpmath.exp(-omega) / den
    db = -b * (1 + (2 * omega + tau1) / den)
    return mpmath.mpf(1), b, y, mpmath.mpf(0), db, mpmath.mpf(0)


def _df_dell_over_ell_c(omega, ell_over_ell_c, *rest):
    """∂F/∂(ℓ/ℓc): b ∝ ℓ, c = y ∝ ℓ³."""
    a, b, c, *_ = coefficients(complex(omega), ell_over_ell_c, *rest)
    _, _, Fb, Fc = robust_partials(a, b, c)
    return (Fb * b + 3.0 * Fc * c) / ell_over_ell_c


def _df_dtau_g(omega, ell_over_ell_c, tau_g, *rest):
    """∂F/∂τg: b ∝ 1/τg."""
    a, b, c, *_ = coefficients(complex(omega), ell_over_ell_c, tau_g, *rest)
    _, _, Fb, _ = robust_partials(a, b, c)
    return -Fb * b / tau_g


f, df_domega, f_mp, df_domega_mp, log_f, dlog_f_domega = make_evaluators(
    coefficients, coefficients_mp, coeff_many=coefficients)


class RodGravi(RodModel):
    """Graviceptive rod model ``rod-gravi`` (thesis 3.3.1, (3.22)-(3.42))."""

    name = "rod-gravi"
    description = ("graviceptive rod (α = η = 0): flutter of the straight shoot at a critical "
                   "length; planar and 3D linearisations coincide")
    reference = "thesis Section 3.3.1, (3.22)-(3.42), Fig. 3.3, Fig. 3.7a"
    parameters = (P.ELL, P.TAU_G, P.TAU_R, P.TAU_M, P.BETA, P.RADIUS, P.YOUNG, P.DENSITY,
                  P.GRAVITY)
    equation_parameters = EQUATION_PARAMETERS

    def characteristic(self) -> CharacteristicEquation:
        """Normalised Airy determinant π/(2 y^{1/3}) × (3.35) as a function of ω̂ = ω τr."""
        return self._equation(
            name="rod-gravi (3.35)", f=f, df_domega=df_domega, f_mp=f_mp,
            df_domega_mp=df_domega_mp, log_f=log_f, dlog_f_domega=dlog_f_domega,
            f_and_df=f.both, f_and_df_mp=f_mp.both, log_f_and_dlog=log_f.both,
            df_dparams={"ell_over_ell_c": _df_dell_over_ell_c, "tau_g": _df_dtau_g},
            proofs=gravi_proofs, f_acb=ball.gravi_acb, unstable_radius=gravi_unstable_radius, radius_estimate=ball.radius_estimate, singular_points=ball.gravi_singular_points,
            expression=("pi/(2 y^(1/3)) [Ai(x0)(c Bi(x1) + 2 y^(1/3) Bi'(x1)) - "
                        "Bi(x0)(c Ai(x1) + 2 y^(1/3) Ai'(x1))], "
                        "c = beta mu tau2 exp(-w)/(w^2 + tau1 w), "
                        "x(s) = (c^2/4 - y(1-s))/y^(2/3)"))

    #: ``motility simulate rod-gravi --dimension 2|3``
    simulation_dimensions = (2, 3)

    def simulate(self, t_end: float | None = None, dimension: int = 2):
        """Quasi-static nonlinear rod: planar (3.22)-(3.24) (``dimension=2``, Fig. 3.3) or the
        3D rod (3.20)-(3.21) with η = 0 from a near-pendular start (``dimension=3``)."""
        from models.rods.simulation_models import planar_simulation, rod3d_simulation, PHYSICAL
        if dimension == 2:
            return planar_simulation(self, t_end)
        if dimension == 3:
            return rod3d_simulation(self, 60 * 3600.0 if t_end is None else t_end, PHYSICAL,
                                    eta=0.0)
        raise ValueError(f"dimension must be one of {', '.join(map(str, self.simulation_dimensions))}; "
                         f"got {dimension!r}")

    def derivation_checks(self):
        from models.rods.checks import gravi_checks
        return gravi_checks()
