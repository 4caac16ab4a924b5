"""A simulation run and its limit-cycle verdict, as the command line and reports see it."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from continuation.dde.limit_cycle import LimitCycleAnalysis


@dataclass
class Simulation:
    """Time series of one observable of a run, and its analysis.

    ``t`` is in the model's time unit (``time_unit`` seconds each; 1.0 for SI models);
    ``units`` says what that is ("dimensionless (t/τr)" or "s").  ``extra`` carries model
    specific series (tip trajectory, shapes) for plots; ``measurements`` carries model specific
    results that go into the JSON summary (e.g. the shoot's window-by-window periods).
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
    measurements: dict = field(default_factory=dict)

    def summary(self) -> dict:
        a = self.analysis
        standard = {"model": self.model, "verdict": a.verdict, "settled": a.settled, "oscillates": a.oscillates,
                    "period": a.period, "period_spread": a.period_spread, "amplitude": a.amplitude,
                    "growth_rate": a.growth_rate, "orbit": a.orbit, "axis_ratio": a.axis_ratio,
                    "observable": self.observable_name, "time_units": self.units,
                    "time_unit_s": self.time_unit, "t_end": float(self.t[-1]), "message": a.message,
                    "parameters": self.parameters, "stepper": self.stepper}
        clash = set(self.measurements) & set(standard)
        if clash:
            raise ValueError(f"measurements: names {sorted(clash)} are summary keys; pick others")
        return {**self.measurements, **standard}

    def plot(self, path: str) -> None:
        """Write :meth:`figure` to ``path`` (PNG unless the suffix says otherwise)."""
        from continuation.plotting import save
        save(self.figure(), path, dpi=110)

    def figure(self):
        """A matplotlib figure of the run (:func:`continuation.plotting.simulation_figure`):
        the time series, and the panels ``extra`` provides (phase portrait, shapes, orbit)."""
        from continuation.plotting import simulation_figure
        return simulation_figure(self)

    def _repr_png_(self) -> bytes:
        from continuation.plotting import png_bytes
        return png_bytes(self.figure())

    def _repr_html_(self) -> str:
        from continuation.records import html_table
        a = self.analysis
        return html_table(f"Simulation of {self.model}", [
            ("verdict", a.verdict), ("period", f"{a.period:.6g} {self.units}"),
            ("amplitude", f"{a.amplitude:.4g}"), ("observable", self.observable_name),
            ("t end", f"{float(self.t[-1]):.6g} {self.units}"), ("message", a.message)])

    def __repr__(self) -> str:
        a = self.analysis
        return (f"Simulation({self.model}: {a.verdict}, period={a.period:.6g} {self.units}, "
                f"amplitude={a.amplitude:.4g})")

