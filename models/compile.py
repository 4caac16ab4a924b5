"""Compile sympy expressions into the engine's callables (complex128 and mpmath).

Double-precision evaluators use :mod:`cmath` scalars (a scalar call costs ~1 µs, numpy
scalars ~10× more); mpmath evaluators use whatever precision is in force when called.

The generated code is cached on disk (:func:`cache_directory`; ``MOTILITY_CACHE_DIR``
overrides it, ``MOTILITY_CACHE_DIR=off`` turns the cache off), keyed by the symbolic form of
Δ(ω; p) — its ``srepr``, which carries the parameters' names and assumptions — and of the
leading term, so that a process that has the expression does not differentiate, lambdify and
split it into quasi-polynomial coefficients again.  An entry holds the generated sources and,
for every global name they use, the module it comes from; an entry that does not load, or
whose functions disagree with a fresh compilation at a test point when it is written, is not
used.
"""
from __future__ import annotations

import builtins
import cmath
import hashlib
import json
import math
import os
import random
from pathlib import Path
from typing import Callable, Mapping, Sequence

import mpmath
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
                              unstable_radius: Callable | None = None) -> CharacteristicEquation:
    """Build a :class:`CharacteristicEquation` from Δ(ω; p) with symbolic ∂/∂ω and ∂/∂p
    (the compiled callables come from the disk cache when it holds them)."""
    key = _cache_key(expr, omega, parameters, kind)
    compiled = _load(key)
    if compiled is None:
        compiled = _compile(expr, omega, parameters, kind)
        _store(key, compiled, len(parameters) + 1)
    return CharacteristicEquation(
        name=name,
        parameters=tuple(p.name for p in parameters),
        values={p.name: float(values[p.name]) for p in parameters},
        f=compiled["f"],
        df_domega=compiled["df"],
        df_dparams={p.name: compiled[f"dp:{p.name}"] for p in parameters},
        f_mp=compiled["f_mp"],
        df_domega_mp=compiled["df_mp"],
        kind=kind,
        delays=delays,
        time_unit=time_unit,
        expression=compiled["expression"],
        quasi_coefficients=compiled.get("quasi"),
        unstable_radius=unstable_radius,
    )


def _compile(expr, omega, parameters, kind) -> dict:
    """The callables of :func:`characteristic_from_sympy`, freshly generated."""
    args = [omega, *parameters]
    d_omega = sympy.diff(expr, omega)
    out = {"f": lambdify_complex(args, expr), "df": lambdify_complex(args, d_omega),
           "f_mp": lambdify_mp(args, expr), "df_mp": lambdify_mp(args, d_omega),
           "expression": sympy.sstr(expr)}
    for p in parameters:
        out[f"dp:{p.name}"] = lambdify_complex(args, sympy.diff(expr, p))
    if kind == "quasi-polynomial":
        quasi = quasi_coefficients(expr, omega, parameters)
        if quasi is not None:
            out["quasi"] = quasi
    return out


# --- the disk cache -------------------------------------------------------------------------

#: bump when the generated code or the entry format changes
CACHE_FORMAT = 1
_ORIGINS = (("cmath-table", _CMATH), ("math", vars(math)), ("cmath", vars(cmath)),
            ("mpmath", {k: getattr(mpmath, k) for k in dir(mpmath)}), ("builtins", vars(builtins)))


def cache_directory() -> Path | None:
    """Where compiled characteristic functions are kept: ``$MOTILITY_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/motility`` or ``~/.cache/motility``; None when the variable is ``off``."""
    chosen = os.environ.get("MOTILITY_CACHE_DIR")
    if chosen is not None:
        return None if chosen.strip().lower() in ("off", "0", "") else Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "motility"


def _cache_key(expr, omega, parameters, kind) -> str:
    text = json.dumps([CACHE_FORMAT, sympy.__version__, sympy.srepr(expr), sympy.srepr(omega),
                       [sympy.srepr(p) for p in parameters], kind])
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _describe(fn) -> dict | None:
    """A lambdified function as {"source", "globals": {name: origin}}, or None when one of its
    global names cannot be traced to a module (then it is not cached)."""
    import inspect
    try:
        source = inspect.getsource(fn)
    except (OSError, TypeError):
        return None
    names = {}
    for name in fn.__code__.co_names:
        if name not in fn.__globals__:
            continue
        obj = fn.__globals__[name]
        origin = next((label for label, table in _ORIGINS if name in table and table[name] is obj),
                      None)
        if origin is None:
            return None
        names[name] = origin
    return {"source": source, "globals": names}


def _rebuild(entry: dict):
    tables = dict(_ORIGINS)
    namespace = {name: tables[origin][name] for name, origin in entry["globals"].items()}
    exec(compile(entry["source"], "<motility cache>", "exec"), namespace)  # noqa: S102
    return namespace["_lambdifygenerated"]


def _quasi_from(keys, fn):
    keys = [tuple(k) for k in keys]

    def coefficients(*p):
        return {k: float(v) for k, v in zip(keys, fn(*p))}
    coefficients.keys_and_function = (keys, fn)
    return coefficients


def _load(key: str) -> dict | None:
    directory = cache_directory()
    path = None if directory is None else directory / f"characteristic-{key}.json"
    if path is None or not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
        out = {"expression": data["expression"]}
        for name, entry in data["functions"].items():
            out[name] = _rebuild(entry)
        if "quasi" in data:
            out["quasi"] = _quasi_from(data["quasi"]["keys"], _rebuild(data["quasi"]["function"]))
        return out
    except (OSError, ValueError, KeyError, SyntaxError, NameError, TypeError):
        return None          # unreadable or stale entry: compile afresh (and overwrite it)


def _store(key: str, compiled: dict, n_args: int) -> None:
    """Write ``compiled`` if every function can be described and its rebuilt copy gives the
    same values at a random test point (else nothing is written)."""
    directory = cache_directory()
    if directory is None:
        return
    functions = {}
    for name, fn in compiled.items():
        if name in ("expression", "quasi"):
            continue
        entry = _describe(fn)
        if entry is None:
            return
        functions[name] = entry
    data = {"format": CACHE_FORMAT, "expression": compiled["expression"], "functions": functions}
    if "quasi" in compiled:
        keys, fn = compiled["quasi"].keys_and_function
        entry = _describe(fn)
        if entry is None:
            return
        data["quasi"] = {"keys": [list(k) for k in keys], "function": entry}
    if not _round_trip_agrees(data, compiled, n_args):
        return
    try:
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / f"characteristic-{key}.json"
        partial = path.with_suffix(f".{os.getpid()}.tmp")
        partial.write_text(json.dumps(data))
        partial.replace(path)          # atomic: concurrent processes see all or nothing
    except OSError:
        pass                           # a read-only or full disk only costs speed


def _round_trip_agrees(data: dict, compiled: dict, n_args: int) -> bool:
    rng = random.Random(0)
    point = [complex(rng.uniform(0.1, 0.9), rng.uniform(0.1, 0.9))] + \
        [rng.uniform(0.2, 0.8) for _ in range(n_args - 1)]
    try:
        for name, entry in data["functions"].items():
            fresh, rebuilt = compiled[name], _rebuild(entry)
            if name.endswith("_mp"):
                with mpmath.workdps(30):
                    args = [mpmath.mpc(point[0])] + [mpmath.mpf(v) for v in point[1:]]
                    if fresh(*args) != rebuilt(*args):
                        return False
            elif fresh(*point) != rebuilt(*point):
                return False
        if "quasi" in data:
            rebuilt = _quasi_from(data["quasi"]["keys"], _rebuild(data["quasi"]["function"]))
            if rebuilt(*point[1:]) != compiled["quasi"](*point[1:]):
                return False
    except (ArithmeticError, ValueError, TypeError, NameError):
        return False
    return True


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
    return _quasi_from(keys, compiled)


__all__ = ["OMEGA", "cache_directory", "characteristic_from_sympy", "lambdify_complex", "lambdify_mp"]
