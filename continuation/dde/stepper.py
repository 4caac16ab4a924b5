"""Explicit embedded Runge–Kutta time stepping for delay differential equations.

    x'(t) = rhs(t, x(t), [x(t − τ_1), ..., x(t − τ_k)]),   x(t) = history(t) for t < t0.

Design (scipy ``integrate._ivp`` template method): :meth:`RungeKuttaDDE.step` owns status and
counters and returns the step's :class:`DenseOutput`; :meth:`RungeKuttaDDE._step_impl`
returns ``(success, message)``.  The joined interpolants (:class:`Solution`) are the delay
history.  Steps are restricted to h ≤ min τ, so every delayed argument t + c_i h − τ_j lies in
the already computed past and all of them are looked up in one batch before the stages are
formed.  The derivative discontinuities t0 + Σ m_j τ_j (see :mod:`.discontinuities`) are hit
exactly by the step control.  Pairs with dense-output-only stages (DOP853) evaluate those
after acceptance, from the same batch of delayed values.  Exponential memory kernels are
auxiliary ODEs in the model (thesis (B.58)-(B.59)); their initial values go in ``initial_value``.

Two engines compute the stages of an attempt; the step-size control, the discontinuity
landing and the solution buffers are shared, so both take the same steps (up to rounding).
The right-hand sides of interest are small, so the cost of a step is mostly call overhead:

- the array engine (any dimension, ensembles): the delayed values of all stages are written
  into one buffer whose per-stage views are fixed; each stage state is one ``ndarray.dot`` of
  a row [1, h a_i0, ...] with the block [y; k_0; ...]; both embedded estimates come from one
  product;
- the float engine (small single systems, FSAL pairs): the stages of one attempt are generated
  straight-line code on Python floats (:mod:`._float_stages`), the right-hand side called with
  an ndarray, or on floats when it is a :class:`~continuation.dde.kernel.FloatKernel` (for
  the pendulum 0.3 µs a call instead of 1.1-1.7 µs for its ndarray form).  Once every
  delayed argument lies past t0 the generated code also looks the delayed values up itself,
  on the history's steps as rows of floats; an ndarray right-hand side is then called with
  two arrays of the solver's own, refilled before every call (so, as with the delayed
  values of the array engine, it must copy what it wants to keep).  A FloatKernel that
  carries its formulas (:class:`~continuation.dde.kernel.InlineSource`, as the models'
  generated right-hand sides do) has them written into the stage code instead of a call
  per stage (:attr:`RungeKuttaDDE.inlined`).

The array engine's accepted steps go straight into the :class:`Solution` buffers
(:meth:`Solution.append_stages`); the float engine pushes its stages as floats
(:meth:`Solution.push_stages`), whose dense-output coefficients are computed in batches when
the history is read there.  :func:`solve_dde` never builds a :class:`DenseOutput` (only
:meth:`RungeKuttaDDE.step` returns one).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from continuation.equation.delay_system import DelaySystem
from continuation.dde._float_stages import float_stages, inline_stages
from continuation.dde.discontinuities import discontinuity_points
from continuation.dde.kernel import NON_FINITE, FloatKernel
from continuation.dde.solution import DenseOutput, Solution
from continuation.dde.tableau import TABLEAUX, ButcherTableau
from continuation.errors import NumericalFailure
from continuation.validation import check_choice

#: Step-size control: h_new = h · safety · (PI law), within [MIN_FACTOR, MAX_FACTOR] · h.
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
#: The safety factor of pairs with Hairer's combined 5th/3rd-order estimate (DOP853): that
#: estimate jumps by up to 100x between neighbouring steps where its 3rd-order part passes
#: through zero, and a wider margin pays: at equal error against a tight reference, 5-9% fewer
#: evaluations on the pendulum (3.6) near its Hopf point, Mackey-Glass and Hutchinson's
#: equation (rtol 1e-7 to 1e-10).  For DP5 the same change is mixed (-3% to +39%), so single
#: estimates keep SAFETY.
SAFETY_COMBINED_ESTIMATE = 0.8
ENGINES = ("auto", "floats", "arrays")
#: "auto" takes the float engine for an ndarray right-hand side up to this dimension: the
#: arrays around each call and the lookup on floats (its cost grows with n) cost more than
#: numpy's rows save from n ≈ 5 on (DOP853 to t = 200 at rtol 1e-8 on a ring of n/2 damped
#: oscillators driven by their neighbour's delayed position, x'' = −x − 0.05 x' − 0.3 sin
#: x_next(t − 1): CPU time floats/arrays 0.87 at n = 2, 0.94 at 4, 1.04-1.1 at 6-8)
FLOAT_ENGINE_MAX_DIMENSION = 3
#: ... and for a FloatKernel up to this one (the same ring: 0.47 of the array engine's time
#: at n = 2, 0.61 at 4, 0.71 at 6, 0.9 at 8, 1.2-1.26 at 10-12)
KERNEL_ENGINE_MAX_DIMENSION = 8


def _as_history(history, n: int) -> Callable[[float], np.ndarray]:
    if callable(history):
        return lambda t: np.asarray(history(t), dtype=float).reshape(n)
    value = np.asarray(history, dtype=float)
    if value.shape not in ((n,), ()):
        raise ValueError(f"history must be a callable or an array of shape ({n},); "
                         f"got shape {value.shape}")
    value = np.broadcast_to(value, (n,)).copy()
    return lambda t: value


class RungeKuttaDDE:
    """Adaptive explicit Runge–Kutta stepper for a :class:`DelaySystem`.

    Parameters
    ----------
    system : DelaySystem
    history : callable ``history(t) -> (n,)`` or array (n,)
        x(t) for t < t0 (and at t0 unless ``initial_value`` is given).
    t0, t_bound : float
        Time span in the system's time unit.
    tableau : ButcherTableau
    rtol, atol : float
        Local error tolerances (mixed test |err_i| ≤ atol + rtol |x_i|, RMS norm).
    max_step : float
        Upper bound on h; h ≤ min τ is always imposed.
    first_step : float, optional
        Initial step (default: Hairer's estimate).
    fixed_step : float, optional
        Take steps of this size without error control (for convergence-order studies).
    initial_value : array (n,), optional
        x(t0) if it differs from ``history(t0)``.
    discontinuity_order : int, optional
        Track t0 + Σ m_j τ_j with Σ m_j ≤ this (default: the method's order).
    members : int
        The state holds this many independent copies of one system (an ensemble, see
        :mod:`continuation.dde.ensemble`), laid out component-major: component i of member m
        at index i·members + m.  The error norm is then the largest of the members' RMS
        norms, so each member is integrated to the tolerance a run of its own would meet.
    engine : {"auto", "floats", "arrays"}
        "arrays": each stage state is one numpy product of a coefficient row with the stage
        block (any dimension, ensembles).  "floats": the stages as generated straight-line
        code on Python floats (:mod:`._float_stages`), for small single systems with an FSAL
        pair, where numpy's per-call cost would dominate; a :class:`FloatKernel` right-hand
        side is then called on floats directly.  "auto" (default) takes "floats" where it
        applies and n ≤ ``FLOAT_ENGINE_MAX_DIMENSION`` (``KERNEL_ENGINE_MAX_DIMENSION`` for a
        FloatKernel).  Both give the same steps up to rounding.

    Attributes
    ----------
    engine : str
        The engine chosen ("floats" or "arrays").
    inlined : bool
        Whether the float engine's stage code contains the right-hand side's statements
        (a FloatKernel with an :class:`~continuation.dde.kernel.InlineSource`) instead of
        calling it.
    """

    def __init__(self, system: DelaySystem, history, t0: float, t_bound: float,
                 tableau: ButcherTableau, rtol: float = 1e-6, atol: float = 1e-9,
                 max_step: float = math.inf, first_step: float | None = None,
                 fixed_step: float | None = None, initial_value=None,
                 discontinuity_order: int | None = None, members: int = 1,
                 engine: str = "auto"):
        if not (t_bound > t0):
            raise ValueError(f"t_span must have t_end > t0; got t0={t0}, t_end={t_bound}")
        if not (rtol > 0):
            raise ValueError(f"rtol must be > 0; got {rtol}")
        if not (atol >= 0):
            raise ValueError(f"atol must be >= 0; got {atol}")
        if not (max_step > 0):
            raise ValueError(f"max_step must be > 0; got {max_step}")
        if fixed_step is not None and not (fixed_step > 0):
            raise ValueError(f"fixed_step must be > 0; got {fixed_step}")
        check_choice("engine", engine, ENGINES)
        self.system = system
        self.tab = tableau
        self.n = system.dimension
        if not (isinstance(members, int) and members >= 1 and self.n % members == 0):
            raise ValueError(f"members must be an integer >= 1 dividing the dimension "
                             f"{self.n}; got {members!r}")
        self.members = members
        self.delays = np.asarray(system.delays, dtype=float)
        self.rtol, self.atol = float(rtol), float(atol)
        limit = float(np.min(self.delays)) if len(self.delays) else math.inf
        self.max_step = min(float(max_step), limit)
        self.fixed_step = fixed_step
        if fixed_step is not None and fixed_step > self.max_step:
            raise ValueError(f"fixed_step must be <= min(max_step, min delay) = "
                             f"{self.max_step}; got {fixed_step}")
        self.t0, self.t_bound = float(t0), float(t_bound)
        hist = _as_history(history, self.n)
        y0 = hist(t0) if initial_value is None else np.asarray(initial_value, float).reshape(self.n)
        self.solution = Solution(t0, hist, y0, tableau.dense.shape[1],
                                 dense_transposed=tableau.dense.T)
        order = tableau.order if discontinuity_order is None else discontinuity_order
        self.discontinuities = np.append(
            discontinuity_points(t0, system.delays, order, t_bound), t_bound)
        self.discontinuities = np.unique(self.discontinuities)
        self._disc_list = [float(d) for d in self.discontinuities]   # Python floats: fast
        self._next_disc = 0
        # Stage layout: stage 0 is f(t, y) (FSAL); stages 1.. need delayed values.
        s = tableau.stages
        self._c = tableau.c
        self._c_list = [float(c) for c in tableau.c]
        self._A = tableau.a.copy()
        self._b = tableau.b
        self._dense_T = np.ascontiguousarray(tableau.dense.T)   # (d, s): Qᵀ = h Pᵀ K
        self._fsal = bool(tableau.fsal)
        self._main_stages = s - tableau.extra_stages   # through the FSAL stage
        self._e_low = tableau.error_weights_low
        # Error weights stacked so that one product gives both DOP853 estimates: (1 or 2, s).
        self._E = np.array([tableau.error_weights] if self._e_low is None
                           else [tableau.error_weights, self._e_low])
        self._ones_n = np.ones(self.n)
        # Delayed arguments of all stages: t + c_i h − τ_j, flattened stage-major (s k,).
        self._minus_delays = -self.delays
        k = len(self.delays)
        self._c_flat = np.repeat(tableau.c, k)
        self._minus_delays_flat = np.tile(self._minus_delays, s)
        self._single_delay = float(self._minus_delays[0]) if k == 1 else None
        self._max_delay = float(np.max(self.delays)) if k else 0.0
        # the latest delayed argument of a step [t, t + h] is t − min τ + h (c = 1); without
        # delays none, and the history is never read during the integration
        self._minus_min_delay = -float(np.min(self.delays)) if k else -math.inf
        # Delayed values of all stages are written into one buffer per attempt; the stages
        # get fixed views x_delayed[i] of shape (k, n) (no per-stage indexing).
        self._delayed_buffer = np.empty((s * k, 1, self.n))
        self._times_buffer = np.empty(s * k)
        stacked = self._delayed_buffer.reshape(s, k, self.n)
        self._delayed_views = [stacked[i] for i in range(s)]
        self._rhs = system.rhs
        self._safety = SAFETY if self._e_low is None else SAFETY_COMBINED_ESTIMATE
        self._error_exponent = -1.0 / (tableau.control_order + 1)
        self._pi_beta = 0.2 / (tableau.control_order + 1)
        self._pi_alpha = self._error_exponent + 0.75 * self._pi_beta
        self._err_old = 1e-4
        self.t = self.t0
        self.y = y0.copy()
        self._abs_y = np.abs(self.y)
        # Stage i's state y + h Σ_{j<i} a_ij k_j as one ndarray.dot per stage: the rows
        # [1, h a_i0, ..., h a_i,i-1] (a fixed buffer, refilled per step) times the block
        # [y; k_0; ...; k_{i-1}] of the buffer whose row 0 is the step's y and rows 1.. are K.
        self._yK = np.zeros((s + 1, self.n))
        self.K = self._yK[1:]
        self._row_buffer = np.zeros((s, s + 1))
        self._row_buffer[:, 0] = 1.0
        self._hA = self._row_buffer[:, 1:]
        self._stage_rows = [self._row_buffer[i, : i + 1] for i in range(s)]
        self._stage_blocks = [self._yK[: i + 1] for i in range(s)]
        self._n_stages = s
        self.nfev = 0
        delayed0 = self._delayed(np.array([0.0]), 0.0)[0]
        first = system.rhs(self.t, self.y, delayed0)
        self.nfev += 1
        self.K[0] = first
        self._choose_engine(engine, first, delayed0)
        self.status, self.message = "running", ""
        self.n_accepted = self.n_rejected = 0
        self.hit_discontinuities: list[float] = []
        if fixed_step is not None:
            self.h = fixed_step
        elif first_step is not None:
            if not (first_step > 0):
                raise ValueError(f"first_step must be > 0; got {first_step}")
            self.h = min(first_step, self.max_step)
        else:
            self.h = self._initial_step()
        self.h = float(self.h)   # a numpy scalar here would make every step's arithmetic slow

    def _choose_engine(self, engine: str, first, delayed0: np.ndarray) -> None:
        """The float engine (generated scalar stage code) for small single systems whose
        right-hand side returns float ndarrays (n,) or is a :class:`FloatKernel`; the array
        engine otherwise (ensembles, larger systems, pairs without FSAL, other outputs)."""
        kernel = self._rhs if isinstance(self._rhs, FloatKernel) else None
        usable = (self.members == 1 and self.tab.fsal
                  and bool(np.all((self.tab.c >= 0) & (self.tab.c <= 1))) and (
            (kernel is not None and kernel.dimension == self.n)
            or (isinstance(first, np.ndarray) and first.dtype == np.float64
                and first.shape == (self.n,))))
        if engine == "auto":
            limit = KERNEL_ENGINE_MAX_DIMENSION if kernel else FLOAT_ENGINE_MAX_DIMENSION
            engine = "floats" if usable and self.n <= limit else "arrays"
        elif engine == "floats" and not usable:
            raise ValueError("engine='floats' needs members=1, an FSAL pair with nodes c in "
                             "[0, 1] and a right-hand side returning a float ndarray (n,) (or "
                             "a FloatKernel); use engine='arrays' or 'auto'")
        self.engine = engine
        #: whether the stage code contains the right-hand side's statements (an InlineSource)
        self.inlined = False
        if engine == "arrays":
            self._attempt, self._accept = self._attempt_arrays, self._accept_arrays
            return
        self._float_kernel = kernel is not None
        self._float_rhs = kernel.kernel if kernel is not None else self._rhs
        k = len(self.delays)
        generated = float_stages(self.tab, self.n, self._float_kernel, k)
        if kernel is not None and kernel.inline is not None:
            # the kernel's statements written into the stage code (no call per stage)
            inlined = inline_stages(self.tab, self.n, k, kernel.inline[0])
            if inlined is not None:
                generated, self._float_rhs, self.inlined = inlined, kernel.inline[1], True
        self._float_attempt, self._float_finish = generated[:2]
        # the same stages with the generated lookup of the delayed values
        self._lookup_attempt, self._lookup_finish = generated[2:]
        # The lookup reads no row that ends before t − τ_max, and starts its walk at the row of
        # the previous step's t − τ_j, at most max_step (≤ min τ) further back.
        self.solution.history_window = self._max_delay + (self.max_step if k else 0.0)
        self._lookup_rhs = self._float_rhs
        if not self._float_kernel:   # the arrays an ndarray right-hand side is called with
            delayed = np.empty((k, self.n))
            self._lookup_rhs = (self._rhs, np.empty(self.n), delayed, delayed.reshape(-1))
        self._lookup_pointers = [0] * k   # per delay: the step holding t − τ_j last time
        self._minus_delays_tuple = tuple(float(v) for v in self._minus_delays)
        self._y_list = self.y.tolist()
        self._k0 = tuple(self.K[0].tolist())   # a kernel's output was checked by its call
        self._k0_slice = slice((self._main_stages - 1) * self.n, self._main_stages * self.n)
        self._delayed_stacked = self._delayed_buffer.reshape(self._n_stages, k, self.n)
        self._lookup_ready = not k   # every delayed argument past t0 (it stays so: t grows)
        self._attempt, self._accept = self._attempt_floats, self._accept_floats

    # -- pieces -----------------------------------------------------------------------------
    def _f(self, t, y, y_delayed):
        self.nfev += 1
        return np.asarray(self.system.rhs(t, y, y_delayed), dtype=float)

    def _delayed(self, c_times: np.ndarray, h: float) -> np.ndarray:
        """x(t + c h − τ_j) for all c in ``c_times`` and all delays: (len(c), k, n)."""
        k = len(self.delays)
        if k == 0:
            return np.empty((len(c_times), 0, self.n))
        times = np.add.outer(self.t + c_times * h, self._minus_delays).ravel()
        sol = self.solution
        if sol._m and self.t - self._max_delay >= sol.t0:
            # All arguments lie in [t0, t]: skip the history branch (one batched lookup).
            values = sol.values_after_start(times)
        else:
            values = sol.values(times)
        return values.reshape(len(c_times), k, self.n)

    def _scale(self, y_new):
        return self.atol + self.rtol * np.maximum(np.abs(self.y), np.abs(y_new))

    def _initial_step(self) -> float:
        """Hairer, Nørsett & Wanner (1993), II.4: h0 from |y0|, |f0| and a trial Euler step."""
        scale = self.atol + self.rtol * np.abs(self.y)
        d0 = np.sqrt(np.mean((self.y / scale) ** 2))
        d1 = np.sqrt(np.mean((self.K[0] / scale) ** 2))
        h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        h0 = min(h0, self.max_step, self.t_bound - self.t)
        y1 = self.y + h0 * self.K[0]
        f1 = self._f(self.t + h0, y1, self._delayed(np.array([1.0]), h0)[0])
        d2 = np.sqrt(np.mean(((f1 - self.K[0]) / scale) ** 2)) / h0
        if max(d1, d2) <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / (self.tab.order + 1))
        return min(100 * h0, h1, self.max_step)

    def _ensemble_norm(self, est: np.ndarray, h: float) -> float:
        """The largest member norm (the same formulas as one run's, per member)."""
        per = self.n // self.members
        err2 = np.einsum("ij,ij->j", *(est[0].reshape(per, self.members),) * 2)
        if self._e_low is None:
            return h * math.sqrt(float(err2.max()) / per)
        low = est[1].reshape(per, self.members)
        denom = err2 + 0.01 * np.einsum("ij,ij->j", low, low)
        with np.errstate(invalid="ignore", divide="ignore"):
            norms = np.where(denom == 0, 0.0, err2 / np.sqrt(denom * per))
        return h * float(norms.max())

    # -- template method --------------------------------------------------------------------
    def step(self) -> DenseOutput | None:
        """Advance one accepted step; returns its interpolant, or None when it failed."""
        advanced = self._advance()
        self._sync_state()
        if not advanced:
            return None
        return self.solution.pieces(self.solution.n_steps - 1)

    def _sync_state(self) -> None:
        """``y`` as an ndarray (the float engine keeps the state as a list of floats)."""
        if self.engine == "floats":
            self.y = np.array(self._y_list)

    def _advance(self) -> bool:
        """:meth:`step` without building the step's :class:`DenseOutput` (the driver's path)."""
        if self.status != "running":
            raise RuntimeError(f"step() called on a solver whose status is {self.status!r}")
        success, message = self._step_impl()
        if not success:
            self.status, self.message = "failed", message
            return False
        self.n_accepted += 1
        if self.t >= self.t_bound:
            self.status, self.message = "finished", "reached t_end"
        return True

    def _delayed_stages(self, t: float, h: float) -> list[np.ndarray]:
        """x(t + c_i h − τ_j) for all stages i and delays j, one batched lookup: a list of
        (k, n) views, one per stage, of a buffer that the next lookup overwrites."""
        sol = self.solution
        times = np.multiply(self._c_flat, h, out=self._times_buffer)
        if self._single_delay is not None:
            times += t + self._single_delay
        else:
            times += t
            times += self._minus_delays_flat
        if sol.n_steps and t - self._max_delay >= sol.t0:
            # All arguments lie in [t0, t]: skip the history branch; the pushed steps are
            # flushed only when the arguments reach them.
            if t + self._minus_min_delay + h > sol._buffered_end:
                sol._flush()
            sol._values_flushed(times, out=self._delayed_buffer)
        else:
            self._delayed_buffer[:, 0, :] = sol.values(times)
        return self._delayed_views

    def _step_impl(self) -> tuple[bool, str]:
        """One accepted step: attempts by the engine, step-size control here."""
        t = self.t
        fixed = self.fixed_step is not None
        attempt = self._attempt
        min_step = 10 * math.ulp(t)
        h = min(self.h, self.max_step)
        rejected = False
        while True:
            if h < min_step:
                return False, (f"step size {h:.3e} fell below the resolution at t={t:.6g}; "
                               "loosen rtol/atol or check the right-hand side")
            # Land exactly on the next discontinuity (or t_end) if this step would reach it,
            # or would stop within a tenth of a step short of it, as long as the stretched
            # step keeps to max_step (so to h ≤ min τ: the delayed arguments stay computed).
            target = self._disc_list[self._next_disc]
            landing = False
            if t + h >= target or (not fixed and t + 1.1 * h >= target
                                   and target - t <= self.max_step):
                h = target - t
                landing = True
            norm, y_new = attempt(t, h, fixed)
            if fixed:
                if not math.isfinite(float(sum(y_new))):
                    t_new = target if landing else t + h
                    return False, f"non-finite state at t={t_new:.6g} (fixed_step too large?)"
                accept, factor = True, 1.0
            elif not math.isfinite(norm):   # a non-finite estimate or state: shrink
                h *= MIN_FACTOR
                self.n_rejected += 1
                rejected = True
                continue
            elif norm < 1.0:
                # PI control (Gustafsson; Hairer's DOPRI5 constants): fewer rejections.
                accept = True
                factor = MAX_FACTOR if norm == 0 else min(
                    MAX_FACTOR,
                    self._safety * norm ** self._pi_alpha * self._err_old ** self._pi_beta)
                self._err_old = max(norm, 1e-4)
            else:
                accept = False
                factor = max(MIN_FACTOR, self._safety * norm ** self._error_exponent)
            if accept:
                if rejected:   # no growth right after a rejection (Hairer; scipy's RK)
                    factor = min(factor, 1.0)
                break
            self.n_rejected += 1
            rejected = True
            h *= factor
        t_new = target if landing else t + h
        self._accept(t, h, t_new, y_new)
        if landing:
            self._next_disc += 1
            self.hit_discontinuities.append(t_new)
        self.t = t_new
        if not fixed:
            self.h = h * factor
        return True, ""

    # -- array engine: numpy arithmetic on (n,) rows, any dimension ---------------------------
    def _attempt_arrays(self, t: float, h: float, fixed: bool):
        """Stages through the FSAL one on [t, t + h]: (error norm, y_new); the norm is NaN
        when the estimate or y_new is not finite, and not computed (0) for a fixed step."""
        K, y = self.K, self.y
        rhs, c, stages = self._rhs, self._c_list, self._main_stages
        rows, blocks = self._stage_rows, self._stage_blocks
        self._yK[0] = y
        delayed = self._delayed_views if not len(self.delays) else self._delayed_stages(t, h)
        np.multiply(self._A, h, out=self._hA)
        for i in range(1, stages):
            yi = rows[i].dot(blocks[i])
            K[i] = rhs(t + c[i] * h, yi, delayed[i])
        self.nfev += stages - 1
        if self._fsal:
            y_new = yi  # the last stage is evaluated at y_new = y + h b·K
        else:
            y_new = y + h * self._b.dot(K)
        if fixed:
            return 0.0, y_new
        abs_y_new = np.abs(y_new)
        scale = np.maximum(self._abs_y, abs_y_new)
        scale *= self.rtol
        scale += self.atol
        est = self._E.dot(K)   # rows: e·K (and e_low·K)
        est /= scale
        err = est[0]
        if self.members > 1:
            norm = self._ensemble_norm(est, h)
        elif self._e_low is None:
            norm = h * math.sqrt(float(err.dot(err)) / self.n)
        else:   # DOP853's combination of the 5th- and 3rd-order estimates
            err2 = float(err.dot(err))
            low = est[1]
            denom = err2 + 0.01 * float(low.dot(low))
            norm = 0.0 if denom == 0 else h * err2 / math.sqrt(denom * self.n)
        if not math.isfinite(abs_y_new.dot(self._ones_n)):
            norm = math.nan
        self._abs_y_new = abs_y_new
        return norm, y_new

    def _accept_arrays(self, t: float, h: float, t_new: float, y_new: np.ndarray) -> None:
        """Dense-output stages of the accepted step, its interpolant, and the next stage 0."""
        K, y, rhs, c = self.K, self.y, self._rhs, self._c_list
        stages, rows, blocks = self._main_stages, self._stage_rows, self._stage_blocks
        delayed = self._delayed_views
        for i in range(stages, self._n_stages):   # dense-output-only stages
            K[i] = rhs(t + c[i] * h, rows[i].dot(blocks[i]), delayed[i])
        self.nfev += self._n_stages - stages
        self.solution.append_stages(t, h, y, K, self._dense_T)   # y is never modified in place
        self.y = y_new
        if self.fixed_step is None:
            self._abs_y = self._abs_y_new
        if self._fsal:
            K[0] = K[stages - 1]
        else:
            self.t = t_new
            K[0] = rhs(t_new, y_new, self._delayed(np.zeros(1), 0.0)[0])
            self.nfev += 1

    # -- float engine: generated scalar code for small systems (._float_stages) -------------
    def _lookup_becomes_ready(self, t: float) -> bool:
        """Whether from t on the generated code looks the delayed values up itself: at least
        one step taken and every delayed argument past t0 (before, the history function is
        called through :meth:`_delayed_stages`)."""
        sol = self.solution
        self._lookup_ready = bool(sol.n_steps) and t - self._max_delay >= self.t0
        if self._lookup_ready:   # the walks start at the first row not released
            self._lookup_pointers[:] = [sol._released] * len(self._lookup_pointers)
        return self._lookup_ready

    def _attempt_floats(self, t: float, h: float, fixed: bool):
        """:meth:`_attempt_arrays` by the generated stage code; the delayed values come from
        the generated lookup (on the rows of :attr:`Solution.float_steps`, the steps the
        arguments reach made rows first) or, until every argument is past t0, from one
        batched numpy lookup (as floats for a kernel)."""
        self.nfev += self._main_stages - 1
        sol = self.solution
        try:
            if self._lookup_ready or self._lookup_becomes_ready(t):
                if t + self._minus_min_delay + h > sol._rows_end:
                    sol._flush_rows()   # the arguments reach the steps not yet rows
                d = None
                norm, y_new, stages = self._lookup_attempt(
                    self._lookup_rhs, t, h, self._y_list, self._k0, sol.float_steps,
                    self._lookup_pointers, self._minus_delays_tuple, self.atol, self.rtol)
            else:
                views = self._delayed_stages(t, h)   # fills the _delayed_stacked views
                d = self._delayed_stacked.tolist() if self._float_kernel else views
                norm, y_new, stages = self._float_attempt(self._float_rhs, t, h, self._y_list,
                                                          self._k0, d, self.atol, self.rtol)
        except NON_FINITE:   # a kernel's 1/0 or overflow: a non-finite stage, as with ndarrays
            return math.nan, [math.nan] * self.n
        self._pending = (stages, d)
        return norm, y_new

    def _accept_floats(self, t: float, h: float, t_new: float, y_new: list) -> None:
        """:meth:`_accept_arrays` for the float engine (every pair it takes is FSAL)."""
        stages, d = self._pending
        try:
            if d is None:
                stages = self._lookup_finish(self._lookup_rhs, t, h, self._y_list, stages,
                                             self.solution.float_steps, self._lookup_pointers,
                                             self._minus_delays_tuple)
            else:
                stages = self._float_finish(self._float_rhs, t, h, self._y_list, stages, d)
        except NON_FINITE as exc:
            raise NumericalFailure(f"the right-hand side is not finite in the dense-output "
                                   f"stages of the step [{t:.6g}, {t_new:.6g}] ({exc})") from exc
        self.nfev += self._n_stages - self._main_stages
        self.solution.push_stages(t, h, t_new, self._y_list, stages)
        self._k0 = stages[self._k0_slice]
        self._y_list = y_new


@dataclass(frozen=True, eq=False)
class DDEResult:
    """Result of :func:`solve_dde` (non-convergence is data: check ``status``).

    Attributes
    ----------
    solution : Solution
        x(t) for any t ≤ t_last (history for t < t0).
    t : ndarray (m,)      step boundaries
    y : ndarray (m, n)    states at the step boundaries
    status : str          "finished" or "failed"
    message : str
    nfev, n_accepted, n_rejected : int
    discontinuities : ndarray   points hit exactly by the step control
    """

    solution: Solution
    t: np.ndarray
    y: np.ndarray
    status: str
    message: str
    nfev: int
    n_accepted: int
    n_rejected: int
    discontinuities: np.ndarray = field(default_factory=lambda: np.empty(0))
    system_name: str = ""

    @property
    def success(self) -> bool:
        return self.status == "finished"

    def sample(self, times: Sequence[float]) -> np.ndarray:
        """x at ``times``, shape (len(times), n)."""
        return self.solution.values(np.asarray(times, dtype=float))


def solve_dde(system: DelaySystem, history, t_span: tuple[float, float], *,
              rtol: float = 1e-6, atol: float = 1e-9, max_step: float = math.inf,
              method: str | ButcherTableau = "DP5", first_step: float | None = None,
              fixed_step: float | None = None, initial_value=None,
              discontinuity_order: int | None = None, max_steps: int = 10 ** 7,
              on_failure: str = "stop", members: int = 1, engine: str = "auto") -> DDEResult:
    """Integrate a :class:`DelaySystem` over ``t_span``.

    Parameters
    ----------
    system : DelaySystem
    history : callable ``history(t) -> (n,)`` or array (n,)
        Initial function on t < t0.
    t_span : (t0, t_end)
        System time unit.
    rtol, atol, max_step, first_step, fixed_step, initial_value, discontinuity_order, members
        See :class:`RungeKuttaDDE` (``members``: an ensemble, :mod:`continuation.dde.ensemble`).
    engine : {"auto", "floats", "arrays"}
        How the stages are computed, see :class:`RungeKuttaDDE`; the results agree to
        rounding.
    method : "DP5" (Dormand–Prince 5(4), 4th-order dense output), "DOP853" (Dormand–Prince
        8(5,3), 7th-order dense output; fewest steps at tight tolerances) or "BS3"
        (Bogacki–Shampine 3(2), cubic Hermite), or a :class:`ButcherTableau`.
    max_steps : int
        Give up (status "failed") after this many accepted steps.
    on_failure : {"raise", "stop"}
        Raise :class:`NumericalFailure` instead of returning a failed result.

    Returns
    -------
    DDEResult
    """
    if isinstance(method, str):
        if method not in TABLEAUX:
            raise ValueError(f"method must be one of {sorted(TABLEAUX)}; got {method!r}")
        method = TABLEAUX[method]
    check_choice("on_failure", on_failure, ("raise", "stop"))
    if not (max_steps >= 1):
        raise ValueError(f"max_steps must be >= 1; got {max_steps}")
    t0, t_end = map(float, t_span)
    solver = RungeKuttaDDE(system, history, t0, t_end, method, rtol=rtol, atol=atol,
                           max_step=max_step, first_step=first_step, fixed_step=fixed_step,
                           initial_value=initial_value, discontinuity_order=discontinuity_order,
                           members=members, engine=engine)
    advance = solver._advance
    try:
        while solver.status == "running":
            advance()
            if solver.n_accepted >= max_steps and solver.status == "running":
                solver.status = "failed"
                solver.message = (f"max_steps={max_steps} reached at t={solver.t:.6g} "
                                  f"before t_end={t_end:.6g}; raise max_steps")
    except NumericalFailure as exc:
        solver.status, solver.message = "failed", str(exc)
    solver._sync_state()
    if solver.status == "failed" and on_failure == "raise":
        raise NumericalFailure(f"{system.name}: {solver.message}")
    sol = solver.solution
    t = sol.breakpoints
    y = np.vstack([sol._y_start[: sol.n_steps], solver.y[None, :]])
    return DDEResult(solution=sol, t=t, y=y, status=solver.status, message=solver.message,
                     nfev=solver.nfev, n_accepted=solver.n_accepted,
                     n_rejected=solver.n_rejected,
                     discontinuities=np.array(solver.hit_discontinuities),
                     system_name=system.name)
