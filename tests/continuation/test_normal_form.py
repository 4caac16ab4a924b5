"""First Lyapunov coefficient at Hopf points of delay systems.

Second routes: the radial normal form (exact orbit r = sqrt(μ)); the Guckenheimer–Holmes
formula for planar ODEs; Wright's equation y' = −α y(t−1)(1 + y(t)), whose Hopf orbit has
the classical amplitude sqrt(40(α − π/2)/(3π − 2)); finite-difference multilinear forms
against hand-written ones; the pendulum (3.6) is supercritical in y (Corollary B.2.15).
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from continuation.equation.delay_system import DelaySystem
from continuation.errors import NumericalFailure
from continuation.normal_form import first_lyapunov, numerical_multilinear

TAU1, TAU2, BETA = 1.0, 0.01, 0.8


def radial(mu, sign=-1.0):
    """ẋ = μx − y + s·x(x²+y²), ẏ = x + μy + s·y(x²+y²) (no delay: A_1 = 0)."""
    def rhs(t, x, xd):
        r2 = x[0] ** 2 + x[1] ** 2
        return np.array([mu * x[0] - x[1] + sign * x[0] * r2, x[0] + mu * x[1] + sign * x[1] * r2])

    def third(u, v, w):
        u, v, w = u[0], v[0], w[0]
        return 2 * sign * (u * (v @ w) + v * (u @ w) + w * (u @ v))
    return DelaySystem("radial", ("x", "y"), (1.0,), rhs, np.zeros(2),
                       jacobians=(np.array([[mu, -1.0], [1.0, mu]]), np.zeros((2, 2))),
                       second=None, third=third)


def pendulum(y):
    """(3.6) dimensionless, x1 = θ, x2 = θ̇, time unit τ_r, delay 1:
    θ̈ = −τ1 θ̇ − [y θ̇² sin θ + β τ2 sin θ(t−1)]/(1 − y cos θ); third-order terms by hand."""
    bt = BETA * TAU2

    def rhs(t, x, xd):
        th, om = x
        return np.array([om, -TAU1 * om - (y * om ** 2 * math.sin(th) + bt * math.sin(xd[0][0]))
                         / (1 - y * math.cos(th))])

    def third(u, v, w):
        (u1, u2), ud = u[0], u[1][0]
        (v1, v2), vd = v[0], v[1][0]
        (w1, w2), wd = w[0], w[1][0]
        # cubic part of the θ̈ equation: −[y θ θ̇²/(1−y) − βτ2 d³/(6(1−y)) − βτ2 y d θ²/(2(1−y)²)]
        g = (y / (1 - y) * 2 * (u1 * v2 * w2 + v1 * u2 * w2 + w1 * u2 * v2)
             - bt / (6 * (1 - y)) * 6 * ud * vd * wd
             - bt * y / (2 * (1 - y) ** 2) * 2 * (ud * v1 * w1 + vd * u1 * w1 + wd * u1 * v1))
        return np.array([0.0, -g])
    return DelaySystem("pendulum (3.6)", ("theta", "theta_dot"), (1.0,), rhs, np.zeros(2),
                       jacobians=(np.array([[0.0, 1.0], [0.0, -TAU1]]),
                                  np.array([[0.0, 0.0], [-bt / (1 - y), 0.0]])),
                       second=lambda u, v: np.zeros(2, dtype=complex), third=third)


def pendulum_hopf():
    xi = brentq(lambda x: x - TAU1 / math.tan(x), 1e-9, math.pi / 2 - 1e-12, xtol=1e-16)
    return 1 - BETA * TAU2 / TAU1 * math.sin(xi) / xi, xi


def test_radial_normal_form_super_and_subcritical():
    for sign, kind in ((-1.0, "supercritical"), (1.0, "subcritical")):
        nf = first_lyapunov(radial(0.0, sign), 1.0, parameter="mu", value=0.0,
                            system_at=lambda m: radial(m, sign))
        assert nf.criticality == kind and nf.sign_certified
        assert abs(nf.lyapunov - 2 * sign) < 1e-12           # documented normalisation q^H q = 1
        assert abs(nf.omega * nf.lyapunov / 2 - sign) < 1e-12  # Guckenheimer–Holmes a = ±1
        assert abs(nf.dlambda_dmu - 1.0) < 1e-8
    nf = first_lyapunov(radial(0.0), 1.0, parameter="mu", value=0.0, system_at=radial)
    for mu in (1e-4, 1e-2):   # exact orbit: r = sqrt(μ), period 2π
        assert abs(nf.predicted_amplitude(mu) - math.sqrt(mu)) < 1e-10
        assert abs(nf.predicted_period(mu) - 2 * math.pi) < 1e-10
    assert abs(nf.period_slope) < 1e-10
    with pytest.raises(ValueError, match="no periodic orbit"):
        nf.predicted_amplitude(-1e-3)


def test_guckenheimer_holmes_formula_with_quadratic_terms():
    fc = dict(xx=0.3, xy=0.7, yy=-0.2, xxx=0.1, xyy=-0.4)
    gc = dict(xx=-0.5, xy=0.2, yy=0.6, xxy=0.3, yyy=-0.25)

    def rhs(t, x, xd):
        X, Y = x
        f = fc["xx"] * X * X + fc["xy"] * X * Y + fc["yy"] * Y * Y + fc["xxx"] * X ** 3 + fc["xyy"] * X * Y * Y
        g = gc["xx"] * X * X + gc["xy"] * X * Y + gc["yy"] * Y * Y + gc["xxy"] * X * X * Y + gc["yyy"] * Y ** 3
        return np.array([-Y + f, X + g])
    forms = numerical_multilinear(rhs, np.zeros(2), (1.0,))
    system = DelaySystem("gh", ("x", "y"), (1.0,), rhs, np.zeros(2), jacobians=forms.jacobians,
                         second=forms.second, third=forms.third)
    nf = first_lyapunov(system, 1.0)
    f_xx, f_xy, f_yy = 2 * fc["xx"], fc["xy"], 2 * fc["yy"]
    g_xx, g_xy, g_yy = 2 * gc["xx"], gc["xy"], 2 * gc["yy"]
    f_xxx, f_xyy, g_xxy, g_yyy = 6 * fc["xxx"], 2 * fc["xyy"], 2 * gc["xxy"], 6 * gc["yyy"]
    a = ((f_xxx + f_xyy + g_xxy + g_yyy) / 16
         + (f_xy * (f_xx + f_yy) - g_xy * (g_xx + g_yy) - f_xx * g_xx + f_yy * g_yy) / 16)
    assert abs(nf.omega * nf.lyapunov / 2 - a) < 1e-6 * max(1, abs(a))


def wright(alpha):
    return DelaySystem("wright", ("y",), (1.0,), lambda t, x, xd: np.array([-alpha * xd[0][0] * (1 + x[0])]),
                       np.zeros(1), jacobians=(np.zeros((1, 1)), np.array([[-alpha]])),
                       second=lambda u, v: np.array([-alpha * (u[0][0] * v[1][0] + u[1][0] * v[0][0])]),
                       third=None)


def test_wright_equation_amplitude():
    alpha0 = math.pi / 2
    nf = first_lyapunov(wright(alpha0), math.pi / 2, parameter="alpha", value=alpha0, system_at=wright)
    assert nf.criticality == "supercritical" and nf.sign_certified
    for d in (1e-4, 1e-2):
        assert abs(nf.predicted_amplitude(alpha0 + d) / math.sqrt(40 * d / (3 * math.pi - 2)) - 1) < 1e-8
    # transversality from the scalar equation λ + α e^{−λ} = 0: dλ/dα = −e^{−λ}/(1 − α e^{−λ})
    lam = 1j * math.pi / 2
    assert abs(nf.dlambda_dmu - (-np.exp(-lam) / (1 - alpha0 * np.exp(-lam)))) < 1e-7


def test_pendulum_supercritical_in_y():
    y_star, xi = pendulum_hopf()
    nf = first_lyapunov(pendulum(y_star), xi, parameter="y", value=y_star, system_at=pendulum,
                        bracket=(y_star - 1e-12, y_star + 1e-12))
    assert nf.criticality == "supercritical"          # Corollary B.2.15
    low, high = nf.lyapunov_interval
    assert high < 0 and nf.sign_certified
    assert abs(nf.omega - xi) < 1e-12
    # transversality from (3.11): dω/dy = −Δ_y/Δ_ω with Δ = (1−y)(ω²+τ1ω)e^ω + βτ2
    w = 1j * xi
    d_y = -(w * w + TAU1 * w) * np.exp(w)
    d_w = (1 - y_star) * (2 * w + TAU1 + w * w + TAU1 * w) * np.exp(w)
    assert abs(nf.dlambda_dmu - (-d_y / d_w)) < 1e-6 * abs(d_y / d_w)
    assert nf.dlambda_dmu.real > 0 and nf.orbit_exists(y_star + 5e-4)
    # finite-difference forms give the same ℓ1
    forms = numerical_multilinear(pendulum(y_star).rhs, np.zeros(2), (1.0,))
    numeric = DelaySystem("fd", ("theta", "theta_dot"), (1.0,), pendulum(y_star).rhs, np.zeros(2),
                          jacobians=forms.jacobians, second=forms.second, third=forms.third)
    assert abs(first_lyapunov(numeric, xi).lyapunov / nf.lyapunov - 1) < 1e-6
    amplitude = nf.predicted_amplitude(y_star + 5e-4)
    assert 0 < amplitude < 0.2 and abs(nf.predicted_period(y_star + 5e-4) - 2 * math.pi / xi) < 1e-3


def test_not_a_hopf_point_and_bad_input():
    y_star, xi = pendulum_hopf()
    with pytest.raises(NumericalFailure, match="not at a Hopf point"):
        first_lyapunov(pendulum(y_star - 0.01), xi)
    with pytest.raises(ValueError, match="omega"):
        first_lyapunov(pendulum(y_star), -1.0)
    nf = first_lyapunov(pendulum(y_star), xi)
    with pytest.raises(ValueError, match="value"):
        nf.predicted_amplitude(0.999)
