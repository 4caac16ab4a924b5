"""Ensembles: many parameter values or initial histories of one delay system, integrated as
one vectorised system.

The per-step cost of the stepper is mostly fixed overhead (a few dozen numpy calls whose cost
hardly depends on the length of the arrays), so advancing M copies of an n-dimensional system
together costs little more than advancing one: a brute-force bifurcation diagram (one run per
parameter value) or a basin scan (one run per initial history) then costs a few single runs.

The members share the step sizes and the delays (hence the discontinuity points); the error
norm is the largest member norm (:class:`continuation.dde.stepper.RungeKuttaDDE` with
``members``), so every member meets the tolerance a run of its own would meet, with steps
no longer than the most demanding member needs.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from continuation.dde.stepper import DDEResult, solve_dde
from continuation.equation.delay_system import DelaySystem

#: ``rhs(t, X, X_delayed) -> (n, M)`` with X of shape (n, M) and X_delayed (k, n, M)
EnsembleRHS = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


def ensemble_system(name: str, state_names: Sequence[str], delays: Sequence[float],
                    rhs: EnsembleRHS, members: int) -> DelaySystem:
    """M copies of an n-dimensional delay system as one :class:`DelaySystem` of dimension n·M.

    Parameters
    ----------
    name : str
    state_names : sequence of str (n,)
        One member's components.
    delays : sequence of float (k,)
        Common to all members.
    rhs : callable
        The vectorised right-hand side: ``rhs(t, X, X_delayed)`` with X of shape (n, M)
        (column m is member m) and X_delayed of shape (k, n, M), returning (n, M).  Parameter
        values that differ between members are arrays of shape (M,) inside it.
    members : int
        M ≥ 1.
    """
    if not (isinstance(members, int) and members >= 1):
        raise ValueError(f"members must be an integer >= 1; got {members!r}")
    n, k = len(state_names), len(delays)
    names = tuple(f"{s}[{m}]" for s in state_names for m in range(members))

    def flat_rhs(t, x, x_delayed):
        out = rhs(t, x.reshape(n, members), x_delayed.reshape(k, n, members))
        return np.asarray(out, dtype=float).reshape(n * members)
    return DelaySystem(name=f"{name} ×{members}", state_names=names, delays=tuple(delays),
                       rhs=flat_rhs, equilibrium=np.zeros(n * members))


@dataclass(frozen=True)
class EnsembleResult:
    """An ensemble run: the joint :class:`DDEResult` and the members' layout."""

    result: DDEResult
    n: int
    members: int

    @property
    def success(self) -> bool:
        return self.result.success

    def sample(self, times) -> np.ndarray:
        """x at ``times``: shape (len(times), n, M)."""
        return self.result.sample(times).reshape(len(np.atleast_1d(times)), self.n, self.members)


def solve_ensemble(rhs: EnsembleRHS, history, t_span: tuple[float, float], *,
                   state_names: Sequence[str], delays: Sequence[float], members: int,
                   name: str = "ensemble", **options) -> EnsembleResult:
    """Integrate M members of one delay system together.

    Parameters
    ----------
    rhs, state_names, delays, members, name
        See :func:`ensemble_system`.
    history : callable ``history(t) -> (n, M)`` or array (n, M) or (n,)
        The members' initial functions (an array of shape (n,) is shared by all members).
    t_span : (t0, t_end)
    **options
        Passed to :func:`continuation.dde.stepper.solve_dde` (``rtol``, ``atol``,
        ``method``, ``on_failure``, ...).
    """
    n = len(state_names)
    if callable(history):
        flat_history = lambda t: np.broadcast_to(  # noqa: E731
            np.asarray(history(t), dtype=float).reshape(n, -1), (n, members)).reshape(n * members)
    else:
        value = np.asarray(history, dtype=float)
        if value.shape not in ((n,), (n, members)):
            raise ValueError(f"history must have shape ({n},) or ({n}, {members}); got "
                             f"{value.shape}")
        flat_history = np.broadcast_to(value.reshape(n, -1), (n, members)).reshape(n * members)
    system = ensemble_system(name, state_names, delays, rhs, members)
    result = solve_dde(system, flat_history, t_span, members=members, **options)
    return EnsembleResult(result, n, members)
