"""Stepper benchmark: spring-pendulum (3.6) to t = 3000 at rtol 1e-8, and the planar rod.

Single runs (DP5, DOP853) and an ensemble: MEMBERS runs with y spread around 0.995 advanced as
one vectorised integration (continuation.dde.ensemble), whose throughput is the time per run
(the wall time over MEMBERS) at the accuracy of its members.  DOP853 runs by four routes:
``DOP853`` (the fixture's ndarray right-hand side; the stepper's default float engine),
``DOP853-kernel`` (the same formula as a FloatKernel on Python floats),
``DOP853-generated`` ((3.6) written as models.delay.DelayEquations: the generated code every
model's ``simulate`` steps, a FloatKernel made by models.derived whose statements the stepper
writes into its stage code) and ``DOP853-arrays``
(the ndarray right-hand side with the array engine: the route of every system too large for
the float engine, on a few tolerances); all four take the same steps.

The harness CASES (t_end = 600) add, per jitcdde tolerance, the three float-engine routes at
the loosest of rtol × ``MATCH_FACTORS`` whose error is not above jitcdde's, chosen in the run
(:func:`matched_rtol`).

    .venv/bin/python benchmarks/bench_stepper.py [--quick] [--json] [--repeats N]
    .venv/bin/python benchmarks/harness.py stepper      # the CASES below (t_end = 600)

Accuracy is the max |θ − θ_ref| on t ∈ [10, t_end] (sampled every 0.5; jitcdde's samples
before its first steps past the initial discontinuity are extrapolations, hence t ≥ 10), with
θ_ref from our DOP853 at rtol 1e-12, checked against our DP5 at 1e-12 and against jitcdde at
1e-11 when available.  Wall times are medians of ``--repeats`` runs (default 5), the runs of
all configurations interleaved round by round so that a change of load hits all of them.
``matched_jitcdde_*`` compares at equal accuracy: for each jitcdde tolerance, the cheapest of
our runs (of one route, or of all) whose max_err is not larger, and the wall-time ratio
(computed in the run).  Throughput is runs per second: 1/wall for a single run, MEMBERS/wall
for the ensemble.  jitcdde (C code, its compile time reported apart; installed by ``make
bench`` only) is the peer every case is compared with.
"""
from __future__ import annotations

import argparse
import functools
import importlib.util
import json
import statistics
import warnings
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "continuation"))
from pendulum_fixture import pendulum_kernel_system, pendulum_system  # noqa: E402

from continuation.dde import ButcherTableau, dop853, solve_dde  # noqa: E402

Y, TAU1, TAU2, BETA = 0.995, 1.0, 0.01, 0.8


@functools.lru_cache(maxsize=None)
def _generated_equations():
    """(3.6) written with models.delay.DelayEquations: the route of every model's
    ``simulate`` (sympy, then generated ``math`` code bound to the parameters)."""
    import sympy

    from models.delay import DelayEquations, t
    y, tau1, tau2, beta = sympy.symbols("y tau1 tau2 beta", positive=True)
    theta, omega = sympy.Function("theta"), sympy.Function("omega")
    forcing = y * omega(t) ** 2 * sympy.sin(theta(t)) + beta * tau2 * sympy.sin(theta(t - 1))
    return DelayEquations(states=[theta, omega],
                          rhs=[omega(t), -tau1 * omega(t) - forcing / (1 - y * sympy.cos(theta(t)))],
                          parameters=[y, tau1, tau2, beta])


def pendulum_generated_system(y, tau1=1.0, tau2=0.01, beta=0.8):
    """:func:`pendulum_system` from the models' generated code (what ``motility simulate``
    steps: a FloatKernel made by models.derived, carrying its statements for inlining)."""
    return _generated_equations().delay_system(
        {"y": y, "tau1": tau1, "tau2": tau2, "beta": beta}, name="pendulum (3.6)",
        derivatives=False)


# Our tolerances per route; DOP853 runs tighter so that every jitcdde error level
# (rtol 1e-8 .. 1e-10) has a run of ours at least as accurate (see ``matched_accuracy``).
DOP853_RTOLS = (1e-6, 1e-7, 5e-8, 3e-8, 2e-8, 1.5e-8, 1e-8, 5e-9, 3e-9, 2e-9, 1e-9, 1e-10)
#: route -> (method, system builder, engine, tolerances)
ROUTES = {"DP5": ("DP5", pendulum_system, "auto", (1e-6, 1e-7, 1e-8)),
          "DOP853": ("DOP853", pendulum_system, "auto", DOP853_RTOLS),
          "DOP853-kernel": ("DOP853", pendulum_kernel_system, "auto", DOP853_RTOLS),
          "DOP853-generated": ("DOP853", pendulum_generated_system, "auto", DOP853_RTOLS),
          "DOP853-arrays": ("DOP853", pendulum_system, "arrays", (1e-8, 1e-9))}
#: informational route (long version only, not in the overall match): DOP853 controlled by
#: its 5th-order estimate alone instead of Hairer's combination with the 3rd-order one
FIFTH_ORDER_ESTIMATE = ButcherTableau(
    "DOP853, 5th-order estimate", dop853.C, dop853.A, dop853.B, dop853.B - dop853.E5,
    dop853.DENSE, order=8, error_order=5, dense_order=7, fsal=True, extra_stages=3)
INFO_ROUTES = {"DOP853-kernel-E5": (FIFTH_ORDER_ESTIMATE, pendulum_kernel_system, "auto",
                                    (1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8))}
HAVE_JITCDDE = importlib.util.find_spec("jitcdde") is not None



def ours_once(t_end, rtol, atol, method="DP5", system=pendulum_system, engine="auto"):
    """One run of ours: (wall time, result)."""
    start = time.perf_counter()
    r = solve_dde(system(Y, TAU1, TAU2, BETA), [0.01, 0.0], (0.0, t_end), rtol=rtol,
                  atol=atol, method=method, on_failure="raise", engine=engine)
    return time.perf_counter() - start, r


def ours(t_end, rtol, atol, grid, method="DP5", system=pendulum_system, engine="auto",
         repeats=1):
    walls = []
    for _ in range(repeats):
        wall, r = ours_once(t_end, rtol, atol, method, system, engine)
        walls.append(wall)
    return statistics.median(walls), r.sample(grid)[:, 0], r.n_accepted, r.nfev


def interleaved(jobs: dict, repeats: int) -> dict:
    """Median wall time of every job (``key -> () -> (wall, value)``), run round by round
    (each job once per round), and the value of its last run: ``key -> (median, value)``."""
    walls = {key: [] for key in jobs}
    values = {}
    for _ in range(repeats):
        for key, job in jobs.items():
            wall, values[key] = job()
            walls[key].append(wall)
    return {key: (statistics.median(walls[key]), values[key]) for key in jobs}


@functools.lru_cache(maxsize=None)
def _jitcdde_compiled():
    """The pendulum (3.6) as a compiled jitcdde module and its compile time (once)."""
    import symengine
    from jitcdde import jitcdde, t as jt, y as jy
    sin, cos = symengine.sin, symengine.cos
    f = [jy(1), -TAU1 * jy(1) - (Y * jy(1) ** 2 * sin(jy(0)) + BETA * TAU2 * sin(jy(0, jt - 1)))
         / (1 - Y * cos(jy(0)))]
    start = time.perf_counter()
    dde = jitcdde(f, verbose=False)
    dde.compile_C(verbose=False)
    return dde, time.perf_counter() - start


def jitc_once(t_end, rtol, atol, grid):
    """One jitcdde integration (compiled module reused): θ on ``grid``."""
    dde, _ = _jitcdde_compiled()
    dde.constant_past([0.01, 0.0], time=0.0)
    dde.set_integration_parameters(rtol=rtol, atol=atol, first_step=1e-3, max_step=1.0,
                                   min_step=1e-12)
    dde.step_on_discontinuities()   # jitcdde's own discontinuity handling
    return np.array([dde.integrate(t)[0] for t in grid])


def jitc(t_end, rtol, atol, grid, repeats=1):
    _, compile_time = _jitcdde_compiled()
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        out = jitc_once(t_end, rtol, atol, grid)
        walls.append(time.perf_counter() - start)
    return compile_time, statistics.median(walls), out


def _timed(fn, *args):
    start = time.perf_counter()
    value = fn(*args)
    return time.perf_counter() - start, value


def ddeint_run(t_end, dt, grid):
    """ddeint (scipy odeint on a fixed grid with interpolated history), step ``dt``."""
    from ddeint import ddeint

    def model(X, t):
        th, om = X(t)
        th_d = X(t - 1.0)[0]
        return np.array([om, -TAU1 * om - (Y * om ** 2 * np.sin(th) + BETA * TAU2 * np.sin(th_d))
                         / (1 - Y * np.cos(th))])

    tt = np.arange(0.0, t_end + dt / 2, dt)
    start = time.perf_counter()
    out = ddeint(model, lambda t: np.array([0.01, 0.0]), tt)
    wall = time.perf_counter() - start
    return wall, np.interp(grid, tt, out[:, 0])


def bench_rod(quick):
    from models.rods.simulate_planar import simulate_planar_rod
    periods = 20
    start = time.perf_counter()
    run = simulate_planar_rod(0.91, periods * 88 * 60.0, n_nodes=16)
    return {"rod_periods": periods, "rod_n_nodes": 16, "rod_wall_s": time.perf_counter() - start,
            "rod_steps": run.result.n_accepted, "rod_period_min": run.analysis.period / 60}


def matched_accuracy(report: dict, route: str | None = None, routes=tuple(ROUTES)) -> dict:
    """For each jitcdde run: the cheapest of our runs (of ``routes``, or of one ``route``)
    whose max_err is not larger, and its wall time over jitcdde's (jitcdde's compile time
    excluded)."""
    out = {}
    prefixes = tuple(f"ours_{r}_rtol" for r in ((route,) if route else routes))
    suffix = "" if route is None else f"_{route}"
    for key, jit in report.items():
        if not key.startswith("jitcdde_rtol"):
            continue
        fits = [(v["wall_s"], k) for k, v in report.items()
                if k.startswith(prefixes) and v["max_err"] <= jit["max_err"]]
        if not fits:
            out[f"matched_{key}{suffix}"] = (f"none of our runs reaches max_err "
                                             f"{jit['max_err']:.3g}")
            continue
        wall, k = min(fits)
        out[f"matched_{key}{suffix}"] = {
            "ours": k.removeprefix("ours_"), "ours_wall_s": wall,
            "ours_err": report[k]["max_err"], "ours_steps": report[k]["steps"],
            "jitcdde_wall_s": jit["wall_s"], "jitcdde_err": jit["max_err"],
            "ratio": wall / jit["wall_s"]}
    return out


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="t_end = 600")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--bs3", action="store_true", help="also Bogacki–Shampine (slow)")
    parser.add_argument("--repeats", type=int, default=5, help="median of N runs (default 5)")
    parser.add_argument("--no-rod", action="store_true")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")
    t_end = 600.0 if args.quick else 3000.0
    grid = np.arange(10.0, t_end + 1e-9, 0.5)
    report = {"t_end": t_end, "repeats": args.repeats}
    _, ref, _, _ = ours(t_end, 1e-12, 1e-14, grid, "DOP853")
    _, ref_dp5, _, _ = ours(t_end, 1e-12, 1e-14, grid, "DP5")
    report["reference_DOP853_vs_DP5_1e-12"] = float(np.max(np.abs(ref_dp5 - ref)))
    routes = dict(ROUTES, **INFO_ROUTES)
    if args.bs3:
        routes["BS3"] = ("BS3", pendulum_system, "auto", (1e-6, 1e-7, 1e-8))
    jobs = {}
    for route, (method, system, engine, rtols) in routes.items():
        for rtol in rtols:
            jobs[f"ours_{route}_rtol{rtol:g}"] = functools.partial(
                ours_once, t_end, rtol, rtol * 1e-2, method, system, engine)
    if HAVE_JITCDDE:
        _jitcdde_compiled()
        for rtol in (1e-8, 1e-9, 1e-10):
            jobs[f"jitcdde_rtol{rtol:.0e}"] = functools.partial(
                _timed, jitc_once, t_end, rtol, rtol * 1e-2, grid)
    for rtol in (1e-8, 1e-9):
        jobs[f"ensemble{MEMBERS}_DOP853_rtol{rtol:g}"] = functools.partial(
            _timed, ensemble_run, t_end, rtol, grid)
    for key, (wall, value) in interleaved(jobs, args.repeats).items():
        if key.startswith("ours_"):
            theta = value.sample(grid)[:, 0]
            report[key] = {"wall_s": wall, "max_err": float(np.max(np.abs(theta - ref))),
                           "steps": value.n_accepted, "rejected": value.n_rejected,
                           "nfev": value.nfev, "us_per_step": 1e6 * wall / value.n_accepted,
                           "runs_per_s": 1.0 / wall}
        elif key.startswith("jitcdde_"):
            report[key] = {"compile_s": _jitcdde_compiled()[1], "wall_s": wall,
                           "max_err": float(np.max(np.abs(value - ref))), "runs_per_s": 1 / wall}
        else:
            theta, steps = value
            checked, refs = _member_references(t_end)
            report[key] = {
                "wall_s": wall, "wall_per_run_s": wall / MEMBERS, "runs_per_s": MEMBERS / wall,
                "steps": steps, "max_err": max(float(np.max(np.abs(theta[:, m] - r)))
                                               for m, r in zip(checked, refs))}
    if HAVE_JITCDDE:
        _, _, tight = jitc(t_end, 1e-11, 1e-13, grid)
        report["reference_vs_jitcdde_1e-11"] = float(np.max(np.abs(tight - ref)))
        for rtol in (1e-8, 1e-9):
            ens = report[f"ensemble{MEMBERS}_DOP853_rtol{rtol:g}"]
            jit = report[f"jitcdde_rtol{rtol:.0e}"]
            ens["per_run_over_jitcdde"] = ens["wall_per_run_s"] / jit["wall_s"]
            ens["jitcdde_err"] = jit["max_err"]
    else:
        report["jitcdde"] = "not available (make bench installs it)"
    report.update(matched_accuracy(report))
    for route in routes:
        report.update(matched_accuracy(report, route))
    try:
        wall, val = ddeint_run(t_end, 0.05, grid)
        report["ddeint_fixed_step_0.05"] = {"wall_s": wall, "max_err": float(np.max(np.abs(val - ref)))}
    except ImportError as exc:  # pragma: no cover - optional
        report["ddeint"] = f"not available ({exc})"
    if not args.no_rod:
        report.update(bench_rod(args.quick))
    if args.json:
        print(json.dumps(report))
    else:
        for k, v in report.items():
            if isinstance(v, dict):
                v = "  ".join(f"{kk}={vv}" if isinstance(vv, str) else f"{kk}={vv:.3g}"
                              for kk, vv in v.items())
            print(f"{k:30s} {v}")


T_CASE = 600.0
GRID_CASE = np.arange(10.0, T_CASE + 1e-9, 0.5)


def _case(method, rtol, system=pendulum_system, engine="auto"):
    def run():
        r = solve_dde(system(Y, TAU1, TAU2, BETA), [0.01, 0.0], (0.0, T_CASE),
                      rtol=rtol, atol=rtol * 1e-2, method=method, on_failure="raise",
                      engine=engine)
        return r.n_accepted, r.sample(GRID_CASE)[:, 0]
    return run


#: ensemble cases: members with y spread around Y (one vectorised integration)
MEMBERS = 64
Y_SPREAD = 0.001


def _ensemble_ys():
    return np.linspace(Y - Y_SPREAD, Y + Y_SPREAD, MEMBERS)


def pendulum_ensemble_rhs(ys):
    """(3.6) vectorised over the members' y values (shape (M,))."""
    def rhs(t, X, X_delayed):
        theta, omega = X
        forcing = ys * omega * omega * np.sin(theta) + BETA * TAU2 * np.sin(X_delayed[0, 0])
        return np.array([omega, -TAU1 * omega - forcing / (1.0 - ys * np.cos(theta))])
    return rhs


def ensemble_run(t_end, rtol, grid, method="DOP853"):
    """θ of every member on ``grid``: (len(grid), M), and the accepted steps."""
    from continuation.dde.ensemble import solve_ensemble
    ys = _ensemble_ys()
    r = solve_ensemble(pendulum_ensemble_rhs(ys), np.array([0.01, 0.0]), (0.0, t_end),
                       state_names=("theta", "theta_dot"), delays=(1.0,), members=len(ys),
                       rtol=rtol, atol=rtol * 1e-2, method=method, on_failure="raise")
    return r.sample(grid)[:, 0, :], r.result.n_accepted


@functools.lru_cache(maxsize=None)
def _member_references(t_end, checked=(0, MEMBERS // 2, MEMBERS - 1)):
    grid = np.arange(10.0, t_end + 1e-9, 0.5)
    ys = _ensemble_ys()
    return checked, [solve_dde(pendulum_system(ys[m], TAU1, TAU2, BETA), [0.01, 0.0],
                               (0.0, t_end), rtol=1e-12, atol=1e-14, method="DOP853",
                               on_failure="raise").sample(grid)[:, 0] for m in checked]


def _ensemble_summary(t_end):
    def summary(value):
        theta, steps = value
        checked, refs = _member_references(t_end)
        err = max(float(np.max(np.abs(theta[:, m] - ref))) for m, ref in zip(checked, refs))
        return (f"{MEMBERS} members y in [{Y - Y_SPREAD:g}, {Y + Y_SPREAD:g}], {steps} steps, "
                f"max err of members {', '.join(map(str, checked))}: {err:.2e}")
    return summary


@functools.lru_cache(maxsize=None)
def _reference_case():
    return ours(T_CASE, 1e-12, 1e-14, GRID_CASE, "DOP853")[1]


def _summary(value):
    steps, theta = value
    return f"{steps} steps, max err {np.max(np.abs(theta - _reference_case())):.2e}"


def _jitc_summary(theta):
    return f"max err {np.max(np.abs(theta - _reference_case())):.2e} (compile time apart)"


try:
    from harness import Case
except ImportError:  # run as a script: CASES unused
    Case = None
#: tolerances tried for the matched cases: multiples of the group's rtol
MATCH_FACTORS = (1.0, 1.5, 2.0, 3.0, 5.0, 7.0, 10.0)


@functools.lru_cache(maxsize=None)
def _jitcdde_error(rtol):
    return float(np.max(np.abs(jitc_once(T_CASE, rtol, rtol * 1e-2, GRID_CASE)
                               - _reference_case())))


@functools.lru_cache(maxsize=None)
def matched_rtol(rtol):
    """The loosest of ``rtol`` × MATCH_FACTORS up to which our DOP853 (the FloatKernel route;
    every route takes the same steps) has a max error on the case's grid not above jitcdde's
    at ``rtol``, computed in this run: ``(our rtol, our error, jitcdde's error)``.

    The scan stops at the first tolerance that misses: the global error is not monotone in
    rtol (a looser run can land closer by chance), and a lucky looser run is not taken."""
    target = _jitcdde_error(rtol)
    best = None
    for factor in MATCH_FACTORS:
        ours_rtol = rtol * factor
        _, theta = _case("DOP853", ours_rtol, pendulum_kernel_system)()
        err = float(np.max(np.abs(theta - _reference_case())))
        if err > target:
            break
        best = (ours_rtol, err, target)
    if best is None:
        raise RuntimeError(f"no DOP853 run at rtol {rtol:g} x {MATCH_FACTORS} reaches "
                           f"jitcdde's error {target:.3g}")
    return best


def _matched_case(rtol, system):
    def run():
        ours_rtol, _, _ = matched_rtol(rtol)
        return ours_rtol, _case("DOP853", ours_rtol, system)()
    return run


def _matched_summary(rtol):
    def summary(value):
        ours_rtol, (steps, theta) = value
        _, _, target = matched_rtol(rtol)
        err = np.max(np.abs(theta - _reference_case()))
        return f"rtol {ours_rtol:g}: {steps} steps, max err {err:.2e} (jitcdde's {target:.2e})"
    return summary


if Case is not None:
    CASES = []
    for _rtol in (1e-8, 1e-9):
        _group = f"pendulum t=600 rtol {_rtol:g}"
        if HAVE_JITCDDE:
            CASES.append(Case(_group, "jitcdde (compiled C)", functools.partial(
                jitc_once, T_CASE, _rtol, _rtol * 1e-2, GRID_CASE), baseline=True,
                summary=_jitc_summary))
        CASES += [Case(_group, "DP5", _case("DP5", _rtol), summary=_summary),
                  Case(_group, "DOP853", _case("DOP853", _rtol), summary=_summary),
                  Case(_group, "DOP853, right-hand side as a FloatKernel",
                       _case("DOP853", _rtol, pendulum_kernel_system), summary=_summary),
                  Case(_group, "DOP853, right-hand side generated by models (what simulate steps)",
                       _case("DOP853", _rtol, pendulum_generated_system), summary=_summary),
                  Case(_group, "DOP853, array engine", _case("DOP853", _rtol, engine="arrays"),
                       summary=_summary)]
        if HAVE_JITCDDE:
            for _label, _system in (("ndarray right-hand side", pendulum_system),
                                    ("FloatKernel", pendulum_kernel_system),
                                    ("generated right-hand side", pendulum_generated_system)):
                CASES.append(Case(_group, f"DOP853, {_label}, at the loosest rtol whose error "
                                          f"is not above jitcdde's (chosen in the run)",
                                  _matched_case(_rtol, _system), summary=_matched_summary(_rtol)))
        CASES.append(Case(_group, f"DOP853 ensemble: {MEMBERS} runs in one integration "
                                  f"(time for all)",
                          functools.partial(ensemble_run, T_CASE, _rtol, GRID_CASE),
                          summary=_ensemble_summary(T_CASE), repeats=5))


if __name__ == "__main__":
    main()
