"""Airy determinant evaluation: derivatives, branches, scaling, mpmath (models/rods/evaluate.py)."""
import cmath
import math

import mpmath
import numpy as np
import pytest
from scipy.special import airy, airye

from continuation.errors import NumericalFailure
from models.rods import evaluate
from models.rods.evaluate import airy_determinant, airy_determinant_mp
from models.rods.gravi import RodGravi
from models.rods.pg import RodPG

POINTS = [0.86j, 0.3 + 0.9j, -0.5 + 0.3j, -3 + 2j, 2.5 - 1j]


@pytest.mark.parametrize("model", [RodGravi, RodPG])
@pytest.mark.parametrize("omega", POINTS)
def test_df_domega_against_finite_differences(model, omega):
    bound = model().characteristic().bind(ell_over_ell_c=0.85)
    h = 1e-5
    fd = (-bound.f(omega + 2 * h) + 8 * bound.f(omega + h) - 8 * bound.f(omega - h)
          + bound.f(omega - 2 * h)) / (12 * h)
    assert abs(bound.df(omega) - fd) < 1e-7 * max(1.0, abs(fd))


@pytest.mark.parametrize("model", [RodGravi, RodPG])
def test_parameter_derivatives_against_finite_differences(model):
    bound = model().characteristic().bind(ell_over_ell_c=0.85)
    for name in ("ell_over_ell_c", "tau_g"):
        exact = bound.equation.df_dparams[name](0.4 + 0.8j, *bound.args)
        p = bound.param(name)
        h = 1e-6 * p
        fd = (bound.with_param(name, p + h).f(0.4 + 0.8j)
              - bound.with_param(name, p - h).f(0.4 + 0.8j)) / (2 * h)
        assert abs(exact - fd) < 1e-6 * max(abs(fd), 1e-12 / h)


@pytest.mark.parametrize("omega", POINTS)
def test_double_agrees_with_mpmath(omega):
    bound = RodPG().characteristic().bind(ell_over_ell_c=0.85)
    with mpmath.workdps(30):   # f_mp raises its own precision by the measured cancellation
        ref, dref = complex(bound.f_mp(omega)), complex(bound.df_mp(omega))
    with mpmath.workdps(60):
        assert abs(complex(bound.f_mp(omega)) - ref) < 1e-25
    assert abs(bound.f(omega) - ref) < 1e-12 * max(1.0, abs(ref))
    assert abs(bound.df(omega) - dref) < 1e-11 * max(1.0, abs(dref))


def test_cube_root_branch_does_not_matter():
    a, b, c = 0.3 + 0.8j, -1.2 + 0.4j, 2.0 - 1.5j
    ref = airy_determinant(a, b, c)[0]
    with mpmath.workdps(30):
        for j in range(3):
            k = mpmath.root(mpmath.mpc(c / a), 3, j)       # the three cube roots
            p = mpmath.mpc(b / (2 * a))
            x1 = p * p / (k * k)
            x0 = x1 - k
            F = mpmath.pi * a * (p / k * (mpmath.airyai(x0) * mpmath.airybi(x1)
                                          - mpmath.airybi(x0) * mpmath.airyai(x1))
                                 + mpmath.airyai(x0) * mpmath.airybi(x1, 1)
                                 - mpmath.airybi(x0) * mpmath.airyai(x1, 1))
            assert abs(complex(F) - ref) < 1e-12 * abs(ref)


def test_large_arguments_stay_finite():
    # scipy's airy gives nan for Bi at z = 150, airye stays finite
    assert cmath.isnan(airy(150 + 0j)[2]) and cmath.isfinite(airye(150 + 0j)[2])
    # small ℓ: x ~ c²/(4y^{2/3}) is huge; F stays finite and agrees with mpmath
    bound = RodGravi().characteristic().bind(ell_over_ell_c=0.02)
    omega = 0.05 + 0.2j
    value = bound.f(omega)
    with mpmath.workdps(30):
        ref = complex(bound.f_mp(omega))
    assert cmath.isfinite(value) and abs(value - ref) < 1e-10 * abs(ref)


def test_overflow_raises_instead_of_inf():
    with pytest.raises(NumericalFailure, match="exceeds double precision"):
        airy_determinant(1.0, 3000.0, 1.0)


def test_cancellation_falls_back_to_mpmath(monkeypatch):
    calls = []
    original = evaluate._airy_determinant_mp_bits

    def spy(*args, **kwargs):
        calls.append(args)
        return original(*args, **kwargs)

    monkeypatch.setattr(evaluate, "_airy_determinant_mp_bits", spy)
    monkeypatch.setattr(evaluate, "CANCELLATION_TOL", 1e-30)   # force the fallback
    bound = RodGravi().characteristic().bind(ell_over_ell_c=0.85)
    evaluators = bound.equation.f.evaluators
    evaluators.cache_clear()
    value = bound.f(0.3 + 0.9j)
    assert calls
    monkeypatch.setattr(evaluate, "CANCELLATION_TOL", 1e-10)
    evaluators.cache_clear()
    n = len(calls)
    assert abs(value - bound.f(0.3 + 0.9j)) < 1e-13
    assert len(calls) == n      # the double route, not the remembered mpmath value


def test_pg_with_eta_zero_is_omega_times_gravi():
    omega = 0.3 + 0.8j
    pg = RodPG().characteristic().bind(ell_over_ell_c=0.8, eta=0.0)
    gravi = RodGravi().characteristic().bind(ell_over_ell_c=0.8)
    assert abs(pg.f(omega) - omega * gravi.f(omega)) < 1e-13


def test_microgravity_limit_is_quasi_polynomial_347():
    # q → 0, β = 0: the normalised determinant tends to a(ω); with τs = τ̄r its zeros are those
    # of (3.47): ω² + (τ̄r/τ̄m) ω + (η τ̄r²/(τ̄m τg)) e^{−ω}.
    eta, tau_rp, tau_mp, tau_g = 20.0, 720.0, 720.0, 3.5 * 3600
    for omega in (0.4 + 1.1j, -0.2 + 0.5j):
        a = omega + eta * tau_rp / tau_g * cmath.exp(-omega) / (tau_mp / tau_rp * omega + 1)
        F = airy_determinant(a, 0.0, 1e-10 * omega)[0]
        assert abs(F - a) < 1e-8 * abs(a)
        qp = omega ** 2 + tau_rp / tau_mp * omega + eta * tau_rp ** 2 / (tau_mp * tau_g) * \
            cmath.exp(-omega)
        assert abs(a * (tau_mp * omega + tau_rp) / tau_mp - qp) < 1e-13


def test_mp_evaluator_resolves_cancellation_at_low_working_precision():
    # at ω = −0.5 + 0.3i (rod-pg) the Ai/Bi products cancel by ~20 digits
    bound = RodPG().characteristic().bind(ell_over_ell_c=0.85)
    with mpmath.workdps(15):
        low = complex(bound.f_mp(-0.5 + 0.3j))
    with mpmath.workdps(80):
        high = complex(bound.f_mp(-0.5 + 0.3j))
    assert abs(low - high) < 1e-13 * abs(high)
    assert abs(bound.f(-0.5 + 0.3j) - high) < 1e-12 * abs(high)


def test_mp_evaluator_at_high_precision():
    with mpmath.workdps(50):
        F = airy_determinant_mp(mpmath.mpc(1), mpmath.mpc("0.3", "0.1"), mpmath.mpf(2))[0]
        F2 = airy_determinant_mp(mpmath.mpc(1), mpmath.mpc("0.3", "0.1"), mpmath.mpf(2))[0]
    assert F == F2 and abs(complex(F) - airy_determinant(1, 0.3 + 0.1j, 2)[0]) < 1e-13


def test_parameter_derivatives_match_differences_where_branch_zero_cancels():
    """Regression (rod-pg tracker crawled at 6e-8 steps): ∂F/∂(ℓ/ℓc) used the principal cube
    root without the cancellation check and was wrong by four orders of magnitude here."""
    from models.rods.pg import RodPG
    w, ell = -0.4542 + 0.3467j, 0.8442
    b = RodPG().characteristic().bind(ell_over_ell_c=ell)
    h = 1e-6
    numeric = (b.with_param("ell_over_ell_c", ell + h).f(w) - b.with_param("ell_over_ell_c", ell - h).f(w)) / (2 * h)
    assert abs(b.dp("ell_over_ell_c", w) - numeric) < 1e-7 * abs(numeric) + 1e-9


# -- the evaluators against the one symbolic source (models.rods.airy_reduction, checks) --------
def _symbolic_normalised_determinant():
    """F(a, b, k) = e^{p} (π/k) D from the sympy Airy reduction of a Θ'' + bΘ' + a k³(1 − s)Θ
    with Θ(0) = 0, aΘ'(1) + bΘ(1) = 0: D/W is the boundary value of the solution with
    Θ(0) = 0, Θ'(0) = 1 (W = k/π the Wronskian of e^{−ps}Ai, e^{−ps}Bi at s = 0), and
    e^{p} D/W is the normalised determinant of models/rods/evaluate.py."""
    import sympy as sp
    from models.rods.airy_reduction import reduce_to_airy
    a, b, k = sp.symbols("a b k")
    red = reduce_to_airy(a, b, a * k ** 3, (1, 0), (b, a), k=k)
    F = sp.exp(b / (2 * a)) * sp.pi / k * red.determinant
    primes = {"airyaiprime": lambda z: mpmath.airyai(z, derivative=1),
              "airybiprime": lambda z: mpmath.airybi(z, derivative=1)}
    return sp.lambdify((a, b, k), F, modules=[primes, "mpmath"])


def test_double_and_mpmath_determinants_equal_the_symbolic_one_at_random_points():
    F_sym = _symbolic_normalised_determinant()
    rng = np.random.default_rng(7)
    for _ in range(25):
        a, b, c = (complex(*rng.uniform(-2, 2, 2)) for _ in range(3))
        branch = int(rng.integers(3))
        with mpmath.workdps(150):   # the Airy products may cancel by ~50 digits on a branch
            k = mpmath.root(mpmath.mpc(c) / mpmath.mpc(a), 3, branch)   # any cube root
            ref = complex(F_sym(mpmath.mpc(a), mpmath.mpc(b), k))
        with mpmath.workdps(30):
            mp = complex(airy_determinant_mp(mpmath.mpc(a), mpmath.mpc(b), mpmath.mpc(c),
                                             derivatives=False)[0])
        F, *_, err = airy_determinant(a, b, c)
        assert abs(mp - ref) < 1e-25 * max(1.0, abs(ref))
        assert abs(F - ref) <= max(10 * err, 1e-13 * abs(ref))   # the double error estimate holds


@pytest.mark.parametrize("model", [RodGravi, RodPG])
def test_rod_characteristics_equal_the_symbolic_source_at_random_points(model):
    """Δ of rod-gravi and rod-pg = the symbolic determinant at the coefficients (a, b, c) of
    (3.33) / (3.59) as models/rods/checks.py derives them (physical q ℓ³/(EI), τs = τr),
    at random parameter values and frequencies."""
    import sympy as sp
    from models.rods import checks
    from models.rods import parameters as P
    F_sym = _symbolic_normalised_determinant()
    a_s, b_s, c_s = checks.pg_seed_coefficients()
    coefficients = sp.lambdify(
        (checks.omega, checks.eta, checks.tau_s, checks.tau_rp, checks.tau_g, checks.tau_mp,
         checks.beta, checks.ell, checks.r, checks.tau_r, checks.tau_m, checks.q, checks.EI),
        (a_s, b_s, c_s), modules="mpmath")
    rng = np.random.default_rng(11 if model is RodGravi else 13)
    for _ in range(8):
        values = {"ell_over_ell_c": rng.uniform(0.4, 1.0), "tau_g": rng.uniform(2, 40) * 3600,
                  "tau_r": rng.uniform(5, 20) * 60, "tau_m": rng.uniform(5, 20) * 60,
                  "beta": rng.uniform(0.5, 1.5)}
        if model is RodPG:
            values.update(tau_rp=rng.uniform(5, 20) * 60, tau_mp=rng.uniform(5, 20) * 60,
                          eta=rng.uniform(5, 30))
        fn = model().characteristic().bind(values)
        v = fn.values
        ell_c = P.critical_length(v["E"], v["r"], v["rho"], v["g"])
        q, EI = P.load_per_length(v["rho"], v["g"], v["r"]), v["E"] * P.second_moment(v["r"])
        omega = complex(rng.uniform(-0.5, 0.5), rng.uniform(0.3, 2.0))
        with mpmath.workdps(100):
            w = mpmath.mpc(omega)
            # rod-gravi is rod-pg with η = 0 divided by ω (see test_pg_with_eta_zero_...)
            eta = v.get("eta", 0.0)
            a, b, c = coefficients(w, eta, v["tau_r"], v.get("tau_rp", 1.0), v["tau_g"],
                                   v.get("tau_mp", 1.0), v["beta"], v["ell_over_ell_c"] * ell_c,
                                   v["r"], v["tau_r"], v["tau_m"], q, EI)
            ref = F_sym(a, b, mpmath.cbrt(c / a))
            if model is RodGravi:
                ref = ref / w
            ref = complex(ref)
        value, slope = fn.f_and_df(omega)
        assert abs(value - ref) < 1e-9 * max(abs(value), abs(slope) * (1 + abs(omega))), (v, omega)


def test_one_airy_evaluation_per_newton_step(monkeypatch):
    """f(ω) then df_domega(ω) (a Newton step) evaluate the Airy determinant once."""
    from continuation.roots.newton import newton
    fn = RodGravi().characteristic().bind(ell_over_ell_c=0.95)
    evaluators = fn.equation.f.evaluators
    evaluators.cache_clear()
    calls = []
    original = evaluators.coeff
    monkeypatch.setattr(evaluators, "coeff", lambda *a: calls.append(a) or original(*a))
    result = newton(fn.f, fn.df, 0.86j, tol=1e-13)
    assert result.converged
    assert len(calls) == result.iterations + 1
    assert fn.f_and_df(result.omega) == (fn.f(result.omega), fn.df(result.omega))


def test_boundary_bracket_from_the_series_at_large_airy_arguments():
    """Regression: at τg = 1 h, ℓ/ℓc = 0.3183, near the root ω ≈ 0.0486 + 0.370i, x1 ≈ 214 and
    pk Bi(x1) + Bi'(x1) cancels to O(1/ζ1); formed from the airye values it left F wrong by
    5e-9 of |F| (1e-13 in ω), double Newton stalled above the tracker's tolerance and every
    step went to 30-digit mpmath.  From the series F is good to the rounding of its inputs."""
    from continuation.roots.newton import newton
    fn = RodGravi().characteristic().bind(tau_g=3600.0, ell_over_ell_c=0.3183, tau_r=720.0,
                                          tau_m=720.0)
    result = newton(fn.f, fn.df, 0.0486038 + 0.369992j, tol=1e-13)
    assert result.status == "converged"
    for z in (result.omega, result.omega + 1e-9, 0.0486 + 0.37j):
        with mpmath.workdps(40):
            ref = complex(fn.f_mp(z))
        scale = abs(fn.df(z)) * (1 + abs(z))
        assert abs(fn.f(z) - ref) < 1e-14 * scale
    with mpmath.workdps(40):
        ref = complex(fn.f_mp(0.0486 + 0.37j))
    assert abs(fn.f(0.0486 + 0.37j) - ref) < 1e-10 * abs(ref)


# -- the working-precision evaluator in Arb balls (python-flint) against mpmath's ---------------
def _without_flint(monkeypatch):
    monkeypatch.setattr(evaluate, "_flint", lambda: None)


def test_ball_route_equals_the_mpmath_route_where_the_products_cancel(monkeypatch):
    """At τg = 1 h, ℓ/ℓc = 0.6 near ω = 0.25i the principal branch's Airy products are
    ~e^{20000} and the double estimate fails on every branch (the working-precision route
    is taken); the Arb route gives F and the partials to the working precision, as mpmath's."""
    pytest.importorskip("flint")
    fn = RodGravi().characteristic().bind(tau_g=3600.0, ell_over_ell_c=0.6)
    coeff_mp = fn.equation.f.evaluators.coeff_mp
    for omega in (0.25j, 0.0059 + 0.25j, 0.3594680549217858j, -0.42134130335583914j, 0.4 + 0.8j):
        for dps in (20, 40):
            with mpmath.workdps(dps):
                a, b, c, *_ = coeff_mp(mpmath.mpc(omega), *[mpmath.mpf(v) for v in fn.args])
                # the principal branch only where its products are moderate (near 0.25i they
                # are ~e^{20000}: thousands of guard bits on either route)
                for branch in ((None, 0) if abs(omega) > 0.5 else (None,)):
                    ball = evaluate._airy_determinant_mp_bits(a, b, c, branch=branch)[0]
                    with monkeypatch.context() as m:
                        _without_flint(m)
                        ref = evaluate._airy_determinant_mp_bits(a, b, c, branch=branch)[0]
                    for x, y in zip(ball, ref):
                        assert abs(x - y) <= mpmath.mpf(2) ** (8 - mpmath.mp.prec) * abs(y)


def test_ball_exponents_equal_the_mpmath_ones(monkeypatch):
    """The 40-digit exponents of the double route (e1 − m, e2 − m reduced mod 2π) from Arb
    and from mpmath agree to rounding, up to |ζ| ~ 1e4."""
    flint = pytest.importorskip("flint")
    rng = np.random.default_rng(3)
    for _ in range(40):
        x1 = complex(*rng.uniform(-500, 500, 2))
        x0 = x1 - complex(*rng.uniform(-3, 3, 2))
        ball = evaluate._exponents_acb(flint, x0, x1)
        with monkeypatch.context() as m:
            _without_flint(m)
            ref = evaluate._exponents_mp(x0, x1)
        assert abs(ball[0] - ref[0]) <= 4e-16 * abs(ref[0])
        assert abs(ball[1] - ref[1]) <= 1e-15 and abs(ball[2] - ref[2]) <= 1e-15


# -- the double route over arrays (models/rods/evaluate_many.py) --------------------------------
def _contour_points(fn, per_edge=60):
    from continuation.certificates.certify import notched_contour
    from continuation.roots.winding import partition
    return partition(notched_contour(fn.unstable_radius(), 0.25), per_edge)


@pytest.mark.parametrize("model, values", [
    (RodGravi, {"tau_g": 3600.0, "ell_over_ell_c": 0.6}),      # products ~e^{20000}, fallbacks
    (RodGravi, {"tau_g": 12000.0, "ell_over_ell_c": 0.97}),
    (RodGravi, {"tau_g": 90000.0, "ell_over_ell_c": 0.3}),
    (RodPG, {"ell_over_ell_c": 0.85}),
])
def test_array_route_equals_the_scalar_route_on_the_notched_contour(model, values):
    """log F and F'/F from one array call equal the scalar route's, point by point, on the
    contour of the certified count (double attempts, 40-digit exponents and working-precision
    fallbacks all taken somewhere at τg = 1 h), and both equal the working-precision value."""
    fn = model().characteristic().bind(values)
    ev = fn.equation.f.evaluators
    z = _contour_points(fn)
    logs, slopes = fn.equation.log_f.many(z, *fn.args)
    assert logs.shape == slopes.shape == z.shape
    ev.cache_clear()
    for w, log_F, dlog in zip(z.tolist(), logs.tolist(), slopes.tolist()):
        ref_log, ref_dlog = ev.log_f_and_dlog(w, *fn.args)
        assert abs(log_F.real - ref_log.real) < 1e-10 * max(1.0, abs(ref_log.real))
        assert abs(cmath.phase(cmath.exp(1j * (log_F.imag - ref_log.imag)))) < 1e-9
        assert abs(dlog - ref_dlog) < 1e-7 * abs(ref_dlog)
    with mpmath.workdps(30):
        for w, log_F in list(zip(z.tolist(), logs.tolist()))[::25]:
            exact = complex(mpmath.log(fn.f_mp(w)))
            assert abs(log_F.real - exact.real) < 1e-9 * max(1.0, abs(exact.real))
            assert abs(cmath.phase(cmath.exp(1j * (log_F.imag - exact.imag)))) < 1e-8


def _best_estimate(fn, w):
    """The smallest estimated relative error of F over the double attempts of the scalar
    route (every branch, double and 40-digit exponents) with the Airy values' own error
    counted as the array route counts it, at one ω."""
    a, b, c, *_ = fn.equation.f.evaluators.coeff(w, *fn.args)
    best = math.inf
    for exact, branch in evaluate._attempts(a, b, c):
        m, F, *_, err = evaluate.airy_determinant_scaled(a, b, c, branch=branch,
                                                         exact_exponents=exact,
                                                         value_ulps=evaluate.AIRY_ZETA_ULPS)
        if F != 0:
            best = min(best, err / abs(F))
    return best


@pytest.mark.parametrize("tolerance", [None, evaluate.CANCELLATION_TOL])
def test_array_route_sends_only_the_unresolved_points_to_working_precision(monkeypatch, tolerance):
    """At τg = 1 h, ℓ/ℓc = 0.6 some contour points fail the double attempts; exactly those
    whose every attempt estimates an error above the array route's tolerance (WINDING_TOL, or
    the scalar route's CANCELLATION_TOL when set to it) take the working-precision route,
    the others none."""
    if tolerance is not None:
        monkeypatch.setattr(evaluate, "WINDING_TOL", tolerance)
    fn = RodGravi().characteristic().bind(tau_g=3600.0, ell_over_ell_c=0.6)
    ev = fn.equation.f.evaluators
    z = _contour_points(fn)
    sent = []
    original = type(ev)._log_mp
    monkeypatch.setattr(type(ev), "_log_mp",
                        lambda self, w, p, *branch: sent.append(w) or original(self, w, p, *branch))
    ev.cache_clear()
    fn.equation.log_f.many(z, *fn.args)
    unresolved = [w for w in z.tolist() if _best_estimate(fn, w) > evaluate.WINDING_TOL]
    assert sorted(sent, key=lambda w: (w.real, w.imag)) == \
        sorted(unresolved, key=lambda w: (w.real, w.imag))
    assert sent


@pytest.mark.parametrize("values", [{"tau_g": 3600.0, "ell_over_ell_c": 0.6},
                                    {"tau_g": 3600.0, "ell_over_ell_c": 0.3}])
def test_array_route_in_double_where_the_scalar_route_is_stricter_is_accurate(values):
    """Points whose estimated error lies between CANCELLATION_TOL and WINDING_TOL (the array
    route takes them in double, the scalar route in working precision) exist on the
    contours at τg = 1 h (the notched one, and the proven notch's smaller one at ℓ/ℓc = 0.3),
    and there log F agrees with 30-digit mpmath to WINDING_TOL (modulus and phase) and
    F'/F to 1e-4 relative (what the sampled Lipschitz test uses, with a factor 4 margin)."""
    fn = RodGravi().characteristic().bind(values)
    z = np.concatenate([_contour_points(fn), 1j * np.linspace(0.011, 0.049, 40)])
    between = [w for w in z.tolist()
               if evaluate.CANCELLATION_TOL < _best_estimate(fn, w) <= evaluate.WINDING_TOL]
    assert len(between) >= 20
    sample = np.array(between[::max(1, len(between) // 25)])
    logs, slopes = fn.equation.log_f.many(sample, *fn.args)
    with mpmath.workdps(30):
        for w, log_F, dlog in zip(sample.tolist(), logs.tolist(), slopes.tolist()):
            F = fn.f_mp(w)
            exact, exact_dlog = complex(mpmath.log(F)), complex(fn.df_mp(w) / F)
            assert abs(log_F.real - exact.real) <= evaluate.WINDING_TOL
            assert abs(cmath.phase(cmath.exp(1j * (log_F.imag - exact.imag)))) <= evaluate.WINDING_TOL
            assert abs(dlog - exact_dlog) <= 1e-4 * abs(exact_dlog)


def test_array_route_counts_the_airy_values_own_error():
    """Regression: at τg = 1 h, ℓ/ℓc = 0.6, ω = 0.011i (on the proven notch's contour) cube-root
    branch 1 has products ~e^{1.7e7} that cancel to |F| ~ e^{-6}; scipy's scaled Bi there is
    off by ~3e-9 relative (AMOS's argument reduction, ~1.5e-16·|ζ|), which an estimate with
    AIRY_EPS per value put at 9e-7 relative: below WINDING_TOL, and log F came out as 1.7e7
    instead of −5.94.  With the values' error counted the branch is refused."""
    fn = RodGravi().characteristic().bind(tau_g=3600.0, ell_over_ell_c=0.6)
    w = 0.011j
    logs, _ = fn.equation.log_f.many(np.array([w]), *fn.args)
    with mpmath.workdps(30):
        exact = complex(mpmath.log(fn.f_mp(w)))
    assert abs(exact.real + 5.9434) < 1e-3
    assert abs(logs[0].real - exact.real) <= evaluate.WINDING_TOL
    assert abs(cmath.phase(cmath.exp(1j * (logs[0].imag - exact.imag)))) <= evaluate.WINDING_TOL


def test_winding_counts_do_not_depend_on_the_array_tolerance(monkeypatch):
    """The notched count at τg = 1 h, ℓ/ℓc = 0.6 with the array route at WINDING_TOL equals
    the count with every point above CANCELLATION_TOL taken in working precision."""
    from continuation.certificates.argument import log_route, winding_number
    from continuation.certificates.certify import notched_contour
    fn = RodGravi().characteristic().bind(tau_g=3600.0, ell_over_ell_c=0.6)
    contour = notched_contour(fn.unstable_radius(), 0.25)
    ev = fn.equation.f.evaluators
    ev.cache_clear()
    loose = winding_number(None, contour, **log_route(fn))
    monkeypatch.setattr(evaluate, "WINDING_TOL", evaluate.CANCELLATION_TOL)
    ev.cache_clear()
    strict = winding_number(None, contour, **log_route(fn))
    assert loose.count == strict.count
    assert abs(loose.raw - strict.raw) < 1e-9


def test_array_route_refuses_where_the_scalar_route_does():
    """At the essential singularity ω = 0 (and next to it, where e^{1/ω} overflows) there is
    no value: the array call raises as the scalar one does, and a winding through the array
    route reports NumericalFailure naming the point, not a count."""
    from continuation.certificates.argument import log_route, winding_number
    fn = RodGravi().characteristic().bind(ell_over_ell_c=0.95)
    ev = fn.equation.f.evaluators
    for bad in (0j, 1e-300j):
        with pytest.raises(ArithmeticError):
            ev.log_f_and_dlog(bad, *fn.args)
        with pytest.raises(ArithmeticError):
            fn.equation.log_f.many(np.array([0.5j, bad]), *fn.args)
    route = log_route(fn)
    assert "log_f_and_dlog" in route
    through_zero = np.array([0j, 0.1 - 0.1j, 0.1 + 0.1j, 0j])
    with pytest.raises(NumericalFailure, match="cannot be evaluated"):
        winding_number(None, through_zero, initial_points=2, **route)


def test_log_in_balls_equals_the_mpmath_log(monkeypatch):
    """log F and F'/F of the working-precision fallback, in Arb balls and in mpmath, at
    points of the notched contour at τg = 1 h where the double route fails."""
    flint = pytest.importorskip("flint")
    fn = RodGravi().characteristic().bind(tau_g=3600.0, ell_over_ell_c=0.97)
    ev = fn.equation.f.evaluators
    for omega in (0.26j, 0.05 + 0.25j, 0.25 + 0.1j, 0.25 - 0.2j, 0.31j, -0.45j):
        ball = ev._log_ball(flint, omega, fn.args)
        with monkeypatch.context() as m:
            _without_flint(m)
            ev.cache_clear()
            ref = ev._log_mp(omega, fn.args)
        assert abs(ball[0] - ref[0]) <= 1e-15 * max(1.0, abs(ref[0]))
        assert abs(ball[1] - ref[1]) <= 1e-14 * abs(ref[1])


def test_exponents_of_non_finite_arguments_are_nan_not_an_exception():
    """Regression: in the sweep over τg = 10-50 h, ℓ/ℓc = 0.8-0.97 (tests/test_atlas_rods.py)
    a Newton iterate of the box search reached a NaN Airy argument; the 40-digit exponents
    in Arb raised ValueError (NaN to integer) where mpmath's gave NaN, which the
    cancellation test rejects, so the sweep point failed instead of going on."""
    pytest.importorskip("flint")
    m, t1, t2 = evaluate._exponents_mp(complex("nan+nanj"), 1.0 + 2.0j)
    assert math.isnan(m) or cmath.isnan(t1) or cmath.isnan(t2)


def test_overflowing_exponents_are_a_numerical_failure():
    """Regression: at τg = 50021 s, ℓ/ℓc = 0.7584 the box search's Newton iterate from 1.65i
    reached Re ω ≈ −300, where b ~ 1e130 and the Airy exponents overflow; cmath.exp of an
    infinite phase raised ValueError (math domain error: the sweep's row failed as if the
    input were bad).  It is a NumericalFailure, on the scalar and on the array route."""
    with pytest.raises(NumericalFailure, match="exponents overflow"):
        evaluate.airy_determinant_scaled(1.0, -2.100915412686228e+129 - 2.6184434764894374e+130j,
                                         3.419008965046315, branch=1, exact_exponents=False)
    fn = RodGravi().characteristic().bind(tau_g=50021.05263157895,
                                          ell_over_ell_c=0.7584210526315789)
    far = -300.0 + 1.0j
    with pytest.raises(NumericalFailure):
        fn.f(far)
    with pytest.raises(NumericalFailure):
        fn.equation.log_f.many(np.array([0.5j, far]), *fn.args)


def test_log_in_balls_on_the_branch_the_double_exponents_choose():
    """The working-precision log F and F'/F on the cube-root branch that the array route's
    double exponents put first (what it passes on) equal those on the branch chosen in
    ``acb``, at points of the contours at τg = 1 h where the double route fails."""
    from models.rods.evaluate_many import branch_order
    flint = pytest.importorskip("flint")
    fn = RodGravi().characteristic().bind(tau_g=3600.0, ell_over_ell_c=0.6)
    ev = fn.equation.f.evaluators
    points = np.array([0.26j, 0.05 + 0.25j, 0.25 + 0.1j, 0.031j, 0.012j, -0.45j])
    order = branch_order(*ev._coefficients_many(points, fn.args)[:3])
    for omega, branch in zip(points.tolist(), order[0].tolist()):
        ref = ev._log_ball(flint, omega, fn.args)
        value = ev._log_ball(flint, omega, fn.args, branch)
        assert abs(cmath.exp(value[0] - ref[0]) - 1) <= 1e-15
        assert abs(value[1] - ref[1]) <= 1e-14 * abs(ref[1])


def test_working_precision_branch_chosen_in_double_gives_the_same_values():
    """The mpmath evaluator's branch, chosen from the coefficients in double, gives F and
    F' equal (to the working precision) to the branch chosen in balls, at points of the
    notch at τg = 1 h, on the real axis and far out."""
    from models.rods import gravi
    fn = RodGravi().characteristic().bind(tau_g=3600.0, ell_over_ell_c=0.6)
    ev = fn.equation.f.evaluators
    with mpmath.workdps(30):
        params = [mpmath.mpf(v) for v in fn.args]
        for omega in (0.26j, 0.05 + 0.25j, 0.12 + 0.06j, mpmath.mpf(-0.45), 0.3 + 2.5j):
            a, b, c, da, db, dc = gravi.coefficients_mp(mpmath.mpmathify(omega), *params)
            branch = evaluate._least_cancelling_branch_double(a, b, c)
            assert branch in (0, 1, 2)
            chosen = evaluate.airy_determinant_mp(a, b, c, branch=branch)
            balls = evaluate.airy_determinant_mp(a, b, c, branch=None)
            for x, y in zip(chosen, balls):
                assert abs(x - y) <= mpmath.mpf(10) ** -27 * abs(y)
    assert evaluate._least_cancelling_branch_double(mpmath.mpf(1), mpmath.mpf("1e400"), 1) is None


@pytest.mark.parametrize("values", [{"tau_g": 3600.0, "ell_over_ell_c": 0.6},
                                    {"tau_g": 12884.0, "ell_over_ell_c": 0.9},
                                    {"tau_g": 100000.0, "ell_over_ell_c": 0.5}])
def test_array_double_route_equals_the_scalar_route(values):
    """(F, F') from ``f.many`` on an array equal the scalar ``f_and_df`` point by point (in
    the notch at τg = 1 h many points take the 40-digit exponents or the working precision):
    to 1e-9 of the Newton scale max(|F|, |F'|(1 + |ω|)) that both routes' tolerance refers
    to, and equal to the working-precision value to that scale too."""
    fn = RodGravi().characteristic().bind(values)
    ev = fn.equation.f.evaluators
    rng = np.random.default_rng(3)
    z = np.concatenate([0.25 * rng.random(120) + 1j * (0.05 + 0.2 * rng.random(120)),
                        rng.random(60) * 1.2 - 0.6 + 1j * (0.3 + 2.7 * rng.random(60))])
    F, dF = fn.equation.f.many(z, *fn.args)
    for w, value, slope in zip(z.tolist(), F.tolist(), dF.tolist()):
        ev._last = (None, None)
        ref, ref_slope = ev.f_and_df(w, *fn.args)
        scale = max(abs(ref), abs(ref_slope) * (1 + abs(w)))
        assert abs(value - ref) <= 1e-9 * scale
    with mpmath.workdps(30):
        for w, value in list(zip(z.tolist(), F.tolist()))[::9]:
            exact = complex(fn.f_mp(w))
            ev._last = (None, None)
            scale = max(abs(exact), abs(ev.f_and_df(w, *fn.args)[1]) * (1 + abs(w)))
            assert abs(value - exact) <= 1e-9 * scale


def test_bracket_series_on_arrays_equals_the_scalar_series():
    """The cancelling boundary bracket from its asymptotic series, on arrays, equals the
    scalar route's element by element (to 1e-15), for pk = ±√x1 and |ζ1| from 40 to 1e6,
    and is flagged unsummed exactly where the scalar series gives up."""
    from models.rods.evaluate_many import _bracket_series
    rng = np.random.default_rng(5)
    x1, zeta1, pk = [], [], []
    while len(x1) < 400:
        r, th = 10 ** rng.uniform(1.1, 4.0), rng.uniform(-0.9, 0.9)
        x = r * cmath.exp(1j * th)
        zeta = 2 / 3 * x * cmath.sqrt(x)
        if zeta.real < 20 or abs(zeta) < evaluate.BRACKET_SERIES_ZETA:
            continue
        x1.append(x)
        zeta1.append(zeta)
        pk.append(cmath.sqrt(x) * (1 if len(x1) % 2 else -1) * (1 + 1e-9))
    minus, bracket, summed = _bracket_series(np.array(x1), np.array(zeta1), np.array(pk))
    for i, (x, zeta, p) in enumerate(zip(x1, zeta1, pk)):
        ref = evaluate._bracket_series(x, zeta, p)
        assert summed[i] == (ref is not None)
        if ref is not None:
            value = ref[0] if ref[0] is not None else ref[1]
            assert bool(minus[i]) == (ref[0] is not None)
            assert abs(bracket[i] - value) <= 1e-15 * abs(value)
