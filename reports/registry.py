"""Registries of figure builders and published values.

A figure is two functions: ``compute(quick) -> data`` (JSON-ready, cached) and
``plot(data) -> matplotlib Figure``; its caption is text or a function of the data, so the
numbers a caption quotes are the computed ones.  A published value is ``compute(quick) -> Computed``,
compared with its reference number at the tolerance the reference's digits imply.

A reference is either a number *printed in the thesis* (``source="printed"``) or a closed form
the thesis states, *evaluated* here by hand (``source="closed_form"``): the report shows the two
in separate columns, so a number the thesis does not print is never presented as the thesis'.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from decimal import Decimal
from typing import Callable


#: where a value's reference number comes from (report column headings)
SOURCES = {"printed": "printed in the thesis", "closed_form": "closed form stated in the thesis, evaluated"}


@dataclass(frozen=True)
class FigureSpec:
    id: str
    title: str
    caption: str | Callable[[dict], str]
    compute: Callable[[bool], dict]
    plot: Callable[[dict], object]
    method: str = ""
    #: the thesis chapter whose models the figure shows (figures beyond the thesis' own, whose
    #: ids do not say it: ``figN_M`` is chapter N)
    chapter: int | None = None
    #: rough seconds of ``compute`` + drawing on an idle core, for the build's schedule only
    #: (longest first) until the cache has measured it; never part of a result
    cost: float = 1.0
    #: name of a computation this item shares with others in one process (a cached function
    #: of ``quick``): the build hands the items of one name to one worker, so it runs once
    shares: str = ""

    def caption_for(self, data: dict) -> str:
        """The caption, with the numbers it quotes taken from ``data``."""
        return self.caption(data) if callable(self.caption) else self.caption


@dataclass(frozen=True)
class Computed:
    """A computed number with how it was obtained and its second route."""

    value: float
    method: str
    second_value: float | None = None
    second_method: str = ""
    note: str = ""


@dataclass(frozen=True)
class ValueSpec:
    id: str
    description: str
    published: str          # the reference number, e.g. "0.993" (printed) or "5.94" (closed form evaluated)
    unit: str
    reference: str          # where the thesis states it
    compute: Callable[[bool], Computed]
    scale: float = 1.0      # computed value (SI) / scale is compared with the published number
    tolerance: float | None = None  # overrides the digits rule
    reason: str = ""        # stated reason when the thesis' digits are not reproduced
    source: str = "printed"  # a key of SOURCES
    headline: str = ""       # short label: one of the thesis' key results, shown first in the report
    figure: str = ""         # id of the figure that shows the value
    shares: str = ""         # as FigureSpec.shares

    def __post_init__(self):
        if self.source not in SOURCES:
            raise ValueError(f"source must be one of {sorted(SOURCES)}; got {self.source!r}")

    @property
    def printed(self) -> str | None:
        """The number as printed in the thesis, or None when the thesis prints none."""
        return self.published if self.source == "printed" else None

    @property
    def closed_form(self) -> str | None:
        """The thesis' closed form evaluated, or None when the reference is a printed number."""
        return self.published if self.source == "closed_form" else None

    def implied_tolerance(self) -> float:
        """Half a unit in the last printed digit (``0.993`` → 5e-4)."""
        if self.tolerance is not None:
            return self.tolerance
        exponent = Decimal(self.published).as_tuple().exponent
        return 0.5 * 10.0 ** exponent


FIGURES: dict[str, FigureSpec] = {}
VALUES: dict[str, ValueSpec] = {}


def figure(id: str, title: str, caption: str | Callable[[dict], str], plot: Callable[[dict], object], method: str = "",
           chapter: int | None = None, cost: float = 1.0, shares: str = ""):
    def wrap(compute):
        if chapter is None and not re.match(r"fig\d+_", id):
            raise ValueError(f"figure {id!r}: an id that is not figN_M needs its chapter")
        FIGURES[id] = FigureSpec(id, title, caption, compute, plot, method, chapter, cost, shares)
        return compute
    return wrap


def value(id: str, description: str, published: str, unit: str, reference: str, *, scale: float = 1.0,
          tolerance: float | None = None, reason: str = "", source: str = "printed", headline: str = "",
          figure: str = "", shares: str = ""):
    def wrap(compute):
        VALUES[id] = ValueSpec(id, description, published, unit, reference, compute, scale, tolerance, reason,
                               source, headline, figure, shares)
        return compute
    return wrap


#: figure ids the thesis has with computed content
EXPECTED_FIGURES = ("fig1_3", "fig1_5", "fig1_6", "fig1_8", "fig1_9", "fig1_10", "fig2_2", "fig2_3",
                    "fig3_1b", "fig3_1c", "fig3_3b", "fig3_3c", "fig3_3d", "fig3_4", "fig3_5",
                    "fig3_6a", "fig3_6b", "fig3_6c", "fig3_6d", "fig3_7a", "fig3_7b", "fig3_7c",
                    "fig3_8", "fig3_9")


def load_all() -> None:
    """Import every builder module (each registers itself)."""
    import importlib
    import pkgutil

    import reports.builders as package
    for info in pkgutil.iter_modules(package.__path__):
        importlib.import_module(f"reports.builders.{info.name}")
