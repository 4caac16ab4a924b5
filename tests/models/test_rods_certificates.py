"""Counts on the Airy determinant: rod-gravi at 0.85 ℓc and 0.95 ℓc, either side of ℓ*."""
import pytest

from continuation.certificates.certify import certify, certify_hopf_points
from continuation.errors import CertificateDisagreement
from continuation.branches.hopf import hopf_points
from models.rods.gravi import RodGravi


@pytest.mark.parametrize("ell_over_ell_c, expected", [(0.85, 0), (0.95, 2)])
def test_argument_principle_counts(ell_over_ell_c, expected):
    cert = certify(RodGravi(ell_over_ell_c=ell_over_ell_c).characteristic().bind())
    assert cert.unstable_roots == expected
    # the notch about ω = 0 and the radius are proven; the double-precision winding is not
    assert cert.evidence["notch_proven_empty"] and not cert.evidence["count_is_lower_bound"]
    assert cert.evidence["notch_proof"]["half_width"] == cert.evidence["notch"]
    assert cert.proof is False


@pytest.mark.parametrize("ell_over_ell_c, expected", [(0.85, 0), (0.95, 2)])
def test_ball_arithmetic_agrees(ell_over_ell_c, expected):
    pytest.importorskip("flint", reason="python-flint (motility[certified]) is not installed")
    cert = certify(RodGravi(ell_over_ell_c=ell_over_ell_c).characteristic().bind(), exact=True)
    assert cert.unstable_roots == expected
    assert cert.method.startswith("argument-principle-ball") and cert.proof is True


def test_hopf_point_certified_and_a_shifted_one_refused():
    from dataclasses import replace
    eq = RodGravi().characteristic()
    (point,) = hopf_points(eq, "ell_over_ell_c", (0.5, 0.97), box=RodGravi.hopf_box)
    (checked,) = certify_hopf_points(eq, [point])
    assert checked.certified
    shifted = replace(point, value=point.value + 0.02, bracket=(point.value + 0.019, point.value + 0.021))
    with pytest.raises(CertificateDisagreement, match="certified unstable roots 2 before and 2 after"):
        certify_hopf_points(eq, [shifted])
