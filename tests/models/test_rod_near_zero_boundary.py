"""The near-zero family's stability boundary τg_nz(ℓ/ℓc): Hopf curves of the family's top
members, traced by the engine's pseudo-arclength tracer, confirmed by complex shooting of
the boundary problem (3.33) / (3.58) (no Airy function involved) and by the planar time
stepper of (3.22)."""
import functools
import math

import numpy as np
import pytest

from continuation.dde.limit_cycle import growth_rate
from continuation.roots.newton import newton
from continuation.roots.shooting import confirm_root, shooting_characteristic
from models.rods import gravi, pg
from models.rods.gravi import RodGravi
from models.rods.near_zero import envelope, near_zero_boundary
from models.rods.pg import RodPG

HOUR = 3600.0
TAU_R = 720.0


def _shooting(bound, coefficients):
    def coeff(w):
        return coefficients(w, *bound.args)[:3]
    return shooting_characteristic(coeff, lambda w: (1.0, 0.0),
                                   lambda w: (coeff(w)[1], coeff(w)[0]))


@functools.lru_cache(maxsize=None)
def _gravi_curves():
    return tuple(near_zero_boundary(RodGravi().characteristic(), ("ell_over_ell_c", 0.3, 0.97),
                                    ("tau_g", 1.0 * HOUR, 12.0 * HOUR), scan=5))


def _point_at(curves, ell):
    """(τg, ξ) of the envelope's curve at ℓ/ℓc = ell (linear interpolation, then re-solved)."""
    best = None
    for c in curves:
        order = np.argsort(c.x)
        if c.x[order][0] <= ell <= c.x[order][-1]:
            tau = float(np.interp(ell, c.x[order], c.y[order]))
            xi = float(np.interp(ell, c.x[order], c.xi[order]))
            if best is None or tau > best[0]:
                best = (tau, xi)
    return best


def _hopf_at(ell, tau0, xi0):
    """Solve F(iξ; ℓ, τg) = 0 for (ξ, τg) at fixed ℓ by Newton on (Re F, Im F) (the point of
    the curve at ℓ exactly)."""
    eq = RodGravi().characteristic()
    xi, tau = xi0, tau0
    for _ in range(30):
        fn = eq.bind(ell_over_ell_c=ell, tau_g=tau)
        F = fn.f(1j * xi)
        J = np.array([[(1j * fn.df(1j * xi)).real, fn.dp("tau_g", 1j * xi).real],
                      [(1j * fn.df(1j * xi)).imag, fn.dp("tau_g", 1j * xi).imag]])
        d = np.linalg.solve(J, [-F.real, -F.imag])
        xi, tau = xi + d[0], tau + d[1]
        if abs(d[0]) < 1e-14 and abs(d[1]) < 1e-9 * tau:
            return tau, xi
    raise AssertionError("Newton on the Hopf condition did not converge")


def test_the_family_window_is_searched_in_double_precision(monkeypatch):
    """The boundary's box searches skip the mpmath confirmation of each zero (it was 90-95 %
    of the cost; in the window it moved no zero by more than 1e-14): no mpmath Newton runs
    while a piece of the curve is traced."""
    import continuation.roots.box as box
    calls = []
    original = box.newton_mp
    monkeypatch.setattr(box, "newton_mp", lambda *a, **k: calls.append(a) or original(*a, **k))
    near_zero_boundary(RodGravi().characteristic(), ("ell_over_ell_c", 0.55, 0.65),
                       ("tau_g", 2.5 * HOUR, 5.0 * HOUR), scan=3, checks=1)
    assert calls == []


def test_gravi_boundary_near_ell_0_6_and_shooting():
    """A short piece of the curve (ℓ/ℓc 0.55-0.65, fast): τg_nz(0.6) measured 3.87 h, ξ = 0.332;
    the shooting function of (3.33) vanishes at iξ there."""
    curves = near_zero_boundary(RodGravi().characteristic(), ("ell_over_ell_c", 0.55, 0.65),
                                ("tau_g", 2.5 * HOUR, 5.0 * HOUR), scan=3, checks=1)
    tau, xi = _hopf_at(0.6, *_point_at(curves, 0.6))
    assert tau / HOUR == pytest.approx(3.8736, abs=1e-3) and xi == pytest.approx(0.3323, abs=1e-3)
    here = RodGravi().characteristic().bind(ell_over_ell_c=0.6, tau_g=tau)
    confirm_root(_shooting(here, gravi.coefficients), 1j * xi, rtol=1e-8)


def test_gravi_boundary_is_traced_across_the_lengths():
    curves = _gravi_curves()
    assert curves and all("box" in c.status for c in curves)
    xs = np.linspace(0.3, 0.97, 8)
    env = envelope(curves, xs) / HOUR
    assert np.all(np.isfinite(env)) and np.all(np.diff(env) > 0)   # longer shoots: larger τg_nz
    # measured: 1.33 h at ℓ = 0.3 ℓc, 8.27 h at 0.97 ℓc; ℓ = 0.5 within the bisection of the
    # family test (2.5 h unstable, 3.5 h stable)
    assert env[0] == pytest.approx(1.332, abs=0.01) and env[-1] == pytest.approx(8.268, abs=0.02)
    tau_half = envelope(curves, np.array([0.5]))[0] / HOUR
    assert 2.5 < tau_half < 3.5


@pytest.mark.parametrize("ell", [0.4, 0.6, 0.9])
def test_gravi_boundary_confirmed_by_shooting_on_both_sides(ell):
    """The shooting root of (3.33) started at iξ of the traced curve lies within 1e-6 of iξ
    (measured 2.2-2.6e-14 at ℓ/ℓc = 0.4, 0.6, 0.9), and so on the imaginary axis."""
    tau, xi = _hopf_at(ell, *_point_at(_gravi_curves(), ell))
    eq = RodGravi().characteristic()
    here = eq.bind(ell_over_ell_c=ell, tau_g=tau)
    root = _shooting(here, gravi.coefficients).refine_root(1j * xi)
    assert abs(root - 1j * xi) <= 1e-6 and abs(root.real) <= 1e-6
    # 10 % below τg_nz the member is unstable, 10 % above stable; shooting finds the same root
    for factor, sign in ((0.9, 1), (1.1, -1)):
        side = eq.bind(ell_over_ell_c=ell, tau_g=factor * tau)
        root = newton(side.f, side.df, 1j * xi).omega
        assert sign * root.real > 1e-4 and abs(root.imag - xi) < 0.05
        confirm_root(_shooting(side, gravi.coefficients), root, rtol=1e-8)


def test_pg_boundary_lies_above_the_microgravity_growth_time():
    """rod-pg: the family accumulates at the zero s of a(ω̂) (Re s = 0 at τg* ≈ 3.52 h); its
    members right of s are unstable a little longer, up to τg_nz ≈ 3.8-4.4 h."""
    curves = near_zero_boundary(RodPG().characteristic(), ("ell_over_ell_c", 0.3, 0.97),
                                ("tau_g", 3.6 * HOUR, 6.0 * HOUR), scan=4)
    assert curves
    c = curves[0]
    assert np.all(c.y > 3.52 * HOUR) and np.all(c.y < 5.0 * HOUR)
    k = len(c) // 2
    here = RodPG().characteristic().bind(ell_over_ell_c=float(c.x[k]), tau_g=float(c.y[k]))
    confirm_root(_shooting(here, pg.coefficients), 1j * float(c.xi[k]), rtol=1e-8)
    s = max((z for z in here.singular_points() if z.imag > 0.05), key=lambda z: z.real)
    assert s.real < 0 and 0.01 < abs(1j * c.xi[k] - s) < 0.06


def _member_mode(ell, tau_g, omega, n_nodes):
    """The planar rod's linear mode of the family member ω (Airy route): the quasi-static
    shape θ = A κ (A = dθ/dκ at the straight rod, by differences of the shape solver) makes
    each eigenvector K of A (eigenvalue λ) a mode κ = K e^{ω t̂}, w_g = W e^{ω t̂} of (3.22)
    with ω(ω + τ1) e^{ω} + β μ τ2 λ = 0 and W = τ1 e^{−ω} λ K/(ω + τ1): the eigenvector
    whose root lies nearest ω.  Returns (system, A, root of the discretised rod, K, W)."""
    import cmath
    from models.rods import parameters as P
    from models.rods.simulate_planar import planar_rod_system
    system, rod = planar_rod_system(ell, n_nodes=n_nodes, tau_g=tau_g)
    groups = P.dimensionless_groups(ell * RodGravi().ell_c, tau_g, TAU_R, P.TAU_M.default,
                                    P.RADIUS.default, P.YOUNG.default, P.DENSITY.default,
                                    P.GRAVITY.default)
    tau1 = groups["tau1"]
    gain = P.BETA.default * groups["mu"] * groups["tau2"] / tau1
    eps = 1e-8
    A = np.column_stack([rod.solve(eps * e) / eps for e in np.eye(n_nodes)])
    lam, vectors = np.linalg.eig(A)
    best = None
    for j in range(n_nodes):
        result = newton(lambda z: z * (z + tau1) * cmath.exp(z) + gain * tau1 * lam[j],
                        lambda z: (2 * z + tau1 + z * (z + tau1)) * cmath.exp(z), omega)
        if result.status != "converged":
            continue
        if best is None or abs(result.omega - omega) < abs(best[0] - omega):
            best = (result.omega, j)
    root, j = best
    K = vectors[:, j]
    return system, A, root, K, tau1 * cmath.exp(-root) * lam[j] * K / (root + tau1)


@pytest.mark.parametrize("ell", [0.4, 0.5, 0.6])
def test_time_stepper_rates_either_side_match_the_member(ell):
    """Planar rod (3.22), 16 nodes, 40 h from a 1e-9 history on the member's mode: at 0.9 and
    1.1 τg_nz the tip angle grows or decays at Re ω̂/τr of the member (Airy route) to 2 %
    (measured 1e-7 - 3e-6).  Above the curve the member is not the rightmost root (the
    family's tail accumulates at Re ω̂ = 0⁻, no root is rightmost), so it is followed from
    its own mode; the stepper does not know the mode is one.  ℓ/ℓc 0.4-0.6: where the curve
    bounds the stable region (above about 0.65 ℓc the flutter pair is unstable on both sides
    and outgrows the member)."""
    from continuation.dde import solve_dde
    tau, xi = _hopf_at(ell, *_point_at(_gravi_curves(), ell))
    eq = RodGravi().characteristic()
    for factor, sign in ((0.9, 1), (1.1, -1)):
        side = eq.bind(ell_over_ell_c=ell, tau_g=factor * tau)
        omega = newton(side.f, side.df, 1j * xi).omega
        assert sign * omega.real > 5e-3
        system, A, discrete, K, W = _member_mode(ell, factor * tau, omega, 16)
        assert abs(discrete - omega) < 1e-5          # the 16-node rod has the member too
        amplitude = 1e-9 / np.max(np.abs(K))

        def history(t_hat):
            e = np.exp(discrete * t_hat)
            return amplitude * np.concatenate([(K * e).real, (W * e).real])
        run = solve_dde(system, history, (0.0, 40 * HOUR / TAU_R), rtol=1e-9, atol=1e-20)
        t_hat = np.linspace(0.0, run.t[-1], int(20 * run.t[-1]) + 1)
        tip = np.array([(A @ x[:16])[-1] for x in run.sample(t_hat)])
        rate = growth_rate(t_hat * TAU_R, tip, (4 * HOUR, 40 * HOUR)) * HOUR
        assert rate == pytest.approx(omega.real / TAU_R * HOUR, rel=0.02)


def test_time_stepper_grows_below_and_not_above_the_boundary():
    """Planar rod (3.22), ℓ = 0.4 ℓc, from a 1e-9 perturbation over 60 h: at 0.8 τg_nz the
    envelope grows at Re ω̂ of the rightmost root (the family's top member; measured to
    <2 %), at 1.25 τg_nz it does not grow at any comparable rate (measured +0.0036/h over
    36-60 h).  Above the curve no single root sets the decay: the family's tail accumulates
    at Re ω̂ = 0⁻, and the beating of its weakly damped members leaves a fitted rate near 0,
    so only its size against the unstable side's is compared there."""
    from models.rods.simulate_planar import simulate_planar_rod
    from continuation.roots.box import roots_in_box
    tau, xi = _hopf_at(0.4, *_point_at(_gravi_curves(), 0.4))
    rates = {}
    for factor in (0.8, 1.25):
        run = simulate_planar_rod(0.4, 60 * HOUR, n_nodes=16, perturbation=1e-9,
                                  tau_g=factor * tau, rtol=1e-8, atol=1e-16)
        assert np.max(np.abs(run.tip_angle)) < 0.1                 # linear regime
        rates[factor] = growth_rate(run.t, run.tip_angle, (36 * HOUR, 60 * HOUR)) * HOUR
    fn = RodGravi().characteristic().bind(ell_over_ell_c=0.4, tau_g=0.8 * tau)
    rightmost = max(roots_in_box(fn, (-0.15, 0.6, 0.1, 1.0)).omegas, key=lambda w: w.real)
    assert rightmost.imag < 0.7                                     # a family member, not flutter
    assert rates[0.8] == pytest.approx(rightmost.real / TAU_R * HOUR, rel=0.02)
    assert rates[0.8] > 0.05 and rates[1.25] < 0.1 * rates[0.8]


@pytest.mark.slow
def test_boundary_cli_labels_flutter_and_near_zero(capsys):
    """``motility boundary`` returns both kinds of curve, each once: the flutter curve passes
    the thesis' ℓ* ≈ 0.895 ℓc at τg = 20 h; the family's curve lies below it in τg."""
    import json
    from continuation.cli import main
    assert main(["boundary", "rod-gravi", "--x", "ell_over_ell_c", "--x-range", "0.3:0.97",
                 "--y", "tau_g", "--y-range", "4h:40h", "--points", "20", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    kinds = [c["kind"] for c in out["curves"]]
    assert kinds.count("flutter") == 1 and kinds.count("near_zero") == 1
    assert "near_zero" in out["notes"] and "region" in out
    flutter = next(c for c in out["curves"] if c["kind"] == "flutter")
    ell = np.array([p["ell_over_ell_c"] for p in flutter["points"]])
    tau = np.array([p["tau_g"] for p in flutter["points"]])
    order = np.argsort(tau)
    assert np.interp(20 * HOUR, tau[order], ell[order]) == pytest.approx(0.895, abs=5e-3)
    family = next(c for c in out["curves"] if c["kind"] == "near_zero")
    assert max(p["tau_g"] for p in family["points"]) < 9 * HOUR


def _inside(region, x, y):
    """(x, y) in a stable interval of the region's column nearest x (from its JSON)."""
    i = int(np.argmin(np.abs(np.array(region["columns"]) - x)))
    return any(lo < y < hi for lo, hi in region["stable_intervals"][i])


def _crossings(curves, x):
    """τg where the JSON curves cross ℓ/ℓc = x."""
    out = []
    for c in curves:
        ell = np.array([p["ell_over_ell_c"] for p in c["points"]])
        tau = np.array([p["tau_g"] for p in c["points"]])
        for k in range(len(ell) - 1):
            if min(ell[k], ell[k + 1]) <= x <= max(ell[k], ell[k + 1]) and ell[k] != ell[k + 1]:
                out.append(tau[k] + (x - ell[k]) / (ell[k + 1] - ell[k]) * (tau[k + 1] - tau[k]))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("model", ["rod-gravi", "rod-pg"])
def test_boundary_cli_stable_region_agrees_with_check(model, capsys, tmp_path):
    """``motility boundary --json --plot`` gives the stable region as data (pieces a user can
    fill) and a picture; at grid points ≥ 10 % in τg from every curve, a point lies in the
    region exactly when ``motility check`` counts no unstable root there."""
    import json
    from continuation.cli import main
    png = tmp_path / "region.png"
    assert main(["boundary", model, "--x", "ell_over_ell_c", "--x-range", "0.3:0.97", "--y", "tau_g",
                 "--y-range", "4h:40h", "--json", "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    region = out["stable_region"]
    assert png.stat().st_size > 10_000
    assert region["x"] == "ell_over_ell_c" and region["y"] == "tau_g" and region["pieces"]
    assert not region["disagreements"] and region["unknown_intervals"] == 0
    assert region["complete"] == (out["complete"] and region["curves_complete"])
    assert region["certified"] is False                 # the rods' counts are lower bounds
    for piece in region["pieces"]:
        assert len(piece["x"]) == len(piece["y_lower"]) == len(piece["y_upper"])
        assert np.all(np.array(piece["y_lower"]) < np.array(piece["y_upper"]))
    tested = {True: 0, False: 0}
    for ell in (0.35, 0.55, 0.72, 0.85, 0.95):
        for tau_h in (4.4, 6.0, 9.0, 15.0, 30.0):
            tau = tau_h * HOUR
            if any(abs(tau / t - 1) < 0.1 for t in _crossings(out["curves"], ell)):
                continue
            assert main(["check", model, "--set", f"ell_over_ell_c={ell}", "--set", f"tau_g={tau}",
                         "--json"]) == 0
            count = json.loads(capsys.readouterr().out)["unstable_roots"]
            inside = _inside(region, ell, tau)
            assert inside == (count == 0), (ell, tau_h, count)
            tested[inside] += 1
    assert tested[True] >= 3 and tested[False] >= 3


def test_a_member_left_unstable_above_the_envelope_is_reported():
    """rod-pg, ℓ/ℓc 0.3-0.97, τg 3.6-6 h: at ℓ = 0.3 ℓc each round of tracing finds a member a
    little higher (3.85, 3.92, 4.02 h) and the last one's crossing is not traced: the curves
    say so (``unresolved``) instead of reading as the whole boundary, and the member named is
    a root with Re ω̂ > 0 there, above the envelope (Newton on (3.60) from it)."""
    import re
    from models.rods.near_zero import extra_boundaries
    eq = RodPG().characteristic()
    (kind, curves, note), = extra_boundaries(RodPG(), eq, ("ell_over_ell_c", 0.3, 0.97),
                                             ("tau_g", 3.6 * HOUR, 6.0 * HOUR))
    assert kind == "near_zero" and "incomplete: a member of the root family" in note
    assert curves and not curves.complete
    message = curves.unresolved[0]
    omega = complex(re.search(r"ω̂ = ([^,]+),", message).group(1))
    ell = float(re.search(r"ell_over_ell_c = ([0-9.]+)", message).group(1))
    tau = float(re.search(r"tau_g = ([0-9.e+]+)", message).group(1))
    assert tau > envelope(curves, np.array([ell]))[0]
    here = eq.bind(ell_over_ell_c=ell, tau_g=tau)
    root = newton(here.f, here.df, omega).omega
    assert abs(root - omega) < 1e-5 and root.real > 0
