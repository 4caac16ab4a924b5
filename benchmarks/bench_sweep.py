"""Sweep and boundary benchmarks: executors on a 30 x 30 atlas, and Fig. 3.7-sized boundaries.

The characteristic function is the pendulum (3.11) multiplied by a factor that is identically
one but costs what a rod model's 2x2 Airy determinant costs (~20 us: two scipy ``airy`` calls,
the Wronskian identity Ai Bi' − Ai' Bi = 1/π at two arguments), so timings are those of a real
transcendental determinant while the closed form (3.10) still checks the answers.

Groups:

- ``atlas 30x30``: per point, the rightmost-pair root by 12 Newton steps (24 evaluations,
  ~0.5 ms); serial (baseline), ``processes`` (2 cores), ``dask`` (LocalCluster started by the
  call, 2 worker processes) and ``dask:ADDRESS`` (a cluster started once, outside the timing).
- ``boundary (Fig. 3.7 size)``: three boundaries y*(τ2) at τ1 = 0.5, 1, 2, about 100 points each;
  target ≤ 1 s on one core.

Run: ``.venv/bin/python benchmarks/harness.py sweep -n 3``; or this file directly for the same
table plus the scaling summary.
"""
from __future__ import annotations

import atexit
import cmath
import importlib
import math
import sys

from scipy.special import airy
from scipy.optimize import brentq

if __name__ not in sys.modules:  # loaded by the harness from its file: register for pickling
    _self = importlib.import_module(__name__)
else:
    _self = sys.modules[__name__]

try:
    from harness import Case
except ImportError:  # pragma: no cover - imported as benchmarks.bench_sweep
    from benchmarks.harness import Case

from continuation.boundaries.problem import BoundaryOptions, BoundaryProblem
from continuation.boundaries.start import find_start
from continuation.boundaries.tracer import trace_boundary
from continuation.equation.characteristic import CharacteristicEquation
from continuation.atlas.sweep import grid, sweep

BETA = 0.8


def _unit_airy_factor(w):
    """≡ 1, at the price of two Airy evaluations (the cost of a rod determinant)."""
    ai1, aip1, bi1, bip1 = airy(w)
    ai2, aip2, bi2, bip2 = airy(w + 1.0)
    return (math.pi * (ai1 * bip1 - aip1 * bi1)) * (math.pi * (ai2 * bip2 - aip2 * bi2))


def f(w, y, tau1, tau2, beta):
    return ((1 - y) * (w * w + tau1 * w) * cmath.exp(w) + beta * tau2) * _unit_airy_factor(w)


def df(w, y, tau1, tau2, beta):
    return (1 - y) * (w * w + (2 + tau1) * w + tau1) * cmath.exp(w) * _unit_airy_factor(w)


EQUATION = CharacteristicEquation("pendulum x Airy-cost factor", ("y", "tau1", "tau2", "beta"),
                                  {"y": 0.99, "tau1": 1.0, "tau2": 0.01, "beta": BETA},
                                  f=f, df_domega=df)


def rightmost_pair(point):
    """Row of the atlas: the root near the Hopf pair by 12 Newton steps from 0.86i."""
    args = (point["y"], 1.0, point["tau2"], BETA)
    w = 0.86j
    for _ in range(12):
        w -= f(w, *args) / df(w, *args)
    return {"re": w.real, "im": abs(w.imag), "unstable_roots": 2 if w.real > 0 else 0}


POINTS = grid(y=(0.97, 0.997, 30), tau2=(0.005, 0.015, 30))

_cluster = None


def _dask_address() -> str:
    global _cluster
    if _cluster is None:
        from dask.distributed import LocalCluster
        _cluster = LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                dashboard_address=None)
        atexit.register(_cluster.close)
    return "dask:" + _cluster.scheduler_address


def run_serial():
    return sweep(POINTS, _self.rightmost_pair)


def run_processes():
    return sweep(POINTS, _self.rightmost_pair, executor="processes", max_workers=2)


def run_dask_local():
    return sweep(POINTS, _self.rightmost_pair, executor="dask", max_workers=2)


def run_dask_address():
    return sweep(POINTS, _self.rightmost_pair, executor=_dask_address())


def atlas_summary(result) -> str:
    unstable = sum(r["unstable_roots"] > 0 for r in result.rows)
    return f"{len(result)} rows, {result.rate:.0f} pt/s in the call, {unstable} unstable"


# --- boundaries ---------------------------------------------------------------------------------


def y_star(tau1, tau2):
    xi = brentq(lambda x: x * math.sin(x) - tau1 * math.cos(x), 0, math.pi / 2, xtol=1e-16)
    return 1 - BETA * tau2 / tau1 * math.sin(xi) / xi


def fig_3_7_sized():
    """Three boundaries of about 100 points each; returns (points, evaluations, max error)."""
    curves = []
    for tau1 in (0.5, 1.0, 2.0):
        problem = BoundaryProblem(EQUATION, x=("tau2", 0.001, 0.1), y=("y", 0.5, 1.0),
                                  values={"tau1": tau1})
        start = find_start(problem, x=0.01, guess=(0.8, 0.99))
        curves.append(trace_boundary(problem, start, BoundaryOptions(step=0.01, max_step=0.01)))
    points = sum(len(c) for c in curves)
    evaluations = sum(c.evaluations for c in curves)
    error = max(abs(yv - y_star(t1, t2)) for c, t1 in zip(curves, (0.5, 1.0, 2.0))
                for t2, yv in zip(c.x, c.y))
    return points, evaluations, error


def boundary_summary(value) -> str:
    points, evaluations, error = value
    return (f"{points} points, {evaluations / points:.1f} evaluations/point, "
            f"max |y - y*(3.10)| = {error:.1e}")


CASES = [
    Case("atlas 30x30", "serial", run_serial, baseline=True, summary=atlas_summary),
    Case("atlas 30x30", "processes (2)", run_processes, summary=atlas_summary),
    Case("atlas 30x30", "dask LocalCluster per call (2 procs)", run_dask_local,
         summary=atlas_summary, repeats=3),
    Case("atlas 30x30", "dask:ADDRESS (cluster already up)", run_dask_address,
         summary=atlas_summary),
    Case("boundary (Fig. 3.7 size)", "3 curves x ~100 points", fig_3_7_sized, baseline=True,
         summary=boundary_summary, target=1.0),
]


if __name__ == "__main__":
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
    from harness import run_cases, table
    results = run_cases(CASES, repeats=int(sys.argv[1]) if len(sys.argv) > 1 else 5)
    print(table(results))
    serial = next(r for r in results if r.case.name == "serial").median
    print("\nscaling (points per second, whole call):")
    for r in results:
        if r.case.group == "atlas 30x30":
            print(f"  {r.case.name:40s} {len(POINTS) / r.median:8.0f} pt/s  "
                  f"speed-up {serial / r.median:.2f}")
