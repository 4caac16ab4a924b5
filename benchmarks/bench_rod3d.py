"""3D rod benchmark: 30 periods (≈ 44 h) of the reduced nonlinear 3D rod (3.20).

    .venv/bin/python benchmarks/harness.py rod3d
    .venv/bin/python benchmarks/bench_rod3d.py            # one timed run of each case

Cases (target 60 s for 30 periods): the graviceptive rod (η = 0) at 0.91 ℓc from a slightly
out-of-plane pendular start, and rod-pg (η = 20) at 6.59 cm from a circular start; n = 12
Chebyshev nodes.  The planar rod (models.rods.simulate_planar, n = 12) over the same span is
the baseline: the 3D rod solves 4N = 48 quaternion unknowns (3N = 36 Euler angles in the
"euler" cases, the representation before the shoot needed a chart-free one) by (chord)
Newton per right-hand side where the planar rod solves N = 12.  Summaries show the period
and orbit, so a fast wrong answer shows.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

HOUR, MINUTE = 3600.0, 60.0
T_END = 30 * 88 * MINUTE


def planar():
    from models.rods.simulate_planar import simulate_planar_rod
    return simulate_planar_rod(0.91, T_END, n_nodes=12, perturbation=0.3).analysis


def gravi_3d(representation="quaternion"):
    from models.rods import parameters as P
    from models.rods.simulate3d import simulate_rod3d
    ell = 0.91 * P.critical_length(10e6, 0.5e-3, 1000.0, 9.81)
    return simulate_rod3d(ell, T_END, n_nodes=12, eta=0.0, perturbation=(0.5, 0.05),
                          swirl_period=88 * MINUTE, representation=representation).analysis


def pg_3d(representation="quaternion"):
    from models.rods.simulate3d import simulate_rod3d
    return simulate_rod3d(0.0659, T_END, n_nodes=12, eta=20.0, perturbation=(0.5, 0.5),
                          swirl_period=88 * MINUTE, representation=representation).analysis


def _summary(a):
    return (f"{a.verdict}, period {a.period / MINUTE:.2f} min, orbit {a.orbit}, "
            f"axis ratio {a.axis_ratio if a.axis_ratio is None else round(a.axis_ratio, 3)}")


try:
    from benchmarks.harness import Case
except ImportError:  # run as a script
    try:
        from harness import Case
    except ImportError:
        Case = None
if Case is not None:
    CASES = [Case("rod 30 periods (44 h), n = 12", "planar rod", planar, baseline=True,
                  summary=_summary, repeats=1),
             Case("rod 30 periods (44 h), n = 12", "3D graviceptive 0.91 lc", gravi_3d,
                  summary=_summary, repeats=1, target=60.0),
             Case("rod 30 periods (44 h), n = 12", "3D rod-pg 6.59 cm", pg_3d,
                  summary=_summary, repeats=1, target=60.0),
             Case("rod 30 periods (44 h), n = 12", "3D graviceptive, Euler angles",
                  lambda: gravi_3d("euler"), summary=_summary, repeats=1),
             Case("rod 30 periods (44 h), n = 12", "3D rod-pg, Euler angles",
                  lambda: pg_3d("euler"), summary=_summary, repeats=1)]


if __name__ == "__main__":
    for name, fn in (("planar", planar), ("3D gravi", gravi_3d), ("3D rod-pg", pg_3d),
                     ("3D gravi E", lambda: gravi_3d("euler")),
                     ("3D pg E", lambda: pg_3d("euler"))):
        start = time.perf_counter()
        analysis = fn()
        print(f"{name:10s} {time.perf_counter() - start:7.2f} s   {_summary(analysis)}")
