"""Examples 1-5 of thesis section 2.4 ((2.32)-(2.49)) and the closed forms of Examples 1-2.

Figure parameters (Fig. 2.2): ℓ_0 = 1 cm, ℓ_g = 3 cm, ℓ_1 = 2 cm, k_1 = 0.05 h⁻¹, k ≈ 0.083 h⁻¹
(taken as 1/12 h⁻¹); Fig. 2.3: ℓ_0 = 0.9 cm, ℓ_g = 3 cm, k = 0.05 h⁻¹.

Where ℓ_0 < ℓ_g the whole organ grows until t*(0); P(t) is then 0 (the thesis' P formulas go
negative there) and s_v(P(t), t) = max(0, ℓ_v − ℓ_g).  With that reading the closed forms hold
for every ℓ_0; it only changes the third line of (2.46) when ℓ_1 < ℓ_0 < ℓ_g.
"""
from __future__ import annotations

import numpy as np

from continuation.validation import check_int, check_real
from models.growth.kinematics import GrowthProfile

__all__ = ["FIG_2_2", "FIG_2_3", "example_profile", "example_parameters",
           "example1_t_star", "example1_P", "example1_ell_v", "example1_s_v",
           "example2_t1_star", "example2_t_star", "example2_P", "example2_ell_v", "example2_s_v"]

FIG_2_2 = {"ell_0": 1.0, "ell_g": 3.0, "ell_1": 2.0, "k_1": 0.05, "k": 1.0 / 12.0}
FIG_2_3 = {"ell_0": 0.9, "ell_g": 3.0, "k": 0.05}


def example_parameters(example: int) -> dict:
    """Default parameters (cm, h) of the example as in Figs. 2.2-2.3."""
    example = check_int("example", example, 1, 5)
    base = dict(FIG_2_3 if example == 5 else FIG_2_2)
    if example != 2:
        base.pop("ell_1", None)
        base.pop("k_1", None)
    return base


def example_profile(example: int, k: float, ell_g: float, ell_1: float | None = None,
                    k_1: float | None = None) -> GrowthProfile:
    """F of Example 1-5:

    1. F = k (2.32);  2. F = k + (k_1 − k) H(ζ − (ℓ_g − ℓ_1)) (2.38);  3. F = 2kζ/ℓ_g (2.47);
    4. F = k(1 − cos 2πζ/ℓ_g) (2.48);  5. F = (2k/ℓ_g)(1 − cos 2πζ/ℓ_g) ζ (2.49).

    (Fig. 2.2's caption writes Example 2 as k H(ℓ_1 − ℓ_g − ζ) + k_1 H(ζ − ℓ_g + ℓ_1); the
    first Heaviside's argument must be ℓ_g − ℓ_1 − ζ, as in the text.)
    """
    example = check_int("example", example, 1, 5)
    k = check_real("k", k, 0.0, low_open=True)
    ell_g = check_real("ell_g", ell_g, 0.0, low_open=True)
    if example == 1:
        return GrowthProfile(lambda z: np.full_like(np.asarray(z, dtype=float), k), ell_g, (), "F = k")
    if example == 2:
        ell_1 = check_real("ell_1", ell_1, 0.0, ell_g, low_open=True, high_open=True)
        k_1 = check_real("k_1", k_1, 0.0, low_open=True)
        edge = ell_g - ell_1
        return GrowthProfile(lambda z: np.where(np.asarray(z) > edge, k_1, k), ell_g, (edge,),
                             "F = k + (k1 - k) H(zeta - (ell_g - ell_1))")
    if example == 3:
        return GrowthProfile(lambda z: 2 * k * np.asarray(z) / ell_g, ell_g, (), "F = 2 k zeta / ell_g")
    if example == 4:
        return GrowthProfile(lambda z: k * (1 - np.cos(2 * np.pi * np.asarray(z) / ell_g)), ell_g, (),
                             "F = k (1 - cos(2 pi zeta / ell_g))")
    return GrowthProfile(lambda z: 2 * k / ell_g * (1 - np.cos(2 * np.pi * np.asarray(z) / ell_g))
                         * np.asarray(z), ell_g, (), "F = (2k/ell_g)(1 - cos(2 pi zeta/ell_g)) zeta")


# -- Example 1 ------------------------------------------------------------------------------
def example1_t_star(S, ell_0, ell_g, k):
    """t*(S) = (1/k) ln(ℓ_g/(ℓ_0 − S)) (2.33) (negative for S < ℓ_0 − ℓ_g; +inf at the tip)."""
    S = np.asarray(S, dtype=float)
    with np.errstate(divide="ignore"):
        return np.log(ell_g / (ell_0 - S)) / k


def example1_P(t, ell_0, ell_g, k):
    """P(t) = max(0, ℓ_0 − ℓ_g e^{−kt}) (2.33)."""
    return np.maximum(0.0, ell_0 - ell_g * np.exp(-k * np.asarray(t, dtype=float)))


def example1_ell_v(t, ell_0, ell_g, k):
    """ℓ_v(t) of (2.35)."""
    t = np.asarray(t, dtype=float)
    t0 = float(example1_t_star(0.0, ell_0, ell_g, k))
    return np.where(t <= t0, ell_0 * np.exp(k * t),
                    max(ell_0, ell_g) + ell_g * k * (t - max(0.0, t0)))


def example1_s_v(S, t, ell_0, ell_g, k):
    """s_v(S, t) of (2.36) (broadcasts S and t)."""
    S, t = np.broadcast_arrays(np.asarray(S, dtype=float), np.asarray(t, dtype=float))
    ts = example1_t_star(np.minimum(S, ell_0 * (1 - 1e-15)), ell_0, ell_g, k)
    ts = np.where(S >= ell_0, np.inf, ts)
    exited = example1_ell_v(np.where(np.isfinite(ts), ts, 0.0), ell_0, ell_g, k) - ell_g
    growing = example1_ell_v(t, ell_0, ell_g, k) - (ell_0 - S) * np.exp(k * t)
    return np.where(S <= ell_0 - ell_g, S, np.where(t >= ts, exited, growing))


# -- Example 2 ------------------------------------------------------------------------------
def example2_t1_star(S, ell_0, ell_1, k_1):
    """t₁*(S) = (1/k_1) ln(ℓ_1/(ℓ_0 − S)) (2.40): S leaves the apical (k_1) zone."""
    S = np.asarray(S, dtype=float)
    with np.errstate(divide="ignore"):
        return np.log(ell_1 / (ell_0 - S)) / k_1


def example2_t_star(S, ell_0, ell_g, ell_1, k, k_1):
    """t*(S) of (2.43)."""
    S = np.asarray(S, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        basal = np.log((k_1 * ell_1 + k * (ell_g - ell_1)) / (k_1 * ell_1 + k * (ell_0 - ell_1 - S))) / k
        apical = (np.log(1 + k * (ell_g - ell_1) / (k_1 * ell_1)) / k
                  + np.log(ell_1 / (ell_0 - S)) / k_1)
    return np.where(S <= ell_0 - ell_1, basal, apical)


def example2_P(t, ell_0, ell_g, ell_1, k, k_1):
    """P(t) of (2.42), clamped at 0.

    Seed glitch: the first branch of (2.42) is printed ℓ_0 − [ℓ_g − ℓ_1(1 − (k_1/k)(1 − e^{kt}))]e^{−kt},
    which does not give P(0) = ℓ_0 − ℓ_g; solving the first case of (2.41) (and the direct
    length balance of the zone) gives ℓ_0 − [ℓ_g − ℓ_1(1 − k_1/k)(1 − e^{kt})]e^{−kt}, whose
    inverse is the first branch of (2.43) and whose switch time is the printed one.
    """
    t = np.asarray(t, dtype=float)
    switch = np.log(1 + k / k_1 * (ell_g / ell_1 - 1)) / k
    first = ell_0 - (ell_g - ell_1 * (1 - k_1 / k) * (1 - np.exp(k * t))) * np.exp(-k * t)
    second = ell_0 - ell_1 * (1 + k / k_1 * (ell_g / ell_1 - 1)) ** (k_1 / k) * np.exp(-k_1 * t)
    return np.maximum(0.0, np.where(t <= switch, first, second))


def example2_ell_v(t, ell_0, ell_g, ell_1, k, k_1):
    """ℓ_v(t) of (2.45)."""
    t = np.asarray(t, dtype=float)
    t1 = float(example2_t1_star(0.0, ell_0, ell_1, k_1))
    t0 = float(example2_t_star(0.0, ell_0, ell_g, ell_1, k, k_1))
    a = ell_0 * np.exp(k_1 * t)
    b = ((max(ell_0 - ell_1, 0.0) + ell_1 * k_1 / k) * np.exp(k * (t - max(0.0, t1)))
         + ell_1 * (1 - k_1 / k))
    c = max(ell_0, ell_g) + ((ell_g - ell_1) * k + ell_1 * k_1) * (t - max(0.0, t0))
    return np.where(t <= t1, a, np.where(t <= t0, b, c))


def example2_s_v(S, t, ell_0, ell_g, ell_1, k, k_1):
    """s_v(S, t) of (2.46), with s_v(P(t), t) = max(0, ℓ_v − ℓ_g) (module note)."""
    S, t = np.broadcast_arrays(np.asarray(S, dtype=float), np.asarray(t, dtype=float))
    Sc = np.minimum(S, ell_0 * (1 - 1e-15))
    ts = np.where(S >= ell_0, np.inf, example2_t_star(Sc, ell_0, ell_g, ell_1, k, k_1))
    t1s = np.where(S >= ell_0, np.inf, example2_t1_star(Sc, ell_0, ell_1, k_1))
    lv = example2_ell_v(t, ell_0, ell_g, ell_1, k, k_1)
    exited = example2_ell_v(np.where(np.isfinite(ts), ts, 0.0), ell_0, ell_g, ell_1, k, k_1) - ell_g
    apical = lv - (ell_0 - S) * np.exp(k_1 * t)
    P = example2_P(t, ell_0, ell_g, ell_1, k, k_1)
    basal_native = np.maximum(lv - ell_g, 0.0) + (S - P) * np.exp(k * t)
    with np.errstate(over="ignore", invalid="ignore"):
        basal_migrant = lv - ell_1 - ell_1 * k_1 / k * (np.exp(k * (t - t1s)) - 1)
    basal = np.where(S <= ell_0 - ell_1, basal_native, basal_migrant)
    inside = np.where(t <= t1s, apical, basal)
    return np.where(S <= ell_0 - ell_g, S, np.where(t > ts, exited, inside))
