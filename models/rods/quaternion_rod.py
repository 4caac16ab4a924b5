"""Quasi-static 3D rod in unit quaternions: the same balance as :mod:`.quasistatic3d`, no chart.

The material frame is d_k(σ) = R(q(σ)) D_k with the base frame D1 = −e3, D2 = −e1, D3 = e2
(the straight rest state (3.37), q(0) = 1) and R(q) the rotation of the quaternion
q = (a, b, c, d), written homogeneously, R(q) = R̃(q)/(q·q), so that d_k is orthonormal even
where the discrete q is not exactly of unit length.  The frame equations d_k' = λ u × d_k
(u = U1 d1 + U2 d2 + U3 d3, thesis (3.18)) are, for the quaternion,

    q' = ½ q ⊗ (0, w),   w = λ (U1 D1 + U2 D2 + U3 D3) = λ (−U2, U3, −U1),

linear in q for given curvatures, which come from the moment exactly as in the Euler-angle
solver (U1 = κ1 + m̂·d1/e, U2 = κ2 + m̂·d2/e, U3 = m̂·d3/(γ e), m̂ = M (e2 × d3)).

Why quaternions: the Euler angles (φ, ψ, χ) of (3.17) have their
polar singularity at d3 = ±e3, a horizontal tangent.  A growing shoot (3.16) passes ℓ* early
and its flutter amplitude grows with its length; with the parameters of Fig. 3.9 the tip
tangent reaches the horizontal near t = 22.5 h and the Euler solver must stop (its Newton
matrix has the 1/sin ψ of (3.18)).  The quaternion map has no singular point (q ≠ 0 only), at
the price of one more unknown per node (4N instead of 3N); |q| = 1 is not imposed but
conserved by q' = ½ q ⊗ (0, w) (d|q|²/dσ = 0), so the collocation solution has |q| = 1 to the
spectral accuracy of the nodes, and the homogeneous R makes the frame exact regardless.
Where both apply they give the same shape (tests: directors and tips to 1e-11).
"""
from __future__ import annotations

import math

import numpy as np

from continuation.errors import NumericalFailure
from models.rods.quasistatic3d import QuasiStatic3DRod

#: the identity quaternion: d_k(0) = D_k (straight rod, d3 = e2)
BASE_QUATERNION = (1.0, 0.0, 0.0, 0.0)


def _table(entries: list[dict], columns: int) -> np.ndarray:
    """Rows of coefficients of flattened products (4m + k) from one {(m, k): value} per row."""
    table = np.zeros((len(entries), columns))
    for r, entry in enumerate(entries):
        for (m, k), value in entry.items():
            table[r, 4 * m + k] = value
    return table

def _quadratic_rows() -> np.ndarray:
    """(7, 16): rows times the products q_i q_j (i, j over a, b, c, d; flattened 4i + j) give
    |q|² and |q|² × (−R00, −R02, d3x, −d3z, R22, R20) of R = R̃(q)/(q·q) (d3 = R e2,
    d1 = −R e3, d2 = −R e1; R_kl = e_k·R e_l)."""
    a, b, c, d = range(4)
    entries = [
        {(a, a): 1, (b, b): 1, (c, c): 1, (d, d): 1},                  # q·q
        {(a, a): -1, (b, b): -1, (c, c): 1, (d, d): 1},                # −R00
        {(b, d): -2, (a, c): -2},                                      # −R02
        {(b, c): 2, (a, d): -2},                                       # d3x = R01
        {(c, d): -2, (a, b): -2},                                      # −d3z = −R21
        {(a, a): 1, (b, b): -1, (c, c): -1, (d, d): 1},                # R22
        {(b, d): 2, (a, c): -2},                                       # R20
    ]
    return _table(entries, 16)


def _product_table() -> np.ndarray:
    """(4, 12): q' = ½ q ⊗ (0, w) with w = λ(−U2, U3, −U1), as rows times the products
    (½λ U'_m) q_k of U' = (U3, U1, U2) (flattened 4m + k)."""
    a, b, c, d = range(4)
    u3, u1, u2 = range(3)
    entries = [
        {(u2, b): 1, (u3, c): -1, (u1, d): 1},     # a' = −(b wx + c wy + d wz)
        {(u2, a): -1, (u1, c): -1, (u3, d): -1},   # b' = a wx + c wz − d wy
        {(u3, a): 1, (u2, d): -1, (u1, b): 1},     # c' = a wy + d wx − b wz
        {(u1, a): -1, (u3, b): 1, (u2, c): 1},     # d' = a wz + b wy − c wx
    ]
    return _table(entries, 12)


def _director_rows() -> np.ndarray:
    """(10, 16): rows times the products q_i q_j give |q|² and |q|² × (d1, d2, d3) =
    |q|² × (−R e3, −R e1, R e2), as :func:`quaternion_directors` writes them."""
    a, b, c, d = range(4)
    entries = [
        {(a, a): 1, (b, b): 1, (c, c): 1, (d, d): 1},                              # q·q
        {(b, d): -2, (a, c): -2}, {(c, d): -2, (a, b): 2},                         # d1 = −R e3
        {(a, a): -1, (b, b): 1, (c, c): 1, (d, d): -1},
        {(a, a): -1, (b, b): -1, (c, c): 1, (d, d): 1},                            # d2 = −R e1
        {(b, c): -2, (a, d): -2}, {(b, d): -2, (a, c): 2},
        {(b, c): 2, (a, d): -2}, {(a, a): 1, (b, b): -1, (c, c): 1, (d, d): -1},   # d3 = R e2
        {(c, d): 2, (a, b): 2},
    ]
    return _table(entries, 16)


def _sensed_rows() -> np.ndarray:
    """(9, 16): rows times the products q_i q_j give |q|², |q|² × (d2·e2, d1·e2) and the six
    frame entries of :func:`_quadratic_rows` — what the 3D rod's right-hand side reads of a
    shape (:meth:`QuaternionRod.sensed`)."""
    directors = _director_rows()
    return np.vstack([directors[0], directors[5], directors[2], _quadratic_rows()[1:]])


def _kron_product(c0: np.ndarray) -> np.ndarray:
    """(4N, 12N): P ⊗ C0, so that (P W C0ᵀ) flattened row by row is (P ⊗ C0) W flattened."""
    return np.kron(_PRODUCT, c0)


#: max of an array without ndarray.max's Python wrapper (the chord loop calls it per iteration)
_largest = np.maximum.reduce
_FRAME_ROWS = _quadratic_rows()
_DIRECTOR_ROWS = _director_rows()
_PRODUCT = _product_table()
_SENSED_ROWS = _sensed_rows()


def quaternion_directors(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """d1, d2, d3 from quaternions (..., 4, N) = (a, b, c, d); each (..., N, 3).

    d1 = −R e3, d2 = −R e1, d3 = R e2 with R = R̃(q)/(q·q) (analytic in q, so the
    complex-step Jacobian applies)."""
    a, b, c, d = q[..., 0, :], q[..., 1, :], q[..., 2, :], q[..., 3, :]
    inv = 1.0 / (a * a + b * b + c * c + d * d)
    col0 = np.stack([a * a + b * b - c * c - d * d, 2 * (b * c + a * d), 2 * (b * d - a * c)],
                    axis=-1) * inv[..., None]
    col1 = np.stack([2 * (b * c - a * d), a * a - b * b + c * c - d * d, 2 * (c * d + a * b)],
                    axis=-1) * inv[..., None]
    col2 = np.stack([2 * (b * d + a * c), 2 * (c * d - a * b), a * a - b * b - c * c + d * d],
                    axis=-1) * inv[..., None]
    return -col2, -col0, col1


class QuaternionRod(QuasiStatic3DRod):
    """Solve the 3D static balance for unit quaternions at the Chebyshev nodes.

    Same parameters, methods and Newton strategy (chord, then damped) as
    :class:`~models.rods.quasistatic3d.QuasiStatic3DRod`; a shape is an array (4, N) of
    quaternions (a, b, c, d) instead of Euler angles (3, N).
    """

    BASE = BASE_QUATERNION
    representation = "quaternion"

    def directors(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """d1, d2, d3 at the nodes, each (N, 3), of a solved shape (4, N)."""
        q = np.asarray(state)
        if q.ndim != 2 or q.dtype != np.float64:
            return quaternion_directors(q)
        # one shape (every right-hand side asks for it): the frame as quadratic forms of q
        rows = _DIRECTOR_ROWS @ (q[:, None, :] * q[None, :, :]).reshape(16, -1)
        frame = (rows[1:] / rows[0]).T                        # (N, 9): d1, d2, d3 side by side
        return frame[:, 0:3], frame[:, 3:6], frame[:, 6:9]

    def sensed(self, q: np.ndarray, kappa1: np.ndarray, kappa2: np.ndarray):
        """(d2·e2, d1·e2, U1, U2) at the nodes of a solved shape (4, N) of this rod (fixed
        length, uniform stiffness): the vertical components of d2, d1 (the graviceptive
        signal) and the bending curvatures (the proprioceptive one) — :meth:`directors` and
        :meth:`curvatures` in one pass over one table of products q_i q_j (a 3D run's
        right-hand side asks for them tens of thousands of times)."""
        rows = _SENSED_ROWS @ (q[:, None, :] * q[None, :, :]).reshape(16, -1)
        scaled = rows[1:] / rows[0]            # d2·e2, d1·e2, then (−R00, −R02, d3x, −d3z, R22, R20)
        frame = scaled[2:]
        loads = frame[2:4] @ self.load.T       # (M d3x, −M d3z) = (−mz, −mx)
        u1 = kappa1 + (loads[0] * frame[4] - loads[1] * frame[1])
        u2 = kappa2 + (loads[0] * frame[5] - loads[1] * frame[0])
        return scaled[0], scaled[1], u1, u2

    def _rates(self, q, kappa1, kappa2, load, stretch, inv_stiff):
        """∂q/∂σ (..., 4, N) and (U1, U2, U3) for quaternions (..., 4, N)."""
        d1, d2, d3 = quaternion_directors(q)
        mx = d3[..., 2] @ load.T                      # m̂ = M (e2 × d3) = (M d3z, 0, −M d3x)
        mz = -(d3[..., 0] @ load.T)
        u1 = kappa1 + (mx * d1[..., 0] + mz * d1[..., 2]) * inv_stiff
        u2 = kappa2 + (mx * d2[..., 0] + mz * d2[..., 2]) * inv_stiff
        u3 = (mx * d3[..., 0] + mz * d3[..., 2]) * (inv_stiff * self.inv_gamma)
        wx, wy, wz = -stretch * u2, stretch * u3, -stretch * u1
        a, b, c, d = q[..., 0, :], q[..., 1, :], q[..., 2, :], q[..., 3, :]
        rates = 0.5 * np.stack([-(b * wx + c * wy + d * wz),
                                a * wx + c * wz - d * wy,
                                a * wy + d * wx - b * wz,
                                a * wz + b * wy - c * wx], axis=-2)
        return rates, (u1, u2, u3)

    def _rates_real(self, q, kappa1, kappa2, load, stretch, inv_stiff):
        """:meth:`_rates` for one real shape (4, N), in few array operations (the chord
        iterations and the right-hand sides call this hundreds of thousands of times a run,
        on arrays of a dozen nodes, where each numpy call costs more than its arithmetic).

        The frame entries are quadratic forms of q: one product table q_i q_j and one matrix
        (:data:`_FRAME_ROWS`) give them all; the moment components m̂·d_k follow from the two
        load integrals; q' = ½ q ⊗ (0, w) is one bilinear table (:data:`_PRODUCT`)."""
        table = (q[:, None, :] * q[None, :, :]).reshape(16, -1)
        rows = _FRAME_ROWS @ table                            # (7, N), times |q|²
        frame = rows[1:] / rows[0]                            # (−R00, −R02, d3x, −d3z, R22, R20)
        loads = frame[2:4] @ load.T                           # (M d3x, −M d3z) = (−mz, −mx)
        u = (loads[0] * frame[3:6] - loads[1] * frame[2::-1]) * inv_stiff   # (m̂·d3, m̂·d1, m̂·d2)/e
        u[0] *= self.inv_gamma
        u[1] += kappa1
        u[2] += kappa2
        half = u * (0.5 * stretch)
        rates = _PRODUCT @ (half[:, None, :] * q[None, :, :]).reshape(12, -1)
        return rates, (u[1], u[2], u[0])

    def solve(self, kappa1: np.ndarray, kappa2: np.ndarray, guess: np.ndarray | None = None, *,
              stretch: np.ndarray | None = None, stiffness: np.ndarray | None = None) -> np.ndarray:
        """Quaternions (4, N) for spontaneous curvatures κ1, κ2 (N,): the chord Newton of
        :meth:`QuasiStatic3DRod.solve` (same iterates, refreshes, tolerance and fallback),
        with each chord step written as one map of the quadratic forms of q.

        A chord step is δ = J0⁻¹ (q − q0 − (P W(q)) C0ᵀ), with P the product table
        (:data:`_PRODUCT`) and W(q) the products (½λ U'_m) q_k.  Flattened row by row,
        (P W C0ᵀ) = (P ⊗ C0) W, so δ = J0⁻¹ q − K W − J0⁻¹ q0 with K = J0⁻¹ (P ⊗ C0): one matrix
        [J0⁻¹, −K, −J0⁻¹ q0], formed once per inverse Jacobian, times (q, W, 1) instead of the
        rates, the integration and the solve (the runs of Figs. 3.5, 3.8 and 3.9 spend most of their
        time in these steps, on arrays of a dozen nodes, where each numpy call costs more
        than its arithmetic).  The converged shape agrees with the plain iteration's to
        rounding (the same tolerance on the same residual)."""
        lam, load, inv_stiff = self._prepare(stretch, stiffness)
        k1 = np.asarray(kappa1, float)
        k2 = np.asarray(kappa2, float)
        start = self.base.copy() if guess is None else np.array(guess, dtype=float)
        self.solves += 1
        n = self.n_nodes
        (z, flat, x, products, q_rows, q_cols, table, table_flat, rows, norm2, rows_tail, frame,
         d3_frame, lower, upper, loads, load_x, load_z, half, other, half_cols) = self._workspace()
        x[...] = start
        # U' = (U3, U1, U2) = scale · (m̂·d3, m̂·d1, m̂·d2) + (0, κ1, κ2), with ½λ folded in
        half_lam = 0.5 * lam
        scale = self._scale(lam, inv_stiff, half_lam)
        offset = np.array((self._ones * 0.0, k1, k2)) * half_lam
        load_t = load.T
        lu = self._lu if (guess is not None and self.chord) else None
        step = None                                            # [J0⁻¹, −K, −J0⁻¹ q0] of this lu
        previous = math.inf
        for _ in range(self.max_iter):
            self.newton_iterations += 1
            if lu is None:
                self._check_singularity(x)
                residual, jac = self._residual_and_jacobian(x, k1, k2, load, lam, inv_stiff)
                lu = np.linalg.inv(jac)
                self._lu = lu
                self.jacobians += 1
                step = None
                delta = lu @ residual.ravel()
                fresh = True
            else:
                np.multiply(q_rows, q_cols, out=table)
                np.matmul(_FRAME_ROWS, table_flat, out=rows)
                if not np.minimum.reduce(norm2) > 0.25:        # |q|² of every node (_admissible)
                    self._check_singularity(x)
                np.divide(rows_tail, norm2, out=frame)
                np.matmul(d3_frame, load_t, out=loads)
                # half = (loads[0] frame[3:6] − loads[1] frame[2::-1]) scale + offset
                np.multiply(load_x, lower, out=half)
                np.multiply(load_z, upper, out=other)
                np.subtract(half, other, out=half)
                np.multiply(half, scale, out=half)
                np.add(half, offset, out=half)
                if step is None:
                    step = self._chord_operator(lu)
                np.multiply(half_cols, q_cols, out=products)
                delta = step @ z
                fresh = False
            size = float(_largest(abs(delta)))
            flat -= delta
            if not size <= 1.0:                                # also NaN: x left the finite numbers
                break
            if size < self.tol:
                return x.copy()                                # the buffer is the next solve's
            if not fresh and size > self.refresh * previous:
                lu = None        # chord iteration contracts too slowly: refresh the Jacobian
            previous = size
        return self._damped_newton(start, k1, k2, load, lam, inv_stiff)

    def _workspace(self) -> tuple:
        """The buffers of :meth:`solve`'s chord iteration and the views it reads, made once
        per rod: per iteration only the arithmetic is left (on a dozen nodes, making an
        array or a view costs as much as the operation on it).

        z = (q, W, 1) is the chord step's argument in one buffer: q (``flat``, ``x``) is its
        head, the products W are written into it in place; the others hold the table of
        products q_i q_j, the frame rows (|q|², then −R00, −R02, d3x, −d3z, R22, R20 times
        |q|²), the frame, the two load integrals and ½λ U'."""
        if getattr(self, "_buffers", None) is None:
            n = self.n_nodes
            z = np.empty(16 * n + 1)
            z[-1] = 1.0
            flat = z[:4 * n]
            x = flat.reshape(4, n)
            table = np.empty((4, 4, n))
            rows = np.empty((7, n))
            frame = np.empty((6, n))
            loads = np.empty((2, n))
            half = np.empty((3, n))
            self._buffers = (z, flat, x, z[4 * n:-1].reshape(3, 4, n), x[:, None, :], x[None, :, :],
                             table, table.reshape(16, n), rows, rows[0], rows[1:], frame,
                             frame[2:4], frame[3:6], frame[2::-1], loads, loads[0], loads[1],
                             half, np.empty((3, n)), half[:, None, :])
        return self._buffers

    def _scale(self, lam, inv_stiff, half_lam) -> np.ndarray:
        """(3, N): the factors of (m̂·d3, m̂·d1, m̂·d2) in ½λ U' (kept for a rod of fixed
        length and uniform stiffness, whose solves all have the same)."""
        uniform = lam is self._ones and inv_stiff is self._ones
        if uniform and getattr(self, "_uniform_scale", None) is not None:
            return self._uniform_scale
        scale = np.empty((3, self.n_nodes))
        scale[0] = inv_stiff * (self.inv_gamma * half_lam)
        scale[1] = inv_stiff * half_lam
        scale[2] = scale[1]
        if uniform:
            self._uniform_scale = scale
        return scale

    def _chord_operator(self, lu: np.ndarray) -> np.ndarray:
        """[J0⁻¹, −K, −J0⁻¹ q0] of :meth:`solve` for the inverse Jacobian ``lu`` (kept while it
        is the rod's): δ = this @ (q, W, 1)."""
        if self._chord_for is not lu:
            if self._product_c0 is None:                       # P ⊗ C0: the rod's, made once
                self._product_c0 = _kron_product(self.c0)
            self._chord_step = np.hstack([lu, -(lu @ self._product_c0), -(lu @ self.base.ravel())[:, None]])
            self._chord_for = lu
        return self._chord_step

    _chord_for = None
    _product_c0 = None

    def _admissible(self, x) -> bool:
        """The only singular point is q = 0; |q| stays ≈ 1 on a converged shape.  (Checked
        at every Newton iteration: ufunc reductions, not the numpy wrappers, keep it cheap.)"""
        return bool(np.minimum.reduce(np.add.reduce(x * x, 0)) > 0.25)

    def _admissible_many(self, x) -> np.ndarray:
        """:meth:`_admissible` of each shape of (B, 4, N)."""
        return (x * x).sum(axis=1).min(axis=1) > 0.25

    def _chart_note(self, x) -> str:
        return ""

    def _check_singularity(self, x):
        if not self._admissible(x):
            raise NumericalFailure("3D rod (quaternions): |q| fell below 1/2 during Newton; "
                                   "no quasi-static shape near the warm start")


def shape_solver(y: float, n_nodes: int, *, torsion_ratio: float,
                 representation: str = "quaternion") -> QuasiStatic3DRod:
    """The 3D shape solver in the requested ``representation``: "quaternion" (default, no
    singular shape) or "euler" (the angles (3.17); singular at a horizontal tangent)."""
    if representation == "quaternion":
        return QuaternionRod(y, n_nodes, torsion_ratio=torsion_ratio)
    if representation == "euler":
        return QuasiStatic3DRod(y, n_nodes, torsion_ratio=torsion_ratio)
    raise ValueError(f"representation must be 'quaternion' or 'euler'; got {representation!r}")


class ShapePredictor:
    """Warm starts for the shape solves along a run: the last three solved shapes,
    extrapolated by the quadratic through them to the time of the next request.

    The right-hand side asks for the shape of the delayed curvature at the stages of each
    step, and the sampling at evenly spaced times, so consecutive requests are close and
    mostly in order: the quadratic is O(Δt³) from the shape sought where the last shape
    alone is O(Δt), and the chord Newton needs fewer iterations to reach the same tolerance
    (measured on Fig. 3.5's circular run: 5.2 iterations a solve instead of 6.8).  With
    fewer than three distinct times, or farther than ``reach`` times their span (a rejected
    step going far back), the last shape is the guess; None before any.
    """

    def __init__(self, reach: float = 8.0):
        self.reach = reach
        self.times: list[float] = []
        self.shapes: list[np.ndarray] = []

    def guess(self, t: float) -> np.ndarray | None:
        if len(self.shapes) < 3:
            return self.shapes[-1] if self.shapes else None
        t0, t1, t2 = self.times
        if abs(t - t2) > self.reach * abs(t2 - t0):
            return self.shapes[-1]
        w0 = (t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2))
        w1 = (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2))
        w2 = (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1))
        s0, s1, s2 = self.shapes
        return w0 * s0 + w1 * s1 + w2 * s2

    def add(self, t: float, shape: np.ndarray) -> None:
        t = float(t)
        if t in self.times:   # the same instant again: keep the times distinct
            self.shapes[self.times.index(t)] = shape
            return
        self.times = (self.times + [t])[-3:]
        self.shapes = (self.shapes + [shape])[-3:]
