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

import numpy as np

from continuation.errors import NumericalFailure
from models.rods.quasistatic3d import QuasiStatic3DRod

#: the identity quaternion: d_k(0) = D_k (straight rod, d3 = e2)
BASE_QUATERNION = (1.0, 0.0, 0.0, 0.0)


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
        return quaternion_directors(state)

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
        """:meth:`_rates` for one real shape (4, N), component by component (the chord
        iterations and the right-hand sides call this; no stacking)."""
        a, b, c, d = q
        inv = 1.0 / (a * a + b * b + c * c + d * d)
        d3x, d3z = 2 * (b * c - a * d) * inv, 2 * (c * d + a * b) * inv
        mx = load @ d3z
        mz = -(load @ d3x)
        # m̂·d1 = −(mx R02 + mz R22),  m̂·d2 = −(mx R00 + mz R20),  m̂·d3 = mx d3x + mz d3z
        m_d1 = -(mx * 2 * (b * d + a * c) + mz * (a * a - b * b - c * c + d * d)) * inv
        m_d2 = -(mx * (a * a + b * b - c * c - d * d) + mz * 2 * (b * d - a * c)) * inv
        u1 = kappa1 + m_d1 * inv_stiff
        u2 = kappa2 + m_d2 * inv_stiff
        u3 = (mx * d3x + mz * d3z) * (inv_stiff * self.inv_gamma)
        wx, wy, wz = -0.5 * stretch * u2, 0.5 * stretch * u3, -0.5 * stretch * u1
        rates = np.empty((4, len(a)))
        rates[0] = -(b * wx + c * wy + d * wz)
        rates[1] = a * wx + c * wz - d * wy
        rates[2] = a * wy + d * wx - b * wz
        rates[3] = a * wz + b * wy - c * wx
        return rates, (u1, u2, u3)

    def _admissible(self, x) -> bool:
        """The only singular point is q = 0; |q| stays ≈ 1 on a converged shape."""
        return float(np.min(np.sum(x * x, axis=0))) > 0.25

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
