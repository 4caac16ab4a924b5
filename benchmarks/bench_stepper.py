"""Stepper benchmark: spring-pendulum (3.6) to t = 3000 at rtol 1e-8, and the planar rod.

    .venv/bin/python benchmarks/bench_stepper.py [--quick] [--json]

Accuracy is the max |θ − θ_ref| on t ∈ [10, t_end] (sampled every 0.5; jitcdde's samples
before its first steps past the initial discontinuity are extrapolations, hence t ≥ 10), with θ_ref from our
DP5 at rtol 1e-12 (checked against jitcdde at 1e-11 when available).  jitcdde (C code, its
compile time reported apart) and ddeint (fixed-step scipy odeint wrapper) run side by side
when importable.
"""
from __future__ import annotations

import argparse
import json
import warnings
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "continuation"))
from pendulum_fixture import pendulum_system  # noqa: E402

from continuation.dde import solve_dde  # noqa: E402

Y, TAU1, TAU2, BETA = 0.995, 1.0, 0.01, 0.8


def ours(t_end, rtol, atol, grid, method="DP5"):
    start = time.perf_counter()
    r = solve_dde(pendulum_system(Y, TAU1, TAU2, BETA), [0.01, 0.0], (0.0, t_end), rtol=rtol,
                  atol=atol, method=method, raise_on_failure=True)
    wall = time.perf_counter() - start
    return wall, r.sample(grid)[:, 0], r.n_accepted, r.nfev


def jitc(t_end, rtol, atol, grid):
    import symengine
    from jitcdde import jitcdde, t as jt, y as jy
    sin, cos = symengine.sin, symengine.cos
    f = [jy(1), -TAU1 * jy(1) - (Y * jy(1) ** 2 * sin(jy(0)) + BETA * TAU2 * sin(jy(0, jt - 1)))
         / (1 - Y * cos(jy(0)))]
    start = time.perf_counter()
    dde = jitcdde(f, verbose=False)
    dde.compile_C(verbose=False)
    compile_time = time.perf_counter() - start
    start = time.perf_counter()
    dde.constant_past([0.01, 0.0], time=0.0)
    dde.set_integration_parameters(rtol=rtol, atol=atol, first_step=1e-3, max_step=1.0,
                                   min_step=1e-12)
    dde.step_on_discontinuities()   # jitcdde's own discontinuity handling
    out = np.array([dde.integrate(t)[0] for t in grid])
    return compile_time, time.perf_counter() - start, out


def bench_rod(quick):
    from models.rods.simulate_planar import simulate_planar_rod
    periods = 20
    start = time.perf_counter()
    run = simulate_planar_rod(0.91, periods * 88 * 60.0, n_nodes=16)
    return {"rod_periods": periods, "rod_n_nodes": 16, "rod_wall_s": time.perf_counter() - start,
            "rod_steps": run.result.n_accepted, "rod_period_min": run.analysis.period / 60}


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="t_end = 600")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--bs3", action="store_true", help="also Bogacki–Shampine (slow)")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")
    t_end = 600.0 if args.quick else 3000.0
    grid = np.arange(10.0, t_end + 1e-9, 0.5)
    report = {"t_end": t_end, "rtol": 1e-8}
    _, ref, _, _ = ours(t_end, 1e-12, 1e-14, grid)
    methods = ("DP5", "BS3") if args.bs3 else ("DP5",)
    for method in methods:
        for rtol in (1e-6, 1e-7, 1e-8):
            wall, val, steps, nfev = ours(t_end, rtol, rtol * 1e-2, grid, method)
            report[f"ours_{method}_rtol{rtol:.0e}"] = {
                "wall_s": wall, "max_err": float(np.max(np.abs(val - ref))), "steps": steps,
                "nfev": nfev}
    try:
        for rtol in (1e-8, 1e-9, 1e-10):
            compile_time, wall, val = jitc(t_end, rtol, rtol * 1e-2, grid)
            report[f"jitcdde_rtol{rtol:.0e}"] = {"compile_s": compile_time, "wall_s": wall,
                                                "max_err": float(np.max(np.abs(val - ref)))}
        _, _, tight = jitc(t_end, 1e-11, 1e-13, grid)
        report["reference_vs_jitcdde_1e-11"] = float(np.max(np.abs(tight - ref)))
    except ImportError as exc:  # pragma: no cover - optional
        report["jitcdde"] = f"not available ({exc})"
    report.update(bench_rod(args.quick))
    if args.json:
        print(json.dumps(report))
    else:
        for k, v in report.items():
            print(f"{k:28s} {v}")


if __name__ == "__main__":
    main()
