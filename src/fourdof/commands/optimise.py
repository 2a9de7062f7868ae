"""``fourdof optimise VEHICLE --vary KEY=RANGE|INVENTORY ... --target M=V±T --maximise M``."""

from __future__ import annotations

import argparse

from ..errors import InputError
from . import _common


def register(sub) -> None:
    p = sub.add_parser("optimise",
                       help="find the setup that meets balance targets and maximises an "
                            "objective, from ranges and the parts on the truck",
                       description="Vary vehicle-file keys over ranges (KEY=MIN:MAX) or "
                                   "inventories (KEY=A,B,C; units allowed), meet every "
                                   "--target, maximise/minimise the objectives (several: the "
                                   "Pareto set). Metrics come from a point (--ay with --radius "
                                   "or --speed) or, without --ay, from a sweep to the limit. "
                                   "Writes the chosen setup as a vehicle file (-o) and explains "
                                   "it with the balance audit against the base car.")
    p.add_argument("vehicle", help="base vehicle TOML file")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a key of the base car (repeatable)")
    p.add_argument("--plan", default=None, metavar="PLAN.toml",
                   help="take the parameters, the analysis and the [optimise] table from a plan")
    p.add_argument("--vary", action="append", default=[], metavar="KEY=MIN:MAX|A,B,C",
                   help="a key to vary: a range or an inventory (repeatable)")
    p.add_argument("--target", action="append", default=[], metavar="METRIC=VALUE±TOL",
                   help="a target band, e.g. lateral_load_transfer_front_share=0.50±0.02 "
                        "(or +-, or LO..HI; repeatable)")
    p.add_argument("--maximise", "--maximize", action="append", default=[], metavar="METRIC")
    p.add_argument("--minimise", "--minimize", action="append", default=[], metavar="METRIC")
    p.add_argument("--ay", type=float, default=None, metavar="G",
                   help="evaluate each setup at this lateral acceleration [g] (with --radius, "
                        "default 50 m, or --speed); without it, a sweep to the limit")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--radius", type=float, default=None, metavar="M")
    g.add_argument("--speed", type=float, default=None, metavar="M_S")
    p.add_argument("--trials", type=int, default=None, help="trials (default 100)")
    p.add_argument("--seed", type=int, default=None, help="optimiser seed (default 0)")
    p.add_argument("-o", "--output", default=None, metavar="SETUP.toml",
                   help="write the chosen setup as a vehicle file")
    p.add_argument("--no-explain", action="store_true",
                   help="skip the balance audit of the chosen setup against the base car")
    _common.add_outputs(p, plot=False)
    p.set_defaults(func=run, check=check)


def check(args: argparse.Namespace) -> None:
    """The arguments, without the engine (``fourdof.cli.main`` calls it before :func:`run`):
    the parameters' source, the evaluation point, the trial count."""
    if args.plan and args.vary:
        raise InputError("give the parameters by --plan or by --vary, not both")
    if not args.plan and not args.vary:
        raise InputError("give at least one --vary KEY=MIN:MAX or KEY=A,B,C (or --plan)")
    _common.check_finite(args, "ay", "radius", "speed")
    if args.trials is not None and args.trials < 1:
        raise InputError(f"--trials: found {args.trials}, expected at least 1")


def _plan_from_args(args: argparse.Namespace):
    from ..explore.optimise import parse_vary
    from ..explore.plan import load_plan, parse_plan

    extra = [parse_vary(v) for v in args.vary]
    if args.plan:
        return load_plan(args.plan)
    if args.ay is not None:
        point = {"name": "point", "ay_g": args.ay}
        if args.speed is not None:
            point["speed_m_s"] = args.speed
        else:
            point["radius_m"] = 50.0 if args.radius is None else args.radius
        analysis = {"type": "points", "point": [point]}
    else:
        analysis = {"type": "sweep"}
        if args.speed is not None:
            analysis["speed_m_s"] = args.speed
        else:
            analysis["radius_m"] = 50.0 if args.radius is None else args.radius
    return parse_plan({"parameter": extra, "analysis": analysis, "design": {}},
                      source="the --vary arguments")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..explore.optimise import optimise, parse_target
    from ..vehicle.loader import parse_set_options

    if not Path(args.vehicle).is_file():
        raise InputError(f"vehicle file '{args.vehicle}' not found", key="VEHICLE")
    plan = _plan_from_args(args)
    cfg = dict(plan.optimise)
    targets = [parse_target(t, where=f"{plan.source} [optimise] target")
               for t in cfg.get("target", [])] + [parse_target(t) for t in args.target]
    maximise = list(cfg.get("maximise", [])) + args.maximise
    minimise = list(cfg.get("minimise", [])) + args.minimise
    base = parse_set_options(args.overrides)
    res = optimise(args.vehicle, plan, targets=targets, maximise=maximise, minimise=minimise,
                   trials=args.trials, seed=args.seed, base_overrides=base)
    out = {"optimise": res.to_dict()}
    quiet = args.json == "-"
    if not quiet:
        print(res.table())
    if res.chosen is not None and args.output:
        from ..explore.setup_file import write_setup

        write_setup(args.vehicle, res.overrides, args.output, base_overrides=base)
        if not quiet:
            print(f"wrote setup {args.output} (loads back and solves identically)")
    if res.chosen is not None and not args.no_explain:
        from ..analyses.compare import compare
        from ..vehicle.loader import load_vehicle

        base_car = load_vehicle(args.vehicle, overrides=base or None)
        chosen_car = load_vehicle(args.vehicle, overrides={**base, **res.overrides})
        a = plan.analysis
        if a["type"] == "envelope":  # the envelopes' audit: where the limits and causes moved
            from ..analyses.envelope_compare import compare_envelopes

            audit = compare_envelopes(base_car, chosen_car, a["speed_m_s"], a["directions"],
                                      braking_g=a["braking_g"], changes=res.overrides)
            why = "why (the g-g envelopes, chosen setup against the base car):"
        else:
            audit = compare(base_car, chosen_car, changes=res.overrides, ay_ref_g=args.ay)
            why = "why (balance audit, chosen setup against the base car):"
        out["audit"] = audit.to_dict()
        if not quiet:
            print("\n" + why)
            print(audit.table())
    _common.emit_json(args.json, out)
    _common.emit_csv(args.csv, res.trials)
    if args.csv and not quiet:
        print(f"wrote CSV {args.csv}")
    return 0 if res.met or not targets else 3
