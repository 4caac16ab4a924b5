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

A kernel generated from formulas can also carry its own source (:class:`InlineSource`): the
stepper then writes the formulas into its stage code in place of a call per stage (a call
and the lists around it cost about as much as the pendulum's arithmetic).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

#: ``kernel(t, x, x_delayed) -> sequence of n floats``; x: list of n floats, x_delayed: k lists
FloatRHS = Callable[[float, list, list], Sequence[float]]
#: what float arithmetic raises where numpy's gives a non-finite value
NON_FINITE = (ZeroDivisionError, OverflowError)


@dataclass(frozen=True, eq=False)
class InlineSource:
    """A float right-hand side as statements that the stepper's generated stage code can
    contain (:mod:`._float_stages`), one copy per stage, instead of calling the kernel.

    Parameters
    ----------
    arguments : tuple of str
        The n (k + 1) names the statements read the state by: x_0..x_{n-1} at t, then the
        n components at t − τ_1, ..., then at t − τ_k.
    parameters : tuple of str
        Names of the parameters (their values come with each kernel, see
        :class:`FloatKernel`).
    body : str
        Python statements: assignments to plain names, ending in ``return`` of the n
        derivatives (a list or tuple display, or any expression giving n floats).
    namespace : mapping
        The global names the statements read (``sin``, ``cos``, ...).
    time : str, optional
        The name the statements read t by, if they do.

    Identity is the key of the generated stage code's cache: a model builds one per
    right-hand side and shares it between its parameter values.
    """

    arguments: tuple
    parameters: tuple
    body: str
    namespace: Mapping
    time: str | None = None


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
    inline : (InlineSource, tuple of float), optional
        The same right-hand side as statements and its parameter values: the stepper's
        stage code contains those statements instead of calling ``kernel`` (the two must
        compute the same; models.derived makes both from one lambdified function).

    Calling the object, ``kernel_rhs(t, x, x_delayed)``, takes an ndarray (n,) and an
    ndarray (k, n) and returns an ndarray (n,) (the DelaySystem contract); where the kernel
    raises one of :data:`NON_FINITE` (a division by zero, an overflow) that ndarray is NaN,
    as numpy's arithmetic would have made it non-finite.
    """

    __slots__ = ("kernel", "dimension", "inline")

    def __init__(self, kernel: FloatRHS, dimension: int,
                 inline: tuple[InlineSource, tuple] | None = None):
        if not callable(kernel):
            raise ValueError(f"kernel must be callable; got {type(kernel).__name__}")
        if not (isinstance(dimension, int) and dimension >= 1):
            raise ValueError(f"dimension must be an integer >= 1; got {dimension!r}")
        if inline is not None:
            source, values = inline
            if not isinstance(source, InlineSource):
                raise ValueError(f"inline must be (InlineSource, parameter values); got "
                                 f"{type(source).__name__}")
            if len(values) != len(source.parameters):
                raise ValueError(f"inline needs {len(source.parameters)} parameter values "
                                 f"({', '.join(source.parameters)}); got {len(values)}")
            inline = (source, tuple(float(v) for v in values))
        self.kernel = kernel
        self.dimension = dimension
        self.inline = inline

    def __call__(self, t, x, x_delayed) -> np.ndarray:
        try:
            out = np.array(self.kernel(float(t), np.asarray(x, dtype=float).tolist(),
                                       np.asarray(x_delayed, dtype=float).tolist()), dtype=float)
        except NON_FINITE:
            return np.full(self.dimension, np.nan)
        if out.shape != (self.dimension,):
            raise ValueError(f"kernel must return {self.dimension} values; got shape {out.shape}")
        return out
