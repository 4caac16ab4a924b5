"""Warm starts for the shapes sampled from a rod run: the shapes its right-hand side solved."""
from __future__ import annotations

import math

import numpy as np


class ShapeJournal:
    """The shapes a run's right-hand side solved, each with the time of the curvature it
    belongs to (the stage time minus the delay) and, for the 3D rods, the inverse Jacobian
    its chord iteration used.

    The delayed curvature at a stage time t is the run's own solution at t − 1 (the steps
    are shorter than the delay), so after the run the journal holds the shape of the
    solution every few hundredths of τr: interpolated in time, the warm starts of the
    output samples, each a small fraction of a Newton step from its shape (with an inverse
    Jacobian that converged there, where one was recorded): see
    :func:`models.rods.simulate3d.sample_run` and
    :func:`models.rods.simulate_planar.simulate_planar_rod`.  Only warm starts: every
    sample is still solved to the solver's tolerance.
    """

    #: journal entries closer in time than this (τr) are thinned out before interpolating
    #: (rejected steps and repeated stages give nearly equal times, where interpolation
    #: weights would amplify the shapes' rounding)
    MIN_GAP = 0.01
    #: a time whose four surrounding kept entries span more than twice this (τr) gets no
    #: warm start from them (the run's last delay, before which the journal ends)
    REACH = 0.5

    def __init__(self):
        self.times: list[float] = []
        self.shapes: list[np.ndarray] = []
        self.inverses: list[np.ndarray | None] = []

    def record(self, t: float, shape: np.ndarray, inverse: np.ndarray | None = None) -> None:
        self.times.append(float(t))
        self.shapes.append(shape)
        self.inverses.append(inverse)

    def clear(self) -> None:
        """Forget every entry (once the run is sampled: a long run's journal holds tens of
        thousands of shapes and the inverse Jacobians they refer to)."""
        self.times, self.shapes, self.inverses = [], [], []

    def warm_starts(self, t_hat: np.ndarray):
        """For the times ``t_hat`` (increasing): (covered (M,) bool, guesses (C, ...) by cubic
        interpolation of the kept shapes around each covered time, inverse table (U, n, n)
        and each covered time's row of it (that of its nearest kept shape); both None when
        no inverse was recorded).  A time is covered when four kept shapes surround it
        within :attr:`REACH`."""
        t_hat = np.asarray(t_hat, float)
        order = np.argsort(np.asarray(self.times), kind="stable")
        with_inverses = any(inverse is not None for inverse in self.inverses)
        kept, last = [], -math.inf
        for k in order:
            if self.times[k] - last >= self.MIN_GAP and (self.inverses[k] is not None or not with_inverses):
                kept.append(k)
                last = self.times[k]
        covered = np.zeros(len(t_hat), bool)
        if len(kept) < 4:
            return covered, None, None, None
        times = np.array([self.times[k] for k in kept])
        j = np.searchsorted(times, t_hat)
        first = np.clip(j - 2, 0, len(times) - 4)
        nodes = first[:, None] + np.arange(4)
        nearest = np.where(j >= len(times), len(times) - 1, j)
        left = np.clip(j - 1, 0, len(times) - 1)
        nearest = np.where(np.abs(times[left] - t_hat) < np.abs(times[nearest] - t_hat), left, nearest)
        covered = ((t_hat >= times[0]) & (t_hat <= times[-1])
                   & (times[nodes[:, 3]] - times[nodes[:, 0]] <= 2 * self.REACH))
        nodes, nearest, s = nodes[covered], nearest[covered], t_hat[covered]
        tn = times[nodes]                                          # (C, 4)
        weights = np.ones_like(tn)
        for a in range(4):                                         # Lagrange basis at s
            for b in range(4):
                if a != b:
                    weights[:, a] *= (s - tn[:, b]) / (tn[:, a] - tn[:, b])
        shapes = np.stack([self.shapes[k] for k in kept])
        guesses = np.einsum("ca,ca...->c...", weights, shapes[nodes])
        if not with_inverses:
            return covered, guesses, None, None
        ids: dict[int, int] = {}
        table = []
        rows = np.empty(len(kept), int)
        for r, k in enumerate(kept):
            inverse = self.inverses[k]
            if id(inverse) not in ids:
                ids[id(inverse)] = len(table)
                table.append(inverse)
            rows[r] = ids[id(inverse)]
        return covered, guesses, np.stack(table), rows[nearest]
