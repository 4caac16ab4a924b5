"""Orthogonal collocation of the periodic boundary-value problem of a delay system.

A periodic orbit x(t) = x(t + T) of x'(t) = f(x(t), x(t − τ_1), …, x(t − τ_k); p) is written
u(s) = x(sT), s ∈ [0, 1], so that

    u'(s) = T f(u(s), u(s − τ_1/T), …, u(s − τ_k/T); p),        u periodic of period 1,

the delayed arguments s − τ_j/T being taken modulo 1 on the same profile.  u is a continuous
piecewise polynomial of degree m on a mesh of N intervals (see :mod:`.mesh`); the equation is
imposed at the m Gauss–Legendre points of every interval (N·m·n equations for N·m·n nodal
unknowns), the period T is an unknown, and the integral phase condition

    ∫_0^1 ⟨u(s) − u_ref(s), u_ref'(s)⟩ ds = 0

(u_ref a reference profile: the initial guess, or the previous orbit of a branch) removes the
time-shift invariance.  Gauss quadrature on the collocation points evaluates it exactly.

The Jacobian is assembled in scipy.sparse: each collocation row touches the m + 1 nodes of its
own interval and of the interval containing each delayed point; the period column is dense.
The derivatives ∂f/∂x(t − τ_j) at the collocation points come from central differences of
``rhs`` (the system's compiled right-hand side evaluates one point at a time), or, when the
system has them, from its ``state_jacobians(t, x, x_delayed)`` -> (k + 1, n, n) (a model whose
right-hand side solves an equation, such as the quasi-static rods, differentiates it exactly
for the cost of one of its 4kn + 1 difference quotients); they enter only the Newton matrix and
the monodromy operator, not the residual that decides convergence.  A system with
``evaluate_many(t, x, x_delayed, jacobians)`` -> (f (M, n), ∂f (M, k + 1, n, n) or None) is
evaluated at all M collocation points in one call (x (M, n), x_delayed (M, k, n)).
Autonomous systems only (``rhs`` must not depend on t).
"""
from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from continuation.equation.delay_system import DelaySystem
from continuation.errors import NumericalFailure
from continuation.validation import check_int, check_real
from continuation.branches.periodic.mesh import Mesh, reference_basis

#: relative step of the central differences for ∂f/∂x
JACOBIAN_STEP = 6e-6
#: halvings of a Newton update that would make T ≤ 0 or the residual grow
DAMPING_HALVINGS = 8


class SystemFamily:
    """``value -> DelaySystem`` along one parameter, cached (building a system can cost
    milliseconds; Newton asks for the same value several times).

    Parameters
    ----------
    system_at : callable
        μ ↦ the system at parameter value μ (delays may depend on μ).
    parameter : str
        The parameter's name (for records and messages).
    """

    def __init__(self, system_at: Callable[[float], DelaySystem], parameter: str, cache: int = 16):
        if not callable(system_at):
            raise ValueError(f"system_at must be callable (value -> DelaySystem); got {system_at!r}")
        self.system_at = system_at
        self.parameter = str(parameter)
        self._cache: OrderedDict = OrderedDict()
        self._size = cache
        self.builds = 0

    def __call__(self, value: float) -> DelaySystem:
        key = float(value)
        system = self._cache.get(key)
        if system is None:
            system = self.system_at(key)
            self.builds += 1
            self._cache[key] = system
            if len(self._cache) > self._size:
                self._cache.popitem(last=False)
        else:
            self._cache.move_to_end(key)
        return system


@dataclass(frozen=True)
class CollocationOptions:
    """How orbits are discretised and corrected.

    Parameters
    ----------
    degree : int
        Polynomial degree m on each interval, 3..7 (m Gauss–Legendre points per interval).
    intervals : int
        Mesh intervals N (2..100000).
    newton_tol : float
        Newton stops when the update is below ``newton_tol`` (relative to the size of the unknowns)
        and the collocation residual below ``residual_tol`` times the size of u'.
    residual_tol : float
    max_newton : int
        Newton iterations before :class:`NumericalFailure` (turn this up, or the mesh finer).
    adapt : bool
        Redistribute the mesh (equidistribution, see :func:`.mesh.adapted_mesh`) after the
        first correction and correct again.
    """

    degree: int = 4
    intervals: int = 40
    newton_tol: float = 1e-11
    residual_tol: float = 1e-9
    max_newton: int = 25
    adapt: bool = True

    def __post_init__(self):
        Mesh.uniform(self.intervals, self.degree)   # ValueError naming degree / intervals
        for name in ("newton_tol", "residual_tol"):
            check_real(name, getattr(self, name), 0.0, 1e-2, low_open=True, high_open=True)
        check_int("max_newton", self.max_newton, 1, 200)


@dataclass(frozen=True, eq=False)
class Orbit:
    """A periodic orbit from collocation, with what is needed to judge it.

    Attributes
    ----------
    parameter : str
    value : float
        The parameter's value.
    period : float
        T in the system's time unit (``period * time_unit`` seconds).
    mesh : Mesh
    profile : ndarray (N·m, n)
        Nodal values of u(s) = x(sT).
    state_names : tuple of str
    residual : float
        max |u' − T f| at the collocation points, relative to max |u'| (scale-free).
    iterations : int
        Newton iterations of the last correction.
    time_unit : float
        Seconds per unit of the system's time.
    multipliers : tuple of complex or None
        Floquet multipliers, largest modulus first (see :mod:`.floquet`), trivial one included.
    trivial_error : float or None
        |μ_trivial − 1|: the accuracy check of the monodromy discretisation.
    multiplier_errors : tuple of float or None
        Error estimate of each entry of ``multipliers`` (:func:`.floquet.multiplier_errors`:
        twice its change when the mesh is halved, plus ``trivial_error``); None when not
        computed, an entry None when the orbit did not converge on the refined mesh.
    stable : bool or None
        All non-trivial multipliers inside the unit circle; None when one lies within
        ``trivial_error`` of it (undecided at this resolution).
    """

    parameter: str
    value: float
    period: float
    mesh: Mesh
    profile: np.ndarray
    state_names: tuple
    residual: float
    iterations: int = 0
    time_unit: float = 1.0
    multipliers: tuple | None = None
    trivial_error: float | None = None
    stable: bool | None = None
    multiplier_errors: tuple | None = None
    evidence: dict = field(default_factory=dict)

    def __call__(self, t) -> np.ndarray:
        """x(t) on the orbit (t in the system's time unit, any real), shape (len(t), n)."""
        return self.mesh.evaluate(self.profile, np.atleast_1d(t) / self.period)

    @property
    def amplitude(self) -> dict:
        """max − min of each state over the period, keyed by state name."""
        low, high = profile_extrema(self.mesh, self.profile)
        return {name: float(h - l) for name, l, h in zip(self.state_names, low, high)}

    @property
    def extrema(self) -> tuple[np.ndarray, np.ndarray]:
        """(min, max) of each state over the period."""
        return profile_extrema(self.mesh, self.profile)

    def __repr__(self) -> str:
        stab = {True: "stable", False: "unstable", None: "stability undecided"}[self.stable]
        return (f"Orbit({self.parameter}={self.value:.10g}, T={self.period:.10g}, N={self.mesh.intervals}, "
                f"m={self.mesh.degree}, residual {self.residual:.1e}, {stab})")


def profile_extrema(mesh: Mesh, profile: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(min, max) per component of the piecewise polynomial: sampled on 4m points per interval,
    then refined by Newton on u'(s) = 0 with the exact polynomial derivatives."""
    m = mesh.degree
    fine = (mesh.breakpoints[:-1, None] + mesh.widths[:, None] * (np.arange(4 * m) / (4 * m))[None, :]).ravel()
    values = mesh.evaluate(profile, fine)
    diff = reference_basis(m)[4]
    closed = np.vstack([profile, profile[:1]])
    n = profile.shape[1]
    # Newton from the sampled min and max of every component, all 2n side by side: point
    # 2a is component a's minimum, 2a + 1 its maximum; each stops on its own criterion
    component = np.repeat(np.arange(n), 2)
    s = fine[np.stack([values.argmin(axis=0), values.argmax(axis=0)], axis=1).ravel()]
    active = np.ones(2 * n, bool)
    for _ in range(8):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        _, columns, vals, ders = mesh.basis(s[idx])
        h = mesh.widths[columns[:, 0] // m]
        second = vals @ diff @ diff / h[:, None] ** 2
        coeffs = closed[columns, component[idx][:, None]]            # (k, m + 1)
        d1 = np.sum(ders * coeffs, axis=1)
        d2 = np.sum(second * coeffs, axis=1)
        flat = d2 == 0
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.clip(-d1 / np.where(flat, 1.0, d2), -h, h)
        moving = ~flat
        s[idx[moving]] = (s[idx[moving]] + step[moving]) % 1.0
        active[idx[flat | (np.abs(step) < 1e-15)]] = False
    found = mesh.evaluate(profile, s)[np.arange(2 * n), component].reshape(n, 2)
    # Newton may only improve on the samples
    return np.minimum(found[:, 0], values.min(axis=0)), np.maximum(found[:, 1], values.max(axis=0))


# ---------------------------------------------------------------------------------------
def lags(system: DelaySystem) -> np.ndarray:
    """(0, τ_1, …, τ_k)."""
    return np.array((0.0,) + tuple(float(t) for t in system.delays))


@dataclass(eq=False)
class Linearisation:
    """The collocation equations of one profile, evaluated.

    ``residual`` (M, n) = u'(c_i) − T f; ``jacobians`` (M, k+1, n, n) = ∂f/∂x(t − τ_j) at the
    collocation points; ``wraps``, ``columns``, ``values``, ``derivatives`` (k+1, M, ·) the
    bases of the profile at c_i − τ_j/T (see :meth:`Mesh.basis`); ``rates`` (M, n) = f;
    ``delayed_slopes`` (k+1, M, n) = u'(c_i − τ_j/T)."""

    mesh: Mesh
    period: float
    lags: np.ndarray
    residual: np.ndarray
    rates: np.ndarray
    jacobians: np.ndarray | None
    wraps: np.ndarray
    columns: np.ndarray
    values: np.ndarray
    derivatives: np.ndarray
    delayed_slopes: np.ndarray
    #: constant neutral directions (q, n) found by :class:`NeutralDirections`, if any
    neutral: np.ndarray | None = None

    def period_column(self) -> np.ndarray:
        """∂(residual)/∂T, shape (M, n): −f − T Σ_j A_j u'(c − τ_j/T) τ_j/T²."""
        T = self.period
        column = -self.rates.copy()
        for j in range(1, len(self.lags)):
            column -= T * np.einsum("iab,ib->ia", self.jacobians[:, j], self.delayed_slopes[j]) * self.lags[j] / T ** 2
        return column

    def _derivative_entries(self, periodic: bool):
        """(node columns of every point, the points' row indices, ([rows], [cols], [values])
        of the derivative term δ_ab L_r'(ξ) at (i, a), (node, a)): what both forms of the
        profile's entries start from (node columns as in :meth:`profile_entries`)."""
        mesh = self.mesh
        M, n = self.residual.shape
        Nm, m1 = mesh.n_nodes, mesh.degree + 1
        nodes = self.columns + (0 if periodic else self.wraps[:, :, None] * Nm)
        if periodic:
            nodes = nodes % Nm
        rows_i = np.arange(M)
        r_rows = (rows_i[:, None, None] * n + np.arange(n)[None, None, :]) * np.ones((1, m1, 1), int)
        r_cols = nodes[0][:, :, None] * n + np.arange(n)[None, None, :]
        r_vals = np.broadcast_to(self.derivatives[0][:, :, None], (M, m1, n))
        return nodes, rows_i, ([r_rows.ravel()], [r_cols.ravel()], [r_vals.ravel()])

    def profile_entries(self, periodic: bool = True):
        """COO entries (rows, node columns, values) of ∂(residual)/∂(nodal values).

        With ``periodic`` the node columns are reduced modulo N·m; otherwise they are the
        extended indices wraps·N·m + l·m + r (for the monodromy operator)."""
        T, n = self.period, self.residual.shape[1]
        nodes, rows_i, (rows, cols, vals) = self._derivative_entries(periodic)
        # lag terms: −T A_j[i, a, b] L_r(ξ_j) at (i, a), (node_j, b)
        for j in range(len(self.lags)):
            block = -T * self.jacobians[:, j][:, None, :, :] * self.values[j][:, :, None, None]  # (M, m1, a, b)
            rr = np.broadcast_to((rows_i[:, None, None, None] * n + np.arange(n)[None, None, :, None]), block.shape)
            cc = np.broadcast_to(nodes[j][:, :, None, None] * n + np.arange(n)[None, None, None, :], block.shape)
            rows.append(rr.ravel())
            cols.append(cc.ravel())
            vals.append(block.ravel())
        return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)

    def profile_nonzeros(self, periodic: bool = True):
        """:meth:`profile_entries` without the entries that are exactly zero.

        :meth:`profile_entries` stores the blocks T A_j whole, and the Jacobians of a
        discretised model are mostly zeros (the planar rod's ∂f/∂x(t) is two diagonals of
        its 2N × 2N): kept as entries they are fill for the sparse LU, which then factors a
        few times the nonzeros it needs (measured: 4.9× the entries, 2.7× the time of the
        flutter branch's factorisations).  Here each lag's block is built on the pairs
        (a, b) where A_j is nonzero at some point only, and exact zeros are dropped."""
        T, n = self.period, self.residual.shape[1]
        nodes, rows_i, (rows, cols, vals) = self._derivative_entries(periodic)
        for j in range(len(self.lags)):
            a, b = np.nonzero(np.any(self.jacobians[:, j] != 0, axis=0))   # the pairs used
            block = -T * self.jacobians[:, j][:, a, b][:, None, :] * self.values[j][:, :, None]  # (M, m1, K)
            rows.append(np.broadcast_to(rows_i[:, None, None] * n + a[None, None, :], block.shape).ravel())
            cols.append((nodes[j][:, :, None] * n + b[None, None, :]).ravel())
            vals.append(block.ravel())
        rows, cols, vals = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
        keep = vals != 0
        return rows[keep], cols[keep], vals[keep]


def linearise(system: DelaySystem, mesh: Mesh, profile: np.ndarray, period: float,
              jacobian: bool = True) -> Linearisation:
    """Evaluate the collocation equations (and ∂f/∂x: the system's ``state_jacobians`` when
    it has them, else central differences) at a profile."""
    if not (period > 0 and math.isfinite(period)):
        raise NumericalFailure(f"{system.name}: the period became {period!r} during Newton "
                               "(start closer to the orbit, or take smaller continuation steps)")
    points, _ = mesh.collocation_points
    tau = lags(system)
    k1, M, n = len(tau), len(points), system.dimension
    s = (points[None, :] - tau[:, None] / period).ravel()
    wraps, columns, values, derivatives = mesh.basis(s)
    m1 = mesh.degree + 1
    wraps, columns = wraps.reshape(k1, M), columns.reshape(k1, M, m1)
    values, derivatives = values.reshape(k1, M, m1), derivatives.reshape(k1, M, m1)
    closed = np.vstack([profile, profile[:1]])
    gathered = closed[columns]                       # (k1, M, m1, n)
    X = np.einsum("jir,jirn->jin", values, gathered)
    dX = np.einsum("jir,jirn->jin", derivatives, gathered)
    rhs = system.rhs
    exact = getattr(system, "state_jacobians", None)
    many = getattr(system, "evaluate_many", None)
    F = np.empty((M, n))
    A = np.empty((M, k1, n, n)) if jacobian else None
    if many is not None:   # all points in one call (the system solves its M equations side by side)
        F, A = many(points * period, X[0], np.moveaxis(X[1:], 0, 1), jacobian)
    for i in range(M if many is None else 0):
        x = X[:, i, :].copy()
        t = points[i] * period
        F[i] = rhs(t, x[0], x[1:])
        if jacobian and exact is not None:
            A[i] = exact(t, x[0], x[1:])
        elif jacobian:
            for j in range(k1):
                for b in range(n):
                    h = JACOBIAN_STEP * (1.0 + abs(x[j, b]))
                    keep = x[j, b]
                    x[j, b] = keep + h
                    up = rhs(t, x[0], x[1:])
                    x[j, b] = keep - h
                    down = rhs(t, x[0], x[1:])
                    x[j, b] = keep
                    A[i, j, :, b] = (up - down) / (2 * h)
    if not np.all(np.isfinite(F)):
        raise NumericalFailure(f"{system.name}: the right-hand side is not finite on the profile "
                               "(Newton left the domain of the model; take smaller steps)")
    residual = dX[0] - period * F
    return Linearisation(mesh, period, tau, residual, F, A, wraps, columns, values, derivatives, dX)


# ---------------------------------------------------------------------------------------
class PhaseCondition:
    """∫_0^1 ⟨u − u_ref, u_ref'⟩ ds = 0 on a mesh; linear in the nodal values."""

    def __init__(self, mesh: Mesh, reference: np.ndarray):
        points, weights = mesh.collocation_points
        slope = mesh.evaluate(reference, points, derivative=True)          # (M, n)
        _, columns, values, _ = mesh.basis(points)
        n = reference.shape[1]
        Nm = mesh.n_nodes
        coeff = weights[:, None, None] * values[:, :, None] * slope[:, None, :]   # (M, m1, n)
        cols = (columns % Nm)[:, :, None] * n + np.arange(n)[None, None, :]
        row = np.zeros(Nm * n)
        np.add.at(row, cols.ravel(), coeff.ravel())
        self.row = row
        self.offset = float(row @ reference.ravel())

    def __call__(self, profile: np.ndarray) -> float:
        return float(self.row @ profile.ravel()) - self.offset


class NeutralDirections:
    """Constant directions v with Σ_j A_j(c_i) v = 0 at every collocation point.

    When the right-hand side ignores a combination v of the states (a discretised model may:
    the planar rod's quasi-static shape does not depend on one combination of its nodal
    curvatures), u + c v is an orbit for every c: the orbit is not isolated and the plain
    collocation matrix is singular.  Each such v gets the condition
    ∫_0^1 ⟨u − u_ref, v⟩ ds = 0 and an unfolding unknown λ in u' = T f + λ v (λ = 0 at a
    periodic orbit; it is part of the convergence test), and the exact multiplier 1 of the
    constant mode v is removed from the Floquet spectrum (reported as structural).
    Generic systems have none (the stacked Jacobians have full column rank).
    """

    def __init__(self, lin: "Linearisation", reference: np.ndarray, tol: float = 1e-10):
        n = lin.residual.shape[1]
        stacked = lin.jacobians.sum(axis=1).reshape(-1, n)
        _, sigma, vh = np.linalg.svd(stacked, full_matrices=False)
        null = sigma <= tol * max(float(sigma[0]), 1e-300)
        self.vectors = vh[null]
        self.count = int(null.sum())
        mesh = lin.mesh
        points, weights = mesh.collocation_points
        _, columns, values, _ = mesh.basis(points)
        Nm = mesh.n_nodes
        self.rows_u = []
        self.offsets = []
        for v in self.vectors:
            coeff = weights[:, None, None] * values[:, :, None] * v[None, None, :]
            cols = (columns % Nm)[:, :, None] * n + np.arange(n)[None, None, :]
            row = np.zeros(Nm * n)
            np.add.at(row, cols.ravel(), coeff.ravel())
            self.rows_u.append(row)
            self.offsets.append(float(row @ reference.ravel()))
        self.points = len(points)

    def columns(self) -> list:
        """∂(u' − T f − Σ λ_k v_k)/∂λ_k at the collocation points, flattened."""
        return [-np.tile(v, self.points) for v in self.vectors]

    def rows(self, trailing: int) -> list:
        """The conditions' rows, padded with ``trailing`` zeros (period, parameter, λ ...)."""
        return [np.concatenate([row, np.zeros(trailing)]) for row in self.rows_u]

    def forcing(self, lam: np.ndarray) -> np.ndarray:
        """Σ λ_k v_k, shape (n,)."""
        return (np.asarray(lam)[:, None] * self.vectors).sum(axis=0) if self.count else 0.0

    def __call__(self, profile: np.ndarray) -> np.ndarray:
        return np.array([row @ profile.ravel() - off for row, off in zip(self.rows_u, self.offsets)])


def scale_of(linearisation: Linearisation) -> float:
    """max |u'| over the collocation points (residuals are measured against it)."""
    return max(float(np.abs(linearisation.delayed_slopes[0]).max()), 1e-300)


def _matrix(lin: Linearisation, phase: PhaseCondition, extra_columns=(), extra_rows=()):
    """The bordered Newton matrix [[∂R/∂U, ∂R/∂T, extra columns], [phase row], [extra rows]]."""
    n = lin.residual.shape[1]
    size_u = lin.mesh.n_nodes * n
    rows, cols, vals = lin.profile_nonzeros(periodic=True)
    n_res = lin.residual.size
    columns = [lin.period_column().ravel()] + [np.asarray(c).ravel() for c in extra_columns]
    dense_rows = np.repeat(np.arange(n_res), 1)
    blocks_r, blocks_c, blocks_v = [rows], [cols], [vals]
    for q, column in enumerate(columns):
        nz = np.nonzero(column)[0]
        blocks_r.append(dense_rows[nz])
        blocks_c.append(np.full(len(nz), size_u + q))
        blocks_v.append(column[nz])
    width = size_u + len(columns)
    phase_row = np.concatenate([phase.row, np.zeros(len(columns))])
    bottom = [phase_row] + [np.asarray(r, dtype=float) for r in extra_rows]
    for q, row in enumerate(bottom):
        nz = np.nonzero(row)[0]
        blocks_r.append(np.full(len(nz), n_res + q))
        blocks_c.append(nz)
        blocks_v.append(row[nz])
    shape = (n_res + len(bottom), width)
    return sp.csc_matrix((np.concatenate(blocks_v), (np.concatenate(blocks_r), np.concatenate(blocks_c))),
                         shape=shape)


def solve_sparse(matrix, rhs):
    try:
        return spla.splu(matrix).solve(rhs)
    except RuntimeError as exc:   # exactly singular factor
        raise NumericalFailure(f"singular collocation matrix ({exc}); the orbit may be degenerate "
                               "(at a Hopf point or a fold); move the parameter or refine the mesh") from None


def correct_orbit(family: SystemFamily, value: float, mesh: Mesh, profile: np.ndarray, period: float,
                  options: CollocationOptions, reference: np.ndarray | None = None):
    """Newton on (profile, period) at a fixed parameter value.

    Returns (profile, period, linearisation at the solution, iterations).  Raises
    :class:`NumericalFailure` after ``options.max_newton`` iterations."""
    system = family(value)
    ref = profile if reference is None else reference
    phase = PhaseCondition(mesh, ref)
    U, T = np.array(profile, dtype=float), float(period)
    lin = linearise(system, mesh, U, T)
    neutral = NeutralDirections(lin, ref)
    q = neutral.count
    lam = np.zeros(q)
    size_u = U.size

    def equations(lin, U, lam):
        return np.concatenate([(lin.residual - neutral.forcing(lam)).ravel(), [phase(U)], neutral(U)])

    for iteration in range(1, options.max_newton + 1):
        matrix = _matrix(lin, phase, extra_columns=neutral.columns(), extra_rows=neutral.rows(1 + q))
        rhs = -equations(lin, U, lam)
        delta = solve_sparse(matrix, rhs)
        # damped Newton: halve the update while it makes T non-positive or the residual grow
        before = float(np.linalg.norm(rhs))
        for _ in range(DAMPING_HALVINGS):
            U_try, T_try = U + delta[:size_u].reshape(U.shape), T + delta[size_u]
            if T_try > 0:
                try_lin = linearise(system, mesh, U_try, T_try, jacobian=False)
                after = float(np.linalg.norm(equations(try_lin, U_try, lam + delta[size_u + 1:])))
                if after < before or np.abs(delta).max() <= options.newton_tol * max(1.0, T):
                    break
            delta = delta / 2
        U, T = U + delta[:size_u].reshape(U.shape), T + delta[size_u]
        lam = lam + delta[size_u + 1:]
        lin = linearise(system, mesh, U, T)
        size = max(1.0, float(np.abs(U).max()), T)
        if (np.abs(delta).max() <= options.newton_tol * size
                and np.abs(lin.residual).max() <= options.residual_tol * scale_of(lin)):
            lin.neutral = neutral.vectors
            return U, T, lin, iteration
    raise NumericalFailure(f"{system.name}: Newton on the periodic orbit at {family.parameter} = {value:.10g} "
                           f"did not converge in max_newton={options.max_newton} iterations (last update "
                           f"{np.abs(delta).max():.2e}); start closer or refine the mesh")


def orbit_from_solution(family: SystemFamily, value, mesh, U, T, lin, iterations, *, floquet=True,
                        errors=True, options: CollocationOptions | None = None) -> Orbit:
    """The :class:`Orbit` record of a corrected profile, with its Floquet multipliers (and their
    error estimates unless ``errors`` is false; ``options``: Newton tolerances on the refined mesh)."""
    from continuation.branches.periodic.floquet import floquet_multipliers, safe_multiplier_errors
    system = family(value)
    residual = float(np.abs(lin.residual).max() / scale_of(lin))
    orbit = Orbit(parameter=family.parameter, value=float(value), period=float(T), mesh=mesh,
                  profile=U, state_names=tuple(system.state_names), residual=residual,
                  iterations=iterations, time_unit=float(system.time_unit))
    if floquet:
        result = floquet_multipliers(lin)
        orbit = Orbit(**{**orbit.__dict__, "multipliers": result.multipliers,
                         "trivial_error": result.trivial_error, "stable": result.stable,
                         "evidence": {"monodromy_size": result.size, "structural_multipliers": result.structural}})
        if errors:
            orbit = Orbit(**{**orbit.__dict__, "multiplier_errors": safe_multiplier_errors(
                family, value, mesh, U, T, result.multipliers, options)})
    return orbit


def solve_orbit(system_at: Callable[[float], DelaySystem] | SystemFamily, value: float, profile_at,
                period: float, options: CollocationOptions = CollocationOptions(), *,
                parameter: str = "p", floquet: bool = True, errors: bool = True) -> Orbit:
    """A periodic orbit at a fixed parameter value, from a guess.

    Parameters
    ----------
    system_at : callable or SystemFamily
        μ ↦ DelaySystem.
    value : float
        The parameter's value.
    profile_at : callable
        Guess x(t) for t ∈ [0, T): ``profile_at(t) -> (len(t), n)`` (vectorised), e.g. the
        dense output of a time-stepper run shifted to a late time.
    period : float
        Guess of T (system time unit).
    options : CollocationOptions
    floquet : bool
        Compute the Floquet multipliers and the stability verdict.
    errors : bool
        Estimate the multipliers' errors (the orbit solved again on the halved mesh, about
        doubling the cost; see :func:`.floquet.multiplier_errors`).
    """
    family = system_at if isinstance(system_at, SystemFamily) else SystemFamily(system_at, parameter)
    if not (period > 0 and math.isfinite(period)):
        raise ValueError(f"period must be a finite number > 0; got {period!r}")
    mesh = Mesh.uniform(options.intervals, options.degree)
    U = np.asarray(profile_at(mesh.nodes * period), dtype=float)
    if U.shape != (mesh.n_nodes, family(value).dimension):
        raise ValueError(f"profile_at must return shape ({mesh.n_nodes}, {family(value).dimension}) "
                         f"for {mesh.n_nodes} times; got {U.shape}")
    U, T, lin, its = correct_orbit(family, value, mesh, U, period, options)
    if options.adapt:
        mesh, U = remesh(mesh, U)
        U, T, lin, its = correct_orbit(family, value, mesh, U, T, options)
    return orbit_from_solution(family, value, mesh, U, T, lin, its, floquet=floquet, errors=errors,
                               options=options)


def remesh(mesh: Mesh, profile: np.ndarray, intervals: int | None = None) -> tuple[Mesh, np.ndarray]:
    """Adapt the mesh to the profile and interpolate the profile onto it."""
    from continuation.branches.periodic.mesh import adapted_mesh
    new = adapted_mesh(mesh, profile, intervals)
    return new, mesh.evaluate(profile, new.nodes)
