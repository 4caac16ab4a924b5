"""Quasi-static shape of the 3D rod (thesis (3.20a), (3.17)-(3.19), (B.60)-(B.62)).

Static balance with a clamped base and a free tip, in the reference coordinate σ ∈ [0, 1]
(σ = s/ℓ for a rod of fixed length; σ = S/ℓ0 for the growing shoot, with stretch
λ(σ) = ∂s/∂S):

    m' = −q (ℓ − s) e2 × d3,   m(ℓ) = 0,   d3(0) = e2,  d1(0) = −e3,
    m = E I [(u1 − u1*) d1 + (u2 − u2*) d2] + G J u3 d3          (u3* = 0, (3.16d)).

Integrating from the free end, m(σ) = ∫_σ^1 q (ℓ − s(ρ)) λ(ρ) e2 × d3(ρ) dρ, so the
dimensionless moment m̂ = m ℓ/(E0 I) is an explicit integral of the unknown shape, and the
curvatures (× ℓ, per unit current length) are

    U1 = κ1 + m̂·d1 / e,   U2 = κ2 + m̂·d2 / e,   U3 = m̂·d3 / (γ e),

with κ_j = ℓ u_j*, e = E/E0 (lignification) and γ = GJ/(EI) = 1/(1 + ν) = 2/3 for a circular
section (J = 2I, G = E/(2(1+ν)), ν = 0.5 from Table 3.1).

**Torsion.**  The twisting moment M3 = m·d3 obeys M3' = m'·d3 + m·(u × d3)
= E I (u1 u2* − u2 u1*) = E I (u × u*)·d3, M3(ℓ) = 0.  It vanishes identically only when the
actual and spontaneous bending curvatures are parallel (e.g. planar motion); during a
non-planar nutation they are not (the spontaneous curvature leads the shape), so twist is
generated at second order in the amplitude.  The claim "no torsion" is therefore not exact
and we keep it: ``torsion_ratio`` γ (default 2/3) gives U3, and γ = inf is the twist-free
limit (U3 = 0, M3 a reaction).  :meth:`QuasiStatic3DRod.curvatures` returns U3, so the size
of the effect is measured, not assumed (tests: |U3| ≪ |U1,2| on the circular cycle).

**Representation: Euler angles (φ, ψ, χ) of (3.17).**  d3 = (sin ψ cos φ, sin ψ sin φ,
cos ψ); the polar singularity is at ψ ∈ {0, π}, i.e. d3 = ±e3 — a horizontal tangent.  The
vertical base d3 = e2 is ψ = φ = π/2, as far from it as possible, and the fixed-length rods
near ℓ* stay well above the horizontal; the solver raises NumericalFailure if
|sin ψ| < 1e-3.  The growing shoot does reach the horizontal (after ~22 h with the
parameters of Fig. 3.9), so the simulations use the chart-free unit quaternions of
:mod:`models.rods.quaternion_rod` (a subclass of this solver: same balance, same Newton,
4N unknowns) by default; this class stays as the second route and for the planar reduction.
Inverting (3.18),

    ψ' = λ (U1 sin χ + U2 cos χ),   φ' = λ (−U1 cos χ + U2 sin χ)/sin ψ,   χ' = λ U3 − φ' cos ψ,

and integrating from the clamped base gives a Volterra–Fredholm system X = X0 + C0 F(X) in
X = (φ, ψ, χ) at the Chebyshev–Lobatto nodes, exactly as in :mod:`models.rods.quasistatic`
(both boundary conditions built in, Newton matrix I − C0 ∂F/∂X = identity + compact).
The Jacobian is computed by the complex-step method in one batched evaluation (exact to
rounding; F is analytic).  For planar data (κ2 = 0) ψ ≡ π/2, χ ≡ 0 and θ = π/2 − φ solves
the planar problem (3.22a)/(3.23) — a test compares with the planar solver.
"""
from __future__ import annotations

import math

import numpy as np

from continuation.errors import NumericalFailure
from models.rods.quasistatic import chebyshev_nodes, integration_matrices

#: base angles (φ, ψ, χ): d3(0) = e2, d1(0) = −e3, d2(0) = −e1 — the straight rest state (3.37)
BASE_ANGLES = (math.pi / 2, math.pi / 2, 0.0)
NU = 0.5   # Poisson's ratio, Table 3.1
#: a shape with |sin ψ| below this at a node is too close to the chart's singularity
CHART_MARGIN = 1e-3


def directors(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """d1, d2, d3 of (3.17) from angles (..., 3, N) = (φ, ψ, χ); each (..., N, 3)."""
    phi, psi, chi = angles[..., 0, :], angles[..., 1, :], angles[..., 2, :]
    cf, sf, cp, sp, cc, sc = np.cos(phi), np.sin(phi), np.cos(psi), np.sin(psi), np.cos(chi), np.sin(chi)
    d1 = np.stack([cc * cp * cf - sc * sf, cc * cp * sf + sc * cf, -cc * sp], axis=-1)
    d2 = np.stack([-(sc * cp * cf + cc * sf), -(sc * cp * sf - cc * cf), sc * sp], axis=-1)
    d3 = np.stack([sp * cf, sp * sf, cp], axis=-1)
    return d1, d2, d3


class QuasiStatic3DRod:
    """Solve the 3D static balance for the Euler angles at the Chebyshev nodes.

    Parameters
    ----------
    y : float
        q ℓ³/(E0 I) with ℓ the reference length (thesis (3.29)).
    n_nodes : int
        Chebyshev–Lobatto nodes on σ ∈ [0, 1].
    torsion_ratio : float
        γ = G J/(E I) > 0; ``math.inf`` for the twist-free limit.  Default 1/(1 + ν) = 2/3.
    tol : float
        Newton stops when the update's max-norm is below this (radians).
    max_iter : int
    chord : bool
        With a warm start, reuse the last inverse Jacobian (chord Newton; 3N ≤ ~100, so the
        explicit inverse is cheaper than factor-and-solve) and refresh it only when an
        iteration contracts by less than 10× (``refresh``); the converged answer is the same
        (same residual, same tolerance), only cheaper.
    """

    #: base state: the straight rest shape (3.37) in this representation
    BASE = BASE_ANGLES
    representation = "euler"

    def __init__(self, y: float, n_nodes: int = 16, torsion_ratio: float = 1.0 / (1.0 + NU),
                 tol: float = 1e-11, max_iter: int = 40, chord: bool = True):
        if not (y >= 0):
            raise ValueError(f"y must be >= 0; got {y}")
        if not (torsion_ratio > 0):
            raise ValueError(f"torsion_ratio must be in (0, inf]; got {torsion_ratio}")
        self.y = float(y)
        self.nodes = chebyshev_nodes(n_nodes)
        self.c0, self.weights = integration_matrices(self.nodes)
        self.c1 = self.weights[None, :] - self.c0           # ∫_σ^1
        self.inv_gamma = 0.0 if math.isinf(torsion_ratio) else 1.0 / float(torsion_ratio)
        self.tol, self.max_iter = tol, max_iter
        self.base = np.array(self.BASE)[:, None] * np.ones(n_nodes)
        self._ones = np.ones(n_nodes)
        self.load = self.load_matrix(None)
        n3 = self.base.size
        self._probe = (1e-30j * np.eye(n3)).reshape((n3,) + self.base.shape)
        self.chord = chord
        self.refresh = 0.1
        self._lu = None
        self.newton_iterations = 0
        self.jacobians = 0
        self.solves = 0

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    def directors(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """d1, d2, d3 at the nodes, each (N, 3), of a solved shape (3, N) = (φ, ψ, χ)."""
        return directors(state)

    def load_matrix(self, stretch: np.ndarray | None) -> np.ndarray:
        """M with m̂ = M (e2 × d3): y ∫_σ^1 [∫_ρ^1 λ] λ(ρ) (·) dρ (λ ≡ 1: y ∫_σ^1 (1 − ρ))."""
        lam = self._ones if stretch is None else np.asarray(stretch, float)
        arm = self.c1 @ lam                                   # (ℓ − s(ρ))/ℓ_ref
        return self.y * self.c1 * (arm * lam)[None, :]

    # -- the map F ---------------------------------------------------------------------------
    def _rates(self, angles, kappa1, kappa2, load, stretch, inv_stiff):
        """(∂φ, ∂ψ, ∂χ)/∂σ (..., 3, N) and (U1, U2, U3)."""
        d1, d2, d3 = directors(angles)
        cross = np.stack([d3[..., 2], np.zeros_like(d3[..., 0]), -d3[..., 0]], axis=-1)  # e2 × d3
        m = load @ cross                                      # (..., N, 3)
        u1 = kappa1 + np.sum(m * d1, axis=-1) * inv_stiff
        u2 = kappa2 + np.sum(m * d2, axis=-1) * inv_stiff
        u3 = np.sum(m * d3, axis=-1) * (inv_stiff * self.inv_gamma)
        psi, chi = angles[..., 1, :], angles[..., 2, :]
        sc, cc = np.sin(chi), np.cos(chi)
        dpsi = stretch * (u1 * sc + u2 * cc)
        dphi = stretch * (-u1 * cc + u2 * sc) / np.sin(psi)
        dchi = stretch * u3 - dphi * np.cos(psi)
        return np.stack([dphi, dpsi, dchi], axis=-2), (u1, u2, u3)

    def _rates_real(self, angles, kappa1, kappa2, load, stretch, inv_stiff):
        """:meth:`_rates` for one real shape (3, N), written out component by component (the
        chord iterations and the right-hand sides call this; no stacking)."""
        phi, psi, chi = angles
        cf, sf, cp, sp = np.cos(phi), np.sin(phi), np.cos(psi), np.sin(psi)
        cc, sc = np.cos(chi), np.sin(chi)
        d3x, d3z = sp * cf, cp
        mx = load @ d3z                     # m̂ = M (e2 × d3) = (M d3z, 0, −M d3x)
        mz = -(load @ d3x)
        u1 = kappa1 + (mx * (cc * cp * cf - sc * sf) - mz * cc * sp) * inv_stiff
        u2 = kappa2 + (-mx * (sc * cp * cf + cc * sf) + mz * sc * sp) * inv_stiff
        u3 = (mx * d3x + mz * d3z) * (inv_stiff * self.inv_gamma)
        dpsi = stretch * (u1 * sc + u2 * cc)
        dphi = stretch * (-u1 * cc + u2 * sc) / sp
        rates = np.empty((3, len(phi)))
        rates[0] = dphi
        rates[1] = dpsi
        rates[2] = stretch * u3 - dphi * cp
        return rates, (u1, u2, u3)

    def _prepare(self, stretch, stiffness):
        if stretch is None:
            lam, load = self._ones, self.load
        else:
            lam = np.asarray(stretch, float)
            load = self.load_matrix(lam)
        inv_stiff = self._ones if stiffness is None else 1.0 / np.asarray(stiffness, float)
        return lam, load, inv_stiff

    def solve(self, kappa1: np.ndarray, kappa2: np.ndarray, guess: np.ndarray | None = None, *,
              stretch: np.ndarray | None = None, stiffness: np.ndarray | None = None) -> np.ndarray:
        """Angles (3, N) = (φ, ψ, χ) for spontaneous curvatures κ1 = ℓ u1*, κ2 = ℓ u2* (N,).

        Parameters
        ----------
        kappa1, kappa2 : ndarray (N,)
        guess : ndarray (3, N), optional — warm start (default: the straight rod)
        stretch : ndarray (N,), optional — λ = ∂s/∂S at the nodes (default 1)
        stiffness : ndarray (N,), optional — E/E0 at the nodes (default 1)

        Raises
        ------
        NumericalFailure
            No convergence in ``max_iter`` iterations, or the shape reached the Euler-angle
            singularity (tangent along ±e3).
        """
        lam, load, inv_stiff = self._prepare(stretch, stiffness)
        k1 = np.asarray(kappa1, float)
        k2 = np.asarray(kappa2, float)
        start = self.base.copy() if guess is None else np.array(guess, dtype=float)
        self.solves += 1
        x = start.copy()
        lu = self._lu if (guess is not None and self.chord) else None
        previous = math.inf
        for _ in range(self.max_iter):
            self.newton_iterations += 1
            self._check_singularity(x)
            if lu is None:
                residual, jac = self._residual_and_jacobian(x, k1, k2, load, lam, inv_stiff)
                lu = np.linalg.inv(jac)
                self._lu = lu
                self.jacobians += 1
                fresh = True
            else:
                rates, _ = self._rates_real(x, k1, k2, load, lam, inv_stiff)
                residual = x - self.base - rates @ self.c0.T
                fresh = False
            delta = (lu @ residual.ravel()).reshape(self.base.shape)
            size = float(np.max(np.abs(delta)))
            x -= delta
            if not np.all(np.isfinite(x)) or size > 1.0:
                break
            if size < self.tol:
                return x
            if not fresh and size > self.refresh * previous:
                lu = None        # chord iteration contracts too slowly: refresh the Jacobian
            previous = size
        return self._damped_newton(start, k1, k2, load, lam, inv_stiff)

    @property
    def inverse_jacobian(self) -> np.ndarray | None:
        """The inverse Jacobian the last solve's chord iterations used (None before any
        solve): a shape solved near that one converges with it too (:meth:`solve_batch`)."""
        return self._lu

    def solve_batch(self, kappa1: np.ndarray, kappa2: np.ndarray, guesses: np.ndarray,
                    inverses: np.ndarray, which: np.ndarray, *, block: int = 512) -> np.ndarray:
        """Shapes (M, *base.shape) for M curvature pairs at once: the chord iterations of
        :meth:`solve`, run side by side on the M shapes.

        Each shape iterates with its own inverse Jacobian ``inverses[which[i]]`` (that of a
        shape solved nearby, e.g. by the right-hand side of the run being sampled) from its
        own warm start, until its step is below ``tol`` (the criterion of :meth:`solve`).
        A shape whose iteration leaves the admissible set, steps by more than 1 or contracts
        by less than ``refresh`` (where :meth:`solve` would refresh its Jacobian) is solved
        by :meth:`solve` from its warm start instead, so every shape meets the same
        tolerance on the same residual as one solved alone.

        Parameters
        ----------
        kappa1, kappa2 : ndarray (M, N)
        guesses : ndarray (M, *base.shape) — warm starts
        inverses : ndarray (U, 3N, 3N) (Euler angles) or (U, 4N, 4N) (quaternions)
        which : int ndarray (M,) — the row of ``inverses`` of each shape
        block : int — shapes iterated together (bounds the memory of their Jacobians)
        """
        k1 = np.asarray(kappa1, float)
        k2 = np.asarray(kappa2, float)
        start = np.asarray(guesses, float)
        which = np.asarray(which)
        m = len(start)
        if not (k1.shape == k2.shape == (m, self.n_nodes) and start.shape == (m,) + self.base.shape
                and which.shape == (m,)):
            raise ValueError(f"solve_batch: kappa1, kappa2 must be (M, {self.n_nodes}), guesses "
                             f"(M, {', '.join(map(str, self.base.shape))}) and which (M,); got "
                             f"{k1.shape}, {k2.shape}, {start.shape}, {which.shape}")
        lam, load, inv_stiff = self._prepare(None, None)
        shapes = start.copy()
        done = np.zeros(m, bool)
        for lo in range(0, m, block):
            part = slice(lo, min(m, lo + block))
            done[part] = self._chord_block(shapes[part], k1[part], k2[part], inverses[which[part]],
                                           load, lam, inv_stiff)
        self.solves += int(done.sum())
        for i in np.flatnonzero(~done):     # the few the side-by-side iteration gave up on
            shapes[i] = self.solve(k1[i], k2[i], start[i])
        return shapes

    def _chord_block(self, x, k1, k2, inverses, load, lam, inv_stiff) -> np.ndarray:
        """Chord iterations on the shapes ``x`` (B, *base.shape), in place; which converged."""
        count, n3 = len(x), self.base.size
        active = np.arange(count)
        previous = np.full(count, math.inf)
        converged = np.zeros(count, bool)
        c0_t = self.c0.T
        for _ in range(self.max_iter):
            if active.size == 0:
                break
            xa = x[active]
            self.newton_iterations += active.size
            admissible = self._admissible_many(xa)
            rates, _ = self._rates(xa, k1[active], k2[active], load, lam, inv_stiff)
            residual = (xa - self.base - rates @ c0_t).reshape(-1, n3, 1)
            delta = (inverses[active] @ residual).reshape(xa.shape)
            size = np.abs(delta.reshape(-1, n3)).max(axis=1)
            x[active] = xa - delta
            bad = ~(size <= 1.0) | ~admissible            # also NaN: left the finite numbers
            ok = (size < self.tol) & ~bad
            slow = ~ok & (size > self.refresh * previous[active])
            converged[active[ok]] = True
            previous[active] = size
            active = active[~(ok | bad | slow)]
        return converged

    def _admissible_many(self, x) -> np.ndarray:
        """:meth:`_admissible` of each shape of (B, 3, N)."""
        return np.abs(np.sin(x[:, 1])).min(axis=1) >= CHART_MARGIN

    def _admissible(self, x) -> bool:
        """False within CHART_MARGIN of the chart's singularity (|sin ψ| < CHART_MARGIN)."""
        return float(np.min(np.abs(np.sin(x[1])))) >= CHART_MARGIN

    def _chart_note(self, x) -> str:
        return (f"; the shape is near the Euler-angle singularity (min |sin ψ| = "
                f"{float(np.min(np.abs(np.sin(x[1])))):.2g}; representation='quaternion' "
                "has none)")

    def _check_singularity(self, x):
        if not self._admissible(x):
            raise NumericalFailure("3D rod: tangent reached ±e3 (Euler-angle singularity "
                                   "ψ = 0 or π); the shape is far beyond nutation amplitudes")

    def _damped_newton(self, x, k1, k2, load, lam, inv_stiff):
        """Fallback: full Newton with backtracking on |residual| from the warm start."""
        x = x.copy()
        for _ in range(2 * self.max_iter):
            self.newton_iterations += 1
            self._check_singularity(x)
            residual, jac = self._residual_and_jacobian(x, k1, k2, load, lam, inv_stiff)
            self.jacobians += 1
            inv = np.linalg.inv(jac)
            delta = (inv @ residual.ravel()).reshape(self.base.shape)
            norm0 = float(np.max(np.abs(residual)))
            step = 1.0
            while step > 1e-4:
                trial = x - step * delta
                if np.all(np.isfinite(trial)) and self._admissible(trial):
                    r_trial = self.residual(trial, k1, k2, load=(lam, load, inv_stiff))
                    if float(np.max(np.abs(r_trial))) < (1 - 0.25 * step) * norm0 or norm0 < 1e-13:
                        break
                step *= 0.5
            x = trial
            if step * float(np.max(np.abs(delta))) < self.tol:
                self._lu = inv
                return x
        raise NumericalFailure(f"3D rod: Newton did not converge (chord, then damped Newton "
                               f"in {2 * self.max_iter} iterations); no quasi-static shape near "
                               "the warm start — lower max_step, or the load exceeds buckling"
                               + self._chart_note(x))

    def _residual_and_jacobian(self, x, k1, k2, load, lam, inv_stiff):
        """Residual (3, N) and its Jacobian (3N, 3N) by one batched complex-step evaluation."""
        n3 = self.base.size
        xb = x[None] + self._probe
        rates, _ = self._rates(xb, k1, k2, load, lam, inv_stiff)
        res_b = xb - self.base - rates @ self.c0.T
        return res_b.real[0], (res_b.imag * 1e30).reshape(n3, n3).T

    def curvatures(self, angles, kappa1, kappa2, *, stretch=None, stiffness=None):
        """(U1, U2, U3) = ℓ (u1, u2, u3) at the nodes for a solved shape (each (N,)), or for
        solved shapes (M, *base.shape) with κ1, κ2 (M, N) (each (M, N))."""
        lam, load, inv_stiff = self._prepare(stretch, stiffness)
        angles = np.asarray(angles, float)
        rates = self._rates_real if angles.ndim == 2 else self._rates
        return rates(angles, np.asarray(kappa1, float), np.asarray(kappa2, float), load, lam, inv_stiff)[1]

    def residual(self, angles, kappa1, kappa2, *, stretch=None, stiffness=None,
                 load=None) -> np.ndarray:
        """X − X0 − C0 F(X), (3, N)."""
        lam, mat, inv_stiff = self._prepare(stretch, stiffness) if load is None else load
        rates, _ = self._rates_real(np.asarray(angles, float), np.asarray(kappa1, float),
                                    np.asarray(kappa2, float), mat, lam, inv_stiff)
        return angles - self.base - rates @ self.c0.T

    def centre_line(self, angles, stretch=None) -> np.ndarray:
        """p(σ)/ℓ_ref at the nodes, (N, 3): ∫_0^σ λ d3 (B.63)."""
        lam = self._ones if stretch is None else np.asarray(stretch, float)
        return self.c0 @ (lam[:, None] * self.directors(np.asarray(angles, float))[2])

    def tip_position(self, angles, stretch=None) -> np.ndarray:
        """p(ℓ)/ℓ_ref, (3,): Clenshaw–Curtis weights on λ d3 (B.63)."""
        lam = self._ones if stretch is None else np.asarray(stretch, float)
        return self.weights @ (lam[:, None] * self.directors(np.asarray(angles, float))[2])
