"""One context for arithmetic precision.

Routines that can work at several precisions take a :class:`Precision` and do their mpmath
work inside ``with precision.guard():`` so that guard digits are added and restored.
"""
from __future__ import annotations

import contextlib
from dataclasses import dataclass

import mpmath


@dataclass(frozen=True)
class Precision:
    """``dps=None`` means double precision (complex128); otherwise mpmath at ``dps`` digits."""

    dps: int | None = None
    guard_digits: int = 10

    def __post_init__(self):
        if self.dps is not None and not (5 <= self.dps <= 10000):
            raise ValueError(f"dps must be in [5, 10000] or None; got {self.dps}")

    @property
    def label(self) -> str:
        return "double" if self.dps is None else f"mp{self.dps}"

    def raised(self, factor: float = 2.0) -> "Precision":
        current = 16 if self.dps is None else self.dps
        return Precision(int(current * factor), self.guard_digits)

    @contextlib.contextmanager
    def guard(self):
        """mpmath at ``dps + guard_digits`` for the duration of the block."""
        dps = (16 if self.dps is None else self.dps) + self.guard_digits
        with mpmath.workdps(dps):
            yield


DOUBLE = Precision(None)
