"""``fourdof report VEHICLE -o report.html [--ay 1.2] [--speed V | --radius R]``: the HTML report."""

from __future__ import annotations

import argparse

from . import _common


def register(sub) -> None:
    p = sub.add_parser("report", help="self-contained HTML report of a car",
                       description="Write one self-contained HTML file: the car's data, the force "
                                   "path at a chosen point, the sweep plots, the convergence "
                                   "evidence of every point and the model's limits.")
    _common.add_vehicle(p)
    p.add_argument("-o", "--output", required=True, metavar="FILE.html", help="the HTML file to write")
    p.add_argument("--ay", type=float, default=None, metavar="G",
                   help="lateral acceleration of the force-path point [g] (default 1.0, or 80 %% "
                        "of the limit when that is lower)")
    from ..analyses.cli_args import add_sweep_args

    add_sweep_args(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..analyses.cli_args import sweep_setup
    from ..report import build_report

    spec, kw, options = sweep_setup(args)
    vehicle = _common.load(args)
    rep = build_report(vehicle, ay_g=args.ay, spec=spec, options=options, progress=True, **kw)
    rep.write(args.output)
    if rep.note:
        print(rep.note)
    print(f"wrote {args.output} ({len(rep.html) / 1024:.0f} kB; {len(rep.sweep.points)} sweep points, "
          f"limit {rep.sweep.limit['lateral_acceleration_g']:.3f} g)")
    return 0
