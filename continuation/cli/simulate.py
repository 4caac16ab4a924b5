"""``motility simulate MODEL [--set K=V]... [--t-end T] [--json] [--plot F]``."""
from __future__ import annotations

from continuation.cli._checks import check_output_file
from continuation.cli._common import UsageError, emit_json, make_model


def register(sub) -> None:
    p = sub.add_parser("simulate", help="run the nonlinear model with the DDE time stepper")
    p.add_argument("model")
    p.add_argument("--set", action="append", metavar="K=V", default=[])
    p.add_argument("--t-end", help="end time (model units; unit suffix for SI models)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", metavar="F", help="write a PNG of the run")
    p.add_argument("--dimension", metavar="D",
                   help="spatial dimension of the simulation, for models that offer several "
                        "(rod-gravi: 2 = planar (3.22), 3 = the 3D rod (3.20) with eta = 0)")
    p.set_defaults(handler=run_simulate)


def run_simulate(args) -> int:
    if args.plot is not None:
        check_output_file(args.plot, "--plot")
    model = make_model(args.model, args.set)
    simulate = model.simulate
    if simulate is None:
        raise UsageError(f"model: {model.name} has no time-stepper simulation")
    t_end = model.parse_t_end(args.t_end) if args.t_end is not None else None
    options = {}
    if args.dimension is not None:
        offered = tuple(model.simulation_dimensions)
        # parsed here, not by argparse, so that "3.5" gets the valid values too
        dimension = int(args.dimension) if args.dimension.strip().isdigit() else args.dimension
        if dimension not in offered:
            if not offered:
                raise UsageError(f"dimension: {model.name} has a single simulation, "
                                 f"--dimension does not apply; got {args.dimension}")
            raise UsageError(f"dimension must be one of {', '.join(map(str, offered))} for "
                             f"{model.name}; got {args.dimension}")
        options["dimension"] = dimension
    run = simulate(t_end=t_end, **options)
    from continuation.dde.simulation import Simulation   # numpy: only when a run is made
    if isinstance(run, Simulation):
        summary = run.summary()
        if args.plot:
            run.plot(args.plot)
    else:  # models whose simulation is not a delay system (tip growth) return a summary
        summary = run
        if args.plot and hasattr(model, "plot_simulation"):
            model.plot_simulation(run, args.plot)
    if args.json:
        emit_json(summary)
    else:
        keys = [k for k in ("verdict", "settled", "message", "period", "amplitude", "growth_rate",
                            "orbit", "time_units") if k in summary]
        if not keys:  # a summary of another shape (tip growth): its scalar entries
            keys = [k for k, v in summary.items()
                    if isinstance(v, (int, float, str)) and not isinstance(v, bool)]
        for key in keys:
            print(f"{key:>12}: {summary[key]}")
    return 0
