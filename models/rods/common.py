"""What the two rod models share: parameter mapping to their characteristic equations."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping

from continuation.equation.characteristic import CharacteristicEquation
from models.base import Model
from models.rods.parameters import critical_length_of, ell_alias


@dataclass(frozen=True)
class EquationParameter:
    """How a model parameter (as the command line names it) maps to an equation parameter.

    ``to_equation(value_SI)`` gives the value the characteristic equation takes, and
    ``from_equation`` the inverse; e.g. ``ell`` (metres) ↦ ``ell_over_ell_c = ell / ℓc``.
    """

    name: str
    equation_name: str
    to_equation: Callable[[float], float]
    from_equation: Callable[[float], float]


class RodModel(Model):
    """Base of the rod models: ``ell`` in metres with the alias ``ell_over_ell_c``."""

    aliases = (ell_alias(),)
    default_hopf_parameter = "ell_over_ell_c"
    #: where Hopf roots are followed: Im ω̂ ≥ 0.3 keeps contours away from the essential
    #: singularity of the Airy determinant at ω = 0 (the flutter frequency is ξ ≈ 0.86)
    search_box = (-0.6, 0.6, 0.3, 3.0)
    hopf_box = default_box = search_box

    def boundary_kind(self, equation, curve) -> str:
        """``"flutter"`` or ``"near_zero"`` (:func:`models.rods.near_zero.curve_kind`)."""
        from models.rods.near_zero import curve_kind
        return curve_kind(self, equation, curve)

    def extra_boundaries(self, equation, x, y, values=None):
        """The near-zero family's boundary (:func:`models.rods.near_zero.extra_boundaries`)."""
        from models.rods.near_zero import extra_boundaries
        return extra_boundaries(self, equation, x, y, values)

    def hopf_extra(self, name: str, point) -> dict:
        """``ell_over_ell_c`` and ``ell`` (m) of a Hopf point along ℓ (the `hopf --json` fields)."""
        if name != "ell_over_ell_c":
            return {}
        return {"ell_over_ell_c": point.value, "ell": point.value * self.ell_c}
    #: names of the characteristic equation's parameters, in order (subclasses)
    equation_parameters: tuple[str, ...] = ()

    @property
    def ell_c(self) -> float:
        """Self-buckling length ℓc (m) at the current E, r, ρ, g (thesis (3.36))."""
        return critical_length_of(self.values)

    def equation_values(self, values: Mapping[str, float] | None = None) -> dict[str, float]:
        """Model values (SI) → the characteristic equation's values (``ell`` → ℓ/ℓc)."""
        values = dict(self.values if values is None else values)
        values["ell_over_ell_c"] = values.pop("ell") / critical_length_of(values)
        return {name: values[name] for name in self.equation_parameters}

    def equation_parameter(self, name: str) -> EquationParameter:
        """Map a command-line parameter name to the equation's parameter.

        ``equation_parameter("ell")`` converts metres to ℓ/ℓc with ℓc at the current
        E, r, ρ, g; equation parameters map to themselves.  Raises ValueError otherwise.
        """
        if name == "ell":
            ell_c = self.ell_c
            return EquationParameter("ell", "ell_over_ell_c", lambda ell: ell / ell_c,
                                     lambda x: x * ell_c)
        if name in self.equation_parameters:
            return EquationParameter(name, name, lambda v: v, lambda v: v)
        raise ValueError(f"parameter {name!r} of model {self.name} is not a parameter of its "
                         f"characteristic equation; valid: ell, "
                         f"{', '.join(self.equation_parameters)}")

    def _equation(self, **kwargs) -> CharacteristicEquation:
        return CharacteristicEquation(parameters=self.equation_parameters,
                                      values=self.equation_values(),
                                      time_unit=lambda values: float(values["tau_r"]),
                                      kind="transcendental", conjugate_symmetric=True, **kwargs)
