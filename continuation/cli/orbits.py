"""``motility orbits``: branches of periodic orbits born at the Hopf points in a range.

Every Hopf point of the characteristic equation in the range starts a branch (collocation,
pseudo-arclength, Floquet multipliers per orbit); ``--at`` lands orbits exactly at given
values.  Periods are printed in SI (``period``) and in the model's time unit
(``period_model``); amplitudes are max − min of each state; multipliers largest first, each
with its error estimate.  ``--period-doubling`` continues, from every period doubling found on
a branch born at a Hopf point, the branch of doubled period: it is listed as a branch of its
own whose ``born_at`` names the branch and the point it leaves from (one level: doublings on
the doubled branches are reported, not switched to).
"""
from __future__ import annotations

import math
import sys

from continuation.cli._checks import check_output_file
from continuation.cli.protocol import equation_of
from continuation.cli._common import (UsageError, emit_json, equation_parameter, make_model,
                                      parse_box, parse_range)


def register(sub) -> None:
    p = sub.add_parser("orbits", help="branches of periodic orbits from the Hopf points in a range")
    p.add_argument("model")
    p.add_argument("--param", required=True)
    p.add_argument("--range", required=True, metavar="A:B")
    p.add_argument("--at", metavar="V1,V2,...", help="land orbits exactly at these parameter values")
    p.add_argument("--set", action="append", metavar="K=V", default=[])
    p.add_argument("--box", help="RE0,RE1,IM0,IM1: where to collect the starting roots of the Hopf search")
    p.add_argument("--intervals", type=int, default=40, help="mesh intervals per period (default 40)")
    p.add_argument("--degree", type=int, default=4, help="collocation degree 3-7 (default 4)")
    p.add_argument("--max-points", type=int, default=60, help="orbits per branch (default 60)")
    p.add_argument("--period-doubling", action="store_true",
                   help="continue the doubled branch at every period doubling found")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", metavar="F", help="write the bifurcation diagram to this image file")
    p.set_defaults(handler=run_orbits)


def _family(model, name: str):
    """μ ↦ DelaySystem along ``name``.  Models generated from symbolic equations rebuild only
    the right-hand side (no symbolic derivatives: collocation differentiates numerically)."""
    base = model.system_at(name)
    if base is None:
        raise UsageError(f"--param: model {model.name} has no nonlinear delay system along {name!r} "
                         "(orbits need the model's right-hand side)")
    equations = getattr(model, "equations", None)
    if equations is None or not hasattr(equations, "delay_system"):
        return base, base
    unit = model.rhs().time_unit

    def fast(value):
        values = model.with_values(**{name: value}).values
        return equations.delay_system(values, name=model.name, time_unit=unit, derivatives=False)
    return base, fast


def run_orbits(args) -> int:
    from continuation.branches.hopf import hopf_points
    from continuation.branches.periodic.branch import BranchOptions, hopf_normal_form, orbits_from_hopf
    from continuation.branches.periodic.collocation import CollocationOptions, SystemFamily
    model = make_model(args.model, args.set)
    if args.plot is not None:
        check_output_file(args.plot, "--plot")
    equation = equation_of(model, "orbits")
    lo_raw, hi_raw = parse_range(args.range)
    name, (lo, hi) = equation_parameter(model, equation, args.param, (lo_raw, hi_raw))
    if not lo < hi:
        raise UsageError(f"--range: need A < B for {args.param}, got {args.range!r}")
    at = ()
    if args.at:
        raw = [v.strip() for v in args.at.split(",")]
        if not all(raw):
            raise UsageError(f"--at: expected V1,V2,... got {args.at!r}")
        _, at = equation_parameter(model, equation, args.param, tuple(raw))
        outside = [v for v in at if not lo <= v <= hi]
        if outside:
            raise UsageError(f"--at: {outside[0]:g} is outside --range [{lo:g}, {hi:g}]")
    try:
        collocation = CollocationOptions(degree=args.degree, intervals=args.intervals)
        options = BranchOptions(collocation=collocation, max_points=args.max_points)
    except ValueError as exc:
        raise UsageError(f"--{str(exc).split()[0].replace('_', '-')}: {exc}") from None
    normal_form_at, fast = _family(model, name)
    # without a box of the model's or the user's, hopf_points chooses one from the proven bound
    box = (parse_box(args.box, equation.box)
           if args.box is not None or equation.search_box is not None else None)
    points = hopf_points(equation, name, (lo, hi), box=box)
    branches = []
    for point in points:
        eq_unit = equation.bind({name: point.value}).time_unit()
        system = normal_form_at(point.value)
        omega = point.omega * system.time_unit / eq_unit   # ξ in the system's time unit
        family = SystemFamily(fast, name)
        nf = hopf_normal_form(SystemFamily(normal_form_at, name), point.value, omega)
        branch = orbits_from_hopf(family, name, point.value, omega, options, bounds=(lo, hi), at=at,
                                  normal_form=nf)
        branches.append(branch)
        if branch.status == "failed":   # the orbits computed are right; say where it stopped
            sys.stderr.write(f"motility: orbits: the branch from {name} = {point.value:.10g} stopped early: "
                             f"{branch.message}\n")
    if args.period_doubling:
        branches += _doubled_branches(branches, SystemFamily(fast, name), options, (lo, hi), at)
    if args.plot:
        _plot(branches, args.plot, name)
    if args.json:
        emit_json({"model": model.name, "parameter": args.param, "equation_parameter": name,
                   "range": [lo, hi], "branches": [b.to_json() for b in branches]})
    else:
        print(f"{model.name}: {len(branches)} branch(es) of periodic orbits from Hopf points in "
              f"{args.param} ∈ [{lo:g}, {hi:g}]")
        for b in branches:
            if b.born_at is None:
                origin = f"from Hopf point {name} = {b.origin['value']:.12g} ({b.origin['criticality']})"
            else:
                origin = (f"from the period doubling at {name} = {b.born_at['value']:.12g} "
                          f"on branch {b.born_at['branch']}")
            print(f"  {origin}: {len(b.orbits)} orbit(s), {b.status}: {b.message}")
            for o in b.orbits:
                mu, err = _dominant_nontrivial(o)
                amp = ", ".join(f"{k} {v:.6g}" for k, v in o.amplitude.items())
                verdict = {True: "stable", False: "unstable", None: "undecided"}[o.stable]
                print(f"    {name} = {o.value:.10g}  T = {o.period * o.time_unit:.6g} s ({o.period:.8g})  "
                      f"amplitude {amp}  |μ| = {abs(mu):.6g} ± {err:.1e}  {verdict}")
            for p in b.special_points:
                print(f"    {p.kind} at {name} = {p.value:.10g} (multiplier {p.multiplier:.6g})")
    return 0


def _dominant_nontrivial(orbit) -> tuple[float, float]:
    """The largest multiplier other than the trivial one, and its error estimate (nan when
    either is unknown)."""
    mu = list(orbit.multipliers or ())
    if len(mu) < 2:
        return math.nan, math.nan
    errors = list(orbit.multiplier_errors or (None,) * len(mu))
    trivial = min(range(len(mu)), key=lambda i: abs(mu[i] - 1))
    rest = [i for i in range(len(mu)) if i != trivial]
    i = max(rest, key=lambda i: abs(mu[i]))
    return mu[i], math.nan if errors[i] is None else errors[i]


#: first step along the period-doubling mode, and the step the doubled branch starts with
DOUBLING_STEP = 0.01


def _doubled_branches(branches, family, options, bounds, at) -> list:
    """The doubled branch at every refined period doubling of ``branches`` (``born_at`` set).

    An unrefined point is skipped with a line on stderr: its orbit is not at the doubling, and
    the switch from it would start from the wrong place."""
    from dataclasses import replace
    from continuation.branches.periodic.branch import orbits_from_period_doubling
    from continuation.errors import NumericalFailure
    doubled = []
    start = replace(options, step=min(options.step, DOUBLING_STEP))
    for index, branch in enumerate(branches):
        for point in branch.special_points:
            if point.kind != "period_doubling":
                continue
            where = f"{point.parameter} = {point.value:.10g}"
            if not point.refined:
                sys.stderr.write(f"motility: orbits: the period doubling at {where} was not refined; "
                                 "its doubled branch is not continued\n")
                continue
            try:
                new = orbits_from_period_doubling(family, point, start, bounds=bounds, at=at,
                                                  amplitude=DOUBLING_STEP)
            except NumericalFailure as exc:
                sys.stderr.write(f"motility: orbits: no doubled branch at {where}: {exc}\n")
                continue
            new.born_at = {"branch": index, "kind": "period_doubling", "value": point.value}
            if new.status == "failed":
                sys.stderr.write(f"motility: orbits: the doubled branch from {where} stopped early: "
                                 f"{new.message}\n")
            doubled.append(new)
    return doubled


def _plot(branches, path: str, name: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for b in branches:
        if b.orbits:
            b.plot(ax=ax)
    ax.set_xlabel(name)
    fig.tight_layout()
    try:
        fig.savefig(path)
    except (OSError, ValueError) as exc:
        raise UsageError(f"--plot: cannot write {path!r}: {exc}") from None
    finally:
        plt.close(fig)
