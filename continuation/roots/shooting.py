"""A second, purely numerical route to boundary-problem characteristic equations.

For a linear boundary problem whose coefficients depend on the spectral parameter ω,

    a(ω) Θ''(s) + b(ω) Θ'(s) + c(ω) (1 − s) Θ(s) = 0,   s ∈ [0, 1],
    α0(ω) Θ(0) + β0(ω) Θ'(0) = 0,   α1(ω) Θ(1) + β1(ω) Θ'(1) = 0,

ω is an eigenvalue iff the *shooting function* D(ω) vanishes: D is the left-hand side of the
condition at s = 1 applied to the solution started at s = 0 from Θ(0) = −β0, Θ'(0) = α0
(which satisfies the first condition).  D is computed by ``scipy.integrate.solve_ivp``
(DOP853) in complex arithmetic at tight tolerance; no closed form is used, so it is an
independent check of determinants built from special functions (the rod models' Airy
determinants, thesis (3.35), (3.60), (B.53)).

Only numpy/scipy are used (no symbolic layer).
"""
from __future__ import annotations

import cmath
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from continuation.errors import NumericalFailure

#: ω ↦ (a, b, c), complex
CoefficientFunction = Callable[[complex], tuple]
#: ω ↦ (α, β) of the condition α Θ + β Θ' = 0
BoundaryFunction = Callable[[complex], tuple]


@dataclass(frozen=True)
class ShootingCharacteristic:
    """The shooting function D(ω) of a coefficient-dependent boundary problem.

    Parameters
    ----------
    coefficients : callable
        ``coefficients(omega) -> (a, b, c)``; ``a`` must not vanish on [0, 1].
    bc0, bc1 : callable
        ``bc(omega) -> (alpha, beta)`` for α Θ + β Θ' = 0 at s = 0 and s = 1.
    rtol, atol : float
        Tolerances of ``solve_ivp`` (DOP853).
    """

    coefficients: CoefficientFunction
    bc0: BoundaryFunction
    bc1: BoundaryFunction
    rtol: float = 1e-12
    atol: float = 1e-14

    def __post_init__(self):
        if not (0 < self.rtol < 1):
            raise ValueError(f"rtol must be in (0, 1); got {self.rtol}")
        if not (self.atol > 0):
            raise ValueError(f"atol must be in (0, inf); got {self.atol}")

    def solve(self, omega: complex):
        """The solution (Θ, Θ') on [0, 1] as a ``solve_ivp`` result with dense output."""
        omega = complex(omega)
        a, b, c = (complex(v) for v in self.coefficients(omega))
        if a == 0:
            raise NumericalFailure(f"shooting: a(omega) = 0 at omega={omega}; the equation "
                                   "is singular there")
        alpha0, beta0 = (complex(v) for v in self.bc0(omega))
        if alpha0 == 0 and beta0 == 0:
            raise ValueError(f"bc0 must not be trivial; got (0, 0) at omega={omega}")
        ba, ca = b / a, c / a

        def rhs(s, u):
            return np.array((u[1], -ba * u[1] - ca * (1.0 - s) * u[0]))

        sol = solve_ivp(rhs, (0.0, 1.0), np.array((-beta0, alpha0), dtype=complex),
                        method="DOP853", rtol=self.rtol, atol=self.atol, dense_output=True)
        if not sol.success:
            raise NumericalFailure(f"shooting: solve_ivp failed at omega={omega} "
                                   f"({sol.message}); loosen rtol")
        return sol

    def __call__(self, omega: complex) -> complex:
        """D(ω) = α1 Θ(1) + β1 Θ'(1)."""
        sol = self.solve(omega)
        alpha1, beta1 = (complex(v) for v in self.bc1(complex(omega)))
        theta, dtheta = sol.y[:, -1]
        value = alpha1 * theta + beta1 * dtheta
        if not cmath.isfinite(value):
            raise NumericalFailure(f"shooting: D(omega) not finite at omega={omega}")
        return complex(value)

    def derivative(self, omega: complex, h: float | None = None) -> complex:
        """dD/dω by a fourth-order central difference (D is analytic in ω)."""
        omega = complex(omega)
        h = 1e-3 * max(1.0, abs(omega)) if h is None else h
        return (-self(omega + 2 * h) + 8 * self(omega + h) - 8 * self(omega - h)
                + self(omega - 2 * h)) / (12 * h)

    def refine_root(self, omega0: complex, tol: float = 1e-12, max_iter: int = 40) -> complex:
        """A root of D near ``omega0`` by the secant method.

        Raises
        ------
        NumericalFailure
            If the iteration does not reach ``|Δω| ≤ tol (1 + |ω|)`` in ``max_iter`` steps.
        """
        x0 = complex(omega0)
        x1 = x0 + 1e-4 * (1.0 + abs(x0))
        f0, f1 = self(x0), self(x1)
        for _ in range(max_iter):
            if f1 == f0:
                if f1 == 0:
                    return x1
                break
            x2 = x1 - f1 * (x1 - x0) / (f1 - f0)
            if abs(x2 - x1) <= tol * (1.0 + abs(x2)):
                return x2
            x0, f0 = x1, f1
            x1, f1 = x2, self(x2)
        raise NumericalFailure(f"shooting: secant iteration from omega={omega0} did not "
                               f"converge in {max_iter} steps; raise max_iter or start closer")


def shooting_characteristic(coefficients: CoefficientFunction, bc0: BoundaryFunction,
                            bc1: BoundaryFunction, *, rtol: float = 1e-12,
                            atol: float = 1e-14) -> ShootingCharacteristic:
    """Build the shooting function D(ω) of the boundary problem in the module docstring."""
    return ShootingCharacteristic(coefficients, bc0, bc1, rtol, atol)


def confirm_root(shooting: ShootingCharacteristic, omega: complex, rtol: float = 1e-8) -> complex:
    """Confirm that ``omega`` (e.g. a root of a closed-form determinant) is a root of D.

    The secant iteration on D is started at ``omega``; the root it finds must agree with
    ``omega`` to ``rtol (1 + |omega|)``.  Returns the shooting root.

    Raises
    ------
    NumericalFailure
        If the two routes disagree (or the iteration fails).
    """
    omega = complex(omega)
    root = shooting.refine_root(omega)
    if abs(root - omega) > rtol * (1.0 + abs(omega)):
        raise NumericalFailure(f"shooting root {root} disagrees with {omega} by "
                               f"{abs(root - omega):.3e} > rtol={rtol} (relative to 1+|omega|)")
    return root
