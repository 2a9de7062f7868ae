"""``fourdof compare BASE.toml [CHANGED.toml ...] [--set KEY=VALUE ...]``: the balance audit of a
change, or of several variants against one base (a column per variant)."""

from __future__ import annotations

import argparse

from ..errors import InputError
from . import _common
from .cli_args import check_positive_ay, check_sweep_args


def register(sub) -> None:
    p = sub.add_parser("compare", help="balance audit: base vs changed car on the same points",
                       description="Run the same ISO 4138 test on a base and a changed car and "
                                   "report the change in load-transfer split, roll, loads, steer, "
                                   "understeer gradient and limit, with a one-line verdict. "
                                   "--set changes the CHANGED car (the base file itself when only "
                                   "one file is given); --set-both changes both.")
    p.add_argument("vehicle", metavar="BASE", help="base vehicle TOML file")
    p.add_argument("changed", metavar="CHANGED", nargs="*", default=[],
                   help="changed vehicle TOML file(s) (default: BASE with the --set overrides); "
                        "with several, each is audited against BASE at one common reference "
                        "point and the table has a column per variant")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a key of the changed car, e.g. front.bar.bench_rate_N_per_m=12000 "
                        "(repeatable)")
    p.add_argument("--set-both", dest="overrides_both", action="append", default=[],
                   metavar="KEY=VALUE", help="override a key of both cars (repeatable)")
    p.add_argument("--ay", type=float, default=None, metavar="G",
                   help="reference lateral acceleration [g] (default 1.0, or 80 %% of the lower "
                        "limit when that is lower)")
    p.add_argument("--gg", type=float, default=None, metavar="SPEED",
                   help="compare the two cars' g-g envelopes at this speed [m/s] instead of the "
                        "sweep: each direction's limit and cause, the area, braking, lateral and "
                        "drive limits, and a verdict")
    p.add_argument("--directions", type=int, default=None, metavar="N",
                   help="directions of the --gg envelopes (default 24, a multiple of 4)")
    from .cli_args import add_sweep_args

    add_sweep_args(p)
    _common.add_outputs(p)
    p.set_defaults(func=run, check=check)


def check(args: argparse.Namespace) -> None:
    """The arguments, without the engine (``fourdof.cli.main`` calls it before :func:`run`)."""
    if not args.changed and not args.overrides:
        raise InputError("give a CHANGED file or at least one --set override to compare against")
    check_positive_ay(args)
    check_sweep_args(args)
    if args.directions is not None and args.gg is None:
        raise InputError("--directions: only read with --gg SPEED")
    if args.gg is not None:
        from ..envelope_ranges import check_directions, check_speed

        check_speed(args.gg, "--gg")
        check_directions(24 if args.directions is None else args.directions,
                         name="--directions", quadrants=True)
        if len(args.changed) > 1:
            raise InputError("--gg compares one CHANGED car with BASE; found "
                             f"{len(args.changed)} CHANGED files")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..analyses.compare import compare
    from ..analyses.compare_many import compare_many
    from ..vehicle.loader import load_vehicle, parse_set_options
    from .cli_args import sweep_setup

    spec, kw, options = sweep_setup(args)
    both = parse_set_options(args.overrides_both)
    changes = parse_set_options(args.overrides)
    for f in (args.vehicle, *args.changed):
        if not Path(f).exists():
            raise InputError(f"vehicle file '{f}' not found")
    base = load_vehicle(args.vehicle, overrides=both or None)
    if len(args.changed) > 1:
        cars = [load_vehicle(f, overrides={**both, **changes} or None) for f in args.changed]
        names = [Path(f).stem for f in args.changed]
        if len(set(names)) != len(names):
            names = list(args.changed)
        many = compare_many(base, cars, names, spec, ay_ref_g=args.ay,
                            changes=[changes] * len(cars), options=options, progress=True, **kw)
        return _common.emit_result(args, many)
    changed = load_vehicle((args.changed or [args.vehicle])[0],
                           overrides={**both, **changes} or None)
    if args.gg is not None:
        from ..analyses.envelope_compare import compare_envelopes

        return _common.emit_result(args, compare_envelopes(
            base, changed, args.gg, 24 if args.directions is None else args.directions,
            options=options, changes=changes, progress=True))
    res = compare(base, changed, spec, ay_ref_g=args.ay, changes=changes, options=options,
                  progress=True, **kw)
    return _common.emit_result(args, res)
