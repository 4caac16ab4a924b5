"""Windings from their default start on a textbook equation nobody here wrote.

x'(t) = a x(t) + b x(t − τ) has the characteristic function Δ(λ) = λ − a − b e^{−λτ}, whose
roots are λ_k = a + W_k(bτ e^{−aτ})/τ (Lambert W, every branch k).  The number of roots in
the rectangle [0, R] × [−R, R] from the winding of Δ (sampled derivative test) and of log Δ
(the logarithmic mode the rods use) must be the number of λ_k there, for random a, b, τ, R.
"""
import math
import random

import numpy as np
import pytest
from scipy.special import lambertw

from continuation.certificates.argument import rectangle, winding_number


def _cases(n: int, seed: int = 7):
    rng = random.Random(seed)
    while n:
        a, b, tau, R = rng.uniform(-2, 2), rng.uniform(-5, 5), rng.uniform(0.1, 20), rng.uniform(5, 60)
        roots = [a + complex(lambertw(b * tau * math.exp(-a * tau), k)) / tau for k in range(-400, 401)]
        near = [r for r in roots if -1e-3 < r.real < R + 1e-3 and abs(r.imag) < R + 1e-3]
        if any(min(abs(r.real), abs(r.real - R), abs(abs(r.imag) - R)) < 1e-3 for r in near):
            continue   # a root on the contour: no count is defined
        n -= 1
        yield a, b, tau, R, sum(1 for r in roots if 0 < r.real < R and abs(r.imag) < R)


@pytest.mark.parametrize("a, b, tau, R, expected", list(_cases(40)))
def test_the_winding_counts_the_lambert_roots(a, b, tau, R, expected):
    box = rectangle(0.0, R, -R, R)

    def delta(z):
        return z - a - b * np.exp(-z * tau)

    def slope(z):
        return 1 + b * tau * np.exp(-z * tau)

    direct = winding_number(delta, box, df=slope)
    logarithmic = winding_number(None, box, log_f=lambda z: np.log(delta(z)),
                                 dlog_f=lambda z: slope(z) / delta(z))
    assert direct.count == logarithmic.count == expected
