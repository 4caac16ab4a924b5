"""Root-location certificates ("Pontryagin checks"): how many roots lie in Re ω > 0.

- :func:`pontryagin` — Pontryagin's criterion for quasi-polynomials (thesis Theorems B.2.9-B.2.10);
- :func:`count_unstable` — argument principle with a proven radius and error control,
  optionally in ball arithmetic (python-flint, :mod:`continuation.certificates.ball`);
- :func:`verify_hopf`, :func:`enforce_hopf_agreement` — the root count must change by two
  across a Hopf point, in the direction the tracker reports.
"""
from continuation.certificates.argument import count_unstable, winding_number
from continuation.certificates.hopf import enforce_hopf_agreement, verify_hopf
from continuation.certificates.pontryagin import pontryagin

__all__ = ["count_unstable", "winding_number", "pontryagin", "verify_hopf",
           "enforce_hopf_agreement"]
