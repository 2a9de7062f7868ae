"""``fourdof report VEHICLE -o report.html [--ay 1.2] [--speed V | --radius R]
[--compare CHANGED.toml] [--compare-set KEY=VALUE]``: the HTML report (with the balance audit
of a change when asked)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import InputError
from . import _common
from .cli_args import check_positive_ay, check_sweep_args


def register(sub) -> None:
    p = sub.add_parser("report", help="self-contained HTML report of a car",
                       description="Write one self-contained HTML file: the car's data, the force "
                                   "path at a chosen point, the sweep plots, the convergence "
                                   "evidence of every point and the model's limits.")
    _common.add_vehicle(p)
    p.add_argument("-o", "--output", required=True, metavar="FILE.html", help="the HTML file to write")
    p.add_argument("--ay", type=float, default=None, metavar="G",
                   help="lateral acceleration of the force-path point [g] (default 1.0, or 80 %% "
                        "of the limit when that is lower); the comparison's reference point too")
    p.add_argument("--compare", default=None, metavar="CHANGED.toml",
                   help="add the balance audit of a change (what 'fourdof compare' prints): the "
                        "changed car's vehicle file (the --set overrides apply to both cars)")
    p.add_argument("--compare-set", dest="compare_overrides", action="append", default=[],
                   metavar="KEY=VALUE",
                   help="add the balance audit of a change: override a key of the changed car "
                        "(VEHICLE, or --compare's file, with --set and these; repeatable)")
    p.add_argument("--gg", nargs="?", const=0.0, type=float, default=None, metavar="SPEED",
                   help="add the g-g envelope at SPEED [m/s] (without a value: at the force-path "
                        "point's speed), for both cars with --compare/--compare-set")
    p.add_argument("--gg-directions", type=int, default=24, metavar="N",
                   help="directions of the g-g envelope (default 24, a multiple of 4)")
    from .cli_args import add_sweep_args

    add_sweep_args(p)
    p.set_defaults(func=run, check=check)


def check(args: argparse.Namespace) -> None:
    """The arguments, without the engine (``fourdof.cli.main`` calls it before :func:`run`)."""
    check_positive_ay(args)
    check_sweep_args(args)
    if args.gg is not None:
        from ..envelope_ranges import check_directions, check_speed

        if args.gg != 0.0:
            check_speed(args.gg, "--gg")
        check_directions(args.gg_directions, name="--gg-directions", quadrants=True)


def run(args: argparse.Namespace) -> int:
    from ..report import build_report
    from .cli_args import sweep_setup

    spec, kw, options = sweep_setup(args)
    vehicle = _common.load(args)
    changed, changes = None, None
    if args.compare is not None or args.compare_overrides:
        from ..vehicle.loader import load_vehicle, parse_set_options

        changes = parse_set_options(args.compare_overrides)
        if args.compare is not None and not Path(args.compare).exists():
            raise InputError(f"vehicle file '{args.compare}' not found", key="--compare")
        both = parse_set_options(args.overrides) if args.overrides else {}
        changed = load_vehicle(args.compare or args.vehicle, overrides={**both, **changes} or None)
    rep = build_report(vehicle, ay_g=args.ay, spec=spec, options=options, progress=True,
                       changed=changed, changes=changes, gg_speed_m_s=args.gg,
                       gg_directions=args.gg_directions, **kw)
    rep.write(args.output)
    if rep.note:
        print(rep.note)
    print(f"wrote {args.output} ({len(rep.html) / 1024:.0f} kB; {len(rep.sweep.points)} sweep points, "
          f"limit {rep.sweep.limit['lateral_acceleration_g']:.3f} g"
          + (f"; comparison: {rep.comparison.direction}" if rep.comparison is not None else "")
          + ")")
    return 0
