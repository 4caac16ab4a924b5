"""The ``growth`` model entry (thesis 2.4): tip-growth kinematics and its derivation checks."""
from __future__ import annotations

import math

from models.base import Model, Parameter


class GrowthModel(Model):
    """Tip growth, Examples 1-5, scheme (2.31)."""

    name = "growth"
    description = "tip-growth kinematics, Examples 1-5, scheme (2.31)"
    reference = "thesis section 2.4, (2.72), (B.55)-(B.57)"
    parameters = (
        Parameter("ell_0", "m", 0.01, 0.0, math.inf, "initial organ length", "ℓ0", low_open=True),
        Parameter("ell_g", "m", 0.03, 0.0, math.inf, "growth-zone length", "ℓg", low_open=True),
        Parameter("tau_g", "s", 12 * 3600.0, 0.0, math.inf, "growth time 1/k", "τg", low_open=True),
        Parameter("example", "1", 1, 1, 5, "growth-rate profile: Example 1-5 of section 2.4", "example"),
    )

    #: scheme (2.31) takes steps of at most 3 min: 1000 h is at most 20000 steps
    max_t_end = 1000 * 3600.0

    def simulate(self, t_end: float | None = None, *, h: float | None = None):
        """Scheme (2.31) for Example ``example`` (``motility simulate growth``); SI summary.

        ``h`` (s) defaults to 3 min, or t_end/20 for runs shorter than an hour, so that a short
        ``--t-end`` is not refused over a step the user never chose.
        """
        from models.growth.cli import simulate_growth
        example = self.values["example"]
        if example != int(example):
            raise ValueError(f"example must be an integer in [1, 5]; got {example:g}")
        if t_end is not None and not 0 < t_end <= self.max_t_end:
            raise ValueError(f"t_end must be in (0, {self.max_t_end / 3600:g} h]; got {t_end:g} s")
        if h is None:
            h = min(0.05 * 3600.0, (60 * 3600.0 if t_end is None else t_end) / 20)
        kwargs = {"ell_0": self.values["ell_0"], "ell_g": self.values["ell_g"], "k": 1.0 / self.values["tau_g"]}
        return simulate_growth(int(example), t_end=60 * 3600.0 if t_end is None else t_end, h=h, **kwargs)

    def plot_simulation(self, run: dict, path: str) -> None:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 3.6))
        hours = [t / 3600 for t in run["t"]]
        ax.plot(hours, [v * 100 for v in run["ell_v"]], label="ℓ_v (cm)")
        ax.plot(hours, [v * 100 for v in run["P"]], label="P (cm)")
        ax.set_xlabel("t (h)")
        ax.legend()
        ax.set_title(f"tip growth, Example {run['example']}")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)

    def derivation_checks(self):
        from models.growth.symbolic import derivation_checks
        return derivation_checks()
