"""Figs. 1.3, 1.5, 1.6, 1.8, 1.9, 1.10 and the numbers of chapter 1 (thesis sections 1.3-1.5).

The figure data come from :mod:`models.crawler.figures`; each builder adds its second route
(the same quantity by an independent computation) and records the largest disagreement in the
data, so the report shows it next to the picture.
"""
from __future__ import annotations

import math

import numpy as np

from continuation.plotting import OKABE_ITO, SERIES
from reports.registry import Computed, figure, value

FIGSIZE = (6.4, 4.0)
WIDE = (8.0, 3.6)


# -- JSON ---------------------------------------------------------------------------------
def json_ready(obj):
    """numpy arrays → lists, complex → {"re", "im"} lists, dict keys → str, inf/nan → None."""
    if isinstance(obj, dict):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, np.ndarray):
        if np.iscomplexobj(obj):
            return {"re": json_ready(obj.real), "im": json_ready(obj.imag)}
        return json_ready(obj.tolist())
    if isinstance(obj, (complex, np.complexfloating)):
        return {"re": json_ready(float(obj.real)), "im": json_ready(float(obj.imag))}
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _finish(fig):
    fig.tight_layout()
    return fig


# -- Fig. 1.3 -----------------------------------------------------------------------------
def fig1_3_plot(data):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=WIDE, sharey=False)
    for ax, key, label in ((axes[0], "smooth", "(a) smooth wave (1.16)"),
                           (axes[1], "square", "(b) square wave (1.22)")):
        for k, (p, curves) in enumerate(data[key].items()):
            ax.plot(data["t"], curves["closed"], "-", color=f"C{k}", lw=1.4, label=f"p = {float(p):g}")
            ax.plot(data["t_numerical"], curves["numerical"], "o", color=f"C{k}", ms=3.5, mfc="none")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("t (dimensionless, L/c = 2/3)")
        ax.set_ylabel("s0(t) (dimensionless, L = 1)")
    axes[0].legend(fontsize=7, title="lines: closed form, o: (1.11)", title_fontsize=6)
    return _finish(fig)


@figure("fig1_3", "Left-end position s0(t) for smooth and square stretching waves",
        "s0(t) for (a) the smooth wave (1.16), ε0 = 0.6, L = 1, c = 1.5 and (b) the square wave (1.22), "
        "δ = 0.6, L = 1, ξ = 0.5, c = 1.5, for p = 0, 0.5, 1, 2, 5: prograde motion for p < 1, none at "
        "p = 1, retrograde for p > 1. (The caption's 'T = 0.5' is read as ξ = 0.5.)", fig1_3_plot,
        method="lines: closed forms (1.20)-(1.21) (drift by the periodic trapezoidal rule in S) and (1.29); "
               "markers (second route): Gauss–Legendre quadrature of (1.11) in S on panels split at the "
               "strain's jumps, adaptive quadrature in t split at the switching times")
def fig1_3(quick: bool) -> dict:
    from models.crawler.figures import figure_data_1_3
    data = figure_data_1_3(quick=quick)
    idx = np.searchsorted(data["t"], data["t_numerical"])
    err = max(float(np.max(np.abs(c["closed"][idx] - c["numerical"])))
              for key in ("smooth", "square") for c in data[key].values())
    data["second_route_max_difference"] = err
    return json_ready(data)


# -- Fig. 1.5 -----------------------------------------------------------------------------
def _gait_from_definition(N, p, w, T=1.0, ell=1.0):
    """The optimal gait with V (1.48) by complex-step differentiation of (1.36) and G (1.65)
    assembled from the dissipation (A.55)-(A.60): the second route to the closed forms."""
    from models.crawler.gaits import optimal_gait
    from models.crawler.matrices import G_from_definition, V_from_definition
    return optimal_gait(V_from_definition(N, p, ell), B=G_from_definition(N, w, ell), T=T)


def fig1_5_plot(data):
    import matplotlib.pyplot as plt
    n = data["n"]
    fig, axes = plt.subplots(1, 3, figsize=(9.0, 3.4))
    axes[0].plot(n, data["moduli"], "o-", ms=4, label="ρn = |en|")
    axes[0].axhline(data["rho_bar"], color="C1", ls="--", label="ρ̄ (1.73)")
    axes[0].set_ylabel("modulus |en| (dimensionless)")
    axes[0].set_title("(a) amplitudes", fontsize=9)
    axes[1].plot(n, data["phases"], "o", ms=4, label="ϑn = arg en")
    axes[1].plot(n, data["ipd_phases"], "-", color="C1", label=f"IPD nϑ*+ϑ0, ϑ* = {data['theta_star']:.4f}")
    axes[1].set_ylabel("phase (rad)")
    axes[1].set_title("(b) IPD approximation (1.74)", fontsize=9)
    axes[2].semilogy(n, data["modulus_relative_error"], "o-", ms=4, label="|ρn − ρ̄|/ρn")
    axes[2].semilogy(n, np.abs(data["phase_error"]), "s-", ms=4, label="|ϑn − (nϑ*+ϑ0)|")
    axes[2].semilogy(n, data["component_relative_error"], "^-", ms=4, label="|en − IPD|/|en|")
    axes[2].set_ylim(bottom=1e-6)   # the central phase error is 0 by symmetry (1.72)
    axes[2].set_title("(c) relative errors", fontsize=9)
    axes[2].set_ylabel("error (dimensionless)")
    for ax in axes:
        ax.set_xlabel("n (segment index)")
        ax.legend(fontsize=6.5)
    return _finish(fig)


@figure("fig1_5", "Optimal gait of the discrete crawler, N = 15, p = 100, w = 1",
        "Moduli (a) and phases (b) of the components en of the optimal gait (1.56) (A = 0, B = G), "
        "N = 15, p = 100, w = 1, T = 1, ℓ = 1, with the identical-phase-difference fit (1.73)-(1.74); "
        "(c) relative errors of the fit. Moduli are symmetric about the centre (1.71).", fig1_5_plot,
        method="e = G^{-1/2} v, v the eigenvector of the largest μ of G^{-1/2} V G^{-1/2} (appendix A.2) with "
               "V, G from the closed forms (1.49), (1.70); second route: the same eigenproblem with V by "
               "complex-step differentiation of (1.36) and G assembled from the dissipation (A.55)-(A.60); "
               "IPD fit by least squares")
def fig1_5(quick: bool) -> dict:
    from models.crawler.figures import figure_data_1_5
    data = figure_data_1_5(quick=quick)
    second = _gait_from_definition(15, 100.0, 1.0)
    data["mu_max"] = second.mu_max
    data["second_route_max_difference"] = float(np.max(np.abs(second.e - _closed_gait(15, 100.0, 1.0).e)))
    return json_ready(data)


def _closed_gait(N, p, w, T=1.0, ell=1.0):
    from models.crawler.gaits import optimal_gait
    from models.crawler.matrices import G_closed, V_closed
    return optimal_gait(V_closed(N, p, ell), B=G_closed(N, w, ell), T=T)


# -- Fig. 1.6 -----------------------------------------------------------------------------
def fig1_6_plot(data):
    import matplotlib.pyplot as plt
    S = np.asarray(data["S_edges"])
    t = np.asarray(data["t"])
    strain = np.asarray(data["strain"])
    t_edges = np.concatenate([[t[0]], 0.5 * (t[1:] + t[:-1]), [t[-1]]])
    fig, ax = plt.subplots(figsize=FIGSIZE)
    # rasterised in the SVG (an image of the cells instead of one path per cell)
    mesh = ax.pcolormesh(S, t_edges, strain, cmap="RdBu_r", shading="flat", rasterized=True)
    fig.colorbar(mesh, ax=ax, label="ε*n(t) / ρa (dimensionless)")
    # crests of the travelling-wave approximation (1.75): S − v t = const, v in ℓ per period
    v = data["wave_speed"]
    for s0 in np.arange(-abs(v), S[-1] + abs(v), abs(v)):
        ax.plot(s0 + v * t, t, "k--", lw=0.6)
    ax.set_xlim(S[0], S[-1])
    ax.set_ylim(t[0], t[-1])
    ax.set_xlabel("S (segments of length ℓ)")
    ax.set_ylabel("t / T (periods)")
    ax.set_title(f"wave speed v = −2π/(Tϑ*) = {v:.2f} ℓ per period (dashed: S − vt = const)", fontsize=8)
    return _finish(fig)


@figure("fig1_6", "Optimal strain ε*n(S, t) on the (S, t) plane, N = 25, p = 100, w = 10",
        "Piecewise constant (in S) optimal strain ε*n(t) = ρn sin(2πt/T + ϑn) (1.56) for N = 25, p = 100, "
        "w = 10, T = 1, ℓ = 1 (amplitude ρa = 1); dashed lines follow the travelling wave (1.75).", fig1_6_plot,
        method="eigenvector of G^{-1/2} V G^{-1/2} (A.2) with the closed forms (1.49), (1.70); second route: the "
               "same with V, G from their definitions (complex step of (1.36), dissipation (A.55)-(A.60)); "
               "wave speed from the IPD fit (1.74)-(1.75)")
def fig1_6(quick: bool) -> dict:
    from models.crawler.figures import figure_data_1_6
    data = figure_data_1_6(quick=quick)
    second = _gait_from_definition(25, 100.0, 10.0)
    t = data["t"]
    eps = second.moduli[None, :] * np.sin(2 * np.pi * t[:, None] + second.phases[None, :])
    data["second_route_max_difference"] = float(np.max(np.abs(eps - data["strain"])))
    return json_ready(data)


# -- Fig. 1.8 -----------------------------------------------------------------------------
def _complex_panel(ax, e, title):
    e = np.asarray(e["re"]) + 1j * np.asarray(e["im"])
    r = float(np.abs(e).max())
    theta = np.linspace(0, 2 * np.pi, 200)
    ax.plot(r * np.cos(theta), r * np.sin(theta), color="0.8", lw=0.8)
    for n, z in enumerate(e, start=1):
        ax.annotate("", xy=(z.real, z.imag), xytext=(0, 0),
                    arrowprops={"arrowstyle": "->", "color": "C0", "lw": 1.0})
        ax.plot(z.real, z.imag, "o", color="C0", ms=3)
        ax.annotate(f"e{n}", (z.real, z.imag), textcoords="offset points", xytext=(4, 3), fontsize=7)
    ax.axhline(0, color="k", lw=0.4)
    ax.axvline(0, color="k", lw=0.4)
    ax.set_aspect("equal")
    lim = 1.25 * r
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("Re en (dimensionless)")
    ax.set_ylabel("Im en (dimensionless)")
    ax.set_title(title, fontsize=9)


def fig1_8_plot(data):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=WIDE)
    _complex_panel(axes[0], data["general"], "(a) general crawler")
    _complex_panel(axes[1], data["periodic"], f"(b) periodic crawler, wavenumber k = {data['wavenumber']}")
    return _finish(fig)


@figure("fig1_8", "Complex components of e, general and periodic crawler, N = 8",
        "Components en of the optimal gait vector e in the complex plane for N = 8, p = 100, w = 10, T = 1, "
        "ℓ = 1: (a) the general crawler (moduli vary, phase steps nearly equal: edge effect); (b) the "
        "periodic crawler (1.79): equal moduli, each component the previous one rotated by 2πk/N (1.80)-(1.81).",
        fig1_8_plot,
        method="(a) eigenvector of G^{-1/2} V G^{-1/2}; (b) the same problem restricted to Σεn = 0 (1.78) "
               "through an orthonormal basis; second route: (a) V, G from their definitions, (b) the exact "
               "harmonic form (1.80) with k from the Fourier eigenvalues (A.103)-(A.104)")
def fig1_8(quick: bool) -> dict:
    from models.crawler.figures import figure_data_1_8
    data = figure_data_1_8(quick=quick)
    second = _gait_from_definition(8, 100.0, 10.0)
    data["second_route_max_difference_general"] = float(np.max(np.abs(second.e - data["general"])))
    e = data["periodic"]
    N, k = e.size, data["wavenumber"]
    harmonic = [e[0] * np.exp(1j * s * 2 * np.pi * k * np.arange(N) / N) for s in (1, -1)]
    data["second_route_max_difference_periodic"] = float(min(np.max(np.abs(h - e)) for h in harmonic))
    return json_ready(data)


# -- Fig. 1.9 -----------------------------------------------------------------------------
def fig1_9_plot(data):
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm
    N = np.asarray(data["N"])
    w = np.asarray(data["w"])
    k = np.asarray(data["wavenumber"])
    law = np.asarray(data["law"])
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.8))
    levels = np.arange(0.5, k.max() + 1.5)
    mesh = axes[0].pcolormesh(w, N, k, shading="nearest", cmap="viridis",
                              norm=BoundaryNorm(levels, 256), rasterized=True)   # an image in the SVG
    fig.colorbar(mesh, ax=axes[0], label="optimal wavenumber k (waves per crawler)",
                 ticks=np.arange(1, k.max() + 1, max(1, int(k.max()) // 10)))
    axes[0].contour(w, N, law, levels=np.arange(1, k.max() + 1), colors="w", linewidths=0.6)
    axes[0].set_xscale("log")
    axes[0].set_xlabel("w (dimensionless)")
    axes[0].set_ylabel("N (segments)")
    axes[0].set_title("(a) k(w, N); white: level lines of (1.88)", fontsize=9)
    for j, n in enumerate([v for v in (10, 20, 30, 60) if v in N.tolist()]):
        row = N.tolist().index(n)
        axes[1].step(w, k[row], where="mid", color=f"C{j}", label=f"N = {n}: k (A.111)")
        axes[1].plot(w, law[row], "--", color=f"C{j}", lw=0.9, label=f"N = {n}: (1.88)")
    axes[1].set_xscale("log")
    axes[1].set_xlabel("w (dimensionless)")
    axes[1].set_ylabel("wavenumber (waves per crawler)")
    axes[1].set_title("(b) w → ∞: k = 1;  w = 0: N/3", fontsize=9)
    axes[1].legend(fontsize=6.5)
    return _finish(fig)


@figure("fig1_9", "Wavenumber of the optimal gait of the periodic crawler against w and N",
        "Integer wavenumber k of the optimal periodic gait (p = 100, ℓ = 1) against the control weight w "
        "and the number of segments N, with the real number (1.88): k → 1 as w → ∞ and k ≈ N/3 at w = 0.",
        fig1_9_plot,
        method="k maximising |v_{k+1}|/g_{k+1} over the Fourier eigenvalues (A.103)-(A.104) (A.111); second "
               "route: the closed law (1.88); spot checks recorded in the data: k from the phase step of the "
               "restricted eigenproblem's eigenvector (1.80)")
def fig1_9(quick: bool) -> dict:
    from models.crawler.figures import figure_data_1_9
    data = figure_data_1_9(quick=quick)
    checks = []
    for N, w in ((12, 0.0), (20, 1.0), (30, 100.0)):
        checks.append({"N": N, "w": w, "k_eigenvector": _wavenumber_from_eigenvector(N, 100.0, w),
                       "k_fourier": _fourier_k(N, 100.0, w)})
    data["spot_checks"] = checks
    return json_ready(data)


def _fourier_k(N, p, w):
    from models.crawler.periodic import optimal_wavenumber
    return int(optimal_wavenumber(N, p, w)[0])


def _wavenumber_from_eigenvector(N, p, w, ell=1.0):
    """k from the phase step arg(e2/e1) = ±2πk/N of the restricted eigenproblem's optimum."""
    from models.crawler.periodic import periodic_optimal_gait
    e = periodic_optimal_gait(N, p, w, ell).gait.e
    step = abs(float(np.angle(e[1] / e[0])))
    return int(round(N * step / (2 * np.pi)))


# -- Fig. 1.10 ----------------------------------------------------------------------------
def fig1_10_plot(data):
    import matplotlib.pyplot as plt
    N = np.asarray(data["N"])
    fig, axes = plt.subplots(1, 2, figsize=WIDE)
    x = np.arange(N.size)
    for ax, (p, row) in zip(axes, data["by_p"].items()):
        ax.bar(x - 0.2, row["fang_nonlinear"], 0.4, color=SERIES[0], label="ε̃, phases optimised (1.92)")
        ax.bar(x + 0.2, row["eigen_nonlinear"], 0.4, color=OKABE_ITO["orange"],
               label="ε*, eigen-optimum (1.97)-(1.98)")
        ax.plot(x - 0.2, row["fang_small"], "k_", ms=10, label="small-deformation V[ε]/T (1.92)")
        ax.plot(x + 0.2, row["eigen_small"], "k_", ms=10)
        ax.set_xticks(x, [str(n) for n in N])
        ax.set_xlabel("N (segments)")
        ax.set_ylabel("u_s of (1.90) (ℓ per unit time)")
        ax.set_title(f"({'ab'[list(data['by_p']).index(p)]}) p = {float(p):g}", fontsize=9)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(0, 0))
    axes[0].legend(fontsize=6.5)
    return _finish(fig)


@figure("fig1_10", "Average velocity u_s of Fang's phase optimum and of the eigen-optimum",
        "u_s (1.90) of the solution ε̃ of (1.92) (blue) and of the solution ε* of (1.97) (orange; yellow in the thesis) for N = 25, "
        "50, 100, 150, 200 (quick: 25, 50); (a) p = 0, (b) p = 100; T = 2π, a = 2^-10, ℓ = 1. The eigen-"
        "optimum is slightly faster (ratio in the data).", fig1_10_plot,
        method="ε̃: L-BFGS on the closed form 𝒱(η) = πa² Im(z*Vz) from IPD and random starts; ε*: eigenvector "
               "of V (1.98); bars: the full nonlinear u_s (1.90) by the periodic trapezoidal rule in t; second "
               "route (black ticks): the small-deformation values 𝒱(η̃)/T and μ_V N π a²/T")
def fig1_10(quick: bool) -> dict:
    from models.crawler.figures import figure_data_1_10
    raw = figure_data_1_10(quick=quick)
    by_p = {}
    for p in (0.0, 100.0):
        row = dict(raw[p])
        row["ratio_nonlinear"] = row["eigen_nonlinear"] / row["fang_nonlinear"]
        by_p[f"{p:g}"] = row
    return json_ready({"N": raw["N"], "by_p": by_p})


# -- published values of chapter 1 --------------------------------------------------------
_CLOSED = "the thesis prints the closed form, not a number: the reference is the closed form evaluated"


def _matrix_entry(kind, N, par, i, j):
    from models.crawler import matrices as m
    definition = {"V": m.V_from_definition, "G": m.G_from_definition,
                  "E_V": m.E_V_from_definition, "E_G": m.E_G_from_definition}[kind]
    closed = {"V": m.V_closed, "G": m.G_closed, "E_V": m.E_V_closed, "E_G": m.E_G_closed}[kind]
    how = {"V": "skw of the Jacobian of v(ε) (1.36) at ε = 0 by complex-step differentiation (1.48)",
           "G": "D(0) + wI (1.65), D assembled from the dissipation d1 (A.55)-(A.60)",
           "E_V": "JᵀVJ − J_pᵀVJ_p (1.86) with V from its definition (1.48)",
           "E_G": "JᵀGJ − J_pᵀGJ_p (1.86) with G from its definition (1.65)"}[kind]
    eq = {"V": "(1.49)", "G": "(1.70)", "E_V": "(1.87)", "E_G": "(1.87)"}[kind]
    return Computed(float(definition(N, par)[i - 1, j - 1]), how,
                    float(closed(N, par)[i - 1, j - 1]), f"closed form {eq}", note=_CLOSED)


def _register_matrix_values():
    # (id, matrix, N, parameter, i, j, published, how the published number follows from the closed form)
    rows = [
        ("ch1_V_13", "V", 5, 100.0, 1, 3, "5.94", "(1.49): ℓ(p−1)(N+i−j)/(2N²) = 99·3/50"),
        ("ch1_V_21", "V", 5, 100.0, 2, 1, "-7.92", "(1.49): −ℓ(p−1)(N+j−i)/(2N²) = −99·4/50"),
        ("ch1_G_11", "G", 5, 1.0, 1, 1, "1.283333333333", "(1.70): [4N(3i−2) − 3(2i−1)²]/(12N) + w = 17/60 + 1"),
        ("ch1_G_33", "G", 5, 1.0, 3, 3, "2.083333333333", "(1.70): (20·7 − 75)/60 + 1 = 65/60 + 1"),
        ("ch1_G_24", "G", 5, 1.0, 2, 4, "0.45", "(1.70): (2i−1)(2(N−j)+1)/(4N) = 3·3/20"),
        ("ch1_E_V_15", "E_V", 5, 100.0, 1, 5, "7.92", "(1.87): (p−1)(N−1)/(2N²) = 99·4/50"),
        ("ch1_E_V_25", "E_V", 5, 100.0, 2, 5, "-1.98", "(1.87): −(p−1)/(2N²) = −99/50"),
        ("ch1_E_G_15", "E_G", 5, 1.0, 1, 5, "0.933333333333", "(1.87): a/(12N), a = 2(3−N) + 12Nw = 56"),
        ("ch1_E_G_25", "E_G", 5, 1.0, 2, 5, "0.1", "(1.87): 6ℓ³/(12N) = 6/60"),
        ("ch1_E_G_55", "E_G", 5, 1.0, 5, 5, "-1.183333333333",
         "(1.87): b/(12N), b = (9−4N) − 12Nw = −71 (b is defined in the legend; the typeset matrix omits it)"),
    ]
    for vid, kind, N, par, i, j, published, how in rows:
        name = "p" if kind in ("V", "E_V") else "w"
        description = f"{{{kind}}}_{i}{j} for N = {N}, {name} = {par:g}, ℓ = 1 — {how}"

        def compute(quick, kind=kind, N=N, par=par, i=i, j=j):
            return _matrix_entry(kind, N, par, i, j)
        value(vid, description, published, "", f"{'(1.49)' if kind == 'V' else '(1.70)' if kind == 'G' else '(1.87)'}",
              tolerance=1e-10, source="closed_form")(compute)


_register_matrix_values()


@value("ch1_wavenumber_w0", "optimal wavenumber of the periodic crawler at w = 0 for N = 30 (p = 100): N/3",
       "10", "", "(1.88) and text below it: 'For w = 0, it is close to N/3'", tolerance=0.0,
       source="closed_form", figure="fig1_9")
def ch1_wavenumber_w0(quick: bool) -> Computed:
    from models.crawler.periodic import wavenumber_law
    return Computed(_wavenumber_from_eigenvector(30, 100.0, 0.0),
                    "phase step arg(e2/e1) = 2πk/N of the optimum of the problem restricted to Σεn = 0 (1.79)",
                    float(wavenumber_law(30, 0.0)), "the real number (1.88) at w = 0 (= N/3 exactly)",
                    note="the thesis states 'close to N/3'; the reference is N/3 evaluated at N = 30")


@value("ch1_wavenumber_w_large", "optimal wavenumber of the periodic crawler as w → ∞ (N = 30, w = 10⁴, p = 100)",
       "1", "", "text below (1.88): 'For w → ∞, it tends to 1'", tolerance=0.0,
       figure="fig1_9")
def ch1_wavenumber_w_large(quick: bool) -> Computed:
    from models.crawler.periodic import wavenumber_law
    return Computed(_wavenumber_from_eigenvector(30, 100.0, 1e4),
                    "phase step of the optimum of the restricted problem (1.79) at w = 10⁴",
                    float(wavenumber_law(30, 1e4)), "the real number (1.88) at w = 10⁴",
                    note="the real number (1.88) tends to 0⁺ as w → ∞ (arccos 1 = 0); it is the integer "
                         "wavenumber k ≥ 1 that tends to 1, which is what is compared")


@value("ch1_wavenumber_N20_w1", "optimal wavenumber k for N = 20, w = 1 (p = 100): the integer nearest (1.88)",
       "2.851", "", "(1.88)", tolerance=0.5,
       source="closed_form", figure="fig1_9")
def ch1_wavenumber_N20_w1(quick: bool) -> Computed:
    from models.crawler.periodic import wavenumber_law
    return Computed(_wavenumber_from_eigenvector(20, 100.0, 1.0),
                    "phase step of the optimum of the restricted problem (1.79)",
                    float(wavenumber_law(20, 1.0)), "the real number (1.88)",
                    note="(1.88) evaluated: (20/2π) arccos(5/8) = 2.851; the thesis says the integer "
                         "wavenumber is 'close to' it, so the tolerance is 1/2")


@value("ch1_smooth_drift_p0", "mean velocity of the smooth wave at p = 0, ε0 = 0.6, c = 1.5, L = 1: ε0²c/2",
       "0.27", "", "(1.21), Fig. 1.3a", tolerance=1e-9,
       source="closed_form", figure="fig1_3")
def ch1_smooth_drift_p0(quick: bool) -> Computed:
    from models.crawler.continuous import ContinuousCrawler, smooth_wave, smooth_wave_mean_velocity
    crawler = ContinuousCrawler(smooth_wave(0.6, 1.5, 1.0), p=0.0)
    return Computed(crawler.mean_velocity(0.0, 1.0 / 1.5),
                    "(s0(L/c) − s0(0))/(L/c) by quadrature of (1.11) in S and t",
                    smooth_wave_mean_velocity(0.6, 1.5, 0.0), "drift of (1.20) by the trapezoidal rule in S",
                    note="closed form (1.21) evaluated: 0.6²·1.5/2")


@value("ch1_square_drift_p0", "mean velocity of the square wave at p = 0, δ = 0.6, ξ = 0.5, c = 1.5, L = 1",
       "0.54", "", "(1.27)-(1.29), Fig. 1.3b", tolerance=1e-9,
       source="closed_form", figure="fig1_3")
def ch1_square_drift_p0(quick: bool) -> Computed:
    from models.crawler.continuous import ContinuousCrawler, square_wave, square_wave_mean_velocity
    crawler = ContinuousCrawler(square_wave(0.6, 0.5, 1.5, 1.0), p=0.0)
    return Computed(crawler.mean_velocity(0.0, 1.0 / 1.5),
                    "(s0(L/c) − s0(0))/(L/c) by quadrature of (1.11), split at the switching times",
                    square_wave_mean_velocity(0.6, 0.5, 1.5, 0.0), "[αA + (β−α)B]/β from (1.27)-(1.29)",
                    note="closed form evaluated: A(0) = 1.44, B(0) = −0.36, α = 1/3, β = 2/3 → 0.54")


@value("ch1_square_drift_p1", "mean velocity of the square wave at p = 1 (transition prograde/retrograde)",
       "0", "", "text after (1.29): 'a transition at p = 1'", tolerance=1e-10,
       source="closed_form", figure="fig1_3")
def ch1_square_drift_p1(quick: bool) -> Computed:
    from models.crawler.continuous import ContinuousCrawler, square_wave, square_wave_mean_velocity
    crawler = ContinuousCrawler(square_wave(0.6, 0.5, 1.5, 1.0), p=1.0)
    return Computed(crawler.mean_velocity(0.0, 1.0 / 1.5), "quadrature of (1.11) over one period L/c",
                    square_wave_mean_velocity(0.6, 0.5, 1.5, 1.0), "[αA + (β−α)B]/β from (1.27)-(1.29)",
                    note="at p = 1 the weights (1+ε)^{1−p} are 1 and A α + B(β−α) = 0")


@value("ch1_fang_cost", "cost ∫ε̇·ε̇ dt of Fang's gait (1.89), N = 25, a = 2^-10, T = 2π: 2N(aπ)²/T",
       "7.4901406e-05", "", "(1.96)", tolerance=1e-12,
       source="closed_form", figure="fig1_10")
def ch1_fang_cost(quick: bool) -> Computed:
    from models.crawler.fang import optimise_phases
    from models.crawler.matrices import V_closed
    N, a, T = 25, 2.0**-10, 2 * np.pi
    eta, _ = optimise_phases(V_closed(N, 100.0), a, starts=1)
    t = np.arange(256) * (T / 256)
    rate = a * (2 * np.pi / T) * np.cos(2 * np.pi * t[:, None] / T + eta[None, :])
    return Computed(float(np.sum(rate**2) * (T / 256)),
                    "periodic trapezoidal rule of ε̇·ε̇ for the optimised phases η̃ of (1.92), p = 100",
                    2 * N * (a * np.pi) ** 2 / T, "closed form (1.96)",
                    note="(1.96) evaluated: 2·25·(π/1024)²/(2π) = 25π/2²⁰; independent of η")
