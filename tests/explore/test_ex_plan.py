"""A bad plan is refused before any work, with one sentence naming the plan file and line."""

from __future__ import annotations

from pathlib import Path

import pytest

import fourdof.solver
from fourdof.cli import main

REPO = Path(__file__).resolve().parents[2]
CAR = REPO / "examples" / "minimal" / "vehicle.toml"

GOOD = """\
[design]
type = "full_factorial"
levels = 3

[analysis]
type = "points"
[[analysis.point]]
name = "mid"
ay_g = 0.8
radius_m = 50

[[parameter]]
key = "front.bar.bench_rate_N_per_m"
levels = [10000, 20000]

[[parameter]]
key = "rear.spring.rate_N_per_m"
range = [60000, 80000]
"""


def _line_of(text: str, needle: str) -> int:
    """1-based line of the first line containing ``needle`` (written independently of the code)."""
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


@pytest.fixture
def no_solve(monkeypatch):
    def boom(*a, **k):
        raise AssertionError("a setup was solved although the plan is bad")

    monkeypatch.setattr(fourdof.solver, "solve", boom)


CASES = [
    # (what, replace old -> new, the text on the line the message must name, words in it)
    ("bad key", ('key = "front.bar.bench_rate_N_per_m"', 'key = "front.bar.bench_rat_N_per_m"'),
     "levels = [10000, 20000]", "bench_rat_N_per_m"),
    ("impossible level", ("range = [60000, 80000]", "range = [-5, 80000]"), "range = [-5, 80000]",
     "-5"),
    ("empty levels", ("levels = [10000, 20000]", "levels = []"), "levels = []", "empty"),
    ("unknown design", ('type = "full_factorial"', 'type = "fractional"'), 'type = "fractional"',
     "unknown design"),
    ("unknown analysis", ('type = "points"', 'type = "pointz"'), 'type = "pointz"',
     "unknown analysis"),
    ("unknown plan key", ("levels = 3", "level = 3"), "level = 3", "unknown key 'level'"),
    ("Saltelli samples not a power of 2", ('type = "full_factorial"\nlevels = 3',
                                           'type = "sobol_sa"\nsamples = 100'),
     "samples = 100", "power of 2"),
    ("point with three of ay, speed, radius", ("radius_m = 50", "radius_m = 50\nspeed_m_s = 30"),
     "[[analysis.point]]", "exactly two"),
    ("mixed level kinds", ('key = "front.bar.bench_rate_N_per_m"\nlevels = [10000, 20000]',
                           'key = "front.kinematics.type"\nlevels = ["linear", 3]'),
     'levels = ["linear", 3]', "mixes"),
    ("unit string of the wrong kind", ("range = [60000, 80000]", 'range = ["60 kg", 80000]'),
     'range = ["60 kg", 80000]', "60 kg"),
]


@pytest.mark.parametrize(("what", "change", "on_line", "word"), CASES, ids=[c[0] for c in CASES])
def test_bad_plan_refused_before_any_solve(tmp_path, capsys, no_solve, what, change, on_line,
                                           word):
    text = GOOD.replace(*change)
    assert text != GOOD
    plan = tmp_path / "plan.toml"
    plan.write_text(text)
    out = tmp_path / "results"
    code = main(["explore", str(CAR), str(plan), "-o", str(out), "--workers", "1",
                 "--no-progress"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1, err
    assert f"{plan}, line {_line_of(text, on_line)}" in err
    assert word in err
    assert "Traceback" not in err
    assert not out.exists()  # nothing started


def test_plan_without_parameters_is_an_empty_design(tmp_path, capsys, no_solve):
    text = GOOD.split("[[parameter]]")[0]
    plan = tmp_path / "plan.toml"
    plan.write_text(text)
    code = main(["explore", str(CAR), str(plan), "-o", str(tmp_path / "r"), "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and "empty" in err and str(plan) in err


def test_good_plan_parses_units_and_levels(tmp_path):
    from fourdof.explore.design import build_design
    from fourdof.explore.plan import load_plan

    plan = tmp_path / "plan.toml"
    plan.write_text(GOOD.replace("range = [60000, 80000]",
                                 'inventory = ["350 lbf/in", "400 lbf/in"]'))
    p = load_plan(plan)
    d = build_design(p)
    assert len(d) == 4  # 2 x 2 full factorial
    lbf_in = 4.4482216152605 / 0.0254
    assert sorted(set(d["rear.spring.rate_N_per_m"])) == pytest.approx([350 * lbf_in,
                                                                        400 * lbf_in])
    assert list(d["setup_id"]) == [0, 1, 2, 3]


def test_example_plan_is_a_valid_plan():
    from fourdof.explore.design import build_design
    from fourdof.explore.plan import load_plan

    p = load_plan(REPO / "examples" / "plans" / "formula_ford_bars_springs.toml")
    assert len(build_design(p)) == 4 * 3 * 3 * 3
    assert p.analysis["type"] == "sweep"


def test_bad_base_override_is_named_as_such(tmp_path, capsys, no_solve):
    plan = tmp_path / "plan.toml"
    plan.write_text(GOOD)
    code = main(["explore", str(CAR), str(plan), "-o", str(tmp_path / "r"), "--no-progress",
                 "--set", "front.spring.rate_N_per_m=-3"])
    err = capsys.readouterr().err
    assert code == 2 and "--set front.spring.rate_N_per_m" in err and "base car" in err
