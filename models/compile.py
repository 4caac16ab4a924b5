"""Compile sympy expressions into the engine's callables (complex128 and mpmath).

Double-precision evaluators use :mod:`cmath` scalars (a scalar call costs ~1 µs, numpy
scalars ~10× more); mpmath evaluators use whatever precision is in force when called.
"""
from __future__ import annotations

import cmath
import math
from typing import Callable, Mapping, Sequence

import sympy

from continuation.equation.characteristic import CharacteristicEquation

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
                              leading: sympy.Expr | None = None,
                              unstable_radius: Callable | None = None) -> CharacteristicEquation:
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
        quasi_coefficients=quasi_coefficients(expr, omega, parameters) if kind == "quasi-polynomial" else None,
        unstable_radius=unstable_radius,
    )


def quasi_coefficients(expr: sympy.Expr, omega: sympy.Symbol, parameters: Sequence[sympy.Symbol]):
    """``(*p) -> {(m, n): p_mn}`` for Δ = Σ p_mn ω^m e^{nω}, or None when the delays are not
    integers (incommensurate or symbolic)."""
    terms: dict[tuple[int, int], sympy.Expr] = {}
    for term in sympy.Add.make_args(sympy.expand(expr)):
        m, n, coeff = 0, 0, sympy.Integer(1)
        for factor in sympy.Mul.make_args(term):
            if isinstance(factor, sympy.exp):
                k = sympy.simplify(factor.args[0] / omega)
                if not (k.is_number and k.is_integer):
                    return None
                n += int(k)
            elif factor == omega:
                m += 1
            elif isinstance(factor, sympy.Pow) and factor.base == omega and factor.exp.is_integer:
                m += int(factor.exp)
            elif factor.has(omega):
                return None
            else:
                coeff *= factor
        terms[(m, n)] = terms.get((m, n), 0) + coeff
    keys = list(terms)
    compiled = sympy.lambdify(list(parameters), [terms[k] for k in keys], modules="math")

    def coefficients(*p):
        return {k: float(v) for k, v in zip(keys, compiled(*p))}
    return coefficients


__all__ = ["OMEGA", "characteristic_from_sympy", "lambdify_complex", "lambdify_mp"]
