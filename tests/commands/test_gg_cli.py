"""``fourdof gg`` and ``fourdof ggv``: their JSON, CSV and Parquet outputs parse and agree with
the API (``fourdof.analyses.envelope``) run with the same arguments.

One car (Formula Ford A as its file gives it, with one ``--set`` override that the CLI and the
API both take), one speed, the four axis directions and a coarse limit tolerance, for the
runtime; the arguments' refusals are in ``tests/test_cli_start.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

import fourdof
from fourdof.analyses import envelope as env_mod
from fourdof.cli import main

REPO = Path(__file__).resolve().parents[2]
CAR = REPO / "examples" / "formula_ford_a" / "vehicle.toml"
#: a little more rear brake torque than the file's (the braking limit stays at a torque limit)
OVERRIDES = {"brakes.rear_torque_limit_N_m": 900}
SET = [a for k, v in OVERRIDES.items() for a in ("--set", f"{k}={v}")]
V = 30.0
TOL_G = 0.02
ARGS = ["--directions", "4", "--tolerance-g", str(TOL_G), *SET]


@pytest.fixture(scope="module")
def api():
    car = fourdof.load_vehicle(CAR, overrides=OVERRIDES)
    return env_mod.gg_envelope(car, V, 4, tolerance_g=TOL_G)


def _same(row: dict, d: env_mod.DirectionLimit) -> None:
    assert row["theta_deg"] == d.theta_deg
    assert row["ax_mps2"] == pytest.approx(d.ax_m_s2, rel=1e-12, abs=1e-12)
    assert row["ay_mps2"] == pytest.approx(d.ay_m_s2, rel=1e-12, abs=1e-12)
    assert row["cause"] == d.cause.kind


@pytest.mark.slow
def test_gg_json_csv_and_text_agree_with_the_api(api, tmp_path, capsys):
    out, csv, png = tmp_path / "gg.json", tmp_path / "gg.csv", tmp_path / "gg.png"
    code = main(["gg", str(CAR), "--speed", str(V), *ARGS, "-o", str(out), "--csv", str(csv),
                 "--plot", str(png)])
    assert code == 0
    text = capsys.readouterr().out
    assert "θ [deg]" in text and f"wrote JSON {out}" in text
    got = json.loads(out.read_text())
    assert got["speed_m_s"] == V and len(got["directions"]) == 4
    for row, d in zip(got["directions"], api.limits):
        assert row["theta_deg"] == d.theta_deg
        assert row["rho_m_s2"] == pytest.approx(d.rho_m_s2, rel=1e-12)
        assert row["cause"] == d.cause.to_dict()
        assert row["convergence"]["iterations"] == d.iterations
    frame = pd.read_csv(csv)
    for row, d in zip(frame.to_dict("records"), api.limits):
        _same(row, d)
    assert png.stat().st_size > 1000


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["parquet", "csv"])
def test_ggv_table_and_polar_data_agree_with_the_api(api, tmp_path, capsys, fmt):
    table, polar, js = (tmp_path / f"ggv.{fmt}", tmp_path / f"polar.{fmt}",
                        tmp_path / "ggv.json")
    argv = ["ggv", str(CAR), "--speeds", f"{V:g}", *ARGS, "-o", str(table), "--polar", str(polar),
            "--json", str(js)]
    code = main(argv + (["--csv"] if fmt == "csv" else []))
    assert code == 0
    assert "ax_max" in capsys.readouterr().out
    read = pd.read_parquet if fmt == "parquet" else pd.read_csv
    t = read(table)
    assert list(t.columns[:4]) == ["v_mps", "ax_max_mps2", "ax_min_mps2", "ay_max_mps2"]
    (row,) = t.to_dict("records")
    assert row["v_mps"] == V
    assert row["ax_max_mps2"] == pytest.approx(api.at(90.0).ax_m_s2, rel=1e-12)
    assert row["ax_min_mps2"] == pytest.approx(api.at(-90.0).ax_m_s2, rel=1e-12)
    assert row["ay_max_mps2"] == pytest.approx(api.at(0.0).ay_m_s2, rel=1e-12)
    assert row["ax_min_mps2"] < 0 < row["ax_max_mps2"] < row["ay_max_mps2"]
    assert row["ax_min_cause"] == api.at(-90.0).cause.kind
    p = read(polar)
    assert list(p["v_mps"]) == [V] * 4
    for r, d in zip(p.to_dict("records"), api.limits):
        _same(r, d)
    got = json.loads(js.read_text())
    assert got["table"][0]["ax_max_mps2"] == pytest.approx(row["ax_max_mps2"], rel=1e-12)
    assert [d["theta_deg"] for d in got["envelopes"][0]["directions"]] == env_mod.directions_deg(4)
