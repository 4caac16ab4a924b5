"""A model's derivation kept on disk, so that a fresh process needs no sympy.

A model written with :class:`models.delay.DelayEquations` derives, in every fresh process,
its characteristic function (linearisation, determinant, quasi-polynomial split), the proven
radius of its unstable roots, and the time stepper's right-hand side with its first three
derivatives (for the normal form), then generates code for each: with sympy's own import,
about a second before the first number.  None of that depends on the parameter values.

A :class:`Derivation` names the function that builds a model's equations and keeps these
products as generated source text in :func:`models.compile.cache_directory`, keyed by

- the text of the module that defines the equations and of the code that derives them
  (``models/delay.py``, ``models/compile.py``, this file): a change to either derives again;
- the parameters' names and sympy assumptions (the parameters' symbolic form), given as
  data so that the key is known before sympy is;
- sympy's version and the entry format.

A process that finds a matching entry rebuilds the functions from their text
(:class:`CompiledEquations`) without importing sympy.  An entry is used only when its
checksum matches (a truncated or altered file is derived again and overwritten), and is
written only when every function rebuilt from it gives the values of the freshly generated
one at a test point.  Equations whose equilibrium holds only at some parameter values (it
fixes those parameters, :meth:`models.delay.DelayEquations.require_equilibrium`) are not
cached: they are served by their sympy object, as before.
"""
from __future__ import annotations

import hashlib
import importlib.util
import json
import random
import sys
import weakref
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np

from continuation.equation.delay_system import DelaySystem
from models.compile import (ENTRY_ERRORS, cache_directory, characteristic_from_compiled,
                            compiled_agrees, compiled_characteristic, compiled_from_entry,
                            describe_function, entry_of_compiled, radius_from_rows, read_entry,
                            rebuild_function, write_entry)

#: bump when what an entry holds changes
DERIVATION_FORMAT = 1

#: the modules whose text decides what a derivation produces, besides the model's own
_DERIVING_MODULES = ("models.delay", "models.compile", "models.derived")


@dataclass(frozen=True)
class Derivation:
    """The equations of a model, built by ``build`` and compiled once per machine.

    Parameters
    ----------
    name : str
        What the entry is called (``"pendulum (3.5)"``).
    build : callable
        ``build() -> DelayEquations`` (sympy); called only when no cached entry matches, or
        for the symbolic objects themselves (:meth:`equations`).
    module : str
        The module that defines ``build`` (its text is part of the key).
    parameters : tuple of str
        The names of ``build()``'s parameters, in order.
    assumptions : tuple of (str, bool)
        Their sympy assumptions (``(("positive", True),)``).
    """

    name: str
    build: Callable
    module: str
    parameters: tuple[str, ...]
    assumptions: tuple[tuple[str, bool], ...] = ()
    #: the key from the sources as they are when the derivation is defined (its module
    #: imported), so that an entry is filed under the text of the code that derives it
    _key: str | None = field(init=False, compare=False, repr=False, default=None)

    def __post_init__(self):
        object.__setattr__(self, "_key", self._key_now())

    def equations(self):
        """The symbolic :class:`models.delay.DelayEquations` (imports sympy)."""
        return self.build()

    def compiled(self):
        """An object with ``characteristic(values, *, name, time_unit)`` and
        ``delay_system(values, *, name, time_unit, derivatives)``: the cached
        :class:`CompiledEquations` when there is one, else the one just derived (and stored),
        or the symbolic equations themselves when they cannot be cached.  Once per process."""
        return _compiled(self)

    def key(self) -> str | None:
        """The cache key: the deriving code's and model's source, the parameters' symbolic
        form, sympy's version and the format (as they were when the derivation was defined);
        None when a source file cannot be read (then nothing is cached)."""
        return self._key

    def _key_now(self) -> str | None:
        try:
            texts = [_source_text(name) for name in (self.module, *_DERIVING_MODULES)]
        except (OSError, ValueError, ImportError):
            return None
        material = json.dumps([DERIVATION_FORMAT, self.name, list(self.parameters),
                               [list(a) for a in self.assumptions], _sympy_version(),
                               [hashlib.sha256(t).hexdigest() for t in texts]])
        return hashlib.sha256(material.encode()).hexdigest()[:32]

    def path(self) -> Path | None:
        """Where the entry is kept (None: no cache directory, or no key)."""
        directory = cache_directory()
        if directory is None or self.key() is None:
            return None
        return directory / f"derivation-{self.key()}.json"


@cache
def _compiled(derivation: Derivation):
    path = derivation.path()
    if path is not None:
        key = derivation.key()
        payload = read_entry(path, key)
        if payload is not None:
            try:
                return CompiledEquations.from_entry(payload, derivation.equations)
            except ENTRY_ERRORS:
                pass               # stale entry: derive again and overwrite it
    equations = derivation.equations()
    compiled = CompiledEquations.from_equations(equations)
    if compiled is None:
        return equations
    if path is not None:
        entry = compiled.entry()
        # a source edited while this process ran: the entry would not match its key
        unchanged = derivation._key_now() == key
        if entry is not None and unchanged and compiled.agrees_with(entry):
            write_entry(path, key, entry)
    return compiled


def _source_text(module: str) -> bytes:
    loaded = sys.modules.get(module)
    origin = getattr(loaded, "__file__", None)
    if origin is None:
        spec = importlib.util.find_spec(module)
        origin = None if spec is None else spec.origin
    if origin is None:
        raise ValueError(f"derivation: no source file for module {module!r}")
    return Path(origin).read_bytes()


def _sympy_version() -> str:
    """sympy's version, read without importing it."""
    spec = importlib.util.find_spec("sympy")
    release = None if spec is None or spec.origin is None else Path(spec.origin).with_name("release.py")
    try:
        return release.read_text()
    except (AttributeError, OSError):
        return "unknown"


class CompiledEquations:
    """What :class:`models.delay.DelayEquations` gives the engine, as compiled functions only.

    Built from the symbolic equations (:meth:`from_equations`) or from a cache entry
    (:meth:`from_entry`); both serve :meth:`characteristic` and :meth:`delay_system` with the
    same generated code, hence the same numbers.  Only for equations whose equilibrium holds
    at every parameter value.
    """

    def __init__(self, parameters: Sequence[str], characteristic: Mapping, delays: Sequence[str],
                 radius: Callable | None, stepper: Mapping, derivatives: Mapping,
                 symbolic: Callable):
        self.parameters = tuple(parameters)
        self._characteristic = dict(characteristic)
        self.delays = tuple(delays)
        self._radius = radius
        self._stepper = dict(stepper)
        self._derivatives = dict(derivatives)
        self._symbolic = symbolic

    @classmethod
    def from_equations(cls, equations) -> "CompiledEquations | None":
        """The compiled products of ``equations`` (a DelayEquations), or None when its
        equilibrium does not hold identically in the parameters."""
        if any(r != 0 for r in equations.check_equilibrium()):
            return None
        from models.compile import OMEGA
        stepper, derivatives = equations.stepper_functions()
        return cls(
            parameters=[p.name for p in equations.parameters],
            characteristic=compiled_characteristic(equations.characteristic_expression(), OMEGA,
                                                   list(equations.parameters), "quasi-polynomial"),
            delays=[str(d) for d in equations.delays],
            radius=equations.unstable_radius(equations.parameters),
            stepper=stepper, derivatives=derivatives, symbolic=lambda: equations)

    @classmethod
    def from_entry(cls, entry: Mapping, symbolic: Callable) -> "CompiledEquations":
        """The inverse of :meth:`entry` (raises on a malformed entry); ``symbolic()`` gives
        the sympy equations where compiled code cannot evaluate a derivative."""
        radius = entry["radius"]
        stepper = entry["stepper"]
        derivatives = entry["derivatives"]
        return cls(
            parameters=entry["parameters"],
            characteristic=compiled_from_entry(entry["characteristic"]),
            delays=entry["delays"],
            radius=None if radius is None else radius_from_rows(
                rebuild_function(radius["rows"]), int(radius["degree"]), entry["parameters"]),
            stepper={"rhs": rebuild_function(stepper["rhs"]),
                     "lags": [rebuild_function(f) for f in stepper["lags"]],
                     "equilibrium": rebuild_function(stepper["equilibrium"]),
                     "names": tuple(stepper["names"])},
            derivatives={**{k: int(derivatives[k]) for k in ("rows", "n", "size")},
                         **{k: rebuild_function(derivatives[k]) for k in ("first", "second", "third")},
                         "second_index": [tuple(i) for i in derivatives["second_index"]],
                         "third_index": [tuple(i) for i in derivatives["third_index"]]},
            symbolic=symbolic)

    def entry(self) -> dict | None:
        """This object as a JSON-able cache entry, or None when a function cannot be
        described (then nothing is cached)."""
        def described(fn):
            found = describe_function(fn)
            if found is None:
                raise LookupError
            return found
        try:
            radius = None
            if self._radius is not None:
                rows, degree = self._radius.rows_and_degree
                radius = {"rows": described(rows), "degree": int(degree)}
            characteristic = entry_of_compiled(self._characteristic)
            if characteristic is None:
                return None
            s, d = self._stepper, self._derivatives
            entry = {"parameters": list(self.parameters), "characteristic": characteristic,
                    "delays": list(self.delays), "radius": radius,
                    "stepper": {"rhs": described(s["rhs"]), "lags": [described(f) for f in s["lags"]],
                                "equilibrium": described(s["equilibrium"]), "names": list(s["names"])},
                    "derivatives": {"rows": d["rows"], "n": d["n"], "size": d["size"],
                                    "first": described(d["first"]), "second": described(d["second"]),
                                    "third": described(d["third"]),
                                    "second_index": [list(i) for i in d["second_index"]],
                                    "third_index": [list(i) for i in d["third_index"]]}}
            json.dumps(entry)   # every value plain (a sympy Integer would not be)
            return entry
        except (LookupError, AttributeError, TypeError, ValueError):
            return None

    def agrees_with(self, entry: Mapping) -> bool:
        """Whether every function rebuilt from ``entry`` gives this object's values at a
        random test point (state and parameters in (0.2, 0.8))."""
        if not compiled_agrees(entry["characteristic"], self._characteristic, len(self.parameters) + 1):
            return False
        rng = random.Random(1)
        p = [rng.uniform(0.2, 0.8) for _ in self.parameters]
        d = self._derivatives
        state = [rng.uniform(0.2, 0.8) for _ in range(d["size"])]   # every state at every lag
        pairs = [(self._stepper["rhs"], entry["stepper"]["rhs"], state + p),
                 (self._stepper["equilibrium"], entry["stepper"]["equilibrium"], p)]
        pairs += [(f, e, p) for f, e in zip(self._stepper["lags"], entry["stepper"]["lags"])]
        pairs += [(d[k], entry["derivatives"][k], state + p) for k in ("first", "second", "third")]
        if self._radius is not None:
            pairs.append((self._radius.rows_and_degree[0], entry["radius"]["rows"], p))
        try:
            return all(fresh(*args) == rebuild_function(described)(*args)
                       for fresh, described, args in pairs)
        except (ArithmeticError, ValueError, TypeError, NameError):
            return False

    # -- what DelayEquations gives -------------------------------------------------------------
    def characteristic(self, values: Mapping[str, float], *, name: str, time_unit=lambda v: 1.0):
        """The :class:`continuation.CharacteristicEquation` at ``values``
        (:meth:`models.delay.DelayEquations.characteristic`)."""
        return characteristic_from_compiled(self._characteristic, self.parameters, values,
                                            name=name, kind="quasi-polynomial", delays=self.delays,
                                            time_unit=time_unit, unstable_radius=self._radius)

    def delay_system(self, values: Mapping[str, float], *, name: str, time_unit: float = 1.0,
                     derivatives: bool = True) -> DelaySystem:
        """The nonlinear system for the time stepper (:meth:`models.delay.DelayEquations.delay_system`)."""
        p = [float(values[q]) for q in self.parameters]
        return delay_system_from_forms(self._stepper, self._derivatives if derivatives else None, p,
                                       name=name, time_unit=time_unit,
                                       symbolic=lambda which, args:
                                       self._symbolic().symbolic_derivatives_at(which, args))


def delay_system_from_forms(stepper: Mapping, derivatives: Mapping | None, parameter_values,
                            *, name: str, time_unit: float, symbolic: Callable) -> DelaySystem:
    """The :class:`DelaySystem` at ``parameter_values`` from the compiled right-hand side,
    lags and equilibrium (``stepper``) and, unless None, the compiled derivatives
    (:func:`derivative_forms_at`).

    ``symbolic(which, args)`` evaluates derivatives ``which`` (``"first"``, ``"second"``,
    ``"third"``) without the compiled code, for functions that code lacks (``sign`` from
    ``Abs``, say).
    """
    p = list(parameter_values)
    lag_values = [float(f(*p)) for f in stepper["lags"]]
    rhs = float_kernel(stepper["rhs"], len(stepper["names"]), len(lag_values), p)
    equilibrium = [float(v) for v in stepper["equilibrium"](*p)]
    jac = second = third = None
    if derivatives is not None:
        jac, second, third = derivative_forms_at(derivatives, equilibrium, p, symbolic)
    return DelaySystem(name=name, state_names=stepper["names"], delays=tuple(lag_values), rhs=rhs,
                       equilibrium=np.array(equilibrium), time_unit=time_unit,
                       jacobians=jac, second=second, third=third)


def float_kernel(rhs_numeric: Callable, n: int, k: int, parameter_values):
    """The generated right-hand side ``rhs_numeric(*x, *x(t − τ_1), ..., *p)`` (``math``
    functions on floats) as a :class:`~continuation.dde.kernel.FloatKernel` with the
    parameters bound: the stepper calls it on Python floats from its stage code (a few
    hundred ns a call, where packing and unpacking ndarrays cost a microsecond or more), and
    every other consumer through the ndarray contract.

    The kernel is the generated function's own body re-bound (:func:`_kernel_factory`): the
    states unpacked from the lists the stepper passes and the parameters as closure
    constants, which halves the cost of a call against forwarding ``n (k + 1) + len(p)``
    arguments; a function whose source cannot be read is forwarded to instead.

    Parameters
    ----------
    rhs_numeric : callable
        The lambdified right-hand side, n states at each of the k + 1 lags, then parameters.
    n, k : int
        Number of states, number of delays.
    parameter_values : sequence of float
    """
    from continuation.dde.kernel import FloatKernel   # the stepper's package: only when used
    p = tuple(float(v) for v in parameter_values)
    factory = _kernel_factory(rhs_numeric, n, k, len(p))
    if factory is not None:
        # the same body as statements too, which the stepper writes into its stage code
        return FloatKernel(factory(*p), n, inline=(factory.inline_source, p))
    # forwarding, one closure per common number of delays: no flattening loop in the call
    if k == 0:
        def kernel(t, x, x_delayed):
            return rhs_numeric(*x, *p)
    elif k == 1:
        def kernel(t, x, x_delayed):
            return rhs_numeric(*x, *x_delayed[0], *p)
    elif k == 2:
        def kernel(t, x, x_delayed):
            return rhs_numeric(*x, *x_delayed[0], *x_delayed[1], *p)
    else:
        def kernel(t, x, x_delayed):
            return rhs_numeric(*x, *[v for row in x_delayed for v in row], *p)
    return FloatKernel(kernel, n)


#: generated function -> {(n, k, number of parameters): factory or None}; weak, so that
#: equations made and dropped in a loop do not accumulate
_FACTORIES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _kernel_factory(rhs_numeric: Callable, n: int, k: int, n_parameters: int):
    """``factory(*p) -> kernel(t, x, x_delayed)`` made from the source of ``rhs_numeric`` (a
    lambdified ``def f(z_0_0, ..., y, ...): <body>``): the same body inside
    ``def kernel(t, x, x_delayed)`` that first unpacks ``x`` and each ``x_delayed[j]`` into
    the argument names, nested in ``def factory(<parameter names>)``.  The body is not
    changed, so the kernel computes exactly what ``rhs_numeric`` does; the factory's
    ``inline_source`` is that body as an :class:`~continuation.dde.kernel.InlineSource`.
    None when the source is unavailable or not of that form.  Kept per function (built once
    per process)."""
    import ast
    import inspect

    from continuation.dde.kernel import InlineSource
    key = (n, k, n_parameters)
    try:
        known = _FACTORIES.setdefault(rhs_numeric, {})
    except TypeError:   # not weak-referenceable: build afresh each time
        known = {}
    if key in known:
        return known[key]
    factory = None
    try:
        entry = getattr(rhs_numeric, "_motility_entry", None)
        source = entry["source"] if entry else inspect.getsource(rhs_numeric)
        tree = ast.parse(source)
        fn = tree.body[0] if len(tree.body) == 1 else None
        args = fn.args if isinstance(fn, ast.FunctionDef) else None
        if (args is not None and not (args.vararg or args.kwarg or args.kwonlyargs
                                      or args.posonlyargs or args.defaults)
                and len(args.args) == n * (k + 1) + n_parameters):
            names = [a.arg for a in args.args]
            lines = [f"def factory({', '.join(names[n * (k + 1):]) or ''}):",
                     "    def kernel(t, x, x_delayed):",
                     f"        {', '.join(names[:n])}, = x"]
            for j in range(k):
                lines.append(f"        {', '.join(names[n * (j + 1): n * (j + 2)])}, "
                             f"= x_delayed[{j}]")
            body = "\n".join("        " + line for stmt in fn.body
                             for line in ast.unparse(stmt).splitlines())
            text = "\n".join(lines) + "\n" + body + "\n    return kernel\n"
            namespace = dict(rhs_numeric.__globals__)
            exec(compile(text, "<generated kernel>", "exec"), namespace)  # noqa: S102
            factory = namespace["factory"]
            factory.inline_source = InlineSource(
                arguments=tuple(names[: n * (k + 1)]), parameters=tuple(names[n * (k + 1):]),
                body="\n".join(ast.unparse(stmt) for stmt in fn.body),
                namespace=rhs_numeric.__globals__)
    except (OSError, TypeError, SyntaxError, KeyError, IndexError):
        factory = None
    known[key] = factory
    return factory


def _evaluate(derivatives: Mapping, which: str, args, symbolic: Callable):
    try:
        return derivatives[which](*args)
    except (NameError, TypeError):
        return symbolic(which, args)


def derivative_forms_at(derivatives: Mapping, equilibrium, parameter_values, symbolic: Callable):
    """Jacobians per lag and the bilinear/trilinear forms at the equilibrium (the state equal
    to ``equilibrium`` at every lag), from the compiled first, second and third derivatives
    (``first``, ``second`` with ``second_index``, ``third`` with ``third_index``, of ``rows``
    lags of ``n`` states, ``size`` = rows·n arguments before the parameters)."""
    rows, n, size = derivatives["rows"], derivatives["n"], derivatives["size"]
    args = list(equilibrium) * rows + list(parameter_values)
    first = np.array(_evaluate(derivatives, "first", args, symbolic), dtype=float).reshape(n, size)
    hess = np.zeros((n, size, size))
    for (i, a, b), value in zip(derivatives["second_index"],
                                _evaluate(derivatives, "second", args, symbolic)):
        hess[i, a, b] = hess[i, b, a] = float(value)
    tens = np.zeros((n, size, size, size))
    for (i, a, b, c), value in zip(derivatives["third_index"],
                                   _evaluate(derivatives, "third", args, symbolic)):
        for perm in {(a, b, c), (a, c, b), (b, a, c), (b, c, a), (c, a, b), (c, b, a)}:
            tens[(i,) + perm] = float(value)
    jacobians = tuple(first[:, j * n:(j + 1) * n] for j in range(rows))

    def second(u, v):
        return np.einsum("iab,a,b->i", hess, np.ravel(u), np.ravel(v))

    def third(u, v, w):
        return np.einsum("iabc,a,b,c->i", tens, np.ravel(u), np.ravel(v), np.ravel(w))

    return jacobians, second, third


__all__ = ["CompiledEquations", "Derivation", "delay_system_from_forms", "derivative_forms_at"]
