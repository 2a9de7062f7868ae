"""``fourdof solve``: the binding JSON structure, the text summary and bad input."""

import json
import math
from pathlib import Path

import pytest

from fourdof.cli import main

REPO = Path(__file__).resolve().parents[2]
MINIMAL = REPO / "examples" / "minimal" / "vehicle.toml"
CARS = sorted(p for p in (REPO / "examples").glob("*/vehicle.toml"))


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_solve_json_has_the_documented_keys(capsys):
    code, out, _ = _run(capsys, "solve", MINIMAL, "--ay", "1.1", "--radius", "60", "--json")
    assert code == 0
    d = json.loads(out)
    assert set(d["operating_point"]) >= {"lateral_acceleration_m_s2", "speed_m_s", "radius_m"}
    assert d["operating_point"]["lateral_acceleration_m_s2"] == pytest.approx(1.1 * 9.80665)
    assert d["converged"] is True
    conv = d["convergence"]
    assert set(conv) >= {"method", "iterations", "tolerance", "residuals", "history"}
    assert set(conv["residuals"]) >= {"lateral_force_N", "yaw_moment_N_m", "vertical_force_N"}
    assert set(d["body"]) >= {"steer_deg", "body_slip_deg", "roll_front_deg", "roll_rear_deg",
                              "heave_front_m", "heave_rear_m", "pitch_deg"}
    for c in ("FL", "FR", "RL", "RR"):
        assert set(d["corners"][c]) >= {
            "normal_load_N", "lateral_force_N", "slip_angle_deg", "camber_deg", "inclination_deg",
            "steer_deg", "wheel_travel_m", "installation_ratio", "wheel_rate_N_per_m",
            "jacking_force_N"}
    for a in ("front", "rear"):
        ax = d["axles"][a]
        assert set(ax) >= {"lateral_force_N", "roll_stiffness_N_m_per_deg", "roll_centre_height_m",
                           "roll_centre_lateral_m", "load_transfer_N"}
        lt = ax["load_transfer_N"]
        assert set(lt) >= {"total", "geometric", "elastic", "unsprung"}
        assert lt["total"] == pytest.approx(lt["geometric"] + lt["elastic"] + lt["unsprung"],
                                            abs=1e-4)
        # total is half the change from static of (right - left)
    assert isinstance(d["limits"], list) and d["limits"]
    assert isinstance(d["vehicle"], str)


def test_corner_inclination_is_vehicle_camber_mapped_per_side(capsys):
    _, out, _ = _run(capsys, "solve", MINIMAL, "--ay", "1.0", "--radius", "60", "--json")
    d = json.loads(out)
    c = d["corners"]
    assert c["FL"]["inclination_deg"] == pytest.approx(-c["FL"]["camber_deg"])
    assert c["FR"]["inclination_deg"] == pytest.approx(c["FR"]["camber_deg"])


@pytest.mark.parametrize("car", CARS, ids=[p.parent.name for p in CARS])
def test_solve_text_on_every_example(capsys, car):
    code, out, err = _run(capsys, "solve", car, "--ay", "0.8", "--radius", "80")
    assert code == 0, err
    assert "converged" in out and "Load transfer" in out and "Outside this model" in out


@pytest.mark.parametrize("argv, words", [
    (["--ay", "1.0"], "exactly two"),
    (["--ay", "1.0", "--radius", "50", "--method", "fixed-point", "--relaxation", "1.5"],
     "relaxation"),
    (["--ay", "1.0", "--radius", "50", "--set", "front.spring.rate_N_per_m=-5"], "rate_N_per_m"),
    (["--ay", "1.0", "--radius", "50", "--set", "front.sprnig.rate_N_per_m=5"], "did you mean"),
])
def test_bad_input_is_one_line_and_non_zero(capsys, argv, words):
    code, _out, err = _run(capsys, "solve", MINIMAL, *argv)
    assert code != 0
    assert words in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_beyond_the_limit_is_an_error_naming_the_cause(capsys):
    code, out, err = _run(capsys, "solve", MINIMAL, "--ay", "3.5", "--radius", "50")
    assert code != 0
    assert "lift" in err or "saturated" in err
    code, out, err = _run(capsys, "solve", MINIMAL, "--ay", "3.5", "--radius", "50",
                          "--allow-unconverged", "--json")
    d = json.loads(out)
    assert d["converged"] is False and d["limit_causes"]
    assert math.isfinite(d["convergence"]["iterations"])
