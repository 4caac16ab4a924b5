"""Criticality of a Hopf point of a delay system: the first Lyapunov coefficient.

System (see :mod:`continuation.equation.delay_system`): x'(t) = f(x(t), x(t − τ_1), ..., x(t − τ_k)),
with jacobians A_j, the bilinear form B and the trilinear form C at the equilibrium; their
arguments have shape (k + 1, n), row j being the value at lag τ_j (τ_0 = 0).  A function of
θ ∈ [−τ_max, 0] of the form v e^{λθ} enters them as the rows v e^{−λτ_j}.

Normalisation (as in DDE-BIFTOOL's ``nmfm_hopf`` and Kuznetsov's ODE formula, which this
reduces to when all A_j with j ≥ 1 and all delayed arguments vanish):

    Δ(λ) = λI − Σ_j A_j e^{−λτ_j},    Δ'(λ) = I + Σ_j τ_j A_j e^{−λτ_j};
    Δ(iξ) q = 0 with q^H q = 1;   p^H Δ(iξ) = 0 with p^H Δ'(iξ) q = 1;
    φ(θ) = q e^{iξθ};
    h20 = Δ(2iξ)^{-1} B(φ, φ),   h11 = Δ(0)^{-1} B(φ, φ̄);
    c1 = ½ p^H [C(φ, φ, φ̄) + B(φ̄, h20 e^{2iξθ}) + 2 B(φ, h11)];
    ℓ1 = Re c1 / ξ.

The restriction to the centre manifold, x_t ≈ z φ + z̄ φ̄, is then in Poincaré normal form
ż = λ(μ) z + c1 z|z|² + O(|z|⁴), λ(μ) the critical root (dλ/dμ = −p^H ∂_μΔ(iξ) q).  With this
normalisation ż = (μ + i) z − z|z|² written as ẋ = μx − y − x(x²+y²) gives c1 = −2, ℓ1 = −2
(ℓ1 ξ/2 is the Guckenheimer–Holmes coefficient a of ṙ = μr + a r³, here −1, valid when the
real eigenbasis is orthonormal).  Only the sign of ℓ1 and the predictions below are
independent of the normalisation.

Predictions near onset (α' = Re dλ/dμ, ω' = Im dλ/dμ), on the side where
α'(μ − μ0)/Re c1 < 0:

    |z|² = −α'(μ − μ0)/Re c1,
    amplitude of component k = 2|q_k||z|   (half the peak-to-peak excursion of x_k on the
        limit cycle; for odd nonlinearities, e.g. the pendulum, also max |x_k|),
    period T = 2π/(ξ + ω'(μ − μ0) + Im c1 |z|²),  dT/dμ = −(2π/ξ²)(ω' − α' Im c1/Re c1),

to leading order (relative corrections O(μ − μ0)); cf. (B.24): μ − μ0 ∝ ε², T = T0(1 + τ₂ε²).
The orbit is stable (supercritical) when ℓ1 < 0 and all other roots are in Re λ < 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from continuation.equation.delay_system import DelaySystem
from continuation.errors import NumericalFailure


@dataclass(frozen=True)
class HopfNormalForm:
    """First Lyapunov coefficient and onset predictions at a Hopf point.

    Attributes
    ----------
    omega : float
        ξ, the Hopf frequency (in the system's time unit).
    q, p : ndarray (n,)
        Right and left null vectors, normalised as in the module docstring.
    c1 : complex
        Normal-form coefficient of z|z|².
    lyapunov : float
        ℓ1 = Re c1 / ξ.
    lyapunov_interval : (float, float)
        ℓ1 with its error estimate (Hopf-point enclosure, a second linear-algebra route and
        the relative error of the multilinear forms).
    sign_certified : bool
        True when the interval excludes 0.
    criticality : str
        "supercritical" (ℓ1 < 0) or "subcritical" (ℓ1 > 0).
    dlambda_dmu : complex or None
        dλ/dμ at the Hopf point (transversality α' = its real part).
    """

    omega: float
    q: np.ndarray
    p: np.ndarray
    c1: complex
    lyapunov: float
    lyapunov_interval: tuple[float, float]
    sign_certified: bool
    criticality: str
    parameter: str | None = None
    value: float | None = None
    dlambda_dmu: complex | None = None
    residual: float = float("nan")
    evidence: dict = field(default_factory=dict)

    @property
    def period0(self) -> float:
        """2π/ξ."""
        return 2 * math.pi / self.omega

    def _need_mu(self):
        if self.dlambda_dmu is None or self.value is None:
            raise ValueError("predictions need the parameter: pass value and dlambda_dmu "
                             "(or system_at) to first_lyapunov")

    def orbit_exists(self, mu: float) -> bool:
        """True on the side of μ0 where the normal form has a periodic orbit."""
        self._need_mu()
        return self.dlambda_dmu.real * (mu - self.value) / self.c1.real < 0

    def z_squared(self, mu: float) -> float:
        self._need_mu()
        value = -self.dlambda_dmu.real * (mu - self.value) / self.c1.real
        if value < 0:
            raise ValueError(f"mu = {mu}: no periodic orbit on this side of the Hopf point "
                             f"{self.parameter} = {self.value} ({self.criticality})")
        return value

    def predicted_amplitude(self, mu: float, component: int = 0) -> float:
        """Half peak-to-peak of x_component on the limit cycle at μ (leading order):
        2|q_k| sqrt(−α'(μ − μ0)/Re c1).  For odd systems this is also max |x_k|."""
        if not 0 <= component < len(self.q):
            raise ValueError(f"component must be in [0, {len(self.q) - 1}]; got {component}")
        return 2 * abs(self.q[component]) * math.sqrt(self.z_squared(mu))

    def predicted_period(self, mu: float) -> float:
        """T(μ) = 2π/(ξ + ω'(μ − μ0) + Im c1 |z|²) (leading order)."""
        frequency = self.omega + self.dlambda_dmu.imag * (mu - self.value) + self.c1.imag * self.z_squared(mu)
        return 2 * math.pi / frequency

    @property
    def period_slope(self) -> float:
        """dT/dμ at onset = −(2π/ξ²)(ω' − α' Im c1 / Re c1)."""
        self._need_mu()
        d = self.dlambda_dmu
        return -(2 * math.pi / self.omega ** 2) * (d.imag - d.real * self.c1.imag / self.c1.real)

    @property
    def amplitude_coefficient(self) -> np.ndarray:
        """A_k with amplitude_k ≈ A_k sqrt(|μ − μ0|) on the orbit's side."""
        self._need_mu()
        return 2 * np.abs(self.q) * math.sqrt(abs(self.dlambda_dmu.real / self.c1.real))


# ---------------------------------------------------------------------------------------
def _lags(system: DelaySystem) -> np.ndarray:
    return np.array((0.0,) + tuple(system.delays))


def _lagged(system: DelaySystem, vector: np.ndarray, lam: complex) -> np.ndarray:
    """Rows vector·e^{−λτ_j}: the function θ ↦ vector e^{λθ} at the lags."""
    return np.exp(-lam * _lags(system))[:, None] * np.asarray(vector, dtype=complex)[None, :]


def _delta_prime(system: DelaySystem, lam: complex) -> np.ndarray:
    matrix = np.eye(system.dimension, dtype=complex)
    for tau, a in zip(_lags(system), system.jacobians):
        matrix = matrix + tau * np.asarray(a, dtype=complex) * np.exp(-lam * tau)
    return matrix


def refine_hopf_root(system: DelaySystem, omega: float, *, tol: float = 1e-14,
                     max_iter: int = 50) -> complex:
    """Newton on det Δ(λ) from λ = iω; returns the critical root λ (Re λ ≈ 0 at a Hopf point)."""
    lam = 1j * float(omega)
    for _ in range(max_iter):
        det = np.linalg.det(system.characteristic_matrix(lam))
        if det == 0:
            return lam
        h = 1e-6 * (1 + abs(lam))
        slope = (np.linalg.det(system.characteristic_matrix(lam + h))
                 - np.linalg.det(system.characteristic_matrix(lam - h))) / (2 * h)
        step = det / slope
        lam = lam - step
        if abs(step) < tol * (1 + abs(lam)):
            return lam
    raise NumericalFailure(f"{system.name}: Newton for the Hopf root from ω = {omega} did not "
                           "converge (max_iter)")


def _fixed_component_null(matrix: np.ndarray, i: int) -> np.ndarray:
    n = matrix.shape[0]
    keep = [c for c in range(n) if c != i]
    v = np.zeros(n, dtype=complex)
    v[i] = 1.0
    if keep:
        x, *_ = np.linalg.lstsq(matrix[:, keep], -matrix[:, i], rcond=None)
        v[keep] = x
    return v


def _null_vectors(matrix: np.ndarray, route: str):
    if route == "svd":
        u, s, vh = np.linalg.svd(matrix)
        q = vh[-1].conj()
        p = u[:, -1]
        return q / np.linalg.norm(q), p, s[-1] / s[0]
    # bordered route: fix the largest component of each null vector, solve for the rest
    u, _, vh = np.linalg.svd(matrix)
    q = _fixed_component_null(matrix, int(np.argmax(np.abs(vh[-1]))))
    p = _fixed_component_null(matrix.conj().T, int(np.argmax(np.abs(u[:, -1]))))
    return q / np.linalg.norm(q), p, float("nan")


def _c1(system: DelaySystem, xi: float, route: str):
    lam = 1j * xi
    q, p, rel_sigma = _null_vectors(system.characteristic_matrix(lam), route)
    p = p / np.conj(p.conj() @ _delta_prime(system, lam) @ q)
    phi = _lagged(system, q, lam)
    phibar = phi.conj()
    if system.second is not None:
        b20 = np.asarray(system.second(phi, phi), dtype=complex)
        b11 = np.asarray(system.second(phi, phibar), dtype=complex)
        h20 = np.linalg.solve(system.characteristic_matrix(2 * lam), b20)
        h11 = np.linalg.solve(system.characteristic_matrix(0.0), b11)
        quadratic = (np.asarray(system.second(phibar, _lagged(system, h20, 2 * lam)), dtype=complex)
                     + 2 * np.asarray(system.second(phi, _lagged(system, h11, 0.0)), dtype=complex))
    else:
        quadratic = 0.0
    cubic = np.asarray(system.third(phi, phi, phibar), dtype=complex) if system.third is not None else 0.0
    c1 = 0.5 * (p.conj() @ (cubic + quadratic))
    return complex(c1), q, p, rel_sigma


def _dlambda_dmu(system_at, mu0, lam, q, p, system):
    """−p^H ∂_μΔ(λ) q by central differences of Δ(λ; μ) = λI − Σ_j A_j(μ) e^{−λτ_j(μ)}.

    Each system's characteristic matrix uses its own delays, so a bifurcation parameter that
    is a delay (or that delays depend on) is differentiated through e^{−λτ_j(μ)} too; only
    the structure (dimension, number of lags) must stay the same.
    """
    h = 1e-6 * (1 + abs(mu0))
    plus, minus = system_at(mu0 + h), system_at(mu0 - h)
    for other in (plus, minus):
        if len(other.delays) != len(system.delays) or other.dimension != system.dimension:
            raise ValueError(f"system_at: the system's structure changes with the parameter "
                             f"({len(system.delays)} lags at {mu0}, {len(other.delays)} nearby)")
    d_delta = (plus.characteristic_matrix(lam) - minus.characteristic_matrix(lam)) / (2 * h)
    return complex(-(p.conj() @ d_delta @ q))


def first_lyapunov(system: DelaySystem, omega: float, *, parameter: str | None = None,
                   value: float | None = None, system_at: Callable[[float], DelaySystem] | None = None,
                   dlambda_dmu: complex | None = None, bracket: Sequence[float] | None = None,
                   forms_error: float | None = None, refine: bool = True) -> HopfNormalForm:
    """First Lyapunov coefficient ℓ1 at a Hopf point (normalisation: module docstring).

    Parameters
    ----------
    system : DelaySystem
        At the Hopf parameter value, with ``jacobians`` and ``second``/``third`` (either may be
        None when that order vanishes).  Use :func:`numerical_multilinear` when a model has
        no symbolic forms.
    omega : float
        Hopf frequency ξ (refined by Newton on det Δ unless ``refine=False``).
    parameter, value : optional
        Name and value μ0 of the bifurcation parameter (for the predictions).
    system_at : callable, optional
        μ ↦ DelaySystem; gives dλ/dμ (finite differences of ∂Δ/∂μ) and the spread of ℓ1 over
        ``bracket``.
    dlambda_dmu : complex, optional
        dλ/dμ if known (overrides ``system_at`` for it).
    bracket : (float, float), optional
        Enclosure of the Hopf point; ℓ1 is recomputed at both ends (their Hopf frequency
        refined) and the spread widens the interval.
    forms_error : float, optional
        Relative error of ``second``/``third``, widening the interval by that fraction of
        the size of the terms.  Default: the forms' ``relative_error`` attribute (1e-6 for
        :func:`numerical_multilinear`), else 0 (exact forms).

    Raises
    ------
    NumericalFailure
        When Δ(iξ) is not singular (not a Hopf point: Re λ or the smallest singular value too
        large), or ℓ1 vanishes within its error (degenerate Hopf point: ``sign_certified`` is
        False then — no exception).
    """
    if system.jacobians is None:
        raise ValueError(f"{system.name}: jacobians are required for the normal form")
    if not (omega > 0 and math.isfinite(omega)):
        raise ValueError(f"omega must be a finite number > 0 (the Hopf frequency); got {omega}")
    if forms_error is None:
        forms_error = max(getattr(system.second, "relative_error", 0.0),
                          getattr(system.third, "relative_error", 0.0))
    if not (forms_error >= 0 and math.isfinite(forms_error)):
        raise ValueError(f"forms_error must be a finite number >= 0; got {forms_error}")
    lam = refine_hopf_root(system, omega) if refine else 1j * omega
    scale = max(1.0, max(np.abs(np.asarray(a)).max() for a in system.jacobians))
    if abs(lam.real) > 1e-6 * scale:
        raise NumericalFailure(f"{system.name}: the root near iω = {omega:.8g}i has Re λ = "
                               f"{lam.real:.3g}; the system is not at a Hopf point (pass the "
                               "system at the Hopf parameter value)")
    xi = abs(lam.imag)
    c1, q, p, rel_sigma = _c1(system, xi, "svd")
    c1_alt, *_ = _c1(system, xi, "bordered")
    ell = c1.real / xi
    route_err = abs(c1_alt.real - c1.real) / xi
    rounding = 1e3 * np.finfo(float).eps * (abs(c1) / xi + abs(ell))
    evidence = {"c1_alternative_route": c1_alt, "route_error": route_err, "root": lam,
                "relative_sigma_min": rel_sigma}
    if dlambda_dmu is None and system_at is not None and value is not None:
        dlambda_dmu = _dlambda_dmu(system_at, float(value), 1j * xi, q, p, system)
    spread = 0.0
    if bracket is not None:
        if system_at is None:
            raise ValueError("bracket needs system_at to evaluate the system at its ends")
        ends = []
        for end in bracket:
            other = system_at(float(end))
            root = refine_hopf_root(other, xi)
            c_end, *_ = _c1(other, abs(root.imag), "svd")
            ends.append(c_end.real / abs(root.imag))
        spread = max(abs(e - ell) for e in ends)
        evidence["lyapunov_at_bracket"] = tuple(ends)
    err = route_err + rounding + spread + forms_error * (abs(ell) + abs(c1) / xi)
    interval = (ell - err, ell + err)
    certified = interval[0] > 0 or interval[1] < 0
    return HopfNormalForm(omega=xi, q=q, p=p, c1=c1, lyapunov=ell, lyapunov_interval=interval,
                          sign_certified=bool(certified),
                          criticality="supercritical" if ell < 0 else "subcritical",
                          parameter=parameter, value=None if value is None else float(value),
                          dlambda_dmu=dlambda_dmu, residual=abs(lam.real), evidence=evidence)


def zero_eigenvalue_kind(system: DelaySystem, *, tol: float = 1e-8) -> str | None:
    """What a simple root ω = 0 of the linearisation does to a branch of equilibria.

    With Δ(0) = −Σ_j A_j singular, q, p its right and left null vectors normalised by
    p^H Δ'(0) q = 1 (Δ'(0) = I + Σ_j τ_j A_j), and φ ≡ q the constant eigenfunction, the
    centre-manifold equation is ż = μ-terms + a2 z² + a3 z³ with

        a2 = ½ p^H B(φ, φ),
        a3 = ⅙ p^H [C(φ, φ, φ) + 3 B(φ, h)]  where Δ(0) h = B(φ, φ)  (when a2 = 0).

    The equilibrium is a branch through the point (the linearisation is about it on both
    sides), so the point is no fold: ``"transcritical"`` when a2 ≠ 0, ``"pitchfork"`` when
    a2 = 0 and a3 ≠ 0, None when both vanish (to ``tol`` relative to the forms' size) or
    the system has no multilinear forms.

    Raises
    ------
    NumericalFailure
        When Δ(0) is not singular (the system is not at a zero eigenvalue).
    """
    if system.jacobians is None:
        raise ValueError(f"{system.name}: jacobians are required for the normal form")
    delta0 = system.characteristic_matrix(0.0)
    scale = max(1.0, float(np.abs(delta0).max()))
    u, sigma, vh = np.linalg.svd(delta0)
    if not sigma[-1] <= 1e-8 * scale:
        raise NumericalFailure(f"{system.name}: Δ(0) is not singular (smallest singular value "
                               f"{sigma[-1]:.3g}); not a zero-eigenvalue point")
    q = vh[-1].conj()
    p = u[:, -1]
    p = p / np.conj(p.conj() @ _delta_prime(system, 0.0) @ q)
    if system.second is None and system.third is None:
        return None
    phi = _lagged(system, q, 0.0)
    b_qq = np.asarray(system.second(phi, phi), dtype=complex) if system.second is not None else np.zeros(len(q))
    a2 = 0.5 * (p.conj() @ b_qq)
    size = max(1.0, float(np.abs(b_qq).max()), float(np.abs(p).max()))
    if abs(a2) > tol * size:
        return "transcritical"
    h, *_ = np.linalg.lstsq(delta0, b_qq, rcond=None)
    cubic = np.asarray(system.third(phi, phi, phi), dtype=complex) if system.third is not None else 0.0
    quadratic = 3 * np.asarray(system.second(phi, _lagged(system, h, 0.0)), dtype=complex) \
        if system.second is not None else 0.0
    a3 = (p.conj() @ (cubic + quadratic)) / 6
    if abs(a3) > tol * max(size, float(np.abs(cubic).max()) if np.ndim(cubic) else 1.0):
        return "pitchfork"
    return None


# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Multilinear:
    """Jacobians and the bilinear/trilinear forms of ``rhs`` at an equilibrium, by finite
    differences (Richardson-extrapolated central differences along directions, then
    polarisation); ``second``/``third`` take complex arguments of shape (k + 1, n)."""

    jacobians: tuple[np.ndarray, ...]
    second: Callable
    third: Callable
    step2: float
    step3: float


def numerical_multilinear(rhs: Callable, equilibrium: Sequence[float], delays: Sequence[float], *,
                          step1: float = 1e-6, step2: float = 1e-4, step3: float = 1e-3) -> Multilinear:
    """Derivatives of ``rhs(t, x, x_delayed)`` at the equilibrium by finite differences.

    Directional derivatives: D²f[w,w] from the 3-point second difference and D³f[w,w,w] from
    the 4-point third difference, each Richardson-extrapolated (steps h, h/2; error O(h⁴) plus
    rounding ~ eps/h^order); w is scaled to unit size first.  The symmetric forms follow by
    polarisation, B(u,v) = ¼[Q(u+v) − Q(u−v)], C(u,v,w) = (1/24) Σ_{s,r=±1} s r T(u + s v + r w),
    extended complex-multilinearly.  Steps are absolute (state units): they must be small
    against the scale on which rhs is nonlinear; with the defaults expect ~1e-8 relative
    accuracy of ℓ1 for the pendulum (3.6) near y*.
    """
    x0 = np.asarray(equilibrium, dtype=float)
    n, k = len(x0), len(delays)
    base = np.tile(x0, (k + 1, 1))

    def F(X):
        return np.asarray(rhs(0.0, X[0], X[1:]), dtype=float)

    f0 = F(base)
    jacobians = []
    for j in range(k + 1):
        a = np.zeros((n, n))
        for i in range(n):
            h = step1 * max(1.0, abs(x0[i]))
            e = np.zeros((k + 1, n))
            e[j, i] = h
            a[:, i] = (F(base + e) - F(base - e)) / (2 * h)
        jacobians.append(a)

    def Q(w):
        size = np.abs(w).max()
        if size == 0:
            return np.zeros(n)
        w = w / size
        def d2(h):
            return (F(base + h * w) - 2 * f0 + F(base - h * w)) / h ** 2
        return size ** 2 * (4 * d2(step2 / 2) - d2(step2)) / 3

    def T(w):
        size = np.abs(w).max()
        if size == 0:
            return np.zeros(n)
        w = w / size
        def d3(h):
            return (F(base + 2 * h * w) - 2 * F(base + h * w) + 2 * F(base - h * w)
                    - F(base - 2 * h * w)) / (2 * h ** 3)
        return size ** 3 * (4 * d3(step3 / 2) - d3(step3)) / 3

    def b_real(u, v):
        return 0.25 * (Q(u + v) - Q(u - v))

    def c_real(u, v, w):
        return sum(s * r * T(u + s * v + r * w) for s in (1, -1) for r in (1, -1)) / 24

    def parts(z):
        z = np.asarray(z, dtype=complex).reshape(k + 1, n)
        return [(1.0, z.real), (1j, z.imag)]

    def second(u, v):
        out = np.zeros(n, dtype=complex)
        for cu, ur in parts(u):
            for cv, vr in parts(v):
                if ur.any() and vr.any():
                    out += cu * cv * b_real(ur, vr)
        return out

    def third(u, v, w):
        out = np.zeros(n, dtype=complex)
        for cu, ur in parts(u):
            for cv, vr in parts(v):
                for cw, wr in parts(w):
                    if ur.any() and vr.any() and wr.any():
                        out += cu * cv * cw * c_real(ur, vr, wr)
        return out

    # a conservative relative error, picked up by first_lyapunov when forms_error is None
    second.relative_error = third.relative_error = 1e-6
    return Multilinear(tuple(jacobians), second, third, step2, step3)
