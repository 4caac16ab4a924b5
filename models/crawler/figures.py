"""Data for the computed figures of chapter 1 (no plotting here; reports/ draws them).

Each function returns a dict of numpy arrays / floats; ``quick=True`` keeps it cheap.
"""
from __future__ import annotations

import numpy as np

from models.crawler.continuous import (ContinuousCrawler, smooth_wave, smooth_wave_s0,
                                       square_wave, square_wave_s0)
from models.crawler.fang import compare_with_eigen_optimum
from models.crawler.gaits import ipd_fit, optimal_gait
from models.crawler.matrices import G_closed, V_closed
from models.crawler.periodic import optimal_wavenumber, periodic_optimal_gait, wavenumber_law

__all__ = ["figure_data_1_3", "figure_data_1_5", "figure_data_1_6", "figure_data_1_8",
           "figure_data_1_9", "figure_data_1_10"]

P_VALUES_1_3 = (0.0, 0.5, 1.0, 2.0, 5.0)


def figure_data_1_3(quick: bool = False, p_values=P_VALUES_1_3) -> dict:
    """s0(t) for the smooth wave (ε0 = 0.6, L = 1, c = 1.5) and the square wave (δ = 0.6,
    L = 1, ξ = 0.5, c = 1.5), closed forms (1.20)-(1.21), (1.29) and quadrature of (1.11).

    The caption's "T = 0.5" for the square wave is read as ξ = 0.5 (the wave has no T).
    """
    t = np.linspace(0.0, 2.0, 41 if quick else 201)
    t_num = t[:: 10 if quick else 5]
    out = {"t": t, "t_numerical": t_num, "p": np.array(p_values), "smooth": {}, "square": {},
           "params": {"eps0": 0.6, "delta": 0.6, "xi": 0.5, "L": 1.0, "c": 1.5}}
    for p in p_values:
        sm = ContinuousCrawler(smooth_wave(0.6, 1.5, 1.0), p=p)
        sq = ContinuousCrawler(square_wave(0.6, 0.5, 1.5, 1.0), p=p)
        out["smooth"][p] = {"closed": smooth_wave_s0(t, 0.6, 1.5, p), "numerical": sm.s0(t_num)}
        out["square"][p] = {"closed": square_wave_s0(t, 0.6, 0.5, 1.5, p), "numerical": sq.s0(t_num)}
    return out


def figure_data_1_5(quick: bool = False, N: int = 15, p: float = 100.0, w: float = 1.0,
                    T: float = 1.0, ell: float = 1.0) -> dict:
    """Moduli and phases of the optimal e (N = 15, p = 100, w = 1), IPD fit, relative errors."""
    g = optimal_gait(V_closed(N, p, ell), B=G_closed(N, w, ell), T=T)
    fit = ipd_fit(g.moduli, g.phases)
    n = np.arange(1, N + 1)
    return {"n": n, "moduli": g.moduli, "phases": g.phases, "rho_bar": fit.rho_bar,
            "ipd_phases": fit.theta_star * n + fit.theta_0, "theta_star": fit.theta_star,
            "modulus_relative_error": fit.modulus_relative_error,
            "phase_error": fit.phase_error, "component_relative_error": fit.component_relative_error}


def figure_data_1_6(quick: bool = False, N: int = 25, p: float = 100.0, w: float = 10.0,
                    T: float = 1.0, ell: float = 1.0) -> dict:
    """ε*_n(t) on the (S, t) plane, piecewise constant in S (N = 25, p = 100, w = 10);
    amplitude normalised to ρ_a = 1."""
    g = optimal_gait(V_closed(N, p, ell), B=G_closed(N, w, ell), T=T)
    t = np.linspace(0, T, 51 if quick else 201)
    eps = g.moduli[None, :] * np.sin(2 * np.pi * t[:, None] / T + g.phases[None, :])
    return {"S_edges": ell * np.arange(N + 1), "t": t, "strain": eps,
            "wave_speed": -2 * np.pi / (T * ipd_fit(g.moduli, g.phases).theta_star)}


def figure_data_1_8(quick: bool = False, N: int = 8, p: float = 100.0, w: float = 10.0,
                    T: float = 1.0, ell: float = 1.0) -> dict:
    """Complex components of e, general (a) and periodic (b) crawler (N = 8, p = 100, w = 10)."""
    g = optimal_gait(V_closed(N, p, ell), B=G_closed(N, w, ell), T=T)
    pg = periodic_optimal_gait(N, p, w, ell, T)
    return {"general": g.e, "periodic": pg.gait.e, "wavenumber": pg.wavenumber}


def figure_data_1_9(quick: bool = False, p: float = 100.0, ell: float = 1.0) -> dict:
    """Optimal wavenumber of the periodic crawler versus w and N, with the law (1.88)."""
    Ns = np.arange(3, 31 if quick else 61)
    ws = np.logspace(-3, 3, 25 if quick else 121)
    k = np.array([[optimal_wavenumber(int(N), p, w, ell)[0] for w in ws] for N in Ns])
    law = np.array([[wavenumber_law(int(N), w, ell) for w in ws] for N in Ns])
    return {"N": Ns, "w": ws, "wavenumber": k, "law": law}


def figure_data_1_10(quick: bool = False, T: float = 2 * np.pi, a: float = 2.0**-10,
                     ell: float = 1.0) -> dict:
    """u_s (1.90) of Fang's optimum (1.92) and of the eigen-optimum (1.97)-(1.98),
    N = 25, 50, 100, 150, 200 (quick: 25, 50), p = 0 and 100."""
    Ns = (25, 50) if quick else (25, 50, 100, 150, 200)
    out = {"N": np.array(Ns)}
    for p in (0.0, 100.0):
        rows = [compare_with_eigen_optimum(N, p, T, a, ell, starts=2 if quick else 3) for N in Ns]
        out[p] = {k: np.array([getattr(r, k) for r in rows])
                  for k in ("fang_small", "eigen_small", "fang_nonlinear", "eigen_nonlinear")}
    return out
