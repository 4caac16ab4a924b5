"""Proven facts about the rods' Airy determinants, for root counts that are proofs.

Both rod determinants are F(a, b, c) = a e^{β/2} D(β, γ) with β = b/a and γ = c/a
(:mod:`models.rods.evaluate`: F is e^{p} times a Θ'(1) + b Θ(1), p = b/(2a)), where the
*reduced determinant*

    D(β, γ) = Θ'(1) + β Θ(1),   Θ'' + β Θ' + γ (1 − s) Θ = 0,   Θ(0) = 0,  Θ'(0) = 1,

is entire in (β, γ).  Three facts about D turn the rods' counts into proofs.

1. **The Volterra bound.**  With g(u) = (1 − e^{−βu})/β (the solution for γ = 0, and
   g' + βg = 1), variation of constants gives Θ(s) = g(s) − γ ∫_0^s g(s − t)(1 − t) Θ(t) dt
   and D = 1 − γ ∫_0^1 (1 − t) Θ(t) dt.  If |g| ≤ M on [0, 1] (M = min(e^{β⁺},
   (1 + e^{β⁺})/|β|) with β⁺ = max(0, −Re β)) and q = |γ| M, Gronwall's inequality gives
   |Θ(s)| ≤ M e^{qs}, hence

       |D − 1| ≤ ε(q) = (e^q − 1 − q)/q,

   and ε(q) < 1 for q < 1.2564: there D ≠ 0 and Re D > 0 (:func:`volterra_excess`).

   For large |β| a sharper form holds.  With ψ(s) = e^{−β⁺s}|Θ(s)| and
   |g(u)| ≤ (1 + e^{β⁺u})/|β|, the integral equation gives ψ ≤ 2/|β| + (2|γ|/|β|)∫_0^s ψ,
   so |Θ(s)| ≤ (2/|β|) e^{λs}, λ = β⁺ + 2|γ|/|β|.  Substituting Θ = g + (Θ − g) once more,

       D = 1 − γ I1 + R,   I1 = J_1,   |R| ≤ 2|γ|² J* E(λ)/|β|,

   where J_L = L²/(2β) − L/β² + (1 − e^{−βL})/β³ = ∫_0^L (L − v) g(v) dv, J* =
   1/(2|β|) + 1/|β|² + (1 + e^{β⁺})/|β|³ ≥ sup_{L ≤ 1}|J_L| and E(λ) = (e^λ − 1 − λ)/λ²
   = ∫_0^1 (1 − u) e^{λu} du.  D ≠ 0 where |1 − γ I1| > |R| (:func:`second_order_enclosure`);
   the e^{−β}/β³ term of I1 is the one whose balance with 1 places the near-zero family.
2. **No root next to ω̂ = 0.**  For rod-gravi (3.35) β = b = K e^{−ω̂}/(ω̂(ω̂ + τ1)),
   K = β μ τ2, is infinite at ω̂ = 0.  Write u = ω̂(ω̂ + τ1)e^{ω̂} = τ1 ω̂ + h with
   |h| ≤ H|ω̂|², H = e^ρ + τ1 (e^ρ − 1)/ρ, on |ω̂| ≤ ρ.  On the half-disc
   {0 < |ω̂| ≤ ρ, Re ω̂ ≥ 0}: Re u ≥ −H|ω̂|², τ1|ω̂| − H|ω̂|² ≤ |u| ≤ τ1|ω̂| + H|ω̂|², so

       |b| ≥ K/(ρ(τ1 + Hρ)),   −Re b = −K Re u/|u|² ≤ K H/(τ1 − Hρ)²,

   which bound q of fact 1, and |1 − y I1| ≥ 1 − y J* and |R| of its sharper form, on the
   whole half-disc (:func:`gravi_zero_free_radius`).  For
   rod-pg (3.60) ω̂ = 0 is not singular (γ = ω̂ y/a → 0); the square about it is bounded by
   evaluating β and γ on it in ball arithmetic.
3. **No root far out.**  In Re ω̂ ≥ 0, |β| and |γ − y| are bounded by explicit functions of
   |ω̂| that tend to 0; where F(1, β, γ) is proven non-zero on a ball about (0, y) (ball
   evaluation), no root lies beyond the radius those bounds give (:meth:`RodProofs.radius`).

Since a e^{β/2} has neither zeros nor singularities inside the notched contour of
:func:`continuation.certificates.certify.notched_contour` (for rod-pg: when the zeros of a(ω̂),
the microgravity equation (3.47), all have Re ω̂ < 0, which is itself certified), Δ and D
have the same zeros there, and the count is the winding number of D: it does not turn with
e^{β/2}, and on segments where fact 1 holds its enclosure is the disc |D − 1| ≤ ε.
"""
from __future__ import annotations

import cmath
import functools
import math
from dataclasses import dataclass, field

from continuation.errors import NumericalFailure
from models.rods import ball, liouville_green

#: below this q the Volterra excess ε(q) is < 1 (ε(1.2564) = 1)
Q_MAX = 1.25
#: order of the Taylor form of D over a segment's box (:meth:`RodProofs.d_acb`); the windings
#: take least time at 8 (measured from 4 to 16): fewer terms are cheaper, and the width of the
#: form is set by the spread of D over the box more than by its order
TAYLOR_ORDER = 8
#: the Taylor form's remainder is bounded on a square this many times the box's reach
#: (Cauchy's estimate, :meth:`RodProofs._taylor_form`): q = 1/4, q^8 ≈ 1.5e-5
CAUCHY_RADIUS = 4.0
#: pieces per edge of that square on which |D| is enclosed (:meth:`RodProofs._magnitude_bound`)
BOUND_PIECES = 4
#: a Taylor form whose centre value is wider than this (relative) is tried at more bits
BLURRED = 1e-3
#: beyond this |β| the Taylor form of the Airy determinant is not tried (its enclosures are
#: wider than the Liouville–Green ones at any precision)
LARGE_BETA = 1e4
#: the notch about ω̂ = 0 is at most this wide (the contour's default, the thesis' scale)
NOTCH_MAX = 0.25
#: when more members of the near-zero family than this lie between the notch and the flutter
#: pair, D is followed along the imaginary axis through them (:meth:`RodProofs.axis_family`)
#: instead of being wound past each: the windings that pass them take ~0.3 s a member in ball
#: arithmetic at δ ≈ 0.02, and in double ~20 ms a member, whose samples next to the axis go to
#: the working precision (4.6 s against 0.25 s at τg = 8123 s, ℓ/ℓc = 0.78, 172 roots)
MAX_FAMILY_MEMBERS = 30
#: below this half-width the notch is not tried (rod-gravi: its bound is in closed form; rod-pg:
#: its square is halved from NOTCH_MAX down to PG_NOTCH_MIN)
NOTCH_MIN = 1e-9
PG_NOTCH_MIN = 1e-3


def _flint():
    return ball._flint()


def volterra_excess(beta, gamma):
    """An arb upper bound ε on |D(β, γ) − 1| for all β, γ in the acb balls given (fact 1).

    Returns ``None`` when q ≥ :data:`Q_MAX` (the bound does not exclude D = 0)."""
    flint = _flint()
    arb = flint.arb
    beta_plus = (-beta.real).upper().max(arb(0))
    grow = beta_plus.exp()
    m = grow
    size = abs(beta).lower()
    if size > 0:
        m = m.min((1 + grow) / size)
    q = abs(gamma).upper() * m
    if not q < Q_MAX:
        return None
    if q == 0:
        return arb(0)
    return _first_order_excess(q)


def _first_order_excess(q):
    """ε(q) = (e^q − 1 − q)/q of fact 1, an arb upper bound (q > 0)."""
    return ((q.exp() - 1 - q) / q).upper()


def second_order_enclosure(beta, gamma):
    """An acb enclosure of D(β, γ) for all β, γ in the balls (sharper form of fact 1), or
    None where |β| is not bounded away from 0."""
    flint = _flint()
    acb, arb = flint.acb, flint.arb
    size = abs(beta).lower()
    if not size > 0:
        return None
    beta_plus = (-beta.real).upper().max(arb(0))
    g = abs(gamma).upper()
    lam = beta_plus + 2 * g / size
    j_star = 1 / (2 * size) + 1 / size ** 2 + (1 + beta_plus.exp()) / size ** 3
    excess = (2 * g * g * j_star * _e2(lam) / size).upper()
    i1 = 1 / (2 * beta) - 1 / beta ** 2 + (1 - (-beta).exp()) / beta ** 3
    return 1 - gamma * i1 + acb(arb(0, excess), arb(0, excess))


def _e2(lam):
    """E(λ) = (e^λ − 1 − λ)/λ² for an arb λ ≥ 0 (by its series for small λ)."""
    if lam < 0.5:
        # E(λ) = Σ λ^k/(k + 2)!, bounded by its first terms plus a geometric tail
        lam = lam.upper()
        return 0.5 + lam / 6 + lam ** 2 / 24 * (1 / (1 - lam / 5))
    return (lam.exp() - 1 - lam) / lam ** 2


def enclosure(beta, gamma):
    """An acb enclosure of D(β, γ) over the balls that excludes 0, or None: the
    Liouville–Green form (:mod:`models.rods.liouville_green`), else fact 1."""
    flint = _flint()
    acb, arb = flint.acb, flint.arb
    for form in (liouville_green.enclosure, second_order_enclosure):
        sharp = form(beta, gamma)
        if sharp is not None and sharp.is_finite() and not sharp.contains(0):
            return sharp
    eps = volterra_excess(beta, gamma)
    if eps is not None:
        return acb(arb(1, eps), arb(0, eps))
    return None


def _groups(params):
    """(y, K, τ1) of (3.29) as balls, from rod-gravi's equation parameters."""
    flint = _flint()
    arb = flint.arb
    ell_over_ell_c, tau_g, tau_r, tau_m, beta, r, E, rho, g = params
    y, mu = ball._groups(flint, ell_over_ell_c, r, E, rho, g)
    tau2 = arb(tau_r) ** 2 / (arb(tau_g) * arb(tau_m))
    return y, arb(beta) * mu * tau2, arb(tau_r) / arb(tau_m)


def gravi_half_disc_excess(rho: float, params):
    """An upper bound on |D − 1| over {0 < |ω̂| ≤ ρ, Re ω̂ ≥ 0} for rod-gravi (fact 2), or
    None where it is not below 1 (no root there when it is)."""
    flint = _flint()
    arb = flint.arb
    y, K, tau1 = _groups(params)
    r = arb(rho)
    H = r.exp() + tau1 * (r.exp() - 1) / r
    if not H * r < tau1:
        return None
    beta_plus = K * H / (tau1 - H * r) ** 2
    b_lower = K / (r * (tau1 + H * r))
    best = None
    # the sharper form: |D − 1| ≤ y J* + |R|
    lam = beta_plus + 2 * y / b_lower
    j_star = 1 / (2 * b_lower) + 1 / b_lower ** 2 + (1 + beta_plus.exp()) / b_lower ** 3
    sharp = (y * j_star + 2 * y * y * j_star * _e2(lam) / b_lower).upper()
    if sharp < 1:
        best = sharp
    # the Liouville–Green form (large |β|, the oscillation of e^{−β} not lost)
    lg = liouville_green.excess_bound(b_lower, beta_plus, y)
    if lg is not None and lg < 1 and (best is None or lg < best):
        best = lg
    # the first form
    q = y * (1 + beta_plus.exp()) / b_lower
    if q < Q_MAX:
        first = _first_order_excess(q)
        if best is None or first < best:
            best = first
    return best


def gravi_zero_free_radius(params) -> float:
    """The largest ρ (to 1 %) with fact 2 proven for rod-gravi: no root in the half-disc."""
    lo, hi = 0.0, 1.0
    while hi - lo > 0.01 * hi:
        mid = 0.5 * (lo + hi)
        if gravi_half_disc_excess(mid, params) is None:
            hi = mid
        else:
            lo = mid
        if hi < 1e-12:
            break
    return lo


@dataclass(frozen=True)
class ProvenNotch:
    """The square [0, δ] × [−δ, δ] about ω̂ = 0 holds no root of Δ (facts 1-2)."""

    delta: float
    excess: float
    how: str

    def evidence(self) -> dict:
        return {"centre": {"re": 0.0, "im": 0.0}, "half_width": self.delta,
                "max_abs_D_minus_1": self.excess, "how": self.how}


@dataclass(frozen=True)
class ProvenRadius:
    """No root with Re ω̂ ≥ 0 has |ω̂| ≥ ``radius`` (fact 3)."""

    radius: float
    beta_ball: float
    gamma_ball: float
    how: str

    def evidence(self) -> dict:
        return {"radius": self.radius, "beta_within": self.beta_ball,
                "gamma_within_of_y": self.gamma_ball, "how": self.how}


@dataclass
class RodProofs:
    """Proven facts for one rod model at fixed parameters (``kind`` "gravi" or "pg").

    Use :meth:`notch`, :meth:`radius` and :meth:`preconditions` for the claims, and the
    reduced determinant D (:meth:`log_d`, :meth:`dlog_d`, :meth:`d_acb`) for the count.
    Each claim raises :class:`NumericalFailure` with the reason when it is not proven.
    """

    kind: str
    params: tuple
    _notch: ProvenNotch | None = field(default=None, repr=False)
    #: how many doublings of the working precision the last box's Taylor form needed: the
    #: next box of a winding, beside it, starts there (each failed attempt costs a whole form)
    _taylor_doublings: int = field(default=0, repr=False)
    #: both rods' coefficients are real on the real axis: D(ω̄) = conj D(ω)
    conjugate_symmetric = True

    # -- the reduced determinant -------------------------------------------------------------
    def _coefficients(self, omega):
        if self.kind == "gravi":
            from models.rods.gravi import coefficients
        else:
            from models.rods.pg import coefficients
        return coefficients(omega, *self.params)

    def _log_f(self):
        if self.kind == "gravi":
            from models.rods.gravi import log_f, dlog_f_domega
        else:
            from models.rods.pg import log_f, dlog_f_domega
        return log_f, dlog_f_domega

    def log_d(self, omega: complex) -> complex:
        """log D = log Δ − β/2 − log a (any branch of the imaginary part), in double."""
        omega = complex(omega)
        a, b, *_ = self._coefficients(omega)
        return self._log_f()[0](omega, *self.params) - 0.5 * b / a - cmath.log(a)

    def dlog_d(self, omega: complex) -> complex:
        """D'/D = Δ'/Δ − β'/2 − a'/a."""
        omega = complex(omega)
        a, b, _, da, db, _ = self._coefficients(omega)
        dbeta = (db * a - b * da) / (a * a)
        return self._log_f()[1](omega, *self.params) - 0.5 * dbeta - da / a

    def log_d_and_dlog_many(self, omegas):
        """(log D, D'/D) on an array of ω (the model's array form of log Δ, Δ'/Δ)."""
        import numpy as np
        log_f = self._log_f()[0]
        z = np.asarray(omegas, dtype=complex)
        log_delta, dlog_delta = log_f.many(z, *self.params)
        a, b, _, da, db, _ = self._coefficients(z)
        a, b = a + 0 * z, b + 0 * z          # constants (rod-gravi's a = 1) as arrays
        da, db = da + 0 * z, db + 0 * z
        dbeta = (db * a - b * da) / (a * a)
        return log_delta - 0.5 * b / a - np.log(a), dlog_delta - 0.5 * dbeta - da / a

    def d_acb(self, omega):
        """An enclosure of D over the ball ``omega``.

        A point: D from the Airy determinant (:func:`models.rods.ball.reduced_determinant`), or
        the Liouville–Green enclosure where that is tighter.
        A box: :func:`enclosure` where it excludes 0; else the Taylor form
        D(Z) ⊂ Σ_{j<n} D_j(ω0) h^j + R (ω0 the centre, h = Z − ω0, D_j the Taylor
        coefficients, R Cauchy's remainder, :meth:`_taylor_form`), whose width shrinks like
        |h|^n where the direct enclosure, a product of cancelling Airy factors, stays wide."""
        flint = _flint()
        acb, arb = flint.acb, flint.arb
        if omega.real.rad() == 0 and omega.imag.rad() == 0:
            return self._d_point(omega)
        a, b, c = self._ball_coefficients(omega)
        known = enclosure(b / a, c / a)
        if known is not None:
            return known
        if abs(b / a).lower() > LARGE_BETA:
            # arb's bounds on Airy functions of argument ~β²/4 are wider than the Liouville–Green
            # form here at any precision: bisect instead
            return acb(arb("nan"), arb("nan"))
        old = flint.ctx.prec
        try:
            # the Airy products cancel (more so at large |β|): more bits before a bisection
            # where the centre value is blurred by rounding (a box merely too wide is bisected
            # at once), from as many as the neighbouring box needed (an enclosure at more bits
            # is as valid, and at fewer it would have failed too)
            for doublings in range(self._taylor_doublings, 3):
                flint.ctx.prec = old << doublings
                value, blurred = self._taylor_form(omega)
                if not blurred:
                    self._taylor_doublings = doublings
                    if not (value.is_finite() and not value.contains(0)):
                        break
                if value.is_finite() and not value.contains(0):
                    return value
        finally:
            flint.ctx.prec = old
        return value

    def _taylor_form(self, omega):
        """(Σ_{j<n} D_j(ω0) h^j + R over the box ``omega`` (see :meth:`d_acb`), or a NaN ball
        where it cannot be formed; whether the centre value D(ω0) is blurred by rounding,
        above BLURRED relative, so that more bits may help where a bisection would not).

        The coefficients D_j(ω0) are those of the Taylor series at the centre, a point (the
        Airy products cancel there only by rounding, which more bits cure).  The remainder is
        Cauchy's: D is analytic on the square S of half-width ρ = CAUCHY_RADIUS·|h|max about
        ω0 (its coefficients are finite balls over S, so no singular point is in S) and
        bounded there by M, so |D_j| ≤ M/ρ^j and |R| ≤ M q^n/(1 − q), q = |h|max/ρ.  M comes
        from an enclosure of D over S, and where that leaves the form holding 0, from
        enclosures over pieces of S's edges (:meth:`_magnitude_bound`)."""
        flint = _flint()
        acb, arb = flint.acb, flint.arb
        nan = acb(arb("nan"), arb("nan"))
        n = TAYLOR_ORDER
        centre = acb(omega.real.mid(), omega.imag.mid())
        h = omega - centre
        reach = abs(h).upper()
        rho = CAUCHY_RADIUS * reach
        square = centre + acb(arb(0, rho), arb(0, rho))
        if not self._analytic_on(square):
            return nan, False
        # arb truncates every series operation at ctx.cap terms (10 by default)
        saved_cap = flint.ctx.cap
        flint.ctx.cap = n
        try:
            at_centre = ball.reduced_determinant(
                *self._ball_coefficients(flint.acb_series([centre, 1], prec=n))).coeffs()
        except (ValueError, ZeroDivisionError):
            return nan, False
        finally:
            flint.ctx.cap = saved_cap
        if not at_centre:
            return nan, False
        blurred = not (at_centre[0].is_finite()
                       and at_centre[0].rad() < BLURRED * abs(at_centre[0]).mid())
        # the terms are summed while their coefficients' rounding (which grows with j in the
        # cancelling Airy products) stays below BLURRED of |D(ω0)|; the rest is Cauchy's
        # remainder from the order reached
        total, power, order = acb(0), acb(1), 0
        size = abs(at_centre[0]).mid()
        for j in range(min(n, len(at_centre))):
            coefficient = at_centre[j]
            if j and not ((coefficient.real.rad() + coefficient.imag.rad()) * reach ** j
                          < BLURRED * size):
                break
            total += coefficient * power
            power = power * h
            order = j + 1
        if total.contains(0):
            return nan, blurred      # no remainder can make it exclude 0: not worth bounding
        q = reach / rho
        factor = q ** order / (1 - q)
        # the largest bound on |D| for which the form can exclude 0: its remainder must stay
        # below the distance of the polynomial part's box from 0 in Re or in Im
        gap = (abs(total.real) - total.real.rad()).max(abs(total.imag) - total.imag.rad())
        limit = gap.upper() / factor.lower()
        value = nan
        for pieces in (0, BOUND_PIECES):
            bound = self._magnitude_bound(square, pieces, limit)
            if bound is None:
                continue
            remainder = bound * factor
            value = total + acb(arb(0, remainder), arb(0, remainder))
            if not value.contains(0):
                break
        return value, blurred

    def _analytic_on(self, square) -> bool:
        """Whether D is shown analytic on the box ``square``: its coefficients a, β = b/a and
        γ = c/a are finite balls over it and a excludes 0 (D is entire in β and γ: the
        boundary problem's coefficients are polynomials in them)."""
        try:
            a, b, c = self._ball_coefficients(square)
            beta, gamma = b / a, c / a
        except (ValueError, ZeroDivisionError):
            return False
        return bool(a.is_finite() and beta.is_finite() and gamma.is_finite()
                    and not a.contains(0))

    def _magnitude_bound(self, square, pieces: int, limit):
        """An arb upper bound on |D| over the box ``square`` (on which D is analytic), or
        None: one enclosure over it (``pieces`` 0), or, by the maximum principle, the largest
        of the enclosures over ``pieces`` boxes along each of its edges (far tighter where
        the enclosure is a product of cancelling Airy factors).  Each enclosure is the
        Liouville–Green form's, or the Airy determinant's where that one is above ``limit``
        (a bound above it is of no use to the caller: None as soon as one box's is)."""
        flint = _flint()
        acb, arb = flint.acb, flint.arb
        if pieces == 0:
            boxes = [square]
        else:
            x0, x1 = square.real.lower(), square.real.upper()
            y0, y1 = square.imag.lower(), square.imag.upper()
            boxes = []
            for j in range(pieces):
                # consecutive pieces share their computed ends, and each ball holds both of
                # its ends (union), so together they cover the edges
                across = (x0 + (x1 - x0) * j / pieces).union(x0 + (x1 - x0) * (j + 1) / pieces)
                up = (y0 + (y1 - y0) * j / pieces).union(y0 + (y1 - y0) * (j + 1) / pieces)
                boxes += [acb(across, y0), acb(across, y1), acb(x0, up), acb(x1, up)]
        worst = arb(0)
        for box in boxes:
            a, b, c = self._ball_coefficients(box)
            best = None
            for form in (lambda: liouville_green.enclosure(b / a, c / a),
                         lambda: ball.reduced_determinant(a, b, c)):
                value = form()
                if value is not None and value.is_finite():
                    size = abs(value).upper()
                    best = size if best is None else best.min(size)
                    if best < limit:
                        break
            if best is None or not best < limit:
                return None
            worst = worst.max(best)
        return worst

    def _d_point(self, omega):
        """D at a point: the Airy determinant, or the Liouville–Green enclosure where that is
        the tighter (|β| large: arb's bounds on Airy functions of argument ~β² are wide)."""
        flint = _flint()
        old = flint.ctx.prec
        try:
            # the Airy products cancel where |D| is small against e^{|Re β|/2}: more bits
            for prec in (old, 2 * old, 4 * old, 8 * old):
                flint.ctx.prec = prec
                a, b, c = self._ball_coefficients(omega)
                airy = ball.reduced_determinant(a, b, c)
                if airy.is_finite() and airy.rad() < 1e-12 * abs(airy).mid():
                    return airy
        finally:
            flint.ctx.prec = old
        other = liouville_green.enclosure(b / a, c / a)
        if other is None or not other.is_finite():
            return airy
        if not airy.is_finite() or other.rad() * abs(airy).mid() < airy.rad() * abs(other).mid():
            return other
        return airy

    def _ball_coefficients(self, omega):
        if self.kind == "gravi":
            return ball.gravi_coefficients(omega, *self.params)
        return ball.pg_coefficients(omega, *self.params)

    # -- the claims --------------------------------------------------------------------------
    def notch(self) -> ProvenNotch:
        """The widest square about ω̂ = 0 (half-width ≤ NOTCH_MAX) proven to hold no root."""
        if self._notch is None:
            self._notch = self._gravi_notch() if self.kind == "gravi" else self._pg_notch()
        return self._notch

    def _gravi_notch(self) -> ProvenNotch:
        rho = gravi_zero_free_radius(self.params)
        delta = min(NOTCH_MAX, 0.99 * rho / math.sqrt(2.0))
        if delta < NOTCH_MIN:
            raise NumericalFailure(
                f"the proven root-free half-disc about ω̂ = 0 has radius {rho:.3g} (below "
                f"{NOTCH_MIN * math.sqrt(2):.2g})")
        eps = gravi_half_disc_excess(delta * math.sqrt(2.0), self.params)
        return ProvenNotch(delta, float(eps.mid() + eps.rad()),
                           f"Volterra bound on the half-disc |ω̂| ≤ {delta * math.sqrt(2):.6g}, "
                           "Re ω̂ ≥ 0, which holds the square")

    def _pg_notch(self) -> ProvenNotch:
        flint = _flint()
        acb, arb = flint.acb, flint.arb
        delta = NOTCH_MAX
        while delta >= PG_NOTCH_MIN:
            square = acb(arb(delta / 2, delta / 2), arb(0, delta))
            a, b, c = self._ball_coefficients(square)
            if not abs(a).lower() > 0:
                delta /= 2
                continue
            known = enclosure(b / a, c / a)
            if known is not None:
                gap = abs(known - 1).upper()
                return ProvenNotch(delta, float(gap.mid() + gap.rad()),
                                   "fact 1 with β = b/a, γ = c/a enclosed on the square")
            delta /= 2
        raise NumericalFailure("the Volterra bound does not exclude a root next to ω̂ = 0 on "
                               f"any square of half-width ≥ {PG_NOTCH_MIN:g}")

    def axis_family(self):
        """For rod-gravi where the near-zero family is too dense to wind past: the piece
        iδ … i·top of the imaginary axis along which D is followed by
        :func:`models.rods.family_axis.axis_turn` (``top`` where |β| = 20 y, above which
        about 20 y/(2π) members are left to the winding); None where the winding passes
        them all (fewer than :data:`MAX_FAMILY_MEMBERS`)."""
        if self.kind != "gravi":
            return None
        delta = self.notch().delta
        if self._members_passed(delta) <= MAX_FAMILY_MEMBERS:
            return None
        top = self._axis_top()
        if not top > 2 * delta:
            return None
        from models.rods.family_axis import AxisPiece
        return AxisPiece(self, delta, top)

    def _axis_top(self) -> float:
        y, K, tau1 = (float(v.mid()) for v in _groups(self.params))
        # t √(t² + τ1²) = K/(20 y), solved for t
        w = K / (20 * y)
        return math.sqrt(0.5 * (math.sqrt(tau1 ** 4 + 4 * w * w) - tau1 * tau1))

    def ball_refusal(self) -> str | None:
        """Why the ball-arithmetic winding is not attempted at these parameters, or None."""
        if self.kind != "gravi":
            return None
        members = self._members_passed(self.notch().delta)
        if self.axis_family() is not None:
            members = self._members_passed(self._axis_top())
        if members > MAX_FAMILY_MEMBERS:
            return (f"about {members:.0f} members of the near-zero family lie between the proven "
                    f"notch and the flutter pair, more than the {MAX_FAMILY_MEMBERS} a ball "
                    "winding passes in seconds")
        return None

    def _members_passed(self, delta: float) -> float:
        """About how many members of rod-gravi's near-zero family have δ ≤ Im ω̂ ≤ 0.7 (the
        asymptotic law, Im ω̂_n ≈ K/(2π n τ1)): the contour winds past each of them."""
        from models.rods.parameters import critical_length
        ell_over_ell_c, tau_g, tau_r, tau_m, beta, r, E, rho, g = self.params
        K = beta * ell_over_ell_c * critical_length(E, r, rho, g) / r * tau_r ** 2 / (tau_g * tau_m)
        return K / (2 * math.pi * (tau_r / tau_m)) * (1 / delta - 1 / 0.7)

    def preconditions(self) -> dict:
        """For rod-pg: the zeros of a(ω̂) (microgravity, (3.47)) all have Re ω̂ < 0 (a
        certified count), so a e^{β/2} is analytic and zero-free in Re ω̂ ≥ 0.  rod-gravi has
        no such condition (its singular points are ω̂ = 0, notched, and ω̂ = −τr/τm)."""
        if self.kind == "gravi":
            return {"singular_points": "ω̂ = 0 (notched) and ω̂ = −τr/τm"}
        from continuation.certificates import count_unstable
        from continuation.equation.quasipolynomial import ExponentialPolynomial
        (ell_over_ell_c, tau_g, tau_r, tau_m, tau_rp, tau_mp, beta, eta, *_) = self.params
        eta_gamma, rrp, rmp = eta * tau_r / tau_g, tau_rp / tau_r, tau_mp / tau_r
        # a(ω̂)(ω̂ τ̄m/τr + 1) = (τ̄m/τr) ω̂² + ω̂ + ηγ e^{−ω̂ τ̄r/τr}
        quasi = ExponentialPolynomial.from_exponents(
            {(2, 0.0): rmp, (1, 0.0): 1.0, (0, -rrp): eta_gamma},
            name="proprioceptive factor a(ω̂)(ω̂ τ̄m/τr + 1) of (3.59)")
        cert = count_unstable(quasi, exact=True)
        if cert.unstable_roots:
            raise NumericalFailure(
                f"a(ω̂) of (3.59) has {cert.unstable_roots} zero(s) with Re ω̂ > 0 (τg below the "
                "microgravity critical growth time): the root family accumulating there is not "
                "counted by a proof")
        return {"proprioceptive_zeros_unstable": 0, "method": cert.method,
                "certified": bool(cert.proof)}

    def radius(self) -> ProvenRadius:
        """A proven radius (fact 3): F(1, β, γ) ≠ 0 on a ball about (0, y), proven by one ball
        evaluation, and the |ω̂| beyond which (β, γ) stays in that ball (computed once per
        parameters: the equation's ``unstable_radius`` and the count both ask)."""
        return _radius(self.kind, self.params)

    def _prove_radius(self) -> ProvenRadius:
        flint = _flint()
        acb, arb = flint.acb, flint.arb
        y, mu = ball._groups(flint, self.params[0], *self.params[-4:])
        for width in (0.5, 0.25, 0.125, 0.0625, 0.03, 0.01, 3e-3, 1e-3, 3e-4, 1e-4):
            beta_ball = acb(arb(0, width), arb(0, width))
            gamma_ball = acb(y) if self.kind == "gravi" else acb(y + arb(0, width), arb(0, width))
            value = ball.determinant(acb(1), beta_ball, gamma_ball)
            if value.contains(0) or not value.is_finite():
                continue
            radius = self._radius_for(width, float(mu.mid() + mu.rad()))
            return ProvenRadius(radius, width, 0.0 if self.kind == "gravi" else width,
                                "F(1, β, γ) enclosed away from 0 for |Re β|, |Im β| ≤ w"
                                + ("" if self.kind == "gravi" else " and |Re γ − y|, |Im γ| ≤ w")
                                + f", w = {width:g}")
        raise NumericalFailure("F(1, β, y) is not proven non-zero on any ball about β = 0 "
                               "(ℓ is at or next to the self-buckling length ℓc)")

    def _radius_for(self, width: float, mu: float) -> float:
        """|ω̂| beyond which, in Re ω̂ ≥ 0, |β| ≤ width (and |γ − y| ≤ width for rod-pg).

        rod-gravi: |b| ≤ K/|ω̂|² (|ω̂ + τ1| ≥ |ω̂|, |e^{−ω̂}| ≤ 1).  rod-pg: |prop| ≤ ηγ, so
        |a| ≥ |ω̂| − ηγ, |b| ≤ βμγ/max(1, (τm/τr)|ω̂|), |γ − y| ≤ y ηγ/(|ω̂| − ηγ).  The box
        enclosure ⊇ the disc of radius width; the radius is rounded up by 1e-9 relative."""
        if self.kind == "gravi":
            ell_over_ell_c, tau_g, tau_r, tau_m, beta, *_ = self.params
            K = beta * mu * tau_r ** 2 / (tau_g * tau_m)
            return math.sqrt(K / width) * (1 + 1e-9)
        ell_over_ell_c, tau_g, tau_r, tau_m, tau_rp, tau_mp, beta, eta, *_ = self.params
        from models.rods.greenhill import alpha0
        y = alpha0() * ell_over_ell_c ** 3
        eg = eta * tau_r / tau_g
        coupling = beta * mu * tau_r / tau_g
        rm = tau_m / tau_r
        r_gamma = eg + y * eg / width
        # rm r (r − eg) ≥ coupling/width
        r_beta = 0.5 * (eg + math.sqrt(eg * eg + 4 * coupling / (rm * width)))
        return max(r_gamma, r_beta, 2 * eg) * (1 + 1e-6) + 1e-9


def gravi_proofs(*params) -> RodProofs:
    return RodProofs("gravi", tuple(float(p) for p in params))


def pg_proofs(*params) -> RodProofs:
    return RodProofs("pg", tuple(float(p) for p in params))


@functools.lru_cache(maxsize=256)
def _radius(kind: str, params: tuple) -> ProvenRadius:
    return RodProofs(kind, params)._prove_radius()


def _proven_radius(kind: str, params) -> float | None:
    try:
        return RodProofs(kind, tuple(float(p) for p in params)).radius().radius
    except (ImportError, NumericalFailure):
        return None


def gravi_unstable_radius(*params) -> float | None:
    """The proven radius of rod-gravi (fact 3), or None where it is not proven (no
    python-flint, or ℓ at ℓc)."""
    return _proven_radius("gravi", params)


def pg_unstable_radius(*params) -> float | None:
    """The proven radius of rod-pg (fact 3), or None where it is not proven."""
    return _proven_radius("pg", params)
