"""Lignification: stiffening of the rod after it leaves the growth zone (thesis (2.72)).

    E(s_v, t) = E_1 − (E_1 − E_0) exp(−max{0, t − t*(S(s_v, t))}/τ_ℓ)
"""
from __future__ import annotations

import numpy as np

from continuation.validation import check_real
from models.growth._validated import remembered

__all__ = ["young_modulus_material", "young_modulus"]


@remembered
def _moduli(E_0, E_1, tau_ell):
    E_0 = check_real("E_0", E_0, 0.0, low_open=True)
    return E_0, check_real("E_1", E_1, E_0), check_real("tau_ell", tau_ell, 0.0, low_open=True)


def young_modulus_material(t, t_star, E_0: float, E_1: float, tau_ell: float):
    """(2.72) at a material point with exit time ``t_star`` (arrays broadcast).

    Parameters
    ----------
    t, t_star : time and exit time t*(S) (same unit as tau_ell)
    E_0, E_1 : Pa, minimum and maximum Young's modulus (0 < E_0 ≤ E_1)
    tau_ell : lignification time τ_ℓ (> 0)
    """
    E_0, E_1, tau_ell = _moduli(E_0, E_1, tau_ell)
    age = np.maximum(0.0, np.asarray(t, dtype=float) - np.asarray(t_star, dtype=float))
    return E_1 - (E_1 - E_0) * np.exp(-age / tau_ell)


def young_modulus(s, t, ell_0: float, ell_g: float, tau_g: float, E_0: float, E_1: float,
                  tau_ell: float):
    """(2.72) in spatial coordinates for the shoot's growth law (B.55)-(B.57):
    S = S(s, t) from :func:`models.growth.motion.material_point`, t*(S) = τ_g ln(ℓ_g/(ℓ_0 − S))."""
    from models.growth.motion import exit_time, material_point
    S = material_point(s, t, ell_0, ell_g, tau_g)
    return young_modulus_material(t, exit_time(S, ell_0, ell_g, tau_g), E_0, E_1, tau_ell)
