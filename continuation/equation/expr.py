"""A whitelist parser for characteristic functions typed on the command line.

``parse_expression("s + (1+s)*exp(-s) + exp(-2*s)", var="s")`` returns a
:class:`CharacteristicEquation`.  The text is parsed with :mod:`ast` and only these forms are
accepted: numbers, the variable, ``pi``, ``e``, ``I`` (imaginary unit), ``+ - * / **`` (``^``
is read as ``**``), unary ``±``, and calls of one argument to ``exp log sqrt sin cos sinh cosh
airyai airybi airyaip airybip`` (``airyaip`` = Ai').  Nothing is ever evaluated as Python code:
the tree is compiled into closures that compute the value and the derivative together
(forward-mode differentiation), in complex128 or in mpmath.
"""
from __future__ import annotations

import ast
import cmath
import math
import time
from typing import Callable

import mpmath

from continuation.equation.characteristic import CharacteristicEquation

MAX_LENGTH = 2000
#: nesting depth allowed; a chain of one operator (a + b + c ..., a * b * c ...) is one level
MAX_DEPTH = 60
#: wall-clock bound of the evaluations of one parsed expression (seconds; None: unbounded)
MAX_SECONDS = 120.0
FUNCTIONS = ("exp", "log", "sqrt", "sin", "cos", "sinh", "cosh",
             "airyai", "airybi", "airyaip", "airybip")


class _Double:
    exp, log, sqrt = cmath.exp, cmath.log, cmath.sqrt
    sin, cos, sinh, cosh = cmath.sin, cmath.cos, cmath.sinh, cmath.cosh

    @staticmethod
    def airy(z):
        from scipy.special import airy
        ai, aip, bi, bip = airy(complex(z))
        return complex(ai), complex(aip), complex(bi), complex(bip)

    @staticmethod
    def const(x):
        return complex(x)


class _Mp:
    exp, log, sqrt = mpmath.exp, mpmath.log, mpmath.sqrt
    sin, cos, sinh, cosh = mpmath.sin, mpmath.cos, mpmath.sinh, mpmath.cosh

    @staticmethod
    def airy(z):
        return (mpmath.airyai(z), mpmath.airyai(z, derivative=1),
                mpmath.airybi(z), mpmath.airybi(z, derivative=1))

    @staticmethod
    def const(x):
        return mpmath.mpmathify(x)


Node = Callable[[object, object], tuple]   # (z, backend) -> (value, derivative)


def _compile(node: ast.AST, var: str, depth: int = 0) -> tuple[Node, bool]:
    """Return (closure, depends_on_var)."""
    if depth > MAX_DEPTH:
        raise ValueError(f"expr: expression nested too deeply (more than {MAX_DEPTH} levels)")
    if isinstance(node, ast.Expression):
        return _compile(node.body, var, depth + 1)
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float, complex)) \
            and not isinstance(node.value, bool):
        value = node.value
        return (lambda z, k: (k.const(value), k.const(0))), False
    if isinstance(node, ast.Name):
        if node.id == var:
            return (lambda z, k: (z, k.const(1))), True
        constants = {"pi": math.pi, "e": math.e, "I": 1j}
        if node.id == "j" and var != "j":
            constants["j"] = 1j
        if node.id in constants:
            value = constants[node.id]
            return (lambda z, k: (k.const(value), k.const(0))), False
        raise ValueError(f"expr: unknown name {node.id!r}; allowed: the variable {var!r}, pi, e, I, "
                         f"and the functions {', '.join(FUNCTIONS)}")
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        inner, dep = _compile(node.operand, var, depth + 1)
        if isinstance(node.op, ast.UAdd):
            return inner, dep
        return (lambda z, k: tuple(-x for x in inner(z, k))), dep
    if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub)):
        terms = [(_compile(operand, var, depth + 1), sign) for operand, sign in _chain(node)]
        return _sum([(closure, sign) for (closure, _), sign in terms]), any(d for (_, d), _ in terms)
    if isinstance(node, ast.BinOp):
        left, dl = _compile(node.left, var, depth + 1)
        right, dr = _compile(node.right, var, depth + 1)
        return _binop(node.op, left, right, dr), dl or dr
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            name = getattr(node.func, "id", ast.dump(node.func))
            raise ValueError(f"expr: function {name!r} is not allowed; allowed: {', '.join(FUNCTIONS)}")
        if len(node.args) != 1 or node.keywords:
            raise ValueError(f"expr: {node.func.id} takes exactly one argument")
        inner, dep = _compile(node.args[0], var, depth + 1)
        return _call(node.func.id, inner), dep
    raise ValueError(f"expr: {type(node).__name__} is not allowed (only numbers, {var!r}, + - * / **, "
                     f"and the functions {', '.join(FUNCTIONS)})")


def _binop(op, left: Node, right: Node, right_depends: bool) -> Node:
    if isinstance(op, ast.Mult):
        def mul(z, k):
            (a, da), (b, db) = left(z, k), right(z, k)
            return a * b, da * b + a * db
        return mul
    if isinstance(op, ast.Div):
        def div(z, k):
            (a, da), (b, db) = left(z, k), right(z, k)
            return a / b, (da * b - a * db) / (b * b)
        return div
    if isinstance(op, (ast.Pow, ast.BitXor)):
        def power(z, k):
            (a, da), (b, db) = left(z, k), right(z, k)
            if not right_depends:
                value = a ** b
                return value, (b * a ** (b - 1) * da if da != 0 else k.const(0))
            value = k.exp(b * k.log(a))
            return value, value * (db * k.log(a) + b * da / a)
        return power
    raise ValueError(f"expr: operator {type(op).__name__} is not allowed; allowed: + - * / **")


def _chain(node: ast.BinOp) -> list[tuple[ast.AST, int]]:
    """The terms of ``a + b - c + ...`` with their signs, read without recursion (a long flat
    sum is one level of nesting, not one per term)."""
    terms = []
    while isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub)):
        terms.append((node.right, 1 if isinstance(node.op, ast.Add) else -1))
        node = node.left
    terms.append((node, 1))
    return terms[::-1]


def _sum(terms: list[tuple[Node, int]]) -> Node:
    def total(z, k):
        value, slope = k.const(0), k.const(0)
        for closure, sign in terms:
            v, d = closure(z, k)
            if sign > 0:
                value, slope = value + v, slope + d
            else:
                value, slope = value - v, slope - d
        return value, slope
    return total


class _Deadline:
    """Raises NumericalFailure once the evaluations of one expression have run ``seconds``
    (checked every few evaluations, so the cost of the check stays negligible)."""

    def __init__(self, seconds: float | None, text: str):
        self.seconds, self.text = seconds, text
        self.start: float | None = None
        self.count = 0

    def tick(self) -> None:
        if self.seconds is None:
            return
        self.count += 1
        if self.start is None:
            self.start = time.monotonic()
        elif self.count % 64 == 0 and time.monotonic() - self.start > self.seconds:
            from continuation.errors import NumericalFailure
            each = (time.monotonic() - self.start) / self.count
            raise NumericalFailure(
                f"expr: evaluating the expression took more than {self.seconds:g} s "
                f"({self.count} evaluations, {each * 1e3:.3g} ms each); simplify it or give a "
                f"smaller --box")


def _call(name: str, inner: Node) -> Node:
    def f(z, k):
        u, du = inner(z, k)
        if name == "exp":
            v = k.exp(u)
            return v, v * du
        if name == "log":
            return k.log(u), du / u
        if name == "sqrt":
            v = k.sqrt(u)
            return v, du / (2 * v)
        if name == "sin":
            return k.sin(u), k.cos(u) * du
        if name == "cos":
            return k.cos(u), -k.sin(u) * du
        if name == "sinh":
            return k.sinh(u), k.cosh(u) * du
        if name == "cosh":
            return k.cosh(u), k.sinh(u) * du
        ai, aip, bi, bip = k.airy(u)
        value, slope = {"airyai": (ai, aip), "airybi": (bi, bip),
                        "airyaip": (aip, u * ai), "airybip": (bip, u * bi)}[name]
        return value, slope * du
    return f


_DEFAULT = object()


def parse_expression(text: str, var: str = "s", *,
                     max_seconds=_DEFAULT) -> CharacteristicEquation:
    """Parse ``text`` into a :class:`CharacteristicEquation` in the variable ``var``.

    ``max_seconds`` bounds the wall-clock time of all evaluations of the returned equation
    (a root search has a budget of evaluations, but one evaluation of a long sum of Airy
    functions can cost milliseconds); default :data:`MAX_SECONDS`, None leaves them unbounded.

    Raises
    ------
    ValueError
        Anything outside the whitelist, with the offending construct named.
    NumericalFailure
        From the evaluations, once they have run longer than ``max_seconds``.
    """
    if not var.isidentifier() or var in FUNCTIONS or var in ("pi", "e", "I"):
        raise ValueError(f"var: {var!r} is not a valid variable name")
    if len(text) > MAX_LENGTH:
        raise ValueError(f"expr: longer than {MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"expr: cannot parse {text!r}: {exc.msg}") from None
    except (RecursionError, MemoryError):
        raise ValueError(f"expr: expression nested too deeply (more than {MAX_DEPTH} levels)") from None
    node, depends = _compile(tree, var)
    if not depends:
        raise ValueError(f"expr: the expression does not depend on {var!r}")
    deadline = _Deadline(MAX_SECONDS if max_seconds is _DEFAULT else max_seconds, text)

    def f(z):
        deadline.tick()
        return node(complex(z), _Double)[0]

    def df(z):
        deadline.tick()
        return node(complex(z), _Double)[1]

    def f_mp(z):
        deadline.tick()
        return node(mpmath.mpmathify(z), _Mp)[0]

    def df_mp(z):
        deadline.tick()
        return node(mpmath.mpmathify(z), _Mp)[1]

    return CharacteristicEquation(name=f"expr: {text}", parameters=(), values={}, f=f, df_domega=df,
                                  f_mp=f_mp, df_domega_mp=df_mp, kind="transcendental",
                                  expression=text)
