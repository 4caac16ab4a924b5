"""Per-step interpolants and their concatenation: the DDE solution *and* its delay history.

``Solution(t)`` answers x(t) for every t in (−∞, t_last]: the initial history function for
t < t0, the initial value at t0, and the step interpolants after.  The step polynomials are
kept in growing numpy buffers so that a whole batch of delayed arguments (all stages of a
step, all delays) is answered by one ``searchsorted`` and one contraction.
"""
from __future__ import annotations

from typing import Callable

import numpy as np


class DenseOutput:
    """The continuous extension of one step on [t_old, t_old + h].

    x(t_old + θh) = y_old + Q [θ, θ², ..., θ^d]ᵀ, with Q = h Kᵀ P (K the stage derivatives,
    P the tableau's dense matrix).
    """

    __slots__ = ("t_old", "h", "y_old", "q")

    def __init__(self, t_old: float, h: float, y_old: np.ndarray, q: np.ndarray):
        self.t_old, self.h, self.y_old, self.q = t_old, h, y_old, q

    @property
    def t(self) -> float:
        return self.t_old + self.h

    def __call__(self, t):
        theta = (np.asarray(t, dtype=float) - self.t_old) / self.h
        powers = theta[..., None] ** np.arange(1, self.q.shape[1] + 1)
        return (self.y_old[:, None] + self.q @ np.atleast_2d(powers).T).reshape(
            (len(self.y_old),) + np.shape(theta))


class Solution:
    """History function followed by the joined step interpolants (like scipy's OdeSolution).

    Parameters
    ----------
    t0 : float
        Initial time.
    history : callable
        ``history(t) -> ndarray (n,)`` for t < t0.
    y0 : ndarray (n,)
        x(t0) (may differ from ``history(t0)``: a jump at t0, or auxiliary states).
    degree : int
        Degree of the step polynomials.
    """

    def __init__(self, t0: float, history: Callable[[float], np.ndarray], y0: np.ndarray,
                 degree: int, capacity: int = 1024):
        self.t0 = float(t0)
        self.history = history
        self.y0 = np.array(y0, dtype=float)
        self.n = len(self.y0)
        self.degree = degree
        self._m = 0
        self._t_start = np.empty(capacity)
        self._h = np.empty(capacity)
        self._y_start = np.empty((capacity, self.n))
        self._q = np.empty((capacity, self.n, degree))
        # Monomial coefficient rows [y_old; Qᵀ] (d + 1, n) and 1/h per step: a batch of
        # queries is one searchsorted, two gathers and one batched (1, d+1) @ (d+1, n) product.
        self._coef = np.empty((capacity, degree + 1, self.n))
        self._inv_h = np.empty(capacity)
        self._powers0 = np.arange(0, degree + 1)

    # -- building ---------------------------------------------------------------------------
    def append(self, piece: DenseOutput) -> None:
        if self._m == len(self._h):
            grow = 2 * self._m
            for name in ("_t_start", "_h", "_y_start", "_q", "_coef", "_inv_h"):
                old = getattr(self, name)
                new = np.empty((grow,) + old.shape[1:])
                new[: self._m] = old[: self._m]
                setattr(self, name, new)
        m = self._m
        self._t_start[m] = piece.t_old
        self._h[m] = piece.h
        self._y_start[m] = piece.y_old
        self._q[m] = piece.q
        coef = self._coef[m]
        coef[0] = piece.y_old
        coef[1:] = piece.q.T
        self._inv_h[m] = 1.0 / piece.h
        self._m = m + 1
        self._t_last = piece.t_old + piece.h

    # -- queries ----------------------------------------------------------------------------
    @property
    def n_steps(self) -> int:
        return self._m

    @property
    def t_last(self) -> float:
        return self._t_last if self._m else self.t0

    @property
    def breakpoints(self) -> np.ndarray:
        """Step boundaries t0 = t_0 < t_1 < ... < t_last."""
        if not self._m:
            return np.array([self.t0])
        return np.append(self._t_start[: self._m], self.t_last)

    def pieces(self, index: int) -> DenseOutput:
        return DenseOutput(self._t_start[index], self._h[index], self._y_start[index],
                           self._q[index])

    def values(self, times: np.ndarray) -> np.ndarray:
        """x at each of ``times`` (1-D), shape (len(times), n).  Times beyond t_last are
        extrapolated with the last polynomial; the stepper never asks for them."""
        times = np.asarray(times, dtype=float)
        out = np.empty((len(times), self.n))
        past = times < self.t0
        if past.any():
            for i in np.flatnonzero(past):
                out[i] = self.history(times[i])
            inside = ~past
            if not inside.any():
                return out
            out[inside] = self._values_inside(times[inside])
            return out
        return self._values_inside(times)

    def _values_inside(self, times: np.ndarray) -> np.ndarray:
        m = self._m
        if m == 0:
            return np.broadcast_to(self.y0, (len(times), self.n)).copy()
        idx = np.searchsorted(self._t_start[:m], times, side="right") - 1
        idx[idx < 0] = 0
        return self._evaluate(idx, times)

    def _evaluate(self, idx: np.ndarray, times: np.ndarray) -> np.ndarray:
        theta = (times - self._t_start[idx]) * self._inv_h[idx]
        powers = theta[:, None, None] ** self._powers0
        return (powers @ self._coef[idx])[:, 0, :]

    def values_after_start(self, times: np.ndarray) -> np.ndarray:
        """x at ``times`` (1-D, all in [t0, t_last], at least one step taken): (len, n).

        The stepper's fast path, without the history branch; the caller guarantees the range."""
        idx = self._t_start[: self._m].searchsorted(times, side="right")
        idx -= 1
        return self._evaluate(idx, times)

    def __call__(self, t):
        """x(t): shape (n,) for scalar t, (n, len(t)) for an array (scipy's convention)."""
        if np.ndim(t) == 0:
            return self.values(np.array([t]))[0]
        return self.values(np.ravel(t)).T
