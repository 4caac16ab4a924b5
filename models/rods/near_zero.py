"""The rods' root families at essential singularities of their Airy determinants.

Both determinants F(a, b, c) of :mod:`models.rods.evaluate` are entire in (a, b, c) for a ≠ 0
but carry the factor e^{b/(2a)}: they have an essential singularity wherever b/a is infinite,
and roots accumulate there (a singular perturbation of a Θ'' + b Θ' + c (1 − s) Θ = 0 as
a/b → 0).

- rod-gravi (3.35), a = 1: b = β μ τ2 e^{−ω̂}/(ω̂(ω̂ + τ1)) is infinite at ω̂ = 0 and ω̂ = −τ1.
  The *near-zero family* accumulates at ω̂ = 0; its top members are unstable at small τg.
- rod-pg (3.60): a(ω̂) = ω̂ + η (τr/τg) e^{−ω̂ τ̄r/τr}/(ω̂ τ̄m/τr + 1) is the proprioceptive
  factor, whose zeros are the roots of the microgravity equation (3.47) (rod-micro, q = 0);
  b is finite at ω̂ = 0 (c = ω̂ y vanishes there, which F tolerates).  The family accumulates
  at each zero of a(ω̂), so below the microgravity critical growth time τg* ≈ 3.52 h, where a
  zero of a has Re ω̂ > 0, infinitely many roots of (3.60) are unstable.
- rod-micro is the quasi-polynomial (3.47) itself: no essential singularity, no such family.

:func:`pg_singular_points` lists the singular points of (3.60) that contours must avoid (the
model's ``singular_points``).
"""
from __future__ import annotations

import functools
import math

from continuation.equation.characteristic import CharacteristicEquation
from continuation.roots.box import roots_in_box


def _proprioceptive(omega, eta_gamma, rrp, rmp):
    """(ω(rmp ω + 1) + ηγ e^{−rrp ω}, its ω-derivative): a(ω) times (rmp ω + 1)."""
    import cmath
    e = eta_gamma * cmath.exp(-rrp * omega)
    return omega * (rmp * omega + 1.0) + e, 2.0 * rmp * omega + 1.0 - rrp * e


@functools.lru_cache(maxsize=256)
def proprioceptive_zeros(tau_g: float, tau_r: float, tau_rp: float, tau_mp: float,
                         eta: float, re_min: float = -1.0) -> tuple[complex, ...]:
    """Zeros ω̂ of a(ω̂) of (3.59) with Re ω̂ ≥ ``re_min`` (τs = τr), conjugates included.

    a(ω̂)(ω̂ τ̄m/τr + 1) = ω̂(ω̂ τ̄m/τr + 1) + η (τr/τg) e^{−ω̂ τ̄r/τr} is the microgravity
    characteristic function (3.47).  On Re ω̂ ≥ re_min its exponential term is at most
    A = η (τr/τg) e^{−re_min τ̄r/τr}, so a zero has |ω̂|(|ω̂| τ̄m/τr − 1) ≤ A, which bounds the
    box searched (all zeros in it are found by :func:`continuation.roots.box.roots_in_box`).
    """
    if eta == 0:
        return ()
    eta_gamma = eta * tau_r / tau_g
    rrp, rmp = tau_rp / tau_r, tau_mp / tau_r
    bound = eta_gamma * math.exp(-re_min * rrp)
    if rmp > 0:
        radius = (1.0 + math.sqrt(1.0 + 4.0 * rmp * bound)) / (2.0 * rmp)
    else:
        radius = bound
    radius = 1.05 * radius + 0.1
    equation = CharacteristicEquation(
        name="proprioceptive factor of (3.59)", parameters=(), values={},
        f=lambda w: _proprioceptive(complex(w), eta_gamma, rrp, rmp)[0],
        df_domega=lambda w: _proprioceptive(complex(w), eta_gamma, rrp, rmp)[1])
    # a box edge on the real axis would halve real zeros: the box is shifted off it
    box = (re_min, radius, -radius - 0.0137, radius + 0.0113)
    return tuple(r.omega for r in roots_in_box(equation.bind(), box).roots
                 for _ in range(r.multiplicity))


def pg_singular_points(ell_over_ell_c, tau_g, tau_r, tau_m, tau_rp, tau_mp, beta, eta, *rest):
    """Singular points of (3.60) in ω̂: ω̂ = 0 (where the Airy form has c = 0), the poles of b
    and a (ω̂ = −τr/τm, −τr/τ̄m) and the zeros of a(ω̂) with Re ω̂ ≥ −1 (essential
    singularities, where roots accumulate)."""
    poles = (0.0, -tau_r / tau_m) + ((-tau_r / tau_mp,) if tau_mp > 0 else ())
    return poles + proprioceptive_zeros(float(tau_g), float(tau_r), float(tau_rp),
                                        float(tau_mp), float(eta))
