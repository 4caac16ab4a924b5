"""The ``growth`` model entry (seed 2.4): tip-growth kinematics and its derivation checks."""
from __future__ import annotations

import math

from models.base import Model, Parameter


class GrowthModel(Model):
    """Tip growth, Examples 1-5, scheme (2.31)."""

    name = "growth"
    description = "tip-growth kinematics, Examples 1-5, scheme (2.31)"
    reference = "seed section 2.4, (2.72), (B.55)-(B.57)"
    parameters = (
        Parameter("ell_0", "m", 0.01, 0.0, math.inf, "initial organ length", "ℓ0", low_open=True),
        Parameter("ell_g", "m", 0.03, 0.0, math.inf, "growth-zone length", "ℓg", low_open=True),
        Parameter("tau_g", "s", 12 * 3600.0, 0.0, math.inf, "growth time 1/k", "τg", low_open=True),
    )

    def derivation_checks(self):
        from models.growth.symbolic import derivation_checks
        return derivation_checks()
