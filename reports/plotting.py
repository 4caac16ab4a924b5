"""Shared plotting for root-locus figures of the thesis' kind (Figs. 3.1b, 3.3b, 3.4, 3.6).

Colours come from :mod:`continuation.plotting`, the project's one palette."""
from __future__ import annotations

def two_rightmost_branches(fns, box) -> list[dict]:
    """Re and Im of the two rightmost roots (Im ≥ 0) of each characteristic function in ``fns``:
    a real pair, or a complex root and its conjugate (the curves of Figs. 3.1b, 3.4)."""
    from continuation.roots.box import roots_in_box
    branches = [{"re": [], "im": []}, {"re": [], "im": []}]
    for fn in fns:
        roots = sorted((r.omega for r in roots_in_box(fn, box).roots if r.omega.imag >= -1e-12),
                       key=lambda w: -w.real)
        pair = [complex(w.real, abs(w.imag)) for w in roots[:2]]
        if len(pair) == 1 or abs(pair[0].imag) > 1e-9:   # complex pair: the conjugate is root 2
            pair = [pair[0], pair[0].conjugate()]
        for k in range(2):
            branches[k]["re"].append(pair[k].real)
            branches[k]["im"].append(pair[k].imag)
    return branches


def root_locus_figure(data: dict, xlabel: str, ylabel: str = "ω̂ (dimensionless)", *,
                      thesis: dict | None = None):
    """Re (solid) and Im (dashed) of the rightmost roots against a parameter, with the three
    regions between the merger and Hopf points shaded in the project's palette
    (:data:`continuation.plotting.REGIME_COLOURS`) and the values the thesis prints marked.

    ``thesis`` maps a label to the parameter value the thesis prints (a hollow diamond on the
    Re ω̂ = 0 axis)."""
    import matplotlib.pyplot as plt
    from continuation.plotting import SERIES, mark_thesis_value, shade_regions, style
    with style():
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        x = data["x"]
        shade_regions(ax, data.get("regions", []))
        for k, branch in enumerate(data["branches"]):
            ax.plot(x, branch["re"], "-", color=SERIES[k], lw=1.6, label=f"Re ω̂ (root {k + 1})")
            ax.plot(x, branch["im"], "--", color=SERIES[k], lw=1.2, label=f"Im ω̂ (root {k + 1})")
        ax.axhline(0, color="k", lw=0.6)
        for key, style_ in (("hopf", ":"), ("merger", "-.")):
            for v in data.get(key, []):
                ax.axvline(v, color="k", ls=style_, lw=0.8)
        for label, value in (thesis or {}).items():
            mark_thesis_value(ax, value, 0.0, label=f"thesis: {label}")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_xlim(min(x), max(x))
        ax.legend(fontsize=7, loc="best")
        fig.tight_layout()
    return fig


def regions_from_events(lo: float, hi: float, merger: list[float], hopf: list[float], *, reverse=False):
    """The three regions of the thesis' root-locus figures from the event values.

    ``reverse`` for parameters along which stability is lost as the parameter decreases
    (τg in Fig. 3.4)."""
    if not merger or not hopf:
        return []
    m, h = merger[0], hopf[0]
    if not reverse:
        return [{"kind": "stable node", "from": lo, "to": m}, {"kind": "stable spiral", "from": m, "to": h},
                {"kind": "unstable", "from": h, "to": hi}]
    return [{"kind": "unstable", "from": lo, "to": h}, {"kind": "stable spiral", "from": h, "to": m},
            {"kind": "stable node", "from": m, "to": hi}]
