"""Derivative discontinuities of DDE solutions and the points the step control must hit.

A jump in x' at t0 (the history is generally not a solution) propagates along the delays:
x is C^k at t0 + m_1 τ_1 + ... + m_k τ_k when m_1 + ... + m_k = k (Bellen & Zennaro,
*Numerical Methods for Delay Differential Equations*, §4.1).  Beyond the order of the method
the smoothness no longer limits the local error, so combinations up to that order suffice.
"""
from __future__ import annotations

import itertools

import numpy as np


def discontinuity_points(t0: float, delays: tuple[float, ...], order: int, t_end: float,
                         rel_merge: float = 1e-12) -> np.ndarray:
    """Sorted points t0 + Σ m_j τ_j with 1 ≤ Σ m_j ≤ ``order`` and t0 < point ≤ t_end.

    Points closer than ``rel_merge`` (relative to max(1, |t|)) are merged.

    Raises
    ------
    ValueError
        If ``order`` < 0.
    """
    if order < 0:
        raise ValueError(f"discontinuity_order must be >= 0; got {order}")
    delays = tuple(float(d) for d in delays)
    if not delays or order == 0:
        return np.empty(0)
    points = set()
    for total in range(1, order + 1):
        for combo in itertools.combinations_with_replacement(range(len(delays)), total):
            point = t0 + sum(delays[j] for j in combo)
            if t0 < point <= t_end:
                points.add(point)
    out = np.array(sorted(points))
    if len(out) > 1:
        keep = np.ones(len(out), dtype=bool)
        keep[1:] = np.diff(out) > rel_merge * np.maximum(1.0, np.abs(out[1:]))
        out = out[keep]
    return out
