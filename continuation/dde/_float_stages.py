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

``rhs`` is called either with floats (a :class:`~continuation.dde.kernel.FloatKernel`'s
function: a list of n floats and the delayed values as k lists of n floats, returning n floats)
or with arrays (the :class:`~continuation.equation.delay_system.DelaySystem` contract: an
ndarray (n,) and the (k, n) delayed values, returning an ndarray (n,), read back with
``tolist``).  ``d[i]`` holds stage i's delayed values in the matching form.  The formulas are
those of :class:`~continuation.dde.stepper.RungeKuttaDDE`'s array engine; only the order of a
few roundings differs.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from continuation.dde.tableau import ButcherTableau


def _linear(coefficients, names) -> str:
    """'c0*n0 + c1*n1 + ...' over the nonzero coefficients (repr: exact literals)."""
    terms = [f"{float(c)!r}*{name}" for c, name in zip(coefficients, names) if c != 0.0]
    return " + ".join(terms) if terms else "0.0"


def _stage_lines(tab: ButcherTableau, n: int, i: int, floats: bool, state: str) -> list[str]:
    """Lines evaluating stage i: its state (in locals ``{state}_c``) and ``k{i}_c``."""
    lines = []
    for comp in range(n):
        combo = _linear(tab.a[i, :i], [f"k{j}_{comp}" for j in range(i)])
        lines.append(f"    {state}_{comp} = y_{comp} + h*({combo})")
    args = ", ".join(f"{state}_{comp}" for comp in range(n))
    outs = ", ".join(f"k{i}_{comp}" for comp in range(n))
    time = f"t + {float(tab.c[i])!r}*h"
    if floats:
        lines.append(f"    {outs}, = rhs({time}, [{args}], d[{i}])")
    else:
        lines.append(f"    {outs}, = rhs({time}, _array([{args}]), d[{i}]).tolist()")
    return lines


def _source(tab: ButcherTableau, n: int, floats: bool) -> str:
    s = tab.stages
    main = s - tab.extra_stages
    fsal = tab.fsal_stage
    ys = ", ".join(f"y_{c}" for c in range(n))
    k0 = ", ".join(f"k0_{c}" for c in range(n))
    main_stages = ", ".join(f"k{i}_{c}" for i in range(main) for c in range(n))
    lines = ["def attempt(rhs, t, h, y, k0, d, atol, rtol):",
             f"    {ys}, = y",
             f"    {k0}, = k0"]
    for i in range(1, main):
        lines += _stage_lines(tab, n, i, floats, "yn" if i == fsal else "u")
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
    lines.append("")
    lines.append("def finish(rhs, t, h, y, stages, d):")
    if main == s:
        lines.append("    return stages")
    else:
        lines.append(f"    {ys}, = y")
        lines.append(f"    {main_stages}, = stages")
        for i in range(main, s):
            lines += _stage_lines(tab, n, i, floats, "u")
        extra = ", ".join(f"k{i}_{c}" for i in range(main, s) for c in range(n))
        lines.append(f"    return stages + ({extra},)")
    return "\n".join(lines) + "\n"


@lru_cache(maxsize=32)
def _compiled(tab: ButcherTableau, n: int, floats: bool):
    namespace = {"_array": np.array, "_sqrt": math.sqrt, "_isfinite": math.isfinite,
                 "_nan": math.nan}
    code = compile(_source(tab, n, floats), f"<{tab.name} stages, n={n}>", "exec")
    exec(code, namespace)   # the source is built above from the tableau's numbers only
    return namespace["attempt"], namespace["finish"]


def float_stages(tab: ButcherTableau, n: int, floats: bool):
    """``(attempt, finish)`` for ``tab`` on n components (see the module docstring).

    Parameters
    ----------
    tab : ButcherTableau
        An FSAL pair (the FSAL stage's state is y_new).
    n : int
        Dimension of the system, ≥ 1.
    floats : bool
        The right-hand side takes and returns floats (a kernel) rather than arrays.
    """
    if not tab.fsal:
        raise ValueError(f"{tab.name}: the float engine needs an FSAL pair (fsal=True)")
    main = tab.stages - tab.extra_stages
    weights = [tab.error_weights] + ([tab.error_weights_low] if tab.b_hat_low is not None else [])
    if any(np.any(w[main:] != 0) for w in weights):
        raise ValueError(f"{tab.name}: the error estimate must not use the dense-output stages")
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"n must be an integer >= 1; got {n!r}")
    return _compiled(tab, n, bool(floats))
