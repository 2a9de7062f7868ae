"""``fourdof solve VEHICLE --ay 1.3 [--speed 30 | --radius 60] [--ax -0.8]``: one
quasi-steady point (steady cornering, or braking / accelerating with ``--ax``)."""

from __future__ import annotations

import argparse
import math

from ..errors import ConvergenceError, InputError
from ..solve_ranges import check_point_signs
from ..sweep_ranges import MAX_CAP_G, STANDARD_GRAVITY_M_S2
from . import _common


def register(sub) -> None:
    p = sub.add_parser("solve", help="solve one quasi-steady point: steady cornering, or "
                       "braking / accelerating with --ax",
                       description="Solve one quasi-steady point and print the force-path "
                                   "summary (ay, ax in g; speed m/s; radius m). With --ax, "
                                   "--ay 0 with --speed is a straight.")
    _common.add_vehicle(p)
    p.add_argument("--ay", type=float, default=None, help="lateral acceleration [g] (left turn +)")
    p.add_argument("--speed", type=float, default=None, help="speed [m/s]")
    p.add_argument("--radius", type=float, default=None, help="path radius [m] (left turn +)")
    p.add_argument("--ax", type=float, default=None,
                   help="longitudinal acceleration along the path [g] (< 0 braking)")
    _common.add_solver(p)
    p.add_argument("--json", nargs="?", const="-", default=None, metavar="FILE",
                   help="write the result as JSON (stdout, or FILE)")
    p.add_argument("--no-history", action="store_true", help="leave the residual history out")
    p.add_argument("--allow-unconverged", action="store_true",
                   help="print a flagged result instead of failing when a point does not converge")
    p.set_defaults(func=run, check=check)


def check(args: argparse.Namespace) -> None:
    """The arguments, without the engine (``fourdof.cli.main`` calls it before :func:`run`)."""
    given = [f"--{n}" for n in ("ay", "speed", "radius") if getattr(args, n) is not None]
    if len(given) != 2:
        raise InputError("give exactly two of --ay, --speed and --radius (got "
                         + (", ".join(given) if given else "none") + ")")
    _common.check_operating_point(args.ay, args.speed, args.radius)
    if args.ax is not None and not (math.isfinite(args.ax) and abs(args.ax) <= MAX_CAP_G):
        raise InputError(f"--ax: found {args.ax:g}, expected a magnitude up to {MAX_CAP_G:g} g")
    ay = None if args.ay is None else args.ay * STANDARD_GRAVITY_M_S2
    straight = args.ax is not None and args.ay == 0.0 and args.speed is not None
    try:
        if not straight:
            check_point_signs(ay, args.speed, args.radius)
    except InputError as exc:
        raise _common.flagged(exc, "ay") from None
    _common.check_solver_args(args)


def run(args: argparse.Namespace) -> int:
    from ..solver import solve

    vehicle = _common.load(args)
    kw = _common.solver_kwargs(args)
    method = kw.pop("method")
    try:
        res = solve(vehicle, ay=_common.g_to_si(args.ay), speed=args.speed, radius=args.radius,
                    ax=_common.g_to_si(args.ax), method=method,
                    raise_on_failure=not args.allow_unconverged, **kw)
    except ConvergenceError as exc:
        if args.json and exc.result is not None:
            _common.emit_json(args.json, exc.result.to_dict(history=not args.no_history))
        raise
    if args.json:
        _common.emit_json(args.json, res.to_dict(history=not args.no_history))
        if args.json != "-":
            print(res.summary())
    else:
        print(res.summary())
    return 0 if res.converged else 3
