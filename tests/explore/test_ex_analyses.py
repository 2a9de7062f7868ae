"""The sweep and gradients analyses give, per setup, what the public sweep API gives that car."""

from __future__ import annotations

from pathlib import Path

import pytest

import fourdof
from fourdof.analyses.sweep import sweep
from fourdof.explore import explore

REPO = Path(__file__).resolve().parents[2]
CAR = REPO / "examples" / "minimal" / "vehicle.toml"

PLAN = """\
[design]
type = "latin_hypercube"
samples = 2
seed = 5

[analysis]
type = "{kind}"
radius_m = 40
{extra}

[[parameter]]
key = "front.bar.bench_rate_N_per_m"
range = [5000, 40000]

[[parameter]]
key = "rear.kinematics.roll_centre_height_m"
levels = [0.02, 0.09]
"""


@pytest.mark.parametrize("kind", ["sweep", "gradients"])
def test_sweep_analyses_match_the_sweep_api(tmp_path, kind):
    p = tmp_path / "plan.toml"
    p.write_text(PLAN.format(kind=kind, extra="up_to_g = 0.6" if kind == "gradients" else ""))
    rows = explore(CAR, p, workers=1)
    assert len(rows) == 2 and rows["converged"].all()
    for _, r in rows.iterrows():
        car = fourdof.load_vehicle(CAR, overrides={
            "front.bar.bench_rate_N_per_m": r["front.bar.bench_rate_N_per_m"],
            "rear.kinematics.roll_centre_height_m": r["rear.kinematics.roll_centre_height_m"]})
        kw = {"cap_g": 0.6, "linear_fraction": 1.0} if kind == "gradients" else {}
        sw = sweep(car, radius_m=40.0, **kw)
        g = sw.gradients
        assert r["understeer_gradient_deg_per_g"] == pytest.approx(g["understeer_deg_per_g"],
                                                                  rel=1e-9, abs=1e-12)
        assert r["roll_front_gradient_deg_per_g"] == pytest.approx(g["roll_front_deg_per_g"],
                                                                  rel=1e-9)
        assert r["lateral_load_transfer_front_share"] == pytest.approx(
            g["lateral_load_transfer_front_share"], rel=1e-9)
        if kind == "sweep":
            assert r["limit_ay_g"] == pytest.approx(sw.limit["lateral_acceleration_g"], rel=1e-9)
            assert r["limit_cause"] == sw.limit["cause"] != ""
        else:
            assert r["limit_cause"] == "" and r["sweep_points"] == len(sw.points)
        # iterations: a solve's, as in a points row; the solves counted on their own
        assert r["iterations"] == max(p.convergence.iterations for p in sw.points)
        assert r["sweep_solves"] == sw.solves >= len(sw.points)


ENVELOPE_PLAN = """\
[design]
type = "full_factorial"

[analysis]
type = "envelope"
speed_m_s = 30
directions = 8
braking_g = 0.6

[[parameter]]
key = "brakes.front_share"
levels = [0.55, 0.75]
"""


def test_the_envelope_analysis_ranks_a_brake_balance_as_the_envelope_api_measures_it(tmp_path):
    from fourdof.analyses.envelope import gg_envelope
    from fourdof.analyses.envelope_metrics import envelope_metrics

    car_file = REPO / "examples" / "formula_ford_b" / "vehicle.toml"
    p = tmp_path / "plan.toml"
    p.write_text(ENVELOPE_PLAN)
    rows = explore(car_file, p, workers=1).sort_values("brakes.front_share")
    assert len(rows) == 2 and rows["converged"].all()
    for _, r in rows.iterrows():
        car = fourdof.load_vehicle(car_file, overrides={
            "brakes.front_share": r["brakes.front_share"]})
        env = gg_envelope(car, 30.0, 8)
        for k, v in envelope_metrics(env, 0.6).items():
            assert r[k] == pytest.approx(v, rel=1e-12, nan_ok=True), k
        assert r["limit_cause"] == env.at(-90.0).cause.kind
        assert r["envelope_solves"] == env.solves
    # a brake balance further forward than this car's ideal locks the front earlier
    fwd = rows[rows["brakes.front_share"] == 0.75].iloc[0]
    assert fwd["limit_cause"] == "front lock"
    assert fwd["max_braking_g"] < rows[rows["brakes.front_share"] == 0.55].iloc[0]["max_braking_g"]


def test_an_envelope_plan_without_a_speed_is_refused_in_one_sentence(tmp_path):
    from fourdof.errors import InputError

    p = tmp_path / "plan.toml"
    p.write_text(ENVELOPE_PLAN.replace("speed_m_s = 30\n", ""))
    with pytest.raises(InputError) as e:
        explore(REPO / "examples" / "formula_ford_b" / "vehicle.toml", p, workers=1)
    assert "speed_m_s" in str(e.value) and "\n" not in str(e.value)
