"""Piecewise polynomials on one period: the mesh, its Lagrange bases, and mesh adaptation.

A profile u(s), s ∈ [0, 1] the fraction of the period, is continuous and piecewise polynomial
of degree m on the intervals [s_l, s_{l+1}], l = 0..N−1.  On each interval it is stored by its
values at the m + 1 equispaced nodes s_l + h_l r/m, r = 0..m; neighbouring intervals share
their end node and the profile is periodic, so there are N·m distinct nodes, node l·m + r
(indices taken modulo N·m).  Collocation points are the m Gauss–Legendre points of each
interval.

Mesh adaptation equidistributes |u^{(m+1)}|^{1/(m+1)}, the local error indicator of degree-m
collocation (h^{m+1}|u^{(m+1)}| per interval), with u^{(m+1)} estimated from the jumps of the
(piecewise constant) m-th derivative between neighbouring intervals.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

MIN_DEGREE, MAX_DEGREE = 3, 7


@lru_cache(maxsize=None)
def reference_basis(degree: int):
    """Nodes r/m, the Gauss–Legendre points and weights on [0, 1], and the differentiation
    matrix D with L_r'(ξ_q) = D[q, r] (barycentric formula), for degree m."""
    m = degree
    nodes = np.arange(m + 1) / m
    x, w = np.polynomial.legendre.leggauss(m)
    gauss, weights = (x + 1) / 2, w / 2
    # barycentric weights of equispaced nodes
    bary = np.array([1.0 / np.prod([nodes[r] - nodes[q] for q in range(m + 1) if q != r])
                     for r in range(m + 1)])
    diff = np.zeros((m + 1, m + 1))
    for q in range(m + 1):
        for r in range(m + 1):
            if q != r:
                diff[q, r] = bary[r] / bary[q] / (nodes[q] - nodes[r])
        diff[q, q] = -diff[q].sum()
    for arr in (nodes, gauss, weights, bary, diff):
        arr.setflags(write=False)
    return nodes, gauss, weights, bary, diff


def lagrange(degree: int, xi: np.ndarray) -> np.ndarray:
    """Values L_r(ξ) of the Lagrange basis on the equispaced nodes of [0, 1], shape (M, m+1).

    Product formula (stable at and between the nodes)."""
    nodes = reference_basis(degree)[0]
    xi = np.asarray(xi, dtype=float)
    gaps = xi[:, None] - nodes[None, :]
    out = np.empty((len(xi), degree + 1))
    for r in range(degree + 1):
        others = np.delete(np.arange(degree + 1), r)
        out[:, r] = np.prod(gaps[:, others], axis=1) / np.prod(nodes[r] - nodes[others])
    return out


@dataclass(frozen=True, eq=False)
class Mesh:
    """Breakpoints 0 = s_0 < … < s_N = 1 and the polynomial degree m (3 ≤ m ≤ 7)."""

    breakpoints: np.ndarray
    degree: int

    def __post_init__(self):
        m = self.degree
        if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or not MIN_DEGREE <= m <= MAX_DEGREE:
            raise ValueError(f"degree must be an integer in [{MIN_DEGREE}, {MAX_DEGREE}]; got {m!r}")
        b = np.asarray(self.breakpoints, dtype=float)
        if b.ndim != 1 or len(b) < 3 or b[0] != 0.0 or b[-1] != 1.0 or np.any(np.diff(b) <= 0):
            raise ValueError("breakpoints must increase strictly from 0 to 1 with at least 2 intervals")
        b = b.copy()
        b.setflags(write=False)
        object.__setattr__(self, "breakpoints", b)
        object.__setattr__(self, "degree", int(m))

    @classmethod
    def uniform(cls, intervals: int, degree: int) -> "Mesh":
        if isinstance(intervals, bool) or not isinstance(intervals, (int, np.integer)) or not 2 <= intervals <= 100_000:
            raise ValueError(f"intervals must be an integer in [2, 100000]; got {intervals!r}")
        return cls(np.linspace(0.0, 1.0, int(intervals) + 1), degree)

    @property
    def intervals(self) -> int:
        return len(self.breakpoints) - 1

    @property
    def widths(self) -> np.ndarray:
        return np.diff(self.breakpoints)

    @property
    def n_nodes(self) -> int:
        """N·m distinct nodes of a periodic profile."""
        return self.intervals * self.degree

    @property
    def nodes(self) -> np.ndarray:
        """Positions of the N·m distinct nodes (node l·m + r at s_l + h_l r/m)."""
        ref = reference_basis(self.degree)[0][:-1]
        return (self.breakpoints[:-1, None] + self.widths[:, None] * ref[None, :]).ravel()

    @property
    def collocation_points(self) -> tuple[np.ndarray, np.ndarray]:
        """(points, weights) of Gauss–Legendre quadrature on the mesh, interval by interval:
        ∫_0^1 g ds ≈ Σ weights·g(points), exact for piecewise polynomials of degree 2m − 1."""
        _, gauss, w, _, _ = reference_basis(self.degree)
        points = (self.breakpoints[:-1, None] + self.widths[:, None] * gauss[None, :]).ravel()
        weights = (self.widths[:, None] * w[None, :]).ravel()
        return points, weights

    def locate(self, s: np.ndarray):
        """For points s (any real): wraps w = floor(s), interval l of s − w, local ξ ∈ [0, 1]."""
        s = np.asarray(s, dtype=float)
        wraps = np.floor(s)
        frac = s - wraps
        interval = np.clip(np.searchsorted(self.breakpoints, frac, side="right") - 1, 0, self.intervals - 1)
        xi = (frac - self.breakpoints[interval]) / self.widths[interval]
        return wraps.astype(int), interval, xi

    def basis(self, s: np.ndarray):
        """Everything needed to evaluate a profile and its derivative at s.

        Returns (wraps, columns, values, derivatives): ``columns[i, r] = l·m + r`` (0 ≤ · ≤ N·m,
        not reduced modulo N·m), ``values[i, r] = L_r(ξ_i)``, ``derivatives[i, r] = L_r'(ξ_i)/h_l``
        (d/ds)."""
        wraps, interval, xi = self.locate(s)
        m = self.degree
        values = lagrange(m, xi)
        derivatives = values @ reference_basis(m)[4] / self.widths[interval][:, None]
        columns = interval[:, None] * m + np.arange(m + 1)[None, :]
        return wraps, columns, values, derivatives

    def evaluate(self, profile: np.ndarray, s, derivative: bool = False) -> np.ndarray:
        """u(s) (or u'(s), d/ds) of a periodic nodal ``profile`` of shape (N·m, n); s taken mod 1."""
        profile = np.asarray(profile)
        _, columns, values, derivatives = self.basis(np.atleast_1d(s))
        weights = derivatives if derivative else values
        closed = np.vstack([profile, profile[:1]])
        return np.einsum("ir,irn->in", weights, closed[columns])

    def refined(self, factor: int) -> "Mesh":
        """Each interval split into ``factor`` equal parts."""
        b = self.breakpoints
        parts = [b[l] + self.widths[l] * np.arange(factor) / factor for l in range(self.intervals)]
        return Mesh(np.append(np.concatenate(parts), 1.0), self.degree)

    def repeated(self, times: int) -> "Mesh":
        """The mesh of ``times`` consecutive periods, rescaled to [0, 1] (period multiplied)."""
        b = self.breakpoints[:-1]
        joined = np.concatenate([(b + q) / times for q in range(times)])
        return Mesh(np.append(joined, 1.0), self.degree)


def adapted_mesh(mesh: Mesh, profile: np.ndarray, intervals: int | None = None,
                 floor: float = 0.05) -> Mesh:
    """A mesh of ``intervals`` intervals (default: as many as ``mesh``) equidistributing
    |u^{(m+1)}|^{1/(m+1)} of ``profile`` (see the module docstring).

    ``floor`` (a fraction of the mean monitor) keeps intervals from growing without bound
    where the profile is nearly polynomial."""
    m, n_int = mesh.degree, mesh.intervals
    target = n_int if intervals is None else int(intervals)
    closed = np.vstack([profile, profile[:1]])
    h = mesh.widths
    # m-th derivative on each interval: m-th forward difference of the nodes / (h/m)^m
    binomial = np.array([(-1) ** (m - r) * math.comb(m, r) for r in range(m + 1)], dtype=float)
    idx = np.arange(n_int)[:, None] * m + np.arange(m + 1)[None, :]
    dm = np.einsum("r,lrn->ln", binomial, closed[idx]) / (h[:, None] / m) ** m
    # (m+1)-th derivative at each breakpoint from the jump of dm (periodic neighbours)
    jump = np.linalg.norm(dm - np.roll(dm, 1, axis=0), axis=1) / (0.5 * (h + np.roll(h, 1)))
    at_interval = 0.5 * (jump + np.roll(jump, -1))
    monitor = at_interval ** (1.0 / (m + 1))
    mean = float(np.sum(monitor * h))
    if not math.isfinite(mean) or mean <= 0:
        return Mesh.uniform(target, m)
    monitor = monitor + floor * mean
    cumulative = np.concatenate([[0.0], np.cumsum(monitor * h)])
    cumulative /= cumulative[-1]
    new = np.interp(np.linspace(0.0, 1.0, target + 1), cumulative, mesh.breakpoints)
    new[0], new[-1] = 0.0, 1.0
    return Mesh(new, m)
