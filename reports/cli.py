"""``motility report [--out DIR] [--quick]``."""
from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("report", help="build the report: every computed figure and number of the thesis")
    p.add_argument("--out", default="report", help="output folder (default report/)")
    p.add_argument("--quick", action="store_true",
                   help="coarse grids and short runs, PNG drawings only, no derivation checks (CI)")
    p.add_argument("--only", action="append", default=[], metavar="ID",
                   help="build only these figure/value ids (repeatable)")
    p.set_defaults(handler=run_report)


def run_report(args) -> int:
    from reports.build import build_report
    return build_report(args.out, quick=args.quick, only=args.only)
