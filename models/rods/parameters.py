"""Physical parameters of the rod models (thesis Table 3.1) and derived quantities.

All values are SI.  ``I = π r⁴/4`` (second moment of area of a circular section),
``q = ρ g π r²`` (weight per unit length), ``ℓc = (α0 E I / q)^{1/3}`` (self-buckling length,
thesis (3.36)), and the dimensionless groups of thesis (3.29):
``y = q ℓ³/(E I)``, ``τ1 = τr/τm``, ``τ2 = τr²/(τg τm)``, ``μ = ℓ/r``.
"""
from __future__ import annotations

import math
from typing import Mapping

from models.base import Alias, Parameter
from models.rods.greenhill import alpha0

MINUTE = 60.0
HOUR = 3600.0

ELL = Parameter("ell", "m", 0.06, 0.0, math.inf, "shoot length (whole organ active, ℓ ≤ ℓg)",
                "ℓ", low_open=True)
ELL_OVER_ELL_C = Parameter("ell_over_ell_c", "1", 1.0, 0.0, math.inf,
                           "shoot length over the self-buckling length ℓc (3.36)", "ℓ/ℓc",
                           low_open=True)
TAU_G = Parameter("tau_g", "s", 20 * HOUR, 0.0, math.inf, "growth time", "τg", low_open=True)
TAU_R = Parameter("tau_r", "s", 12 * MINUTE, 0.0, math.inf,
                  "gravitropic delay (the time unit of ω)", "τr", low_open=True)
TAU_M = Parameter("tau_m", "s", 12 * MINUTE, 0.0, math.inf, "gravitropic memory", "τm",
                  low_open=True)
TAU_RP = Parameter("tau_rp", "s", 12 * MINUTE, 0.0, math.inf, "proprioceptive delay", "τ̄r", low_open=True)
TAU_MP = Parameter("tau_mp", "s", 12 * MINUTE, 0.0, math.inf, "proprioceptive memory", "τ̄m", low_open=True)
#: τ̄r/τ̄m for which the proprioceptive characteristic (3.47), (ω̂² + (τ̄r/τ̄m) ω̂) e^{ω̂} +
#: η τ̄r²/(τ̄m τg), is certified: above 50 Pontryagin's strip would have to be higher than
#: τ̄r/τ̄m (the factor vanishes at ω̂ = −τ̄r/τ̄m), beyond what it resolves; below 1e-6 the two
#: roots near ω̂ = 0 nearly merge and the certificate's cost grows without bound.
MEMORY_RATIO_RANGE = (1e-6, 50.0)
TAU_MP_RANGE_TEXT = "tau_rp/50 <= tau_mp <= 1e6 tau_rp"


def check_memory_ratio(tau_rp: float, tau_mp: float) -> None:
    """Raise ValueError naming ``tau_mp`` unless τ̄r/τ̄m is in :data:`MEMORY_RATIO_RANGE`."""
    low, high = MEMORY_RATIO_RANGE
    if not low <= tau_rp / tau_mp <= high:
        raise ValueError(f"tau_mp must be in [{tau_rp / high:g}, {tau_rp / low:g}] s at tau_rp = "
                         f"{tau_rp:g} s ({TAU_MP_RANGE_TEXT}: the stability certificate of (3.47) "
                         f"holds there); got {tau_mp:g}")


BETA = Parameter("beta", "1", 0.8, 0.0, math.inf, "gravitropic sensitivity", "β")
ETA = Parameter("eta", "1", 20.0, 0.0, math.inf, "proprioceptive sensitivity", "η")
RADIUS = Parameter("r", "m", 0.5e-3, 0.0, math.inf, "cross-sectional radius", "r",
                   low_open=True)
YOUNG = Parameter("E", "Pa", 10e6, 0.0, math.inf, "Young's modulus E0", "E", low_open=True)
DENSITY = Parameter("rho", "kg/m^3", 1000.0, 0.0, math.inf, "mass density", "ρ",
                    low_open=True)
GRAVITY = Parameter("g", "m/s^2", 9.81, 0.0, math.inf, "gravitational acceleration", "g",
                    low_open=True)


def second_moment(r: float) -> float:
    """I = π r⁴ / 4 (m⁴) of a circular cross section of radius ``r`` (m)."""
    return math.pi * r ** 4 / 4.0


def load_per_length(rho: float, g: float, r: float) -> float:
    """q = ρ g π r² (N/m), the thesis' assumption (iii) of Section 3.2."""
    return rho * g * math.pi * r ** 2


def critical_length(E: float, r: float, rho: float, g: float) -> float:
    """Self-buckling length ℓc = (α0 E I / q)^{1/3} in metres (thesis (3.36))."""
    return (alpha0() * E * second_moment(r) / load_per_length(rho, g, r)) ** (1.0 / 3.0)


def critical_length_of(values: Mapping[str, float]) -> float:
    """ℓc from a mapping holding ``E``, ``r``, ``rho``, ``g`` (SI)."""
    return critical_length(values["E"], values["r"], values["rho"], values["g"])


def dimensionless_groups(ell: float, tau_g: float, tau_r: float, tau_m: float, r: float,
                         E: float, rho: float, g: float) -> dict[str, float]:
    """The groups of thesis (3.29): ``y``, ``tau1``, ``tau2``, ``mu``."""
    return {"y": load_per_length(rho, g, r) * ell ** 3 / (E * second_moment(r)),
            "tau1": tau_r / tau_m, "tau2": tau_r ** 2 / (tau_g * tau_m), "mu": ell / r}


def ell_alias() -> Alias:
    """``ell_over_ell_c`` accepted in place of ``ell`` (ℓ = (ℓ/ℓc)·ℓc(E, r, ρ, g))."""
    return Alias("ell_over_ell_c", "ell",
                 to_target=lambda x, values: x * critical_length_of(values),
                 from_target=lambda ell, values: ell / critical_length_of(values),
                 parameter=ELL_OVER_ELL_C)
