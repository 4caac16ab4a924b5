"""Input checks shared by the crawler modules (ValueError naming parameter, range, value)."""
from __future__ import annotations

import math
import numbers


def check_int(name: str, value, low: int, high: float = math.inf) -> int:
    """An integer in ``[low, high]``; raises ValueError naming ``name`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise ValueError(f"{name} must be an integer in [{low}, {_fmt(high)}]; got {value!r}")
    value = int(value)
    if value < low or value > high:
        raise ValueError(f"{name} must be an integer in [{low}, {_fmt(high)}]; got {value}")
    return value


def check_real(name: str, value, low: float = -math.inf, high: float = math.inf,
               low_open: bool = False, high_open: bool = False) -> float:
    """A finite real in the given interval; raises ValueError naming ``name`` otherwise."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number in {_interval(low, high, low_open, high_open)}; "
                         f"got {value!r}") from None
    bad = (not math.isfinite(x) or x < low or x > high or (low_open and x == low)
           or (high_open and x == high))
    if bad:
        raise ValueError(f"{name} must be in {_interval(low, high, low_open, high_open)}; got {value!r}")
    return x


def _fmt(x) -> str:
    return "inf" if x == math.inf else ("-inf" if x == -math.inf else f"{x:g}")


def _interval(low, high, low_open, high_open) -> str:
    left = "(" if low_open or low == -math.inf else "["
    right = ")" if high_open or high == math.inf else "]"
    return f"{left}{_fmt(low)}, {_fmt(high)}{right}"
