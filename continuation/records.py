"""Typed records that solvers return and reports read.

Nothing here computes; these are the results of computations, with what is needed to judge
them (residuals, brackets, precision used, certificates).  In a notebook each shows as a small
table (``_repr_html_``, built by :func:`html_table`, which any result type may use).
"""
from __future__ import annotations

import html
import math
from dataclasses import dataclass, field, asdict
from typing import Any, Optional


def html_table(title: str, rows, *, note: str | None = None) -> str:
    """A small two-column HTML table (field, value) with a caption: the notebook display of a
    result record.  ``rows`` are (name, value) pairs; values are shown with ``str`` and escaped;
    a value ``None`` shows as "—"."""
    def cell(value) -> str:
        return "—" if value is None else html.escape(str(value))
    body = "".join(f"<tr><th style='text-align:left'>{html.escape(str(k))}</th><td style='text-align:left'>"
                   f"{cell(v)}</td></tr>" for k, v in rows)
    foot = f"<tr><td colspan='2'><small>{html.escape(note)}</small></td></tr>" if note else ""
    return f"<table><caption style='text-align:left'><b>{html.escape(title)}</b></caption>{body}{foot}</table>"


def format_complex(z: complex, digits: int = 10) -> str:
    """``-0.5+1.25j`` as ``−0.5 + 1.25i`` with ``digits`` significant digits."""
    sign = "+" if z.imag >= 0 else "−"
    return f"{z.real:.{digits}g} {sign} {abs(z.imag):.{digits}g}i"


@dataclass(frozen=True)
class Root:
    """A root ω of a characteristic function (dimensionless, in the model's time unit).

    ``residual`` is |Δ(ω)|; ``condition`` is 1/|Δ'(ω)| (the error in ω per unit error in Δ);
    ``precision`` is "double" or "mp<digits>".
    """

    omega: complex
    multiplicity: int = 1
    residual: float = float("nan")
    condition: float = float("nan")
    precision: str = "double"
    on_imaginary_axis: bool = False

    def __repr__(self) -> str:
        axis = ", on the imaginary axis" if self.on_imaginary_axis else ""
        return (f"Root({self.omega.real:+.12g}{self.omega.imag:+.12g}j, multiplicity {self.multiplicity}, "
                f"|Δ|={self.residual:.1e}, {self.precision}{axis})")

    def as_json(self) -> dict:
        return {"re": self.omega.real, "im": self.omega.imag, "multiplicity": self.multiplicity,
                "residual": self.residual, "on_imaginary_axis": self.on_imaginary_axis}


@dataclass(frozen=True)
class Certificate:
    """How many roots lie in Re ω > 0, and how that was established.

    ``method`` names the route ("pontryagin", "argument-principle", "argument-principle-ball");
    ``evidence`` holds what a reader needs to re-check it (zeros found, contour, winding
    numbers, bounds).  ``proof`` is True only when the count is rigorous (ball arithmetic, or
    a criterion whose hypotheses were all verified).
    """

    unstable_roots: int
    method: str
    proof: bool
    evidence: dict = field(default_factory=dict)

    @property
    def stable(self) -> bool:
        return self.unstable_roots == 0

    def __repr__(self) -> str:
        return (f"Certificate({self.unstable_roots} unstable root(s), {self.method}, "
                f"{'proof' if self.proof else 'not a proof'})")

    def _repr_html_(self) -> str:
        evidence = [(f"evidence: {k}", _short(v)) for k, v in self.evidence.items()]
        return html_table("Certificate", [("unstable roots (Re ω > 0)", self.unstable_roots),
                                          ("verdict", "stable" if self.stable else "unstable"),
                                          ("method", self.method), ("proof", "yes" if self.proof else "no")]
                          + evidence)


@dataclass(frozen=True)
class HopfPoint:
    """A pair of simple roots ±iξ crossing the imaginary axis at parameter ``value``.

    ``omega`` is ξ (dimensionless, imaginary part); ``crossing`` is "to_unstable" or
    "to_stable" as the parameter increases; ``transversality`` is dRe ω/dp at the crossing;
    ``bracket`` is the parameter interval in which the crossing was detected.
    ``nonresonant`` records Theorem B.2.8(i): no other root is an integer multiple of iξ.
    """

    parameter: str
    value: float
    omega: float
    crossing: str
    transversality: float
    bracket: tuple[float, float]
    nonresonant: Optional[bool] = None
    residual: float = float("nan")
    precision: str = "double"
    criticality: Optional[str] = None
    lyapunov: Optional[float] = None
    certified: bool = False
    certificates: tuple = ()
    kind: str = "hopf"

    def __repr__(self) -> str:
        return (f"HopfPoint({self.parameter}={self.value:.12g}, ξ={self.omega:.12g}, {self.crossing}, "
                f"dRe ω/dp={self.transversality:.4g}, criticality={self.criticality}, certified={self.certified})")

    def _repr_html_(self) -> str:
        return html_table("Hopf point", [
            ("parameter", self.parameter), ("value", f"{self.value:.12g}"),
            ("frequency ξ (roots ±iξ)", f"{self.omega:.12g}"), ("crossing", self.crossing),
            ("dRe ω/dp", f"{self.transversality:.4g}"),
            ("bracket", f"[{self.bracket[0]:.12g}, {self.bracket[1]:.12g}]"),
            ("criticality", self.criticality), ("first Lyapunov coefficient", self.lyapunov),
            ("non-resonant", self.nonresonant), ("|Δ(iξ)|", f"{self.residual:.2e}"),
            ("precision", self.precision), ("certified", "yes" if self.certified else "no")])

    @classmethod
    def from_crossing(cls, parameter, value, omega, transversality, bracket, **extra) -> "HopfPoint":
        crossing = "to_unstable" if transversality > 0 else "to_stable"
        return cls(parameter=parameter, value=value, omega=abs(omega), crossing=crossing,
                   transversality=transversality, bracket=tuple(bracket), **extra)


@dataclass(frozen=True)
class MergerPoint:
    """Two real roots meet and become a complex pair (stable node → stable spiral)."""

    parameter: str
    value: float
    omega: float
    bracket: tuple[float, float]
    direction: str = "real_to_complex"  # as the parameter increases
    kind: str = "real_to_complex"


@dataclass(frozen=True)
class DerivationCheck:
    """A symbolic identity the model must satisfy, checked by sympy."""

    name: str
    identity: str
    passed: bool
    detail: str = ""
    reference: str = ""   # thesis equation number(s)

    def line(self) -> str:
        return f"{'PASS' if self.passed else 'FAIL'}  {self.name}: {self.identity}" + (
            f"  [{self.detail}]" if self.detail else "")


def _short(value, limit: int = 120) -> str:
    text = str(value)
    return text if len(text) <= limit else text[:limit - 1] + "…"


def to_jsonable(obj: Any) -> Any:
    """Dataclasses, complex numbers, tuples and numpy values into JSON-ready values.

    The one serialiser of the project: a complex number is ``{"re": …, "im": …}``, NaN is
    ``null``, ±∞ is ``"inf"``/``"-inf"`` (JSON has neither).  numpy arrays and scalars are
    recognised by their ``tolist`` without importing numpy here.
    """
    if type(obj).__module__ == "numpy" and hasattr(obj, "tolist"):
        return to_jsonable(obj.tolist())
    if hasattr(obj, "__dataclass_fields__"):
        return {k: to_jsonable(v) for k, v in asdict(obj).items()}
    if isinstance(obj, complex):
        return {"re": obj.real, "im": obj.imag}
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, float) and obj != obj:
        return None
    if isinstance(obj, float) and obj in (math.inf, -math.inf):
        return "inf" if obj > 0 else "-inf"   # JSON has no infinity (e.g. |Δ| beyond double range)
    return obj
