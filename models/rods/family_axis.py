"""The turn of rod-gravi's reduced determinant D along the imaginary axis through the
near-zero family, proven piece by piece (counts at small τg).

At small τg the family of roots next to ω̂ = 0 has tens of thousands of members in
Re ω̂ > 0 (β = b of (3.33) grows like K/ω̂ while Re β → −K(1 + τ1)/τ1² on the axis, so
γ e^{−β}/β³ of the Liouville–Green form is large for all |β| below (γ e^{−Re β})^{1/3}).
A winding that passes each member is hopeless; but on the axis ω̂ = it, in the form
D = S + (D − S), S = 1 + T/2, T = 2γ(e^{−β} − 1 + β)/β³ (:mod:`models.rods.liouville_green`),
each piece [t_a, t_b] of the axis is one of three kinds:

- **below** the family (|T| small): |D − 1| ≤ |T|/2 + |D − S| < 1 on the whole piece, so D
  stays in the right half-plane and its arg changes by Arg D(t_b) − Arg D(t_a);
- **above** (|T| large): |2D/T − 1| ≤ 2/|T| + 2|D − S|/|T| < 1 on the whole piece, so the
  arg of D follows that of T, known in closed form:
  arg T = arg 2γ − Im β − 3 Arg β + Arg(1 − e^{β}(1 − β)), each term continuous on the piece
  (Im β < 0 there, and |e^{β}(1 − β)| < 1); the change is that of arg T plus the change of
  Arg(2D/T) between the ends;
- **between** (next to the axis crossing of the family): the ball-arithmetic winding along
  the piece (:func:`continuation.certificates.ball.ball_arg_change`), with the
  Liouville–Green enclosures over each segment's box.

The bounds over a piece come from closed forms on the axis: |β| = K/(t √(t² + τ1²)) (monotone)
and Re β = −K (cos t + τ1 sinc t)/(t² + τ1²), enclosed in ``arb`` over the interval; the
pieces are split (geometrically) until each is above or below or too short to split.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from continuation.errors import NumericalFailure
from models.rods import ball, liouville_green

#: a piece that is neither above nor below is split until its ends are this close (relative);
#: what is left is wound past in ball arithmetic
MIN_RATIO = 1 + 1e-7
#: the pieces [t, 2t] the axis is cut into before classification
FIRST_RATIO = 2.0
#: where only the Liouville–Green enclosures apply, members closer to the axis than this many
#: times their resolution are refused before winding (:func:`_grazes`)
LG_ONLY_MARGIN = 2.0


@dataclass(frozen=True)
class Piece:
    """[t_lo, t_hi] on the imaginary axis and its kind ("below", "above", "between")."""

    t_lo: float
    t_hi: float
    kind: str


def _flint():
    return ball._flint()


def axis_bounds(t_lo: float, t_hi: float, K, tau1):
    """(|β|_lo, |β|_hi, Re β_lo, Re β_hi, Im β_hi) over ω̂ = it, t ∈ [t_lo, t_hi] (arb)."""
    flint = _flint()
    arb = flint.arb
    lo, hi = arb(t_lo), arb(t_hi)
    size_lo = (K / (hi * (hi * hi + tau1 * tau1).sqrt())).lower()
    size_hi = (K / (lo * (lo * lo + tau1 * tau1).sqrt())).upper()
    t = arb(0.5 * (t_lo + t_hi), 0.5 * (t_hi - t_lo)).union(lo).union(hi)
    re = -K * (t.cos() + tau1 * t.sinc()) / (t * t + tau1 * tau1)
    im = -K * (tau1 * t.cos() - t * t.sin()) / (t * (t * t + tau1 * tau1))
    return arb(size_lo), arb(size_hi), re.lower(), re.upper(), im.upper()


def classify(t_lo: float, t_hi: float, K, tau1, gamma) -> str:
    """The kind of the piece [t_lo, t_hi] (module docstring); γ an arb ball."""
    flint = _flint()
    arb = flint.arb
    size_lo, size_hi, re_lo, re_hi, im_hi = axis_bounds(t_lo, t_hi, K, tau1)
    g_hi, g_lo = abs(gamma).upper(), abs(gamma).lower()
    t_max = 2 * g_hi * ((-re_lo).exp() + 1 + size_hi) / size_lo ** 3
    error = liouville_green.negative_error(size_lo, re_lo, re_hi, g_hi, t_max)
    if error is None:
        return "between"
    if t_max / 2 + error < 1:
        return "below"
    t_min = 2 * g_lo * ((-re_hi).exp() - 1 - size_hi) / size_hi ** 3
    tail = re_hi.exp() * (1 + size_hi)           # |e^{β}(1 − β)|
    if t_min > 0 and 2 * (1 + error) / t_min < 1 and im_hi < 0 and tail < 1:
        return "above"
    return "between"


def pieces(t_from: float, t_to: float, K, tau1, gamma) -> list[Piece]:
    """[t_from, t_to] cut into classified pieces, in increasing t."""
    edges = [t_from]
    while edges[-1] * FIRST_RATIO < t_to:
        edges.append(edges[-1] * FIRST_RATIO)
    edges.append(t_to)
    todo = list(zip(edges[:-1], edges[1:]))
    done = []
    while todo:
        a, b = todo.pop()
        kind = classify(a, b, K, tau1, gamma)
        # split only a piece whose ends are not both between as points: inside the family's
        # crossing no split helps, next to it the split finds where below or above begins
        if kind == "between" and b > a * MIN_RATIO and not (
                classify(a, a, K, tau1, gamma) == classify(b, b, K, tau1, gamma) == "between"):
            mid = math.sqrt(a * b)
            if a < mid < b:
                todo += [(a, mid), (mid, b)]
                continue
        done.append(Piece(a, b, kind))
    done.sort(key=lambda p: p.t_lo)
    return _merged(done)


def _merged(found: list[Piece]) -> list[Piece]:
    out: list[Piece] = []
    for piece in found:
        if out and out[-1].kind == piece.kind and out[-1].t_hi == piece.t_lo:
            out[-1] = Piece(out[-1].t_lo, piece.t_hi, piece.kind)
        else:
            out.append(piece)
    return out


@dataclass
class AxisTurn:
    """The proven change of arg D along ω̂ = it from t = ``t_from`` up to ``t_to``."""

    total: object          # arb
    pieces: list
    segments: int

    def evidence(self) -> dict:
        kinds = {}
        for p in self.pieces:
            kinds[p.kind] = kinds.get(p.kind, 0) + 1
        return {"arg_change": str(self.total), "pieces": kinds, "ball_segments": self.segments,
                "turns": str(self.total / (2 * _flint().arb.pi()))}


@dataclass(frozen=True)
class AxisPiece:
    """The piece i·t_from … i·t_to of the imaginary axis for :func:`axis_turn` (what
    :func:`continuation.certificates.singular.proven_count` asks of ``axis_family``).
    rod-gravi's coefficients are real on the real axis, so D(conj ω̂) = conj D(ω̂)."""

    proofs: object
    t_from: float
    t_to: float

    def turn(self) -> AxisTurn:
        return axis_turn(self.proofs, self.t_from, self.t_to)


def axis_turn(proofs, t_from: float, t_to: float) -> AxisTurn:
    """The change of arg D along the axis from i t_from to i t_to (``proofs`` a rod-gravi
    :class:`models.rods.proofs.RodProofs`), proven in ball arithmetic.

    Raises
    ------
    NumericalFailure
        When a point value of D cannot be enclosed away from 0 or a piece cannot be wound.
    """
    from continuation.certificates.ball import ball_arg_change
    flint = _flint()
    acb, arb = flint.acb, flint.arb
    from models.rods.proofs import _groups
    gamma, K, tau1 = _groups(proofs.params)
    found = pieces(t_from, t_to, K, tau1, gamma)
    total, segments = arb(0), 0
    for piece in found:
        if piece.kind == "between":
            if _grazes(piece, K, tau1, gamma):
                raise _undecided(piece, K, tau1, "estimated before winding")
            try:
                members = float(K.mid()) / (2 * math.pi * float(tau1.mid())) * (
                    1 / piece.t_lo - 1 / piece.t_hi)
                change, detail = ball_arg_change([1j * piece.t_lo, 1j * piece.t_hi],
                                                 proofs.d_acb, per_edge=8,
                                                 max_segments=int(20_000 + 400 * members),
                                                 raise_precision=False)
            except NumericalFailure as why:
                raise _undecided(piece, K, tau1, str(why)) from None
            total += change
            segments += int(detail["segments"])
            continue
        d_lo, d_hi = _point_value(proofs, piece.t_lo), _point_value(proofs, piece.t_hi)
        if piece.kind == "below":
            total += d_hi.arg() - d_lo.arg()
        else:
            total += _t_arg(proofs, piece.t_hi, d_hi) - _t_arg(proofs, piece.t_lo, d_lo)
    return AxisTurn(total, found, segments)


def _undecided(piece: Piece, K, tau1, why: str) -> NumericalFailure:
    members = float(K.mid()) / (2 * math.pi * float(tau1.mid())) * (1 / piece.t_lo - 1 / piece.t_hi)
    return NumericalFailure(
        f"the near-zero family crosses the imaginary axis at ω̂ ≈ i·{piece.t_lo:.4g} at a "
        f"grazing angle: about {max(members, 1):.0f} members lie there closer to the axis than "
        f"the enclosures of D resolve, so their side of it (the count of unstable roots) is not "
        f"decided ({why})")


def _grazes(piece: Piece, K, tau1, gamma) -> bool:
    """Whether the members next to the crossing lie far closer to the axis than the
    Liouville–Green enclosures resolve (a winding would bisect to its floor and fail).

    Estimates, used only to refuse early: along the family Re ω̂ ≈ t² (3/K) log(t/t_c)
    (from −Re β = log(|β|³/γ), Re β ≈ K Re(1/ω̂) − K(1 + τ1)/τ1²), so its members, Δt =
    2π t² τ1/K apart, lie about (3t/K)Δt/2 from the axis at t_c; D there is resolved at a
    distance ~ε t/|β|, ε the enclosure's relative error (a few γ/(Re β/2)³ at the crossing).

    Where |β| > LARGE_BETA on the whole piece the Liouville–Green enclosures are the only
    ones tried (:meth:`models.rods.proofs.RodProofs.d_acb`): the members must then lie
    LG_ONLY_MARGIN times farther out than they resolve (on the 40 × 40 atlas at τg = 1-3 h
    every such winding failed, the closest at a ratio 1.43).  Elsewhere the Taylor forms
    resolve far closer, and only members 10 times closer are refused."""
    from models.rods.proofs import LARGE_BETA
    k, t1, g = float(K.mid()), float(tau1.mid()), float(abs(gamma).mid())
    t = piece.t_lo
    rho = k * (1 + t1) / (2 * t1 * t1)
    size = k / (t * math.sqrt(t * t + t1 * t1))
    typical = (3 * t / k) * (2 * math.pi * t * t * t1 / k) / 2
    resolved = (0.6 * g / rho ** 3 + 3 * g / size) * t / size
    smallest = k / (piece.t_hi * math.sqrt(piece.t_hi ** 2 + t1 * t1))
    if smallest > LARGE_BETA:
        return typical < LG_ONLY_MARGIN * resolved
    return typical < resolved / 10


def _t_arg(proofs, t: float, d):
    """arg T (the continuous form of the module docstring, without the constant arg 2γ)
    plus Arg(2D/T) at ω̂ = it."""
    flint = _flint()
    acb = flint.acb
    a, beta, gamma = proofs._ball_coefficients(acb(0, t))
    beta = beta / a
    _, t_value = liouville_green.s_and_t(beta, gamma / a)
    continuous = -beta.imag - 3 * beta.arg() + (1 - beta.exp() * (1 - beta)).arg()
    return continuous + (2 * d / t_value).arg()


def _point_value(proofs, t: float):
    """D(it) enclosed away from 0, at the working precision raised until it is."""
    flint = _flint()
    acb, ctx = flint.acb, flint.ctx
    old = ctx.prec
    try:
        for prec in (old, 2 * old, 4 * old, 8 * old, 16 * old):
            ctx.prec = prec
            value = proofs.d_acb(acb(0, t))
            if value.is_finite() and not value.contains(0) and value.rad() < 1e-3 * abs(value).mid():
                return value
    finally:
        ctx.prec = old
    raise NumericalFailure(f"D(i·{t:.6g}) of rod-gravi is not enclosed away from 0 at "
                           f"{16 * old} bits")
