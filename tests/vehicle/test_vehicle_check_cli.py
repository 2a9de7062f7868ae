"""``fourdof check``: the JSON summary against closed forms, the text summary, and bad files."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from fourdof.cli import main

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "minimal" / "vehicle.toml"
G = 9.80665


def check_json(capsys, *args: str) -> dict:
    rc = main(["check", *args, "--json"])
    out = capsys.readouterr()
    assert rc == 0, out.err
    return json.loads(out.out)


def test_check_json_roll_stiffness_closed_forms(capsys):
    s = check_json(capsys, str(EXAMPLE))
    per_deg = math.pi / 180.0
    # front: spring k = 60000 N/m, IR 0.8, track 1.5; bar k_b = 20000 N/m, r = 0.5
    k, ir, t = 60000.0, 0.8, 1.5
    spring_f = k * ir**2 * t**2 / 2 * per_deg
    bar_f = 20000.0 * 0.5**2 * t**2 * per_deg
    front = s["axles"]["front"]
    assert front["spring_roll_stiffness_N_m_per_deg"] == pytest.approx(spring_f)
    assert front["bar_roll_stiffness_N_m_per_deg"] == pytest.approx(bar_f)
    assert front["roll_stiffness_N_m_per_deg"] == pytest.approx(spring_f + bar_f)
    assert front["roll_centre_height_m"] == pytest.approx(0.03)
    # rear: no bar
    spring_r = 70000.0 * 0.8**2 * 1.45**2 / 2 * per_deg
    rear = s["axles"]["rear"]
    assert rear["spring_roll_stiffness_N_m_per_deg"] == pytest.approx(spring_r)
    assert rear["bar_roll_stiffness_N_m_per_deg"] == 0.0
    assert rear["roll_centre_height_m"] == pytest.approx(0.06)
    share = (spring_f + bar_f) / (spring_f + bar_f + spring_r)
    assert s["roll_stiffness_front_share"] == pytest.approx(share)
    assert front["roll_stiffness_share"] == pytest.approx(share)
    # corners
    W = 600 * G
    assert s["corners"]["FL"]["static_load_N"] == pytest.approx(0.45 * W / 2)
    assert s["corners"]["RR"]["static_load_N"] == pytest.approx(0.55 * W / 2)
    assert s["corners"]["FR"]["wheel_rate_N_per_m"] == pytest.approx(60000 * 0.64)
    assert s["corners"]["RL"]["wheel_rate_N_per_m"] == pytest.approx(70000 * 0.64)
    assert s["corners"]["FL"]["bar_wheel_rate_N_per_m"] == pytest.approx(20000 * 0.25)
    # the static spring force carries the sprung corner load through the IR
    assert s["corners"]["FL"]["spring_preload_N"] == pytest.approx((0.45 * W / 2 - 15 * G) / 0.8)
    assert s["chassis"]["torsional_stiffness_N_m_per_deg"] == pytest.approx(3000)
    assert s["chassis"]["ratio_to_total_roll_stiffness"] == pytest.approx(
        3000 / (spring_f + bar_f + spring_r))
    assert s["mass"]["sprung_kg"] == pytest.approx(600 - 64)
    assert s["corners"]["FR"]["tire"]["mirrored"] is True
    assert any("loaded radius" in n for n in s["notes"])


def test_check_json_set_overrides(capsys):
    s = check_json(capsys, str(EXAMPLE), "--set", "front.bar.bench_rate_N_per_m=30000",
                   "--set", "rear.spring.left.rate_N_per_m=450 lbf/in",
                   "--set", "chassis.torsional_stiffness_N_m_per_deg=inf")
    t = 1.5
    assert s["axles"]["front"]["bar_roll_stiffness_N_m_per_deg"] == pytest.approx(
        30000 * 0.25 * t**2 * math.pi / 180)
    assert s["corners"]["RL"]["spring_rate_N_per_m"] == pytest.approx(78807.08, abs=0.01)
    assert s["corners"]["RR"]["spring_rate_N_per_m"] == pytest.approx(70000)
    assert s["chassis"]["rigid"] is True and s["chassis"]["torsional_stiffness_N_m_per_deg"] is None


def test_check_text_summary(capsys):
    assert main(["check", str(EXAMPLE)]) == 0
    out = capsys.readouterr().out
    for text in ("masses", "static load [N]", "static load [kg]", "wheel rate [N/mm]",
                 "38.40", "front share of roll stiffness: 53.6%", "RC h [mm]",
                 "K_ch / (K_f + K_r)", "tyre FR: linear", "(mirrored)", "notes",
                 "steady-state model"):
        assert text in out, text


@pytest.mark.parametrize(("text", "needle"), [
    ("[mass]\ntotal_kg = 600\n", "key 'geometry': missing"),
    ("wheelbase_m = = 3\n", "line 1: TOML syntax error"),
])
def test_check_bad_file_one_line_no_traceback(tmp_path, capsys, text, needle):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    rc = main(["check", str(p)])
    err = capsys.readouterr().err
    assert rc != 0
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert str(p) in err and needle in err, err


def test_check_bad_set_option(capsys):
    rc = main(["check", str(EXAMPLE), "--set", "front.bar.bench_rate=1"])
    err = capsys.readouterr().err
    assert rc != 0 and len(err.strip().splitlines()) == 1
    assert "key 'front.bar.bench_rate': unknown key" in err
    assert "did you mean 'bench_rate_N_per_m'" in err
    rc = main(["check", str(EXAMPLE), "--set", "nonsense"])
    err = capsys.readouterr().err
    assert rc != 0 and "expected key=value" in err


def test_check_missing_file(tmp_path, capsys):
    rc = main(["check", str(tmp_path / "nope.toml")])
    err = capsys.readouterr().err
    assert rc != 0 and "vehicle file not found" in err and "Traceback" not in err
