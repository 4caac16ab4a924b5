"""``motility roots`` and ``motility hopf``."""
from __future__ import annotations

import math

from continuation.cli._common import (UsageError, emit_json, equation_parameter, make_model,
                                      parse_box, parse_range)
from continuation.cli.protocol import equation_of


def register(sub) -> None:
    p = sub.add_parser("roots", help="all roots of a characteristic function in a box")
    p.add_argument("model", nargs="?", help="model name (or use --expr)")
    p.add_argument("--set", action="append", metavar="K=V", default=[])
    p.add_argument("--expr", help="an analytic expression in one variable, e.g. 's + exp(-s)'")
    p.add_argument("--var", default="s", help="the variable of --expr (default s)")
    p.add_argument("--box", help="RE0,RE1,IM0,IM1 in the model's time unit")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", metavar="FILE", help="picture of the roots, the box and its contour (PNG, SVG, PDF)")
    p.set_defaults(handler=run_roots)

    p = sub.add_parser("check", help="certified number of unstable roots (Pontryagin checks)")
    p.add_argument("model")
    p.add_argument("--set", action="append", metavar="K=V", default=[])
    p.add_argument("--exact", action="store_true", help="ball arithmetic (python-flint): a proof")
    p.add_argument("--method", default="auto", choices=["auto", "argument-principle", "pontryagin"])
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", metavar="FILE", help="the roots in the model's box, unstable ones marked")
    p.set_defaults(handler=run_check)

    p = sub.add_parser("hopf", help="Hopf points along a parameter range")
    p.add_argument("model")
    p.add_argument("--param", required=True)
    p.add_argument("--range", required=True, metavar="A:B")
    p.add_argument("--set", action="append", metavar="K=V", default=[])
    p.add_argument("--box", help="RE0,RE1,IM0,IM1: where to collect the starting roots")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", metavar="FILE", help="tracked roots' real parts against the parameter, crossings marked")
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
        equation = equation_of(model, args.command)
        fn = equation.bind()
        box = parse_box(args.box, equation.box)
        unit, label = fn.time_unit(), "dimensionless (omega times the model's time unit)"
    bound = _height_bound(fn, box[0])
    if args.box is None and bound is not None and bound >= box[3]:
        box = (box[0], box[1], box[2], 1.05 * bound + 1.0)   # the default box holds the strip
    result = roots_in_box(fn, box)
    # the box used may have been nudged outward: the bound must hold on its strip
    bound = _height_bound(fn, result.box[0])
    complete = _complete(result.box, bound)
    rows = []
    for root in result.roots:
        row = root.as_json()
        if unit:
            row["omega_si"] = {"re": root.omega.real / unit, "im": root.omega.imag / unit}
        rows.append(row)
    if args.json:
        payload = {"equation": equation.name, "box": list(result.box), "count": result.count,
                   "complete": complete, "height_bound": bound, "units": label, "roots": rows}
        if unit:
            payload["time_unit_s"] = unit
        emit_json(payload)
    else:
        print(f"{equation.name}: {result.count} root(s) in box {result.box} ({label})")
        re0, re1, _, im1 = result.box
        if complete:
            print(f"  complete: every root with {re0:g} ≤ Re ω ≤ {re1:g} is in the box "
                  f"(proven |ω| < {bound:.6g} for Re ω ≥ {min(re0, 0.0):g})")
        elif bound is not None:
            print(f"  partial: roots with {re0:g} ≤ Re ω ≤ {re1:g} may lie above Im ω = {im1:g} "
                  f"(proven bound |ω| < {bound:.6g}); enlarge the box")
        else:
            print(f"  partial: no proven bound on |Im ω| for this function; roots above "
                  f"Im ω = {im1:g} are not searched")
        ordered = sorted(result.roots, key=lambda r: (0.0 if r.on_imaginary_axis else -r.omega.real, r.omega.imag))
        for root in ordered:
            axis = "  (on the imaginary axis)" if root.on_imaginary_axis else ""
            re = "0" if root.on_imaginary_axis else f"{root.omega.real:+.15g}"
            print(f"  {re:>22} {root.omega.imag:+.15g}i  multiplicity {root.multiplicity}"
                  f"  |Δ| = {root.residual:.1e}{axis}")
    if args.plot:
        from continuation.plotting import roots_figure, save
        save(roots_figure(result, title=f"{equation.name}: {result.count} root(s)",
                          unit=f"units of {args.var}" if unit is None else "dimensionless"), args.plot)
    return 0


def _height_bound(fn, re0: float) -> float | None:
    """Proven bound on |ω| of the roots with Re ω ≥ min(re0, 0) (retarded quasi-polynomial
    coefficients), else None."""
    coefficients = fn.quasi_coefficients()
    if coefficients is None:
        return None
    from continuation.equation.quasipolynomial import root_radius_from_coefficients
    try:
        return root_radius_from_coefficients(coefficients, max(0.0, -re0))
    except ValueError:   # not retarded
        return None


def _complete(box, bound) -> bool:
    """Does ``box`` hold every root in its strip re0 ≤ Re ω ≤ re1?  Real coefficients make the
    roots symmetric about the real axis, so im0 ≤ 0 stands for the lower half."""
    if bound is None:
        return False
    _, _, im0, im1 = box
    return im1 >= bound and im0 <= 0.0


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
    if args.plot:
        from continuation.plotting import roots_figure, save
        from continuation.roots.box import roots_in_box
        shown = roots_in_box(fn, getattr(model, "default_box", (-6.0, 1.0, 0.0, 40.0)))
        save(roots_figure(shown, unstable_marked=True, title=f"{model.name}: certified {cert.unstable_roots} "
                          f"unstable root(s) ({cert.method}); roots in the box shown"), args.plot)
    return 0


def run_hopf(args) -> int:
    from continuation.branches.hopf import hopf_points
    model = make_model(args.model, args.set)
    equation = equation_of(model, "hopf")
    lo_raw, hi_raw = parse_range(args.range)
    name, (lo, hi) = equation_parameter(model, equation, args.param, (lo_raw, hi_raw))
    if not lo < hi:
        raise UsageError(f"--range: need A < B for {args.param}, got {args.range!r}")
    # without a box of the model's or the user's, hopf_points chooses one from the proven bound
    box = (parse_box(args.box, equation.box)
           if args.box is not None or equation.search_box is not None else None)
    scan = hopf_points(equation, name, (lo, hi), box=box)
    points = _decorate(model, equation, scan)
    rows = [_hopf_row(model, equation, name, p) for p in points]
    if args.json:
        emit_json({"model": model.name, "parameter": args.param, "equation_parameter": name,
                   "range": [lo, hi], "hopf_points": rows, "box": list(scan.box),
                   "complete": scan.complete, "height_bound": scan.height_bound})
    else:
        real = sum(1 for row in rows if row["kind"] == "real")
        print(f"{model.name}: {len(rows) - real} Hopf point(s)"
              + (f" and {real} real root(s) through 0" if real else "")
              + f" in {args.param} ∈ [{lo:.12g}, {hi:.12g}]")
        for row in rows:
            if row["kind"] == "real":
                print(f"  {name} = {row['value']:.12g}  real root through ω = 0  {row['crossing']}"
                      f"  dω/dp = {row['transversality']:.4g}  type: {row['criticality']}"
                      f"  certified: {row['certified']}")
                continue
            print(f"  {name} = {row['value']:.12g}  ω̂ = {row['omega_hat']:.12g}  period = {row['period']:.6g} s"
                  f"  {row['crossing']}  dRe ω/dp = {row['transversality']:.4g}"
                  f"  criticality: {row['criticality']}  certified: {row['certified']}")
        if scan.complete is False:
            print(f"  partial: crossings with Im ω̂ > {scan.box[3]:g} are not searched (the roots with "
                  f"Re ω̂ ≥ 0 are proven to have |ω̂| ≤ {scan.height_bound:.6g}); give --box with "
                  f"IM1 above it to search them")
    if args.plot:
        from continuation.plotting import hopf_scan_figure, save
        save(hopf_scan_figure(equation, name, (lo, hi), points, box), args.plot)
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
    row = {"kind": point.kind, "value": point.value, "omega": omega, "omega_hat": point.omega,
           "period": 2 * math.pi / omega if omega else None, "crossing": point.crossing,
           "transversality": point.transversality, "criticality": point.criticality,
           "certified": bool(point.certified), "bracket": list(point.bracket),
           "nonresonant": point.nonresonant, "residual": point.residual, "precision": point.precision}
    row.update(model.hopf_extra(name, point))
    return row
