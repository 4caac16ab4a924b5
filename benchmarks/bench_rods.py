"""Timing of the rod characteristic functions (not part of the test run).

Run: ``.venv/bin/python benchmarks/bench_rods.py``.  Prints µs per evaluation of Δ and
dΔ/dω in double precision (points near the Hopf root, in the left half plane where the Airy
products cancel, and at small ℓ), of the mpmath evaluator, and of one shooting evaluation.
"""
from __future__ import annotations

import timeit

import mpmath

from continuation.bvp import shooting_characteristic
from models.rods import gravi, pg
from models.rods.gravi import RodGravi
from models.rods.pg import RodPG

POINTS = {"near Hopf": 0.86j, "left half plane": -0.5 + 0.3j, "far left": -3 + 2j,
          "near 0": 0.05 + 0.2j}


def _time(fn, number):
    return timeit.timeit(fn, number=number) / number * 1e6


def main():
    for model, coeff in ((RodGravi(), gravi.coefficients), (RodPG(), pg.coefficients)):
        bound = model.characteristic().bind(ell_over_ell_c=0.85)
        for label, w in POINTS.items():
            print(f"{model.name:10s} {label:16s} f {_time(lambda: bound.f(w), 3000):6.1f} us"
                  f"   df {_time(lambda: bound.df(w), 3000):6.1f} us")
        with mpmath.workdps(30):
            print(f"{model.name:10s} f_mp (30 digits)      "
                  f"{_time(lambda: bound.f_mp(0.86j), 50):8.1f} us")
        args = bound.args
        shoot = shooting_characteristic(lambda w: coeff(w, *args)[:3], lambda w: (1.0, 0.0),
                                        lambda w: (coeff(w, *args)[1], coeff(w, *args)[0]))
        print(f"{model.name:10s} shooting D(omega)     {_time(lambda: shoot(0.86j), 10):8.1f} us")


if __name__ == "__main__":
    main()
