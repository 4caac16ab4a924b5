"""The ``crawler`` model entry (chapter 1): parameters and derivation checks."""
from __future__ import annotations

import math

from models.base import Model, Parameter


class CrawlerModel(Model):
    """Discrete 1D crawler: friction law (1.7), optimal gaits, periodic crawler."""

    name = "crawler"
    description = "1D crawlers: friction law, waves, discrete crawler, optimal gaits (ch. 1, A)"
    reference = "thesis chapter 1, appendix A"
    #: commands of its own besides the common ones
    extra_commands = ("crawler gait",)
    parameters = (
        Parameter("N", "1", 15, 1, math.inf, "number of segments", "N"),
        Parameter("p", "1", 100.0, 0.0, math.inf, "friction exponent of (1.7)", "p"),
        Parameter("w", "1", 1.0, 0.0, math.inf, "control-cost weight of (1.62)", "w"),
        Parameter("T", "1", 1.0, 0.0, math.inf, "gait period", "T", low_open=True),
        Parameter("ell", "1", 1.0, 0.0, math.inf, "segment reference length", "ℓ", low_open=True),
    )

    def derivation_checks(self):
        from models.crawler.symbolic import derivation_checks
        return derivation_checks()
