"""Optimisation: the bar rate that gives a target front load-transfer share on a linear car,
found to the inventory step (an inventory item) or inside the tolerance (a range)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
from test_ex_summarise import closed_form_share

from fourdof.cli import main
from fourdof.explore.optimise import optimise, parse_target, parse_vary
from fourdof.explore.plan import parse_plan

HERE = Path(__file__).resolve().parent
CAR = HERE / "data" / "linear_lt.toml"
REPO = HERE.parents[1]
REAR_BAR = 10000.0  # the car file's rear bar rate [N/m]
K_STAR = 17300.0  # the front bar rate [N/m] whose share is the target (not an inventory item)
TARGET = float(closed_form_share(K_STAR, REAR_BAR))


def _plan(param: dict):
    return parse_plan({"parameter": [param], "analysis": {
        "type": "points", "point": [{"name": "mid", "ay_g": 0.8, "radius_m": 50}]}})


def test_inventory_answer_is_the_nearest_item():
    step = 2500.0
    items = [float(x) for x in np.arange(0.0, 40000.0 + 1, step)]
    res = optimise(CAR, _plan({"key": "front.bar.bench_rate_N_per_m", "inventory": items}),
                   targets=[parse_target(f"lateral_load_transfer_front_share={TARGET}±0.004")],
                   trials=100)
    assert res.sampler.startswith("grid") and len(res.trials) == len(items)
    got = res.chosen["front.bar.bench_rate_N_per_m"]
    assert got in items
    # the closed form's own nearest item, and it is within one step of the exact rate
    shares = closed_form_share(np.array(items), REAR_BAR)
    assert got == items[int(np.argmin(np.abs(shares - TARGET)))]
    assert abs(got - K_STAR) <= step
    assert res.met


def test_range_answer_meets_the_target():
    tol = 0.002
    res = optimise(CAR, _plan({"key": "front.bar.bench_rate_N_per_m", "range": [0, 40000]}),
                   targets=[parse_target(f"lateral_load_transfer_front_share={TARGET}+-{tol}")],
                   trials=40, seed=1)
    assert res.sampler == "TPE" and res.met
    got = res.chosen["front.bar.bench_rate_N_per_m"]
    assert abs(float(closed_form_share(got, REAR_BAR)) - TARGET) <= tol
    # the share rises with the front bar, so the band maps to a bar-rate band around K_STAR
    lo = np.interp(TARGET - tol, closed_form_share(np.linspace(0, 4e4, 4001), REAR_BAR),
                   np.linspace(0, 4e4, 4001))
    hi = np.interp(TARGET + tol, closed_form_share(np.linspace(0, 4e4, 4001), REAR_BAR),
                   np.linspace(0, 4e4, 4001))
    assert lo <= got <= hi and lo < K_STAR < hi


def test_two_objectives_give_a_pareto_set():
    plan = parse_plan({"parameter": [
        {"key": "front.bar.bench_rate_N_per_m", "range": [0, 40000]},
        {"key": "rear.bar.bench_rate_N_per_m", "range": [0, 40000]}],
        "analysis": {"type": "points", "point": [{"name": "mid", "ay_g": 0.8, "radius_m": 50}]}})
    res = optimise(CAR, plan, maximise=["lateral_load_transfer_front_share"],
                   minimise=["roll_front_deg"], trials=24, seed=2)
    assert res.sampler == "NSGA-II" and len(res.pareto) >= 2
    a = res.pareto["lateral_load_transfer_front_share"].to_numpy()
    b = -res.pareto["roll_front_deg"].to_numpy()
    allv = res.trials[res.trials["converged"]]
    A, B = allv["lateral_load_transfer_front_share"].to_numpy(), -allv["roll_front_deg"].to_numpy()
    for x, y in zip(a, b):  # no trial beats a Pareto member in both
        assert not np.any((A >= x) & (B >= y) & ((A > x) | (B > y)))


def test_cli_writes_a_setup_that_loads_back(tmp_path, capsys):
    out = tmp_path / "sub" / "best.toml"
    code = main(["optimise", str(CAR), "--vary",
                 "front.bar.bench_rate_N_per_m=0,5000,10000,15000,20000,25000,30000",
                 "--target", f"lateral_load_transfer_front_share={TARGET:.5f}±0.01",
                 "--ay", "0.8", "--radius", "50", "-o", str(out)])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "chosen setup" in text and "balance audit" in text and "elastic" in text
    data = tomllib.loads(out.read_text())
    assert data["front"]["bar"]["bench_rate_N_per_m"] in (15000, 20000, 15000.0, 20000.0)
    # the file is read by the other commands
    assert main(["solve", str(out), "--ay", "0.8", "--radius", "50", "--json"]) == 0


def test_setup_file_rebases_tyre_paths(tmp_path):
    from fourdof.explore.setup_file import write_setup

    car = REPO / "examples" / "formula_ford_a" / "vehicle.toml"
    out = write_setup(car, {"front.bar.bench_rate_N_per_m": 15000}, tmp_path / "x" / "ff.toml")
    data = tomllib.loads(out.read_text())
    assert (out.parent / data["front"]["tire"]["file"]).resolve() == (
        car.parent / "../tires/ff_front_treaded.tir").resolve()


@pytest.mark.parametrize(("args", "word"), [
    (["--vary", "front.bar.bench_rate_N_per_m=0:1000", "--target", "nosuch=1±0.1"], "nosuch"),
    (["--vary", "front.bar.bench_rat_N_per_m=0:1000", "--maximise", "steer_deg", "--ay", "0.5"],
     "bench_rat_N_per_m"),
    (["--vary", "front.bar.bench_rate_N_per_m=0:1000", "--target", "steer_deg=1"], "VALUE±TOL"),
    (["--maximise", "steer_deg"], "--vary"),
])
def test_bad_optimise_arguments(capsys, args, word):
    assert main(["optimise", str(CAR), *args]) == 2
    err = capsys.readouterr().err
    assert word in err and len(err.strip().splitlines()) == 1


def test_parse_vary_forms():
    assert parse_vary("a.b_N_per_m=1:2") == {"key": "a.b_N_per_m", "range": [1, 2]}
    assert parse_vary("a.b_N_per_m=225 lbf/in,250 lbf/in") == {
        "key": "a.b_N_per_m", "inventory": ["225 lbf/in", "250 lbf/in"]}
    t = parse_target("x=0.48..0.52")
    assert t.value == pytest.approx(0.5) and t.tolerance == pytest.approx(0.02)


def test_plan_file_optimise_table(tmp_path, capsys):
    plan = tmp_path / "plan.toml"
    plan.write_text(f"""
[analysis]
type = "points"
[[analysis.point]]
name = "mid"
ay_g = 0.8
radius_m = 50

[[parameter]]
key = "front.bar.bench_rate_N_per_m"
inventory = [0, 5000, 10000, 15000, 20000, 25000, 30000]

[optimise]
target = ["lateral_load_transfer_front_share={TARGET:.6f}±0.01"]
trials = 50
""")
    from fourdof.explore.plan import load_plan

    res = optimise(CAR, load_plan(plan))  # the API reads the [optimise] table
    assert res.met and res.sampler.startswith("grid")
    items = np.array([0, 5000, 10000, 15000, 20000, 25000, 30000], float)
    best = items[np.argmin(np.abs(closed_form_share(items, REAR_BAR) - TARGET))]
    assert res.chosen["front.bar.bench_rate_N_per_m"] == best
    assert main(["optimise", str(CAR), "--plan", str(plan), "--no-explain", "--json", "-"]) == 0
    import json

    d = json.loads(capsys.readouterr().out)
    assert d["optimise"]["chosen"]["front.bar.bench_rate_N_per_m"] == best
    assert d["optimise"]["targets_met"] is True


def test_optimising_a_brake_balance_for_braking_explains_it_with_the_envelopes(tmp_path, capsys):
    import json

    plan = tmp_path / "plan.toml"
    plan.write_text('[design]\ntype = "full_factorial"\n\n[analysis]\ntype = "envelope"\n'
                    'speed_m_s = 30\ndirections = 8\n\n[[parameter]]\nkey = "brakes.front_share"\n'
                    'range = [0.5, 0.8]\n\n[optimise]\nmaximise = ["max_braking_g"]\ntrials = 2\n'
                    'seed = 1\n')
    car = str(Path(__file__).resolve().parents[2] / "examples" / "formula_ford_b" / "vehicle.toml")
    out = tmp_path / "o.json"
    assert main(["optimise", car, "--plan", str(plan), "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    audit = d["audit"]  # the envelopes' comparison, not the lateral audit
    assert audit["speed_m_s"] == 30.0 and len(audit["directions"]) == 8
    chosen = d["optimise"]["chosen"]
    assert audit["metrics"]["max_braking_g"]["changed"] == pytest.approx(
        chosen["max_braking_g"], rel=1e-12)
    assert "g-g envelopes" in capsys.readouterr().out
