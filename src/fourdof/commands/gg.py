"""``fourdof gg VEHICLE --speed 40 [--directions 72]``: the g-g envelope at one speed, with the
cause of every limit."""

from __future__ import annotations

import argparse
import math

from ..envelope_ranges import DEFAULT_DIRECTIONS, check_directions, check_speed
from ..errors import InputError
from ..sweep_ranges import TOLERANCE_G
from . import _common

#: the coarsest limit tolerance the command accepts [g]
MAX_TOLERANCE_G = 0.05


def add_envelope_args(p: argparse.ArgumentParser) -> None:
    """--directions, --mirror and --tolerance-g (``fourdof gg`` and ``fourdof ggv``)."""
    p.add_argument("--directions", type=int, default=DEFAULT_DIRECTIONS, metavar="N",
                   help=f"directions of the g-g plane, 360/N deg apart from θ = 0 (a left turn; "
                        f"90 drive, -90 braking, 180 a right turn; default {DEFAULT_DIRECTIONS})")
    p.add_argument("--mirror", action="store_true",
                   help="solve the directions with a_y >= 0 only and mirror the others (a "
                        "left/right symmetric car only)")
    p.add_argument("--tolerance-g", type=float, default=TOLERANCE_G, metavar="G",
                   help=f"the limit's tolerance on |a| [g] (default {TOLERANCE_G:g}, the lateral "
                        "limit search's)")


def check_envelope_args(args: argparse.Namespace, *, quadrants: bool = False) -> None:
    check_directions(args.directions, quadrants=quadrants, mirror=args.mirror)
    t = args.tolerance_g
    if not (math.isfinite(t) and 0 < t <= MAX_TOLERANCE_G):
        raise InputError(f"--tolerance-g: found {t:g}, expected a tolerance in (0, "
                         f"{MAX_TOLERANCE_G:g}] g")


def register(sub) -> None:
    p = sub.add_parser("gg", help="g-g envelope at one speed, with the cause of every limit",
                       description="Take each direction of combined lateral and longitudinal "
                                   "acceleration (a_y = ρ cos θ, a_x = ρ sin θ) at a constant "
                                   "speed to its limit; print θ, a_x, a_y and the limit's cause.")
    _common.add_vehicle(p)
    p.add_argument("--speed", type=float, required=True, metavar="M_S", help="speed [m/s]")
    add_envelope_args(p)
    _common.add_outputs(p)
    p.add_argument("-o", "--output", default=None, metavar="FILE.json",
                   help="write the JSON to FILE (as --json FILE)")
    p.set_defaults(func=run, check=check)


def check(args: argparse.Namespace) -> None:
    """The arguments, without the engine (``fourdof.cli.main`` calls it before :func:`run`)."""
    check_speed(args.speed)
    check_envelope_args(args)
    if args.output and args.json is not None:
        raise InputError("-o/--output: the JSON goes to one place, expected -o FILE or --json "
                         "[FILE], not both")


def run(args: argparse.Namespace) -> int:
    from ..analyses.envelope import gg_envelope

    vehicle = _common.load(args)
    env = gg_envelope(vehicle, args.speed, args.directions, tolerance_g=args.tolerance_g,
                      mirror=args.mirror, progress=True)
    if args.output:
        args.json = args.output
    return _common.emit_result(args, env)
