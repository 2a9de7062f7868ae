"""The ``fourdof`` command line: one subcommand per module in ``fourdof.commands``.

Each command module exposes ``register(subparsers)`` which adds its parser and
sets ``func`` to a callable taking the parsed arguments and returning an exit
code. User errors (``FourDofError``) print one line and exit non-zero, never a
traceback; bad arguments exit 2.

The start is fast: :data:`COMMANDS` names each command's module and one-line help, and
only the module of the command chosen is imported (``fourdof --help`` imports none, so
neither the engine nor numpy); a command module imports the engine inside its ``run``.
A command's ``check(args)`` (its parser default ``check``) refuses a bad argument value first,
at the engine's own bounds (``fourdof.solve_ranges``, ``fourdof.sweep_ranges``) but without the
engine, so an argument error is as fast as ``--help``.
"""

from __future__ import annotations

import signal
import sys


def _interrupted_at_start(signum: int, frame: object) -> None:
    """Ctrl-C while this module's own imports run (argparse, the path helpers: about 0.1-0.3 s,
    before :func:`main` is reached): the same one line as later, exit 130, no traceback."""
    sys.stderr.write("fourdof: interrupted\n")
    raise SystemExit(130)


if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
    signal.signal(signal.SIGINT, _interrupted_at_start)  # main() puts Python's own back

import argparse  # noqa: E402  (after the handler: Ctrl-C from here on is one line)
import importlib  # noqa: E402

from . import __version__  # noqa: E402
from .errors import FourDofError, RunInterrupted  # noqa: E402
from .io import name_too_long  # noqa: E402

if "__mp_main__" in sys.modules:
    # a worker process that multiprocessing spawned for this command (explore's local Dask
    # workers): it imports the command's main module first thing, long before Dask's worker
    # preload runs. A terminal's Ctrl-C reaches it too; the parent handles it and stops it.
    signal.signal(signal.SIGINT, signal.SIG_IGN)

#: command name -> (its module, its one-line help in ``fourdof --help``), in the order listed;
#: a module is imported only when its command is chosen (tests/test_cli_start.py checks that
#: each module's own help is the one here)
COMMANDS: dict[str, tuple[str, str]] = {
    "blocks": ("fourdof.commands.blocks", "print which block owns which output"),
    "tire": ("fourdof.commands.tire", "evaluate or plot a .tir tyre"),
    "check": ("fourdof.commands.check", "validate a vehicle file and print a static summary"),
    "kinematics": ("fourdof.commands.kinematics",
                   "alignment, travel sweeps and roll-centre migration of one axle"),
    "solve": ("fourdof.commands.solve",
              "solve one quasi-steady point: steady cornering, or braking / accelerating with --ax"),
    "sweep": ("fourdof.commands.sweep", "ISO 4138 steady-state circular test to the limit"),
    "compare": ("fourdof.commands.compare", "balance audit: base vs changed car on the same points"),
    "sensitivity": ("fourdof.commands.sensitivity", "balance vs one or two setup parameters"),
    "ymd": ("fourdof.commands.ymd", "yaw moment diagram (moment method) at constant speed"),
    "gg": ("fourdof.commands.gg", "g-g envelope at one speed, with the cause of every limit"),
    "ggv": ("fourdof.commands.ggv",
            "g-g-V envelope over speeds: the lap-time table and polar data"),
    "report": ("fourdof.commands.report", "self-contained HTML report of a car"),
    "ladder": ("fourdof.commands.ladder",
               "convergence ladder: 4 passes x 3 lateral accelerations, ownership check"),
    "audit": ("fourdof.commands.audit", "calibration audit: the lesson's cues as PASS/FAIL checks"),
    "explore": ("fourdof.commands.explore",
                "run a plan of many setups (designs of experiments) and summarise the results"),
    "optimise": ("fourdof.commands.optimise",
                 "find the setup that meets balance targets and maximises an objective, from "
                 "ranges and the parts on the truck"),
    "serve": ("fourdof.commands.serve", "live setup workbench in the browser (local server)"),
}
#: build_parser(ALL): every command's own parser (each module imported)
ALL = object()


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit code 2."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def chosen_command(argv: list[str]) -> str | None:
    """The command ``argv`` names: its first word that is not an option (the top-level options,
    ``-h`` and ``--version``, take no value); None when it names none."""
    for word in argv:
        if word == "--":
            return None
        if not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


def build_parser(command=ALL) -> argparse.ArgumentParser:
    """The parser, with the full parser of ``command`` (a name in :data:`COMMANDS`, or
    :data:`ALL`) and, for every other command, a stand-in that carries only its name and help
    (no import of its module)."""
    parser = _Parser(prog="fourdof",
                     description="Steady-state four-DOF handling model of a racing car.")
    parser.add_argument("--version", action="version", version=f"fourdof {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, (module, help_text) in COMMANDS.items():
        if command is ALL or name == command:
            importlib.import_module(module).register(sub)
        else:
            sub.add_parser(name, help=help_text, add_help=False)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if signal.getsignal(signal.SIGINT) is _interrupted_at_start:
        signal.signal(signal.SIGINT, signal.default_int_handler)  # Ctrl-C is KeyboardInterrupt
    try:  # Ctrl-C while the commands are imported: one line, exit 130, no traceback
        parser = build_parser(chosen_command(argv))
        args = parser.parse_args(argv)
    except KeyboardInterrupt:
        print("fourdof: interrupted", file=sys.stderr)
        return 130
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    from .commands import _common

    try:
        # the command's arguments (ranges, finiteness, choices, combinations), then its output
        # paths, are refused before it imports the engine or computes anything
        if getattr(args, "check", None):
            args.check(args)
        _common.check_outputs(args)
        if args.command == "explore":  # Ctrl-C is this process's, not each worker's
            with _common.quiet_local_workers():
                return int(args.func(args) or 0)
        return int(args.func(args) or 0)
    except FourDofError as exc:
        print(f"fourdof {args.command}: {exc}", file=sys.stderr)
        return getattr(exc, "exit_code", 1)
    except BrokenPipeError:
        return 0
    except RunInterrupted as exc:  # the run says what it kept
        print(f"fourdof {args.command}: {exc}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print(_common.interrupted_message(args), file=sys.stderr)
        return 130
    except OSError as exc:  # a path no file system can name, wherever it was opened
        refusal = name_too_long(exc)
        if refusal is None:
            raise
        print(f"fourdof {args.command}: {refusal}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
