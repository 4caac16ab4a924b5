"""Compile sympy expressions into the engine's callables (complex128 and mpmath).

Double-precision evaluators use :mod:`cmath` scalars (a scalar call costs ~1 µs, numpy
scalars ~10× more); mpmath evaluators use whatever precision is in force when called.

The generated code is cached on disk (:func:`cache_directory`; ``MOTILITY_CACHE_DIR``
overrides it, ``MOTILITY_CACHE_DIR=off`` turns the cache off), keyed by the symbolic form of
Δ(ω; p) — its ``srepr``, which carries the parameters' names and assumptions — and of the
leading term, so that a process that has the expression does not differentiate, lambdify and
split it into quasi-polynomial coefficients again.  An entry holds the generated sources and,
for every global name they use, the module it comes from, with a checksum of both; an entry
that does not load or whose checksum does not match is compiled afresh and overwritten, and
an entry whose functions disagree with a fresh compilation at a test point when it is written
is not written.

sympy is imported only where an expression is compiled: rebuilding cached functions
(:func:`rebuild_function`, :func:`compiled_from_entry`, used by :mod:`models.derived`) and
assembling a :class:`CharacteristicEquation` from them (:func:`characteristic_from_compiled`)
need none of it.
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
from typing import TYPE_CHECKING, Callable, Mapping, Sequence

import mpmath

from continuation.equation.characteristic import CharacteristicEquation

if TYPE_CHECKING:
    import sympy

_CMATH = {
    "exp": cmath.exp, "log": cmath.log, "sqrt": cmath.sqrt, "sin": cmath.sin, "cos": cmath.cos,
    "tan": cmath.tan, "sinh": cmath.sinh, "cosh": cmath.cosh, "tanh": cmath.tanh,
    "pi": math.pi, "E": math.e, "I": 1j, "Abs": abs,
}


def __getattr__(name: str):
    # OMEGA is a sympy symbol: made on first use, so that importing this module costs no sympy
    if name == "OMEGA":
        import sympy
        globals()["OMEGA"] = omega = sympy.Symbol("omega")
        return omega
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def lambdify_complex(args: Sequence[sympy.Symbol], expr: sympy.Expr) -> Callable:
    """``expr`` as a scalar complex128 function of ``args``."""
    import sympy
    return sympy.lambdify(args, expr, modules=[_CMATH, "math"])


def lambdify_mp(args: Sequence[sympy.Symbol], expr: sympy.Expr) -> Callable:
    """``expr`` as an mpmath function of ``args`` (precision of the caller's context)."""
    import sympy
    return sympy.lambdify(args, expr, modules="mpmath")


def characteristic_from_sympy(expr: sympy.Expr, omega: sympy.Symbol,
                              parameters: Sequence[sympy.Symbol],
                              values: Mapping[str, float], *, name: str,
                              kind: str = "quasi-polynomial", delays: tuple = (),
                              time_unit: Callable[[Mapping[str, float]], float] = lambda v: 1.0,
                              unstable_radius: Callable | None = None) -> CharacteristicEquation:
    """Build a :class:`CharacteristicEquation` from Δ(ω; p) with symbolic ∂/∂ω and ∂/∂p
    (the compiled callables come from the disk cache when it holds them)."""
    return characteristic_from_compiled(
        compiled_characteristic(expr, omega, parameters, kind), [p.name for p in parameters],
        values, name=name, kind=kind, delays=delays, time_unit=time_unit,
        unstable_radius=unstable_radius)


def compiled_characteristic(expr: sympy.Expr, omega: sympy.Symbol,
                            parameters: Sequence[sympy.Symbol], kind: str) -> dict:
    """The callables of Δ(ω; p) (``"f"``, ``"df"``, ``"dp:NAME"``, ``"f_mp"``, ``"df_mp"``,
    ``"expression"`` and, for quasi-polynomials with integer delays, ``"quasi"``), from the
    disk cache when it holds them, else generated (and stored)."""
    key = _cache_key(expr, omega, parameters, kind)
    compiled = _load(key)
    if compiled is None:
        compiled = _compile(expr, omega, parameters, kind)
        _store(key, compiled, len(parameters) + 1)
    return compiled


def characteristic_from_compiled(compiled: Mapping, parameter_names: Sequence[str],
                                 values: Mapping[str, float], *, name: str,
                                 kind: str = "quasi-polynomial", delays: tuple = (),
                                 time_unit: Callable[[Mapping[str, float]], float] = lambda v: 1.0,
                                 unstable_radius: Callable | None = None) -> CharacteristicEquation:
    """The :class:`CharacteristicEquation` of the callables of :func:`compiled_characteristic`
    (``parameter_names`` in the order of their arguments)."""
    return CharacteristicEquation(
        name=name,
        parameters=tuple(parameter_names),
        values={p: float(values[p]) for p in parameter_names},
        f=compiled["f"],
        df_domega=compiled["df"],
        df_dparams={p: compiled[f"dp:{p}"] for p in parameter_names},
        f_mp=compiled["f_mp"],
        df_domega_mp=compiled["df_mp"],
        kind=kind,
        delays=delays,
        time_unit=time_unit,
        expression=compiled["expression"],
        quasi_coefficients=compiled.get("quasi"),
        unstable_radius=unstable_radius,
    )


def radius_from_rows(rows: Callable, degree: int, parameter_names: Sequence[str]) -> Callable:
    """``(*p) -> R`` of :meth:`models.delay.DelayEquations.unstable_radius` from ``rows(*p)``,
    the coefficients of ω^0..ω^n of the principal polynomial P (first row) and of each
    delayed term's Q_k (further rows), n = ``degree``: R = max(1, Σ_j c_j/|p_n|)·(1 + 1e-9)
    with c_j = |p_j| + Σ_k |q_kj| (j < n).  ``rows`` and ``degree`` stay attached
    (``rows_and_degree``) so that the disk cache can keep them."""

    def radius(*p):
        values = [[complex(c) for c in row] for row in rows(*p)]
        leading = abs(values[0][degree])
        if not leading > 0:
            raise ValueError(f"the leading coefficient of the characteristic function "
                             f"vanishes at {dict(zip(parameter_names, p))}: "
                             "no bound on unstable roots there")
        lower = sum(abs(row[j]) for row in values for j in range(degree))
        return max(1.0, lower / leading) * (1 + 1e-9)
    radius.rows_and_degree = (rows, degree)
    return radius


def _compile(expr, omega, parameters, kind) -> dict:
    """The callables of :func:`characteristic_from_sympy`, freshly generated."""
    import sympy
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
CACHE_FORMAT = 2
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
    import sympy
    text = json.dumps([CACHE_FORMAT, sympy.__version__, sympy.srepr(expr), sympy.srepr(omega),
                       [sympy.srepr(p) for p in parameters], kind])
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def describe_function(fn) -> dict | None:
    """A lambdified function as {"source", "globals": {name: origin}}, or None when one of its
    global names cannot be traced to a module (then it is not cached).  A function rebuilt
    from the cache (:func:`rebuild_function`) is described by the entry it came from."""
    if hasattr(fn, "_motility_entry"):
        return fn._motility_entry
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


def rebuild_function(entry: dict):
    """The function described by ``entry`` (:func:`describe_function`), compiled from its
    source with its global names bound to the modules they came from."""
    tables = dict(_ORIGINS)
    namespace = {name: tables[origin][name] for name, origin in entry["globals"].items()}
    exec(compile(entry["source"], "<motility cache>", "exec"), namespace)  # noqa: S102
    fn = namespace["_lambdifygenerated"]
    fn._motility_entry = entry
    return fn


def _quasi_from(keys, fn):
    keys = [tuple(k) for k in keys]

    def coefficients(*p):
        return {k: float(v) for k, v in zip(keys, fn(*p))}
    coefficients.keys_and_function = (keys, fn)
    return coefficients


def entry_of_compiled(compiled: Mapping) -> dict | None:
    """The callables of :func:`compiled_characteristic` as a JSON-able entry, or None when one
    of them cannot be described."""
    functions = {}
    for name, fn in compiled.items():
        if name in ("expression", "quasi"):
            continue
        entry = describe_function(fn)
        if entry is None:
            return None
        functions[name] = entry
    data = {"expression": compiled["expression"], "functions": functions}
    if "quasi" in compiled:
        keys, fn = compiled["quasi"].keys_and_function
        entry = describe_function(fn)
        if entry is None:
            return None
        data["quasi"] = {"keys": [list(k) for k in keys], "function": entry}
    return data


def compiled_from_entry(data: Mapping) -> dict:
    """The inverse of :func:`entry_of_compiled` (raises on a malformed entry)."""
    out = {"expression": data["expression"]}
    for name, entry in data["functions"].items():
        out[name] = rebuild_function(entry)
    if "quasi" in data:
        out["quasi"] = _quasi_from(data["quasi"]["keys"], rebuild_function(data["quasi"]["function"]))
    return out


#: what a damaged or stale entry can raise while it is read and rebuilt
ENTRY_ERRORS = (OSError, ValueError, KeyError, IndexError, SyntaxError, NameError, TypeError,
                AttributeError)


def _checksum(payload) -> str:
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


def read_entry(path: Path, key: str):
    """The payload stored at ``path`` by :func:`write_entry` under ``key``, or None when there
    is none, or it is unreadable, of another format or key, or its checksum does not match
    (a truncated or altered file is never used)."""
    try:
        data = json.loads(path.read_text())
        if data["format"] != CACHE_FORMAT or data["key"] != key:
            return None
        payload = data["payload"]
        return payload if data["checksum"] == _checksum(payload) else None
    except ENTRY_ERRORS:
        return None


def write_entry(path: Path, key: str, payload) -> None:
    """Write ``payload`` with its key and checksum, atomically (concurrent processes see all or
    nothing); a read-only or full disk only costs speed."""
    try:
        data = {"format": CACHE_FORMAT, "key": key, "checksum": _checksum(payload), "payload": payload}
    except (TypeError, ValueError):   # not JSON-able: nothing is cached
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.tmp")
        partial.write_text(json.dumps(data))
        partial.replace(path)
    except OSError:
        pass


def _load(key: str) -> dict | None:
    directory = cache_directory()
    if directory is None:
        return None
    payload = read_entry(directory / f"characteristic-{key}.json", key)
    if payload is None:
        return None
    try:
        return compiled_from_entry(payload)
    except ENTRY_ERRORS:
        return None          # stale entry: compile afresh (and overwrite it)


def _store(key: str, compiled: dict, n_args: int) -> None:
    """Write ``compiled`` if every function can be described and its rebuilt copy gives the
    same values at a random test point (else nothing is written)."""
    directory = cache_directory()
    if directory is None:
        return
    data = entry_of_compiled(compiled)
    if data is None or not compiled_agrees(data, compiled, n_args):
        return
    write_entry(directory / f"characteristic-{key}.json", key, data)


def compiled_agrees(data: Mapping, compiled: Mapping, n_args: int) -> bool:
    """Whether the functions rebuilt from ``data`` (:func:`entry_of_compiled`) give the values
    of ``compiled`` at a random test point (ω and ``n_args - 1`` parameters)."""
    rng = random.Random(0)
    point = [complex(rng.uniform(0.1, 0.9), rng.uniform(0.1, 0.9))] + \
        [rng.uniform(0.2, 0.8) for _ in range(n_args - 1)]
    try:
        for name, entry in data["functions"].items():
            fresh, rebuilt = compiled[name], rebuild_function(entry)
            if name.endswith("_mp"):
                with mpmath.workdps(30):
                    args = [mpmath.mpc(point[0])] + [mpmath.mpf(v) for v in point[1:]]
                    if fresh(*args) != rebuilt(*args):
                        return False
            elif fresh(*point) != rebuilt(*point):
                return False
        if "quasi" in data:
            rebuilt = _quasi_from(data["quasi"]["keys"], rebuild_function(data["quasi"]["function"]))
            if rebuilt(*point[1:]) != compiled["quasi"](*point[1:]):
                return False
    except (ArithmeticError, ValueError, TypeError, NameError):
        return False
    return True


def quasi_coefficients(expr: sympy.Expr, omega: sympy.Symbol, parameters: Sequence[sympy.Symbol]):
    """``(*p) -> {(m, n): p_mn}`` for Δ = Σ p_mn ω^m e^{nω}, or None when the delays are not
    integers (incommensurate or symbolic)."""
    import sympy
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


__all__ = ["OMEGA", "cache_directory", "characteristic_from_compiled", "characteristic_from_sympy",
           "compiled_characteristic", "lambdify_complex", "lambdify_mp", "radius_from_rows"]
