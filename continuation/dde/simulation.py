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
        """Write :meth:`figure` as a PNG."""
        import matplotlib.pyplot as plt
        fig = self.figure()
        fig.savefig(path, dpi=110)
        plt.close(fig)

    def figure(self):
        """A matplotlib figure of the run in the thesis' kinds of panel, each drawn when
        ``extra`` has it:

        time series (always); phase portrait (``extra["phase"]``: dict with x, y, xlabel,
        ylabel); superposed shapes (``extra["shapes"]``: centre lines (N, 3) in metres) — in
        the (e1, e2) plane when planar, else in 3D with the tip trajectory (``extra["tip"]``,
        (M, 3)) and its projections on the coordinate planes; the tip's (e1, e3) projection
        with the orbit classification (``extra["tip_e1"]``, ``extra["tip_e3"]``).
        """
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        extra = self.extra
        shapes = [np.asarray(x, float) for x in extra.get("shapes", ())]
        planar = all(np.max(np.abs(x[:, 2])) == 0 for x in shapes)
        kinds = ["series"] + (["phase"] if "phase" in extra else []) \
            + (["shapes"] if shapes else []) + (["orbit"] if "tip_e1" in extra else [])
        fig = plt.figure(figsize=(4.6 * len(kinds), 3.9))
        for k, kind in enumerate(kinds, start=1):
            three_d = kind == "shapes" and not planar
            ax = fig.add_subplot(1, len(kinds), k, projection="3d" if three_d else None)
            if kind == "series":
                ax.plot(self.t, self.observable, lw=1)
                ax.set_xlabel(f"t ({self.units})")
                ax.set_ylabel(self.observable_name)
                ax.set_title(f"{self.model}: {self.analysis.verdict}")
            elif kind == "phase":
                phase = extra["phase"]
                ax.plot(phase["x"], phase["y"], lw=0.6)
                ax.set_xlabel(phase["xlabel"])
                ax.set_ylabel(phase["ylabel"])
                ax.set_title("phase portrait")
            elif kind == "shapes" and planar:
                for j, x in enumerate(shapes):
                    ax.plot(100 * x[:, 0], 100 * x[:, 1],
                            color=plt.cm.viridis(j / max(1, len(shapes) - 1)))
                ax.set_title("superposed shapes")
                _equal_when_comparable(ax, np.concatenate([x[:, 0] for x in shapes]),
                                       np.concatenate([x[:, 1] for x in shapes]))
                ax.set_xlabel("e1 (cm)")
                ax.set_ylabel("e2 (cm)")
            elif kind == "shapes":
                _shapes_3d(ax, shapes, np.asarray(extra.get("tip", np.empty((0, 3))), float))
            else:
                ax.plot(extra["tip_e1"], extra["tip_e3"], lw=0.8)
                ax.set_title(f"orbit: {self.analysis.orbit}")
                _equal_when_comparable(ax, extra["tip_e1"], extra["tip_e3"])
                ax.set_xlabel("tip · e1")
                ax.set_ylabel("tip · e3")
        fig.tight_layout()
        return fig

    def __repr__(self) -> str:
        a = self.analysis
        return (f"Simulation({self.model}: {a.verdict}, period={a.period:.6g} {self.units}, "
                f"amplitude={a.amplitude:.4g})")


def _shapes_3d(ax, shapes, tip) -> None:
    """Superposed 3D shapes (e2 up) with the tip trajectory and its three projections."""
    for x in shapes:
        ax.plot(100 * x[:, 0], 100 * x[:, 2], 100 * x[:, 1], color="C2", lw=0.8)
    if len(tip):
        p = 100 * tip
        ax.plot(p[:, 0], p[:, 2], p[:, 1], color="C3", lw=0.6)
        lo = np.min(np.vstack([p] + [100 * x for x in shapes]), axis=0)
        hi = np.max(np.vstack([p] + [100 * x for x in shapes]), axis=0)
        grey = dict(color="0.55", lw=0.4)
        ax.plot(p[:, 0], p[:, 2], np.full(len(p), lo[1]), **grey)      # on the (e1, e3) floor
        ax.plot(p[:, 0], np.full(len(p), hi[2]), p[:, 1], **grey)      # on the (e1, e2) wall
        ax.plot(np.full(len(p), lo[0]), p[:, 2], p[:, 1], **grey)      # on the (e3, e2) wall
    ax.set_xlabel("e1 (cm)")
    ax.set_ylabel("e3 (cm)")
    ax.set_zlabel("e2 (cm)")
    ax.set_title("shapes and tip trajectory")


def _equal_when_comparable(ax, x, y) -> None:
    """Equal axis scales unless one extent is below a tenth of the other (then each axis is
    scaled to its data and the title says so)."""
    dx, dy = float(np.ptp(x)), float(np.ptp(y))
    if min(dx, dy) >= 0.1 * max(dx, dy):
        ax.set_aspect("equal")
    else:
        ax.set_title(ax.get_title() + " (axes not to scale)", fontsize=9)
