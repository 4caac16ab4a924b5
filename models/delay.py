"""Define a delay model in a few lines, and generate its characteristic equation.

A model is a system of first-order equations

    x_i'(t) = F_i( x(t), x(t − τ_1), …, Memory(g(x), τ_m, τ_r), … )

written with sympy: states are undefined functions of ``t``; a delayed value is the state
applied to ``t - tau``; an exponential memory kernel (thesis (3.3), (3.15))

    Memory(g, τ_m, τ_r)(t) = (1/τ_m) ∫_{−∞}^{t−τ_r} e^{−(t−τ_r−s)/τ_m} g(x(s)) ds

is written ``Memory(g, tau_m, tau_r)``.

Example (the gravitropic pendulum (3.5), dimensionless)::

    theta = sympy.Function("theta")
    eqs = DelayEquations(
        states=[theta],
        rhs=[-(beta * tau2 / tau1) * Memory(sympy.sin(theta(t)), 1 / tau1, 1)
             / (1 - y * sympy.cos(theta(t)))],
        parameters=[y, tau1, tau2, beta])
    eqs.characteristic_expression()   # ∝ (1−y)(ω² + τ1 ω) e^{ω} + β τ2   (3.11)

Linearising about the equilibrium, a delayed term becomes e^{−ωτ} and a memory kernel its
Laplace factor e^{−ωτ_r}/(1 + ωτ_m); the characteristic function is det(ωI − A(ω)), with
the denominators cleared (a non-vanishing factor for Re ω > −1/τ_m), and the negative
exponentials cleared only when one factor e^{ωL} does it for every value of the delays (see
:meth:`DelayEquations.characteristic_expression`).
For the time stepper each kernel becomes an auxiliary state (thesis (B.58)-(B.59)):
M' = (g(x(t − τ_r)) − M)/τ_m.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Mapping, Sequence

import sympy

from continuation.equation.delay_system import DelaySystem
from models.compile import OMEGA, characteristic_from_sympy, radius_from_rows
from models.derived import delay_system_from_forms

t = sympy.Symbol("t", real=True)


class Memory(sympy.Function):
    """Exponential memory kernel Memory(g, τ_m, τ_r); see the module docstring."""

    nargs = 3


@dataclass
class DelayEquations:
    """A nonlinear delay system in sympy.

    Parameters
    ----------
    states : list of sympy undefined functions (``sympy.Function("theta")``)
    rhs : list of sympy expressions, x_i' = rhs_i
    parameters : list of sympy symbols the equations depend on
    equilibrium : mapping state name → value (default 0 for every state)
    """

    states: Sequence[sympy.FunctionClass]
    rhs: Sequence[sympy.Expr]
    parameters: Sequence[sympy.Symbol]
    equilibrium: Mapping[str, sympy.Expr] = field(default_factory=dict)

    def __post_init__(self):
        if len(self.states) != len(self.rhs):
            raise ValueError("states and rhs must have the same length")
        self.rhs = [sympy.sympify(e) for e in self.rhs]
        for i, expr in enumerate(self.rhs):
            derivatives = sorted(expr.atoms(sympy.Derivative), key=sympy.default_sort_key)
            if derivatives:
                # a neutral term c·x'(t − τ) adds c·ω e^{−ωτ} to the characteristic function and
                # needs the difference operator's stability checked; it is refused rather than
                # linearised as if it were absent
                raise ValueError(f"rhs[{i}]: derivative terms such as {sympy.sstr(derivatives[0])} "
                                 "(neutral equations) are not supported; write the system in "
                                 "retarded form x_i' = F_i(x(t), x(t - tau), Memory(...))")
            nested = sorted((m for m in expr.atoms(Memory) if any(a.has(Memory) for a in m.args)),
                            key=sympy.default_sort_key)
            if nested:
                # the linearisation and the time stepper give each kernel one auxiliary state
                # fed by undelayed states; a kernel inside a kernel has no such state (sympy
                # would be asked to differentiate with respect to the inner kernel's value)
                raise ValueError(f"rhs[{i}]: nested memory kernels such as {sympy.sstr(nested[0])} "
                                 "are not supported; make the inner kernel a state m of its own, "
                                 "m' = (g(x(t - tau_r)) - m)/tau_m, and write Memory(m(t), ...)")
        self._memories = sorted({m for e in self.rhs for m in e.atoms(Memory)}, key=sympy.default_sort_key)
        self._delays = self._find_delays()

    # -- structure ----------------------------------------------------------------------------
    @property
    def state_names(self) -> list[str]:
        return [s.__name__ for s in self.states]

    @property
    def memories(self) -> list:
        return list(self._memories)

    @property
    def delays(self) -> list[sympy.Expr]:
        """Discrete delays τ appearing as x(t − τ), sorted."""
        return list(self._delays)

    def _find_delays(self):
        delays = set()
        for expr in self.rhs:
            for call in expr.atoms(sympy.core.function.AppliedUndef):
                if call.func in self.states:
                    lag = sympy.simplify(t - call.args[0])
                    if lag != 0:
                        delays.add(lag)
        return sorted(delays, key=sympy.default_sort_key)

    def equilibrium_value(self, state) -> sympy.Expr:
        return sympy.sympify(self.equilibrium.get(state.__name__, 0))

    # -- linearisation ------------------------------------------------------------------------
    def _placeholders(self):
        """Symbols for x_i(t), x_i(t−τ_j) and each memory term."""
        current = {s: sympy.Symbol(f"{s.__name__}__0") for s in self.states}
        lagged = {(s, d): sympy.Symbol(f"{s.__name__}__lag{j + 1}")
                  for j, d in enumerate(self._delays) for s in self.states}
        memory = {m: sympy.Symbol(f"memory__{k}") for k, m in enumerate(self._memories)}
        return current, lagged, memory

    def _flatten(self, expr, current, lagged, memory):
        expr = expr.xreplace(memory)
        replacements = {}
        for call in expr.atoms(sympy.core.function.AppliedUndef):
            if call.func in self.states:
                lag = sympy.simplify(t - call.args[0])
                replacements[call] = current[call.func] if lag == 0 else lagged[(call.func, lag)]
        return expr.xreplace(replacements)

    def _memory_parts(self, current):
        """For each memory term: (g in current placeholders, τ_m, τ_r)."""
        parts = []
        for m in self._memories:
            g, tau_m, tau_r = m.args
            g_flat = g
            for call in g.atoms(sympy.core.function.AppliedUndef):
                if call.func in self.states:
                    if sympy.simplify(t - call.args[0]) != 0:
                        raise ValueError("Memory(g, ...): g must use undelayed states; "
                                         "the kernel's own delay τ_r applies")
                    g_flat = g_flat.xreplace({call: current[call.func]})
            parts.append((g_flat, tau_m, tau_r))
        return parts

    def _at_equilibrium(self, current, lagged, memory):
        point = {current[s]: self.equilibrium_value(s) for s in self.states}
        point.update({lagged[(s, d)]: self.equilibrium_value(s) for (s, d) in lagged})
        for m, (g, _, _) in zip(self._memories, self._memory_parts(current)):
            point[memory[m]] = g.xreplace({current[s]: self.equilibrium_value(s) for s in self.states})
        return point

    def check_equilibrium(self) -> list[sympy.Expr]:
        """rhs at the equilibrium (all entries must simplify to 0)."""
        return list(self._equilibrium_residuals)

    @cached_property
    def _equilibrium_residuals(self) -> tuple[sympy.Expr, ...]:
        current, lagged, memory = self._placeholders()
        point = self._at_equilibrium(current, lagged, memory)
        return tuple(sympy.simplify(self._flatten(e, current, lagged, memory).xreplace(point))
                     for e in self.rhs)

    def require_equilibrium(self, values: Mapping[str, float], tol: float = 1e-9) -> tuple[str, ...]:
        """Check rhs(x*) = 0 at the parameter ``values``; return the parameters it fixes.

        Raises ValueError naming the residuals when x* is not an equilibrium at ``values``
        (linearising elsewhere gives roots of no meaning).  When the residuals vanish at
        ``values`` without vanishing identically (a numeric x*, or one valid only at some
        parameter values), the parameters they depend on are returned: x* does not follow
        them, so they must stay at their values.
        """
        subs = {p: float(values[p.name]) for p in self.parameters}
        bad = []
        for i, r in enumerate(self._equilibrium_residuals):
            if r == 0:
                continue
            value = complex(r.xreplace(subs).evalf())
            scale = 1.0 + max((abs(float(v)) for v in subs.values()), default=0.0)
            if not abs(value) <= tol * scale:
                bad.append(f"rhs[{i}] = {value.real:.6g}")
        if bad:
            point = {s.__name__: sympy.sstr(self.equilibrium_value(s)) for s in self.states}
            raise ValueError(f"equilibrium: {point} is not an equilibrium at "
                             f"{ {p.name: subs[p] for p in self.parameters} } ({', '.join(bad)}); "
                             "give the equilibrium (it may depend on the parameters) or omit it to have it solved")
        residuals = [r for r in self._equilibrium_residuals if r != 0]
        involved = sorted({p for r in residuals for p in r.free_symbols if p in set(self.parameters)},
                          key=sympy.default_sort_key)
        # a parameter may vary when the residuals vanish identically in it, the others fixed
        fixed = [p for p in involved
                 if any(sympy.simplify(r.xreplace({q: subs[q] for q in involved if q != p})) != 0
                        for r in residuals)]
        if any(sympy.simplify(r.xreplace({q: subs[q] for q in fixed})) != 0 for r in residuals):
            fixed = involved   # the free ones do not vary together
        return tuple(p.name for p in fixed)

    def solve_equilibrium(self) -> dict[str, sympy.Expr]:
        """The unique constant solution x(t) ≡ x* of the equations (symbolic in the parameters).

        Raises ValueError when sympy finds none or several (the user must choose one).
        """
        constants = {s: sympy.Symbol(f"{s.__name__}__star") for s in self.states}
        exprs = []
        for expr in self.rhs:
            constant = expr.xreplace({m: m.args[0] for m in self._memories})
            calls = {c: constants[c.func] for c in constant.atoms(sympy.core.function.AppliedUndef)
                     if c.func in constants}
            exprs.append(constant.xreplace(calls))
        try:
            solutions = sympy.solve(exprs, list(constants.values()), dict=True)
        except NotImplementedError:
            solutions = None
        if not solutions or len(solutions) != 1 or len(solutions[0]) != len(constants):
            found = "none" if not solutions else "; ".join(
                ", ".join(f"{k.name.removesuffix('__star')} = {sympy.sstr(v)}" for k, v in sol.items())
                for sol in solutions)
            raise ValueError(f"equilibrium: x = 0 is not an equilibrium and sympy finds {found} "
                             "constant solution(s); give equilibrium={state: value} explicitly")
        solution = solutions[0]
        return {s.__name__: solution[constants[s]] for s in self.states}

    def characteristic_matrix(self, omega: sympy.Symbol = OMEGA) -> sympy.Matrix:
        """ωI − A_0 − Σ_j A_j e^{−ωτ_j} − Σ_k B_k G_k e^{−ωτ_{r,k}}/(1 + ωτ_{m,k})."""
        current, lagged, memory = self._placeholders()
        point = self._at_equilibrium(current, lagged, memory)
        mem_parts = self._memory_parts(current)
        n = len(self.states)
        matrix = sympy.zeros(n, n)
        for i, expr in enumerate(self.rhs):
            flat = self._flatten(expr, current, lagged, memory)
            for jdx, s in enumerate(self.states):
                entry = sympy.diff(flat, current[s]).xreplace(point)
                for d in self._delays:
                    entry += sympy.diff(flat, lagged[(s, d)]).xreplace(point) * sympy.exp(-omega * d)
                for m, (g, tau_m, tau_r) in zip(self._memories, mem_parts):
                    dF_dM = sympy.diff(flat, memory[m]).xreplace(point)
                    dg = sympy.diff(g, current[s]).xreplace(point)
                    if dF_dM != 0 and dg != 0:
                        entry += dF_dM * dg * sympy.exp(-omega * tau_r) / (1 + omega * tau_m)
                matrix[i, jdx] = (omega if i == jdx else 0) - entry
        return matrix

    def characteristic_expression(self, omega: sympy.Symbol = OMEGA) -> sympy.Expr:
        """det(ωI − A_0 − Σ_j A_j e^{−ωτ_j} − …): the characteristic function of the linearisation.

        The memory kernels' denominators (1 + ωτ_m) are cleared (they do not vanish for
        Re ω > −1/τ_m).  The exponentials are cleared by one factor e^{ωL} only when one total
        lag L of the determinant's terms is at least every other one for all non-negative
        delays (L − lag a number ≥ 0, or a sum of delays with non-negative coefficients), as
        for a single delay or commensurate numeric delays: then Δ is an exponential
        polynomial with exponents ≥ 0, the form of (3.11).  Otherwise (several incomparable
        delay parameters, e.g. τ1 + τ2 against 2τs) Δ is returned in that standard form,
        which needs no clearing: a factor e^{ω max(…)} with a symbolic maximum would be
        non-smooth in the delays and would scale |Δ| by e^{Re ω · max} for nothing.
        """
        cache = self.__dict__.setdefault("_expression_cache", {})
        if omega not in cache:
            cache[omega] = self._compute_expression(omega)
        return cache[omega]

    def _compute_expression(self, omega):
        terms = self._lag_terms(omega)
        total = [lag for lag, _ in terms]
        largest = next((lag for lag in total if all(_dominates(lag, other) for other in total)),
                       sympy.Integer(0) if all(lag == 0 for lag in total) else None)
        if largest is not None:
            det = sympy.expand(self.characteristic_matrix(omega).det())
            shifted = sympy.expand(sympy.powsimp(sympy.expand(det * sympy.exp(omega * largest))))
            cleared, _ = sympy.fraction(sympy.together(shifted))
            return sympy.collect(sympy.expand(cleared), sympy.exp(omega * largest))
        out = sympy.Integer(0)
        for lag, coefficient in terms:
            out += coefficient * sympy.exp(-sympy.expand(omega * lag))
        return sympy.expand(out, power_exp=False)

    def _lag_terms(self, omega: sympy.Symbol = OMEGA) -> list[tuple[sympy.Expr, sympy.Expr]]:
        """Δ = Σ_k Q_k(ω) e^{−ωλ_k} (denominators cleared) as [(λ_k, Q_k)], λ_k ≥ 0 the total
        lags of the determinant's terms (sums of delays), Q_k polynomials in ω."""
        cache = self.__dict__.setdefault("_lag_terms_cache", {})
        if omega not in cache:
            cache[omega] = self._compute_lag_terms(omega)
        return cache[omega]

    def _compute_lag_terms(self, omega):
        matrix = self.characteristic_matrix(omega)
        # each e^{−ωλ} becomes a symbol: the determinant is a polynomial in them, whose
        # monomials give the total lags of its terms
        factors = sorted(matrix.atoms(sympy.exp), key=sympy.default_sort_key)
        lags = [-sympy.simplify(e.args[0] / omega) for e in factors]
        shifts = [sympy.Symbol(f"shift__{k}") for k in range(len(lags))]
        in_shifts = sympy.expand(matrix.xreplace(dict(zip(factors, shifts))).det())
        numerator, _ = sympy.fraction(sympy.together(in_shifts))
        if not shifts:
            return [(sympy.Integer(0), sympy.expand(numerator))]
        return [(sympy.expand(sum((k * lag for k, lag in zip(powers, lags)), sympy.Integer(0))),
                 sympy.expand(coefficient))
                for powers, coefficient in sympy.Poly(sympy.expand(numerator), *shifts).terms()]

    def unstable_radius(self, parameters: Sequence[sympy.Symbol], omega: sympy.Symbol = OMEGA):
        """``(*p) -> R``: no root with Re ω ≥ 0 has |ω| ≥ R, or None when Δ is not retarded.

        For Δ = P(ω) + Σ_k Q_k(ω) e^{−ωλ_k} with λ_k > 0 and deg Q_k < deg P = n, on Re ω ≥ 0
        |e^{−ωλ_k}| ≤ 1, so Δ ≠ 0 where |P| > Σ|Q_k|.  With p_n the leading coefficient of P
        and c_j = |p_j| + Σ_k |q_kj| (j < n), for |ω| ≥ 1: |P| − Σ|Q_k| ≥ |ω|^{n−1}(|p_n||ω| −
        Σ_j c_j) > 0 once |ω| > Σ_j c_j/|p_n|.  Hence R = max(1, Σ_j c_j/|p_n|)·(1 + 1e-9)
        (the factor keeps the contour off a root on |ω| = R).  Valid for any non-negative
        delays, commensurate or not.
        """
        cache = self.__dict__.setdefault("_radius_cache", {})
        key = (tuple(parameters), omega)
        if key not in cache:
            cache[key] = self._compute_unstable_radius(parameters, omega)
        return cache[key]

    def _compute_unstable_radius(self, parameters, omega):
        terms = self._lag_terms(omega)
        principal = sympy.Integer(0)
        delayed = []
        for lag, coefficient in terms:
            if lag == 0:
                principal += coefficient
            else:
                delayed.append(coefficient)
        if principal == 0:
            return None
        n = sympy.degree(principal, omega)
        polys = [sympy.Poly(principal, omega)] + [sympy.Poly(q, omega) for q in delayed]
        if n < 1 or any(q.degree() >= n for q in polys[1:]):
            return None   # not retarded: no radius from this bound
        rows = [[poly.coeff_monomial(omega ** j) for j in range(n + 1)] for poly in polys]
        compiled = sympy.lambdify(list(parameters), rows, modules="math")
        return radius_from_rows(compiled, n, [q.name for q in parameters])

    # -- compiled objects ----------------------------------------------------------------------
    def characteristic(self, values: Mapping[str, float], *, name: str, time_unit=lambda v: 1.0,
                       expression: sympy.Expr | None = None):
        """The engine's :class:`continuation.CharacteristicEquation` (complex128 + mpmath).

        The equilibrium is checked at ``values`` first (:meth:`require_equilibrium`); the
        parameters it does not follow are fixed at their values, so they cannot be varied.
        """
        fixed = self.require_equilibrium(values)
        expr = self.characteristic_expression() if expression is None else expression
        parameters = [p for p in self.parameters if p.name not in fixed]
        if fixed:
            expr = expr.xreplace({p: sympy.Float(values[p.name], 17) for p in self.parameters
                                  if p.name in fixed})
        return characteristic_from_sympy(expr, OMEGA, parameters, values, name=name,
                                         kind="quasi-polynomial",
                                         delays=tuple(str(d) for d in self._delays),
                                         time_unit=time_unit,
                                         unstable_radius=self._radius_for(parameters, values, fixed))

    def _radius_for(self, parameters, values, fixed):
        radius = self.unstable_radius(self.parameters)
        if radius is None:
            return None
        if not fixed:
            return radius
        order = [p.name for p in parameters]
        full = [p.name for p in self.parameters]

        def reduced(*p):
            given = dict(zip(order, p))
            return radius(*(given[name] if name in given else float(values[name]) for name in full))
        return reduced

    def delay_system(self, values: Mapping[str, float], *, name: str, time_unit: float = 1.0,
                     derivatives: bool = True) -> DelaySystem:
        """The nonlinear system for the time stepper: memory kernels become auxiliary states.

        The state is (x_1..x_n, M_1..M_K); the delays are the discrete ones followed by each
        kernel's τ_r (merged when equal).  The symbolic work (flattening, derivatives up to
        third order) is done once per equations object, with the parameters symbolic; each
        call only evaluates it at ``values``.
        """
        self.require_equilibrium(values)
        p = [float(values[q.name]) for q in self.parameters]
        return delay_system_from_forms(self._stepper_form,
                                       self._stepper_derivatives if derivatives else None, p,
                                       name=name, time_unit=time_unit,
                                       symbolic=self.symbolic_derivatives_at)

    def stepper_functions(self) -> tuple[dict, dict]:
        """The compiled right-hand side, lags and equilibrium of :meth:`delay_system`
        (``rhs``, ``lags``, ``equilibrium``, ``names``) and its compiled derivatives
        (``rows``, ``n``, ``size``, ``first``, ``second``, ``second_index``, ``third``,
        ``third_index``; see :func:`models.derived.derivative_forms_at`), for the disk cache."""
        form, derived = self._stepper_form, self._stepper_derivatives
        return ({k: form[k] for k in ("rhs", "lags", "equilibrium", "names")},
                {k: derived[k] for k in ("rows", "n", "size", "first", "second", "second_index",
                                         "third", "third_index")})

    def symbolic_derivatives_at(self, which: str, args) -> list:
        """The derivatives ``which`` (``"first"``, ``"second"``, ``"third"``) of the stepper's
        right-hand side at ``args`` (lagged state, then parameters), by sympy's own
        evaluation: for derivatives whose compiled code lacks a function (``sign`` from
        ``Abs``, say)."""
        derived = self._stepper_derivatives
        symbolic = {"first": "grad", "second": "second_exprs", "third": "third_exprs"}[which]
        point = dict(zip(derived["args"], (sympy.Float(v, 17) for v in args)))
        return _substitute(derived[symbolic], point)

    @cached_property
    def _stepper_form(self) -> dict:
        """:meth:`delay_system`'s right-hand side, lags and equilibrium as functions of the
        state (at every lag) and the parameters, derived once."""
        current, lagged, memory = self._placeholders()
        mem_parts = self._memory_parts(current)
        aux = [memory[m] for m in self._memories]
        lags = list(self._delays)
        for _, _, tau_r in mem_parts:
            if not any(sympy.simplify(tau_r - d) == 0 for d in lags):
                lags.append(tau_r)
        n, k = len(self.states), len(self._memories)
        # symbols for the full state at each lag (row 0 = now)
        full = [[sympy.Symbol(f"z_{j}_{i}") for i in range(n + k)] for j in range(len(lags) + 1)]
        exprs = []
        for e in self.rhs:
            flat = self._flatten(e, current, lagged, memory)
            mapping = {current[s]: full[0][i] for i, s in enumerate(self.states)}
            for (s, d), sym in lagged.items():
                mapping[sym] = full[1 + _index(lags, d)][self.states.index(s)]
            mapping.update({aux[q]: full[0][n + q] for q in range(k)})
            exprs.append(flat.xreplace(mapping))
        for q, (g, tau_m, tau_r) in enumerate(mem_parts):
            row = full[1 + _index(lags, tau_r)]
            g_lag = g.xreplace({current[s]: row[i] for i, s in enumerate(self.states)})
            exprs.append((g_lag - full[0][n + q]) / tau_m)
        exprs = [sympy.sympify(e) for e in exprs]
        flat_syms = [sym for row in full for sym in row]
        parameters = list(self.parameters)
        equilibrium = [self.equilibrium_value(s) for s in self.states]
        for g, _, _ in mem_parts:
            equilibrium.append(sympy.sympify(g).xreplace(
                {current[s]: equilibrium[i] for i, s in enumerate(self.states)}))
        return {"full": full, "exprs": exprs, "parameters": parameters,
                "rhs": sympy.lambdify(flat_syms + parameters, exprs, modules="math"),
                "lags": [sympy.lambdify(parameters, sympy.sympify(d), modules="math") for d in lags],
                "equilibrium": sympy.lambdify(parameters, equilibrium, modules="math"),
                "names": tuple(self.state_names) + tuple(f"memory_{q}" for q in range(k))}

    @cached_property
    def _stepper_derivatives(self) -> dict:
        """First, second and third derivatives of the stepper's right-hand side, symbolic in
        the state and the parameters, compiled once (:func:`models.derived.derivative_forms_at`)."""
        form = self._stepper_form
        return _symbolic_derivatives(form["exprs"], form["full"], form["parameters"])


def _dominates(lag: sympy.Expr, other: sympy.Expr) -> bool:
    """Whether lag ≥ other for all non-negative delays: the difference is a number ≥ 0 or a
    polynomial in the delays with non-negative coefficients."""
    difference = sympy.expand(lag - other)
    if difference.is_number:
        return bool(difference >= 0)
    try:
        poly = sympy.Poly(difference, *sorted(difference.free_symbols, key=sympy.default_sort_key))
    except sympy.PolynomialError:
        return False
    return all(c.is_number and c >= 0 for c in poly.coeffs())


def _index(lags, d):
    for i, lag in enumerate(lags):
        if sympy.simplify(lag - d) == 0:
            return i
    raise KeyError(d)


def _symbolic_derivatives(exprs, full, parameters) -> dict:
    """The nonzero entries of the Jacobian, Hessian and third-derivative tensor of ``exprs``
    in the lagged state ``full``, each compiled as a function of (state, parameters)."""
    n = len(full[0])
    flat = [sym for row in full for sym in row]
    size = len(flat)
    grad = [[sympy.diff(e, v) for v in flat] for e in exprs]
    second_entries, third_entries = [], []
    for i in range(len(exprs)):
        used = [a for a in range(size) if grad[i][a] != 0]
        for a in used:
            for b in used:
                if b < a:
                    continue
                h = sympy.diff(grad[i][a], flat[b])
                if h == 0:
                    continue
                second_entries.append(((i, a, b), h))
                for c in used:
                    if c < b:
                        continue
                    third_entries.append(((i, a, b, c), sympy.diff(h, flat[c])))
    args = flat + list(parameters)
    return {"rows": len(full), "n": n, "size": size, "args": args, "grad": grad,
            "second_exprs": [h for _, h in second_entries],
            "third_exprs": [h for _, h in third_entries],
            "first": sympy.lambdify(args, grad, modules="math"),
            "second_index": [index for index, _ in second_entries],
            "second": sympy.lambdify(args, [h for _, h in second_entries], modules="math"),
            "third_index": [index for index, _ in third_entries],
            "third": sympy.lambdify(args, [h for _, h in third_entries], modules="math")}


def _substitute(nested, point):
    if isinstance(nested, list):
        return [_substitute(item, point) for item in nested]
    return float(sympy.sympify(nested).xreplace(point))


def is_constant_multiple(expr_a: sympy.Expr, expr_b: sympy.Expr, omega: sympy.Symbol = OMEGA) -> bool:
    """True when expr_a / expr_b is independent of ω and non-zero (same roots)."""
    ratio = sympy.simplify(expr_a / expr_b)
    return ratio != 0 and not ratio.has(omega) and ratio.is_finite is not False
