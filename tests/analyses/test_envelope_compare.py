"""compare --gg: two cars' envelopes direction by direction, with the causes and a verdict."""

import json
from pathlib import Path

import pytest

from fourdof.cli import main

REPO = Path(__file__).resolve().parents[2]
FF_B = str(REPO / "examples" / "formula_ford_b" / "vehicle.toml")


def test_a_forward_brake_bias_shrinks_the_braking_limit_and_the_audit_says_why(capsys, tmp_path):
    out = tmp_path / "cmp.json"
    rc = main(["compare", FF_B, "--set", "brakes.front_share=0.75", "--gg", "30",
               "--directions", "8", "--json", str(out)])
    assert rc == 0
    text = capsys.readouterr().out
    d = json.loads(out.read_text())
    rows = {r["theta_deg"]: r for r in d["directions"]}
    for r in d["directions"]:  # the table's change is the two limits' difference
        assert r["change_g"] == pytest.approx(r["changed_rho_g"] - r["base_rho_g"], abs=1e-12)
        assert r["cause_changed"] == (r["base_cause"] != r["changed_cause"])
    # more front bias than this car's ideal: the front locks, earlier than before
    assert rows[-90.0]["changed_cause"] == "front lock"
    assert rows[-90.0]["change_g"] < -0.1
    # the brakes do not touch pure cornering or drive: the same limits there
    for t in (0.0, 90.0, 180.0):
        assert rows[t]["change_g"] == pytest.approx(0.0, abs=1e-9)
        assert not rows[t]["cause_changed"]
    m = d["metrics"]
    assert m["max_braking_g"]["change"] == pytest.approx(rows[-90.0]["change_g"], abs=1e-12)
    assert m["gg_area_g2"]["change"] < 0
    assert "braking -" in d["verdict"] and "lateral unchanged" in d["verdict"]
    assert d["verdict"] in text


def test_gg_arguments_are_refused_in_one_sentence(capsys):
    assert main(["compare", FF_B, "--set", "brakes.front_share=0.7", "--gg", "0"]) == 2
    assert "--gg" in capsys.readouterr().err
    assert main(["compare", FF_B, "--set", "brakes.front_share=0.7", "--directions", "8"]) == 2
    assert "--directions" in capsys.readouterr().err
    assert main(["compare", FF_B, "--set", "brakes.front_share=0.7", "--gg", "30",
                 "--directions", "10"]) == 2
    assert "multiple of 4" in capsys.readouterr().err
