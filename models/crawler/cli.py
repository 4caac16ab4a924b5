"""Plain functions behind ``motility crawler gait`` and ``motility derive crawler``.

They return JSON-ready dicts and raise ValueError (bad input, names the parameter, its valid
range and the value) or :class:`continuation.errors.NumericalFailure`.
"""
from __future__ import annotations

import math

import numpy as np

from continuation.errors import NumericalFailure
from continuation.records import to_jsonable
from continuation.validation import check_int, check_real
from models.crawler.gaits import euler_lagrange_residual, ipd_fit, optimal_gait, symmetry_errors
from models.crawler.matrices import G_closed, V_closed
from models.crawler.periodic import periodic_optimal_gait, zero_sum_basis

__all__ = ["gait", "derive", "MAX_SEGMENTS"]

#: largest N of ``crawler gait``: dense N × N eigenproblems (N = 2000: a few seconds, 100 MB)
MAX_SEGMENTS = 2000


def gait(N: int, p: float, w: float, periodic: bool = False, T: float = 1.0, ell: float = 1.0) -> dict:
    """Small-deformation optimal gait (A = 0, B = G) of the discrete crawler.

    Parameters
    ----------
    N : int, number of segments: in [2, MAX_SEGMENTS] ([3, MAX_SEGMENTS] with ``periodic``)
    p : float, friction exponent of (1.7), in [0, 1) ∪ (1, inf) (V = 0 at p = 1)
    w : float, control-cost weight of (1.62), ≥ 0
    periodic : bool, the periodic crawler (1.79)-(1.81)
    T : float, period (> 0);  ell : float, segment length ℓ (> 0)

    Returns
    -------
    dict with ``mu_max`` (largest eigenvalue modulus of G^{-1/2} V G^{-1/2}; for ``periodic``
    of the problem restricted to Σε = 0), ``moduli`` ρ_n, ``phases`` ϑ_n (rad, ϑ_1 = 0, form
    (1.56)), ``multiplier`` λ = μ_max T/2π (displacement per unit dissipation), the checks
    ``euler_lagrange_residual`` (1.52) and ``symmetry_error`` (1.71)-(1.72), an ``ipd_fit``
    (1.73)-(1.74), ``motion`` ("retrograde" for p > 1, "prograde" for p < 1), and with
    ``periodic`` the ``wavenumber`` k ∈ 1..N/2 and ``wavenumber_law`` (1.88).
    """
    N = check_int("N", N, 3 if periodic else 2, MAX_SEGMENTS)
    p = check_real("p", p, 0.0)
    if p == 1.0:
        raise ValueError("p must be in [0, 1) or (1, inf): at p = 1 the matrix V vanishes and "
                         "no gait moves the crawler; got 1")
    w = check_real("w", w, 0.0)
    T = check_real("T", T, 0.0, low_open=True)
    ell = check_real("ell", ell, 0.0, low_open=True)
    try:
        out = _gait(N, p, w, periodic, T, ell)
    except (ArithmeticError, np.linalg.LinAlgError) as exc:
        # LinAlgError is a ValueError, but it says the numbers, not the input, failed
        raise NumericalFailure(f"crawler gait at N={N}, p={p:g}, w={w:g}, T={T:g}, ell={ell:g}: "
                               f"{type(exc).__name__}: {exc}; the scales are too far apart for "
                               f"double precision") from None
    bad = [key for key, value in _scalars(out) if not math.isfinite(value)]
    if bad:
        raise NumericalFailure(f"crawler gait at N={N}, p={p:g}, w={w:g}, T={T:g}, ell={ell:g}: "
                               f"{', '.join(bad[:3])} not finite (overflow or underflow in double "
                               f"precision); bring the values closer to 1")
    return to_jsonable(out)


def _scalars(tree, prefix=""):
    """``(name, float)`` for every number in a nested dict/list result."""
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _scalars(v, f"{prefix}{k}.")
    elif isinstance(tree, (list, tuple)):
        for v in tree:
            yield from _scalars(v, prefix)
    elif isinstance(tree, (int, float, np.number)) and not isinstance(tree, bool):
        yield prefix.rstrip("."), float(tree)


def _gait(N, p, w, periodic, T, ell) -> dict:
    with np.errstate(over="ignore", invalid="ignore"):  # non-finite results are checked after
        V, G = V_closed(N, p, ell), G_closed(N, w, ell)
        return _gait_from(N, p, w, periodic, T, ell, V, G)


def _gait_from(N, p, w, periodic, T, ell, V, G) -> dict:
    if periodic:
        pg = periodic_optimal_gait(N, p, w, ell, T)
        g = pg.gait
        basis = zero_sum_basis(N)
    else:
        g = optimal_gait(V, B=G, T=T)
        basis = None
    fit = ipd_fit(g.moduli, g.phases)
    out = {
        "N": N, "p": p, "w": w, "T": T, "ell": ell, "periodic": bool(periodic),
        "mu_max": g.mu_max, "multiplier": g.multiplier,
        "moduli": g.moduli.tolist(), "phases": g.phases.tolist(),
        "phase_differences": np.diff(g.phases).tolist(),
        "euler_lagrange_residual": euler_lagrange_residual(g, V, B=G, constraint_basis=basis),
        "symmetry_error": symmetry_errors(g),
        "ipd_fit": {"rho_bar": fit.rho_bar, "theta_star": fit.theta_star, "theta_0": fit.theta_0,
                    "max_modulus_relative_error": float(fit.modulus_relative_error.max()),
                    "max_component_relative_error": float(fit.component_relative_error.max())},
        "motion": "retrograde" if p > 1 else "prograde",
    }
    if periodic:
        out["wavenumber"] = pg.wavenumber
        out["wavenumber_law"] = pg.wavenumber_real
        out["mu_max_fourier"] = pg.mu_max_fourier
    return out


def derive(n_symbolic: int = 5, n_numeric: int = 12) -> dict:
    """``motility derive crawler``: the derivation checks as a JSON-ready dict."""
    from models.crawler.symbolic import derivation_checks
    checks = derivation_checks(n_symbolic, n_numeric)
    return {"model": "crawler", "passed": all(c.passed for c in checks),
            "checks": [to_jsonable(c) for c in checks]}
