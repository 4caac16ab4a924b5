"""Validation of scalar parameters, remembered: a growing shoot's right-hand side passes the
same few parameters to the growth law at every evaluation, where the checks cost more than
the formulas they guard."""
from __future__ import annotations

from functools import lru_cache, wraps


def remembered(check):
    """``check(*scalars)`` (which returns the checked values or raises ValueError), run once
    per distinct arguments, told apart by type and value (so ``True`` is never taken for a
    remembered ``1.0``); a refusal is not remembered, and unhashable arguments (arrays) are
    checked every time."""
    cached = lru_cache(maxsize=64)(lambda key: check(*(value for _, value in key)))

    @wraps(check)
    def checked(*args):
        key = tuple((type(value), value) for value in args)
        try:
            hash(key)
        except TypeError:
            return check(*args)
        return cached(key)
    return checked
