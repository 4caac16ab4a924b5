"""Nonlinear time-domain figures: Fig. 3.1c (pendulum), 3.3c-d (planar rod), 3.5 and 3.8
(3D rod), 3.9 (growing shoot).  All data are computed by the DDE stepper (continuation.dde)."""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from reports.registry import figure

HOUR, MINUTE = 3600.0, 60.0
#: the computation that the rod-pg (τ̄r, τ̄m) = (12, 12) min items share (its critical length
#: ℓ*, which sets the 3D runs' swirl period; reports.builders.rods_linear.pg_hopf): the build
#: hands them to one worker, where it runs once
PG_A_CRITICAL = "rod-pg (12, 12) min critical length"


# -- Fig. 3.1c ------------------------------------------------------------------------------
def pendulum_36_system(y: float, tau1: float = 1.0, tau2: float = 0.01, beta: float = 0.8):
    """The spring-pendulum (3.6) in first-order form x = (θ, θ̇), time unit τr (delay 1):
    θ̈ = −τ1 θ̇ − [y θ̇² sin θ + β τ2 sin θ(t̂ − 1)]/(1 − y cos θ)."""
    from continuation.dde.kernel import FloatKernel
    from continuation.equation.delay_system import DelaySystem

    def rhs(t, x, xd):   # on Python floats: the stepper calls it ~70 000 times a run
        theta, omega = x
        forcing = y * omega * omega * math.sin(theta) + beta * tau2 * math.sin(xd[0][0])
        return (omega, -tau1 * omega - forcing / (1.0 - y * math.cos(theta)))
    return DelaySystem(name="pendulum-3.6", state_names=("theta", "theta_dot"), delays=(1.0,),
                       rhs=FloatKernel(rhs, 2), equilibrium=np.zeros(2))


def fig3_1c_plot(data):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    for k, run in enumerate(data["runs"]):
        ax.plot(data["t"], run["theta"], color=f"C{k}", lw=1.0, label=f"y = {run['y']}")
    ax.set_xlabel("t̂ = t/τr (dimensionless)")
    ax.set_ylabel("θ̂ (rad)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


@figure("fig3_1c", "Spring-pendulum (3.6): θ̂(t̂) for y = 0.9, 0.99, 0.995",
        lambda d: "Numerical solutions of (3.6) with θ̂ = 0.01 for t̂ ≤ 0 (τ1 = 1, τ2 = 0.01, β = 0.8); "
        "verdicts of the computed runs: " + "; ".join(
            f"y = {r['y']}: {r['verdict']}" + (f" (period {r['period']:.3g} τr, amplitude {r['amplitude']:.3g} rad)"
                                               if r['verdict'] == "limit_cycle" else "")
            for r in d["runs"]) + " (the thesis' y* ≃ 0.993 lies between the last two).", fig3_1c_plot,
        method="DP5 DDE stepper on (3.6) as (θ, θ̇) with history (0.01, 0); second route: the "
               "memory form (3.5) of models.pendulum.model (memory 0 ⇔ θ̇(0) = 0)", cost=2.0)
def fig3_1c(quick: bool) -> dict:
    from continuation.dde import solve_dde
    from continuation.dde.limit_cycle import analyse_time_series
    from models.pendulum.model import Pendulum
    t_end = 600.0 if quick else 2000.0
    t = np.linspace(0.0, t_end, int(5 * t_end) + 1)
    runs = []
    for y in (0.9, 0.99, 0.995):
        res = solve_dde(pendulum_36_system(y), np.array([0.01, 0.0]), (0.0, t_end), rtol=1e-8,
                        atol=1e-10, on_failure="raise")
        theta = res.sample(t)[:, 0]
        other = Pendulum(y=y).simulate(t_end, history_theta=0.01)
        second = np.interp(t, other.t, other.observable)
        a = analyse_time_series(t, theta)
        runs.append({"y": y, "theta": theta.tolist(), "verdict": a.verdict,
                     "period": a.period, "amplitude": a.amplitude,
                     "max_difference_memory_form": float(np.max(np.abs(theta - second)))})
    return {"t": t.tolist(), "runs": runs}


# -- Fig. 3.3c-d ----------------------------------------------------------------------------
@lru_cache(maxsize=2)
def planar_run(quick: bool):
    """The planar rod at ℓ = 0.91 ℓc (Figs. 3.3c-d and the flutter period), run once per mode."""
    from models.rods.simulate_planar import simulate_planar_rod
    return simulate_planar_rod(0.91, (24 if quick else 40) * HOUR, n_nodes=8 if quick else 16,
                               perturbation=0.3 if quick else 0.01)


def fig3_3c_plot(data):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(4.0, 5.0))
    for k, (x, z) in enumerate(zip(data["x"], data["z"])):
        ax.plot(np.array(x) * 100, np.array(z) * 100, color=plt.get_cmap("viridis")(k / max(1, len(data["x"]) - 1)))
    ax.set_aspect("equal")
    ax.set_xlabel("e1 (cm)")
    ax.set_ylabel("e2 (cm)")
    fig.tight_layout()
    return fig


@figure("fig3_3c", "Planar rod at ℓ = 0.91 ℓc: shapes over half a period",
        lambda d: "Superposed quasi-static shapes of the nonlinear planar rod (3.22)-(3.24) over half a "
        f"period of the limit cycle (computed period {d['period_min']:.1f} min, verdict {d['verdict']}; "
        "the thesis prints ≈ 88 min).", fig3_3c_plot,
        method="Chebyshev collocation of the static balance + DP5 DDE stepper "
               "(models.rods.simulate_planar)", shares="planar run")
def fig3_3c(quick: bool) -> dict:
    run = planar_run(quick)
    a = run.analysis
    shapes = run.last_period_shapes(9, 0.5)
    return {"x": [s[:, 0].tolist() for s in shapes], "z": [s[:, 1].tolist() for s in shapes],
            "period_min": a.period / MINUTE, "verdict": a.verdict, "ell_m": run.ell}


def fig3_3d_plot(data):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(10.5, 3.2))
    t = np.array(data["t_h"])
    axes[0].plot(t, np.array(data["tip_x"]) * 100, lw=0.8)
    axes[0].set_xlabel("t (h)")
    axes[0].set_ylabel("tip e1 (cm)")
    axes[1].plot(data["tip_angle"], data["tip_angle_rate"], lw=0.6)
    axes[1].set_xlabel("θ(ℓ) (rad)")
    axes[1].set_ylabel("dθ(ℓ)/dt (rad/min)")
    axes[2].plot(np.array(data["tip_x"]) * 100, np.array(data["tip_x_rate"]) * 100, lw=0.6)
    axes[2].set_xlabel("tip e1 (cm)")
    axes[2].set_ylabel("d/dt (cm/min)")
    fig.tight_layout()
    return fig


@figure("fig3_3d", "Planar rod at ℓ = 0.91 ℓc: tip displacement and phase portraits",
        "Transverse tip displacement against time and phase portraits of the tip angle and "
        "position: growth from the rest state onto the limit cycle.", fig3_3d_plot,
        method="as fig3_3c; rates by centred differences of the sampled tip series", shares="planar run")
def fig3_3d(quick: bool) -> dict:
    run = planar_run(quick)
    t_min = run.t / MINUTE
    return {"t_h": (run.t / HOUR).tolist(), "tip_x": run.tip_x.tolist(),
            "tip_angle": run.tip_angle.tolist(),
            "tip_angle_rate": np.gradient(run.tip_angle, t_min).tolist(),
            "tip_x_rate": np.gradient(run.tip_x, t_min).tolist(),
            "period_min": run.analysis.period / MINUTE, "tip_angle_amplitude_rad": run.analysis.amplitude}


# -- Fig. 3.5 -------------------------------------------------------------------------------
def _plot_3d_runs(data, keys, titles):
    import matplotlib.pyplot as plt
    from continuation.plotting import tidy_3d
    fig = plt.figure(figsize=(5.2 * len(keys), 4.8))
    for k, (key, title) in enumerate(zip(keys, titles)):
        ax = fig.add_subplot(1, len(keys), k + 1, projection="3d")
        entry = data[key]
        for shape in entry["shapes"]:
            s = np.array(shape) * 100
            ax.plot(s[:, 0], s[:, 2], s[:, 1], color="C2", lw=0.8)
        tip = np.array(entry["tip"]) * 100
        ax.plot(tip[:, 0], tip[:, 2], tip[:, 1], color="C3", lw=0.6)
        ax.plot(tip[:, 0], tip[:, 2], np.zeros(len(tip)), color="0.5", lw=0.4)
        ax.set_xlabel("e1 (cm)")
        ax.set_ylabel("e3 (cm)")
        ax.set_zlabel("e2 (cm)")
        ax.set_title(f"{title}: {entry.get('orbit')} (axis ratio {entry.get('axis_ratio', 0):.2f})", fontsize=9)
        tidy_3d(ax)
    fig.subplots_adjust(left=0.02, right=0.96, bottom=0.06, top=0.92, wspace=0.12)
    return fig


def fig3_5_plot(data):
    return _plot_3d_runs(data, ("pendular", "circular"), ("(a) planar start", "(b) circular start"))


@lru_cache(maxsize=1)
def swirl_period() -> float:
    """The initial swirl period of the 3D runs (s): the computed flutter period 2π/ξ of rod-pg
    (τ̄r = τ̄m = 12 min) at its critical length, not a typed number."""
    from reports.builders.rods_linear import _pg, flutter_period, pg_hopf
    return flutter_period(_pg("a"), pg_hopf("a"))


def _run_summary(run, last_hours):
    sel = run.t >= run.t[-1] - last_hours * HOUR
    step = max(1, int(sel.sum() // 600))
    a = run.analysis
    return {"shapes": [x.tolist() for x in run.last_period_shapes()], "tip": run.tip[sel][::step].tolist(), "orbit": a.orbit,
            "axis_ratio": a.axis_ratio, "period_min": a.period / MINUTE, "verdict": a.verdict,
            "amplitude_m": a.amplitude, "max_twist": run.max_twist}


@figure("fig3_5", "rod-pg 3D at ℓ = 6.59 cm, τg = 20 h: pendular and circular oscillations",
        "Shapes over the last period and tip trajectories (with their (e1, e3) projection) of "
        "the reduced nonlinear 3D rod (3.20) (β = 0.8, η = 20, τ̄r = τ̄m = 12 min): a planar "
        "start keeps a pendular orbit only by symmetry; the orbit measured from an elliptic/"
        "circular start is circular (stable).", fig3_5_plot,
        method="quaternion Chebyshev collocation of (3.20a) + DP5 DDE stepper with the memory "
               "kernels as ODEs (B.58)-(B.59); orbit = principal-axis ratio of the tip projection", cost=8.5,
        shares=PG_A_CRITICAL)
def fig3_5(quick: bool) -> dict:
    from models.rods.simulate3d import simulate_rod3d
    n, hours = (8, 40) if quick else (12, 200)
    swirl = swirl_period()
    pendular = simulate_rod3d(0.0659, hours * HOUR, n_nodes=n, eta=20.0,
                              perturbation=(0.5, 0.0), swirl_period=swirl)
    circular = simulate_rod3d(0.0659, hours * HOUR, n_nodes=n, eta=20.0,
                              perturbation=(0.5, 0.5), swirl_period=swirl)
    return {"pendular": _run_summary(pendular, 10), "circular": _run_summary(circular, 10),
            "ell_m": 0.0659, "hours": hours, "swirl_period_min": swirl / MINUTE}


# -- Fig. 3.8 -------------------------------------------------------------------------------
def fig3_8_plot(data):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 4.4))
    for ax, key, title in zip(axes, ("concordant", "discordant"), ("(a)", "(b)")):
        tip = np.array(data[key]["tip"]) * 100
        ax.plot(tip[:, 0], tip[:, 2], lw=0.6)
        ax.set_aspect("equal", adjustable="datalim")
        sig = data[key]["signature"]
        ax.set_title(f"{title} {key}: {sig['kind']}-like, beat {sig['beat_period'] / 60:.1f} min",
                     fontsize=9)
        ax.set_xlabel("e1 (cm)")
        ax.set_ylabel("e3 (cm)")
    fig.tight_layout()
    return fig


@figure("fig3_8", "Trochoid tip patterns: α = 0.3, ℓ = 6.565 cm",
        "Tip projections on (e1, e3) after the endogenous oscillator (τe = 20 min) is switched "
        "on over the settled clockwise flutter: concordant rotation gives an epitrochoid-like, "
        "discordant a hypotrochoid-like pattern; |tip| beats at |1/T_f ∓ 1/τe|.", fig3_8_plot,
        method="3D rod stepper continued from a settled α = 0 run; signed spectrum of "
               "z = x1 + i x3 (sign of the flutter and endogenous peaks) and windowed period of |z|", cost=2.0,
        shares=PG_A_CRITICAL)
def fig3_8(quick: bool) -> dict:
    from models.rods.simulate3d import simulate_rod3d, trochoid_signature
    n, base_h, run_h = (10, 30, 6) if quick else (12, 30, 12)
    swirl = swirl_period()
    base = simulate_rod3d(0.06565, base_h * HOUR, n_nodes=n, eta=20.0,
                          perturbation=(0.5, 0.5), swirl_period=swirl)
    out = {"ell_m": 0.06565, "alpha": 0.3, "swirl_period_min": swirl / MINUTE}
    for key, sense in (("concordant", 1), ("discordant", -1)):
        run = simulate_rod3d(0.06565, run_h * HOUR, n_nodes=n, eta=20.0, alpha=0.3,
                             endogenous_sense=sense, previous=base, samples_per_unit=40)
        sel = run.t >= 2 * HOUR
        sig = trochoid_signature(run.t[sel], run.tip[sel], 20 * MINUTE,
                                 (1 / (150 * MINUTE), 1 / (50 * MINUTE)))
        out[key] = {"tip": run.tip[sel].tolist(), "signature": sig}
    return out


# -- Fig. 3.9 -------------------------------------------------------------------------------
def fig3_9_plot(data):
    """Three panels: 3D shapes and tip path; the tip's (e1, e3) projection; windowed periods.

    The 3D panel gets its own wider slot and padded labels, and the projection keeps its box
    (equal scales through the data limits), so no label lands on a neighbour's."""
    import matplotlib.pyplot as plt
    from continuation.plotting import tidy_3d
    fig = plt.figure(figsize=(12.0, 4.4))
    grid = fig.add_gridspec(1, 3, width_ratios=(1.25, 1.0, 1.0), left=0.02, right=0.98, bottom=0.13, top=0.9,
                            wspace=0.38)
    ax = fig.add_subplot(grid[0], projection="3d")
    for shape in data["shapes"]:
        s = np.array(shape) * 100
        ax.plot(s[:, 0], s[:, 2], s[:, 1], color="C2", lw=0.7)
    tip = np.array(data["tip"]) * 100
    ax.plot(tip[:, 0], tip[:, 2], tip[:, 1], color="C1", lw=0.5)
    ax.set_xlabel("e1 (cm)")
    ax.set_ylabel("e3 (cm)")
    ax.set_zlabel("e2 (cm)")
    ax.set_title("(a) shapes and tip path", fontsize=9)
    tidy_3d(ax)
    ax2 = fig.add_subplot(grid[1])
    ax2.plot(tip[:, 0], tip[:, 2], lw=0.5)
    ax2.set_aspect("equal", adjustable="datalim")
    ax2.set_xlabel("tip e1 (cm)")
    ax2.set_ylabel("tip e3 (cm)")
    ax2.set_title("(b) tip projection on (e1, e3)", fontsize=9)
    ax3 = fig.add_subplot(grid[2])
    ax3.plot(np.array(data["window_centres_h"]), data["window_periods_min"], "o-", label="computed")
    ax3.axhline(data["tau_e_min"], color="k", ls=":", lw=0.8, label=f"τe = {data['tau_e_min']:g} min")
    ax3.set_xlabel("t (h)")
    ax3.set_ylabel("dominant period (min)")
    ax3.set_title("(c) period in sliding windows", fontsize=9)
    ax3.legend(fontsize=7)
    return fig


@figure("fig3_9", "Growing shoot: ℓ0 = 6.8 cm, ℓg = 7 cm, α = 0.2, τe = 24 min, τg = 40 h",
        "Shapes, tip trajectory and its (e1, e3) projection of the growing shoot (3.16) with "
        "lignification and statolith dynamics; right: dominant period in sliding windows.",
        fig3_9_plot,
        method="material-point Chebyshev grid on S ∈ [0, ℓ0], shape in unit quaternions (no "
               "chart singularity: the tip tangent passes the horizontal after ~22 h), stretch "
               "from the growth motion (B.55)-(B.57), lignification (3.16e), statoliths (3.16f) "
               "as ODE states; windowed_dominant_period of the tip's e1 coordinate", cost=9.0)
def fig3_9(quick: bool) -> dict:
    from models.rods.shoot import simulate_shoot
    hours, n, window = (3, 8, 1.5) if quick else (40, 12, 3.0)
    run = simulate_shoot(hours * HOUR, n_nodes=n, window=window * HOUR)
    step = max(1, len(run.t) // 1500)
    return {"shapes": [shape.tolist() for shape in run.shapes_over_run(12)],
            "tip": run.tip[::step].tolist(), "length_m": run.length[::step].tolist(),
            "window_centres_h": (run.window_centres / HOUR).tolist(),
            "window_periods_min": (run.window_periods / MINUTE).tolist(),
            "tau_e_min": 24.0, "hours": hours}
