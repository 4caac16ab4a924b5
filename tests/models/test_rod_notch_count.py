"""Counts next to the essential singularity ω̂ = 0 of (3.35): the notch about it is proven
root-free where it can be; where it cannot, the count says it is a lower bound and counts every
root the box search finds inside the notch.

Regression: ``check rod-gravi --set ell_over_ell_c=1.5`` said ``"stable": true`` although the
buckled rod's real root ω̂ ≈ +0.2463 lies in the notch [0, 0.25]²; at τg = 1 h the count left
out the unstable members of the near-zero family inside the notch.
"""
import json
import math

import pytest
from scipy.optimize import brentq

from continuation.certificates.certify import certify
from continuation.cli import main
from models.rods.gravi import RodGravi

HOUR = 3600.0


def _real_root_by_bisection(fn, lo, hi):
    """A real root of F by Brent's method on Re F (F is real on the real axis): a second
    route, independent of the box search and of Newton."""
    return brentq(lambda x: fn.f(complex(x)).real, lo, hi, xtol=1e-14)


@pytest.mark.parametrize("ell_over_ell_c", [1.5, 1.7])
def test_buckled_rod_root_next_to_the_singularity_is_counted(ell_over_ell_c):
    """The notch about ω̂ = 0 is proven root-free, so it is narrower than the buckled rod's
    real root, which the contour then encloses and counts."""
    from continuation.roots.box import roots_in_box
    fn = RodGravi(ell_over_ell_c=ell_over_ell_c).characteristic().bind()
    cert = certify(fn)
    assert cert.unstable_roots == 1 and not cert.proof
    assert cert.evidence["notch_proven_empty"] and not cert.evidence["count_is_lower_bound"]
    found = roots_in_box(fn, (0.02, 0.6, -0.0123, 0.0117)).omegas
    real = [z.real for z in found if abs(z.imag) < 1e-12]
    assert len(real) == 1 and cert.evidence["notch"] < real[0]
    # the sign change of F on the real axis brackets the same root
    reference = _real_root_by_bisection(fn, 0.5 * real[0], 1.5 * real[0])
    assert real[0] == pytest.approx(reference, abs=1e-10)
    if ell_over_ell_c == 1.5:
        assert reference == pytest.approx(0.246292909, abs=1e-9)


def test_check_cli_says_stable_only_when_nothing_is_excluded(capsys):
    assert main(["check", "rod-gravi", "--set", "ell_over_ell_c=1.5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["stable"] is False and out["unstable_roots"] == 1
    assert out["unstable_roots_lower_bound"] is False
    # at the thesis' default length: stable, the notch and the radius proven; the winding is a
    # proof in ball arithmetic only
    assert main(["check", "rod-gravi", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["unstable_roots"] == 0 and out["stable"] is True and out["certified"] is False
    assert "not_proven" in out["evidence"]
    pytest.importorskip("flint", reason="python-flint (motility[certified]) is not installed")
    assert main(["check", "rod-gravi", "--exact", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["unstable_roots"] == 0 and out["stable"] is True and out["certified"] is True


@pytest.mark.slow
def test_one_hour_counts_the_family_members_inside_the_notch():
    """τg = 1 h (ℓ = 6 cm): the contour sees 18 unstable roots; the box search of the notch
    finds the family's members there (the box [0.02, 0.6] × [0, 3] alone holds 21 of them in
    the upper half); every one found is in the count, with its conjugate."""
    fn = RodGravi(tau_g=HOUR).characteristic().bind()
    cert = certify(fn)
    notch = [complex(r["re"], r["im"]) for r in cert.evidence["notch_unstable_roots"]]
    assert cert.evidence["contour_count"] == 18
    assert cert.unstable_roots == 18 + len(notch)
    upper = [z for z in notch if z.imag > 0]
    assert len(upper) == len(notch) // 2 >= 21
    # the members follow the asymptotic law Re ω̂ ≈ (Im ω̂)² (2 − L/κ) of the family
    p = fn.values
    ell = p["ell_over_ell_c"] * RodGravi().ell_c
    kappa = p["beta"] * (ell / p["r"]) * p["tau_r"] / p["tau_g"]
    from models.rods.greenhill import alpha0
    y = alpha0() * p["ell_over_ell_c"] ** 3
    deep = min(upper, key=lambda z: z.imag)
    law = deep.imag ** 2 * (2 - (3 * math.log(kappa / deep.imag) - math.log(y)) / kappa)
    assert deep.real == pytest.approx(law, rel=0.05)


def test_sweep_counts_agree_with_the_spectral_abscissa(tmp_path):
    """Regression: a sweep over ℓ/ℓc 1.4-1.8 wrote unstable_roots 0 beside a spectral
    abscissa +0.246.  Now a positive abscissa always comes with a positive count."""
    import functools
    from continuation.atlas.sweep import grid, sweep
    from continuation.cli.atlas import sweep_point
    analysis = functools.partial(sweep_point, "rod-gravi", (), (("ell_over_ell_c", "ell_over_ell_c"),))
    result = sweep(grid(ell_over_ell_c=[1.4, 1.6, 1.8]), analysis, out=tmp_path / "a.jsonl",
                   on_failure="raise")
    for row in result.rows:
        assert row["spectral_abscissa"] > 0.1
        assert row["unstable_roots"] >= 1
        assert row["certified"] is False          # a double-precision winding


def test_family_law_predicts_the_density_of_members_found():
    """τg = 1 h, ℓ = 6 cm: the box search finds the family's members in 0.0201 ≤ Im ω̂ ≤ 0.025;
    the law Im ω̂_n ≈ K/(2πn τ1) predicts their number (measured: 30 found, 29.8 predicted),
    and each has Re ω̂ > 0 as the law's Im ω̂* ≈ 3.5e-5 says.  The same law puts some 8.7e4
    unstable members per half-plane below the notch's searched part: the certified count of
    (3.35) at 1 h is a lower bound by far."""
    from continuation.roots.box import roots_in_box
    from models.rods.near_zero import gravi_family_law
    fn = RodGravi(tau_g=HOUR).characteristic().bind()
    found = roots_in_box(fn, (0.0, 0.01, 0.0201, 0.025)).omegas
    law = gravi_family_law(fn)
    predicted = law["members_between"](0.0201, 0.025)
    assert abs(len(found) - predicted) <= 0.15 * predicted
    assert all(w.real > 0 for w in found)
    assert law["im_star"] == pytest.approx(3.5e-5, rel=0.05)
    assert law["members_between"](law["im_star"], 0.05) > 8e4
