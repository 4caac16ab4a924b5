"""Stepper benchmark: spring-pendulum (3.6) to t = 3000 at rtol 1e-8, and the planar rod.

    .venv/bin/python benchmarks/bench_stepper.py [--quick] [--json] [--repeats N]
    .venv/bin/python benchmarks/harness.py stepper      # the CASES below (t_end = 600)

Accuracy is the max |θ − θ_ref| on t ∈ [10, t_end] (sampled every 0.5; jitcdde's samples
before its first steps past the initial discontinuity are extrapolations, hence t ≥ 10), with
θ_ref from our DOP853 at rtol 1e-12, checked against our DP5 at 1e-12 and against jitcdde at
1e-11 when available.  Wall times are medians of ``--repeats`` runs.  ``matched_jitcdde_*``
compares at equal accuracy: for each jitcdde tolerance, the cheapest of our runs whose max_err
is not larger, and the wall-time ratio (computed in the run).  "baseline" is the
stepper as committed at git ``BASELINE_REV`` (``--baseline-rev``; 4290f39, before the speed
work), loaded read-only with ``git show`` into a temporary package, so before/after are
measured in the same run.  jitcdde (C code,
its compile time reported apart) runs side by side when importable.
"""
from __future__ import annotations

import argparse
import importlib
import json
import statistics
import subprocess
import tempfile
import warnings
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "continuation"))
from pendulum_fixture import pendulum_system  # noqa: E402

from continuation.dde import solve_dde  # noqa: E402

Y, TAU1, TAU2, BETA = 0.995, 1.0, 0.01, 0.8
REPO = Path(__file__).resolve().parents[1]
BASELINE_REV = "4290f39"   # the stepper before the speed work (DP5/BS3, numpy per stage)
_BASELINES: dict = {}
# Our tolerances per (label, method); DOP853 runs tighter so that every jitcdde error level
# (rtol 1e-8 .. 1e-10) has a run of ours at least as accurate (see ``matched_accuracy``).
RTOLS = {("ours", "DOP853"): (1e-6, 1e-7, 3e-8, 2e-8, 1.5e-8, 1e-8, 3e-9, 1e-9, 1e-10)}


def baseline_solver(rev=BASELINE_REV):
    """``solve_dde`` of continuation/dde as committed at ``rev`` (read-only ``git show``)."""
    if rev in _BASELINES:
        return _BASELINES[rev]
    files = subprocess.run(["git", "ls-tree", "--name-only", f"{rev}:continuation/dde"],
                           cwd=REPO, check=True, capture_output=True, text=True).stdout.split()
    name = "dde_baseline_" + "".join(ch for ch in rev if ch.isalnum())
    root = Path(tempfile.mkdtemp(prefix="bench_stepper_"))
    (root / name).mkdir()
    for f in files:
        if f.endswith(".py"):
            text = subprocess.run(["git", "show", f"{rev}:continuation/dde/{f}"], cwd=REPO,
                                  check=True, capture_output=True, text=True).stdout
            (root / name / f).write_text(text.replace("continuation.dde.", f"{name}."))
    sys.path.insert(0, str(root))
    _BASELINES[rev] = importlib.import_module(name).solve_dde
    return _BASELINES[rev]


def ours(t_end, rtol, atol, grid, method="DP5", solver=solve_dde, repeats=1):
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        r = solver(pendulum_system(Y, TAU1, TAU2, BETA), [0.01, 0.0], (0.0, t_end), rtol=rtol,
                   atol=atol, method=method, on_failure="raise")
        walls.append(time.perf_counter() - start)
    return statistics.median(walls), r.sample(grid)[:, 0], r.n_accepted, r.nfev


def jitc(t_end, rtol, atol, grid, repeats=1):
    import symengine
    from jitcdde import jitcdde, t as jt, y as jy
    sin, cos = symengine.sin, symengine.cos
    f = [jy(1), -TAU1 * jy(1) - (Y * jy(1) ** 2 * sin(jy(0)) + BETA * TAU2 * sin(jy(0, jt - 1)))
         / (1 - Y * cos(jy(0)))]
    start = time.perf_counter()
    dde = jitcdde(f, verbose=False)
    dde.compile_C(verbose=False)
    compile_time = time.perf_counter() - start
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        dde.constant_past([0.01, 0.0], time=0.0)
        dde.set_integration_parameters(rtol=rtol, atol=atol, first_step=1e-3, max_step=1.0,
                                       min_step=1e-12)
        dde.step_on_discontinuities()   # jitcdde's own discontinuity handling
        out = np.array([dde.integrate(t)[0] for t in grid])
        walls.append(time.perf_counter() - start)
    return compile_time, statistics.median(walls), out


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


def matched_accuracy(report: dict) -> dict:
    """For each jitcdde run: the cheapest of our runs (``ours_*``) whose max_err is not larger,
    and its wall time over jitcdde's (jitcdde's compile time excluded)."""
    out = {}
    for key, jit in report.items():
        if not key.startswith("jitcdde_rtol"):
            continue
        fits = [(v["wall_s"], k) for k, v in report.items()
                if k.startswith("ours_") and v["max_err"] <= jit["max_err"]]
        if not fits:
            out[f"matched_{key}"] = f"none of our runs reaches max_err {jit['max_err']:.3g}"
            continue
        wall, k = min(fits)
        out[f"matched_{key}"] = {"ours": k.removeprefix("ours_"), "ours_wall_s": wall,
                                 "ours_err": report[k]["max_err"], "jitcdde_wall_s":
                                 jit["wall_s"], "jitcdde_err": jit["max_err"],
                                 "ratio": wall / jit["wall_s"]}
    return out


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="t_end = 600")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--bs3", action="store_true", help="also Bogacki–Shampine (slow)")
    parser.add_argument("--repeats", type=int, default=3, help="median of N runs (default 3)")
    parser.add_argument("--baseline-rev", default=BASELINE_REV,
                        help="git revision of the baseline stepper ('' to skip)")
    parser.add_argument("--no-rod", action="store_true")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")
    t_end = 600.0 if args.quick else 3000.0
    grid = np.arange(10.0, t_end + 1e-9, 0.5)
    report = {"t_end": t_end, "repeats": args.repeats}
    _, ref, _, _ = ours(t_end, 1e-12, 1e-14, grid, "DOP853")
    _, ref_dp5, _, _ = ours(t_end, 1e-12, 1e-14, grid, "DP5")
    report["reference_DOP853_vs_DP5_1e-12"] = float(np.max(np.abs(ref_dp5 - ref)))
    runs = [("ours", solve_dde, m) for m in (("DP5", "DOP853", "BS3") if args.bs3
                                              else ("DP5", "DOP853"))]
    if args.baseline_rev:
        runs.insert(0, ("baseline", baseline_solver(args.baseline_rev), "DP5"))
    for label, solver, method in runs:
        for rtol in RTOLS.get((label, method), (1e-6, 1e-7, 1e-8)):
            wall, val, steps, nfev = ours(t_end, rtol, rtol * 1e-2, grid, method, solver,
                                          args.repeats)
            report[f"{label}_{method}_rtol{rtol:g}"] = {
                "wall_s": wall, "max_err": float(np.max(np.abs(val - ref))), "steps": steps,
                "nfev": nfev, "us_per_step": 1e6 * wall / steps}
    try:
        for rtol in (1e-8, 1e-9, 1e-10):
            compile_time, wall, val = jitc(t_end, rtol, rtol * 1e-2, grid, args.repeats)
            report[f"jitcdde_rtol{rtol:.0e}"] = {"compile_s": compile_time, "wall_s": wall,
                                                "max_err": float(np.max(np.abs(val - ref)))}
        _, _, tight = jitc(t_end, 1e-11, 1e-13, grid)
        report["reference_vs_jitcdde_1e-11"] = float(np.max(np.abs(tight - ref)))
    except ImportError as exc:  # pragma: no cover - optional
        report["jitcdde"] = f"not available ({exc})"
    report.update(matched_accuracy(report))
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


def _case(method, rtol, solver_factory, group):
    grid = np.arange(10.0, 600.0 + 1e-9, 0.5)

    def run():
        r = solver_factory()(pendulum_system(Y, TAU1, TAU2, BETA), [0.01, 0.0], (0.0, 600.0),
                             rtol=rtol, atol=rtol * 1e-2, method=method, on_failure="raise")
        return r.n_accepted, r.sample(grid)[:, 0]
    return run


def _summary(ref_holder):
    def summary(value):
        steps, theta = value
        if "ref" not in ref_holder:
            grid = np.arange(10.0, 600.0 + 1e-9, 0.5)
            ref_holder["ref"] = ours(600.0, 1e-12, 1e-14, grid, "DOP853")[1]
        return f"{steps} steps, max err {np.max(np.abs(theta - ref_holder['ref'])):.2e}"
    return summary


try:
    from harness import Case
except ImportError:  # run as a script: CASES unused
    Case = None
if Case is not None:
    _REF: dict = {}
    CASES = [Case("pendulum t=600 rtol 1e-8", "4290f39 stepper DP5",
                  _case("DP5", 1e-8, baseline_solver, ""), baseline=True,
                  summary=_summary(_REF), repeats=3),
             Case("pendulum t=600 rtol 1e-8", "DP5", _case("DP5", 1e-8, lambda: solve_dde, ""),
                  summary=_summary(_REF)),
             Case("pendulum t=600 rtol 1e-8", "DOP853",
                  _case("DOP853", 1e-8, lambda: solve_dde, ""), summary=_summary(_REF)),
             Case("pendulum t=600 rtol 1e-8", "DOP853 rtol 1e-7",
                  _case("DOP853", 1e-7, lambda: solve_dde, ""), summary=_summary(_REF))]


if __name__ == "__main__":
    main()
