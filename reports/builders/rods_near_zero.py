"""The rods' near-zero root family and Fig. 3.7 redrawn with the true stability region.

The Airy determinants (3.35), (3.60) have essential singularities where b/a is infinite
(:mod:`models.rods.near_zero`); roots accumulate there, and at small growth times the top
members of that family are unstable while the flutter pair is stable.  Panel (a): the family
of rod-gravi in the ω̂-plane at a few τg, with the asymptotic law of its tail.  Panels (b), (c):
Figs. 3.7a and 3.7c with the flutter (Hopf) curve, the family's boundary (the upper envelope
of its members' Hopf curves, traced by pseudo-arclength) and the region where both are
stable shaded.
"""
from __future__ import annotations

import math

import numpy as np

from reports.builders.chapter1 import json_ready
from reports.registry import figure

HOUR = 3600.0
ELL_RANGE = (0.3, 0.97)
TAU_G_RANGE_H = (1.0, 50.0)
FAMILY_ELL = 0.5
FAMILY_TAU_G_H = (1.0, 2.0, 3.0)


def _family(quick: bool) -> dict:
    """Roots of (3.35) at ℓ = 0.5 ℓc in the upper half-plane below the flutter pair, and the
    asymptotic law Re ω̂ ≈ (Im ω̂)² (2 − L/κ), L = 3 ln(κ/Im ω̂) − ln y, κ = β (ℓ/r) τr/τg."""
    from continuation.roots.box import roots_in_box
    from models.rods.gravi import RodGravi
    from models.rods.greenhill import alpha0
    floor = 0.08 if quick else 0.04
    out = []
    for tau_g_h in FAMILY_TAU_G_H:
        model = RodGravi(ell_over_ell_c=FAMILY_ELL, tau_g=tau_g_h * HOUR)
        fn = model.characteristic().bind()
        roots = [r.omega for r in roots_in_box(fn, (-0.2, 0.35, floor, 0.7)).roots]
        p = fn.values
        kappa = p["beta"] * (FAMILY_ELL * model.ell_c / p["r"]) * p["tau_r"] / p["tau_g"]
        y = alpha0() * FAMILY_ELL ** 3
        im = np.geomspace(floor, 0.7, 200)
        law = im ** 2 * (2 - (3 * np.log(kappa / im) - math.log(y)) / kappa)
        out.append({"tau_g_h": tau_g_h, "re": [w.real for w in roots], "im": [w.imag for w in roots],
                    "law_im": im.tolist(), "law_re": law.tolist(), "kappa": kappa})
    return {"ell_over_ell_c": FAMILY_ELL, "im_floor": floor, "cases": out}


def _region(model, quick: bool, family_tau_range_h, scan_range_h, checks: int) -> dict:
    """Flutter and family curves of ``model`` in (τg, ℓ/ℓc) and the family's envelope."""
    from continuation.boundaries.scan import stability_boundary
    from models.rods.near_zero import curve_kind, envelope, near_zero_boundary
    equation = model.characteristic()
    points = 30 if quick else 80
    hopf = stability_boundary(equation, ("tau_g", TAU_G_RANGE_H[0] * HOUR, TAU_G_RANGE_H[1] * HOUR),
                              ("ell_over_ell_c",) + ELL_RANGE, box=model.hopf_box, points=points)
    flutter = [c for c in hopf if curve_kind(model, equation, c) == "flutter"]
    family = near_zero_boundary(equation, ("ell_over_ell_c",) + ELL_RANGE,
                                ("tau_g", family_tau_range_h[0] * HOUR, family_tau_range_h[1] * HOUR),
                                scan=4 if quick else 6,
                                scan_range=(scan_range_h[0] * HOUR, scan_range_h[1] * HOUR),
                                checks=checks)
    ell = np.linspace(*ELL_RANGE, 60 if quick else 150)
    return {"flutter": [{"tau_g_h": (c.x / HOUR).tolist(), "ell_over_ell_c": c.y.tolist(),
                         "xi": c.xi.tolist()} for c in flutter],
            "family": [{"tau_g_h": (c.y / HOUR).tolist(), "ell_over_ell_c": c.x.tolist(),
                        "xi": c.xi.tolist(), "status": list(c.status)} for c in family],
            "envelope": {"ell_over_ell_c": ell.tolist(),
                         "tau_g_h": (envelope(family, ell) / HOUR).tolist()}}


def near_zero(quick: bool) -> dict:
    from models.rods.gravi import RodGravi
    from models.rods.pg import RodPG
    return json_ready({"family": _family(quick),
                       "gravi": _region(RodGravi(), quick, (1.0, 12.0), (2.0, 8.0), 3 if quick else 5),
                       "pg": _region(RodPG(), quick, (3.6, 6.0), (3.6, 6.0), 0 if quick else 5),
                       "tau_g_range_h": list(TAU_G_RANGE_H), "ell_range": list(ELL_RANGE)})


def _flutter_ell(curves, tau_h):
    """ℓ*/ℓc of the flutter curves at each τg (unstable above), NaN without a curve.  Beyond
    a curve's ends its end value holds: a curve that leaves through the bottom edge at small
    τg has ℓ* below the box there (all of it unstable)."""
    out = np.full(len(tau_h), np.nan)
    for c in curves:
        t, e = np.array(c["tau_g_h"]), np.array(c["ell_over_ell_c"])
        order = np.argsort(t)
        out = np.fmin(out, np.interp(tau_h, t[order], e[order]))
    return out


def _region_panel(ax, data, title):
    tau = np.geomspace(*data["tau_g_range_h"], 300)
    ell = np.linspace(*data["ell_range"], 200)
    T, L = np.meshgrid(tau, ell)
    star = _flutter_ell(data["flutter"], tau)
    star = np.where(np.isnan(star), data["ell_range"][1] + 1.0, star)   # no flutter curve: stable
    env = data["envelope"]
    nz = np.interp(ell, env["ell_over_ell_c"], np.nan_to_num(np.array(env["tau_g_h"], dtype=float),
                                                             nan=0.0))
    stable = (L < star[None, :]) & (T > nz[:, None])
    ax.contourf(T, L, stable.astype(float), levels=[0.5, 1.5], colors=["#c8ecc0"])
    for k, c in enumerate(data["flutter"]):
        ax.plot(c["tau_g_h"], c["ell_over_ell_c"], "-", color="C0", lw=1.8,
                label="flutter (Hopf)" if k == 0 else None)
    for k, c in enumerate(data["family"]):
        ax.plot(c["tau_g_h"], c["ell_over_ell_c"], ":", color="C3", lw=0.9,
                label="family members' Hopf curves" if k == 0 else None)
    ax.plot(env["tau_g_h"], env["ell_over_ell_c"], "-", color="C3", lw=1.8, label="near-zero boundary")
    ax.set_xscale("log")
    ax.set_xlim(*data["tau_g_range_h"])
    ax.set_ylim(*data["ell_range"])
    ax.set_xlabel("τg (h)")
    ax.set_ylabel("ℓ/ℓc")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=6, loc="lower right")


def near_zero_plot(data):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(13.5, 4.2))
    ax = axes[0]
    fam = data["family"]
    for k, case in enumerate(fam["cases"]):
        colour = f"C{k}"
        ax.plot(case["re"], case["im"], "o", ms=3, color=colour, label=f"τg = {case['tau_g_h']:g} h")
        ax.plot(case["law_re"], case["law_im"], "-", lw=0.8, color=colour)
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set_xlim(-0.2, 0.35)
    ax.set_ylim(0.0, 0.7)
    ax.set_xlabel("Re ω̂")
    ax.set_ylabel("Im ω̂")
    ax.set_title(f"(a) rod-gravi roots near ω̂ = 0, ℓ = {fam['ell_over_ell_c']} ℓc "
                 "(lines: asymptotic law)", fontsize=9)
    ax.legend(fontsize=7)
    for ax, case, title in ((axes[1], "gravi", "(b) Fig. 3.7a, graviceptive: true stable region"),
                            (axes[2], "pg", "(c) Fig. 3.7c, proprio-graviceptive: true stable region")):
        _region_panel(ax, {**data[case], "tau_g_range_h": data["tau_g_range_h"],
                           "ell_range": data["ell_range"]}, title)
    fig.tight_layout()
    return fig


figure("rods_near_zero", "The rods' near-zero root family and the true stability region of Fig. 3.7",
       "(a) Roots of (3.35) at ℓ = 0.5 ℓc accumulating at ω̂ = 0 for τg = 1, 2, 3 h, with the "
       "asymptotic law of the family's tail; (b), (c) Figs. 3.7a and 3.7c with the flutter curve "
       "(blue), the family's boundary (red: upper envelope of its members' Hopf curves) and the "
       "region where the straight shoot is stable shaded (below the flutter curve and right of "
       "the family's boundary).  Graviceptive: below τg ≈ 4.5 h the family, not flutter, bounds "
       "the region; proprio-graviceptive: the family's boundary (3.8-4.4 h) lies where flutter "
       "is already unstable, so the region is the thesis' one.",
       near_zero_plot,
       method=("Roots by continuation.roots.box.roots_in_box; flutter curves by "
               "continuation.boundaries.scan.stability_boundary (box = model.hopf_box), the family's "
               "curves by models.rods.near_zero.near_zero_boundary (the engine's pseudo-arclength "
               "tracer from a scan of the family's window; the envelope checked at 5 lengths, 2 % above "
               "it no member unstable — quick build: 3 for rod-gravi, none for rod-pg), confirmed "
               "by complex shooting and the planar stepper in the tests.  For rod-pg the family accumulates at the zeros of "
               "a(ω̂), the microgravity equation (3.47), not at 0.  Not proven: the counts that "
               "decide stability exclude a notch about each singular point (certified: false), "
               "and the region assumes no further root family crosses."), chapter=3)(near_zero)
