"""Foundation benchmarks: the pendulum Hopf point (3.10) and the QPmR box.

Targets: pendulum Hopf point (detect + refine) ≤ 0.1 s; QPmR box ≤ 0.1 s.  Baselines are
plain mpmath at 30 digits: a findroot continuation in y with bisection on Re ω for the Hopf
point, and findroot from a grid of starting points for the box.
"""
from __future__ import annotations

import cmath

import mpmath

try:
    from harness import Case
except ImportError:  # pragma: no cover - imported as benchmarks.bench_foundation
    from benchmarks.harness import Case

from continuation.equation.characteristic import CharacteristicEquation
from continuation.branches.hopf import hopf_points
from continuation.roots.box import RootOptions, roots_in_box
from continuation.roots.precision import DOUBLE

TAU1, TAU2, BETA = 1.0, 0.01, 0.8
BOX = (-3.0, 1.0, -0.5, 15.0)


def pendulum() -> CharacteristicEquation:
    """(3.11): (1 − y)(ω² + τ1 ω)e^ω + β τ2."""
    return CharacteristicEquation(
        "pendulum (3.11)", ("y", "tau1", "tau2", "beta"),
        {"y": 0.5, "tau1": TAU1, "tau2": TAU2, "beta": BETA},
        f=lambda w, y, t1, t2, b: (1 - y) * (w * w + t1 * w) * cmath.exp(w) + b * t2,
        df_domega=lambda w, y, t1, t2, b: (1 - y) * (w * w + (2 + t1) * w + t1) * cmath.exp(w),
        df_dparams={"y": lambda w, y, t1, t2, b: -(w * w + t1 * w) * cmath.exp(w)},
        f_mp=lambda w, y, t1, t2, b: (1 - y) * (w * w + t1 * w) * mpmath.exp(w) + b * t2,
        df_domega_mp=lambda w, y, t1, t2, b: (1 - y) * (w * w + (2 + t1) * w + t1) * mpmath.exp(w))


def reference_y_star() -> float:
    with mpmath.workdps(30):
        xi = mpmath.findroot(lambda x: x - TAU1 * mpmath.cot(x), 0.8)
        return float(1 - BETA * TAU2 / TAU1 * mpmath.sin(xi) / xi)


Y_STAR = reference_y_star()


def motility_hopf():
    return hopf_points(pendulum(), "y", (0.5, 0.999), box=BOX)[0].value


def mpmath_scan_bisection():
    """Baseline: mpmath.findroot (30 digits) continued along y, then bisection on Re ω."""
    with mpmath.workdps(30):
        def root(y, guess):
            c = mpmath.mpf(BETA * TAU2) / (1 - y)
            return mpmath.findroot(lambda w: (w * w + TAU1 * w) * mpmath.exp(w) + c, guess)
        # start past the merger (the complex pair is the rightmost root there)
        ys = [mpmath.mpf(0.96) + (mpmath.mpf(0.999) - mpmath.mpf(0.96)) * k / 20 for k in range(21)]
        w = root(ys[0], mpmath.mpc(-0.4, 0.3))
        previous = (ys[0], w)
        for y in ys[1:]:
            w = root(y, w)
            if w.real > 0:
                break
            previous = (y, w)
        (lo, w_lo), hi = previous, y
        while hi - lo > mpmath.mpf(10) ** -13:
            mid = (lo + hi) / 2
            w_mid = root(mid, w_lo)
            if w_mid.real < 0:
                lo, w_lo = mid, w_mid
            else:
                hi = mid
        return float((lo + hi) / 2)


def qpmr():
    """QPmR's classic h(s) through the command line's whitelist parser (the tests use a
    hand-written copy, so that the root engine and the parser are checked separately)."""
    from continuation.equation.expr import parse_expression
    return parse_expression("s + (1+s)*exp(-s) + exp(-2*s)", "s").bind()


QPMR = qpmr()
QPMR_BOX = (-6.0, 1.0, 0.0, 60.0)


def mpmath_grid_starts():
    """Baseline: mpmath.findroot (30 digits) from a 8 x 61 grid of starts; keep distinct roots in the box."""
    found = []
    with mpmath.workdps(30):
        for i in range(8):
            for j in range(61):
                start = mpmath.mpc(-6 + i, j)
                try:
                    z = complex(mpmath.findroot(QPMR.f_mp, start, df=QPMR.df_mp, solver="newton", maxsteps=30))
                except (ValueError, ZeroDivisionError):
                    continue
                if -6 <= z.real <= 1 and 0 <= z.imag <= 60 and all(abs(z - u) > 1e-8 for u in found):
                    found.append(z)
    return len(found)


def _hopf_error(value):
    return f"y*={value:.15f}  rel.err {abs(value - Y_STAR) / Y_STAR:.1e}"


def _roots_summary(roots):
    return f"{len(roots)} roots, count {roots.count}, {roots.evaluations} evaluations"


CASES = [
    Case("pendulum Hopf (3.10)", "motility hopf_points (detect + refine, mp30)", motility_hopf,
         summary=_hopf_error, target=0.1),
    Case("pendulum Hopf (3.10)", "mpmath findroot scan + bisection on Re (30 digits)",
         mpmath_scan_bisection, baseline=True, summary=_hopf_error, repeats=3),
    Case("QPmR box [-6,1]x[0,60]", "motility roots_in_box (mp30 confirmation)",
         lambda: roots_in_box(QPMR, QPMR_BOX), summary=_roots_summary, target=0.1),
    Case("QPmR box [-6,1]x[0,60]", "motility roots_in_box (double only)",
         lambda: roots_in_box(QPMR, QPMR_BOX, RootOptions(precision=DOUBLE)), summary=_roots_summary),
    Case("QPmR box [-6,1]x[0,60]", "mpmath findroot from 8x61 grid of starts (30 digits)",
         mpmath_grid_starts, baseline=True, summary=lambda n: f"{n} distinct roots", repeats=3),
]
