"""Rod characteristic functions and certificates (thesis (3.35), (3.60)).

Groups (``.venv/bin/python benchmarks/harness.py rods -n 7``):

- ``<model> Δ, 20 evaluations``: 20 calls of the double-precision Δ (at the four points of
  :data:`POINTS`: near the Hopf root, in the left half plane where the Airy products cancel,
  far left, near the essential singularity at 0) and of dΔ/dω near the Hopf root, of the mpmath
  evaluator at 30 digits (the baseline) and of the shooting determinant
  (:func:`continuation.roots.shooting.shooting_characteristic`, the second route), all at ℓ = 0.85 ℓc,
  ω̂ = 0.86i unless the case says otherwise.  Same number of calls in every case, so the ratio
  column is the per-evaluation cost ratio; the summary gives µs per call of the last run.
- ``certify rod-gravi 0.95 lc``: :func:`continuation.certificates.certify.certify` in double precision
  (target ≤ 0.5 s) and, as its own group, with ``exact=True`` (ball arithmetic on the notched
  contour).  Both must report 2 unstable roots.
- ``certified count <model> tau_g = T h`` (ℓ = 0.757 ℓc, the thesis' 6 cm): the count with the
  proven notch and radius in double precision (target ≤ 0.3 s) and in ball arithmetic (a
  proof, target ≤ 1 s), against the count that excludes a 0.25 notch and says it is a lower
  bound (the baseline), each run at a τg not seen before (the evaluators remember values).
  ``tau_g = 1 h``: no proof is reached; the lower-bound count in ball arithmetic (target ≤ 5 s).

Run this file directly for the same table plus the per-point µs listing of the old script.
"""
from __future__ import annotations

import sys
import time
import timeit

import mpmath

try:
    from harness import Case
except ImportError:  # pragma: no cover - imported as benchmarks.bench_rods
    from benchmarks.harness import Case

from continuation.certificates.certify import certify
from continuation.roots.shooting import shooting_characteristic
from models.rods import gravi, pg
from models.rods.gravi import RodGravi
from models.rods.pg import RodPG

POINTS = {"near Hopf": 0.86j, "left half plane": -0.5 + 0.3j, "far left": -3 + 2j,
          "near 0": 0.05 + 0.2j}
CALLS = 20
ELL = 0.85
MODELS = {"rod-gravi": (RodGravi, gravi.coefficients), "rod-pg": (RodPG, pg.coefficients)}


def _bound(name, ell=ELL):
    return MODELS[name][0]().characteristic().bind(ell_over_ell_c=ell)


def _shooting(name):
    bound = _bound(name)
    coeff, args = MODELS[name][1], bound.args
    return shooting_characteristic(lambda w: coeff(w, *args)[:3], lambda w: (1.0, 0.0),
                                   lambda w: (coeff(w, *args)[1], coeff(w, *args)[0]))


def _per_call(fn, w):
    """Run ``fn`` at CALLS points within 1e-9·CALLS of ``w``; return µs per call.

    Distinct points: the rod evaluators remember their last value (a Newton step asks for F
    and dF/dω at one ω), which a repeated call at one point would time instead."""
    points = [w + 1e-9 * i for i in range(CALLS)]
    start = time.perf_counter()
    for z in points:
        fn(z)
    return (time.perf_counter() - start) / CALLS * 1e6


def _mp_call(fn, w):
    def run():
        with mpmath.workdps(30):
            return _per_call(fn, mpmath.mpc(w))
    return run


def _us(value) -> str:
    return f"{value:.1f} us/call"


def _evaluation_cases(name):
    bound = _bound(name)
    shoot = _shooting(name)
    group = f"{name} Delta, {CALLS} evaluations"
    cases = [Case(group, f"double f, {label}", (lambda w=w: _per_call(bound.f, w)), summary=_us)
             for label, w in POINTS.items()]
    cases.append(Case(group, "double df/domega, near Hopf", lambda: _per_call(bound.df, 0.86j), summary=_us))
    cases.append(Case(group, "mpmath f_mp (30 digits), near Hopf", _mp_call(bound.f_mp, 0.86j),
                      baseline=True, summary=_us, repeats=3))
    cases.append(Case(group, "shooting D(omega), near Hopf", lambda: _per_call(shoot, 0.86j), summary=_us,
                      repeats=3))
    return cases


CERT_BOUND = _bound("rod-gravi", 0.95)


def _cert_summary(cert) -> str:
    return f"{cert.unstable_roots} unstable, {cert.method}, proof={cert.proof}"


HOUR = 3600.0


def _at(name, tau_g_h, ell=0.757):
    return MODELS[name][0]().characteristic().bind(tau_g=tau_g_h * HOUR, ell_over_ell_c=ell)


def _lower_bound_route(fn):
    """The count that excludes a notch of 0.25 and says it is a lower bound (the route taken
    where no proof is reached), with the model's estimated radius: the baseline."""
    from continuation.certificates.certify import notched_count
    return notched_count(fn, fn.radius_estimate(), centres=(0j,))


class _Fresh:
    """A bound function at τg (1 + k·1e-12) for the k-th call: the rod evaluators remember
    values by (ω, parameters), so every timed run counts a function not seen before."""

    def __init__(self, name, tau_g_h, ell=0.757):
        self.name, self.tau_g_h, self.ell, self.calls = name, tau_g_h, ell, 0

    def __call__(self):
        self.calls += 1
        return _at(self.name, self.tau_g_h * (1 + 1e-12 * self.calls), self.ell)


def _proof_cases():
    cases = []
    for name, tau_g_h in (("rod-gravi", 20.0), ("rod-gravi", 10.0), ("rod-pg", 20.0)):
        fresh = _Fresh(name, tau_g_h)
        group = f"certified count {name} tau_g = {tau_g_h:g} h"
        cases += [
            Case(group, "lower-bound notched count (double)",
                 lambda fresh=fresh: _lower_bound_route(fresh()), baseline=True,
                 summary=_cert_summary),
            Case(group, "certify (double; notch and radius proven)",
                 lambda fresh=fresh: certify(fresh()), summary=_cert_summary, target=0.3),
            Case(group, "certify(exact=True) (ball arithmetic: a proof)",
                 lambda fresh=fresh: certify(fresh(), exact=True), summary=_cert_summary,
                 target=1.0, repeats=3),
        ]
    cases += _family_cases()
    one_hour = _at("rod-gravi", 1.0)
    cases.append(Case("rod-gravi tau_g = 1 h (no proof reached)", "certify(exact=True), lower bound",
                      lambda: certify(one_hour, exact=True), summary=_cert_summary, target=5.0,
                      repeats=1))
    return cases


def _direct_winding(fn):
    """The double-precision count that winds past every member of the near-zero family (the
    route before the family was followed along the axis): the baseline."""
    from models.rods import proofs
    limit = proofs.MAX_FAMILY_MEMBERS
    proofs.MAX_FAMILY_MEMBERS = 10 ** 6
    try:
        return certify(fn)
    finally:
        proofs.MAX_FAMILY_MEMBERS = limit


def _family_cases():
    cases = []
    for tau_g_h, ell in ((2.0, 0.757), (1.0, 0.3)):
        fresh = _Fresh("rod-gravi", tau_g_h, ell)
        group = f"certified count rod-gravi tau_g = {tau_g_h:g} h, l/lc = {ell:g} (family followed)"
        cases += [
            Case(group, "direct double winding past every member", lambda f=fresh: _direct_winding(f()),
                 baseline=True, summary=_cert_summary, repeats=3),
            Case(group, "certify (double; axis piece proven)", lambda f=fresh: certify(f()),
                 summary=_cert_summary, repeats=3),
            Case(group, "certify(exact=True) (ball arithmetic: a proof)",
                 lambda f=fresh: certify(f(), exact=True), summary=_cert_summary, target=5.0,
                 repeats=3),
        ]
    return cases


CASES = [
    *_evaluation_cases("rod-gravi"),
    *_evaluation_cases("rod-pg"),
    Case("certify rod-gravi 0.95 lc", "certify (double)", lambda: certify(CERT_BOUND),
         summary=_cert_summary, target=0.5),
    Case("certify rod-gravi 0.95 lc, ball", "certify(exact=True) (ball arithmetic)",
         lambda: certify(CERT_BOUND, exact=True), summary=_cert_summary, repeats=3),
    *_proof_cases(),
]


def _time(fn, w, number):
    """µs per call of ``fn`` at ``number`` distinct points next to ``w`` (see _per_call)."""
    points = iter([w + 1e-9 * i for i in range(number)])
    return timeit.timeit(lambda: fn(next(points)), number=number) / number * 1e6


def listing():
    """The old script's listing: µs per evaluation at each point."""
    for name in MODELS:
        bound = _bound(name)
        for label, w in POINTS.items():
            print(f"{name:10s} {label:16s} f {_time(bound.f, w, 3000):6.1f} us"
                  f"   df {_time(bound.df, w, 3000):6.1f} us")
        with mpmath.workdps(30):
            print(f"{name:10s} f_mp (30 digits)      "
                  f"{_time(lambda z: bound.f_mp(mpmath.mpc(z)), 0.86j, 50):8.1f} us")
        shoot = _shooting(name)
        print(f"{name:10s} shooting D(omega)     {_time(shoot, 0.86j, 10):8.1f} us")


def main(repeats: int = 7) -> int:
    from harness import run_cases, table
    print(table(run_cases(CASES, repeats=repeats)))
    print()
    listing()
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 7))
