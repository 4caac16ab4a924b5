"""First points of a stability boundary: one parameter held, (*) of
:mod:`continuation.boundaries.problem` solved by Newton from a guess, from a sign change of the
spectral abscissa along the other axis, or from a one-parameter Hopf point.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from continuation.boundaries.problem import BoundaryPoint, BoundaryProblem, _Evaluator, _solve_fixed
from continuation.equation.characteristic import BoundCharacteristic
from continuation.errors import NumericalFailure
from continuation.records import HopfPoint

__all__ = ["find_start", "start_from_hopf"]


def find_start(problem: BoundaryProblem, *, x: float | None = None, y: float | None = None,
               spectral_abscissa: Callable[[BoundCharacteristic], tuple[float, float]] | None = None,
               guess: tuple[float, float] | None = None, n_scan: int = 41,
               real_tol: float = 1e-8) -> BoundaryPoint:
    """A first boundary point with one parameter fixed.

    Give exactly one of ``x`` or ``y`` (the fixed value); the other parameter is free.  Either
    ``guess = (xi, value of the free parameter)`` is refined by Newton, or the free parameter is
    scanned over its range (``n_scan`` points) with ``spectral_abscissa(fn) -> (re, im)`` (the
    real and imaginary part of the rightmost root of ``fn``), and the first change of sign of
    ``re`` through a complex pair is refined.  Scan along y for a boundary that is not
    horizontal, along x for one that is not vertical.  A rightmost root with
    ``|im| <= real_tol * max(1, |re|)`` is real: its crossings are not Hopf points.

    Raises
    ------
    ValueError
        Bad input.  NumericalFailure: no Hopf crossing in the range, or no convergence.
    """
    if (x is None) == (y is None):
        raise ValueError("find_start: give exactly one of x= or y= (the fixed value); "
                         f"got x={x}, y={y}")
    if (spectral_abscissa is None) == (guess is None):
        raise ValueError("find_start: give exactly one of spectral_abscissa= or guess=")
    fixed_axis, free_axis = (problem.x, problem.y) if x is not None else (problem.y, problem.x)
    fixed_value = float(x if x is not None else y)
    if not fixed_axis.contains(fixed_value):
        raise ValueError(f"{fixed_axis.name} must be in [{fixed_axis.lo:g}, {fixed_axis.hi:g}]; "
                         f"got {fixed_value:g}")
    fixed = 1 if x is not None else 2
    ev = _Evaluator(problem)

    def point(xi, value):
        u = np.empty(3)
        u[0] = xi
        u[fixed] = fixed_value
        u[3 - fixed] = value
        return u

    if guess is not None:
        xi0, value0 = (float(g) for g in guess)
        scale = np.array([max(abs(xi0), 1e-12), problem.x.width, problem.y.width])
        u, res = _solve_fixed(ev, point(xi0, value0), fixed, scale)
        return _checked_start(problem, u, res)
    if not (isinstance(n_scan, int) and n_scan >= 2):
        raise ValueError(f"n_scan must be an integer in [2, inf); got {n_scan}")
    values = np.linspace(free_axis.lo, free_axis.hi, n_scan)
    scanned = []
    for value in values:
        u = point(0.0, value)
        re, im = spectral_abscissa(ev.bound(u[1], u[2]))
        re, im = float(re), abs(float(im))
        if im <= real_tol * max(1.0, abs(re)):
            im = 0.0  # a real root
        scanned.append((re, im))
    for k in range(n_scan - 1):
        (re0, im0), (re1, im1) = scanned[k], scanned[k + 1]
        if (re0 < 0) == (re1 < 0):
            continue
        if im0 == 0 and im1 == 0:
            continue  # a real root crosses: not a Hopf point
        lam = re0 / (re0 - re1)
        value = values[k] + lam * (values[k + 1] - values[k])
        xi0 = im0 if abs(re0) < abs(re1) and im0 > 0 else (im1 if im1 > 0 else im0)
        scale = np.array([max(xi0, 1e-12), problem.x.width, problem.y.width])
        try:
            u, res = _solve_fixed(ev, point(xi0, value), fixed, scale)
        except NumericalFailure:
            continue
        lo, hi = sorted((values[k], values[k + 1]))
        span = hi - lo
        if u[0] > 0 and lo - 0.5 * span <= u[3 - fixed] <= hi + 0.5 * span:
            return _checked_start(problem, u, res)
    raise NumericalFailure(f"find_start: no Hopf crossing found for {free_axis.name} in "
                           f"[{free_axis.lo:g}, {free_axis.hi:g}] at {fixed_axis.name} = "
                           f"{fixed_value:g}; widen the range, raise n_scan or give a guess")


def start_from_hopf(problem: BoundaryProblem, hopf: HopfPoint) -> BoundaryPoint:
    """The boundary point of a one-parameter Hopf point (:class:`HopfPoint`).

    ``hopf.parameter`` must be x or y; the other free parameter takes its value from
    ``problem.values``.  The point is re-solved by Newton from (``hopf.omega``, ``hopf.value``).
    """
    names = (problem.x.name, problem.y.name)
    if hopf.parameter not in names:
        raise ValueError(f"hopf.parameter must be one of {names}; got {hopf.parameter!r}")
    if hopf.parameter == problem.x.name:
        return find_start(problem, y=problem.values[problem.y.name],
                          guess=(hopf.omega, hopf.value))
    return find_start(problem, x=problem.values[problem.x.name], guess=(hopf.omega, hopf.value))


def _checked_start(problem: BoundaryProblem, u: np.ndarray, res: float) -> BoundaryPoint:
    xi, x, y = (float(v) for v in u)
    if not xi > 1e-8:
        raise NumericalFailure(f"boundary start converged to xi = {xi:.3g} ~ 0 (a real root, not "
                               "a Hopf pair); give a guess with xi > 0")
    if not problem.inside(x, y):
        raise NumericalFailure(f"boundary start ({problem.x.name}, {problem.y.name}) = "
                               f"({x:.6g}, {y:.6g}) lies outside the box; change the guess or range")
    return BoundaryPoint(x, y, abs(xi), res)
