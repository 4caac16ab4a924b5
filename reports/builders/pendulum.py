"""Fig. 3.1b and the pendulum's published numbers (thesis section 3.1)."""
from __future__ import annotations

import numpy as np

from reports.plotting import regions_from_events, root_locus_figure, two_rightmost_branches
from reports.registry import Computed, figure, value


def fig3_1b_plot(data):
    return root_locus_figure(data, "y (dimensionless load parameter)", "ω̂ = ωτr (dimensionless)",
                             thesis={"y* ≃ 0.993": 0.993})


@figure("fig3_1b", "Roots of (3.11) against y (τ1 = 1, τ2 = 0.01, β = 0.8)",
        lambda d: "Real (solid) and imaginary (dashed) parts of the two rightmost roots of (3.11); regions: "
        "stable node, stable spiral, unstable spiral, bounded by the real-root merger (B.40) at "
        f"y = {d['merger'][0]:.4f} and the Hopf point (3.10) at y* = {d['hopf'][0]:.4f} "
        "(the thesis prints y* ≃ 0.993).", fig3_1b_plot,
        method="all roots in a box by the argument principle at each y; merger and Hopf points by the tracker "
               "(refined as 2×2 real systems); closed forms (3.10), (B.40) as the second route")
def fig3_1b(quick: bool) -> dict:
    from continuation.branches.hopf import hopf_points, merger_points
    from models.pendulum.model import Pendulum
    eq = Pendulum(tau1=1.0, tau2=0.01, beta=0.8).characteristic()
    n = 30 if quick else 150   # denser near y = 1, where the merger and the Hopf point lie
    ys = np.unique(np.concatenate([np.linspace(0.0, 0.9, n), np.linspace(0.9, 0.999, 2 * n)]))
    branches = two_rightmost_branches((eq.bind(y=float(yv)) for yv in ys), (-4.0, 2.5, -0.5, 6.0))
    hopf = [p.value for p in hopf_points(eq, "y", (0.5, 0.999))]
    merger = [m.value for m in merger_points(eq, "y", (0.0, 0.999))]
    return {"x": ys.tolist(), "branches": branches, "hopf": hopf, "merger": merger,
            "regions": regions_from_events(0.0, 0.999, merger, hopf)}


@value("y_star", "pendulum Hopf point y* (τ1 = 1, τ2 = 0.01, β = 0.8)", "0.993", "", "(3.10), Fig. 3.1b",
       headline="y*, pendulum Hopf point", figure="fig3_1b")
def y_star(quick: bool) -> Computed:
    from continuation.branches.hopf import hopf_points
    from models.pendulum.model import Pendulum, hopf_closed_form
    eq = Pendulum(tau1=1.0, tau2=0.01, beta=0.8).characteristic()
    tracked = hopf_points(eq, "y", (0.5, 0.999))
    return Computed(tracked[0].value, "root tracker + Newton on Δ(iξ; y) = 0",
                    hopf_closed_form(1.0, 0.01, 0.8)[0], "closed form (3.10)")


@value("y_star_discrete", "discrete-delay pendulum Hopf point y0* (3.13), τ1 = 1, τ2 = 0.01, β = 0.8",
       "0.99491", "", "(3.13)", tolerance=5e-6,
       source="closed_form", headline="y0*, discrete-delay pendulum", figure="fig3_1b")
def y_star_discrete(quick: bool) -> Computed:
    from continuation.branches.hopf import hopf_points
    from models.pendulum.model import PendulumDiscrete, discrete_hopf_closed_form
    eq = PendulumDiscrete(tau1=1.0, tau2=0.01, beta=0.8).characteristic()
    tracked = hopf_points(eq, "y", (0.5, 0.9999))
    return Computed(tracked[0].value, "root tracker on (1−y)ω e^ω + βτ2/τ1",
                    discrete_hopf_closed_form(1.0, 0.01, 0.8), "closed form (3.13)",
                    note="the thesis prints no number for y0*: the reference is (3.13) evaluated")
