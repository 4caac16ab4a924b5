"""Enclosures of the rods' reduced determinant D(β, γ) for large |β| (Liouville–Green form).

D(β, γ) = Θ'(1) + β Θ(1) with Θ'' + β Θ' + γ (1 − s) Θ = 0, Θ(0) = 0, Θ'(0) = 1
(:mod:`models.rods.proofs`).  With Θ = e^{−βs/2} φ,

    φ'' = (u² + ψ(s)) φ,   u² = β²/4,   ψ(s) = −γ (1 − s),

whose solutions for large |u| are e^{±us} times 1 + ε with ε small.  Let u be the root of
u² = β²/4 with Re u ≥ 0 (u = −β/2 when Re β ≤ 0, the case of the near-zero family; u = β/2
when Re β ≥ 0), and

    w₊ = e^{us} (1 + ε₊),  ε₊(0) = ε₊'(0) = 0;     w₋ = e^{−us} (1 + ε₋),  ε₋(1) = ε₋'(1) = 0,

so that ε₊'' + 2u ε₊' = ψ(1 + ε₊) (Volterra from s = 0, kernel (1 − e^{−2u(s−t)})/(2u)) and
ε₋'' − 2u ε₋' = ψ(1 + ε₋) (from s = 1).  Where |e^{−2u x}| ≤ G on 0 ≤ x ≤ 1 (G = 1 when
Re u ≥ 0 on the whole ball) the kernels are at most c = (1 + G)/(2|u|), and Gronwall gives

    |ε±| ≤ η = e^{c g/2} − 1,   |ε₋'(0)| ≤ G (g/2)(1 + η),   g ≥ |γ|  (∫₀¹|ψ| = |γ|/2).

Writing φ = A w₊ + B w₋ with φ(0) = 0, φ'(0) = 1, and e0 = ε₋(0), 1 + e1 = 1 + e0 − ε₋'(0)/u
(|e1| ≤ η + G g (1 + η)/(2|u|)):

- **u = β/2** (Re β ≥ 0): D = (1 + e0)(2 + 2ε₊(1) + ε₊'(1)/u)/(2 + e0 + e1), within a few η
  of 1 (:func:`positive_case`);
- **u = −β/2** (Re β ≤ 0): D = [2 + (1 + e0) e^{2u} ε₊'(1)/u]/(2 + e0 + e1).  Splitting
  ε₊'(1) = ∫₀¹ e^{−2u(1−t)} ψ dt + I_R, the first term is elementary and gives

      D = S + (D − S),   S = 1 + T/2,   T = 2γ (e^{−β} − 1 + β)/β³,

  the balance of 1 with γ e^{−β}/β³ that places the near-zero family.  Two integrations by
  parts of I_R = ∫₀¹ e^{−2u(1−t)} ψ ε₊ dt (k = ψ ε₊ vanishes at both ends, k'(0) = 0,
  k'(1) = γ ε₊(1), k'' = 2γ ε₊' + ψ(ψ(1 + ε₊) − 2u ε₊')) and one of ε₊' itself, which
  gives both |ε₊'| ≤ E = g((1 + η)(1 + G) + G)/(2|u| − G g) and the pointwise
  |ε₊'(t)| ≤ [|ψ(t)|(1 + η) + g|e^{−2ut}| + g(1 + η + E) L]/(2|u|), L = min(1, 1/(2 Re u)):

      |I_R| ≤ [g η + 2 g E J0 + 2 g²(1 + η) J2 + g²(e^{−2 Re u}/2 + (1 + η + E) L J1)]/(4|u|²),
      J_n = ∫₀¹ v^n |e^{−2uv}| dv ≤ min(1/(n + 1), n!/(2 Re u)^{n+1})
      (Re u ≤ 0 somewhere on the ball: J_n ≤ G/(n + 1), L ≤ G, e^{−2 Re u} → G²),

  so |D − S| ≤ [(η + |e1|)|T|/2 + (1 + η)|X| + η + |e1|]/(2 − η − |e1|) with
  X = e^{2u} I_R/u (:func:`negative_case`).  The error is O(γ/β) relative to S, where the
  Volterra bounds of :mod:`models.rods.proofs` lose a factor |β|² to the oscillation of
  e^{−β}: these enclosures prove the family's members apart where those cannot.

Every function takes python-flint ``arb``/``acb`` balls and returns balls (or None where a
condition fails: |u| not large enough against g).
"""
from __future__ import annotations

from models.rods import ball


def _flint():
    return ball._flint()


def _constants(u_lo, re_u_lo, g):
    """(η, |e1| bound, E, I_R bound, G) for |u| ≥ u_lo, Re u ≥ re_u_lo, |γ| ≤ g
    (arb upper bounds), or None where 2|u| ≤ G g or 2 − η − |e1| ≤ 0."""
    flint = _flint()
    arb = flint.arb
    zero = arb(0)
    grow = (-2 * re_u_lo).max(zero).exp()
    if not 2 * u_lo > grow * g:
        return None
    c = (1 + grow) / (2 * u_lo)
    eta = (c * g / 2).exp() - 1
    e1 = eta + grow * g * (1 + eta) / (2 * u_lo)
    if not 2 - eta - e1 > 0:
        return None
    big_e = g * ((1 + eta) * (1 + grow) + grow) / (2 * u_lo - grow * g)
    j = []
    for n, factorial in ((0, 1), (1, 1), (2, 2)):
        plain = grow / (n + 1)
        if re_u_lo > 0:
            plain = (arb(1) / (n + 1)).min(factorial / (2 * re_u_lo) ** (n + 1))
        j.append(plain)
    # |ε₊'(t)| ≤ [|ψ(t)|(1 + η) + g|e^{−2ut}| + g(1 + η + E) L]/(2|u|), L ≥ ∫₀ᵗ|e^{−2u(t−τ)}|dτ
    if re_u_lo > 0:
        memory, corner = arb(1).min(1 / (2 * re_u_lo)), (-2 * re_u_lo).exp() / 2
    else:
        memory, corner = grow, grow * grow / 2
    i_r = (g * eta + 2 * g * big_e * j[0] + 2 * g * g * (1 + eta) * j[2]
           + g * g * (corner + (1 + eta + big_e) * memory * j[1])) / (4 * u_lo * u_lo)
    return eta.upper(), e1.upper(), big_e.upper(), i_r.upper(), grow.upper()


def _disc(radius):
    """The acb square that holds the disc |z| ≤ radius."""
    flint = _flint()
    return flint.acb(flint.arb(0, radius), flint.arb(0, radius))


def s_and_t(beta, gamma):
    """(S, T) of the module docstring for acb balls: T = 2γ(e^{−β} − 1 + β)/β³, S = 1 + T/2."""
    t = 2 * gamma * ((-beta).exp() - 1 + beta) / beta ** 3
    return 1 + t / 2, t


def negative_case(beta, gamma):
    """(S, bound on |D − S|) over the balls, for the root u = −β/2 (Re β ≤ 0 on most of the
    ball; a part with Re β > 0 enters through G), or None."""
    size = abs(beta)
    if not size.lower() > 0:
        return None
    s, t = s_and_t(beta, gamma)
    error = negative_error(size.lower(), beta.real.lower(), beta.real.upper(),
                           abs(gamma).upper(), abs(t).upper())
    return None if error is None else (s, error)


def negative_error(size_lo, re_lo, re_hi, g, t_hi):
    """The bound on |D − S| of the negative case for |β| ≥ size_lo,
    Re β ∈ [re_lo, re_hi], |γ| ≤ g and |T| ≤ t_hi (arb), or None."""
    constants = _constants(size_lo / 2, -re_hi / 2, g)
    if constants is None:
        return None
    eta, e1, _, i_r, _ = constants
    x = (-re_lo).exp() * i_r / (size_lo / 2)
    return (((eta + e1) * t_hi / 2 + (1 + eta) * x + eta + e1) / (2 - eta - e1)).upper()


def positive_case(beta, gamma):
    """A bound on |D − 1| over the balls for the root u = β/2 (Re β ≥ 0 on most of the
    ball), or None."""
    size = abs(beta)
    if not size.lower() > 0:
        return None
    g = abs(gamma).upper()
    constants = _constants(size.lower() / 2, (beta.real / 2).lower(), g)
    if constants is None:
        return None
    eta, e1, _, _, grow = constants
    p = grow * g * (1 + eta) / size.lower()          # |ε₊'(1)/u|
    # D − 1 = [e0 + 2ε₊(1) + P + e0 (2ε₊(1) + P) − e1]/(2 + e0 + e1)
    return ((3 * eta + p + eta * (2 * eta + p) + e1) / (2 - eta - e1)).upper()


def enclosure(beta, gamma):
    """An acb enclosure of D(β, γ) over the balls, or None where neither case applies."""
    first, second = ((negative_case, positive_case) if beta.real.mid() <= 0
                     else (positive_case, negative_case))
    for case in (first, second):
        got = case(beta, gamma)
        if got is None:
            continue
        if case is negative_case:
            s, error = got
            return s + _disc(error)
        return 1 + _disc(got)
    return None


def excess_bound(size_lo, beta_plus, g):
    """An arb upper bound on |D − 1| over every (β, γ) with |β| ≥ ``size_lo``,
    Re β ≥ −``beta_plus`` and |γ| ≤ g, or None where the bound is not finite.

    Each term of the two cases' bounds decreases with |β| at fixed Re β bounds, so the
    bound at |β| = size_lo holds beyond.
    """
    flint = _flint()
    arb = flint.arb
    u = size_lo / 2
    worst = arb(0)
    # Re β ≥ 0: the positive case with G = 1
    constants = _constants(u, arb(0), g)
    if constants is None:
        return None
    eta, e1, _, _, _ = constants
    p = g * (1 + eta) / size_lo
    worst = worst.max((3 * eta + p + eta * (2 * eta + p) + e1) / (2 - eta - e1))
    # −β⁺ ≤ Re β ≤ 0: the negative case, Re u ∈ [0, β⁺/2]
    t = 2 * g * (beta_plus.exp() + 1 + size_lo) / size_lo ** 3
    error = negative_error(size_lo, -beta_plus, arb(0), g, t)
    if error is None:
        return None
    return worst.max(t / 2 + error).upper()
