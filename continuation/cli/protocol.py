"""What the command line asks of a model: the protocol every model (registered through the
``motility.models`` entry point or loaded from ``path/to/model.py:NAME``) satisfies.

:class:`models.base.Model` implements it, with defaults for the optional capabilities, so a
model defines only what it has.  The engine never imports ``models/``; this protocol is the
whole contract between them.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Mapping, Protocol, runtime_checkable

if TYPE_CHECKING:   # for the annotations only: --help and models need no mpmath
    from continuation.equation.characteristic import CharacteristicEquation


@runtime_checkable
class EquationParameterMap(Protocol):
    """A command-line parameter mapped to one of the characteristic equation's parameters
    (rods: ``ell`` in metres ↦ ``ell_over_ell_c``)."""

    equation_name: str

    def to_equation(self, value: float) -> float: ...

    def from_equation(self, value: float) -> float: ...


@runtime_checkable
class CommandLineModel(Protocol):
    """The members ``motility`` uses.

    Attributes
    ----------
    name, description, reference : str
    parameters, aliases : tuples of parameter records (``name``, ``parse(text)``, …)
    values : mapping of parameter name to its value (SI)
    search_box : (re0, re1, im0, im1) or None
        Where the model's roots are searched by default (roots, hopf, boundary, sweep);
        None: the engine's default (:data:`continuation.equation.characteristic.DEFAULT_SEARCH_BOX`).
        Put on the equation by :func:`equation_of`.
    simulate : callable or None
        ``simulate(t_end=None, **options)`` -> a Simulation (or a summary dict); None when
        the model has no time-stepper run.
    simulation_dimensions : tuple
        The values ``simulate(dimension=...)`` accepts (empty: a single simulation).
    """

    name: str
    description: str
    reference: str
    parameters: tuple
    aliases: tuple
    values: Mapping[str, float]
    search_box: tuple | None
    simulate: Callable[..., Any] | None
    simulation_dimensions: tuple

    @property
    def parameter_map(self) -> Mapping[str, Any]: ...

    def characteristic(self) -> CharacteristicEquation: ...

    def derivation_checks(self) -> list: ...

    def with_values(self, **values) -> "CommandLineModel": ...

    def system_at(self, parameter: str) -> Callable | None: ...

    def boundary_kind(self, equation: CharacteristicEquation, curve) -> str: ...

    def extra_boundaries(self, equation: CharacteristicEquation, x, y) -> list: ...

    def parse_t_end(self, text: str) -> float: ...

    def hopf_extra(self, name: str, point) -> dict:
        """Model-specific fields of a ``hopf --json`` row ({} when none)."""

    def equation_parameter(self, name: str) -> EquationParameterMap | None:
        """The map of a command-line parameter to the equation's, or None when ``name`` is
        itself a parameter of the characteristic equation."""


def equation_of(model: CommandLineModel, command: str = "this command") -> CharacteristicEquation:
    """The model's characteristic equation, carrying the model's search box; a UsageError
    (exit 2) naming what the model supports when it has none."""
    from dataclasses import replace
    from continuation.cli._checks import characteristic_of
    equation = characteristic_of(model, command)
    if model.search_box is not None and equation.search_box is None:
        equation = replace(equation, search_box=tuple(model.search_box))
    return equation
