"""Quasi-static shape of the planar graviceptive rod for given spontaneous curvature.

Static balance (3.22a) with boundary conditions (3.23), in ŝ = s/ℓ and κ = ℓ u1*:

    d/dŝ (θ_ŝ − κ) = −y (1 − ŝ) sin θ,   θ(0) = 0,   θ_ŝ(1) − κ(1) = 0,   y = q ℓ³/(E I).

Integrating twice and using both boundary conditions gives the Volterra–Fredholm form

    θ(ŝ) = ∫_0^ŝ κ dσ + y ∫_0^ŝ ∫_σ^1 (1 − ρ) sin θ(ρ) dρ dσ,                      (*)

which we discretise by Chebyshev collocation on the N Chebyshev–Lobatto points of [0, 1]
with the exact integration matrices of the degree-(N−1) interpolant:

* the shape is analytic in ŝ (smooth coefficients and data), so Chebyshev interpolation
  converges exponentially: 16-24 nodes reach the accuracy that a second-order finite-
  difference grid needs hundreds of nodes for, and the rhs cost is an N×N solve;
* (*) builds in both boundary conditions exactly, and its Newton matrix
  I − B diag(cos θ) is a compact perturbation of the identity (condition number O(1) in N),
  whereas collocating θ'' would need differentiation matrices with condition O(N⁴).

Newton is warm-started from the last solution (the stepper calls it at nearby times).
"""
from __future__ import annotations

import numpy as np
from numpy.polynomial import chebyshev as C

from continuation.errors import NumericalFailure


def chebyshev_nodes(n_nodes: int) -> np.ndarray:
    """Chebyshev–Lobatto points ŝ_j = (1 − cos(π j/(N−1)))/2 on [0, 1], increasing."""
    if n_nodes < 3:
        raise ValueError(f"n_nodes must be >= 3; got {n_nodes}")
    return 0.5 * (1.0 - np.cos(np.pi * np.arange(n_nodes) / (n_nodes - 1)))


def integration_matrices(nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(C0, w): (C0 f)_i = ∫_0^{ŝ_i} p(σ) dσ and w·f = ∫_0^1 p dσ, p the interpolant of f."""
    n = len(nodes)
    x = 2.0 * nodes - 1.0
    vander = C.chebvander(x, n - 1)
    to_coef = np.linalg.inv(vander)
    integ = C.chebint(np.eye(n), lbnd=-1, axis=0)          # (n+1, n), in x
    c0 = 0.5 * C.chebvander(x, n) @ integ @ to_coef        # dŝ = dx/2
    return c0, c0[-1].copy()


class QuasiStaticPlanarRod:
    """Solve (*) for θ at the Chebyshev nodes given κ there.

    Parameters
    ----------
    y : float
        q ℓ³ / (E I) (thesis (3.29)); y = α0 (ℓ/ℓc)³.
    n_nodes : int
        Number of Chebyshev–Lobatto nodes on ŝ ∈ [0, 1].
    tol : float
        Newton stops when the update's max-norm is below this (radians).
    """

    def __init__(self, y: float, n_nodes: int = 24, tol: float = 1e-13, max_iter: int = 30):
        if not (y >= 0):
            raise ValueError(f"y must be >= 0; got {y}")
        self.y = float(y)
        self.nodes = chebyshev_nodes(n_nodes)
        self.c0, self.weights = integration_matrices(self.nodes)
        c1 = self.weights[None, :] - self.c0                 # ∫_ŝ^1
        self.b = self.y * self.c0 @ c1 @ np.diag(1.0 - self.nodes)
        self.tol, self.max_iter = tol, max_iter
        self.eye = np.eye(n_nodes)
        from scipy.linalg.lapack import dgesv   # imported with the first rod, not with the module
        self._gesv = dgesv
        self.newton_iterations = 0
        self.solves = 0

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    def solve(self, kappa: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
        """θ (n_nodes,) solving (*) for κ (n_nodes,), Newton from ``guess``.

        Raises
        ------
        NumericalFailure
            If Newton does not converge in ``max_iter`` iterations (raise ``max_iter`` or
            reduce the time step: the warm start is then too far).
        """
        base = self.c0 @ kappa
        theta = base.copy() if guess is None else np.array(guess, dtype=float)
        self.solves += 1
        for _ in range(self.max_iter):
            self.newton_iterations += 1
            residual = theta - base - self.b @ np.sin(theta)
            jac = self.eye - self.b * np.cos(theta)[None, :]
            # LAPACK's gesv directly: the stepper calls this tens of thousands of times a run
            # on a dozen unknowns, where numpy.linalg.solve's checks cost twice the solve
            _, _, delta, info = self._gesv(jac, residual)
            if info != 0:
                raise NumericalFailure(f"quasi-static rod: singular Newton matrix (LAPACK info {info}); "
                                       "the shape is at a buckling point")
            theta -= delta
            if np.abs(delta).max() < self.tol:
                return theta
        raise NumericalFailure(f"quasi-static rod: Newton did not converge in {self.max_iter} "
                               "iterations; raise max_iter or lower max_step")

    def solve_batch(self, kappa: np.ndarray, guesses: np.ndarray | None = None) -> np.ndarray:
        """θ (M, n_nodes) solving (*) for M curvature profiles κ (M, n_nodes) at once: the
        Newton iteration of :meth:`solve` on all of them side by side (stacked N×N solves),
        each stopped by its own step size (the tolerance of :meth:`solve`).

        Without ``guesses`` each starts from its linearised shape (I − B)⁻¹ C0 κ.  Below the
        critical length (y < y_c ≈ 7.84) (*) has one solution for every κ: the kernel of
        the double integral is positive and |sin a − sin b| ≤ |a − b|, so two solutions
        differ by e ≤ y K e pointwise, and y K has spectral radius y/y_c < 1.  So Newton
        from any start that converges finds the shape a warm-started :meth:`solve` finds.
        A profile whose iteration does not converge (or leaves the finite numbers) is
        handed to :meth:`solve`, which raises NumericalFailure if it fails too.
        """
        kappa = np.asarray(kappa, float)
        if kappa.ndim != 2 or kappa.shape[1] != self.n_nodes:
            raise ValueError(f"kappa must be (M, {self.n_nodes}); got {kappa.shape}")
        base = kappa @ self.c0.T
        if guesses is None:
            if getattr(self, "_linear", None) is None:
                self._linear = np.linalg.inv(self.eye - self.b)
            theta = base @ self._linear.T
        else:
            theta = np.array(guesses, dtype=float).reshape(kappa.shape)
        start = theta.copy()
        active = np.arange(len(kappa))
        done = np.zeros(len(kappa), bool)
        b_t = self.b.T
        for _ in range(self.max_iter):
            if active.size == 0:
                break
            self.newton_iterations += active.size
            th = theta[active]
            residual = th - base[active] - np.sin(th) @ b_t
            jac = self.eye - self.b[None, :, :] * np.cos(th)[:, None, :]
            delta = np.linalg.solve(jac, residual[:, :, None])[:, :, 0]
            theta[active] = th - delta
            size = np.abs(delta).max(axis=1)
            ok = size < self.tol
            done[active[ok]] = True
            active = active[~ok & (size <= 1e3)]          # NaN or runaway: solved alone below
        self.solves += int(done.sum())
        for i in np.flatnonzero(~done):
            theta[i] = self.solve(kappa[i], start[i] if np.all(np.isfinite(start[i])) else None)
        return theta

    def tip_position(self, theta: np.ndarray) -> tuple[float, float]:
        """(x, z)/ℓ of the tip: ∫_0^1 (sin θ, cos θ) dŝ (Clenshaw–Curtis weights)."""
        return float(self.weights @ np.sin(theta)), float(self.weights @ np.cos(theta))

    def shape(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Centre line (x, z)/ℓ at the nodes: cumulative integrals of (sin θ, cos θ)."""
        return self.c0 @ np.sin(theta), self.c0 @ np.cos(theta)
