"""``fourdof ggv VEHICLE --speeds 10:90:5 -o ggv.parquet [--csv]``: the g-g-V envelope, as the
lap-time table ``v_mps, ax_max_mps2, ax_min_mps2, ay_max_mps2`` and as polar data ρ(V, θ)."""

from __future__ import annotations

import argparse
import sys

from ..envelope_ranges import parse_speeds
from ..errors import InputError
from . import _common
from .gg import add_envelope_args, check_envelope_args


def register(sub) -> None:
    p = sub.add_parser("ggv", help="g-g-V envelope over speeds: the lap-time table and polar data",
                       description="The g-g envelope (fourdof gg) at each speed; write the table "
                                   "lap-time tools read (v_mps, ax_max_mps2 at θ = 90, "
                                   "ax_min_mps2 at θ = -90, ay_max_mps2 at θ = 0, with each "
                                   "limit's cause) as Parquet (CSV with --csv), and the polar "
                                   "data ρ(V, θ) with --polar.")
    _common.add_vehicle(p)
    p.add_argument("--speeds", required=True, metavar="FIRST:LAST:STEP",
                   help="speeds [m/s]: FIRST:LAST:STEP (e.g. 10:90:5) or a list (20,40,60)")
    add_envelope_args(p)
    p.add_argument("-o", "--output", default=None, metavar="FILE",
                   help="write the lap-time table (Parquet; CSV with --csv)")
    p.add_argument("--polar", default=None, metavar="FILE",
                   help="write the polar data ρ(V, θ), one row per speed and direction "
                        "(Parquet; CSV with --csv)")
    p.add_argument("--csv", action="store_true", help="write CSV instead of Parquet")
    p.add_argument("--json", nargs="?", const="-", default=None, metavar="FILE",
                   help="write everything as JSON (to stdout, or to FILE)")
    p.add_argument("--plot", default=None, metavar="FILE.png",
                   help="save the per-speed envelopes and the table as a plot")
    p.set_defaults(func=run, check=check)


def check(args: argparse.Namespace) -> None:
    """The arguments, without the engine (``fourdof.cli.main`` calls it before :func:`run`)."""
    parse_speeds(args.speeds)
    check_envelope_args(args, quadrants=True)
    if args.polar and args.output and args.polar == args.output:
        raise InputError(f"--polar: '{args.polar}' is the -o/--output file too, expected "
                         "another file")


def run(args: argparse.Namespace) -> int:
    from ..analyses.envelope import ggv_envelope, parquet_bytes
    from ..io import dumps_json, figure_bytes, write_outputs

    vehicle = _common.load(args)
    res = ggv_envelope(vehicle, parse_speeds(args.speeds), args.directions,
                       tolerance_g=args.tolerance_g, mirror=args.mirror, progress=True)

    def encode(frame):
        return frame.to_csv(index=False) if args.csv else parquet_bytes(frame)

    files: dict[str, str | bytes] = {}
    if args.output:
        files[args.output] = encode(res.table_frame())
    if args.polar:
        files[args.polar] = encode(res.polar_frame())
    if args.json == "-":
        sys.stdout.write(dumps_json(res.to_dict()) + "\n")
    elif args.json:
        files[args.json] = dumps_json(res.to_dict()) + "\n"
    if args.plot:
        import matplotlib.pyplot as plt

        fig = res.plot()
        try:
            files[args.plot] = figure_bytes(fig, args.plot)
        finally:
            plt.close(fig)
    if files:
        write_outputs(files)
    if args.json != "-":
        print(res.table())
        for target in files:
            print(f"wrote {target}")
    return 0
