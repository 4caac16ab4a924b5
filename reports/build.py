"""Report builder (skeleton; figures are added as their builders land)."""
from __future__ import annotations

import sys


def build_report(out: str, quick: bool = False, only=()) -> int:
    sys.stderr.write("motility report: the report builder is not implemented yet; nothing was built\n")
    return 1
