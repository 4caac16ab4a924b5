"""Proprioception in microgravity (thesis section 3.3.2, appendix B.2.6).

With q = 0 and β = 0 the planar rod (3.43) has θ' = u1* (torque-free tip), so the curvature
u := θ' at every material point obeys, independently of s,

    u'(t) = −(η/τg) Memory(u, τ̄m, τ̄r)                          (3.43b)

and, differentiating once more, (3.44): u'' + u'/τ̄m + η/(τ̄m τg) u(t − τ̄r) = 0.
Its characteristic equation in ω̂ = ω τ̄r is that of (3.47):

    (ω̂² + (τ̄r/τ̄m) ω̂) e^{ω̂} + η τ̄r²/(τ̄m τg) = 0.

The 3D case (3.50) gives two decoupled copies (u1, u2).
"""
from __future__ import annotations

import math
from functools import cached_property

import sympy

from continuation.records import DerivationCheck
from models.base import Model, Parameter
from models.compile import OMEGA, characteristic_from_sympy
from models.delay import DelayEquations, Memory, is_constant_multiple, t
from models.rods.parameters import TAU_MP_RANGE_TEXT, check_memory_ratio

MINUTE, HOUR = 60.0, 3600.0

eta, tau_rp, tau_mp, tau_g, r = sympy.symbols("eta tau_rp tau_mp tau_g r", positive=True)
u = sympy.Function("u")
u1, u2 = sympy.Function("u1"), sympy.Function("u2")
xi = sympy.Symbol("xi", positive=True)


class RodMicro(Model):
    name = "rod-micro"
    description = "planar/3D rod with proprioception only, in microgravity (q = 0, β = 0)"
    reference = "thesis (3.43)-(3.51), (B.41)-(B.45)"
    parameters = (
        Parameter("eta", "1", 20.0, 0.0, math.inf, "proprioceptive sensitivity", "η", low_open=True),
        Parameter("tau_rp", "s", 12 * MINUTE, 0.0, math.inf, "proprioceptive delay τ̄r", "τ̄r", low_open=True),
        Parameter("tau_mp", "s", 12 * MINUTE, 0.0, math.inf,
                  f"proprioceptive memory τ̄m; {TAU_MP_RANGE_TEXT} (outside, the stability "
                  "certificate of (3.47) does not resolve the roots)", "τ̄m", low_open=True),
        Parameter("tau_g", "s", 20 * HOUR, 0.0, math.inf, "growth time", "τg", low_open=True),
        Parameter("r", "m", 0.5e-3, 0.0, math.inf, "cross-sectional radius (does not enter; see the "
                  "(3.51) check)", "r", low_open=True),
    )
    default_hopf_parameter = "tau_g"
    search_box = default_box = (-6.0, 1.0, 0.0, 40.0)

    def check_consistency(self, values) -> None:
        check_memory_ratio(values["tau_rp"], values["tau_mp"])

    @cached_property
    def equations(self) -> DelayEquations:
        """(3.43b) with θ' = u, in SI time."""
        rhs = -(eta / tau_g) * Memory(u(t), tau_mp, tau_rp)
        return DelayEquations(states=[u], rhs=[rhs], parameters=[eta, tau_rp, tau_mp, tau_g])

    def characteristic_expression(self) -> sympy.Expr:
        """Generated Δ(ω) with ω = ω̂/τ̄r, normalised to (3.47)'s form."""
        w_hat = sympy.Symbol("omega_hat")
        physical = self.equations.characteristic_expression().subs(OMEGA, w_hat / tau_rp)
        return sympy.expand(physical.subs(w_hat, OMEGA))

    def characteristic(self):
        expr = sympy.expand(self.characteristic_expression())
        # normalise so that the ω̂² e^{ω̂} coefficient is 1 (the form of (3.47))
        lead = expr.coeff(OMEGA ** 2 * sympy.exp(OMEGA))
        expr = sympy.expand(expr / lead)
        return characteristic_from_sympy(
            expr, OMEGA, [eta, tau_rp, tau_mp, tau_g], self.values, name="rod-micro (3.47)",
            kind="quasi-polynomial", delays=("1",), time_unit=lambda v: v["tau_rp"])

    def rhs(self):
        """Curvature at one material point, memory as an auxiliary ODE (SI time)."""
        return self.equations.delay_system(self.values, name=self.name, time_unit=1.0)

    def derivation_checks(self):
        return micro_checks(self)


def tau_g_star(eta_value: float, tau_rp_value: float, tau_mp_value: float) -> float:
    """(3.48): τg* = η τ̄r sin ξ*/ξ*, ξ* the root of ξ tan ξ = τ̄r/τ̄m in (0, π/2)."""
    from scipy.optimize import brentq
    ratio = tau_rp_value / tau_mp_value
    x = brentq(lambda s: s * math.sin(s) - ratio * math.cos(s), 1e-15, math.pi / 2)
    return eta_value * tau_rp_value * math.sin(x) / x


def tau_g_tilde(eta_value: float, tau_rp_value: float, tau_mp_value: float) -> float:
    """(3.49): τ̃g = η τ̄r² e^{−ω0}/(2ω0 τ̄m + τ̄r)."""
    w0 = math.sqrt(1 + tau_rp_value ** 2 / (4 * tau_mp_value ** 2)) - (1 + tau_rp_value / (2 * tau_mp_value))
    return eta_value * tau_rp_value ** 2 * math.exp(-w0) / (2 * w0 * tau_mp_value + tau_rp_value)


def micro_checks(model: RodMicro) -> list[DerivationCheck]:
    checks = []
    # (3.44) from (3.43b): differentiate, use the kernel ODE M' = (u(t − τ̄r) − M)/τ̄m
    ud, udd, u_lag, mem = sympy.symbols("udot uddot u_lag Mem")
    mem_from = -tau_g * ud / eta
    d_rhs = -(eta / tau_g) * (u_lag - mem_from) / tau_mp
    eq344 = udd + ud / tau_mp + eta / (tau_mp * tau_g) * u_lag
    ok = sympy.simplify((udd - d_rhs) - eq344) == 0
    checks.append(DerivationCheck("(3.44) from (3.43)", "u'' + u'/τ̄m + η/(τ̄m τg) u(t−τ̄r) = 0 with u = θ'",
                                  ok, reference="3.43-3.44"))
    eq351_printed = udd + ud / tau_mp + eta / (r * tau_g * tau_mp) * u_lag
    differs = sympy.simplify(eq351_printed - eq344) != 0
    checks.append(DerivationCheck(
        "(3.51) as printed", "(3.50) differentiated gives (3.44), not (3.51)'s η/(r τg τ̄m)",
        ok and differs, reference="3.50-3.51",
        detail="transcription glitch: the stray 1/r in (3.51) is dimensionally wrong (η is "
               "dimensionless, u is a curvature on both sides); (B.41) repeats it, (3.44) and (B.42) do not"))
    generated = model.characteristic_expression()
    eq347 = (OMEGA ** 2 + tau_rp / tau_mp * OMEGA) * sympy.exp(OMEGA) + eta * tau_rp ** 2 / (tau_mp * tau_g)
    checks.append(DerivationCheck("characteristic equation of (3.47)",
                                  "generated ∝ (ω̂² + (τ̄r/τ̄m)ω̂)e^{ω̂} + ητ̄r²/(τ̄m τg)",
                                  is_constant_multiple(generated, eq347), reference="3.45-3.47",
                                  detail=f"generated: {sympy.sstr(generated)}"))
    # (3.48): τ̄r/τ̄m = ξ tan ξ, τg = η τ̄r sin ξ/ξ ⇒ Δ(iξ) = 0
    subs = {tau_mp: tau_rp / (xi * sympy.tan(xi)), tau_g: eta * tau_rp * sympy.sin(xi) / xi}
    at = sympy.expand_complex(sympy.expand(eq347.subs(subs).subs(OMEGA, sympy.I * xi)))
    res = sympy.simplify(sympy.Abs(sympy.simplify(sympy.re(at))) + sympy.Abs(sympy.simplify(sympy.im(at))))
    checks.append(DerivationCheck("τg* (3.48)", "Δ(iξ*) = 0 at τg = ητ̄r sin ξ*/ξ*, ξ* tan ξ* = τ̄r/τ̄m",
                                  res == 0, reference="3.48, B.45"))
    # (3.49): double real root at ω0 when τg = τ̃g
    w0 = sympy.sqrt(1 + tau_rp ** 2 / (4 * tau_mp ** 2)) - (1 + tau_rp / (2 * tau_mp))
    tilde = eta * tau_rp ** 2 * sympy.exp(-w0) / (2 * w0 * tau_mp + tau_rp)
    double = [sympy.simplify(e.subs(tau_g, tilde).subs(OMEGA, w0)) for e in (eq347, sympy.diff(eq347, OMEGA))]
    checks.append(DerivationCheck("τ̃g (3.49)", "Δ(ω0) = Δ'(ω0) = 0 at τg = τ̃g (Lemma B.2.13)",
                                  all(d == 0 for d in double), reference="3.49, B.36-B.37"))
    # 3D (3.50): two decoupled copies
    three_d = DelayEquations(states=[u1, u2],
                             rhs=[-(eta / tau_g) * Memory(u1(t), tau_mp, tau_rp),
                                  -(eta / tau_g) * Memory(u2(t), tau_mp, tau_rp)],
                             parameters=[eta, tau_rp, tau_mp, tau_g])
    planar = model.equations.characteristic_expression()
    checks.append(DerivationCheck("3D case (3.50)-(3.51)", "Δ_3D ∝ Δ_planar²",
                                  is_constant_multiple(three_d.characteristic_expression(), planar ** 2),
                                  reference="3.50-3.51"))
    return checks
