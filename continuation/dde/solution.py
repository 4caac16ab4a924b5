"""Per-step interpolants and their concatenation: the DDE solution *and* its delay history.

``Solution(t)`` answers x(t) for every t in (−∞, t_last]: the initial history function for
t < t0, the initial value at t0, and the step interpolants after.  The step polynomials are
kept in growing numpy buffers (start time, h, 1/h and the monomial coefficient rows
[y_old; Qᵀ] of each step) so that a whole batch of delayed arguments (all stages of a step,
all delays) is answered by one ``searchsorted``, two gathers and one batched product.  The
stepper appends its steps straight from the stage derivatives (:meth:`Solution.append_stages`);
a :class:`DenseOutput` is built only when one is asked for (:meth:`Solution.pieces`).

The float engine of the stepper pushes its steps as Python floats (:meth:`Solution.push_stages`)
and the coefficients Qᵀ = h Pᵀ K are computed only when the history is read there: a delayed
argument t − τ lies several steps back, so the pending steps go through one batched product
every few steps instead of a product (and a conversion of the stages to an array) per step.
Every reader flushes the pending steps first, so the buffers are complete whenever they are
looked at.  For the float engine's own lookups each flushed step is also kept as one tuple of
floats (:attr:`Solution.float_steps`), read by its generated stage code.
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
                 degree: int, capacity: int = 1024, dense_transposed: np.ndarray | None = None,
                 float_steps: bool = False):
        self.t0 = float(t0)
        self.history = history
        self.y0 = np.array(y0, dtype=float)
        self.n = len(self.y0)
        self.degree = degree
        self._m = 0
        self._t_last = self.t0
        # Per step: start time, h, 1/h and the monomial coefficient rows [y_old; Qᵀ]
        # (d + 1, n); y_old and Q are views of the coefficient rows.
        self._t_start = np.empty(capacity)
        self._h = np.empty(capacity)
        self._inv_h = np.empty(capacity)
        self._coef = np.empty((capacity, degree + 1, self.n))
        self._powers0 = np.arange(0.0, degree + 1)   # float exponents: numpy's faster pow
        # Steps pushed as floats and not yet in the buffers (push_stages): start, h, y_old
        # and the flat stage derivatives (s n,) of each; their coefficients need P (d, s).
        self._dense_T = None if dense_transposed is None else np.asarray(dense_transposed, float)
        if self._dense_T is not None and self._dense_T.shape[0] != degree:
            raise ValueError(f"dense_transposed must have {degree} rows (the degree); "
                             f"got shape {self._dense_T.shape}")
        self._pending_t: list[float] = []
        self._pending_h: list[float] = []
        self._pending_y: list = []
        self._pending_k: list = []
        self._flushed_end = self.t0   # end of the last step in the buffers
        #: with ``float_steps``: per flushed step (start, end, 1/h, then for each component
        #: its d + 1 monomial coefficients), and a last copy of the last step whose end is
        #: +inf (a stage time rounded one ulp past t_last stays in range); else None
        self.float_steps: list[tuple] | None = [] if float_steps else None

    # -- building ---------------------------------------------------------------------------
    def _grow(self, needed: int = 0) -> None:
        size = max(2 * len(self._h), needed)
        for name in ("_t_start", "_h", "_inv_h", "_coef"):
            old = getattr(self, name)
            new = np.empty((size,) + old.shape[1:])
            new[: self._m] = old[: self._m]
            setattr(self, name, new)

    def append(self, piece: DenseOutput) -> None:
        """Append one step's interpolant (x(t_old + θh) = y_old + Q [θ, ..., θ^d]ᵀ)."""
        self._flush()
        m = self._m
        if m == len(self._h):
            self._grow()
        self._t_start[m] = piece.t_old
        self._h[m] = piece.h
        self._inv_h[m] = 1.0 / piece.h
        coef = self._coef[m]
        coef[0] = piece.y_old
        coef[1:] = piece.q.T
        self._m = m + 1
        self._t_last = piece.t_old + piece.h
        self._flushed_end = self._t_last
        self._extend_float_steps(m)

    def append_stages(self, t_old: float, h: float, y_old: np.ndarray, stages: np.ndarray,
                      dense_transposed: np.ndarray) -> None:
        """Append the step [t_old, t_old + h] from its stage derivatives ``stages`` (s, n) and
        the tableau's dense matrix transposed (d, s): Qᵀ = h Pᵀ K, written in place (the
        stepper's array engine: no per-step :class:`DenseOutput`)."""
        self._flush()
        m = self._m
        if m == len(self._h):
            self._grow()
        self._t_start[m] = t_old
        self._h[m] = h
        self._inv_h[m] = 1.0 / h
        coef = self._coef[m]
        coef[0] = y_old
        q_t = coef[1:]
        np.dot(dense_transposed, stages, out=q_t)
        q_t *= h
        self._m = m + 1
        self._t_last = t_old + h
        self._flushed_end = self._t_last
        self._extend_float_steps(m)

    def push_stages(self, t_old: float, h: float, t_new: float, y_old: list,
                    stages: tuple) -> None:
        """Append the step [t_old, t_new] (h = its size) from its stage derivatives ``stages``,
        a flat sequence of s·n floats (stage-major), with ``y_old`` a list of n floats; its
        coefficients are computed when the history is next read (see the module docstring).
        Needs ``dense_transposed`` at construction."""
        self._pending_t.append(t_old)
        self._pending_h.append(h)
        self._pending_y.append(y_old)
        self._pending_k.append(stages)
        self._t_last = t_new

    def _flush(self) -> None:
        """Move the pushed steps into the buffers: one batched product Qᵀ = h Pᵀ K."""
        stages = self._pending_k
        if not stages:
            return
        count, m = len(stages), self._m
        if m + count > len(self._h):
            self._grow(m + count)
        rows = slice(m, m + count)
        self._t_start[rows] = self._pending_t
        h = self._h[rows]
        h[:] = self._pending_h
        np.divide(1.0, h, out=self._inv_h[rows])
        coef = self._coef[rows]
        coef[:, 0] = self._pending_y
        q_t = coef[:, 1:]
        k = np.array(stages).reshape(count, -1, self.n)
        np.matmul(self._dense_T, k, out=q_t)
        q_t *= h[:, None, None]
        self._m = m + count
        self._flushed_end = self._t_last
        self._pending_t, self._pending_h, self._pending_y, self._pending_k = [], [], [], []
        self._extend_float_steps(m)

    def _extend_float_steps(self, first: int) -> None:
        """:attr:`float_steps` for the buffer rows from ``first`` on (all flushed)."""
        steps = self.float_steps
        if steps is None:
            return
        if steps:
            steps.pop()   # the +inf copy of the previous last step
        m = self._m
        starts = self._t_start[first:m].tolist()
        ends = starts[1:] + [self._t_last]
        inv_h = self._inv_h[first:m].tolist()
        coefs = self._coef[first:m].transpose(0, 2, 1).reshape(m - first, -1).tolist()
        steps.extend([(s, e, i, *c) for s, e, i, c in zip(starts, ends, inv_h, coefs)])
        last = steps[-1]
        steps.append((last[0], float("inf")) + last[2:])


    @property
    def _y_start(self) -> np.ndarray:
        """x at the start of every step (a view of the coefficient buffer): (capacity, n)."""
        self._flush()
        return self._coef[:, 0, :]

    @property
    def _q(self) -> np.ndarray:
        """Q of every step (a view of the coefficient buffer): (capacity, n, d)."""
        self._flush()
        return self._coef[:, 1:, :].transpose(0, 2, 1)

    # -- queries ----------------------------------------------------------------------------
    @property
    def n_steps(self) -> int:
        return self._m + len(self._pending_k)

    @property
    def t_last(self) -> float:
        return self._t_last

    @property
    def breakpoints(self) -> np.ndarray:
        """Step boundaries t0 = t_0 < t_1 < ... < t_last."""
        self._flush()
        if not self._m:
            return np.array([self.t0])
        return np.append(self._t_start[: self._m], self.t_last)

    def pieces(self, index: int) -> DenseOutput:
        """The interpolant of step ``index`` (negative indices count from the last step)."""
        self._flush()
        if not -self._m <= index < self._m:
            raise IndexError(f"index must be in [-{self._m}, {self._m}); got {index}")
        index %= self._m
        coef = self._coef[index]
        return DenseOutput(float(self._t_start[index]), float(self._h[index]), coef[0].copy(),
                           coef[1:].T.copy())

    def component_polynomials(self, component: int, t_from: float, t_to: float):
        """The step polynomials of x_component on the steps that meet [t_from, t_to].

        Returns ``(t_start, h, coef)``: step start times (m,), step sizes (m,) and monomial
        coefficients (m, d + 1) with x_component(t_start + θh) = Σ_j coef[:, j] θ^j on
        θ ∈ [0, 1] (the dense output itself, for root-finding on it)."""
        if not 0 <= component < self.n:
            raise ValueError(f"component must be in [0, {self.n}); got {component}")
        self._flush()
        m = self._m
        starts = self._t_start[:m]
        ends = starts + self._h[:m]
        sel = (ends > t_from) & (starts < t_to)
        return starts[sel].copy(), self._h[:m][sel].copy(), self._coef[:m, :, component][sel].copy()

    def values(self, times: np.ndarray) -> np.ndarray:
        """x at each of ``times`` (1-D), shape (len(times), n).  Times beyond t_last are
        extrapolated with the last polynomial; the stepper never asks for them."""
        self._flush()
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
        return self._evaluate(self._step_index(times), times)

    def _step_index(self, times: np.ndarray) -> np.ndarray:
        """Index j of the step holding each time (t_start[j] ≤ t < t_start[j+1]; 0 before the
        first step): j = #{k ≥ 1 : t_start[k] ≤ t}, one ``searchsorted``."""
        return self._t_start[1: self._m].searchsorted(times, side="right")

    def _evaluate(self, idx: np.ndarray, times: np.ndarray, out: np.ndarray | None = None
                  ) -> np.ndarray:
        """x at ``times`` from the polynomials of steps ``idx``: (len, n), or written into
        ``out`` of shape (len, 1, n) and returned (one gather and one batched product)."""
        theta = times - self._t_start[idx]
        theta *= self._inv_h[idx]
        powers = (theta[:, None] ** self._powers0)[:, None, :]   # (len, 1, d + 1)
        if out is None:
            return np.matmul(powers, self._coef[idx])[:, 0, :]
        return np.matmul(powers, self._coef[idx], out=out)

    def values_after_start(self, times: np.ndarray, out: np.ndarray | None = None
                           ) -> np.ndarray:
        """x at ``times`` (1-D, all in [t0, t_last], at least one step taken): (len, n), or
        written into ``out`` of shape (len, 1, n) and returned.

        The stepper's fast path, without the history branch; the caller guarantees the range
        (the body of :meth:`_evaluate` inlined: this runs once per step attempt, and its cost
        is numpy's per-call overhead, hence ``take`` for every gather)."""
        self._flush()
        return self._values_flushed(times, out)

    def _values_flushed(self, times: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """:meth:`values_after_start` on the flushed steps only (the stepper flushes when its
        arguments pass :meth:`flushed_end`)."""
        starts = self._t_start
        idx = starts[1: self._m].searchsorted(times, side="right")
        theta = times - starts.take(idx)
        theta *= self._inv_h.take(idx)
        powers = np.power(theta[:, None], self._powers0)[:, None, :]
        if out is None:
            return np.matmul(powers, self._coef.take(idx, axis=0))[:, 0, :]
        return np.matmul(powers, self._coef.take(idx, axis=0), out=out)

    def __call__(self, t):
        """x(t): shape (n,) for scalar t, (n, len(t)) for an array (scipy's convention)."""
        if np.ndim(t) == 0:
            return self.values(np.array([t]))[0]
        return self.values(np.ravel(t)).T
