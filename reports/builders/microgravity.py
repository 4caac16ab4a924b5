"""Fig. 3.4 and τg*, τ̃g (thesis section 3.3.2)."""
from __future__ import annotations

import numpy as np

from reports.plotting import regions_from_events, root_locus_figure, two_rightmost_branches
from reports.registry import Computed, figure, value

HOUR = 3600.0


def fig3_4_plot(data):
    return root_locus_figure(data, "τg (h)", "ω̂ = ωτ̄r (dimensionless)",
                             thesis={"τg* ≈ 3.52 h": 3.52, "τ̃g ≈ 24.83 h": 24.83})


@figure("fig3_4", "Roots of (3.47) against τg (η = 20, τ̄r = τ̄m = 12 min)",
        lambda d: "Real (solid) and imaginary (dashed) parts of the two rightmost roots; exponential decay "
        f"for τg > τ̃g = {d['merger'][0]:.2f} h, damped oscillation between, growing oscillation for "
        f"τg < τg* = {d['hopf'][0]:.2f} h (the thesis prints 24.83 h and 3.52 h).", fig3_4_plot,
        method="argument-principle roots at each τg; events by the tracker; closed forms (3.48)-(3.49) as second route")
def fig3_4(quick: bool) -> dict:
    from continuation.branches.hopf import hopf_points, merger_points
    from models.rods.micro import RodMicro
    eq = RodMicro().characteristic()
    hours = np.linspace(0.5, 50.0, 50 if quick else 250)
    branches = two_rightmost_branches((eq.bind(tau_g=float(h * HOUR)) for h in hours), (-4.0, 3.0, -0.5, 8.0))
    hopf = [p.value / HOUR for p in hopf_points(eq, "tau_g", (0.5 * HOUR, 50 * HOUR))]
    merger = [m.value / HOUR for m in merger_points(eq, "tau_g", (0.5 * HOUR, 50 * HOUR))]
    return {"x": hours.tolist(), "branches": branches, "hopf": hopf, "merger": merger,
            "regions": regions_from_events(0.5, 50.0, merger, hopf, reverse=True)}


@value("tau_g_star", "microgravity critical growth time τg*", "3.52", "h", "(3.48), Fig. 3.4", scale=HOUR,
       headline="τg*, microgravity critical growth time", figure="fig3_4")
def tau_g_star_value(quick: bool) -> Computed:
    from continuation.branches.hopf import hopf_points
    from models.rods.micro import RodMicro, tau_g_star
    eq = RodMicro().characteristic()
    tracked = hopf_points(eq, "tau_g", (1 * HOUR, 50 * HOUR))
    return Computed(tracked[0].value, "root tracker on (3.47) in τg", tau_g_star(20, 720, 720), "closed form (3.48)")


@value("tau_g_tilde", "microgravity real-root merger τ̃g", "24.83", "h", "(3.49), Fig. 3.4", scale=HOUR,
       headline="τ̃g, microgravity real-root merger", figure="fig3_4")
def tau_g_tilde_value(quick: bool) -> Computed:
    from continuation.branches.hopf import merger_points
    from models.rods.micro import RodMicro, tau_g_tilde
    eq = RodMicro().characteristic()
    merged = merger_points(eq, "tau_g", (1 * HOUR, 50 * HOUR))
    return Computed(merged[0].value, "double real root Δ = Δ' = 0 found along τg", tau_g_tilde(20, 720, 720),
                    "closed form (3.49)")
