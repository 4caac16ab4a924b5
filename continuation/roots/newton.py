"""Newton's method for one complex unknown, in double precision and in mpmath.

These are the correctors every other solver uses (root polishing, tracking, Hopf
refinement).  Double precision works on plain ``complex`` with one Python call per
evaluation; mpmath is only used to confirm and polish, inside a
:class:`continuation.roots.precision.Precision` guard.

Both return a :class:`NewtonResult`: convergence is reported as data (``status``), never as a
wrong number silently returned.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import mpmath

from continuation.roots.precision import Precision

#: statuses of :class:`NewtonResult`
STATUSES = ("converged", "stalled", "max_iter", "singular", "diverged")


@dataclass(frozen=True)
class NewtonResult:
    """Outcome of a Newton iteration.

    Attributes
    ----------
    omega : complex
        Last iterate (rounded to complex128 for the mp variant).
    status : str
        ``"converged"`` (last correction below tolerance), ``"stalled"`` (corrections stopped
        decreasing at rounding level: raise the precision), ``"max_iter"``, ``"singular"``
        (Δ'(ω) = 0) or ``"diverged"`` (non-finite iterate).
    iterations : int
    residual : float
        |Δ(ω)| at the last iterate.
    derivative : complex
        Δ'(ω) at the last iterate (1/|Δ'| is the condition number of the root).
    step : float
        Size of the last correction.
    precision : str
        ``"double"`` or ``"mp<digits>"``.
    omega_mp : mpmath.mpc or None
        The full-precision iterate (mp variant only).
    """

    omega: complex
    status: str
    iterations: int
    residual: float
    derivative: complex
    step: float
    precision: str = "double"
    omega_mp: Any = None

    @property
    def converged(self) -> bool:
        return self.status == "converged"


def newton(f: Callable[[complex], complex], df: Callable[[complex], complex], z0: complex, *,
           tol: float = 1e-14, max_iter: int = 50, multiplicity: int = 1) -> NewtonResult:
    """Newton's method in complex128.

    Parameters
    ----------
    f, df : callable
        Δ(ω) and Δ'(ω) (complex in, complex out).
    z0 : complex
        Starting point.
    tol : float
        Stop when the correction ``|δ| <= tol * max(1, |ω|)``.
    max_iter : int
    multiplicity : int
        ``m`` in the modified iteration ω ← ω − m Δ/Δ' (quadratic convergence to a root of
        known multiplicity m).

    Returns
    -------
    NewtonResult
        ``status == "stalled"`` when the corrections stop decreasing while already small
        (≤ 1e-8 relative): the root is limited by rounding in double precision.
    """
    from continuation.errors import NumericalFailure
    try:
        return _newton(f, df, complex(z0), tol, max_iter, multiplicity)
    except (OverflowError, ZeroDivisionError, NumericalFailure):
        # an iterate left the region where Δ can be evaluated (e.g. towards an essential
        # singularity): a failed Newton run, reported as data
        return NewtonResult(complex(z0), "diverged", 0, math.inf, complex("nan"), math.inf)


def _newton(f, df, z, tol, max_iter, multiplicity):
    previous = math.inf
    step = math.inf
    fz = f(z)
    dfz = df(z)
    for iteration in range(1, max_iter + 1):
        if dfz == 0:
            return NewtonResult(z, "singular", iteration, abs(fz), dfz, step)
        delta = multiplicity * fz / dfz
        step = abs(delta)
        z -= delta
        if not (math.isfinite(z.real) and math.isfinite(z.imag)):
            return NewtonResult(z, "diverged", iteration, math.inf, dfz, step)
        fz = f(z)
        dfz = df(z)
        scale = max(1.0, abs(z))
        if step <= tol * scale or fz == 0:
            return NewtonResult(z, "converged", iteration, abs(fz), dfz, step)
        if iteration >= 3 and step <= 1e-8 * scale and step >= 0.5 * previous:
            return NewtonResult(z, "stalled", iteration, abs(fz), dfz, step)
        previous = step
    return NewtonResult(z, "max_iter", max_iter, abs(fz), dfz, step)


def newton_mp(fn, z0, precision: Precision, *, max_iter: int = 30,
              multiplicity: int = 1) -> NewtonResult:
    """Newton's method in mpmath for a :class:`~continuation.equation.characteristic.BoundCharacteristic`.

    Works at ``precision.dps`` digits plus guard digits; converged when the correction is
    below ``10**(-precision.dps / multiplicity)`` relative to ``max(1, |ω|)`` (a zero of
    multiplicity m is determined only to about the m-th root of the precision).

    Parameters
    ----------
    fn : BoundCharacteristic
        Must have ``fn.has_mp``.
    z0 : complex or mpmath.mpc
    precision : Precision
        ``precision.dps`` must not be None.
    """
    if precision.dps is None:
        raise ValueError("precision: newton_mp needs mpmath digits (dps in [5, 10000]); got None")
    if not fn.has_mp:
        raise ValueError(f"fn: {fn.equation.name} has no mpmath evaluator; newton_mp needs f_mp and df_mp")
    with precision.guard():
        z = mpmath.mpc(z0)
        # a zero of multiplicity m is determined to about ε^{1/m} by values accurate to ε
        tol = mpmath.mpf(10) ** (-precision.dps / multiplicity)
        step = mpmath.inf
        previous = mpmath.inf
        status = "max_iter"
        iteration = 0
        fz = fn.f_mp(z)
        dfz = fn.df_mp(z)
        for iteration in range(1, max_iter + 1):
            if fz == 0:   # an exact zero (e.g. a multiple root hit exactly, where Δ' = 0 too)
                status = "converged"
                step = mpmath.mpf(0)
                break
            if dfz == 0:
                status = "singular"
                break
            delta = multiplicity * fz / dfz
            step = abs(delta)
            z -= delta
            fz = fn.f_mp(z)
            dfz = fn.df_mp(z)
            scale = max(1, abs(z))
            if step <= tol * scale or fz == 0:
                status = "converged"
                break
            if iteration >= 4 and step >= 0.5 * previous and \
                    step <= mpmath.mpf(10) ** (-precision.dps / (2 * multiplicity)) * scale:
                status = "stalled"
                break
            previous = step
        return NewtonResult(complex(z), status, iteration, float(abs(fz)), complex(dfz),
                            float(step), precision.label, omega_mp=z)


def newton2(residual: Callable[[float, float], tuple], jacobian: Callable[[float, float], tuple],
            x: float, y: float, *, tol: float = 1e-15, max_iter: int = 50):
    """Newton's method for two real equations in two real unknowns (double precision).

    Parameters
    ----------
    residual : callable
        ``residual(x, y) -> (F1, F2)``.
    jacobian : callable
        ``jacobian(x, y) -> ((∂F1/∂x, ∂F1/∂y), (∂F2/∂x, ∂F2/∂y))``.
    x, y : float
        Starting point.
    tol : float
        Stop when both corrections are below ``tol`` relative to ``max(1, |x|)``, ``max(1, |y|)``.

    Returns
    -------
    (x, y, status, iterations) with status ``"converged"``, ``"stalled"``, ``"singular"``,
    ``"diverged"`` or ``"max_iter"``.
    """
    previous = math.inf
    for iteration in range(1, max_iter + 1):
        f1, f2 = residual(x, y)
        (a11, a12), (a21, a22) = jacobian(x, y)
        det = a11 * a22 - a12 * a21
        if det == 0 or not math.isfinite(det):
            return x, y, "singular", iteration
        dx = (f1 * a22 - a12 * f2) / det
        dy = (a11 * f2 - a21 * f1) / det
        x -= dx
        y -= dy
        if not (math.isfinite(x) and math.isfinite(y)):
            return x, y, "diverged", iteration
        size = max(abs(dx) / max(1.0, abs(x)), abs(dy) / max(1.0, abs(y)))
        if size <= tol:
            return x, y, "converged", iteration
        if iteration >= 4 and size <= 1e-9 and size >= 0.5 * previous:
            return x, y, "stalled", iteration
        previous = size
    return x, y, "max_iter", max_iter
