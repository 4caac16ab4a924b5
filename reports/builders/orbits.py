"""The pendulum's bifurcation diagram: the branch of periodic orbits born at y* (thesis (3.10)).

Collocation orbits (stable solid, unstable dashed) with their largest non-trivial Floquet
multiplier, the equilibrium (stable below y*, unstable above), the normal-form parabola near y*
(first Lyapunov coefficient), and the time stepper's verdicts on top as a second route.
"""
from __future__ import annotations

import numpy as np

from reports.registry import figure


def _branch(quick: bool):
    from continuation.branches.hopf import hopf_points
    from continuation.branches.periodic import CollocationOptions, SystemFamily
    from continuation.branches.periodic.branch import BranchOptions, hopf_normal_form, orbits_from_hopf
    from models.pendulum.model import Pendulum
    model = Pendulum(tau1=1.0, tau2=0.01, beta=0.8)
    (hopf,) = hopf_points(model.characteristic(), "y", (0.5, 0.999))
    equations, unit = model.equations, model.tau_r

    def family(value):   # the right-hand side only: collocation differentiates numerically
        return equations.delay_system(model.with_values(y=value).values, name=model.name,
                                      time_unit=unit, derivatives=False)
    nf = hopf_normal_form(SystemFamily(model.system_at("y"), "y"), hopf.value, hopf.omega)
    top = 0.996 if quick else 0.998
    options = BranchOptions(collocation=CollocationOptions(intervals=20 if quick else 60, degree=4),
                            step=0.02, max_step=0.02 if quick else 0.03, max_points=200,
                            multiplier_errors=False)   # the figure shows |μ2|, not its error
    branch = orbits_from_hopf(family, "y", hopf.value, hopf.omega, options, bounds=(0.99, top),
                              normal_form=nf)
    return model, hopf, nf, branch, top


def _stepper(model, ys, t_end: float) -> list[dict]:
    rows = []
    for y in ys:
        sim = model.with_values(y=float(y)).simulate(t_end=t_end, history_theta=0.2)
        a = sim.analysis
        rows.append({"y": float(y), "verdict": a.verdict, "settled": bool(a.settled),
                     "amplitude": 2.0 * float(a.amplitude) if a.verdict == "limit_cycle" else 0.0})
    return rows


def orbits_pendulum_plot(data):
    import matplotlib.pyplot as plt
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    y, amp = np.array(data["y"]), np.array(data["amplitude"])
    stable = np.array([s is True for s in data["stable"]])
    for i in range(len(y) - 1):
        ax.plot(y[i:i + 2], amp[i:i + 2], "-" if stable[i] and stable[i + 1] else "--", color="C0",
                label="collocation orbits (stable)" if i == 0 else None)
    ys = data["hopf"]
    ax.plot([0.99, ys], [0, 0], "-", color="k", lw=1, label="equilibrium (stable / unstable)")
    ax.plot([ys, max(y)], [0, 0], "--", color="k", lw=1)
    ax.plot(data["normal_form"]["y"], data["normal_form"]["amplitude"], ":", color="C1",
            label="normal form (ℓ1)")
    colours = {"limit_cycle": "C2", "decays": "C3"}
    for row in data["stepper"]:
        ax.plot([row["y"]], [row["amplitude"]], "o", color=colours.get(row["verdict"], "C7"), ms=6,
                label=f"time stepper: {row['verdict']}")
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    ax.legend(unique.values(), unique.keys(), fontsize=8)
    ax.axvline(ys, color="0.7", lw=0.8)
    ax.set_xlabel("y")
    ax.set_ylabel("amplitude of θ, max − min (rad)")
    bx.plot(y, data["multiplier2"], "-", color="C0")
    bx.axhline(1.0, color="0.5", lw=0.8)
    bx.set_xlabel("y")
    bx.set_ylabel("largest non-trivial |Floquet multiplier|")
    bx.set_ylim(0, 1.05)
    fig.tight_layout()
    return fig


@figure("orbits_pendulum", "Pendulum: periodic orbits born at the Hopf point y* (τ1 = 1, τ2 = 0.01, β = 0.8)",
        "Amplitude (max − min of θ) of the periodic orbits against y: collocation branch from y* "
        "(solid: stable by its Floquet multipliers), the equilibrium (solid stable, dashed unstable), "
        "the normal-form parabola near y*, and the time stepper's verdicts (dots). Right: the largest "
        "non-trivial Floquet multiplier along the branch.", orbits_pendulum_plot,
        method="orthogonal collocation (degree 4, Gauss points) with pseudo-arclength continuation from the "
               "Hopf point; multipliers from the collocated monodromy operator; second route: DP5 time "
               "stepper from θ = 0.2", chapter=3, cost=3.5)
def orbits_pendulum(quick: bool) -> dict:
    model, hopf, nf, branch, top = _branch(quick)
    if not branch.orbits:
        from continuation.errors import NumericalFailure
        raise NumericalFailure(f"pendulum orbit branch is empty: {branch.message}")
    second = []
    for orbit in branch.orbits:
        mu = np.array(orbit.multipliers)
        others = np.delete(mu, int(np.argmin(np.abs(mu - 1))))
        second.append(float(np.abs(others).max()))
    near = np.linspace(hopf.value, hopf.value + 0.25 * (top - hopf.value), 30)
    ys_step = (0.992, 0.995) if quick else (0.991, 0.992, 0.994, 0.995, 0.996, 0.997, 0.998)
    return {"y": branch.values.tolist(), "amplitude": branch.amplitudes("theta").tolist(),
            "period": branch.periods.tolist(), "stable": branch.stable, "multiplier2": second,
            "trivial_error": [o.trivial_error for o in branch.orbits],
            "hopf": hopf.value, "omega": hopf.omega, "lyapunov": nf.lyapunov,
            "normal_form": {"y": near.tolist(),
                            "amplitude": [2 * nf.predicted_amplitude(float(v)) for v in near]},
            "stepper": _stepper(model, ys_step, 400.0 if quick else 1500.0),
            "status": branch.status}


# ------------------------------------------------------------------ planar graviceptive rod
def _rod_branch(quick: bool) -> dict:
    """The flutter cycle of the planar graviceptive rod (3.22)-(3.24) at ℓ = 0.91 ℓc from a
    time-stepper run, corrected by collocation and continued towards the Hopf point ℓ*."""
    from continuation.branches.periodic import (BranchOptions, CollocationOptions, orbits_from_orbit,
                                                solve_orbit)
    from models.rods.simulate_planar import planar_rod_system, simulate_planar_rod
    nodes = 8 if quick else 12
    start = 0.91
    run = simulate_planar_rod(start, (80 if quick else 150) * 3600.0, n_nodes=nodes, perturbation=0.3)
    system, rod = planar_rod_system(start, n_nodes=nodes)
    unit = system.time_unit
    period = run.analysis.period / unit
    t_last = run.result.t[-1]

    def family(value):
        return planar_rod_system(value, n_nodes=nodes)[0]
    options = CollocationOptions(intervals=12 if quick else 20, degree=4)
    # the seed's multiplier errors are not shown (the branch's orbits carry their multipliers)
    orbit = solve_orbit(family, start, lambda t: run.result.sample(t_last - 2 * period + t), period,
                        options, parameter="ell_over_ell_c", errors=False)
    branch = orbits_from_orbit(family, orbit, BranchOptions(collocation=options, step=0.1,
                                                            max_step=0.3 if quick else 0.6,
                                                            max_points=1 if quick else 40,
                                                            multiplier_errors=False),
                               direction=-1, bounds=(0.85, start))
    rows = []
    for o in branch.orbits:
        # the shapes along the orbit side by side (one shape for each κ below ℓc)
        tip = rod.solve_batch(o(np.linspace(0.0, o.period, 400))[:, :nodes])[:, -1]
        mu = np.array(o.multipliers)
        others = np.delete(mu, int(np.argmin(np.abs(mu - 1))))
        rows.append({"ell_over_ell_c": o.value, "period_min": o.period * unit / 60.0,
                     "tip_amplitude": float(max(tip) - min(tip)), "stable": o.stable,
                     "multiplier2": {"re": float(others[0].real), "im": float(others[0].imag)},
                     "trivial_error": o.trivial_error})
    return {"nodes": nodes, "orbits": rows, "status": branch.status, "message": branch.message,
            "stepper": {"ell_over_ell_c": start, "period_min": run.analysis.period / 60.0,
                        "tip_amplitude": 2.0 * float(run.analysis.amplitude)}}


def orbits_rod_plot(data):
    import matplotlib.pyplot as plt
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    x = [r["ell_over_ell_c"] for r in data["orbits"]]
    amp = [r["tip_amplitude"] for r in data["orbits"]]
    ax.plot(x, amp, "-", color="C0", label="collocation orbits")
    for stable, style in ((True, dict(mfc="C0", label="stable (Floquet)")),
                          (False, dict(mfc="white", label="unstable (Floquet)"))):
        pts = [(xi, ai) for xi, ai, r in zip(x, amp, data["orbits"]) if r["stable"] is stable]
        if pts:
            ax.plot(*zip(*pts), "o", ms=4, color="C0", ls="none", **style)
    ax.plot([data["stepper"]["ell_over_ell_c"]], [data["stepper"]["tip_amplitude"]], "s", color="C2",
            label="time stepper")
    ax.set_xlabel("ℓ/ℓc")
    ax.set_ylabel("tip angle, max − min (rad)")
    ax.legend(fontsize=8)
    bx.plot(x, [r["period_min"] for r in data["orbits"]], "-o", ms=3, color="C0")
    bx.plot([data["stepper"]["ell_over_ell_c"]], [data["stepper"]["period_min"]], "s", color="C2")
    bx.set_xlabel("ℓ/ℓc")
    bx.set_ylabel("period (min)")
    fig.tight_layout()
    return fig


@figure("orbits_rod_flutter", "Planar graviceptive rod: the flutter cycle branch in ℓ/ℓc (τg = 20 h)",
        "Periodic orbits of the planar graviceptive rod (3.22)-(3.24) (Chebyshev nodes in s, quasi-static "
        "shape) by collocation from ℓ = 0.91 ℓc towards the Hopf point: tip-angle excursion and period "
        "(≈ 88 min at 0.91 ℓc, as in the thesis); the square is the time stepper's limit cycle.",
        orbits_rod_plot,
        method="time-stepper run → collocation (degree 4) → pseudo-arclength continuation; the one "
               "combination of nodal curvatures the shape ignores is pinned by an integral condition", chapter=3, cost=5.5)
def orbits_rod_flutter(quick: bool) -> dict:
    return _rod_branch(quick)
