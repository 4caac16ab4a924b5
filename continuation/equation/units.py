"""Quantities with unit suffixes, as the command line accepts them.

``parse_quantity("20h", "s") == 72000.0``.  A plain number is taken as SI.  Every failure is
a ``ValueError`` naming the parameter.
"""
from __future__ import annotations

import math
import re

#: suffix → (dimension, factor to SI)
SUFFIXES = {
    "s": ("s", 1.0), "min": ("s", 60.0), "h": ("s", 3600.0), "d": ("s", 86400.0),
    "mm": ("m", 1e-3), "cm": ("m", 1e-2), "m": ("m", 1.0),
    "Pa": ("Pa", 1.0), "kPa": ("Pa", 1e3), "MPa": ("Pa", 1e6),
}

_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_QUANTITY = re.compile(rf"^\s*({_NUMBER})\s*([A-Za-z]*)\s*$")


def parse_quantity(text: str | float, dimension: str, name: str = "value") -> float:
    """Parse ``text`` as a value of ``dimension`` ("s", "m", "Pa" or "1") and return it in SI.

    Raises
    ------
    ValueError
        If the text is not a finite number with an allowed suffix for this dimension.
    """
    if isinstance(text, (int, float)):
        value = float(text)
        if not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number; got {text}")
        return value
    if str(text).strip().lower().lstrip("+-") in ("nan", "inf", "infinity"):
        raise ValueError(f"{name} must be a finite number; got {text!r}")
    match = _QUANTITY.match(str(text))
    if not match:
        raise ValueError(f"{name}: malformed value {text!r}; expected a number with an optional "
                         f"unit suffix ({_allowed(dimension)})")
    number, suffix = match.groups()
    value = float(number)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number; got {text!r}")
    if not suffix:
        return value
    if suffix not in SUFFIXES:
        raise ValueError(f"{name}: unknown unit {suffix!r} in {text!r}; allowed: {_allowed(dimension)}")
    dim, factor = SUFFIXES[suffix]
    if dim != dimension:
        raise ValueError(f"{name}: unit {suffix!r} is a {dim} unit, but {name} is "
                         f"{'dimensionless' if dimension == '1' else 'in ' + dimension}; "
                         f"allowed: {_allowed(dimension)}")
    return value * factor


def _allowed(dimension: str) -> str:
    units = [s for s, (d, _) in SUFFIXES.items() if d == dimension]
    return ", ".join(units) if units else "none: plain number"
