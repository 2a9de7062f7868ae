"""Arguments and output shared by the CLI commands (vehicle, --set, operating point, outputs)."""

from __future__ import annotations

import argparse
import contextlib
import logging
import math
import signal
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

from ..errors import InputError
from ..io import dumps_json, save_figure, write_atomic, write_json
from ..solve_ranges import check_solve_options
from ..sweep_ranges import HELD_RANGE, MAX_CAP_G


def add_vehicle(p: argparse.ArgumentParser) -> None:
    p.add_argument("vehicle", help="vehicle TOML file")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a vehicle-file key, e.g. front.bar.bench_rate_N_per_m=12000 "
                        "(repeatable)")


def add_outputs(p: argparse.ArgumentParser, *, csv: bool = True, plot: bool = True) -> None:
    p.add_argument("--json", nargs="?", const="-", default=None, metavar="FILE",
                   help="write JSON (to stdout, or to FILE)")
    if csv:
        p.add_argument("--csv", default=None, metavar="FILE", help="write a tidy CSV table")
    if plot:
        p.add_argument("--plot", default=None, metavar="FILE.png", help="save a plot")


def add_solver(p: argparse.ArgumentParser) -> None:
    p.add_argument("--method", choices=("newton", "fixed-point"), default="newton")
    p.add_argument("--relaxation", type=float, default=1.0,
                   help="fixed-point relaxation factor in (0, 1]")
    p.add_argument("--tolerance", type=float, default=1e-9,
                   help="tolerance on the scaled residuals (default 1e-9)")
    p.add_argument("--max-iterations", type=int, default=None)
    p.add_argument("--freeze-motion-ratio", action="store_true",
                   help="hold every installation ratio at its static value")
    p.add_argument("--aligning-moment", action="store_true",
                   help="include the tyres' aligning moments in the yaw balance")
    p.add_argument("--drive", choices=("reported", "combined"), default="reported",
                   help="'combined': the driven tyres carry the drive force that holds speed, "
                        "with combined slip (default: the drive force is only reported)")
    p.add_argument("--aero", choices=("constant", "map"), default="constant",
                   help="'map': downforce and drag from the vehicle file's [aero.map] at the "
                        "solved ride heights (default: the constant [aero] coefficients)")


def flagged(exc: InputError, default: str) -> InputError:
    """``exc`` (an engine field's refusal, ``key`` the field) as the refusal of its flag."""
    flag = f"--{(exc.key or default).replace('_', '-')}"
    return InputError(f"{flag}: {exc.detail}")


def check_finite(args: argparse.Namespace, *names: str) -> None:
    """Refuse a NaN or infinite value of any of the flags ``names`` (``dest`` names)."""
    for name in names:
        v = getattr(args, name, None)
        if isinstance(v, float) and not math.isfinite(v):
            raise InputError(f"--{name.replace('_', '-')}: found {v}, expected a finite number")


def check_solver_args(args: argparse.Namespace) -> None:
    """Refuse solver arguments (``add_solver``, or the subset a command has) that cannot mean
    what they say: one sentence naming the flag, exit 2. The ranges and choices are
    ``SolveOptions``'s own (``fourdof.solve_ranges``), checked here without the engine."""
    check_finite(args, "relaxation", "tolerance")
    given = {k: v for k, v in _solver_fields(args).items()
             if v is not _ABSENT and k in _CHECKED_FIELDS}
    try:
        check_solve_options(**given)
    except InputError as exc:
        raise flagged(exc, "solver") from None


_ABSENT = object()
_SOLVER_FIELDS = ("method", "relaxation", "tolerance", "max_iterations", "freeze_motion_ratio",
                  "aligning_moment", "drive", "aero")
#: the fields with a range or a choice
_CHECKED_FIELDS = ("method", "relaxation", "tolerance", "max_iterations", "drive", "aero")


def _solver_fields(args: argparse.Namespace) -> dict:
    """The SolveOptions fields the command's arguments carry (``_ABSENT`` where it has none)."""
    return {k: getattr(args, k, _ABSENT) for k in _SOLVER_FIELDS}


def check_operating_point(ay_g: float | None, speed_m_s: float | None,
                          radius_m: float | None) -> None:
    """Refuse an operating point outside the physical ranges the sweeps use (one sentence).

    |ay| up to the sweeps' highest cap [g]; speed [m/s] and |radius| [m] in the ranges of the
    constant-speed and constant-radius tests (``fourdof.sweep_ranges.HELD_RANGE``).
    """
    checks = (("--ay", ay_g, (0.0, MAX_CAP_G), "g"),
              ("--speed", speed_m_s, HELD_RANGE["constant_speed"], "m/s"),
              ("--radius", radius_m, HELD_RANGE["constant_radius"], "m"))
    for flag, v, (lo, hi), unit in checks:
        if v is None:
            continue
        if not (math.isfinite(v) and lo <= abs(v) <= hi):
            raise InputError(f"{flag}: found {v:g}, expected a magnitude from {lo:g} to {hi:g} "
                             f"{unit}")


def solver_kwargs(args: argparse.Namespace) -> dict:
    check_solver_args(args)
    return {k: v for k, v in _solver_fields(args).items() if v is not _ABSENT}


def load(args: argparse.Namespace, path: str | None = None):
    """The vehicle the arguments name (with their --set overrides). Output paths were checked
    by ``fourdof.cli.main`` (:func:`check_outputs`) before the command ran."""
    from ..vehicle.loader import load_vehicle, parse_set_options

    overrides = parse_set_options(args.overrides) if getattr(args, "overrides", None) else None
    p = path or args.vehicle
    if not Path(p).exists():
        raise InputError(f"vehicle file '{p}' not found", key="VEHICLE")
    vehicle = load_vehicle(p, overrides=overrides)
    print_warnings(vehicle)
    return vehicle


def print_warnings(vehicle) -> None:
    """The loader's warnings of ``vehicle`` (a small roll stability margin), one line each on
    standard error, naming the file."""
    for w in vehicle.warnings:
        sys.stderr.write(f"warning: {vehicle.source_file}: {w}\n")


#: argument names (``dest``) that hold an output file path (``polar``: ggv's polar data);
#: ``--json`` without a file ("-") and the boolean ``--json`` or ``--csv`` of some commands
#: are not paths
OUTPUT_ARGS = ("json", "csv", "plot", "output", "polar")


def check_outputs(args: argparse.Namespace) -> None:
    """Refuse, right after argument parsing and before any computation, an output path that
    cannot be written (``fourdof.io.check_output_path``: one sentence naming the path, exit
    code 2, nothing left behind). A command whose ``-o`` names a folder sets the parser
    default ``output_is_directory=True`` and gets ``fourdof.io.check_output_dir`` instead."""
    from ..io import check_output_dir, check_output_path

    for name in OUTPUT_ARGS:
        target = getattr(args, name, None)
        if isinstance(target, str) and target != "-":
            flag = "-o/--output" if name == "output" else f"--{name}"
            folder = name == "output" and getattr(args, "output_is_directory", False)
            try:
                (check_output_dir if folder else check_output_path)(target)
            except InputError as exc:
                raise InputError(f"{flag}: {exc}") from None


def emit_json(target: str | None, obj) -> None:
    if target is None:
        return
    if target == "-":
        sys.stdout.write(dumps_json(obj) + "\n")
    else:
        write_json(target, obj)


def emit_csv(target: str | None, frame) -> None:
    if target:
        write_atomic(target, frame.to_csv(index=False))


def emit_plot(target: str | None, fig) -> None:
    if target:
        save_figure(fig, target)


def g_to_si(ay_g: float | None) -> float | None:
    """``ay_g`` [g] in m/s^2."""
    from ..conventions import G0  # here, so that a command's arguments are read without numpy

    return None if ay_g is None else ay_g * G0


def emit_set(*, json_target: str | None = None, obj=None, csv_target: str | None = None,
             frame=None, plot_target: str | None = None, figure=None) -> None:
    """Write a command's outputs as one set (``fourdof.io.write_outputs``): JSON (``"-"``:
    to stdout) of ``obj``, the CSV of ``frame()`` and the plot of ``figure()`` (callables,
    run only when their output is asked for) are all rendered and written to temporaries
    first, then renamed, so an interrupted run never leaves a new JSON beside the previous
    run's plot."""
    from ..io import figure_bytes, write_outputs

    files: dict[str, str | bytes] = {}
    if json_target == "-":
        sys.stdout.write(dumps_json(obj) + "\n")
    elif json_target:
        files[json_target] = dumps_json(obj) + "\n"
    if csv_target:
        files[csv_target] = frame().to_csv(index=False)
    if plot_target:
        import matplotlib.pyplot as plt

        fig = figure()
        try:
            files[plot_target] = figure_bytes(fig, plot_target)
        finally:
            plt.close(fig)
    if files:
        write_outputs(files)


def emit_result(args: argparse.Namespace, res) -> int:
    """Write an analysis result as the arguments ask (--json, --csv, --plot) as one set
    (``emit_set``), then print its table."""
    emit_set(json_target=args.json, obj=res.to_dict() if args.json else None,
             csv_target=getattr(args, "csv", None), frame=res.to_pandas,
             plot_target=getattr(args, "plot", None), figure=res.plot)
    if args.json != "-":
        print(res.table())
        for what, target in (("JSON", args.json), ("CSV", getattr(args, "csv", None)),
                             ("plot", getattr(args, "plot", None))):
            if target and target != "-":
                print(f"wrote {what} {target}")
    return 0


#: the Dask worker preload that leaves Ctrl-C to the parent (``fourdof.commands._quiet_worker``)
QUIET_WORKER_PRELOAD = "fourdof.commands._quiet_worker"


@contextlib.contextmanager
def quiet_local_workers() -> Iterator[None]:
    """While it lasts, a Ctrl-C (sent by the terminal to the whole process group) stops a
    run with local Dask workers in one line: the workers this process starts take SIGINT
    quietly (``fourdof.commands._quiet_worker``, a Dask preload), and this process stops
    logging before it raises KeyboardInterrupt and closes the cluster."""
    import dask

    # a worker ended while computing (the cluster closes it after a grace time) leaves its
    # semaphores to multiprocessing's resource tracker, which frees them and warns; the
    # tracker process takes this process's -W options when it starts
    quiet = "ignore::UserWarning:multiprocessing.resource_tracker"
    if quiet not in sys.warnoptions:
        sys.warnoptions.append(quiet)
    preload = list(dask.config.get("distributed.worker.preload", default=[]) or [])
    if QUIET_WORKER_PRELOAD not in preload:
        preload.append(QUIET_WORKER_PRELOAD)

    def stop(signum, frame):
        logging.disable(logging.CRITICAL)  # the nannies' records about ended workers
        raise KeyboardInterrupt

    main_thread = threading.current_thread() is threading.main_thread()
    before = signal.signal(signal.SIGINT, stop) if main_thread else None
    try:
        with dask.config.set({"distributed.worker.preload": preload}):
            yield
    except KeyboardInterrupt:
        # interrupted while the cluster was starting: Dask's own exit hook then fails to
        # close the half-made cluster and prints that failure after our line
        sys.unraisablehook = _quiet_dask_exit_hook(sys.unraisablehook)
        raise
    finally:
        if main_thread:
            signal.signal(signal.SIGINT, before)


def _quiet_dask_exit_hook(previous):
    """An ``sys.unraisablehook`` that drops what Dask's exit callbacks raise (a cluster
    interrupted in its start cannot be closed) and passes anything else to ``previous``."""
    def hook(unraisable):
        if not getattr(unraisable.object, "__module__", "").startswith("distributed"):
            previous(unraisable)

    return hook


def interrupted_message(args: argparse.Namespace) -> str:
    """The one line printed when a command is interrupted (Ctrl-C)."""
    command = getattr(args, "command", None)
    line = f"fourdof{f' {command}' if command else ''}: interrupted"
    # explore writes its results folder chunk by chunk (each chunk atomically): what was
    # written is kept, and the same command carries on from there
    if (command == "explore" and getattr(args, "output", None)
            and getattr(args, "summarise", None) is None):
        line += (f"; the chunks finished so far are kept in {args.output}: run the same "
                 "command again to resume")
    return line
