"""The Liouville–Green enclosures of the rods' reduced determinant and the proven counts at
small τg that follow D along the imaginary axis through the near-zero family.

Second routes: the Airy form of D in ball arithmetic at 300 bits (itself checked against the
boundary-value problem in test_rod_proofs.py) for the enclosures and the pieces' claims, and
the direct double-precision winding of D (which passes each member of the family) for the
counts."""
from __future__ import annotations

import math
import random

import pytest

flint = pytest.importorskip("flint")

from continuation.certificates.certify import certify          # noqa: E402
from models.rods import ball, family_axis, liouville_green, proofs  # noqa: E402
from models.rods.gravi import RodGravi                          # noqa: E402

HOUR = 3600.0
acb, arb, ctx = flint.acb, flint.arb, flint.ctx


@pytest.fixture
def bits():
    old = ctx.prec
    ctx.prec = 300
    yield
    ctx.prec = old


def _airy_d(beta: complex, gamma: complex):
    return ball.reduced_determinant(acb(1), acb(beta.real, beta.imag), acb(gamma.real, gamma.imag))


def test_enclosures_hold_and_are_tight_for_large_beta(bits):
    """At 300 random (β, γ) — Re β from −45 to |β|, |β| from 30 to 1e5, real and complex γ —
    the enclosure of the point and of a box about it holds the Airy value; for |β| ≥ 1000|γ|
    it is within 1 % of it."""
    rng = random.Random(7)
    for trial in range(300):
        size = 10 ** rng.uniform(1.5, 5)
        re = -rng.uniform(0, 45) if trial % 3 else rng.uniform(0, size)
        im = math.copysign(math.sqrt(max(size ** 2 - re ** 2, 1.0)), rng.uniform(-1, 1))
        gamma = complex(rng.uniform(0.5, 8), 0 if trial % 2 else rng.uniform(-2, 2))
        exact = _airy_d(complex(re, im), gamma)
        point = liouville_green.enclosure(acb(re, im), acb(gamma.real, gamma.imag))
        box = liouville_green.enclosure(acb(arb(re, 1e-4 * size), arb(im, 1e-4 * size)),
                                        acb(gamma.real, gamma.imag))
        for got in (point, box):
            assert got is None or got.contains(exact), (re, im, gamma)
        assert point is not None or size < 10 * abs(gamma)
        if size > 1000 * abs(gamma):
            assert float(point.rad()) < 0.01 * float(abs(exact).mid())


def test_excess_bound_holds_where_it_claims(bits):
    """|D − 1| ≤ excess_bound(s, β⁺, g) at points with |β| ≥ s, Re β ≥ −β⁺ (Airy values)."""
    rng = random.Random(3)
    for _ in range(60):
        s, beta_plus, g = 10 ** rng.uniform(2, 4), rng.uniform(0, 12), rng.uniform(0.5, 6)
        bound = liouville_green.excess_bound(arb(s), arb(beta_plus), arb(g))
        if bound is None:
            continue
        for _ in range(5):
            size = s * 10 ** rng.uniform(0, 1)
            re = rng.uniform(-beta_plus, size)
            im = math.copysign(math.sqrt(max(size ** 2 - re ** 2, 0.0)), rng.uniform(-1, 1))
            value = _airy_d(complex(re, im), complex(g * rng.uniform(0.2, 1), 0))
            assert float(abs(value - 1).mid()) <= float(bound.mid() + bound.rad())


@pytest.mark.parametrize("tau_g_h, ell_over_ell_c", [(2, 0.757), (3, 0.95)])
def test_axis_pieces_are_what_they_claim(bits, tau_g_h, ell_over_ell_c):
    """Below the family |D − 1| < 1, above it |2D/T − 1| < 1, at 40 points of each piece
    (Airy values); between pieces are short and next to the crossing."""
    fn = RodGravi(tau_g=tau_g_h * HOUR, ell_over_ell_c=ell_over_ell_c).characteristic().bind()
    rod = proofs.gravi_proofs(*fn.args)
    gamma, K, tau1 = proofs._groups(rod.params)
    pieces = family_axis.pieces(rod.notch().delta, rod._axis_top(), K, tau1, gamma)
    assert {p.kind for p in pieces} == {"below", "between", "above"}
    for piece in pieces:
        if piece.kind == "between":
            assert piece.t_hi < 1.2 * piece.t_lo
            continue
        for k in range(40):
            t = piece.t_lo * (piece.t_hi / piece.t_lo) ** (k / 39)
            _, beta, c = ball.gravi_coefficients(acb(0, t), *fn.args)
            d = ball.reduced_determinant(acb(1), beta, c)
            _, t_value = liouville_green.s_and_t(beta, c)
            off = d - 1 if piece.kind == "below" else 2 * d / t_value - 1
            assert float(abs(off).mid()) < 1, (piece, t)


@pytest.mark.parametrize("tau_g_h, ell_over_ell_c, expected", [
    (3, 0.757, 32), (2, 0.757, 288),
    # the direct winding passes ~1500 members in ~80000 segments (~40 s); the proof takes 0.4 s
    pytest.param(1, 0.5, 1496, marks=pytest.mark.slow)])
def test_counts_through_the_family_are_proofs_and_match_the_direct_winding(
        monkeypatch, tau_g_h, ell_over_ell_c, expected):
    """The proof (axis piece followed, the rest wound in ball arithmetic) gives the count that
    the double-precision winding passing every member of the family gives."""
    fn = RodGravi(tau_g=tau_g_h * HOUR, ell_over_ell_c=ell_over_ell_c).characteristic().bind()
    cert = certify(fn, exact=True)
    assert cert.proof and cert.unstable_roots == expected
    assert cert.evidence["axis_family"]["pieces"]["above"] >= 1
    monkeypatch.setattr(proofs, "MAX_FAMILY_MEMBERS", 10_000)
    direct = certify(RodGravi(tau_g=tau_g_h * HOUR, ell_over_ell_c=ell_over_ell_c)
                     .characteristic().bind())
    assert "axis_family" not in direct.evidence
    assert direct.unstable_roots == expected


@pytest.mark.parametrize("ell_over_ell_c", [0.56, 0.7])
def test_members_beyond_the_liouville_green_resolution_are_refused_before_winding(ell_over_ell_c):
    """τg = 1 h: where the family crosses the axis at |β| > LARGE_BETA (only the Liouville–Green
    enclosures apply) closer than twice what they resolve, the count is refused before the
    ball winding starts: a stated lower bound, at least the roots a box search finds in the
    right half of the contour away from the axis."""
    from continuation.roots.box import roots_in_box
    fn = RodGravi(tau_g=HOUR, ell_over_ell_c=ell_over_ell_c).characteristic().bind()
    cert = certify(fn)
    assert not cert.proof and cert.evidence["count_is_lower_bound"]
    assert "estimated before winding" in cert.evidence["proof_not_reached"]
    away = roots_in_box(fn, (0.3, 3.0, 0.3, 3.0)).omegas
    assert cert.unstable_roots >= 2 * len(away) >= 2
