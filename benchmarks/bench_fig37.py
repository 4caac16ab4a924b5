"""Fig. 3.7: stability boundaries ℓ*(τg) of rod-gravi and rod-pg and the microgravity line τg*.

Three curves of about 100 points each in (τg from 1 h to 50 h, ℓ/ℓc from 0.3 to 0.97), with
τ̄m = τ̄r = τm = τr = 12 min (thesis Fig. 3.7, (3.35), (3.60), (3.48)):

- rod-gravi and rod-pg: :func:`continuation.boundaries.scan.stability_boundary` with the model's
  ``hopf_box`` and ``points=100``;
- microgravity: :func:`continuation.branches.hopf.hopf_points` in τg on ``RodMicro().characteristic()``
  (3.47); the line is vertical (τg* does not depend on ℓ), drawn with 100 points.

Target: the three curves ≤ 1 s on one core.

Baseline, the way the thesis did it with Mathematica's FindRoot: for each τg, scan ℓ/ℓc from
0.3 in steps of 0.02 with ``mpmath.findroot`` at 30 digits on the rod's ``f_mp``, continuing the
root from the previous ℓ, and bisect on Re ω to |Δℓ| < 1e-6 once it changes sign.  It is slow,
so the harness times it on 5 τg values per rod (taken from the traced curve, so that the two
methods can be compared at the same τg); :func:`main` scales the per-point time to 100 points.

Run: ``.venv/bin/python benchmarks/harness.py fig37 -n 5``; or this file directly for the
table plus the scaled ratio, the evaluations per point and the agreement of the two methods.
"""
from __future__ import annotations

import sys

import mpmath

from continuation.errors import NumericalFailure
import numpy as np

try:
    from harness import Case
except ImportError:  # pragma: no cover - imported as benchmarks.bench_fig37
    from benchmarks.harness import Case

from continuation.branches.hopf import hopf_points
from continuation.boundaries.scan import stability_boundary
from models.rods.micro import RodMicro, tau_g_star
from models.rods.gravi import RodGravi
from models.rods.pg import RodPG

MINUTE, HOUR = 60.0, 3600.0
TAU_G = ("tau_g", 1 * HOUR, 50 * HOUR)
ELL = ("ell_over_ell_c", 0.3, 0.97)
TWELVE = 12 * MINUTE
ROD_VALUES = {"rod-gravi": {"tau_r": TWELVE, "tau_m": TWELVE},
              "rod-pg": {"tau_r": TWELVE, "tau_m": TWELVE, "tau_rp": TWELVE, "tau_mp": TWELVE}}
MICRO_VALUES = {"tau_rp": TWELVE, "tau_mp": TWELVE}
MODELS = {"rod-gravi": RodGravi, "rod-pg": RodPG}
POINTS = 100
SUBSET = 5  # τg values the baseline is timed on, per rod


def rod_boundary(name: str):
    """The boundary curve of rod ``name`` (one curve expected)."""
    model = MODELS[name]()
    curves = stability_boundary(model.characteristic(), TAU_G, ELL, ROD_VALUES[name],
                                box=model.hopf_box, points=POINTS)
    if len(curves) != 1:
        raise RuntimeError(f"{name}: expected one boundary curve, got {len(curves)}")
    return curves[0]


def micro_line():
    """τg* by hopf_points along τg, drawn as 100 points in ℓ/ℓc."""
    model = RodMicro(**MICRO_VALUES)
    found = hopf_points(model.characteristic(), "tau_g", TAU_G[1:], box=model.default_box)
    if len(found) != 1:
        raise RuntimeError(f"rod-micro: expected one Hopf point in τg, got {len(found)}")
    tau = found[0].value
    return tau, np.column_stack([np.full(POINTS, tau), np.linspace(ELL[1], ELL[2], POINTS)])


def fig37():
    """All three curves: {'rod-gravi': curve, 'rod-pg': curve, 'micro': (τg*, points)}."""
    return {"rod-gravi": rod_boundary("rod-gravi"), "rod-pg": rod_boundary("rod-pg"),
            "micro": micro_line()}


def _fresh(run):
    """``run`` with the rod evaluators' remembered values forgotten first, so that every
    timed run costs what the first call in a fresh process costs."""
    def fresh():
        for model in ("rod-gravi", "rod-pg"):
            MODELS[model]().characteristic().f.evaluators.cache_clear()
        return run()
    return fresh


def fig37_summary(value) -> str:
    parts = [f"{name} {len(value[name])} pts {value[name].evaluations_per_point:.1f} eval/pt"
             for name in ("rod-gravi", "rod-pg")]
    parts.append(f"micro tau_g*={value['micro'][0]:.6g} s")
    return "; ".join(parts)


# --- baseline ---------------------------------------------------------------------------------


class _Counted:
    """f_mp of a rod at fixed τg, ℓ/ℓc as an argument, counting calls."""

    def __init__(self, name: str, tau_g: float):
        model = MODELS[name]()
        self.equation = model.characteristic()
        self.values = {**self.equation.values, **ROD_VALUES[name], "tau_g": float(tau_g)}
        self.calls = 0

    def root(self, ell, guess):
        bound = self.equation.bind({**self.values, "ell_over_ell_c": ell})

        def f(w):
            self.calls += 1
            return bound.f_mp(w)
        try:
            try:
                return mpmath.findroot(f, guess)
            except ValueError:  # the secant stalled: Muller's method from the same start
                return mpmath.findroot(f, (guess, guess * (1 + 1e-4), guess * (1 - 1e-4)),
                                       solver="muller")
        except NumericalFailure as exc:   # an iterate ran off where Δ cannot be evaluated
            raise ValueError(f"findroot lost the root: {exc}") from None


def mpmath_ell_star(name: str, tau_g: float, guess, step: float = 0.02, tol: float = 1e-6):
    """ℓ*(τg) by a findroot scan in ℓ/ℓc (30 digits) and bisection on Re ω.

    Returns (ℓ*, ω at ℓ = 0.3 (the next τg's start), f_mp calls).  When findroot fails the
    step is halved (down to 1e-4) and the step retried.
    """
    counted = _Counted(name, tau_g)
    with mpmath.workdps(30):
        ell = mpmath.mpf(ELL[1])
        w = counted.root(ell, mpmath.mpc(guess))
        first = w
        lo, w_lo = ell, w
        hi = None
        h = mpmath.mpf(step)
        while ell < ELL[2]:
            ell = min(lo + h, mpmath.mpf(ELL[2]))
            try:
                w = counted.root(ell, w_lo)
            except ValueError:  # findroot lost the root: halve the step, as one would by hand
                if h < 1e-4:
                    raise
                h /= 2
                ell = lo
                continue
            if w.real > 0:
                hi = ell
                break
            lo, w_lo = ell, w
        if hi is None:
            raise RuntimeError(f"{name}: no crossing in ℓ/ℓc for tau_g={tau_g}")
        while hi - lo > tol:
            mid = (lo + hi) / 2
            w_mid = counted.root(mid, w_lo)
            if w_mid.real < 0:
                lo, w_lo = mid, w_mid
            else:
                hi = mid
        return float((lo + hi) / 2), complex(first), counted.calls


def _subset_tau_g(curve) -> list[float]:
    """SUBSET τg values of the traced curve, spread along it (its interior points)."""
    index = np.linspace(1, len(curve) - 2, SUBSET).round().astype(int)
    return [float(curve.x[i]) for i in index]


_CURVES = {}


def _curve(name):
    if name not in _CURVES:
        _CURVES[name] = rod_boundary(name)
    return _CURVES[name]


def mpmath_baseline(name: str):
    """The baseline on the SUBSET τg values: list of (τg, ℓ*, f_mp calls)."""
    guess = 0.86j - 0.05
    out = []
    for tau in sorted(_subset_tau_g(_curve(name))):
        try:
            ell, guess, calls = mpmath_ell_star(name, tau, guess)
        except ValueError:   # findroot lost the root at every step: this τg is left out
            continue         # (the summary says how many of the subset were found)
        out.append((tau, ell, calls))
    return out


def agreement(name: str, rows) -> float:
    """max |ℓ*_baseline − ℓ*_tracer| at the common τg values."""
    curve = _curve(name)
    lookup = dict(zip(curve.x.tolist(), curve.y.tolist()))
    return max(abs(ell - lookup[tau]) for tau, ell, _ in rows)


def baseline_summary(name):
    def summary(rows) -> str:
        calls = sum(c for *_, c in rows) / len(rows)
        return (f"{len(rows)} of the {SUBSET} tau_g tried (of the curve's 100): {calls:.0f} f_mp calls/point; max |dl*| vs tracer "
                f"{agreement(name, rows):.1e}")
    return summary


def micro_baseline():
    """τg* by a findroot scan in τg (30 digits) on (3.47) and bisection on Re ω to 1e-6 relative."""
    equation = RodMicro(**MICRO_VALUES).characteristic()
    calls = 0
    with mpmath.workdps(30):
        def root(tau, guess):
            bound = equation.bind(tau_g=tau)

            def f(w):
                nonlocal calls
                calls += 1
                return bound.f_mp(w)
            return mpmath.findroot(f, guess)
        taus = np.linspace(TAU_G[1], TAU_G[2], 50)  # from the unstable end (small τg)
        w = root(taus[0], mpmath.mpc(0.3, 1.0))
        lo, w_lo, hi = taus[0], w, None
        for tau in taus[1:]:
            w = root(tau, w_lo)
            if w.real < 0:
                hi = tau
                break
            lo, w_lo = tau, w
        if hi is None:
            raise RuntimeError("rod-micro: no crossing in tau_g")
        while abs(hi - lo) > 1e-6 * abs(lo):
            mid = (lo + hi) / 2
            w_mid = root(mid, w_lo)
            if w_mid.real > 0:
                lo, w_lo = mid, w_mid
            else:
                hi = mid
    return float((lo + hi) / 2), calls


CASES = [
    Case("Fig. 3.7 (3 curves x 100 points)", "motility stability_boundary x2 + hopf_points", _fresh(fig37),
         summary=fig37_summary, target=1.0),
    Case("rod-gravi l*(tau_g)", "motility trace (whole curve, ~100 points)", _fresh(lambda: rod_boundary("rod-gravi")),
         summary=lambda c: f"{len(c)} points, {c.evaluations_per_point:.1f} evaluations/point"),
    Case("rod-gravi l*(tau_g)", f"mpmath findroot scan + bisection, {SUBSET} tau_g values",
         lambda: mpmath_baseline("rod-gravi"), baseline=True, summary=baseline_summary("rod-gravi"),
         repeats=1),
    Case("rod-pg l*(tau_g)", "motility trace (whole curve, ~100 points)", _fresh(lambda: rod_boundary("rod-pg")),
         summary=lambda c: f"{len(c)} points, {c.evaluations_per_point:.1f} evaluations/point"),
    Case("rod-pg l*(tau_g)", f"mpmath findroot scan + bisection, {SUBSET} tau_g values",
         lambda: mpmath_baseline("rod-pg"), baseline=True, summary=baseline_summary("rod-pg"),
         repeats=1),
    Case("micro tau_g*", "motility hopf_points in tau_g", lambda: micro_line()[0],
         summary=lambda t: f"tau_g*={t:.9g} s; (3.48) {tau_g_star(20.0, TWELVE, TWELVE):.9g}"),
    Case("micro tau_g*", "mpmath findroot scan + bisection (30 digits)", micro_baseline, baseline=True,
         summary=lambda v: f"tau_g*={v[0]:.9g} s, {v[1]} f_mp calls", repeats=3),
]


def main(repeats: int = 5) -> int:
    from harness import run_cases, table
    results = run_cases(CASES, repeats=repeats)
    print(table(results))
    med = {r.case.name if r.case.group.startswith("Fig") else (r.case.group, r.case.baseline): r.median
           for r in results}
    total = med[CASES[0].name]
    print(f"\nscaled baseline (per-point time x {POINTS} points per rod curve, + micro line):")
    scaled = 0.0
    for name in ("rod-gravi", "rod-pg"):
        group = f"{name} l*(tau_g)"
        per_point = med[(group, True)] / SUBSET
        curve = _curve(name)
        scaled += per_point * POINTS
        print(f"  {name:9s}: baseline {per_point:.3f} s/point -> {per_point * POINTS:.1f} s for {POINTS};"
              f" tracer {med[(group, False)] / len(curve) * 1e3:.2f} ms/point"
              f" ({curve.evaluations_per_point:.1f} evaluations/point);"
              f" ratio {med[(group, False)] / len(curve) / per_point:.2g}")
    scaled += med[("micro tau_g*", True)]
    print(f"  Fig. 3.7 total: motility {total:.3f} s vs baseline ~{scaled:.0f} s (scaled): "
          f"ratio {total / scaled:.2g}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 5))
