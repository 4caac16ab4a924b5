"""A whitelist parser for characteristic functions typed on the command line.

``parse_expression("s + (1+s)*exp(-s) + exp(-2*s)", var="s")`` returns a
:class:`CharacteristicEquation`.  The text is parsed with :mod:`ast` and only these forms are
accepted: numbers, the variable, ``pi``, ``e``, ``I`` (imaginary unit), ``+ - * / **`` (``^``
is read as ``**``), unary ``±``, and calls of one argument to ``exp log sqrt sin cos sinh cosh
airyai airybi airyaip airybip`` (``airyaip`` = Ai').  Nothing is ever evaluated as Python code:
the tree is compiled into closures that compute the value and the derivative together
(forward-mode differentiation), in complex128 or in mpmath.

The argument principle counts zeros *minus poles* and needs a function analytic inside the
contour, so the compiler keeps track of both:

Poles
    Every node is compiled as a fraction N/D of entire functions (D = 1 where nothing was
    divided), by the rules of fractions: a/b = (N_a D_b)/(D_a N_b), a + b =
    (N_a D_b + N_b D_a)/(D_a D_b), a**(−n) = D_a^n/N_a^n.  The equation handed to the root
    finder is the numerator N (denominators cleared): its zeros are those of Δ, except where D
    vanishes too, which :meth:`ExpressionEquation.check_zero` refuses to decide.  An entire
    function of a fraction (exp(1/s)) has essential singularities at the poles and is refused.
Branch cuts
    sqrt, log and non-integer powers are the principal branches, analytic off the cut where
    their argument u is real and ≤ 0.  The cut is located only when u is affine in the
    variable, u = αs + β (a ray from s = −β/α): a box that meets it is refused with the cut
    named (:meth:`ExpressionEquation.check_box`); any other argument is refused at parse time.
"""
from __future__ import annotations

import ast
import cmath
import math
import time
from dataclasses import dataclass
from typing import Callable

import mpmath

from continuation.equation.characteristic import CharacteristicEquation

MAX_LENGTH = 2000
#: nesting depth allowed; a chain of + and - (a + b - c ...) is one level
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

#: largest |n| of an integer power a**n expanded into products
MAX_POWER = 1000


@dataclass(frozen=True)
class BranchCut:
    """The cut of a principal ``function`` of an affine argument u = αs + β: the ray
    s = origin + t·direction, t ≥ 0 (where u is real and ≤ 0)."""

    function: str
    argument: str
    origin: complex
    direction: complex

    def meets(self, box, margin: float = 0.0) -> bool:
        """Does the ray touch the closed rectangle ``box`` (grown by ``margin``)?"""
        re0, re1, im0, im1 = box
        re0, re1, im0, im1 = re0 - margin, re1 + margin, im0 - margin, im1 + margin
        o, d = self.origin, self.direction
        low, high = 0.0, math.inf
        for start, step, a, b in ((o.real, d.real, re0, re1), (o.imag, d.imag, im0, im1)):
            if step == 0:
                if not a <= start <= b:
                    return False
                continue
            t1, t2 = (a - start) / step, (b - start) / step
            low, high = max(low, min(t1, t2)), min(high, max(t1, t2))
        return low <= high

    def describe(self) -> str:
        o, d = self.origin + 0.0, self.direction + 0.0   # no "-0" in the message
        return (f"{self.function}({self.argument}) has its branch cut on the ray "
                f"s = ({o.real:.6g}{o.imag:+.6g}i) + t·({d.real:.6g}{d.imag:+.6g}i), t ≥ 0")


@dataclass(frozen=True)
class _Piece:
    """A compiled subexpression: the value is num/den (den None: 1)."""

    num: Node
    den: Node | None
    depends: bool
    affine: tuple | None        # (α, β) when the piece is αs + β with constant α, β
    text: str


def _const_node(value) -> Node:
    return lambda z, k: (k.const(value), k.const(0))


def _constant_value(piece: _Piece) -> complex:
    value = piece.num(0j, _Double)[0]
    if piece.den is not None:
        value = value / piece.den(0j, _Double)[0]
    return complex(value)


def _constant(value, text) -> _Piece:
    return _Piece(_const_node(value), None, False, (0j, complex(value)), text)


def _mul(a: Node, b: Node) -> Node:
    def mul(z, k):
        (x, dx), (y, dy) = a(z, k), b(z, k)
        return x * y, dx * y + x * dy
    return mul


def _mul_opt(a: Node | None, b: Node | None) -> Node | None:
    if a is None:
        return b
    if b is None:
        return a
    return _mul(a, b)


def _power_int(a: Node, n: int) -> Node:
    def power(z, k):
        x, dx = a(z, k)
        return x ** n, (n * x ** (n - 1) * dx if dx != 0 else k.const(0))
    return power


def _add_nodes(a: Node, b: Node, sign: int) -> Node:
    if sign > 0:
        return lambda z, k: _add(a(z, k), b(z, k))
    return lambda z, k: _sub(a(z, k), b(z, k))


def _compile(node: ast.AST, var: str, cuts: list, depth: int = 0) -> _Piece:
    if depth > MAX_DEPTH:
        raise ValueError(f"expr: expression nested too deeply (more than {MAX_DEPTH} levels)")
    text = ast.unparse(node) if not isinstance(node, ast.Expression) else ""
    if isinstance(node, ast.Expression):
        return _compile(node.body, var, cuts, depth + 1)
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float, complex)) \
            and not isinstance(node.value, bool):
        return _constant(node.value, text)
    if isinstance(node, ast.Name):
        if node.id == var:
            return _Piece(lambda z, k: (z, k.const(1)), None, True, (1 + 0j, 0j), text)
        constants = {"pi": math.pi, "e": math.e, "I": 1j}
        if node.id == "j" and var != "j":
            constants["j"] = 1j
        if node.id in constants:
            return _constant(constants[node.id], text)
        raise ValueError(f"expr: unknown name {node.id!r}; allowed: the variable {var!r}, pi, e, I, "
                         f"and the functions {', '.join(FUNCTIONS)}")
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        inner = _compile(node.operand, var, cuts, depth + 1)
        if isinstance(node.op, ast.UAdd):
            return inner
        num = inner.num
        affine = None if inner.affine is None else (-inner.affine[0], -inner.affine[1])
        return _Piece(lambda z, k: tuple(-x for x in num(z, k)), inner.den, inner.depends, affine, text)
    if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub)):
        # a chain a + b - c + ... is one level of nesting, however many terms it has
        (first, _), *rest = _chain(node)
        total = _compile(first, var, cuts, depth + 1)
        for operand, op in rest:
            total = _binop(op, total, _compile(operand, var, cuts, depth + 1), text, cuts)
        return total
    if isinstance(node, ast.BinOp):
        left = _compile(node.left, var, cuts, depth + 1)
        right = _compile(node.right, var, cuts, depth + 1)
        return _binop(node.op, left, right, text, cuts)
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            name = getattr(node.func, "id", ast.dump(node.func))
            raise ValueError(f"expr: function {name!r} is not allowed; allowed: {', '.join(FUNCTIONS)}")
        if len(node.args) != 1 or node.keywords:
            raise ValueError(f"expr: {node.func.id} takes exactly one argument")
        inner = _compile(node.args[0], var, cuts, depth + 1)
        return _function(node.func.id, inner, text, cuts)
    raise ValueError(f"expr: {type(node).__name__} is not allowed (only numbers, {var!r}, + - * / **, "
                     f"and the functions {', '.join(FUNCTIONS)})")


def _chain(node: ast.BinOp) -> list[tuple[ast.AST, ast.operator]]:
    """The terms of ``a + b - c + ...`` with the operator before each, read without recursion."""
    terms = []
    while isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub)):
        terms.append((node.right, node.op))
        node = node.left
    terms.append((node, ast.Add()))
    return terms[::-1]


def _fold(piece: _Piece) -> _Piece:
    """A piece that does not depend on the variable is affine (0, its value); its closure is
    kept, so that mpmath evaluates it at the working precision (exp(−1), 1/3)."""
    if piece.depends:
        return piece
    return _Piece(piece.num, piece.den, False, (0j, _constant_value(piece)), piece.text)


def _binop(op, a: _Piece, b: _Piece, text: str, cuts: list) -> _Piece:
    depends = a.depends or b.depends
    if isinstance(op, (ast.Add, ast.Sub)):
        sign = 1 if isinstance(op, ast.Add) else -1
        affine = None
        if a.affine is not None and b.affine is not None:
            affine = (a.affine[0] + sign * b.affine[0], a.affine[1] + sign * b.affine[1])
        if a.den is None and b.den is None:
            num = _add_nodes(a.num, b.num, sign)
        else:
            num = _add_nodes(_mul_opt(a.num, b.den), _mul_opt(b.num, a.den), sign)
        return _fold(_Piece(num, _mul_opt(a.den, b.den), depends, affine, text))
    if isinstance(op, ast.Mult):
        affine = None
        if a.affine is not None and b.affine is not None and (a.affine[0] == 0 or b.affine[0] == 0):
            (p, q), (r, t) = a.affine, b.affine
            affine = (p * t + q * r, q * t)
        return _fold(_Piece(_mul(a.num, b.num), _mul_opt(a.den, b.den), depends, affine, text))
    if isinstance(op, ast.Div):
        if not b.depends:
            c = _constant_value(b)
            if c == 0:
                raise ValueError(f"expr: division by zero in {text!r}")
            affine = None if a.affine is None else (a.affine[0] / c, a.affine[1] / c)
            num, divisor = a.num, b.num

            def divided(z, k):
                value = divisor(z, k)[0]
                return tuple(x / value for x in num(z, k))
            return _fold(_Piece(divided, a.den, depends, affine, text))
        return _Piece(_mul_opt(a.num, b.den), _mul_opt(a.den, b.num), depends, None, text)
    if isinstance(op, (ast.Pow, ast.BitXor)):
        return _power(a, b, text, cuts)
    raise ValueError(f"expr: operator {type(op).__name__} is not allowed; allowed: + - * / **")


def _power(a: _Piece, b: _Piece, text: str, cuts: list) -> _Piece:
    if not a.depends and not b.depends:
        base, exponent = a.num, b.num
        value = _constant_value(a) ** _constant_value(b)   # raises on 0 ** negative
        return _Piece(lambda z, k: (base(z, k)[0] ** exponent(z, k)[0], k.const(0)), None, False,
                      (0j, complex(value)), text)
    if not b.depends:
        c = _constant_value(b)
        if c.imag == 0 and c.real == int(c.real) and abs(c.real) <= MAX_POWER:
            n = int(c.real)
            if n == 0:
                return _constant(1.0, text)
            if n > 0:
                den = None if a.den is None else _power_int(a.den, n)
                return _Piece(_power_int(a.num, n), den, True, a.affine if n == 1 else None, text)
            num = _const_node(1.0) if a.den is None else _power_int(a.den, -n)
            return _Piece(num, _power_int(a.num, -n), True, None, text)
        _branch(text, "log", a, cuts)   # a**c = exp(c log a): the cut of log a
        base, exponent = a.num, complex(c)
        return _Piece(lambda z, k: _principal_power(base(z, k), exponent, k), None, True, None, text)
    _entire_argument("**", b, text)
    if not a.depends:
        alpha = _constant_value(a)
        if alpha == 0:
            raise ValueError(f"expr: 0 raised to a power that depends on the variable in {text!r}")
        log_alpha = cmath.log(alpha)
        exponent = b.num

        def exponential(z, k):
            u, du = exponent(z, k)
            value = k.exp(u * k.const(log_alpha))
            return value, value * du * k.const(log_alpha)
        return _Piece(exponential, None, True, None, text)
    _branch(text, "log", a, cuts)
    base, exponent = a.num, b.num

    def power(z, k):
        (x, dx), (y, dy) = base(z, k), exponent(z, k)
        value = k.exp(y * k.log(x))
        return value, value * (dy * k.log(x) + y * dx / x)
    return _Piece(power, None, True, None, text)


def _principal_power(base, exponent, k):
    x, dx = base
    value = x ** k.const(exponent)
    return value, k.const(exponent) * value / x * dx


def _entire_argument(name: str, inner: _Piece, text: str) -> None:
    if inner.den is not None:
        raise ValueError(f"expr: {text!r}: {name} of a fraction has essential singularities where "
                         "the denominator vanishes; the root finder needs Δ analytic apart from poles")


def _branch(text: str, name: str, inner: _Piece, cuts: list) -> None:
    """Record the cut of a principal branch of ``inner`` (affine), or refuse."""
    if inner.den is not None or inner.affine is None:
        raise ValueError(f"expr: {text!r}: the branch cut of {name}({inner.text}) is located only for an argument "
                         "αs + β (affine in the variable); this one is not, so the root count could "
                         "be wrong — write the equation without it (e.g. square both sides)")
    alpha, beta = inner.affine
    cuts.append(BranchCut(name, inner.text, -beta / alpha, -1 / alpha))


def _function(name: str, inner: _Piece, text: str, cuts: list) -> _Piece:
    inner = _fold(inner)
    if not inner.depends:
        return _fold(_Piece(_call(name, inner.num), None, False, None, text))
    if name in ("log", "sqrt"):
        _branch(text, name, inner, cuts)
    else:
        _entire_argument(name, inner, text)
    return _Piece(_call(name, inner.num), None, True, None, text)


def _add(x, y):
    return x[0] + y[0], x[1] + y[1]


def _sub(x, y):
    return x[0] - y[0], x[1] - y[1]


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


@dataclass(frozen=True)
class ExpressionEquation(CharacteristicEquation):
    """The characteristic equation of a typed expression, with what the root finder must know.

    ``f`` is the numerator N of Δ = N/D (Δ itself when nothing was divided), an entire function
    of ω off the recorded branch cuts.

    Attributes
    ----------
    denominator : CharacteristicEquation or None
        D, entire; its zeros are the candidate poles of Δ.  A zero of N where D vanishes as
        well is not decided (:func:`continuation.roots.box.roots_in_box` refuses it).
    branch_cuts : tuple of BranchCut
        Cuts of the principal branches used (sqrt, log, non-integer powers).
    """

    denominator: CharacteristicEquation | None = None
    branch_cuts: tuple = ()

    def check_box(self, box) -> None:
        """Raise ValueError when a branch cut meets the closed rectangle ``box``."""
        re0, re1, im0, im1 = box
        margin = 1e-9 * math.hypot(re1 - re0, im1 - im0)
        for cut in self.branch_cuts:
            if cut.meets(box, margin):
                raise ValueError(f"expr: {cut.describe()}, which meets the box {tuple(box)}: Δ is "
                                 "not analytic there, so its zeros cannot be counted; choose a box "
                                 "that avoids the cut")


_DEFAULT = object()


def parse_expression(text: str, var: str = "s", *, max_seconds=_DEFAULT) -> ExpressionEquation:
    """Parse ``text`` into an :class:`ExpressionEquation` in the variable ``var``.

    ``max_seconds`` bounds the wall-clock time of all evaluations of the returned equation
    (a root search has a budget of evaluations, but one evaluation of a long sum of Airy
    functions can cost milliseconds); default :data:`MAX_SECONDS`, None leaves them unbounded.

    Where the expression divides by something that depends on ``var``, the equation's ``f`` is
    the numerator N of Δ = N/D (module docstring) and ``denominator`` holds D.

    Raises
    ------
    ValueError
        Anything outside the whitelist, with the offending construct named; a branch cut that
        cannot be located; an entire function of a fraction (essential singularities).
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
    deadline = _Deadline(MAX_SECONDS if max_seconds is _DEFAULT else max_seconds)
    cuts: list[BranchCut] = []
    piece = _compile(tree, var, cuts)
    if not piece.depends:
        raise ValueError(f"expr: the expression does not depend on {var!r}")
    f, df, f_mp, df_mp = _evaluators(piece.num, deadline)
    denominator = None
    if piece.den is not None:
        g, dg, g_mp, dg_mp = _evaluators(piece.den, deadline)
        denominator = CharacteristicEquation(
            name=f"denominator of {text}", parameters=(), values={}, f=g, df_domega=dg,
            f_mp=g_mp, df_domega_mp=dg_mp, kind="transcendental")
    return ExpressionEquation(name=f"expr: {text}", parameters=(), values={}, f=f, df_domega=df,
                              f_mp=f_mp, df_domega_mp=df_mp, kind="transcendental",
                              expression=text, denominator=denominator, branch_cuts=tuple(cuts))


def _evaluators(node: Node, deadline: "_Deadline"):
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
    return f, df, f_mp, df_mp


class _Deadline:
    """Raises NumericalFailure once the evaluations of one expression have run ``seconds``
    (checked every few evaluations, so the cost of the check stays negligible)."""

    def __init__(self, seconds: float | None):
        self.seconds = seconds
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
