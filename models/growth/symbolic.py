"""Chapter-2 derivation checks (sympy): the linear law (2.30) for Examples 3-5, Example 1's P
and t* (2.33), Example 2's P (2.42, with its glitch) and t* (2.43), the shoot's inverse motion
(B.57), and the limits of the lignification law (2.72)."""
from __future__ import annotations

import sympy as sp

from continuation.records import DerivationCheck

__all__ = ["derivation_checks"]


def derivation_checks() -> list[DerivationCheck]:
    z, t, S, s = sp.symbols("zeta t S s", real=True)
    k, k1, lg, l1, l0, tg, tl, E0, E1 = sp.symbols("k k_1 ell_g ell_1 ell_0 tau_g tau_ell E_0 E_1",
                                                   positive=True)
    out = []
    profiles = {3: 2 * k * z / lg, 4: k * (1 - sp.cos(2 * sp.pi * z / lg)),
                5: 2 * k / lg * (1 - sp.cos(2 * sp.pi * z / lg)) * z}
    ok = all(sp.simplify(sp.integrate(F, (z, 0, lg)) - k * lg) == 0 for F in profiles.values())
    out.append(DerivationCheck("linear growth", "∫_0^ℓg F = k ℓg for Examples 3-5", ok,
                               "so ℓv = ℓ0 + ℓg k t for ℓ0 ≥ ℓg", "2.30, 2.47-2.49"))
    # Example 1: zone [P, ℓ0] grown uniformly since 0 has length ℓg
    P = sp.symbols("P")
    P1 = sp.solve(sp.Eq((l0 - P) * sp.exp(k * t), lg), P)[0]
    ok1 = sp.simplify(P1 - (l0 - lg * sp.exp(-k * t))) == 0
    tstar = sp.log(lg / (l0 - S)) / k
    ok1 &= sp.simplify(P1.subs(t, tstar) - S) == 0
    out.append(DerivationCheck("Example 1 P, t*", "(ℓ0 − P)e^{kt} = ℓg gives (2.33) and t* = P⁻¹",
                               bool(ok1), "", "2.32-2.33"))
    # Example 2 first branch: zone = native basal + migrants + apical
    balance = (l0 - l1 - P) * sp.exp(k * t) + l1 * k1 / k * (sp.exp(k * t) - 1) + l1 - lg
    P2 = sp.solve(sp.Eq(balance, 0), P)[0]
    corrected = l0 - (lg - l1 * (1 - k1 / k) * (1 - sp.exp(k * t))) * sp.exp(-k * t)
    printed = l0 - (lg - l1 * (1 - k1 / k * (1 - sp.exp(k * t)))) * sp.exp(-k * t)
    ok2 = sp.simplify(P2 - corrected) == 0 and sp.simplify(P2 - printed) != 0
    t2 = sp.log((k1 * l1 + k * (lg - l1)) / (k1 * l1 + k * (l0 - l1 - S))) / k
    ok2 &= sp.simplify(corrected.subs(t, t2) - S) == 0
    out.append(DerivationCheck("Example 2 P (first branch)",
                               "zone length balance gives ℓ0 − [ℓg − ℓ1(1 − k1/k)(1 − e^{kt})]e^{−kt}",
                               bool(ok2), "thesis misprint: (2.42) prints ℓ1(1 − (k1/k)(1 − e^{kt})); "
                               "the corrected form inverts to (2.43) as printed", "2.41-2.43"))
    # B.57 inverts B.55 in the exited region (linear ℓ after t*(0))
    ell = lambda tt: lg + lg / tg * (tt - tg * sp.log(lg / l0))       # ℓ0 < ℓg branch of (B.56)
    tbar = t + tg * (s + lg - ell(t)) / lg
    S_of_s = l0 + (s - ell(tbar)) * sp.exp(-tbar / tg)
    s_back = ell(tg * sp.log(lg / (l0 - S_of_s))) - lg
    ok3 = sp.simplify(sp.expand_log(s_back - s, force=True)) == 0
    out.append(DerivationCheck("shoot inverse motion", "s(S(s,t), t) = s in the exited region",
                               bool(ok3), "ℓ(t) linear branch of (B.56)", "B.55-B.57"))
    age = sp.symbols("a", nonnegative=True)
    E = E1 - (E1 - E0) * sp.exp(-age / tl)
    ok4 = sp.simplify(E.subs(age, 0) - E0) == 0 and sp.limit(E, age, sp.oo) == E1
    out.append(DerivationCheck("lignification limits", "E = E0 at exit, E → E1 as t − t* → ∞",
                               bool(ok4), "", "2.72"))
    return out
