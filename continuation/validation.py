"""The one set of input checks: each raises ValueError naming the input, its valid range and the
value given, in one form — ``"NAME must be in [LOW, HIGH]; got VALUE"`` — which the command
line prints as it is (exit status 2).

Options classes call these from ``__post_init__``; models call them on their parameters.
"""
from __future__ import annotations

import math
import numbers


def _fmt(x) -> str:
    return "inf" if x == math.inf else ("-inf" if x == -math.inf else f"{x:g}")


def interval(low=-math.inf, high=math.inf, *, low_open: bool = False, high_open: bool = False) -> str:
    """The interval as it is printed in messages: ``[0, 1)``, ``(0, inf)``."""
    left = "(" if low_open or low == -math.inf else "["
    right = ")" if high_open or high == math.inf else "]"
    return f"{left}{_fmt(low)}, {_fmt(high)}{right}"


def finite(name: str, value) -> float:
    """``value`` as a float; ValueError unless it is a finite real number (bools refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number; got {value!r}")
    return float(value)


def check_real(name: str, value, low: float = -math.inf, high: float = math.inf, *,
               low_open: bool = False, high_open: bool = False) -> float:
    """A finite real number in the interval, returned as a float (bools refused)."""
    ok = not isinstance(value, bool) and isinstance(value, numbers.Real) and math.isfinite(value)
    if ok:
        x = float(value)
        ok = (x > low if low_open else x >= low) and (x < high if high_open else x <= high)
    if not ok:
        where = interval(low, high, low_open=low_open, high_open=high_open)
        raise ValueError(f"{name} must be in {where}; got {value!r}")
    return x


def check_int(name: str, value, low: int, high: float = math.inf) -> int:
    """An integer in [low, high] (an integral float such as 5.0 is taken as 5; bools refused)."""
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not low <= value <= high:
        top = "inf)" if math.isinf(high) else f"{int(high)}]"
        raise ValueError(f"{name} must be an integer in [{low}, {top}; got {value!r}")
    return int(value)


def check_choice(name: str, value, choices) -> str:
    """One of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(repr(c) for c in choices)}; got {value!r}")
    return value


def check_steps(min_step, step, max_step, *, optional: bool = False) -> None:
    """0 < min_step <= step <= max_step; with ``optional``, None means "resolved later" (the
    tracker sizes its steps from the path) and only the ones given are checked."""
    named = (("min_step", min_step), ("step", step), ("max_step", max_step))
    if not optional:
        for n, v in named:
            if v is None:
                raise ValueError(f"{n} must be in (0, inf); got None")
    given = [(n, v) for n, v in named if v is not None]
    for n, v in given:
        check_real(n, v, 0.0, low_open=True)
    for (n1, v1), (n2, v2) in zip(given, given[1:]):
        if v1 > v2:
            raise ValueError(f"steps: need 0 < min_step <= step <= max_step; got {n1}={v1}, "
                             f"{n2}={v2}")


def check_step_factors(grow, shrink) -> None:
    """grow in (1, inf) (after an easy step), shrink in (0, 1) (after a failed one)."""
    check_real("grow", grow, 1.0, low_open=True)
    check_real("shrink", shrink, 0.0, 1.0, low_open=True, high_open=True)
