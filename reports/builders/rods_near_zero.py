"""The rods' near-zero root family: its roots in the ω̂-plane and the asymptotic law of its tail.

The Airy determinant (3.35) has an essential singularity at ω̂ = 0 (:mod:`models.rods.near_zero`);
roots accumulate there, and at small growth times the top members of that family are unstable
while the flutter pair is stable.  Panel (a): the family of rod-gravi at ℓ = 0.5 ℓc and a few
τg, found by the box search in the family's window (extended down towards ω̂ = 0), with the law
of :func:`models.rods.near_zero.gravi_family_law` drawn over them — its curve
Re ω̂ = (Im ω̂)² (2 − L/κ) and its members' positions Im ω̂_n ≈ K/(2π n τ1).  Panel (b): how
well the law holds, Re ω̂/(Im ω̂)² of each root against 2 − L/κ.  The stability region this
family bounds is drawn in Figs. 3.7a and 3.7c (:mod:`reports.builders.rods_linear`).
"""
from __future__ import annotations

import math

import numpy as np

from reports.builders.chapter1 import json_ready
from reports.registry import figure

HOUR = 3600.0
FAMILY_ELL = 0.5
FAMILY_TAU_G_H = (1.0, 2.0, 3.0)


def _case(tau_g_h: float, floor: float) -> dict:
    """Roots in the family window of (3.35) at ℓ = FAMILY_ELL ℓc, τg, down to Im ω̂ = floor,
    and the law's curve and members there."""
    from continuation.roots.box import roots_in_box
    from models.rods.gravi import RodGravi
    from models.rods.near_zero import family_window, gravi_family_law
    equation = RodGravi().characteristic()
    fn = equation.bind(ell_over_ell_c=FAMILY_ELL, tau_g=tau_g_h * HOUR)
    re0, re1, _, im1 = family_window(equation, fn)
    box = (re0, re1, floor, im1)
    roots = [r.omega for r in roots_in_box(fn, box).roots]
    law = gravi_family_law(fn)
    kappa, y = law["kappa"], law["y"]
    tau1 = fn.values["tau_r"] / fn.values["tau_m"]

    def law_re(im):
        return im ** 2 * (2 - (3 * np.log(kappa / im) - math.log(y)) / kappa)
    im = np.geomspace(floor, im1, 200)
    # members' positions Im ω̂_n ≈ K/(2π n τ1), those inside the box
    n_first = max(1, math.ceil(law["K"] / (2 * math.pi * tau1 * im1)))
    n_last = math.floor(law["K"] / (2 * math.pi * tau1 * floor))
    members_im = np.array([law["K"] / (2 * math.pi * n * tau1) for n in range(n_first, n_last + 1)])
    return {"tau_g_h": tau_g_h, "box": list(box), "re": [w.real for w in roots],
            "im": [w.imag for w in roots], "law_im": im.tolist(), "law_re": law_re(im).tolist(),
            "members_im": members_im.tolist(), "members_re": law_re(members_im).tolist(),
            "im_star": law["im_star"], "kappa": kappa,
            "ratio": [w.real / w.imag ** 2 for w in roots],
            "ratio_law": [2 - (3 * math.log(kappa / w.imag) - math.log(y)) / kappa for w in roots],
            "members_between": law["members_between"](floor, im1), "found": len(roots)}


def near_zero(quick: bool) -> dict:
    floor = 0.08 if quick else 0.04
    return json_ready({"ell_over_ell_c": FAMILY_ELL, "im_floor": floor,
                       "cases": [_case(t, floor) for t in FAMILY_TAU_G_H]})


def near_zero_plot(data):
    import matplotlib.pyplot as plt
    from continuation.plotting import SERIES, style
    with style():
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(10.5, 4.2))
        star_labelled = False
        for k, case in enumerate(data["cases"]):
            colour = SERIES[k % len(SERIES)]
            ax.plot(case["re"], case["im"], "o", ms=3.5, color=colour,
                    label=f"τg = {case['tau_g_h']:g} h: {case['found']} roots")
            ax.plot(case["law_re"], case["law_im"], "-", lw=0.9, color=colour)
            ax.plot(case["members_re"], case["members_im"], "o", ms=6, mfc="none", mew=0.8,
                    color=colour, label="law: members" if k == 0 else None)
            if case["law_im"][0] <= case["im_star"] <= case["law_im"][-1]:
                ax.axhline(case["im_star"], color=colour, ls=":", lw=0.8,
                           label=None if star_labelled else "law: Im ω̂* (unstable above)")
                star_labelled = True
            bx.semilogx(case["im"], case["ratio"], "o", ms=3.5, color=colour,
                        label=f"τg = {case['tau_g_h']:g} h")
            order = np.argsort(case["im"])
            bx.semilogx(np.array(case["im"])[order], np.array(case["ratio_law"])[order], "-",
                        lw=0.9, color=colour)
        ax.axvline(0.0, color="k", lw=0.6)
        ax.set_xlabel("Re ω̂ (dimensionless)")
        ax.set_ylabel("Im ω̂ (dimensionless)")
        ax.set_title(f"(a) rod-gravi roots near ω̂ = 0, ℓ = {data['ell_over_ell_c']} ℓc "
                     "(lines: asymptotic law)")
        ax.legend(fontsize=7, loc="upper left")
        from matplotlib.ticker import NullFormatter
        bx.xaxis.set_minor_formatter(NullFormatter())     # decade labels only: no overlaps
        bx.axhline(0.0, color="k", lw=0.6)
        bx.set_xlabel("Im ω̂ (dimensionless)")
        bx.set_ylabel("Re ω̂ / (Im ω̂)² (dimensionless)")
        bx.set_title("(b) roots (dots) against the law 2 − L/κ (lines)")
        bx.legend(fontsize=7, loc="lower left")
        fig.tight_layout()
    return fig


def _caption(d) -> str:
    counts = ", ".join(f"{c['found']} at {c['tau_g_h']:g} h" for c in d["cases"])
    return ("(a) Roots of (3.35) at ℓ = 0.5 ℓc accumulating at the essential singularity ω̂ = 0, "
            f"found in the family's window down to Im ω̂ = {d['im_floor']:g} ({counts}), with the "
            "asymptotic law of the family drawn over them: its curve Re ω̂ = (Im ω̂)² (2 − L/κ), "
            "L = 3 ln(κ/Im ω̂) − ln y, κ = β (ℓ/r) τr/τg (lines), its members' positions "
            "Im ω̂_n ≈ K/(2π n τ1) (rings) and the height Im ω̂* above which members are "
            "unstable (dotted); (b) Re ω̂/(Im ω̂)² of each root against the law: the tail follows "
            "it, the top members (the ones that cross Re ω̂ = 0 and bound the stable region of "
            "Figs. 3.7a, 3.7c) depart from it.")


figure("rods_near_zero", "The rods' near-zero root family and its asymptotic law", _caption,
       near_zero_plot,
       method=("Roots by continuation.roots.box.roots_in_box in models.rods.near_zero.family_window "
               "(its lower edge moved down to the floor given), each confirmed in mpmath; the law "
               "by models.rods.near_zero.gravi_family_law (an estimate, not a bound).  The family's "
               "boundary and the true stability region are in Figs. 3.7a and 3.7c.  The roots "
               "drawn are those of the window; the proven counts of the whole family (motility "
               "check --exact: 288 unstable roots at τg = 2 h, 32 at 3 h for ℓ = 6 cm) follow D "
               "along the imaginary axis (models.rods.family_axis); at 1 h the family grazes the "
               "axis and the count is a stated lower bound."),
       chapter=3)(near_zero)
