"""Floquet multipliers of a collocated periodic orbit: a discretisation of the monodromy operator.

The variational equation along the orbit, in s = t/T,

    y'(s) = T Σ_j A_j(s) y(s − τ_j/T),       A_j = ∂f/∂x(t − τ_j) on the orbit,

maps an initial function on [−τ_max/T, 0] to the solution on [1 − τ_max/T, 1]: that map is the
monodromy operator, whose non-zero eigenvalues are the Floquet multipliers.  It is discretised
with the collocation of the orbit itself (same mesh, same Gauss points, the Jacobians A_j
already computed for Newton): the history is the nodal values at the mesh nodes translated
back by whole periods, down to the earliest node a delayed collocation point touches; one
period of collocation y_new = −J_new⁻¹ J_hist y_hist gives the new nodes, and shifting by one
period gives the matrix.  The derivative u' of the orbit solves the variational equation, so
one multiplier is 1 up to discretisation error: its distance from 1 is reported as the
accuracy check of the multipliers (``trivial_error``).

Each reported multiplier also gets its own error estimate (:func:`multiplier_errors`), the sum
of two parts:

- discretisation: the orbit is solved again on the mesh with every interval halved, its
  multipliers computed there, and the distance between each multiplier and its nearest
  counterpart on the refined mesh, times ``ERROR_SAFETY``.  With convergence of order
  p ≥ m + 1 (m ≥ 3) halving the mesh divides the error by 2^p ≥ 16, so
  |μ_N − μ| ≤ |μ_N − μ_2N| / (1 − 2^−p) ≤ 1.07 |μ_N − μ_2N| in the asymptotic regime; the
  factor 2 leaves room before it;
- what the mesh does not control (Jacobians from finite differences, the Newton tolerance):
  the same on both meshes, so invisible to the first part, but measured by the trivial
  multiplier, whose exact value is 1: |μ_trivial − 1| is added to every estimate.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from continuation.branches.periodic.collocation import Linearisation
from continuation.branches.periodic.mesh import Mesh
from continuation.errors import NumericalFailure

#: multipliers reported on an orbit (largest modulus first)
REPORTED = 12
#: the error estimate of a multiplier is this times its change under halving the mesh
ERROR_SAFETY = 2.0


@dataclass(frozen=True, eq=False)
class FloquetResult:
    """Multipliers of one orbit.

    ``multipliers``: the ``REPORTED`` largest in modulus, largest first (the trivial one
    included); ``trivial``: the one closest to 1; ``trivial_error`` = |trivial − 1|;
    ``stable``: every other multiplier inside the unit circle, None when one is within
    ``margin`` of it; ``unstable_count``: non-trivial multipliers with |μ| > 1;
    ``size``: order of the monodromy matrix; ``structural``: exact multipliers 1 of constant
    neutral modes removed from the spectrum (see :class:`.collocation.NeutralDirections`)."""

    multipliers: tuple
    trivial: complex
    trivial_error: float
    stable: bool | None
    unstable_count: int
    margin: float
    size: int
    all_multipliers: np.ndarray
    structural: int = 0


def monodromy(lin: Linearisation):
    """(matrix, solve_period, e0): the monodromy matrix on the history nodes e0..0, and the map
    history → nodes 1..N·m of the next period (a dense array) for eigenfunctions."""
    mesh = lin.mesh
    Nm, n = mesh.n_nodes, lin.residual.shape[1]
    # the history the lags reach (its nodes, whether A_j is zero there or not), and the
    # entries without their exact zeros (fill for the LU)
    e0 = min(int((lin.columns + lin.wraps[:, :, None] * Nm).min()), 0)
    rows, cols, vals = lin.profile_nonzeros(periodic=False)
    hist = -e0 + 1
    shifted = cols - e0 * n                       # columns indexed from node e0
    width = (hist + Nm) * n
    matrix = sp.csc_matrix((vals, (rows, shifted)), shape=(Nm * n, width))
    j_hist = matrix[:, : hist * n]
    j_new = matrix[:, hist * n:]
    try:
        solver = spla.splu(j_new.tocsc())
    except RuntimeError as exc:
        raise NumericalFailure(f"monodromy: singular collocation block ({exc}); refine the mesh") from None
    # (Nm·n, hist·n); the history columns the lags never reach (all zero: e.g. states the
    # delayed terms do not depend on) map to zero, so only the others are solved for
    history = j_hist.toarray()
    reached = np.flatnonzero(np.any(history != 0, axis=0))
    period_map = np.zeros((Nm * n, hist * n))
    if reached.size:
        period_map[:, reached] = -solver.solve(history[:, reached])
    mono = np.zeros((hist * n, hist * n))
    for e in range(e0, 1):
        row = (e - e0) * n
        source = e + Nm
        if source <= 0:
            col = (source - e0) * n
            mono[row: row + n, col: col + n] = np.eye(n)
        else:
            mono[row: row + n] = period_map[(source - 1) * n: source * n]
    return mono, period_map, e0


def floquet_multipliers(lin: Linearisation) -> FloquetResult:
    """Multipliers of the orbit whose collocation equations ``lin`` holds (at the solution)."""
    mono, _, _ = monodromy(lin)
    neutral = getattr(lin, "neutral", None)
    structural = 0 if neutral is None else len(neutral)
    if structural:
        # the constant neutral modes v (see NeutralDirections) are exact eigenvectors with
        # multiplier 1; each removes the eigenvalue whose eigenvector is most nearly v
        mu, vectors = np.linalg.eig(mono)
        n = lin.residual.shape[1]
        keep = np.ones(len(mu), bool)
        for v in neutral:
            tiled = np.tile(v, mono.shape[0] // n)
            overlap = np.abs(vectors.conj().T @ tiled) / (np.linalg.norm(vectors, axis=0) * np.linalg.norm(tiled))
            overlap[~keep] = -1
            keep[int(np.argmax(overlap))] = False
        mu = mu[keep]
    else:
        mu = np.linalg.eigvals(mono)
    if not np.all(np.isfinite(mu)):
        raise NumericalFailure("monodromy: non-finite multipliers; refine the mesh")
    order = np.argsort(-np.abs(mu), kind="stable")
    mu = mu[order]
    trivial_index = int(np.argmin(np.abs(mu - 1)))
    trivial = complex(mu[trivial_index])
    error = abs(trivial - 1)
    others = np.delete(mu, trivial_index)
    margin = max(10 * error, 1e-9)
    radius = np.abs(others)
    unstable = int(np.sum(radius > 1))
    if np.any(np.abs(radius - 1) <= margin):
        stable = None
    else:
        stable = unstable == 0
    reported = tuple(complex(v) for v in mu[:REPORTED])
    return FloquetResult(reported, trivial, float(error), stable, unstable, margin, mono.shape[0], mu,
                         structural)


def floquet_mode(lin: Linearisation, target: complex) -> tuple[complex, np.ndarray]:
    """The multiplier closest to ``target`` and its eigenfunction on one period: nodal values
    at the N·m + 1 nodes s = 0 … 1, shape (N·m + 1, n), normalised to max modulus 1."""
    mono, period_map, e0 = monodromy(lin)
    values, vectors = np.linalg.eig(mono)
    index = int(np.argmin(np.abs(values - target)))
    history = vectors[:, index]
    n = lin.residual.shape[1]
    start = history[(0 - e0) * n: (1 - e0) * n]
    later = (period_map @ history).reshape(-1, n)
    mode = np.vstack([start[None, :], later])
    mode = mode / mode.ravel()[np.argmax(np.abs(mode.ravel()))]
    return complex(values[index]), mode


def multiplier_errors(family, value: float, mesh: Mesh, profile: np.ndarray, period: float,
                      multipliers, options=None) -> tuple:
    """Error estimates of ``multipliers`` (those of the orbit (mesh, profile, period) at
    ``value``, the trivial one included): ``ERROR_SAFETY`` · |μ_N − μ_2N| + |μ_trivial − 1|
    with μ_2N the nearest multiplier of the same orbit solved again on ``mesh.refined(2)``
    (see the module docstring).

    Parameters
    ----------
    family : SystemFamily
    value, mesh, profile, period
        The corrected orbit.
    multipliers : sequence of complex
        Its multipliers on ``mesh`` (largest first).
    options : CollocationOptions, optional
        Newton tolerances for the refined correction (default: ``CollocationOptions()``).

    Returns
    -------
    tuple of float, one per multiplier.  Raises :class:`NumericalFailure` when the orbit does
    not converge on the refined mesh (the estimate is then unknown, not small).
    """
    from continuation.branches.periodic.collocation import CollocationOptions, correct_orbit
    options = CollocationOptions() if options is None else options
    fine = mesh.refined(2)
    U, T, lin, _ = correct_orbit(family, value, fine, mesh.evaluate(profile, fine.nodes), period, options,
                                 reference=mesh.evaluate(profile, fine.nodes))
    refined = floquet_multipliers(lin).all_multipliers
    coarse = np.asarray(multipliers, complex)
    floor = float(np.min(np.abs(coarse - 1))) if len(coarse) else 0.0   # |μ_trivial − 1|
    free = np.ones(len(refined), bool)
    errors = []
    for mu in multipliers:
        # nearest unused refined multiplier: a double pair is matched one to one
        distance = np.where(free, np.abs(refined - mu), np.inf)
        j = int(np.argmin(distance))
        free[j] = False
        errors.append(float(ERROR_SAFETY * distance[j] + floor))
    return tuple(errors)


def safe_multiplier_errors(family, value, mesh, profile, period, multipliers, options=None) -> tuple:
    """:func:`multiplier_errors`, with None per multiplier when the refined orbit fails (an
    unknown error is reported as unknown)."""
    try:
        return multiplier_errors(family, value, mesh, profile, period, multipliers, options)
    except (NumericalFailure, RuntimeError, ValueError, FloatingPointError):
        return (None,) * len(multipliers)
