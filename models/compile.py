"""Compile sympy expressions into the engine's callables (complex128 and mpmath).

Double-precision evaluators use :mod:`cmath` scalars (a scalar call costs ~1 µs, numpy
scalars ~10× more); mpmath evaluators use whatever precision is in force when called.
"""
from __future__ import annotations

import cmath
import math
from typing import Callable, Mapping, Sequence

import mpmath
import sympy

from continuation.characteristic import CharacteristicEquation

_CMATH = {
    "exp": cmath.exp, "log": cmath.log, "sqrt": cmath.sqrt, "sin": cmath.sin, "cos": cmath.cos,
    "tan": cmath.tan, "sinh": cmath.sinh, "cosh": cmath.cosh, "tanh": cmath.tanh,
    "pi": math.pi, "E": math.e, "I": 1j, "Abs": abs,
}

OMEGA = sympy.Symbol("omega")


def lambdify_complex(args: Sequence[sympy.Symbol], expr: sympy.Expr) -> Callable:
    """``expr`` as a scalar complex128 function of ``args``."""
    return sympy.lambdify(args, expr, modules=[_CMATH, "math"])


def lambdify_mp(args: Sequence[sympy.Symbol], expr: sympy.Expr) -> Callable:
    """``expr`` as an mpmath function of ``args`` (precision of the caller's context)."""
    return sympy.lambdify(args, expr, modules="mpmath")


def characteristic_from_sympy(expr: sympy.Expr, omega: sympy.Symbol,
                              parameters: Sequence[sympy.Symbol],
                              values: Mapping[str, float], *, name: str,
                              kind: str = "quasi-polynomial", delays: tuple = (),
                              time_unit: Callable[[Mapping[str, float]], float] = lambda v: 1.0,
                              leading: sympy.Expr | None = None) -> CharacteristicEquation:
    """Build a :class:`CharacteristicEquation` from Δ(ω; p) with symbolic ∂/∂ω and ∂/∂p."""
    args = [omega, *parameters]
    d_omega = sympy.diff(expr, omega)
    return CharacteristicEquation(
        name=name,
        parameters=tuple(p.name for p in parameters),
        values={p.name: float(values[p.name]) for p in parameters},
        f=lambdify_complex(args, expr),
        df_domega=lambdify_complex(args, d_omega),
        df_dparams={p.name: lambdify_complex(args, sympy.diff(expr, p)) for p in parameters},
        f_mp=lambdify_mp(args, expr),
        df_domega_mp=lambdify_mp(args, d_omega),
        kind=kind,
        delays=delays,
        time_unit=time_unit,
        expression=sympy.sstr(expr),
        leading=lambdify_complex(args, leading) if leading is not None else None,
    )


__all__ = ["OMEGA", "characteristic_from_sympy", "lambdify_complex", "lambdify_mp", "mpmath"]
