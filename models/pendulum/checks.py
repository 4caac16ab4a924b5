"""Derivation checks for the spring-pendulum models (thesis section 3.1, appendix B.2.4-B.2.5).

Each check is done by sympy and returns a :class:`continuation.DerivationCheck`.
"""
from __future__ import annotations


import sympy

from continuation.records import DerivationCheck
from models.compile import OMEGA
from models.delay import DelayEquations, Memory, is_constant_multiple, t

q, ell, B, tau_g, tau_r, tau_m, beta = sympy.symbols("q ell B tau_g tau_r tau_m beta", positive=True)
y, tau1, tau2, xi = sympy.symbols("y tau1 tau2 xi", positive=True)
a, b = sympy.symbols("a b", positive=True)
theta = sympy.Function("theta")
theta0 = sympy.Function("theta0")
M = sympy.Function("M")


def _check(name, identity, residual, reference, detail=""):
    ok = sympy.simplify(residual) == 0
    return DerivationCheck(name=name, identity=identity, passed=bool(ok), reference=reference,
                           detail=detail if ok else f"residual {sympy.simplify(residual)}")


def check_35_from_balance() -> DerivationCheck:
    """Differentiate (3.1)-(3.2) in time and insert (3.3): gives (3.5)."""
    balance = B * (theta(t) - theta0(t)) - q * ell ** 2 / 2 * sympy.sin(theta(t))
    theta0_dot = sympy.solve(sympy.diff(balance, t), sympy.diff(theta0(t), t))[0]
    y_phys = q * ell ** 2 / (2 * B)
    expected = sympy.diff(theta(t), t) * (1 - y_phys * sympy.cos(theta(t)))
    return _check("(3.5) from (3.1)-(3.3)", "θ0' = θ'(1 − qℓ²/(2B) cos θ), θ0' = −β/τg·Memory",
                  theta0_dot - expected, "3.1-3.5")


def check_36_from_35() -> DerivationCheck:
    """Differentiate (3.5) once more, using the kernel ODE M' = (sin θ(t−τr) − M)/τm."""
    th, thd, thdd, th_lag, mem = sympy.symbols("theta thetadot thetaddot theta_lag Mem")
    lhs35 = thd * (1 - y * sympy.cos(th))
    d_lhs = thdd * (1 - y * sympy.cos(th)) + y * thd ** 2 * sympy.sin(th)   # d/dt of lhs35
    mem_from_35 = -tau_g * lhs35 / beta
    d_rhs = -(beta / tau_g) * (sympy.sin(th_lag) - mem_from_35) / tau_m
    eq36 = ((1 - y * sympy.cos(th)) * (thdd + thd / tau_m) + y * thd ** 2 * sympy.sin(th)
            + beta / (tau_g * tau_m) * sympy.sin(th_lag))
    return _check("(3.6) from (3.5)", "(1−y cos θ)(θ''+θ'/τm) + y θ'² sin θ + β/(τgτm) sin θ(t−τr) = 0",
                  (d_lhs - d_rhs) - eq36, "3.5-3.6")


def check_linearisation_37() -> DerivationCheck:
    """Linearising (3.6) about θ = 0 gives (3.7)."""
    eps = sympy.Symbol("epsilon")
    th, thd, thdd, th_lag = sympy.symbols("theta thetadot thetaddot theta_lag")
    eq36 = ((1 - y * sympy.cos(eps * th)) * (eps * thdd + eps * thd / tau_m)
            + y * eps ** 2 * thd ** 2 * sympy.sin(eps * th) + beta / (tau_g * tau_m) * sympy.sin(eps * th_lag))
    linear = sympy.diff(eq36, eps).subs(eps, 0)
    eq37 = (1 - y) * (thdd + thd / tau_m) + beta / (tau_g * tau_m) * th_lag
    return _check("linearisation (3.7)", "d/dε (3.6)[εθ] at ε=0 equals (3.7)", linear - eq37, "3.7")


def check_dimensionless_39() -> DerivationCheck:
    """t = τr t̂ turns (3.7) into (3.9) with (3.8); the char. equation becomes (3.11)."""
    w_hat = sympy.Symbol("omega_hat")
    physical = DelayEquations(
        states=[theta],
        rhs=[-(beta / tau_g) * Memory(sympy.sin(theta(t)), tau_m, tau_r) / (1 - (q * ell ** 2 / (2 * B))
                                                                           * sympy.cos(theta(t)))],
        parameters=[q, ell, B, beta, tau_g, tau_r, tau_m])
    delta_phys = physical.characteristic_expression().subs(OMEGA, w_hat / tau_r)
    eq311 = ((1 - y) * (w_hat ** 2 + tau1 * w_hat) * sympy.exp(w_hat) + beta * tau2).subs(
        {y: q * ell ** 2 / (2 * B), tau1: tau_r / tau_m, tau2: tau_r ** 2 / (tau_g * tau_m)})
    ok = is_constant_multiple(delta_phys, eq311, w_hat)
    return DerivationCheck("dimensionless form (3.8)-(3.9)",
                           "Δ_physical(ω̂/τr) ∝ (3.11) with y=qℓ²/2B, τ1=τr/τm, τ2=τr²/(τgτm)",
                           ok, reference="3.7-3.9, 3.11")


def check_characteristic_311(model) -> DerivationCheck:
    """The characteristic function generated from the model's equations is (3.11)."""
    generated = model.equations.characteristic_expression()
    eq311 = (1 - y) * (OMEGA ** 2 + tau1 * OMEGA) * sympy.exp(OMEGA) + beta * tau2
    return DerivationCheck("characteristic equation (3.11)",
                           "det(ωI − A(ω)) generated from (3.5) ∝ (1−y)(ω²+τ1ω)e^ω + βτ2",
                           is_constant_multiple(generated, eq311), reference="3.11",
                           detail=f"generated: {sympy.sstr(generated)}")


def check_hopf_310() -> DerivationCheck:
    """(3.10): with τ1 = ξ tan ξ and y = 1 − β(τ2/τ1) sin ξ/ξ, Δ(iξ) = 0 (both parts)."""
    t1 = xi * sympy.tan(xi)
    ystar = 1 - beta * tau2 / t1 * sympy.sin(xi) / xi
    delta = (1 - ystar) * ((sympy.I * xi) ** 2 + t1 * sympy.I * xi) * sympy.exp(sympy.I * xi) + beta * tau2
    delta = sympy.expand_complex(sympy.expand(delta))
    re, im = sympy.simplify(sympy.re(delta)), sympy.simplify(sympy.im(delta))
    return _check("Hopf point (3.10)", "Δ(iξ*; y*) = 0 when ξ* = τ1 cot ξ*", sympy.Abs(re) + sympy.Abs(im),
                  "3.10, B.38-B.39")


def check_b40() -> DerivationCheck:
    """(B.40): at y = 1 − βτ2 e^{−ω̃}/(2ω̃ + τ1) the real root ω̃ is double."""
    w = sympy.sqrt(1 + (tau1 / 2) ** 2) - (1 + tau1 / 2)
    yb = 1 - beta * tau2 * sympy.exp(-w) / (2 * w + tau1)
    delta = (1 - y) * (OMEGA ** 2 + tau1 * OMEGA) * sympy.exp(OMEGA) + beta * tau2
    residual = sympy.Abs(delta.subs({y: yb, OMEGA: w})) + sympy.Abs(sympy.diff(delta, OMEGA).subs({y: yb, OMEGA: w}))
    return _check("real-root merger (B.40)", "Δ(ω̃) = Δ'(ω̃) = 0 at y of (B.40)", sympy.simplify(residual),
                  "B.40")


def check_lemma_b213() -> DerivationCheck:
    """Lemma B.2.13: at b = b_a = (a + 2ω̃)e^{ω̃} the two real roots of (B.34) coincide at ω̃."""
    w = (sympy.sqrt(4 + a ** 2) - a - 2) / 2
    ba = (a + 2 * w) * sympy.exp(w)
    delta = (OMEGA ** 2 + a * OMEGA) * sympy.exp(OMEGA) + b
    residual = [sympy.simplify(e.subs({b: ba, OMEGA: w})) for e in (delta, sympy.diff(delta, OMEGA))]
    return _check("Lemma B.2.13 b_a", "(B.34) and its ω-derivative vanish at (ω̃, b_a)",
                  sum(sympy.Abs(r) for r in residual), "B.36-B.37")


def check_lemma_b212() -> DerivationCheck:
    """Lemma B.2.12(ii): at a = a_b = b sin ξ/ξ with ξ² = b cos ξ, ±iξ are roots of (B.34)."""
    bb = xi ** 2 / sympy.cos(xi)
    ab = bb * sympy.sin(xi) / xi
    delta = ((sympy.I * xi) ** 2 + ab * sympy.I * xi) * sympy.exp(sympy.I * xi) + bb
    delta = sympy.expand_complex(sympy.expand(delta))
    return _check("Lemma B.2.12 a_b", "Δ(iξ_b; a_b) = 0", sympy.Abs(sympy.simplify(sympy.re(delta)))
                  + sympy.Abs(sympy.simplify(sympy.im(delta))), "B.34")


def check_augmented_system(model) -> DerivationCheck:
    """The time stepper's system (memory as an auxiliary ODE) has the same characteristic roots:
    det(ωI − Σ A_j e^{−ωτ_j}) of the augmented system = (3.11)·e^{−ω}/(1 − y)."""
    import numpy as np
    system = model.rhs()
    bound = model.characteristic().bind()
    rng = np.random.default_rng(0)
    worst = 0.0
    for w in rng.normal(size=4) + 1j * rng.normal(size=4):
        det_aug = np.linalg.det(system.characteristic_matrix(w))
        v = model.values
        expected = bound.f(w) * np.exp(-w) / (1 - v["y"])
        worst = max(worst, abs(det_aug - expected) / abs(expected))
    return DerivationCheck("stepper system ↔ (3.11)",
                           "det of the augmented (θ, memory) system = (3.11)·e^{−ω}/(1−y)",
                           worst < 1e-10, reference="3.5, B.58-B.59",
                           detail=f"max relative difference {worst:.1e} at 4 random ω")


def pendulum_checks(model) -> list[DerivationCheck]:
    return [check_35_from_balance(), check_36_from_35(), check_linearisation_37(),
            check_dimensionless_39(), check_characteristic_311(model), check_hopf_310(),
            check_b40(), check_lemma_b212(), check_lemma_b213(), check_augmented_system(model)]


def discrete_checks(model) -> list[DerivationCheck]:
    generated = model.equations.characteristic_expression()
    expected = (1 - y) * OMEGA * sympy.exp(OMEGA) + beta * tau2 / tau1
    char = DerivationCheck("characteristic equation of (3.12)",
                           "generated ∝ (1−y) ω e^ω + β τ2/τ1", is_constant_multiple(generated, expected),
                           reference="3.12", detail=f"generated: {sympy.sstr(generated)}")
    y0 = 1 - 2 / sympy.pi * tau2 / tau1 * beta
    at = expected.subs({y: y0, OMEGA: sympy.I * sympy.pi / 2})
    hopf = _check("Hopf point (3.13)", "Δ(iπ/2; y0*) = 0 with y0* = 1 − (2/π)(τ2/τ1)β",
                  sympy.expand_complex(at), "3.13")
    # τm → 0 (τ1 → ∞ at fixed τ2/τ1 = τr/τg): y* of (3.10) tends to y0* of (3.13)
    from models.pendulum.model import discrete_hopf_closed_form, hopf_closed_form
    ratio, beta_v = 0.01, 0.8
    gaps = [abs(hopf_closed_form(t1v, ratio * t1v, beta_v)[0] - discrete_hopf_closed_form(t1v, ratio * t1v, beta_v))
            for t1v in (1e2, 1e4, 1e6)]
    limit = DerivationCheck("τm → 0 limit", "y*(3.10) → y0*(3.13) as τ1 → ∞ with τ2/τ1 fixed",
                            gaps[2] < gaps[1] < gaps[0] and gaps[2] < 1e-7, reference="3.12-3.13",
                            detail="gaps " + ", ".join(f"{g:.1e}" for g in gaps) + " at τ1 = 1e2, 1e4, 1e6")
    return [char, hopf, limit]


__all__ = ["pendulum_checks", "discrete_checks"]
