"""A simulation run and its limit-cycle verdict, as the command line and reports see it."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from continuation.limit_cycle import LimitCycleAnalysis


@dataclass
class Simulation:
    """Time series of one observable of a run, and its analysis.

    ``t`` is in the model's time unit (``time_unit`` seconds each; 1.0 for SI models);
    ``units`` says what that is ("dimensionless (t/τr)" or "s").  ``extra`` carries model
    specific series (tip trajectory, shapes) for plots.
    """

    model: str
    t: np.ndarray
    observable: np.ndarray
    observable_name: str
    analysis: LimitCycleAnalysis
    time_unit: float = 1.0
    units: str = "s"
    parameters: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)
    stepper: dict = field(default_factory=dict)

    def summary(self) -> dict:
        a = self.analysis
        return {"model": self.model, "verdict": a.verdict, "settled": a.settled, "oscillates": a.oscillates,
                "period": a.period, "period_spread": a.period_spread, "amplitude": a.amplitude,
                "growth_rate": a.growth_rate, "orbit": a.orbit, "axis_ratio": a.axis_ratio,
                "observable": self.observable_name, "time_units": self.units,
                "time_unit_s": self.time_unit, "t_end": float(self.t[-1]), "message": a.message,
                "parameters": self.parameters, "stepper": self.stepper}

    def plot(self, path: str) -> None:
        """Time series (and the tip trajectory when there is one) as a PNG."""
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        panels = 2 if "tip_e1" in self.extra else 1
        fig, axes = plt.subplots(1, panels, figsize=(6 * panels, 3.6), squeeze=False)
        ax = axes[0, 0]
        ax.plot(self.t, self.observable, lw=1)
        ax.set_xlabel(f"t ({self.units})")
        ax.set_ylabel(self.observable_name)
        ax.set_title(f"{self.model}: {self.analysis.verdict}")
        if panels == 2:
            ax = axes[0, 1]
            ax.plot(self.extra["tip_e1"], self.extra["tip_e3"], lw=0.8)
            ax.set_aspect("equal")
            ax.set_xlabel("tip · e1")
            ax.set_ylabel("tip · e3")
            ax.set_title(f"orbit: {self.analysis.orbit}")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)

    def __repr__(self) -> str:
        a = self.analysis
        return (f"Simulation({self.model}: {a.verdict}, period={a.period:.6g} {self.units}, "
                f"amplitude={a.amplitude:.4g})")
