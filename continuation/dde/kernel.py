"""Right-hand sides written on Python floats, for small systems.

A numpy call costs about a microsecond whatever the size of its arrays, so a right-hand side
of two components written on ndarrays (index, a few scalar operations, ``np.array`` of the
result) spends most of its time in overhead.  The same formula on Python floats costs a few
hundred nanoseconds.  :class:`FloatKernel` wraps such a function so that it still meets the
:class:`~continuation.equation.delay_system.DelaySystem` contract (ndarrays in, an ndarray
out) for every other consumer, while :class:`~continuation.dde.stepper.RungeKuttaDDE` calls the
float function directly from its generated stage code (:mod:`._float_stages`).

Float arithmetic raises where numpy's returns inf or NaN (``1.0/0.0``, ``math.exp(1000.0)``);
:data:`NON_FINITE` lists those exceptions, which the stepper and :meth:`FloatKernel.__call__`
read as a non-finite value, as they read an ndarray right-hand side's inf or NaN.
"""
from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

#: ``kernel(t, x, x_delayed) -> sequence of n floats``; x: list of n floats, x_delayed: k lists
FloatRHS = Callable[[float, list, list], Sequence[float]]
#: what float arithmetic raises where numpy's gives a non-finite value
NON_FINITE = (ZeroDivisionError, OverflowError)


class FloatKernel:
    """x'(t) = kernel(t, x, x_delayed) on Python floats, callable as a DelaySystem's ``rhs``.

    Parameters
    ----------
    kernel : callable
        ``kernel(t, x, x_delayed)`` with ``x`` a list of n floats and ``x_delayed`` a list of
        k lists of n floats (x_delayed[j][i] = x_i(t − τ_j)); returns a sequence of n floats.
        Plain float arithmetic (``math.sin``, not ``numpy.sin``) keeps it fast.
    dimension : int
        n, the number of components.

    Calling the object, ``kernel_rhs(t, x, x_delayed)``, takes an ndarray (n,) and an
    ndarray (k, n) and returns an ndarray (n,) (the DelaySystem contract); where the kernel
    raises one of :data:`NON_FINITE` (a division by zero, an overflow) that ndarray is NaN,
    as numpy's arithmetic would have made it non-finite.
    """

    __slots__ = ("kernel", "dimension")

    def __init__(self, kernel: FloatRHS, dimension: int):
        if not callable(kernel):
            raise ValueError(f"kernel must be callable; got {type(kernel).__name__}")
        if not (isinstance(dimension, int) and dimension >= 1):
            raise ValueError(f"dimension must be an integer >= 1; got {dimension!r}")
        self.kernel = kernel
        self.dimension = dimension

    def __call__(self, t, x, x_delayed) -> np.ndarray:
        try:
            out = np.array(self.kernel(float(t), np.asarray(x, dtype=float).tolist(),
                                       np.asarray(x_delayed, dtype=float).tolist()), dtype=float)
        except NON_FINITE:
            return np.full(self.dimension, np.nan)
        if out.shape != (self.dimension,):
            raise ValueError(f"kernel must return {self.dimension} values; got shape {out.shape}")
        return out
