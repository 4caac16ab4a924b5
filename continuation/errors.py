"""Exceptions with a meaning for the command line.

``ValueError`` (bad input) → exit status 2; :class:`NumericalFailure` → exit status 3.
"""
from __future__ import annotations


class NumericalFailure(RuntimeError):
    """A computation did not converge, or two routes to the same number disagree.

    The message names the knob to turn (``max_steps``, ``dps``, the box, ...).
    """


class CertificateDisagreement(NumericalFailure):
    """A certificate contradicts the tracker (e.g. the root count does not change by two
    across a reported Hopf point)."""
