"""Linear analysis of the rod models: Figs. 3.3b, 3.6a-d, 3.7a-c and the critical lengths.

Thesis sections 3.3.1-3.3.3 and Appendix B.2.7: roots of (3.35) (rod-gravi) and (3.60) (rod-pg)
against ℓ/ℓc, and the stability boundaries in (τg, ℓ/ℓc).

The Airy determinants have essential singularities at ω̂ = 0 and ω̂ = −τr/τm (−τr/τ̄m for
rod-pg): no contour is put near them.  Complex roots are followed by Newton continuation
(:func:`models.rods.critical.iter_roots`) from the Hopf point found in ``model.hopf_box``;
real roots are the sign changes of F on a real grid kept ≥ 0.02 away from the singular points,
refined by Newton; the real-root merger is the double real root F = F' = 0
(:func:`continuation.branches.hopf.merger_points` on that real range).
"""
from __future__ import annotations

import functools
import json
import math

import numpy as np

from reports.builders.chapter1 import json_ready
from reports.builders.rod_dynamics import PG_A_CRITICAL
from reports.registry import Computed, figure, value

HOUR, MINUTE = 3600.0, 60.0
LO, HI = 0.05, 0.97          # ℓ/ℓc range of Figs. 3.3b, 3.6
HOPF_RANGE = (0.3, 0.97)     # where ℓ* is looked for (box = model.hopf_box)
SINGULAR_GAP = 0.02          # real grid stays this far from the essential singularities
PG_CASES = {"a": (12, 12), "b": (1, 12), "c": (12, 6), "d": (6, 6)}   # (τ̄r, τ̄m) in min
PG_PUBLISHED = {"a": "0.827", "b": "0.896", "c": "0.838", "d": "0.883"}


def _failures():
    from continuation.errors import NumericalFailure
    return (NumericalFailure, ArithmeticError, ValueError)


# ---------------------------------------------------------------------------------------------
# models


def _gravi(**kw):
    from models.rods.gravi import RodGravi
    return RodGravi(**kw)


def _pg(case: str | None = None, **kw):
    from models.rods.pg import RodPG
    if case is not None:
        tau_rp, tau_mp = PG_CASES[case]
        kw = {"tau_rp": tau_rp * MINUTE, "tau_mp": tau_mp * MINUTE, **kw}
    return RodPG(**kw)


def _real_range(bound) -> tuple[float, float]:
    """(−τ1 + gap, −gap): the real interval between the singular points 0 and −τr/τm."""
    values = dict(zip(bound.equation.parameters, bound.args))
    left = -values["tau_r"] / values["tau_m"]
    if "tau_mp" in values:
        left = max(left, -values["tau_r"] / values["tau_mp"])
    return left + SINGULAR_GAP, -SINGULAR_GAP


# ---------------------------------------------------------------------------------------------
# roots


def hopf_of(model):
    """ℓ*/ℓc: the engine's Hopf search in ℓ/ℓc (box = model.hopf_box)."""
    from continuation.branches.hopf import hopf_points
    found = hopf_points(model.characteristic(), "ell_over_ell_c", HOPF_RANGE, box=model.hopf_box)
    if not found:
        from continuation.errors import NumericalFailure
        raise NumericalFailure(f"{model.name}: no Hopf point for ell_over_ell_c in {HOPF_RANGE}")
    return found[0]


@functools.lru_cache(maxsize=None)
def pg_hopf(case: str):
    """:func:`hopf_of` the rod-pg case (``PG_CASES``), once per process."""
    return hopf_of(_pg(case))


@functools.lru_cache(maxsize=1)
def pg_a_separated_critical() -> float:
    """ℓ*/ℓc of rod-pg at τg = 20 h from the separated variables (B.54), once per process."""
    from models.rods.separated import critical_length_separated
    return critical_length_separated(20 * HOUR)


def flutter_period(model, hp=None) -> float:
    """Period 2π/ξ (seconds) of the flutter pair ±iξ at the model's critical length ℓ*
    (``hp``: its Hopf point, when already computed).

    The linear period at onset: it sets the initial swirl of the 3D simulations (Figs. 3.5, 3.8)
    and is the second route to the limit cycle's period at ℓ = 0.91 ℓc (about 88 min in the thesis)."""
    hp = hopf_of(model) if hp is None else hp
    bound = model.characteristic().bind({"ell_over_ell_c": hp.value})
    return 2 * math.pi / abs(hp.omega) * bound.time_unit()


def real_roots(bound, n: int = 193) -> list[float]:
    """Real roots of F between the singular points (largest first): the engine's real-axis scan."""
    from continuation.roots.real_axis import real_roots as scan
    lo, hi = _real_range(bound)
    return scan(bound, lo, hi, n=n, gap=0.0)


def follow_complex(bound, start_p: float, start_omega: complex, targets, im_stop: float = 0.02):
    """Follow a complex root from (start_p, start_omega) through ``targets`` (monotone).

    Stops (silently) where Newton continuation fails or Im ω falls below ``im_stop`` (the root
    is about to meet the real axis).  Returns {p: ω}.
    """
    from models.rods.critical import iter_roots
    out = {}
    values = [start_p] + list(targets)
    try:
        for k, (p, w) in enumerate(iter_roots(bound, "ell_over_ell_c", values, start_omega)):
            if abs(w.imag) < im_stop:
                break
            if k > 0:
                out[float(p)] = complex(w.real, abs(w.imag))
    except _failures():
        pass
    return out


def mergers_of(model, lo: float, hi: float) -> tuple[list[float], list[float], str]:
    """Real-root merger in [lo, hi] (a bracket from the root locus): (ℓ values, ω values, method).

    First F = F' = 0 on the real range (:func:`continuation.branches.hopf.merger_points`); where that
    overflows, bisection in ℓ on "two real roots on the grid" (the merger to 1e-6)."""
    from continuation.branches.hopf import MergerOptions, merger_points
    bound = model.characteristic().bind()
    try:
        found = merger_points(model.characteristic(), "ell_over_ell_c", (lo, hi),
                              real_range=_real_range(bound),
                              options=MergerOptions(checkpoints=8, grid=200))
        found = [m for m in found if m.direction == "real_to_complex"]
        if found:
            return [m.value for m in found], [m.omega for m in found], "F = F' = 0 (merger_points)"
    except _failures():
        pass
    a, b = lo, hi
    if len(real_roots(bound.with_param("ell_over_ell_c", a))) < 2:
        return [], [], "none found"
    while b - a > 1e-6:
        mid = 0.5 * (a + b)
        if len(real_roots(bound.with_param("ell_over_ell_c", mid))) >= 2:
            a = mid
        else:
            b = mid
    pair = real_roots(bound.with_param("ell_over_ell_c", a))
    return [0.5 * (a + b)], [0.5 * (pair[0] + pair[1])], "bisection in ℓ on two real roots (grid)"


def root_locus(model, quick: bool) -> dict:
    """Data of a root-locus figure (Figs. 3.3b, 3.6): the two rightmost roots against ℓ/ℓc."""
    bound = model.characteristic().bind()
    xs = np.linspace(LO, HI, 47 if quick else 185)
    hp = hopf_of(model)
    star, xi = hp.value, abs(hp.omega)
    complex_roots = {}
    complex_roots.update(follow_complex(bound, star, 1j * xi, [x for x in xs if x > star]))
    complex_roots.update(follow_complex(bound, star, 1j * xi, [x for x in xs[::-1] if x < star]))
    branches = [{"re": [], "im": []}, {"re": [], "im": []}]
    kinds = []
    previous = [math.nan, math.nan]
    for x in xs[::-1]:   # downward, so that a lone real root joins the branch it continues
        w = complex_roots.get(float(x))
        reals = [] if w is not None else real_roots(bound.with_param("ell_over_ell_c", float(x)))
        if w is not None:
            pair = [w, w.conjugate()]
            kinds.append("complex")
        elif len(reals) >= 2:
            pair = [complex(reals[0]), complex(reals[1])]
            kinds.append("real")
        elif len(reals) == 1:   # the other real root is within the gap of a singular point
            d = [abs(reals[0] - v) if math.isfinite(v) else math.inf for v in previous]
            pair = [complex(reals[0]), complex(math.nan)] if d[0] <= d[1] else [complex(math.nan), complex(reals[0])]
            kinds.append("real")
        else:
            pair = [complex(math.nan, math.nan)] * 2
            kinds.append("none")
        previous = [pair[k].real if math.isfinite(pair[k].real) else previous[k] for k in range(2)]
        for k in range(2):
            branches[k]["re"].append(pair[k].real)
            branches[k]["im"].append(pair[k].imag)
    kinds.reverse()
    for b in branches:
        b["re"].reverse()
        b["im"].reverse()
    # the tracked complex root's lowest ℓ and the highest ℓ with real roots bracket the merger
    lowest_complex = min(complex_roots) if complex_roots else None
    last_real = max((float(x) for x, k in zip(xs, kinds) if k == "real" and float(x) < star), default=None)
    merger_values, merger_omega, merger_method = [], [], "no real roots on the grid"
    if last_real is not None and lowest_complex is not None:
        merger_values, merger_omega, merger_method = mergers_of(model, last_real, lowest_complex)
    regions = []
    if merger_values:
        regions.append({"kind": "stable node", "from": LO, "to": merger_values[0]})
        regions.append({"kind": "stable spiral", "from": merger_values[0], "to": star})
    else:
        regions.append({"kind": "stable spiral", "from": LO, "to": star})
    regions.append({"kind": "unstable", "from": star, "to": HI})
    return json_ready({
        "x": xs, "branches": branches, "kinds": kinds, "hopf": [star], "hopf_xi": xi,
        "hopf_transversality": hp.transversality, "merger": merger_values,
        "merger_omega": merger_omega, "merger_method": merger_method,
        "merger_bracket_from_tracking": [last_real, lowest_complex],
        "regions": regions, "ell_c_m": model.ell_c,
        "singular_points": [0.0, _real_range(bound)[0] - SINGULAR_GAP],
    })


def _locus_plot(data, title, thesis_star: float):
    from reports.plotting import root_locus_figure
    clean = dict(data)
    clean["branches"] = [{k: [math.nan if v is None else v for v in b[k]] for k in ("re", "im")}
                         for b in data["branches"]]
    fig = root_locus_figure(clean, "ℓ/ℓc (dimensionless)", "ω̂ = ωτr (dimensionless)",
                            thesis={f"ℓ* ≈ {thesis_star:g} ℓc": thesis_star})
    fig.axes[0].set_title(title, fontsize=9)
    return fig


# ---------------------------------------------------------------------------------------------
# Fig. 3.3b


def fig3_3b_plot(data):
    return _locus_plot(data, f"rod-gravi (3.35): ℓ* = {data['hopf'][0]:.4f} ℓc", 0.895)


@figure("fig3_3b", "Roots of (3.35) against ℓ/ℓc (rod-gravi, Table 3.1, τg = 20 h)",
        lambda d: "Real (solid) and imaginary (dashed) parts of the two rightmost roots of (3.35); regions: "
        "exponential decay (two real roots), damped oscillation, growing oscillation for "
        f"ℓ > ℓ* = {d['hopf'][0]:.4f} ℓc (the thesis prints ℓ* ≈ 0.895 ℓc).",
        fig3_3b_plot,
        method="Hopf point by the engine's tracker in model.hopf_box; the complex root followed from it by "
               "Newton continuation; real roots by sign changes of F on (−1, 0) kept 0.02 from the essential "
               "singularities, Newton-refined; merger as F = F' = 0 on the real axis")
def fig3_3b(quick: bool) -> dict:
    return root_locus(_gravi(), quick)


# ---------------------------------------------------------------------------------------------
# Fig. 3.6a-d


def _register_pg(case: str):
    tau_rp, tau_mp = PG_CASES[case]

    def plot(data):
        return _locus_plot(data, f"rod-pg (3.60), τ̄r = {tau_rp} min, τ̄m = {tau_mp} min: "
                                 f"ℓ* = {data['hopf'][0]:.4f} ℓc", float(PG_PUBLISHED[case]))

    def compute(quick: bool) -> dict:
        return root_locus(_pg(case), quick)

    figure(f"fig3_6{case}", f"Roots of (3.60) against ℓ/ℓc (rod-pg, τ̄r = {tau_rp} min, τ̄m = {tau_mp} min)",
           lambda d: "Real (solid) and imaginary (dashed) parts of the two rightmost roots of (3.60); "
           f"ℓ* = {d['hopf'][0]:.4f} ℓc (the thesis prints ≈ {PG_PUBLISHED[case]} ℓc in Fig. 3.6{case}).", plot,
           method="as Fig. 3.3b, on (3.60)")(compute)
    return compute


fig3_6a, fig3_6b, fig3_6c, fig3_6d = (_register_pg(c) for c in "abcd")


# ---------------------------------------------------------------------------------------------
# Fig. 3.7a-c


def _boundary_curves(model, points: int, failures: list) -> list:
    """The traced Hopf curves in (τg, ℓ/ℓc); scan lines that failed are appended to ``failures``."""
    from continuation.boundaries.scan import stability_boundary
    scan = stability_boundary(model.characteristic(), ("tau_g", 1 * HOUR, 50 * HOUR),
                              ("ell_over_ell_c", 0.3, 0.97), box=model.hopf_box, points=points)
    failures.extend(f"{model.name}: {message}" for message in scan.failures)
    return _distinct_curves(scan, (49 * HOUR, 0.67))


def _curve_json(c) -> dict:
    return {"tau_g_h": (c.x / HOUR).tolist(), "ell_over_ell_c": c.y.tolist(), "xi": c.xi.tolist(),
            "status": list(c.status), "max_residual": float(np.max(c.residual)) if len(c.x) else None}


def _boundary(model, points: int, failures: list) -> list[dict]:
    """The traced curves (τg in hours); scan lines that failed are appended to ``failures``."""
    return [_curve_json(c) for c in _boundary_curves(model, points, failures)]


def _distinct_curves(curves, widths):
    """Drop a curve whose points all lie on an earlier one (the scan can start a curve twice)."""
    kept = []
    for curve in curves:
        pts = np.column_stack([curve.x / widths[0], curve.y / widths[1]])
        duplicate = False
        for other in kept:
            a = np.column_stack([other.x / widths[0], other.y / widths[1]])
            if len(a) < 2 or not len(pts):
                continue
            seg = a[1:] - a[:-1]
            worst = 0.0
            for p in pts:
                t = np.clip(np.einsum("ij,ij->i", p - a[:-1], seg)
                            / np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-300), 0, 1)
                worst = max(worst, float(np.hypot(*(a[:-1] + t[:, None] * seg - p).T).min()))
            duplicate = duplicate or worst < 1e-3
        if not duplicate:
            kept.append(curve)
    return kept


#: τg ranges (h) of the family's curves, and of the scan that starts them (rod-gravi's family
#: crosses at 1.3-8.3 h for ℓ/ℓc 0.3-0.97, rod-pg's at 3.9-5.1 h)
NEAR_ZERO_RANGES_H = {"gravi": ((1.0, 12.0), (2.0, 8.0)), "pg": ((3.6, 6.0), (3.6, 6.0))}


def _near_zero_curves(model, case: str, quick: bool) -> tuple[list, list]:
    """The family's Hopf curves (models.rods.near_zero), turned into (τg, ℓ/ℓc), and where
    they are known to fall short (members unstable above their envelope)."""
    from types import SimpleNamespace
    from models.rods.near_zero import near_zero_boundary
    (lo, hi), (scan_lo, scan_hi) = NEAR_ZERO_RANGES_H[case]
    curves = near_zero_boundary(model.characteristic(), ("ell_over_ell_c", 0.3, 0.97),
                                ("tau_g", lo * HOUR, hi * HOUR), scan=4 if quick else 6,
                                scan_range=(scan_lo * HOUR, scan_hi * HOUR),
                                checks=(3 if case == "gravi" else 0) if quick else 5)
    swapped = [SimpleNamespace(x=c.y, y=c.x, xi=c.xi, kind=c.kind, residual=c.residual,
                               status=c.status) for c in curves]
    return swapped, list(curves.unresolved)


def _takes_over(flutter, ell, env_h) -> dict | None:
    """Where the near-zero boundary τg_nz(ℓ) rises above the flutter curve's τg(ℓ) (below that
    length the family, not flutter, bounds the stable region); None when it does not."""
    for c in flutter:
        order = np.argsort(c.y)
        if np.any(np.diff(c.y[order]) <= 0):
            continue
        flutter_h = np.interp(ell, c.y[order], c.x[order] / HOUR, left=np.nan, right=np.nan)
        gap = env_h - flutter_h
        ok = np.isfinite(gap)
        sign = np.nonzero(ok[:-1] & ok[1:] & (gap[:-1] > 0) & (gap[1:] <= 0))[0]
        if len(sign):
            k = int(sign[0])
            t = gap[k] / (gap[k] - gap[k + 1])
            return {"ell_over_ell_c": float(ell[k] + t * (ell[k + 1] - ell[k])),
                    "tau_g_h": float(env_h[k] + t * (env_h[k + 1] - env_h[k]))}
    return None


def _true_region(model, flutter: list, family: list, quick: bool) -> tuple[list, dict]:
    """The stable region in (τg, ℓ/ℓc) from all the curves and counts
    (continuation.boundaries.stable_region), τg in hours; and the family's curves not
    already among the flutter scan's."""
    from continuation.boundaries.problem import BoundaryProblem
    from continuation.boundaries.scan import covers
    from continuation.boundaries.stable_region import stable_region
    problem = BoundaryProblem(model.characteristic(), x=("tau_g", 1 * HOUR, 50 * HOUR),
                              y=("ell_over_ell_c", 0.3, 0.97))
    own = [c for c in family if not any(covers(d, c, problem) or covers(c, d, problem)
                                        for d in flutter)]
    edges = np.geomspace(1.0, 50.0, (24 if quick else 60) + 1)
    from models.rods.near_zero import unstable_member
    equation = model.characteristic()
    # an unstable member of the family decides a set at small τg without its (costly) count
    region = stable_region(problem, list(flutter) + own, at=np.sqrt(edges[1:] * edges[:-1]) * HOUR,
                           checks=1 if quick else 2,
                           witness=lambda fn: unstable_member(equation, fn),
                           start=(45 * HOUR, 0.35))      # stable, and few roots to count there
    data = region.as_json()
    for key in ("pieces", "unstable_pieces"):          # x: τg in hours, y: ℓ/ℓc
        for piece in data[key]:
            piece["x"] = (np.array(piece["x"]) / HOUR).tolist()
    for row in data["counts"]:
        row["tau_g_h"] = row.pop("x") / HOUR
        row["ell_over_ell_c"] = row.pop("y")
    return own, {k: data[k] for k in ("pieces", "unstable_pieces", "counts", "complete", "certified",
                                      "disagreements", "count_disagreements", "unknown_intervals")}


def boundaries(quick: bool) -> dict:
    """The three boundaries of Fig. 3.7 (τg in hours), the (B.54) check of rod-pg's, and for
    rod-gravi and rod-pg the near-zero family's curves and the true stable region."""
    from types import SimpleNamespace
    from continuation.branches.hopf import hopf_points
    from models.rods.micro import RodMicro, tau_g_star
    from models.rods.separated import tau_g_critical_separated
    points = 30 if quick else 100
    failures = []
    gravi_model = _gravi()
    pg_model = _pg(tau_rp=720.0, tau_mp=720.0, tau_r=720.0, tau_m=720.0)
    near_zero, regions = {}, {}
    gravi_curves = _boundary_curves(gravi_model, points, failures)
    pg_curves = _boundary_curves(pg_model, points, failures)
    from models.rods.near_zero import envelope
    ell = np.linspace(0.3, 0.97, 135)
    for case, model, flutter in (("gravi", gravi_model, gravi_curves), ("pg", pg_model, pg_curves)):
        traced, near_zero[f"{case}_unresolved"] = _near_zero_curves(model, case, quick)
        family, regions[case] = _true_region(model, flutter, traced, quick)
        near_zero[case] = [{k: v for k, v in _curve_json(c).items() if k != "status"} for c in family]
        # the family's boundary: the upper envelope in τg of its members' curves
        swapped = [SimpleNamespace(x=c.y, y=c.x) for c in traced]
        env_h = envelope(swapped, ell) / HOUR
        near_zero[f"{case}_envelope"] = {"ell_over_ell_c": ell.tolist(), "tau_g_h": env_h.tolist()}
        near_zero[f"{case}_takes_over_below"] = _takes_over(flutter, ell, env_h)
    gravi = [_curve_json(c) for c in gravi_curves]
    pg = [_curve_json(c) for c in pg_curves]
    micro = hopf_points(RodMicro().characteristic(), "tau_g", (1 * HOUR, 50 * HOUR))
    micro_h = micro[0].value / HOUR
    # second route for rod-pg: (B.54) at a few ℓ on the traced curve
    checks = []
    for curve in pg:
        ys = np.array(curve["ell_over_ell_c"])
        ts = np.array(curve["tau_g_h"])
        for k in np.linspace(0, len(ys) - 1, 4 if quick else 8).astype(int):
            try:
                sep = tau_g_critical_separated(float(ys[k])) / HOUR
            except _failures():
                continue
            checks.append({"ell_over_ell_c": float(ys[k]), "tau_g_traced_h": float(ts[k]),
                           "tau_g_b54_h": sep})
    diff = max((abs(c["tau_g_traced_h"] - c["tau_g_b54_h"]) for c in checks), default=None)
    red_dot = {"ell_cm": 6.59, "tau_g_h": 20.0, "ell_over_ell_c": 0.0659 / pg_model.ell_c}
    return json_ready({"gravi": gravi, "pg": pg, "micro_tau_g_star_h": micro_h,
                       "micro_closed_form_h": tau_g_star(20.0, 720.0, 720.0) / HOUR,
                       "b54_checks": checks, "b54_max_difference_h": diff, "red_dot": red_dot,
                       "scan_failures": failures, "near_zero": near_zero, "stable_region": regions,
                       "tau_g_range_h": [1.0, 50.0], "ell_range": [0.3, 0.97]})


#: keys of continuation.plotting.OKABE_ITO (blue and green mean stable and unstable there)
COLOURS = {"gravi": "black", "micro": "vermillion", "pg": "purple"}
LABELS = {"gravi": "graviceptive", "micro": "microgravity", "pg": "proprio-graviceptive"}
#: what the thesis prints on these boundaries: ℓ*/ℓc at τg = 20 h (Figs. 3.3b, 3.6a), τg* (3.48)
THESIS_37 = {"gravi": (20.0, 0.895), "pg": (20.0, 0.827), "micro": 3.52}


def _shade_37(ax, data, solid: str) -> None:
    """Unstable (growing oscillation) and stable sides of the solid case's boundary: longer
    rods are unstable (above the curve); in microgravity, faster growth (τg < τg*)."""
    from continuation.plotting import REGION_ALPHA, STABLE, UNSTABLE
    lo, hi = data["ell_range"]
    unstable, stable = UNSTABLE, STABLE
    if solid == "micro":
        t0, t1 = data["tau_g_range_h"]
        ax.axvspan(t0, data["micro_tau_g_star_h"], color=unstable, alpha=REGION_ALPHA, lw=0, label="unstable")
        ax.axvspan(data["micro_tau_g_star_h"], t1, color=stable, alpha=0.5 * REGION_ALPHA, lw=0, label="stable")
        return
    for k, curve in enumerate(data[solid]):
        x = np.asarray(curve["tau_g_h"], dtype=float)
        y = np.asarray(curve["ell_over_ell_c"], dtype=float)
        order = np.argsort(x)
        if len(x) < 2 or np.any(np.diff(x[order]) <= 0):
            continue   # not a graph over τg: no side to shade
        x, y = x[order], y[order]
        ax.fill_between(x, y, hi, color=unstable, alpha=REGION_ALPHA, lw=0, label="unstable" if k == 0 else None)
        ax.fill_between(x, lo, y, color=stable, alpha=0.5 * REGION_ALPHA, lw=0, label="stable" if k == 0 else None)


def _shade_true_region(ax, data, solid: str) -> bool:
    """The stable region from all the curves and counts (flutter and near-zero family), and
    the family's curves; False when the data has none for ``solid``."""
    from continuation.plotting import OKABE_ITO, UNSTABLE, shade_stable_region
    region = (data.get("stable_region") or {}).get(solid)
    if not region:
        return False
    shade_stable_region(ax, region["unstable_pieces"], color=UNSTABLE, label="unstable")
    shade_stable_region(ax, region["pieces"], label="stable (flutter and family)")
    for k, c in enumerate(data["near_zero"][solid]):
        ax.plot(c["tau_g_h"], c["ell_over_ell_c"], ":", color=OKABE_ITO["orange"], lw=1.0,
                label="family members' Hopf curves" if k == 0 else None)
    env = data["near_zero"][f"{solid}_envelope"]
    ax.plot(env["tau_g_h"], env["ell_over_ell_c"], "-", color=OKABE_ITO["orange"], lw=2.0,
            label="near-zero boundary")
    return True


def _fig3_7_plot(data, solid: str):
    import matplotlib.pyplot as plt
    from continuation.plotting import OKABE_ITO, THESIS_MARK, style
    with style():
        fig, ax = plt.subplots(figsize=(5.8, 4.4))
        if not _shade_true_region(ax, data, solid):
            _shade_37(ax, data, solid)
        for case in ("gravi", "micro", "pg"):
            style_ = "-" if case == solid else "--"
            lw = 2.0 if case == solid else 1.2
            colour = OKABE_ITO[COLOURS[case]]
            if case == "micro":
                ax.axvline(data["micro_tau_g_star_h"], color=colour, ls=style_, lw=lw,
                           label=f"{LABELS[case]} (τg* = {data['micro_tau_g_star_h']:.2f} h)")
                continue
            for k, curve in enumerate(data[case]):
                ax.plot(curve["tau_g_h"], curve["ell_over_ell_c"], style_, color=colour, lw=lw,
                        label=LABELS[case] if k == 0 else None)
        thesis = THESIS_37[solid]
        if solid == "micro":
            ax.plot([thesis], [data["ell_range"][0] + 0.02], label=f"thesis: τg* ≈ {thesis} h", **THESIS_MARK)
        else:
            ax.plot([thesis[0]], [thesis[1]], label=f"thesis: ℓ* ≈ {thesis[1]} ℓc at {thesis[0]:.0f} h",
                    **THESIS_MARK)
        if solid == "pg":
            dot = data["red_dot"]
            ax.plot([dot["tau_g_h"]], [dot["ell_over_ell_c"]], "o", color=OKABE_ITO["vermillion"], ms=6,
                    label=f"ℓ = {dot['ell_cm']} cm, τg = {dot['tau_g_h']:.0f} h (Fig. 3.5)")
        ax.set_xlim(*data["tau_g_range_h"])
        ax.set_ylim(*data["ell_range"])
        ax.set_xlabel("τg (h)")
        ax.set_ylabel("ℓ/ℓc (dimensionless)")
        ax.legend(fontsize=7, loc="lower right")
        fig.tight_layout()
    return fig


def _region_sentence(d, solid: str) -> str:
    """What the shading of panels (a) and (c) is, from the data."""
    region = (d.get("stable_region") or {}).get(solid)
    if not region:
        return (f"shaded: the unstable (green) and stable (blue) sides of the {LABELS[solid]} "
                "case's boundary")
    counted = sum(1 for c in region["counts"] if "unstable_roots" in c)
    witnessed = sum(1 for c in region["counts"] if "unstable_root" in c)
    over = (d.get("near_zero") or {}).get(f"{solid}_takes_over_below")
    text = ("shaded: the true stable (blue) and unstable (green) regions of the "
            f"{LABELS[solid]} case, from all its curves — the Hopf curve of the thesis' flutter "
            "pair and the near-zero boundary (orange: the upper envelope of the Hopf curves of "
            f"the root family at {'ω̂ = 0' if solid == 'gravi' else 'the zeros of a(ω̂)'}, "
            "dotted) — and root counts between them "
            f"({counted} counts, {witnessed} sets decided by an unstable family member found)")
    if over:
        text += (f"; below ℓ ≈ {over['ell_over_ell_c']:.2f} ℓc (τg ≈ {over['tau_g_h']:.1f} h) the "
                 "family, not flutter, bounds the stable region")
    else:
        text += "; the near-zero boundary lies where flutter is already unstable"
    if not region["complete"]:
        text += "; the region is incomplete: " + "; ".join(region["disagreements"][:2])
    unresolved = (d.get("near_zero") or {}).get(f"{solid}_unresolved")
    if unresolved:
        text += ("; the near-zero boundary falls short where " + "; ".join(unresolved[:2]))
    return text


def _caption_37(solid: str):
    def caption(d):
        shading = (_region_sentence(d, solid) if solid != "micro" else
                   "shaded: the unstable (green) and stable (blue) sides of τg*")
        return ("Stability boundaries in (τg, ℓ/ℓc): graviceptive, microgravity (the vertical line "
                f"τg* = {d['micro_tau_g_star_h']:.2f} h), proprio-graviceptive (τ̄m = τ̄r = τm = τr = 12 min); "
                f"the {LABELS[solid]} case solid, the others dashed; {shading}; "
                f"diamond: the value the thesis prints. The dot: ℓ = {d['red_dot']['ell_cm']} cm, τg = {d['red_dot']['tau_g_h']:.0f} h "
                f"(ℓ/ℓc = {d['red_dot']['ell_over_ell_c']:.3f}), the run of Fig. 3.5."
                + (f" {len(d['scan_failures'])} scan line(s) failed, so a curve may be missing (full "
                   "messages in the data): " + "; ".join(m if len(m) <= 140 else m[:139] + "…"
                                                         for m in d["scan_failures"])
                   if d.get("scan_failures") else ""))
    return caption
_METHOD_37 = ("continuation.boundaries.scan.stability_boundary in (τg, ℓ/ℓc) with box = model.hopf_box; microgravity "
              "τg* by the tracker on (3.47) with (3.48) as second route; rod-pg checked against (B.54). "
              "At small τg a second root family, accumulating at the essential singularity of the "
              "Airy determinant (ω̂ = 0 for rod-gravi, the zeros of a(ω̂) for rod-pg), turns unstable "
              "before the flutter pair (ours, not the thesis'): its members' Hopf curves are traced "
              "by models.rods.near_zero.near_zero_boundary, and the near-zero boundary is their "
              "upper envelope in τg. The near-zero boundary is traced by continuation; it is "
              "checked by shooting and the time stepper "
              "(tests/models/test_rod_near_zero_boundary.py). The regions of panels (a) and (c) "
              "come from continuation.boundaries.stable_region: the curves cut each line τg = const "
              "into intervals, one count (continuation.certificates.certify, as motility check) and "
              "the crossing directions decide them, and every interval called stable has a count "
              "of its own; an unstable member of the family found in its window decides a set at "
              "small τg without a count. What is proven: where the counts' evidence says so "
              "(models.rods.proofs; certified with --exact), no root lies in the square about ω̂ = 0 "
              "left out of the contour (Volterra and Liouville–Green bounds on the reduced "
              "determinant) and none beyond the radius (a ball enclosure of the Airy determinant), "
              "so the count is complete; at small τg the family's members between the notch and "
              "the flutter pair (thousands at τg = 2 h) are counted by following D along the "
              "imaginary axis in closed form (models.rods.family_axis); where the family grazes "
              "the axis (ℓ = 6 cm at τg = 1 h, members within ~1e-14 of it) the count is a stated "
              "lower bound. The curves themselves are computed, not proven.")


@functools.lru_cache(maxsize=2)
def _boundaries_once(quick: bool) -> str:
    """:func:`boundaries` as JSON text, computed once per mode in a process: the three panels
    of Fig. 3.7 draw the same data (the build hands them to one worker, ``shares``)."""
    return json.dumps(boundaries(quick))


def _register_37(panel: str, solid: str):
    def compute(quick: bool) -> dict:
        return json.loads(_boundaries_once(quick))    # a fresh copy for each panel

    figure(f"fig3_7{panel}", f"Stability boundaries in (τg, ℓ/ℓc), {LABELS[solid]} case solid",
           _caption_37(solid), lambda data: _fig3_7_plot(data, solid),
           method=_METHOD_37, shares="fig3_7 boundaries")(compute)
    return compute


fig3_7a, fig3_7b, fig3_7c = (_register_37(p, s) for p, s in (("a", "gravi"), ("b", "micro"), ("c", "pg")))


# ---------------------------------------------------------------------------------------------
# values


def _shooting_confirmed_critical(model, coefficients) -> tuple[float, str]:
    """ℓ*/ℓc by the local root-following solver, its root confirmed by shooting (continuation.roots.shooting)."""
    from continuation.roots.shooting import confirm_root, shooting_characteristic
    from models.rods.critical import critical_point
    bound = model.characteristic().bind()
    hp = critical_point(bound, "ell_over_ell_c", (0.7, 0.95), 0.6j)
    here = bound.with_param("ell_over_ell_c", hp.value)

    def coeff(w):
        return coefficients(w, *here.args)[:3]
    shooting = shooting_characteristic(coeff, lambda w: (1.0, 0.0), lambda w: (coeff(w)[1], coeff(w)[0]))
    root = confirm_root(shooting, 1j * hp.omega, rtol=1e-8)
    return hp.value, (f"root followed from 0.6i by Newton continuation, Hopf by Newton on Re/Im Δ(iξ) "
                      f"(models.rods.critical); the Hopf root iξ confirmed by shooting (|Δω| = "
                      f"{abs(root - 1j * hp.omega):.1e})")


_ENGINE = "continuation.branches.hopf.hopf_points in ℓ/ℓc (box = model.hopf_box), refined in mpmath"


@value("ell_star_gravi", "rod-gravi critical length ℓ*/ℓc (Table 3.1, τg = 20 h)", "0.895", "",
       "Fig. 3.3b, Section 3.3.1",
       headline="ℓ*/ℓc, rod-gravi", figure="fig3_3b")
def ell_star_gravi(quick: bool) -> Computed:
    from models.rods import gravi
    model = _gravi()
    second, method = _shooting_confirmed_critical(model, gravi.coefficients)
    return Computed(hopf_of(model).value, _ENGINE, second, method)


@value("ell_star_gravi_cm", "rod-gravi critical length ℓ*", "7.1", "cm", "Section 3.3.1", scale=0.01,
       headline="ℓ*, rod-gravi", figure="fig3_3b")
def ell_star_gravi_cm(quick: bool) -> Computed:
    from models.rods import gravi
    model = _gravi()
    second, method = _shooting_confirmed_critical(model, gravi.coefficients)
    return Computed(hopf_of(model).value * model.ell_c, _ENGINE + " × ℓc (3.36)", second * model.ell_c,
                    method + " × ℓc")


def _register_pg_value(case: str):
    tau_rp, tau_mp = PG_CASES[case]

    def compute(quick: bool) -> Computed:
        from models.rods import pg
        model = _pg(case)
        if case == "a":
            second = pg_a_separated_critical()
            method = "separated variables: τg*(ℓ) of (B.54) = 20 h solved for ℓ by Brent's method"
        else:
            second, method = _shooting_confirmed_critical(model, pg.coefficients)
        return Computed(pg_hopf(case).value, _ENGINE, second, method)

    value(f"ell_star_pg_{case}", f"rod-pg critical length ℓ*/ℓc, τ̄r = {tau_rp} min, τ̄m = {tau_mp} min",
          PG_PUBLISHED[case], "", f"Fig. 3.6{case}",
          headline=f"ℓ*/ℓc, rod-pg, (τ̄r, τ̄m) = ({tau_rp}, {tau_mp}) min", figure=f"fig3_6{case}",
          shares=PG_A_CRITICAL if case == "a" else "")(compute)
    return compute


ell_star_pg_a, ell_star_pg_b, ell_star_pg_c, ell_star_pg_d = (_register_pg_value(c) for c in "abcd")


@value("ell_star_pg_cm", "rod-pg critical length ℓ* (τ̄r = τ̄m = 12 min, τg = 20 h)", "6.56", "cm",
       "Fig. 3.5 caption", scale=0.01, headline="ℓ*, rod-pg (12, 12) min", figure="fig3_7c",
       shares=PG_A_CRITICAL)
def ell_star_pg_cm(quick: bool) -> Computed:
    model = _pg("a")
    return Computed(pg_hopf("a").value * model.ell_c, _ENGINE + " × ℓc (3.36)",
                    pg_a_separated_critical() * model.ell_c, "(B.54) solved for ℓ, × ℓc")


@value("flutter_period", "rod-gravi flutter period: limit cycle of the planar rod at ℓ = 0.91 ℓc", "88", "min",
       "Section 3.3.1: '≈ 88 min, for a full cycle', Fig. 3.3c", scale=MINUTE,
       headline="flutter period, rod-gravi at 0.91 ℓc", figure="fig3_3c", shares="planar run")
def flutter_period_value(quick: bool) -> Computed:
    from reports.builders.rod_dynamics import planar_run
    run = planar_run(quick)
    if run.analysis.verdict != "limit_cycle":
        from continuation.errors import NumericalFailure
        raise NumericalFailure(f"planar rod at ℓ = 0.91 ℓc: no settled limit cycle ({run.analysis.verdict}: "
                               f"{run.analysis.message})")
    return Computed(run.analysis.period, "period of the settled limit cycle of the nonlinear planar rod "
                    "(3.22)-(3.24) (Chebyshev collocation + DP5 DDE stepper, as Fig. 3.3c)",
                    flutter_period(_gravi()), "2π/ξ of the flutter pair ±iξ at ℓ* (linear onset, (3.35))")


@value("alpha0", "Greenhill's self-buckling constant α0", "7.837", "", "(3.36)", headline="α0, Greenhill's constant",
       figure="fig3_3b")
def alpha0_value(quick: bool) -> Computed:
    from models.rods.greenhill import alpha0, alpha0_shooting
    return Computed(alpha0(), "(9/4) j²_{−1/3,1} (first zero of J_{−1/3}, mpmath-polished)",
                    alpha0_shooting(), "shooting on θ'' + α(1 − s)θ = 0, θ(0) = θ'(1) = 0, Brent on θ'(1)")
