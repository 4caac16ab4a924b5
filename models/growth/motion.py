"""The growing shoot's motion (thesis (B.55)-(B.57)): Example 1 with REGR k = 1/τ_g.

s(S, t), ℓ(t) and the inverse S(s, t), used by the growing-shoot simulation.
"""
from __future__ import annotations

import numpy as np

from continuation.validation import check_real
from models.growth._validated import remembered
from models.growth.examples import example1_ell_v, example1_s_v, example1_t_star

__all__ = ["exit_time", "shoot_length", "shoot_motion", "material_point"]


@remembered
def _check(ell_0, ell_g, tau_g):
    return (check_real("ell_0", ell_0, 0.0, low_open=True),
            check_real("ell_g", ell_g, 0.0, low_open=True),
            check_real("tau_g", tau_g, 0.0, low_open=True))


def exit_time(S, ell_0: float, ell_g: float, tau_g: float):
    """t*(S) = τ_g ln(ℓ_g/(ℓ_0 − S)) (after (B.56))."""
    ell_0, ell_g, tau_g = _check(ell_0, ell_g, tau_g)
    return example1_t_star(S, ell_0, ell_g, 1.0 / tau_g)


def shoot_length(t, ell_0: float, ell_g: float, tau_g: float):
    """ℓ(t) of (B.56)."""
    ell_0, ell_g, tau_g = _check(ell_0, ell_g, tau_g)
    return example1_ell_v(t, ell_0, ell_g, 1.0 / tau_g)


def shoot_motion(S, t, ell_0: float, ell_g: float, tau_g: float):
    """s(S, t) of (B.55)."""
    ell_0, ell_g, tau_g = _check(ell_0, ell_g, tau_g)
    return example1_s_v(S, t, ell_0, ell_g, 1.0 / tau_g)


def material_point(s, t, ell_0: float, ell_g: float, tau_g: float):
    """S(s, t) of (B.57), with t̄*(s, t) = t + τ_g (s + ℓ_g − ℓ(t))/ℓ_g; s ∈ [0, ℓ(t)]."""
    ell_0, ell_g, tau_g = _check(ell_0, ell_g, tau_g)
    s, t = np.broadcast_arrays(np.asarray(s, dtype=float), np.asarray(t, dtype=float))
    ell = shoot_length(t, ell_0, ell_g, tau_g)
    t_bar = t + tau_g * (s + ell_g - ell) / ell_g
    ell_bar = shoot_length(t_bar, ell_0, ell_g, tau_g)
    exited = ell_0 + (s - ell_bar) * np.exp(-t_bar / tau_g)
    growing = ell_0 + (s - ell) * np.exp(-t / tau_g)
    return np.where(s <= ell_0 - ell_g, s, np.where(s <= ell - ell_g, exited, growing))
