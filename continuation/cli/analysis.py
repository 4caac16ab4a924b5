"""``motility roots`` and ``motility hopf``."""
from __future__ import annotations

import math

from continuation.cli._common import (UsageError, emit_json, equation_parameter, make_model,
                                      parse_box, parse_range)


def register(sub) -> None:
    p = sub.add_parser("roots", help="all roots of a characteristic function in a box")
    p.add_argument("model", nargs="?", help="model name (or use --expr)")
    p.add_argument("--set", action="append", metavar="K=V", default=[])
    p.add_argument("--expr", help="an analytic expression in one variable, e.g. 's + exp(-s)'")
    p.add_argument("--var", default="s", help="the variable of --expr (default s)")
    p.add_argument("--box", help="RE0,RE1,IM0,IM1 in the model's time unit")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run_roots)

    p = sub.add_parser("check", help="certified number of unstable roots (Pontryagin checks)")
    p.add_argument("model")
    p.add_argument("--set", action="append", metavar="K=V", default=[])
    p.add_argument("--exact", action="store_true", help="ball arithmetic (python-flint): a proof")
    p.add_argument("--method", default="auto", choices=["auto", "argument-principle", "pontryagin"])
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run_check)

    p = sub.add_parser("hopf", help="Hopf points along a parameter range")
    p.add_argument("model")
    p.add_argument("--param", required=True)
    p.add_argument("--range", required=True, metavar="A:B")
    p.add_argument("--set", action="append", metavar="K=V", default=[])
    p.add_argument("--box", help="RE0,RE1,IM0,IM1: where to collect the starting roots")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=run_hopf)


def run_roots(args) -> int:
    from continuation.roots.box import roots_in_box
    if args.expr is not None:
        if args.model is not None or args.set:
            raise UsageError("roots: give either MODEL [--set ...] or --expr, not both")
        from continuation.equation.expr import parse_expression
        equation = parse_expression(args.expr, args.var)
        fn = equation.bind()
        box = parse_box(args.box, (-10.0, 10.0, -10.0, 10.0))
        unit, label = None, f"units of {args.var}"
    else:
        if args.model is None:
            raise UsageError("roots: give a MODEL or --expr")
        model = make_model(args.model, args.set)
        equation = model.characteristic()
        fn = equation.bind()
        box = parse_box(args.box, getattr(model, "default_box", (-6.0, 1.0, 0.0, 40.0)))
        unit, label = fn.time_unit(), "dimensionless (omega times the model's time unit)"
    result = roots_in_box(fn, box)
    rows = []
    for root in result.roots:
        row = root.as_json()
        if unit:
            row["omega_si"] = {"re": root.omega.real / unit, "im": root.omega.imag / unit}
        rows.append(row)
    if args.json:
        payload = {"equation": equation.name, "box": list(result.box), "count": result.count,
                   "units": label, "roots": rows}
        if unit:
            payload["time_unit_s"] = unit
        emit_json(payload)
    else:
        print(f"{equation.name}: {result.count} root(s) in box {result.box} ({label})")
        ordered = sorted(result.roots, key=lambda r: (0.0 if r.on_imaginary_axis else -r.omega.real, r.omega.imag))
        for root in ordered:
            axis = "  (on the imaginary axis)" if root.on_imaginary_axis else ""
            re = "0" if root.on_imaginary_axis else f"{root.omega.real:+.15g}"
            print(f"  {re:>22} {root.omega.imag:+.15g}i  multiplicity {root.multiplicity}"
                  f"  |Δ| = {root.residual:.1e}{axis}")
    return 0


def run_check(args) -> int:
    from continuation.certificates.certify import certify
    model = make_model(args.model, args.set)
    fn = model.characteristic().bind()
    cert = certify(fn, exact=args.exact, method=args.method)
    # a count that excludes part of the half-plane (a notch around an essential singularity)
    # is a lower bound: zero found there does not make the system stable
    lower_bound = bool(cert.evidence.get("count_is_lower_bound"))
    stable = False if cert.unstable_roots else (None if lower_bound else True)
    payload = {"model": model.name, "unstable_roots": cert.unstable_roots, "method": cert.method,
               "certified": bool(cert.proof), "stable": stable,
               "unstable_roots_lower_bound": lower_bound,
               "parameters": model.values, "evidence": cert.evidence}
    if args.json:
        emit_json(payload)
    else:
        at_least = "at least " if lower_bound else ""
        verdict = (f"{at_least}{cert.unstable_roots} unstable root(s)" if cert.unstable_roots else
                   "no unstable root found outside the unsearched notch (stability not established)"
                   if lower_bound else "stable")
        print(f"{model.name}: {verdict} — {cert.method} ({'proof' if cert.proof else 'not a proof'})")
    return 0


def run_hopf(args) -> int:
    from continuation.branches.hopf import hopf_points
    model = make_model(args.model, args.set)
    equation = model.characteristic()
    lo_raw, hi_raw = parse_range(args.range)
    name, (lo, hi) = equation_parameter(model, equation, args.param, (lo_raw, hi_raw))
    if not lo < hi:
        raise UsageError(f"--range: need A < B for {args.param}, got {args.range!r}")
    box = parse_box(args.box, getattr(model, "hopf_box", getattr(model, "default_box", (-6.0, 1.0, 0.0, 40.0))))
    points = hopf_points(equation, name, (lo, hi), box=box)
    points = _decorate(model, equation, points)
    rows = [_hopf_row(model, equation, name, p) for p in points]
    if args.json:
        emit_json({"model": model.name, "parameter": args.param, "equation_parameter": name,
                   "range": [lo, hi], "hopf_points": rows})
    else:
        print(f"{model.name}: {len(rows)} Hopf point(s) in {args.param} ∈ [{lo:g}, {hi:g}]")
        for row in rows:
            print(f"  {name} = {row['value']:.12g}  ω̂ = {row['omega_hat']:.12g}  period = {row['period']:.6g} s"
                  f"  {row['crossing']}  dRe ω/dp = {row['transversality']:.4g}"
                  f"  criticality: {row['criticality']}  certified: {row['certified']}")
    return 0


def _decorate(model, equation, points):
    """Every Hopf point is checked against certified root counts (a disagreement raises
    CertificateDisagreement → exit 3) and, where the model has a nonlinear system with
    symbolic derivatives, classified by its first Lyapunov coefficient."""
    from continuation.certificates.certify import certify_hopf_points, classify_hopf_points
    points = certify_hopf_points(equation, points)
    if points:
        system_at = model.system_at(points[0].parameter)
        if system_at is not None:
            points = classify_hopf_points(points, system_at)
    return points


def _hopf_row(model, equation, name, point) -> dict:
    bound = equation.bind({name: point.value})
    unit = bound.time_unit()
    omega = point.omega / unit
    row = {"value": point.value, "omega": omega, "omega_hat": point.omega,
           "period": 2 * math.pi / omega, "crossing": point.crossing,
           "transversality": point.transversality, "criticality": point.criticality,
           "certified": bool(point.certified), "bracket": list(point.bracket),
           "nonresonant": point.nonresonant, "residual": point.residual, "precision": point.precision}
    extra = getattr(model, "hopf_extra", None)
    if extra is not None:
        row.update(extra(name, point))
    return row
