"""Model-specific subcommands (the ``motility.commands`` entry point): ``motility crawler gait``."""
from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("crawler", help="discrete crawler (chapter 1)")
    crawler = p.add_subparsers(dest="crawler_command", required=True, parser_class=type(p))
    g = crawler.add_parser("gait", help="small-deformation optimal gait (appendix A.2)")
    g.add_argument("--N", required=True, help="number of segments (integer ≥ 2; ≥ 3 with --periodic)")
    g.add_argument("--p", required=True, help="friction exponent p of (1.7), ≥ 0 and ≠ 1")
    g.add_argument("--w", required=True, help="control-cost weight w of (1.62), ≥ 0")
    g.add_argument("--T", default="1", help="period (> 0)")
    g.add_argument("--ell", default="1", help="segment length ℓ (> 0)")
    g.add_argument("--periodic", action="store_true", help="the periodic crawler (1.79)-(1.81)")
    g.add_argument("--json", action="store_true")
    g.set_defaults(handler=run_gait)


def _number(name: str, text: str) -> float:
    from continuation.equation.units import parse_quantity
    return parse_quantity(text, "1", name)


def run_gait(args) -> int:
    from continuation.cli._common import emit_json
    from models.crawler.cli import gait
    n = _number("N", args.N)
    if n != int(n):
        raise ValueError(f"N must be an integer ≥ 2; got {args.N}")
    result = gait(int(n), _number("p", args.p), _number("w", args.w), periodic=args.periodic,
                  T=_number("T", args.T), ell=_number("ell", args.ell))
    if args.json:
        emit_json(result)
    else:
        print(f"mu_max = {result['mu_max']:.12g}")
        if "wavenumber" in result:
            print(f"wavenumber k = {result['wavenumber']}")
        print("moduli:", " ".join(f"{m:.4g}" for m in result["moduli"]))
        print("phases:", " ".join(f"{p:.4g}" for p in result["phases"]))
    return 0
