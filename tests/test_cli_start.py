"""A fast CLI start: ``fourdof --help``, ``fourdof blocks`` and argument errors import nothing
heavy, and the lazily built parser is the full one for the command chosen. A bad argument
value (a range, a NaN, a choice, a combination) is refused by the command's light ``check``,
at the same edge as the engine's own validator (``SolveOptions``, ``SweepSpec``, the sweep).

Each case runs in a fresh interpreter (what a user's ``fourdof ...`` starts with) and reports
which modules it imported.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from fourdof import cli
from fourdof.blocks import ownership_table

SRC = Path(__file__).resolve().parents[1] / "src"
#: never imported by the light paths: the numerical stack, the plotting and data libraries
HEAVY = ("numba", "scipy", "pandas", "matplotlib", "dask")
#: nor the engine (the blocks, the solver, the analyses)
ENGINE = ("fourdof.solver", "fourdof.tire", "fourdof.kinematics", "fourdof.springs",
          "fourdof.roll", "fourdof.vehicle", "fourdof.analyses", "fourdof.setups",
          "fourdof.report", "fourdof.explore", "fourdof.workbench")

_RUN = """
import json, sys
from fourdof.cli import main
try:
    code = main(sys.argv[1:])
except SystemExit as exc:
    code = exc.code
sys.stdout.flush()
print("\\nMODULES " + json.dumps(sorted(sys.modules)), file=sys.stderr)
sys.exit(code)
"""


def _run(*argv: str):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))
    p = subprocess.run([sys.executable, "-c", _RUN, *argv], capture_output=True, text=True,
                       env=env, timeout=120)
    err, _, mods = p.stderr.rpartition("\nMODULES ")
    return p.returncode, p.stdout, err, set(json.loads(mods))


def _heavy(mods: set[str]) -> list[str]:
    return sorted(m for m in mods if m.split(".")[0] in HEAVY
                  or any(m == e or m.startswith(e + ".") for e in ENGINE))


def test_help_imports_nothing_heavy_not_even_numpy():
    code, out, _, mods = _run("--help")
    assert code == 0
    for name, (_, help_text) in cli.COMMANDS.items():
        assert name in out and help_text.split()[0] in out
    assert not _heavy(mods), _heavy(mods)
    assert "numpy" not in mods
    assert not any(m.startswith("fourdof.commands.") for m in mods)  # no command module at all


def test_blocks_prints_the_ownership_table_without_the_engine():
    code, out, _, mods = _run("blocks")
    assert code == 0
    assert out.strip() == ownership_table().strip()
    assert not _heavy(mods), _heavy(mods)
    assert "numpy" not in mods
    # the one command module it runs, and no other
    assert {m for m in mods if m.startswith("fourdof.commands.")} <= {
        "fourdof.commands.blocks", "fourdof.commands._common"}


@pytest.mark.parametrize("argv", [("solve", "--no-such-flag"), ("sweep",), ("no-such-command",),
                                  ("kinematics", "car.toml", "--axle", "middle"),
                                  ("compare", "--help")])
def test_argument_errors_and_command_help_import_nothing_heavy(argv):
    code, out, err, mods = _run(*argv)
    if argv[-1] == "--help":
        assert code == 0 and "usage: fourdof" in out
    else:
        assert code == 2
        assert "error:" in err and "Traceback" not in err
    assert not _heavy(mods), _heavy(mods)


def _subparsers(parser: argparse.ArgumentParser) -> argparse._SubParsersAction:
    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))


def test_the_registry_is_every_command_with_its_own_help():
    full = _subparsers(cli.build_parser(cli.ALL))
    assert list(full.choices) == list(cli.COMMANDS)
    own = {a.dest: a.help for a in full._choices_actions}
    assert own == {name: help_text for name, (_, help_text) in cli.COMMANDS.items()}


@pytest.mark.parametrize("name", list(cli.COMMANDS))
def test_the_lazy_parser_of_a_command_is_its_full_parser(name):
    full = _subparsers(cli.build_parser(cli.ALL)).choices[name]
    lazy_parser = cli.build_parser(cli.chosen_command([name, "--json"]))
    lazy = _subparsers(lazy_parser).choices[name]
    assert lazy.format_help() == full.format_help()
    # and the top-level help is the same, stand-ins or not
    assert lazy_parser.format_help() == cli.build_parser(cli.ALL).format_help()


def test_chosen_command():
    assert cli.chosen_command(["--version"]) is None
    assert cli.chosen_command(["-h", "solve", "car.toml"]) == "solve"
    assert cli.chosen_command(["nope", "solve"]) is None
    assert cli.chosen_command([]) is None


# -- argument values: refused by a light check, at the engine's bounds -----------------------
CAR = str(Path(__file__).resolve().parents[1] / "examples" / "minimal" / "vehicle.toml")
TIR = str(Path(__file__).resolve().parent / "data" / "Generic_Pac02Tire.tir")

#: (argv, the flag the one sentence names): a range, a finiteness, a choice or a combination
#: per case, across the commands; the vehicle file is never read (the check comes first)
BAD_ARGUMENTS = [
    (("sweep", CAR, "--step", "9"), "--step"),
    (("sweep", CAR, "--cap", "0.001"), "--cap"),
    (("sweep", CAR, "--speed", "inf"), "--speed"),
    (("sweep", CAR, "--radius", "0.5"), "--radius"),
    (("sweep", CAR, "--steer", "40"), "--steer"),
    (("sweep", CAR, "--method", "secant"), "--method"),
    (("sweep", CAR, "--tolerance", "-1"), "--tolerance"),
    (("sweep", CAR, "--max-iterations", "0"), "--max-iterations"),
    (("sweep", CAR, "--relaxation", "nan"), "--relaxation"),
    (("solve", CAR, "--ay", "nan", "--radius", "50"), "--ay"),
    (("solve", CAR, "--ay", "1", "--radius", "-50"), "--ay"),
    (("solve", CAR, "--ay", "1"), "--speed"),
    (("solve", CAR, "--speed", "40", "--radius", "50", "--tolerance", "0.1"), "--tolerance"),
    (("solve", CAR, "--speed", "40", "--radius", "50", "--relaxation", "0"), "--relaxation"),
    (("compare", CAR), "CHANGED"),
    (("compare", CAR, "--set", "mass_kg=600", "--ay", "-1"), "--ay"),
    (("sensitivity", CAR, "--param", "front.bar.bench_rate_N_per_m", "--range", "1:1"),
     "--range"),
    (("sensitivity", CAR, "--param", "a.b", "--range", "1:2", "--steps", "1"), "--range"),
    (("sensitivity", CAR, "--param", "a.b", "--range", "1:2", "--param2", "c.d"), "--range2"),
    (("ymd", CAR, "--speed", "30", "--n", "2"), "--n"),
    (("ymd", CAR, "--speed", "30", "--steer-range", "-50:50"), "--steer-range"),
    (("ymd", CAR, "--speed", "-30"), "--speed"),
    (("ymd", CAR, "--speed", "30", "--method", "fixed-point"), "--method"),
    (("gg", CAR, "--speed", "0.5"), "--speed"),
    (("gg", CAR, "--speed", "nan"), "--speed"),
    (("gg", CAR, "--speed", "30", "--directions", "3"), "--directions"),
    (("gg", CAR, "--speed", "30", "--directions", "9", "--mirror"), "--directions"),
    (("gg", CAR, "--speed", "30", "--tolerance-g", "0"), "--tolerance-g"),
    (("gg", CAR, "--speed", "30", "--json", "-o", "e.json"), "-o/--output"),
    (("ggv", CAR, "--speeds", "90:10:5"), "--speeds"),
    (("ggv", CAR, "--speeds", "10:90:0"), "--speeds"),
    (("ggv", CAR, "--speeds", "0.5,10"), "--speeds"),
    (("ggv", CAR, "--speeds", "40,20"), "--speeds"),
    (("ggv", CAR, "--speeds", "10:90:5", "--directions", "10"), "--directions"),
    (("ggv", CAR, "--speeds", "10:90:5", "-o", "t.parquet", "--polar", "t.parquet"), "--polar"),
    (("report", CAR, "-o", "r.html", "--ay", "nan"), "--ay"),
    (("report", CAR, "-o", "r.html", "--step", "0"), "--step"),
    (("ladder", CAR, "--ay-points", "0.3,0.8,inf"), "--ay-points"),
    (("ladder", CAR, "--relaxation", "2"), "--relaxation"),
    (("audit", CAR, "--radius", "0"), "--radius"),
    (("explore", CAR, "plan.toml", "-o", "out", "--workers", "0"), "--workers"),
    (("explore", CAR, "plan.toml", "-o", "out", "--workers", "2", "--scheduler", "tcp://x:1"),
     "--scheduler"),
    (("explore", "--summarise", "out", "--top", "0"), "--top"),
    (("optimise", CAR, "--vary", "a.b=1:2", "--trials", "0"), "--trials"),
    (("optimise", CAR, "--vary", "a.b=1:2", "--plan", "p.toml"), "--plan"),
    (("tire", TIR, "--slip", "nan"), "--slip"),
    (("tire", TIR, "--pressure", "10"), "--pressure"),
    (("kinematics", CAR, "--roll-deg", "nan"), "--roll-deg"),
    (("kinematics", CAR, "--travel-mm", "-5"), "--travel-mm"),
    (("serve", CAR, "--port", "70000"), "--port"),
]


@pytest.mark.parametrize(("argv", "flag"), BAD_ARGUMENTS, ids=[" ".join(a[0][:1] + a[0][2:])
                                                               for a in BAD_ARGUMENTS])
def test_a_bad_argument_value_is_one_sentence_before_the_engine(argv, flag, tmp_path):
    code, out, err, mods = _run(*argv)
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"fourdof {argv[0]}") and flag in lines[0], lines[0]
    assert out == ""
    assert not _heavy(mods), _heavy(mods)
    assert "fourdof.solver" not in mods and "fourdof.analyses" not in mods


def _ns(**kw) -> argparse.Namespace:
    base = {"radius": None, "speed": None, "steer": None, "step": 0.5, "cap": 5.0,
            "method": "newton", "relaxation": 1.0, "tolerance": 1e-9, "max_iterations": None,
            "freeze_motion_ratio": False, "aligning_moment": False, "drive": "reported"}
    return argparse.Namespace(**{**base, **kw})


#: (argument, the last accepted value, the first refused one) at each bound the CLI shares
#: with the engine: SolveOptions's (fourdof.solve_ranges) and SweepSpec's (fourdof.sweep_ranges)
SOLVER_EDGES = [("tolerance", 1e-3, 1.0001e-3), ("relaxation", 1.0, 1.0001),
                ("max_iterations", 100_000, 100_001), ("max_iterations", 1, 0),
                ("method", "fixed-point", "Newton"), ("drive", "combined", "open")]
HELD_EDGES = [("radius", 1.0, 0.999), ("radius", -1.0e5, -1.0001e5), ("speed", 150.0, 150.01),
              ("steer", 30.0, 30.001), ("steer", -0.01, -0.0099)]


@pytest.mark.parametrize(("name", "good", "bad"), SOLVER_EDGES)
def test_the_cli_refuses_a_solver_option_exactly_where_solve_options_does(name, good, bad):
    from fourdof.commands import _common
    from fourdof.errors import InputError
    from fourdof.solver import SolveOptions

    SolveOptions(**{name: good})
    _common.check_solver_args(_ns(**{name: good}))
    with pytest.raises(InputError):
        SolveOptions(**{name: bad})
    with pytest.raises(InputError, match=f"^--{name.replace('_', '-')}: "):
        _common.check_solver_args(_ns(**{name: bad}))


@pytest.mark.parametrize(("name", "good", "bad"), HELD_EDGES)
def test_the_cli_refuses_a_held_value_exactly_where_sweep_spec_does(name, good, bad):
    import math

    from fourdof.analyses.sweep import SweepSpec
    from fourdof.commands.cli_args import check_test
    from fourdof.errors import InputError

    si = math.radians if name == "steer" else float
    mode = {"radius": "constant_radius", "speed": "constant_speed", "steer": "constant_steer"}
    SweepSpec(mode[name], si(good))
    check_test(_ns(**{name: good}))
    with pytest.raises(InputError):
        SweepSpec(mode[name], si(bad))
    with pytest.raises(InputError, match=f"^--{name}: "):
        check_test(_ns(**{name: bad}))


def test_the_cli_step_and_cap_bounds_are_the_sweeps():
    from fourdof import sweep_ranges as sr
    from fourdof.analyses.sweep import sweep
    from fourdof.commands.cli_args import check_test
    from fourdof.conventions import G0
    from fourdof.errors import InputError

    assert sr.STANDARD_GRAVITY_M_S2 == G0  # the light copy of standard gravity
    check_test(_ns(step=sr.MIN_STEP_M_S2, cap=sr.MIN_CAP_G))
    check_test(_ns(step=sr.MAX_STEP_M_S2, cap=sr.MAX_CAP_G))
    for bad in ({"step": sr.MIN_STEP_M_S2 * 0.99}, {"step": sr.MAX_STEP_M_S2 * 1.01},
                {"cap": sr.MIN_CAP_G * 0.99}, {"cap": sr.MAX_CAP_G * 1.01}):
        with pytest.raises(InputError, match=f"^--{next(iter(bad))}: "):
            check_test(_ns(**bad))
        # the sweep refuses the same values before it solves anything (no vehicle needed)
        with pytest.raises(InputError):
            sweep(None, None, step_m_s2=bad.get("step", sr.STEP_M_S2),
                  cap_g=bad.get("cap", sr.CAP_G))
