"""Characteristic equations as compiled callables.

The engine never sees sympy: a model (``models/``) compiles its symbolic Δ(ω; p) into the
callables held here.  All callables take the dimensionless frequency ``omega`` (ω times the
model's time unit) first and then the parameter values positionally, in the order of
``CharacteristicEquation.parameters``.

``f``/``df_domega``/``df_dparams`` work in complex128; ``f_mp``/``df_domega_mp`` take and return
mpmath numbers and use the precision of the mpmath context in force when they are called
(see :mod:`continuation.roots.precision`).

``log_f``/``dlog_f_domega`` (optional) give log Δ and Δ'/Δ in complex128 without forming Δ, for
functions whose size can leave the double range on a contour (the rods' Airy determinants,
thesis (3.35), (3.60), are differences of products of size up to e^{20000} near ω = 0 at small
τg; |Δ| itself stayed below e^{64} on every contour measured, τg ≥ 15 min); the argument
principle then follows Im log Δ (:mod:`continuation.certificates.argument`).

The callables come in groups by arithmetic — double (``f``, ``df_domega``), mpmath
(``f_mp``, ``df_domega_mp``), log (``log_f``, ``dlog_f_domega``), ball (``f_acb``) — and each
group may add its value-and-derivative call (``f_and_df``, ``f_and_df_mp``,
``log_f_and_dlog``), for functions whose value and derivative share their work (an Airy
determinant: one set of Airy values).  :attr:`CharacteristicEquation.double`, ``.mp``,
``.log`` and ``.ball`` give each group as one :class:`Arithmetic` record.
"""
from __future__ import annotations

import cmath
from dataclasses import dataclass, field, replace
from typing import Callable, Mapping, Sequence

import mpmath

ComplexFunction = Callable[..., complex]

KINDS = ("quasi-polynomial", "transcendental")

#: the engine's one default search box (re0, re1, im0, im1) for an equation that carries none:
#: the right part of the plane near the imaginary axis, with a sliver below the real axis so
#: that real roots are inside
DEFAULT_SEARCH_BOX = (-2.0, 2.0, -0.25, 20.0)


@dataclass(frozen=True)
class Arithmetic:
    """The evaluators of one arithmetic: Δ, its ω-derivative and both at once.

    ``f_and_df(omega, *p) -> (f, df)`` is the model's joint call when it has one, else the
    two calls made one after the other; for the log group ``f`` is log Δ and ``df`` is
    Δ'/Δ; the ball group has no derivative (``df`` None)."""

    name: str
    f: ComplexFunction
    df: ComplexFunction | None
    joint: ComplexFunction | None = None

    def f_and_df(self, omega, *p):
        if self.joint is not None:
            return self.joint(omega, *p)
        if self.df is None:
            raise NotImplementedError(f"{self.name} arithmetic: no derivative")
        return self.f(omega, *p), self.df(omega, *p)


@dataclass(frozen=True)
class CharacteristicEquation:
    """Δ(ω; p) = 0 with its derivatives, for double precision and for mpmath.

    Parameters
    ----------
    name : str
        Human-readable name, e.g. ``"pendulum (3.11)"``.
    parameters : tuple of str
        Names of the parameters, in the order the callables take them.
    values : mapping
        Default value of every parameter (the model's defaults, already in the units the
        callables expect).
    f, df_domega : callable
        ``f(omega, *p)`` and ``∂f/∂ω`` in complex128.
    df_dparams : mapping of str to callable, optional
        ``∂f/∂p`` for some parameters; missing ones are differentiated numerically.
    f_mp, df_domega_mp : callable, optional
        The same in mpmath at the current working precision.
    kind : str
        ``"quasi-polynomial"`` or ``"transcendental"``.
    delays : tuple of str or float
        For quasi-polynomials, the dimensionless delays (numbers or parameter names).
    time_unit : callable
        ``time_unit(values) -> seconds``: the time unit that makes ω dimensionless.
    expression : str
        The equation as text (for display and reports).
    quasi_coefficients : callable, optional
        ``quasi_coefficients(*p) -> {(m, n): p_mn}`` when Δ = Σ p_mn ω^m e^{nω} (commensurate
        delays); certificates then prove their own bounds (Pontryagin, proven radius).
    unstable_radius : callable, optional
        ``unstable_radius(*p) -> R``: a proven bound, no root with Re ω ≥ 0 has |ω| ≥ R, for
        transcendental Δ (e.g. the Airy determinants); supplied by the model (None where it
        cannot prove one at these parameters).
    radius_estimate : callable, optional
        ``radius_estimate(*p) -> R``: where roots with Re ω ≥ 0 are expected to end, not a
        bound; counts that say they are lower bounds start their contour there when no
        proven ``unstable_radius`` is known.
    f_acb : callable, optional
        ``f_acb(omega_acb, *p) -> acb``: ball-arithmetic evaluator (python-flint) for exact counts.
    proofs : callable, optional
        ``proofs(*p) -> SingularProofs``: a model's proven facts about a Δ with an essential
        singularity at ω = 0 (a root-free notch, a radius, a reduced function with the same
        zeros), from which :mod:`continuation.certificates.singular` makes counts that are
        proofs.
    search_box : (re0, re1, im0, im1), optional
        Where this equation's roots are searched when a routine is given no box (Hopf
        scans, boundaries, rightmost roots); None: :data:`DEFAULT_SEARCH_BOX`.
    singular_points : callable, optional
        ``singular_points(*p) -> tuple of complex``: essential singularities of Δ (not roots),
        e.g. ω = 0 and ω = −τr/τm for the rod models' Airy determinants.  Contours keep away
        from them.
    log_f : callable, optional
        ``log_f(omega, *p) -> complex``: log Δ = log|Δ| + i arg Δ in complex128, computed
        without forming Δ (any branch of arg: only increments of Im log Δ are used), finite
        where |Δ| is beyond double range.  Raises NumericalFailure where it cannot be
        trusted (never a silently wrong value).
    dlog_f_domega : callable, optional
        ``dlog_f_domega(omega, *p) -> complex``: the logarithmic derivative Δ'/Δ, with
        ``log_f``.
    f_and_df, f_and_df_mp, log_f_and_dlog : callable, optional
        Value and derivative in one call, ``(omega, *p) -> (value, derivative)``, in double,
        mpmath and log arithmetic (same results as the separate calls; cheaper where the two
        share their work).
    conjugate_symmetric : bool
        Declared by the model: Δ(ω̄) = conj Δ(ω) at real parameter values (real
        coefficients).  Windings and notch searches then evaluate one half of a contour
        symmetric about the real axis.  Never inferred from samples.
    """

    name: str
    parameters: tuple[str, ...]
    values: Mapping[str, float]
    f: ComplexFunction
    df_domega: ComplexFunction
    df_dparams: Mapping[str, ComplexFunction] = field(default_factory=dict)
    f_mp: ComplexFunction | None = None
    df_domega_mp: ComplexFunction | None = None
    kind: str = "transcendental"
    delays: tuple = ()
    time_unit: Callable[[Mapping[str, float]], float] = lambda values: 1.0
    expression: str = ""
    quasi_coefficients: Callable[..., dict] | None = None
    unstable_radius: Callable[..., float] | None = None
    radius_estimate: Callable[..., float] | None = None
    f_acb: Callable | None = None
    proofs: Callable | None = None
    singular_points: Callable[..., tuple] | None = None
    log_f: ComplexFunction | None = None
    dlog_f_domega: ComplexFunction | None = None
    search_box: tuple | None = None
    f_and_df: Callable[..., tuple] | None = None
    f_and_df_mp: Callable[..., tuple] | None = None
    log_f_and_dlog: Callable[..., tuple] | None = None
    conjugate_symmetric: bool = False

    @property
    def double(self) -> Arithmetic:
        """The complex128 evaluators."""
        return Arithmetic("double", self.f, self.df_domega, self.f_and_df)

    @property
    def mp(self) -> Arithmetic | None:
        """The mpmath evaluators (working precision of the caller's context), or None."""
        if self.f_mp is None:
            return None
        return Arithmetic("mpmath", self.f_mp, self.df_domega_mp, self.f_and_df_mp)

    @property
    def log(self) -> Arithmetic | None:
        """log Δ and Δ'/Δ in complex128 (:attr:`log_f`), or None."""
        if self.log_f is None:
            return None
        return Arithmetic("log", self.log_f, self.dlog_f_domega, self.log_f_and_dlog)

    @property
    def ball(self) -> Arithmetic | None:
        """Ball arithmetic (python-flint ``acb``), value only, or None."""
        if self.f_acb is None:
            return None
        return Arithmetic("ball", self.f_acb, None)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}; got {self.kind!r}")
        missing = [p for p in self.parameters if p not in self.values]
        if missing:
            raise ValueError(f"values: no default for parameter(s) {', '.join(missing)}")

    @property
    def box(self) -> tuple:
        """The search box: ``search_box``, or the engine's default."""
        return tuple(self.search_box) if self.search_box is not None else DEFAULT_SEARCH_BOX

    def bind(self, values: Mapping[str, float] | None = None, **overrides) -> "BoundCharacteristic":
        """Fix all parameters: returns a function of ω alone."""
        merged = dict(self.values)
        if values:
            merged.update(values)
        merged.update(overrides)
        unknown = set(merged) - set(self.parameters)
        if unknown:
            raise ValueError(
                f"unknown parameter(s) {', '.join(sorted(unknown))}; "
                f"valid: {', '.join(self.parameters)}")
        return BoundCharacteristic(self, tuple(float(merged[p]) for p in self.parameters))

    def with_values(self, **overrides) -> "CharacteristicEquation":
        """Copy with some default values replaced."""
        values = dict(self.values)
        values.update(overrides)
        return replace(self, values=values)


@dataclass(frozen=True)
class BoundCharacteristic:
    """A characteristic function with every parameter fixed: ω ↦ Δ(ω)."""

    equation: CharacteristicEquation
    args: tuple[float, ...]

    @property
    def values(self) -> dict[str, float]:
        return dict(zip(self.equation.parameters, self.args))

    def f(self, omega: complex) -> complex:
        return complex(self.equation.f(omega, *self.args))

    def df(self, omega: complex) -> complex:
        return complex(self.equation.df_domega(omega, *self.args))

    def f_and_df(self, omega: complex) -> tuple[complex, complex]:
        """(Δ(ω), Δ'(ω)) in complex128, in one call where the model has one."""
        value, slope = self.equation.double.f_and_df(omega, *self.args)
        return complex(value), complex(slope)

    @property
    def has_log(self) -> bool:
        """Does the model supply log Δ (``log_f`` and ``dlog_f_domega``)?"""
        return self.equation.log_f is not None and self.equation.dlog_f_domega is not None

    def log_f(self, omega: complex) -> complex:
        """log Δ(ω) (any branch of Im): the model's ``log_f``, else log of ``f``.

        Raises NumericalFailure where Δ = 0 or is not finite (without ``log_f``, wherever Δ
        is beyond double range)."""
        if self.equation.log_f is not None:
            return complex(self.equation.log_f(omega, *self.args))
        return _log(self.f(omega), omega, self.equation.name)

    def dlog_f(self, omega: complex) -> complex:
        """Δ'(ω)/Δ(ω): the model's ``dlog_f_domega``, else ``df/f``."""
        if self.equation.dlog_f_domega is not None:
            return complex(self.equation.dlog_f_domega(omega, *self.args))
        value = self.f(omega)
        if value == 0 or not cmath.isfinite(value):
            _log(value, omega, self.equation.name)
        return self.df(omega) / value

    @property
    def has_mp(self) -> bool:
        return self.equation.f_mp is not None and self.equation.df_domega_mp is not None

    def f_mp(self, omega):
        if self.equation.f_mp is None:
            raise NotImplementedError(f"{self.equation.name}: no mpmath evaluator")
        return self.equation.f_mp(mpmath.mpmathify(omega), *[mpmath.mpf(a) for a in self.args])

    def df_mp(self, omega):
        if self.equation.df_domega_mp is None:
            raise NotImplementedError(f"{self.equation.name}: no mpmath derivative")
        return self.equation.df_domega_mp(mpmath.mpmathify(omega),
                                          *[mpmath.mpf(a) for a in self.args])

    def f_and_df_mp(self, omega):
        """(Δ(ω), Δ'(ω)) in mpmath at the working precision."""
        group = self.equation.mp
        if group is None or group.df is None:
            raise NotImplementedError(f"{self.equation.name}: no mpmath evaluator")
        return group.f_and_df(mpmath.mpmathify(omega), *[mpmath.mpf(a) for a in self.args])

    def log_f_and_dlog(self, omega: complex) -> tuple[complex, complex]:
        """(log Δ(ω), Δ'(ω)/Δ(ω)): the model's log group, else from ``f`` and ``df``."""
        group = self.equation.log
        if group is not None and group.df is not None:
            value, slope = group.f_and_df(omega, *self.args)
            return complex(value), complex(slope)
        return self.log_f(omega), self.dlog_f(omega)

    def dp(self, name: str, omega: complex) -> complex:
        """∂Δ/∂p at ω: symbolic when the model supplied it, else a central difference."""
        exact = self.equation.df_dparams.get(name)
        if exact is not None:
            from continuation.errors import NumericalFailure
            try:
                return complex(exact(omega, *self.args))
            except NumericalFailure:
                pass   # the model's formula cancelled: difference the (robust) function instead
        index = self._index(name)
        p = self.args[index]
        h = 1e-6 * max(abs(p), 1e-3)
        plus = list(self.args)
        minus = list(self.args)
        plus[index] = p + h
        minus[index] = p - h
        return (complex(self.equation.f(omega, *plus)) - complex(self.equation.f(omega, *minus))) / (2 * h)

    def with_param(self, name: str, value: float) -> "BoundCharacteristic":
        args = list(self.args)
        args[self._index(name)] = float(value)
        return BoundCharacteristic(self.equation, tuple(args))

    def param(self, name: str) -> float:
        return self.args[self._index(name)]

    def time_unit(self) -> float:
        return float(self.equation.time_unit(self.values))

    def quasi_coefficients(self) -> dict | None:
        q = self.equation.quasi_coefficients
        return None if q is None else q(*self.args)

    def unstable_radius(self) -> float | None:
        r = self.equation.unstable_radius
        value = None if r is None else r(*self.args)
        return None if value is None else float(value)

    def radius_estimate(self) -> float | None:
        r = self.equation.radius_estimate
        return None if r is None else float(r(*self.args))

    def singular_points(self) -> tuple:
        s = self.equation.singular_points
        return () if s is None else tuple(complex(z) for z in s(*self.args))

    def proofs(self):
        """The model's proven facts at these parameters (``CharacteristicEquation.proofs``),
        or None."""
        p = self.equation.proofs
        return None if p is None else p(*self.args)

    def f_acb(self, omega):
        if self.equation.f_acb is None:
            raise NotImplementedError(f"{self.equation.name}: no ball-arithmetic evaluator")
        return self.equation.f_acb(omega, *self.args)

    def _index(self, name: str) -> int:
        try:
            return self.equation.parameters.index(name)
        except ValueError:
            raise ValueError(
                f"unknown parameter {name!r}; valid: {', '.join(self.equation.parameters)}") from None


def array_form(fn):
    """``z -> (Δ(z), Δ'(z))`` on an array for a bound characteristic function whose model
    has an array form of its double evaluator (``f.many``, the rods' Airy determinants), else
    None: element by element the same values as ``fn.f``, ``fn.df`` (the scans and box
    searches sample many points at once through it)."""
    if type(fn) is not BoundCharacteristic:
        return None
    many = getattr(fn.equation.f, "many", None)
    if many is None:
        return None
    args = fn.args
    return lambda z: many(z, *args)


def _log(value: complex, omega, name: str) -> complex:
    from continuation.errors import NumericalFailure
    if value == 0 or not cmath.isfinite(value):
        raise NumericalFailure(f"{name}: log Δ undefined at ω = {omega} (Δ = {value}); the model "
                               "supplies no log_f")
    return cmath.log(value)


def from_callables(f: ComplexFunction, df: ComplexFunction, *, name: str = "user function",
                   f_mp: ComplexFunction | None = None, df_mp: ComplexFunction | None = None,
                   parameters: Sequence[str] = (), values: Mapping[str, float] | None = None,
                   kind: str = "transcendental") -> CharacteristicEquation:
    """Wrap plain callables ``f(omega, *p)`` into a :class:`CharacteristicEquation`."""
    return CharacteristicEquation(name=name, parameters=tuple(parameters), values=dict(values or {}),
                                  f=f, df_domega=df, f_mp=f_mp, df_domega_mp=df_mp, kind=kind)
