"""Bifurcations of periodic orbits along a branch: typed records and their test functions.

Between two consecutive orbits of a branch a bifurcation is detected by a sign change of its
test function and refined by the Illinois (modified regula falsi) iteration along the branch:

- ``fold`` (a multiplier through +1, a turning point in the parameter): ψ = dμ/ds, the
  parameter component of the branch's unit tangent;
- ``period_doubling`` (a real multiplier through −1): ψ = −μ − 1 for the real negative
  multiplier closest to −1;
- ``torus`` (Neimark–Sacker, a complex pair through the unit circle): ψ = |μ| − 1 for the
  non-real pair closest to the unit circle.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

KINDS = ("fold", "period_doubling", "torus")


@dataclass(frozen=True, eq=False)
class CycleBifurcation:
    """A bifurcation of a cycle on a branch.

    Attributes
    ----------
    kind : str
        "fold", "period_doubling" or "torus".
    parameter : str
    value : float
        Refined parameter value.
    bracket : (float, float)
        Parameter values of the two orbits between which the test function changed sign (for a
        fold the refined value lies beyond both: it is the turning point).
    period : float
        Period at the refined point (system time unit).
    multiplier : complex
        The critical multiplier at the refined point (+1 for a fold is the second one near 1).
    test_value : float
        |ψ| at the refined point.
    refined : bool
        False when the refinement hit its iteration limit (the value is then the last iterate).
    orbit : Orbit
        The refined orbit (not serialised).
    """

    kind: str
    parameter: str
    value: float
    bracket: tuple
    period: float
    multiplier: complex
    test_value: float
    refined: bool
    orbit: object = field(default=None, repr=False)

    def as_json(self) -> dict:
        return {"kind": self.kind, "parameter": self.parameter, "value": self.value,
                "bracket": list(self.bracket), "period": self.period,
                "multiplier": {"re": self.multiplier.real, "im": self.multiplier.imag},
                "test_value": self.test_value, "refined": self.refined}


def _nontrivial(multipliers: np.ndarray) -> np.ndarray:
    mu = np.asarray(multipliers)
    return np.delete(mu, int(np.argmin(np.abs(mu - 1))))


def period_doubling_test(multipliers) -> tuple[float, complex]:
    """ψ = −μ − 1 for the real negative multiplier closest to −1 (−inf if there is none)."""
    mu = _nontrivial(multipliers)
    real_negative = mu[(np.abs(mu.imag) <= 1e-12 * np.maximum(1, np.abs(mu))) & (mu.real < 0)]
    if len(real_negative) == 0:
        return -np.inf, complex("nan")
    pick = real_negative[int(np.argmin(np.abs(real_negative + 1)))]
    return float(-pick.real - 1), complex(pick)


def torus_test(multipliers) -> tuple[float, complex]:
    """ψ = |μ| − 1 for the non-real multiplier closest to the unit circle (−inf if none)."""
    mu = _nontrivial(multipliers)
    pairs = mu[np.abs(mu.imag) > 1e-12 * np.maximum(1, np.abs(mu))]
    pairs = pairs[pairs.imag > 0]
    if len(pairs) == 0:
        return -np.inf, complex("nan")
    pick = pairs[int(np.argmin(np.abs(np.abs(pairs) - 1)))]
    return float(abs(pick) - 1), complex(pick)


def fold_multiplier(multipliers) -> complex:
    """The non-trivial multiplier closest to +1."""
    mu = _nontrivial(multipliers)
    return complex(mu[int(np.argmin(np.abs(mu - 1)))])


def changes(a: float, b: float) -> bool:
    """A sign change between two finite test values."""
    return bool(np.isfinite(a) and np.isfinite(b) and (a > 0) != (b > 0))


def illinois(psi, a: float, fa: float, b: float, fb: float, *, xtol: float, ftol: float,
             max_iter: int = 30):
    """Root of ψ in [a, b] (fa, fb of opposite signs) by the Illinois method.

    Returns (x, ψ(x), payload of the last evaluation, converged)."""
    payload = None
    x, fx = b, fb
    for _ in range(max_iter):
        x = b - fb * (b - a) / (fb - fa)
        fx, payload = psi(x)
        if abs(fx) <= ftol:
            return x, fx, payload, True
        if (fx > 0) != (fb > 0):
            a, fa = b, fb
        else:
            fa = fa / 2          # the Illinois modification: the retained end counts half
        b, fb = x, fx
        if abs(b - a) <= xtol:
            return x, fx, payload, True
    return x, fx, payload, False
