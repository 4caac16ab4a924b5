"""Per-step interpolants and their concatenation: the DDE solution *and* its delay history.

``Solution(t)`` answers x(t) for every t in (−∞, t_last]: the initial history function for
t < t0, the initial value at t0, and the step interpolants after.  The step polynomials are
kept in growing numpy buffers (start time, h, 1/h and the monomial coefficient rows
[y_old; Qᵀ] of each step) so that a whole batch of delayed arguments (all stages of a step,
all delays) is answered by one ``searchsorted``, two gathers and one batched product.  The
stepper appends its steps straight from the stage derivatives (:meth:`Solution.append_stages`);
a :class:`DenseOutput` is built only when one is asked for (:meth:`Solution.pieces`).

The float engine of the stepper pushes its steps as Python floats (:meth:`Solution.push_stages`)
and their coefficients are computed only when the history is read there: a delayed argument
t − τ lies several steps back, so the pushed steps go through one batched product every few
steps instead of a product (and a conversion of the stages to an array) per step.  They become
rows of floats first (:attr:`Solution.float_steps`, what the float engine's generated lookup
reads), and the numpy buffers are filled from those rows only when they are read (one
conversion, typically once at the end).  Every reader flushes first, so the buffers are
complete whenever they are looked at.
"""
from __future__ import annotations

import math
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


#: rows of floats kept before the released ones are looked at again (see Solution.float_steps)
RELEASE_BATCH = 4096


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
                 degree: int, capacity: int = 1024, dense_transposed: np.ndarray | None = None):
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
        self._n_steps = 0
        self._appended = False   # a step came by append/append_stages (then none is pushed)
        # Pushed steps (push_stages) not yet rows: [t_old, t_new, 1/h, h, *y_old] and the
        # flat stage derivatives (s n,) of each.  Their rows need the stage-to-coefficient
        # matrix W: row i n + c, column c d + p − 1 holds P[i, p − 1] (b_i(θ) = Σ_p P_ip θ^p).
        self._stage_to_coef = None
        if dense_transposed is not None:
            dense = np.asarray(dense_transposed, dtype=float).T   # P (s, d)
            if dense.shape[1] != degree:
                raise ValueError(f"dense_transposed must have {degree} rows (the degree); "
                                 f"got shape {dense.shape[::-1]}")
            w = np.zeros((dense.shape[0] * self.n, self.n * degree))
            for c in range(self.n):
                w[c:: self.n, c * degree:(c + 1) * degree] = dense
            self._stage_to_coef = w
        self._pending_meta: list[list] = []
        self._pending_k: list = []
        #: per pushed step a row of floats [start, end, 1/h, h, y_0..y_{n-1}, then for each
        #: component c its r_c1..r_cd], x_c(start + θh) = y_c + hθ Σ_p r_cp θ^(p−1), followed
        #: by a copy of the last row whose end is +inf (a stage time rounded one ulp past
        #: t_last stays in range); read by the float engine's generated lookup.  Rows that
        #: end more than ``history_window`` before t_last are released (None) once they are
        #: in the numpy buffers: the lookup never reads them again, and a list of floats
        #: takes four times the memory of its numpy row.
        self.float_steps: list[list | None] = []
        self.history_window = math.inf
        self._released = 0             # rows before this index are None
        self._rows_end = self.t0       # end of the last step that is a row
        self._buffered_end = self.t0   # end of the last step in the numpy buffers

    # -- building ---------------------------------------------------------------------------
    def _grow(self, needed: int = 0) -> None:
        size = max(2 * len(self._h), needed)
        for name in ("_t_start", "_h", "_inv_h", "_coef"):
            old = getattr(self, name)
            new = np.empty((size,) + old.shape[1:])
            new[: self._m] = old[: self._m]
            setattr(self, name, new)

    def _before_append(self) -> None:
        if self.float_steps or self._pending_k:
            raise ValueError("this Solution's steps are pushed (push_stages); it takes no "
                             "appended ones")
        self._appended = True
        self._n_steps += 1

    def append(self, piece: DenseOutput) -> None:
        """Append one step's interpolant (x(t_old + θh) = y_old + Q [θ, ..., θ^d]ᵀ)."""
        self._before_append()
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
        self._t_last = self._buffered_end = self._rows_end = piece.t_old + piece.h

    def append_stages(self, t_old: float, h: float, y_old: np.ndarray, stages: np.ndarray,
                      dense_transposed: np.ndarray) -> None:
        """Append the step [t_old, t_old + h] from its stage derivatives ``stages`` (s, n) and
        the tableau's dense matrix transposed (d, s): Qᵀ = h Pᵀ K, written in place (the
        stepper's array engine: no per-step :class:`DenseOutput`)."""
        self._before_append()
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
        self._t_last = self._buffered_end = self._rows_end = t_old + h

    def push_stages(self, t_old: float, h: float, t_new: float, y_old: list,
                    stages: tuple) -> None:
        """Append the step [t_old, t_new] (h = its size) from its stage derivatives ``stages``,
        a flat sequence of s·n floats (stage-major), with ``y_old`` a list of n floats; its
        coefficients are computed when the history is next read (see the module docstring).
        Needs ``dense_transposed`` at construction, and no appended steps."""
        self._pending_meta.append([t_old, t_new, 1.0 / h, h, *y_old])
        self._pending_k.append(stages)
        self._t_last = t_new
        self._n_steps += 1

    def _flush_rows(self) -> None:
        """The pushed steps as rows of :attr:`float_steps`: one batched product r = Wᵀ k."""
        stages = self._pending_k
        if not stages:
            return
        if self._appended or self._stage_to_coef is None:
            raise ValueError("push_stages needs dense_transposed and a Solution without "
                             "appended steps")
        coefs = np.dot(np.array(stages), self._stage_to_coef).tolist()
        rows = self.float_steps
        if rows:
            rows.pop()   # the +inf copy of the previous last row
        rows.extend([meta + c for meta, c in zip(self._pending_meta, coefs)])
        last = list(rows[-1])
        last[1] = math.inf
        rows.append(last)
        self._pending_meta, self._pending_k = [], []
        self._rows_end = self._t_last
        if len(rows) - self._released > RELEASE_BATCH and self.history_window < math.inf:
            self._release_rows()

    def _release_rows(self) -> None:
        """Release the rows that end more than ``history_window`` before t_last (after
        putting every step in the numpy buffers)."""
        self._flush()
        rows, i = self.float_steps, self._released
        cutoff = self._t_last - self.history_window
        last = len(rows) - 2   # the last step and its +inf copy stay
        while i < last and rows[i][1] < cutoff:
            rows[i] = None
            i += 1
        self._released = i

    def _flush(self) -> None:
        """Every step in the numpy buffers (the rows not yet there: one conversion)."""
        self._flush_rows()
        m, total = self._m, self._n_steps
        if m == total:
            return
        count = total - m
        if total > len(self._h):
            self._grow(total)
        n, d = self.n, self.degree
        g = np.array(self.float_steps[m:total])
        rows = slice(m, total)
        self._t_start[rows] = g[:, 0]
        h = g[:, 3]
        self._h[rows] = h
        self._inv_h[rows] = g[:, 2]
        coef = self._coef[rows]
        coef[:, 0] = g[:, 4: 4 + n]
        q = g[:, 4 + n:].reshape(count, n, d)
        q *= h[:, None, None]
        coef[:, 1:] = q.transpose(0, 2, 1)
        self._m = total
        self._buffered_end = self._rows_end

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
        return self._n_steps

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
        """:meth:`values_after_start` on the steps in the numpy buffers only (the stepper
        flushes when its arguments pass the end of those)."""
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
