"""The model layer's core: named parameters and the Model interface.

A model holds its parameters (symbol, unit, default, valid range, description), its nonlinear
equations in sympy, and returns the engine's objects: a
:class:`continuation.CharacteristicEquation`, a delay right-hand side for the time stepper,
and its derivation checks.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Callable, Mapping

from continuation.equation.units import parse_quantity


@dataclass(frozen=True)
class Parameter:
    """A model parameter.

    Parameters
    ----------
    name : str
        Spelled-out thesis notation (``tau_g``, ``ell_over_ell_c``).
    unit : str
        ``"s"``, ``"m"``, ``"Pa"``, or ``"1"`` (dimensionless); other SI units (``"kg/m^3"``,
        ``"m/s^2"``) are accepted as plain numbers only.
    default : float
        Default value in SI (Table 3.1 where the thesis gives one).
    low, high : float
        Valid range; ``low_open``/``high_open`` say whether the ends are excluded.
    """

    name: str
    unit: str
    default: float
    low: float = -math.inf
    high: float = math.inf
    description: str = ""
    symbol: str = ""
    low_open: bool = False
    high_open: bool = False

    @property
    def range_text(self) -> str:
        left = "(" if self.low_open or self.low == -math.inf else "["
        right = ")" if self.high_open or self.high == math.inf else "]"
        unit = "" if self.unit == "1" else f" {self.unit}"
        return f"{left}{_fmt(self.low)}, {_fmt(self.high)}{right}{unit}"

    def parse(self, text: str | float) -> float:
        """Parse (with unit suffix) and validate; returns SI.  Raises ValueError."""
        dimension = self.unit if self.unit in ("s", "m", "Pa") else "1"
        try:
            value = parse_quantity(text, dimension, self.name)
        except ValueError as exc:
            raise ValueError(f"{exc}; valid range {self.range_text}") from None
        if value == 0 and isinstance(text, str) and re.search(r"[1-9]", text.split("e")[0].split("E")[0]):
            # 1e-400 reads as 0.0: a value the user did not give, refused rather than used
            raise ValueError(f"{self.name}: {text.strip()!r} is below the smallest positive "
                             f"double (underflows to 0); valid range {self.range_text}")
        return self.validate(value)

    def validate(self, value: float) -> float:
        if not math.isfinite(value):
            raise ValueError(f"{self.name} must be a finite number in {self.range_text}; got {value}")
        too_low = value < self.low or (self.low_open and value == self.low)
        too_high = value > self.high or (self.high_open and value == self.high)
        if too_low or too_high:
            raise ValueError(f"{self.name} must be in {self.range_text}; got {_fmt(value)}")
        return float(value)


def _fmt(x: float) -> str:
    if x == math.inf:
        return "inf"
    if x == -math.inf:
        return "-inf"
    return f"{x:g}"


@dataclass(frozen=True)
class Alias:
    """A parameter accepted in place of another, e.g. ``ell_over_ell_c`` for ``ell``.

    ``to_target(value, params)`` converts to the target parameter's SI value given the other
    resolved parameters; ``from_target`` is the inverse.
    """

    name: str
    target: str
    to_target: Callable[[float, Mapping[str, float]], float]
    from_target: Callable[[float, Mapping[str, float]], float]
    parameter: Parameter = None


class Model:
    """Base class of every model.

    Subclasses set ``name``, ``description``, ``reference`` and ``parameters`` (a tuple of
    :class:`Parameter`), optionally ``aliases``, and implement :meth:`characteristic`,
    :meth:`derivation_checks` and (for the time stepper) :meth:`rhs`.  The class satisfies
    the command line's protocol :class:`continuation.cli.protocol.CommandLineModel`.
    """

    name: str = ""
    description: str = ""
    reference: str = ""
    parameters: tuple[Parameter, ...] = ()
    aliases: tuple[Alias, ...] = ()
    #: the parameter ``motility hopf`` varies by default
    default_hopf_parameter: str | None = None
    #: (re0, re1, im0, im1): where the model's roots are searched by default (None: the
    #: engine's default box)
    search_box: tuple | None = None
    #: ``simulate(t_end=None, **options)`` in subclasses that have a time-stepper run
    simulate = None
    #: values of ``simulate(dimension=...)`` when a model offers several simulations
    simulation_dimensions: tuple = ()

    def __init__(self, **overrides):
        self.values = self.resolve(overrides)

    # -- parameters -------------------------------------------------------------------------
    @property
    def parameter_map(self) -> dict[str, Parameter]:
        return {p.name: p for p in self.parameters}

    def resolve(self, overrides: Mapping[str, str | float]) -> dict[str, float]:
        """Defaults updated by ``overrides`` (strings with unit suffixes or numbers), validated.

        Raises ValueError naming the parameter for unknown names and out-of-range values.
        """
        params = self.parameter_map
        alias_map = {a.name: a for a in self.aliases}
        values = {name: p.default for name, p in params.items()}
        pending_alias = []
        for key, raw in overrides.items():
            if key in params:
                values[key] = params[key].parse(raw)
            elif key in alias_map:
                pending_alias.append((alias_map[key], raw))
            else:
                valid = ", ".join(list(params) + list(alias_map))
                raise ValueError(f"unknown parameter {key!r} for model {self.name}; valid: {valid}")
        for alias, _ in pending_alias:
            # ell and ell_over_ell_c together: one of them would be silently ignored
            given = [a.name for a, _ in pending_alias if a.target == alias.target]
            if alias.target in overrides or len(given) > 1:
                names = ([alias.target] if alias.target in overrides else []) + given
                raise ValueError(f"{' and '.join(names)} set the same parameter "
                                 f"({alias.target}); give one of them")
        for alias, raw in pending_alias:
            value = alias.parameter.parse(raw) if alias.parameter else float(raw)
            values[alias.target] = params[alias.target].validate(alias.to_target(value, values))
        self.check_consistency(values)
        return values

    def check_consistency(self, values: Mapping[str, float]) -> None:
        """Cross-parameter rules (override; raise ValueError naming the parameter)."""

    def describe_parameters(self) -> list[dict]:
        rows = [{"name": p.name, "symbol": p.symbol, "unit": p.unit, "default": p.default,
                 "range": p.range_text, "description": p.description} for p in self.parameters]
        for a in self.aliases:
            rows.append({"name": a.name, "symbol": a.parameter.symbol if a.parameter else "",
                         "unit": a.parameter.unit if a.parameter else "1", "default": None,
                         "range": a.parameter.range_text if a.parameter else "",
                         "description": f"alias for {a.target}"})
        return rows

    # -- what a model provides ----------------------------------------------------------------
    def characteristic(self):
        """The :class:`continuation.CharacteristicEquation` at the current values."""
        offered = (["derive"] + (["simulate"] if callable(getattr(self, "simulate", None)) else [])
                   + list(getattr(self, "extra_commands", ())))
        raise NotImplementedError(f"model: {self.name} has no characteristic equation (roots, "
                                  f"check, hopf, boundary, sweep and orbits need one); "
                                  f"{self.name} supports: {', '.join(offered)}")

    def derivation_checks(self):
        """List of :class:`continuation.DerivationCheck`."""
        return []

    def rhs(self):
        """The nonlinear delay system for the time stepper."""
        raise NotImplementedError(f"{self.name}: no time-stepper right-hand side yet")

    def hopf_extra(self, name: str, point) -> dict:
        """Model-specific fields of a Hopf point's ``hopf --json`` row (none by default)."""
        return {}

    def boundary_kind(self, equation, curve) -> str:
        """The label of a traced Hopf boundary curve in ``boundary`` output (``"hopf"``; the
        rods tell their flutter pair from the near-zero root family)."""
        return "hopf"

    def extra_boundaries(self, equation, x, y) -> list:
        """Boundaries the Hopf scan cannot find, as ``(kind, curves, note)`` (none by default;
        the rods' near-zero root family)."""
        return []

    def equation_parameter(self, name: str):
        """The map of command-line parameter ``name`` to the characteristic equation's
        parameter (an object with ``equation_name``, ``to_equation`` and ``from_equation``),
        or None when ``name`` is one of the equation's own parameters."""
        return None

    def with_values(self, **values) -> "Model":
        """A copy with some parameter values (SI numbers or unit strings) replaced."""
        return type(self)(**{**self.values, **values})

    def system_at(self, parameter: str):
        """``value -> DelaySystem`` along ``parameter`` (for normal forms), or None when the model
        has no time-stepper system with symbolic derivatives."""
        try:
            system = self.rhs()
        except NotImplementedError:
            return None
        if getattr(system, "jacobians", None) is None or parameter not in self.values:
            return None
        return lambda value: self.with_values(**{parameter: value}).rhs()

    #: "s" when the model's simulations run in SI time, "1" when dimensionless
    time_dimension: str = "s"

    #: longest ``--t-end`` accepted, in the model's time (None: 1e5 time units for
    #: dimensionless models, 365 days for SI ones); the stepper's work grows with it
    max_t_end: float | None = None

    def parse_t_end(self, text: str) -> float:
        """``--t-end`` in the model's time (unit suffixes for SI models), at most ``max_t_end``."""
        high = self.max_t_end
        if high is None:
            high = 1e5 if self.time_dimension == "1" else 365 * 86400.0
        t_end = Parameter("t_end", self.time_dimension, 0.0, 0.0, high, low_open=True).parse(text)
        return t_end

    def summary(self) -> dict:
        return {"name": self.name, "description": self.description, "reference": self.reference,
                "parameters": self.describe_parameters()}
