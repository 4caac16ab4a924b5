"""Straight-line stage code on Python floats, generated per (tableau, dimension).

For a small system (a pendulum has n = 2) one numpy call costs more than the arithmetic it
does, so the stepper's array engine spends most of a step in call overhead.  This module writes
the stages of one step as a Python function of scalar locals — ``k3_1`` is component 1 of stage
3 — with the tableau's nonzero coefficients as literals, so an attempt is plain float
arithmetic and the right-hand-side calls:

- ``attempt(rhs, t, h, y, k0, d, atol, rtol) -> (norm, y_new, stages)``: the stages through
  the FSAL one (whose state is y_new), and the error norm of the pair (RMS, or DOP853's
  combination ‖e₅‖²/√(‖e₅‖² + 0.01‖e₃‖²)), NaN when y_new is not finite;
- ``finish(rhs, t, h, y, stages, d) -> stages``: the dense-output-only stages of an accepted
  step appended to ``stages`` (a flat tuple, stage-major).

There is a second pair, ``attempt_lookup(rhs, t, h, y, k0, steps, ptr, minus_delays, atol,
rtol)`` and ``finish_lookup(rhs, t, h, y, stages, steps, ptr, minus_delays)``, which computes the delayed values itself from the history's steps as tuples
of floats (:attr:`~continuation.dde.solution.Solution.float_steps`): for each delay the stage
times t + c_i h − τ_j in increasing order, the step holding each found by walking forward from
the one found last (``ptr[j]``, kept between calls: the delays are constant and t only
grows), and the step polynomial x_c = y_c + hθ Σ_p r_cp θ^(p−1) evaluated by Horner's rule on
floats.  For two components and
DOP853's 15 delayed stages that is half the cost of numpy's batched lookup, whose time is all
per-call overhead at this size.  Only the stages an attempt needs are looked up (the
dense-output-only ones after acceptance).  For an ndarray right-hand side their ``rhs`` is
``(function, x, x_delayed, x_delayed.ravel())``: arrays of the solver's own, (n,) and (k, n),
refilled before each call (the function must not keep them; it is called on a fresh state per
stage otherwise).

``rhs`` is called either with floats (a :class:`~continuation.dde.kernel.FloatKernel`'s
function: a list of n floats and the delayed values as k lists of n floats, returning n floats)
or with arrays (the :class:`~continuation.equation.delay_system.DelaySystem` contract: an
ndarray (n,) and the (k, n) delayed values, returning an ndarray (n,), read back with
``tolist``).  ``d[i]`` holds stage i's delayed values in the matching form.  The formulas are
those of :class:`~continuation.dde.stepper.RungeKuttaDDE`'s array engine; only the order of a
few roundings differs.

A kernel that carries its formulas (:class:`~continuation.dde.kernel.InlineSource`) gets the
same four functions with those formulas written into each stage (:func:`inline_stages`): no
call, no lists per stage, its parameters as locals (the first argument, ``rhs``, is then the
tuple of their values), and only the delayed components the formulas read looked up.
"""
from __future__ import annotations

import ast
import math
from functools import lru_cache

import numpy as np

from continuation.dde.kernel import InlineSource
from continuation.dde.tableau import ButcherTableau


def _linear(coefficients, names) -> str:
    """'c0*n0 + c1*n1 + ...' over the nonzero coefficients (repr: exact literals)."""
    terms = [f"{float(c)!r}*{name}" for c, name in zip(coefficients, names) if c != 0.0]
    return " + ".join(terms) if terms else "0.0"


def _horner(names: list[str], theta: str) -> str:
    """Σ_p names[p] θ^p by Horner's rule."""
    expr = names[-1]
    for name in reversed(names[:-1]):
        expr = f"({expr})*{theta} + {name}"
    return expr


def _delayed_names(i: int, j: int, n: int) -> list[str]:
    return [f"x{i}_{j}_{c}" for c in range(n)]


def _lookup_lines(tab: ButcherTableau, stages, n: int, k: int, store: bool,
                  used: set | None = None) -> list[str]:
    """Lines setting ``x{i}_{j}_{c}`` = x_c(t + c_i h − τ_j) for the given stages, from the
    step tuples ``steps`` (see the module docstring); ``store``: write back ``ptr``;
    ``used``: only these (j, c) (default all)."""
    degree = tab.dense.shape[1]
    # a row: start, end, 1/h, h, y_c, then r_c1..r_cd per component (Solution.float_steps)
    values = [f"v{c}" for c in range(n)]
    coefs = [f"a{c}_{p}" for c in range(n) for p in range(1, degree + 1)]
    unpack = f"st, en, ih, hh, {', '.join(values + coefs)}, = steps[i]"
    order = sorted(stages, key=lambda i: (float(tab.c[i]), i))
    lines = []
    for j in range(k):
        if used is not None and not any((j, c) in used for c in range(n)):
            continue
        lines += [f"    i = ptr[{j}]",
                  f"    {unpack}",
                  f"    b = t + md_{j}",
                  "    while b > en:",
                  "        i += 1",
                  f"        {unpack}"]
        if store:
            lines.append(f"    ptr[{j}] = i")
        previous = None
        for i in order:
            c_i = float(tab.c[i])
            if previous is not None and float(tab.c[previous]) == c_i:   # DOP853's c = 1 twice
                lines += [f"    {name} = {earlier}" for name, earlier, c in zip(
                    _delayed_names(i, j, n), _delayed_names(previous, j, n), range(n))
                    if used is None or (j, c) in used]
                continue
            previous = i
            lines.append(f"    s = b + {c_i!r}*h" if c_i else "    s = b")
            lines += ["    while s > en:",
                      "        i += 1",
                      f"        {unpack}",
                      "    th = (s - st)*ih",
                      "    w = th*hh"]
            for c, name in enumerate(_delayed_names(i, j, n)):
                if used is not None and (j, c) not in used:
                    continue
                poly = _horner(coefs[c * degree:(c + 1) * degree], "th")
                lines.append(f"    {name} = v{c} + w*({poly})")
    return lines


class _Inliner:
    """The statements of an :class:`InlineSource` rewritten for one stage: the state and the
    delayed values renamed to the stage's locals, the parameters to ``_p{m}``, the
    statements' own names suffixed with the stage, the final ``return`` made assignments to
    ``k{i}_c``; ``v**2`` of a name written ``v*v`` (the same correctly rounded product,
    without a call to pow).  Arithmetic on parameters alone (``beta*tau2``, ``-y``: a
    subtree of operators, parameters and numbers) is computed once per call into ``_c{m}``;
    Python evaluates the subtree the same way in either place, so the result is the same to
    the bit.  Raises ValueError for statements it does not take."""

    _REFUSED = (ast.Lambda, ast.ListComp, ast.SetComp, ast.DictComp, ast.GeneratorExp,
                ast.NamedExpr, ast.Yield, ast.YieldFrom, ast.Await, ast.Global, ast.Nonlocal,
                ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Starred, ast.Delete)

    def __init__(self, source: InlineSource, n: int, k: int):
        if len(source.arguments) != n * (k + 1):
            raise ValueError(f"the inline source has {len(source.arguments)} arguments; "
                             f"{n * (k + 1)} expected (n = {n}, k = {k})")
        tree = ast.parse(source.body)
        body = tree.body
        if not body or not isinstance(body[-1], ast.Return) or body[-1].value is None:
            raise ValueError("the inline source must end in a return of the derivatives")
        for stmt in body[:-1]:
            if not (isinstance(stmt, ast.Assign) and all(isinstance(t, ast.Name)
                                                         for t in stmt.targets)):
                raise ValueError("the inline source may only assign to plain names")
        if any(isinstance(node, self._REFUSED) for node in ast.walk(tree)):
            raise ValueError("the inline source uses a construct that cannot be inlined")
        self.source, self.n, self.k = source, n, k
        self.assigned = {t.id for stmt in body[:-1] for t in stmt.targets}
        names = list(source.arguments) + list(source.parameters) + [source.time]
        if len(set(names)) != len(names) or self.assigned & set(names):
            raise ValueError("the inline source's arguments, parameters and time need distinct "
                             "names that its statements do not assign")
        read = {node.id for node in ast.walk(tree)
                if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load)}
        own = set(source.arguments) | set(source.parameters) | self.assigned | {source.time}
        self.free = read - own   # global names: functions and constants of the namespace
        self.used = {(j, c) for j in range(k) for c in range(n)
                     if source.arguments[n * (j + 1) + c] in read}
        self.uses_time = source.time is not None and source.time in read
        self.body, self.hoisted = self._hoist(body, set(source.parameters))

    @staticmethod
    def _hoist(body, parameters: set):
        """``body`` with its parameter-only operator subtrees replaced by ``_c{m}``, and the
        subtrees' sources in that order."""
        hoisted: dict[str, str] = {}

        def parameter_only(node) -> bool:
            nodes = list(ast.walk(node))
            return (all(isinstance(x, (ast.BinOp, ast.UnaryOp, ast.Name, ast.Constant,
                                       ast.operator, ast.unaryop, ast.expr_context))
                        for x in nodes)
                    and all(x.id in parameters for x in nodes if isinstance(x, ast.Name))
                    and any(isinstance(x, ast.Name) for x in nodes))

        class Hoist(ast.NodeTransformer):
            def visit(self, node):
                if isinstance(node, (ast.BinOp, ast.UnaryOp)) and parameter_only(node):
                    name = hoisted.setdefault(ast.unparse(node), f"_c{len(hoisted)}")
                    return ast.copy_location(ast.Name(name, ast.Load()), node)
                return super().visit(node)

        body = [Hoist().visit(ast.parse(ast.unparse(stmt)).body[0]) for stmt in body]
        return body, list(hoisted)

    def parameter_line(self) -> list[str]:
        """The parameters unpacked from ``rhs`` and the parameter-only subtrees computed."""
        params = self.source.parameters
        if not params:
            return []
        rename = {p: f"_p{m}" for m, p in enumerate(params)}

        class Rename(ast.NodeTransformer):
            def visit_Name(self, node):
                return ast.copy_location(ast.Name(rename.get(node.id, node.id), node.ctx), node)

        lines = [f"    {', '.join(rename.values())}, = rhs"]
        for m, text in enumerate(self.hoisted):
            lines.append(f"    _c{m} = {ast.unparse(Rename().visit(ast.parse(text, mode='eval')).body)}")
        return lines

    def lines(self, i: int, state: str, time: str) -> list[str]:
        src, n = self.source, self.n
        rename = dict(zip(src.arguments[:n], (f"{state}_{c}" for c in range(n))))
        for j in range(self.k):
            rename.update(zip(src.arguments[n * (j + 1): n * (j + 2)], _delayed_names(i, j, n)))
        rename.update({p: f"_p{m}" for m, p in enumerate(src.parameters)})
        rename.update({name: f"{name}_s{i}" for name in self.assigned})
        lines = []
        if self.uses_time:
            rename[src.time] = f"_t{i}"
            lines.append(f"    _t{i} = {time}")

        class Rename(ast.NodeTransformer):
            def visit_Name(self, node):
                return ast.copy_location(ast.Name(rename.get(node.id, node.id), node.ctx), node)

            def visit_BinOp(self, node):
                self.generic_visit(node)
                if (isinstance(node.op, ast.Pow) and isinstance(node.left, ast.Name)
                        and isinstance(node.right, ast.Constant) and node.right.value == 2):
                    return ast.copy_location(ast.BinOp(node.left, ast.Mult(), node.left), node)
                return node

        stmts = [Rename().visit(ast.parse(ast.unparse(stmt)).body[0]) for stmt in self.body]
        for stmt in stmts[:-1]:
            lines.append("    " + ast.unparse(stmt))
        value = stmts[-1].value
        outs = [f"k{i}_{c}" for c in range(n)]
        if isinstance(value, (ast.List, ast.Tuple)) and len(value.elts) == n:
            lines += [f"    {out} = {ast.unparse(e)}" for out, e in zip(outs, value.elts)]
        else:
            lines.append(f"    {', '.join(outs)}, = {ast.unparse(value)}")
        return lines


def _stage_lines(tab: ButcherTableau, n: int, k: int, i: int, mode: str, state: str,
                 inliner: _Inliner | None = None) -> list[str]:
    """Lines evaluating stage i: its state (in locals ``{state}_c``) and ``k{i}_c``.  ``mode``:
    "arrays" (ndarray rhs, delayed values d[i]), "arrays_lookup" (ndarray rhs, delayed values
    in locals), "floats" (float rhs, d[i]) or "lookup" (float rhs, delayed values in locals);
    with ``inliner`` the right-hand side's statements take the
    place of its call."""
    lines = []
    for comp in range(n):
        combo = _linear(tab.a[i, :i], [f"k{j}_{comp}" for j in range(i)])
        lines.append(f"    {state}_{comp} = y_{comp} + h*({combo})")
    args = ", ".join(f"{state}_{comp}" for comp in range(n))
    outs = ", ".join(f"k{i}_{comp}" for comp in range(n))
    time = f"t + {float(tab.c[i])!r}*h"
    if inliner is not None:
        if mode == "floats" and k:
            rows = ", ".join("(" + ", ".join(_delayed_names(i, j, n)) + ",)" for j in range(k))
            lines.append(f"    {rows}, = d[{i}]")
        return lines + inliner.lines(i, state, time)
    if mode == "arrays":
        lines.append(f"    {outs}, = rhs({time}, _array([{args}]), d[{i}]).tolist()")
    elif mode == "arrays_lookup":
        # the solver's own arrays, refilled per stage (cheaper than two new arrays a call)
        lines += [f"    xb[{comp}] = {state}_{comp}" for comp in range(n)]
        lines += [f"    dfl[{j * n + comp}] = {name}" for j in range(k)
                  for comp, name in enumerate(_delayed_names(i, j, n))]
        lines.append(f"    {outs}, = f({time}, xb, {'db' if k else '_no_delays'}).tolist()")
    elif mode == "floats":
        lines.append(f"    {outs}, = rhs({time}, [{args}], d[{i}])")
    else:
        delayed = ", ".join("[" + ", ".join(_delayed_names(i, j, n)) + "]" for j in range(k))
        lines.append(f"    {outs}, = rhs({time}, [{args}], [{delayed}])")
    return lines


def _attempt_source(tab: ButcherTableau, n: int, k: int, mode: str,
                    inliner: _Inliner | None = None) -> list[str]:
    main = tab.stages - tab.extra_stages
    fsal = tab.fsal_stage
    ys = ", ".join(f"y_{c}" for c in range(n))
    k0 = ", ".join(f"k0_{c}" for c in range(n))
    main_stages = ", ".join(f"k{i}_{c}" for i in range(main) for c in range(n))
    if mode.endswith("lookup"):
        lines = [f"def attempt_lookup(rhs, t, h, y, k0, steps, ptr, minus_delays, atol, rtol):"]
        if k:
            lines.append(f"    {', '.join(f'md_{j}' for j in range(k))}, = minus_delays")
    else:
        lines = ["def attempt(rhs, t, h, y, k0, d, atol, rtol):"]
    lines += [f"    {ys}, = y", f"    {k0}, = k0"] + _rhs_lines(mode, inliner)
    if mode.endswith("lookup"):
        lines += _lookup_lines(tab, range(1, main), n, k, store=True,
                               used=None if inliner is None else inliner.used)
    for i in range(1, main):
        lines += _stage_lines(tab, n, k, i, mode, "yn" if i == fsal else "u", inliner)
    # Error estimate e·K scaled by atol + rtol max(|y|, |y_new|), component by component.
    for c in range(n):
        lines.append(f"    a = abs(y_{c}); b = abs(yn_{c})")
        lines.append(f"    sc = atol + rtol*(a if a > b else b)")
        # sc = 0 (atol = 0 at an exact zero): not finite, as the array engine's 0/0 is.
        names = [f"k{j}_{c}" for j in range(main)]
        lines.append(f"    e_{c} = ({_linear(tab.error_weights[:main], names)})/sc if sc else _nan")
        if tab.error_weights_low is not None:
            low = _linear(tab.error_weights_low[:main], names)
            lines.append(f"    l_{c} = ({low})/sc if sc else _nan")
    err2 = " + ".join(f"e_{c}*e_{c}" for c in range(n))
    lines.append(f"    err2 = {err2}")
    if tab.error_weights_low is None:
        lines.append(f"    norm = h*_sqrt(err2/{n})")
    else:
        low2 = " + ".join(f"l_{c}*l_{c}" for c in range(n))
        lines.append(f"    denom = err2 + 0.01*({low2})")
        lines.append(f"    norm = 0.0 if denom == 0.0 else h*err2/_sqrt(denom*{n})")
    finite = " + ".join(f"yn_{c}" for c in range(n))
    lines.append(f"    if not _isfinite({finite}): norm = _nan")
    lines.append(f"    return norm, [{', '.join(f'yn_{c}' for c in range(n))}], "
                 f"({main_stages},)")
    return lines


def _rhs_lines(mode: str, inliner: "_Inliner | None") -> list[str]:
    """The lines after the unpacking of y that make the right-hand side ready to call or to
    inline: the ndarray form's function and buffers, the inlined formulas' parameters."""
    lines = ["    f, xb, db, dfl = rhs"] if mode == "arrays_lookup" else []
    if inliner is not None:
        lines += inliner.parameter_line()
    return lines


def _finish_source(tab: ButcherTableau, n: int, k: int, mode: str,
                   inliner: _Inliner | None = None) -> list[str]:
    s = tab.stages
    main = s - tab.extra_stages
    ys = ", ".join(f"y_{c}" for c in range(n))
    main_stages = ", ".join(f"k{i}_{c}" for i in range(main) for c in range(n))
    if mode.endswith("lookup"):
        lines = ["def finish_lookup(rhs, t, h, y, stages, steps, ptr, minus_delays):"]
    else:
        lines = ["def finish(rhs, t, h, y, stages, d):"]
    if main == s:
        return lines + ["    return stages"]
    if mode.endswith("lookup") and k:
        lines.append(f"    {', '.join(f'md_{j}' for j in range(k))}, = minus_delays")
    lines += [f"    {ys}, = y", f"    {main_stages}, = stages"] + _rhs_lines(mode, inliner)
    if mode.endswith("lookup"):
        lines += _lookup_lines(tab, range(main, s), n, k, store=False,
                               used=None if inliner is None else inliner.used)
    for i in range(main, s):
        lines += _stage_lines(tab, n, k, i, mode, "u", inliner)
    extra = ", ".join(f"k{i}_{c}" for i in range(main, s) for c in range(n))
    return lines + [f"    return stages + ({extra},)"]


def _source(tab: ButcherTableau, n: int, k: int, floats: bool,
            inliner: _Inliner | None = None) -> str:
    modes = ("floats", "lookup") if floats else ("arrays", "arrays_lookup")
    lines = []
    for mode in modes:
        lines += (_attempt_source(tab, n, k, mode, inliner) + [""]
                  + _finish_source(tab, n, k, mode, inliner) + [""])
    return "\n".join(lines) + "\n"


_HELPERS = {"_array": np.array, "_sqrt": math.sqrt, "_isfinite": math.isfinite, "_nan": math.nan}
_NAMES = ("attempt", "finish", "attempt_lookup", "finish_lookup")


@lru_cache(maxsize=32)
def _compiled(tab: ButcherTableau, n: int, k: int, floats: bool):
    namespace = dict(_HELPERS, _no_delays=np.empty((0, n)))
    code = compile(_source(tab, n, k, floats), f"<{tab.name} stages, n={n}, k={k}>", "exec")
    exec(code, namespace)   # the source is built above from the tableau's numbers only
    return tuple(namespace[name] for name in _NAMES)


@lru_cache(maxsize=32)
def inline_stages(tab: ButcherTableau, n: int, k: int, source: InlineSource):
    """``(attempt, finish, attempt_lookup, finish_lookup)`` of :func:`float_stages` for a
    float right-hand side with ``source``'s statements written into every stage; their first
    argument is the tuple of the parameter values.  None when the statements cannot be
    inlined (a construct other than assignments and a return, or a global name they read that
    the stage code uses as a local): the stepper then calls the kernel."""
    float_stages(tab, n, True, k)   # the same checks of the pair and of n, k
    try:
        inliner = _Inliner(source, n, k)
    except (ValueError, SyntaxError):
        return None
    namespace = dict(source.namespace)
    if any(name in namespace and namespace[name] is not value for name, value in _HELPERS.items()):
        return None
    namespace.update(_HELPERS)
    code = compile(_source(tab, n, k, True, inliner), f"<{tab.name} stages, n={n}, k={k}, "
                                                      f"inlined right-hand side>", "exec")
    exec(code, namespace)   # the tableau's numbers and the statements of ``source``
    functions = tuple(namespace[name] for name in _NAMES)
    if any(inliner.free & set(f.__code__.co_varnames) for f in functions):
        return None   # a global the statements read is shadowed by a local of the stage code
    return functions


def float_stages(tab: ButcherTableau, n: int, floats: bool, delays: int = 1):
    """``(attempt, finish)`` for ``tab`` on n components (see the module docstring), and for
    a float right-hand side also ``(attempt_lookup, finish_lookup)``: a tuple of 2 or 4.

    Parameters
    ----------
    tab : ButcherTableau
        An FSAL pair (the FSAL stage's state is y_new).
    n : int
        Dimension of the system, ≥ 1.
    floats : bool
        The right-hand side takes and returns floats (a kernel) rather than arrays.
    delays : int
        Number of delays k ≥ 0 (the lookup functions' loops are written out per delay).
    """
    if not tab.fsal:
        raise ValueError(f"{tab.name}: the float engine needs an FSAL pair (fsal=True)")
    if np.any(tab.c < 0) or np.any(tab.c > 1):
        # the lookup walks forward from t − τ through [t − τ, t − τ + h]
        raise ValueError(f"{tab.name}: the float engine needs nodes c in [0, 1]")
    main = tab.stages - tab.extra_stages
    weights = [tab.error_weights] + ([tab.error_weights_low] if tab.b_hat_low is not None else [])
    if any(np.any(w[main:] != 0) for w in weights):
        raise ValueError(f"{tab.name}: the error estimate must not use the dense-output stages")
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"n must be an integer >= 1; got {n!r}")
    if not (isinstance(delays, int) and delays >= 0):
        raise ValueError(f"delays must be an integer >= 0; got {delays!r}")
    return _compiled(tab, n, delays, bool(floats))
