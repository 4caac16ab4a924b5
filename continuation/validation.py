"""Validation shared by the step-controlled options (:class:`~continuation.branches.tracking.TrackerOptions`,
:class:`~continuation.boundaries.tracer.BoundaryOptions`): each check raises ValueError naming the
option, its valid range and the value given."""
from __future__ import annotations

import math


def finite(name: str, value) -> float:
    """``value`` as a float; ValueError unless it is a finite real number (bools refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{name}: must be a finite number; got {value!r}")
    return float(value)


def check_steps(min_step, step, max_step, *, optional: bool = False) -> None:
    """0 < min_step <= step <= max_step; with ``optional``, None means "resolved later" (the
    tracker sizes its steps from the path) and only the ones given are checked."""
    named = (("min_step", min_step), ("step", step), ("max_step", max_step))
    if not optional:
        for n, v in named:
            if v is None:
                raise ValueError(f"{n}: must be in (0, inf); got None")
    given = [(n, v) for n, v in named if v is not None]
    for n, v in given:
        if not finite(n, v) > 0:
            raise ValueError(f"{n}: must be in (0, inf); got {v}")
    for (n1, v1), (n2, v2) in zip(given, given[1:]):
        if v1 > v2:
            raise ValueError(f"steps: need 0 < min_step <= step <= max_step; got {n1}={v1}, "
                             f"{n2}={v2}")


def check_step_factors(grow, shrink) -> None:
    """grow in (1, inf) (after an easy step), shrink in (0, 1) (after a failed one)."""
    if not finite("grow", grow) > 1:
        raise ValueError(f"grow: must be in (1, inf); got {grow}")
    if not 0 < finite("shrink", shrink) < 1:
        raise ValueError(f"shrink: must be in (0, 1); got {shrink}")


def check_int(name: str, value, low: int, high: float = math.inf) -> int:
    """An integer (bools refused) in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        top = "inf)" if math.isinf(high) else f"{int(high)}]"
        raise ValueError(f"{name}: must be an integer in [{low}, {top}; got {value!r}")
    return value
