"""The README's section "Braking and drive": its command runs, every line of its output
excerpt is a line the command prints (a line ending in " …" is a line's beginning, a line of
"…" stands for lines left out), and its sentences about that point are true of the solve."""

from __future__ import annotations

import shlex
from pathlib import Path

import pytest

import fourdof
from fourdof.cli import main
from fourdof.conventions import CORNERS, G0
from fourdof.tire import drive

REPO = Path(__file__).resolve().parents[2]
ELLIPSIS = "…"


def _section() -> str:
    text = (REPO / "README.md").read_text(encoding="utf-8")
    part = text.split("\n## Braking and drive", 1)[1]
    return part.split("\n## ", 1)[0]


def _excerpt() -> tuple[list[str], list[str]]:
    """(the command's arguments after ``fourdof``, the excerpt's lines) of the section's first
    fenced block."""
    block = _section().split("```", 2)[1]
    lines = block.strip("\n").splitlines()
    assert lines[0].startswith("$ fourdof solve "), lines[0]
    return shlex.split(lines[0][len("$ fourdof "):]), lines[1:]


def _value(args: list[str], flag: str) -> float:
    return float(args[args.index(flag) + 1])


@pytest.fixture(scope="module")
def point():
    args, _ = _excerpt()
    car = fourdof.load_vehicle(REPO / args[1])
    res = fourdof.solve(car, ay=_value(args, "--ay") * G0, speed=_value(args, "--speed"),
                        ax=_value(args, "--ax") * G0)
    return car, res


def test_every_line_of_the_excerpt_is_printed_by_its_command(capsys):
    args, lines = _excerpt()
    assert main(args) == 0
    printed = capsys.readouterr().out.splitlines()
    checked = 0
    for line in lines:
        if line.strip() == ELLIPSIS:
            continue
        if line.endswith(" " + ELLIPSIS):
            head = line[:-len(ELLIPSIS)].rstrip()
            assert any(p.startswith(head) for p in printed), line
        else:
            assert line in printed, line
        checked += 1
    assert checked >= 5


def test_the_brake_share_and_the_inside_front_wheel(point):
    car, res = point
    fx = [res.corners[c]["longitudinal_force_N"] for c in CORNERS]
    share = (fx[0] + fx[1]) / sum(fx)
    assert share == pytest.approx(car.brakes.front_share, rel=1e-12)
    text = _section()
    assert f"{100 * share:.0f} % front" in text
    assert f"`[brakes] front_share = {car.brakes.front_share:g}`" in text
    loads = [res.corners[c]["normal_load_N"] for c in CORNERS]
    # equal at the two wheels of an axle, to the slip-ratio steps' own tolerance
    tol = 2 * drive.FORCE_TOLERANCE * max(loads)
    assert fx[0] == pytest.approx(fx[1], abs=tol) and fx[2] == pytest.approx(fx[3], abs=tol)
    slips = [abs(res.corners[c]["longitudinal_slip"]) for c in CORNERS]
    # the inside front (FL in a left turn) has the least load and the largest slip ratio
    assert min(loads) == loads[0] and max(slips) == slips[0]


def test_next_to_nothing_of_the_front_gain_goes_through_the_links(point):
    _, res = point
    lt = res.axles["front"]["longitudinal_load_transfer_N"]
    assert lt["total"] > 0.0  # braking loads the front
    assert abs(lt["geometric"]) < 0.01 * lt["total"]
    assert lt["elastic"] > lt["unsprung"] > 0.0  # the springs most of it, the unsprung the rest
    assert lt["geometric"] + lt["elastic"] + lt["unsprung"] == pytest.approx(lt["total"],
                                                                              abs=1e-9)


CARS = ("formula_ford_a", "formula_ford_b", "cart_indy", "imsa_gts", "winston_cup")


def _example_command(car: str) -> list[str]:
    """The ``fourdof solve ... --ax`` command of the example README's brakes-and-drive section."""
    text = (REPO / "examples" / car / "README.md").read_text(encoding="utf-8")
    part = text.split("\n## Brakes", 1)[1]
    cmds = [line for line in part.splitlines() if line.startswith("fourdof solve ")]
    assert len(cmds) == 1, cmds
    args = shlex.split(cmds[0])[1:]
    assert args[1] == f"examples/{car}/vehicle.toml" and "--ax" in args
    return args


@pytest.mark.parametrize("car", CARS)
def test_each_example_readmes_braking_command_is_solved(car, capsys, monkeypatch):
    monkeypatch.chdir(REPO)  # the README's path is relative to the repository
    args = _example_command(car)
    assert main(args) == 0
    assert f"a_x {_value(args, '--ax'):.3f} g: converged" in capsys.readouterr().out


def _straight(car: str):
    args = _example_command(car)
    v = fourdof.load_vehicle(REPO / args[1])
    return fourdof.solve(v, ay=_value(args, "--ay") * G0, speed=_value(args, "--speed"),
                         ax=_value(args, "--ax") * G0)


def test_the_formula_ford_a_readme_next_to_none_through_the_links():
    res = _straight("formula_ford_a")
    for axle in ("front", "rear"):
        lt = res.axles[axle]["longitudinal_load_transfer_N"]
        assert abs(lt["geometric"]) < 0.01 * abs(lt["total"]), axle


def test_the_winston_cup_readme_level_rear_reaction_lines():
    res = _straight("winston_cup")
    assert [res.corners[c]["reaction_line_tan"] for c in ("RL", "RR")] == [0.0, 0.0]
    assert res.axles["rear"]["longitudinal_load_transfer_N"]["geometric"] == 0.0
    assert res.corners["FL"]["reaction_line_tan"] != 0.0  # the front's wishbones give one
