"""rod-pg (3.60) has essential singularities at the zeros of its proprioceptive factor a(ω̂)
(the microgravity equation (3.47)); below τg* ≈ 3.52 h one lies in Re ω̂ > 0 with roots
accumulating at it.

Regression: ``check rod-pg --set tau_g=3h`` said "2 unstable roots": its contour enclosed the
singularity at ω̂ ≈ 0.050 + 0.911i, where the winding number does not count roots.
"""
import cmath

import mpmath
import pytest

from continuation.certificates.certify import certify
from models.rods.near_zero import proprioceptive_zeros
from models.rods.pg import RodPG

HOUR = 3600.0


def _a(omega, tau_g, eta=20.0, tau_r=720.0):
    """a(ω̂) of (3.59) with τ̄r = τ̄m = τr, in 30-digit mpmath (written out, not imported)."""
    with mpmath.workdps(30):
        w = mpmath.mpc(omega)
        return complex(w + eta * (tau_r / tau_g) * mpmath.exp(-w) / (w + 1))


@pytest.mark.parametrize("tau_g_h, unstable", [(3.0, True), (3.52, True), (4.0, False), (20.0, False)])
def test_zeros_of_the_proprioceptive_factor(tau_g_h, unstable):
    zeros = proprioceptive_zeros(tau_g_h * HOUR, 720.0, 720.0, 720.0, 20.0)
    assert len(zeros) == 2 and abs(zeros[0] - zeros[1].conjugate()) < 1e-12
    for z in zeros:
        assert abs(_a(z, tau_g_h * HOUR)) < 1e-12
    assert (max(z.real for z in zeros) > 0) is unstable


def test_roots_accumulate_at_the_singularity_and_are_counted():
    fn = RodPG(tau_g=3 * HOUR).characteristic().bind()
    singular = [z for z in fn.singular_points() if z.imag > 0.5]
    assert singular and singular[0].real == pytest.approx(0.0500038, abs=1e-6)
    cert = certify(fn)
    assert not cert.proof and cert.evidence["count_is_lower_bound"]
    near = [complex(r["re"], r["im"]) for r in cert.evidence["notch_unstable_roots"]
            if abs(complex(r["re"], r["im"]) - singular[0]) < 0.25]
    # members of the family close to the singular point, all with Re ω̂ > 0, all counted
    assert len(near) >= 8 and min(abs(z - singular[0]) for z in near) < 0.1
    assert cert.unstable_roots == cert.evidence["contour_count"] + len(
        cert.evidence["notch_unstable_roots"]) > 10
    # each is a root of the Airy determinant: |F| tiny against |F'| times the spacing
    for z in near[:3]:
        assert abs(fn.f(z)) < 1e-8 * abs(fn.df(z))
