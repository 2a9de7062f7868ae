"""The balance audit: a stiffer front bar on a load-sensitive car moves it toward understeer."""

from __future__ import annotations

import pytest
from an_cars import load_sensitive, minimal

from fourdof.analyses.compare import compare


def test_stiffer_front_bar_is_toward_understeer_through_front_elastic_transfer():
    base = load_sensitive()
    stiff = load_sensitive(bar=40000.0)
    res = compare(base, stiff, changes={"front.bar.bench_rate_N_per_m": 40000.0})
    assert res.direction == "toward understeer"
    assert res.verdict.startswith("toward understeer")
    ch = res.metrics["change"]
    assert ch["front_elastic_load_transfer_N"] > 0
    assert ch["rear_elastic_load_transfer_N"] < 0
    assert ch["lateral_load_transfer_front_share"] > 0
    assert ch["understeer_angle_deg"] > 0
    assert ch["steer_deg"] == pytest.approx(ch["understeer_angle_deg"])  # constant radius
    assert "front elastic load transfer +" in res.verdict
    assert "front share of lateral load transfer" in res.verdict
    # the same operating point for both cars
    assert res.base_point.operating_point == res.changed_point.operating_point
    assert res.reference_ay_g == pytest.approx(1.0)
    d = res.to_dict()
    assert d["direction"] == "toward understeer" and d["gradients"]["understeer_change_deg_per_g"] > 0
    df = res.to_pandas()
    assert len(df) > 10 and "delta_front_elastic_load_transfer_N" in df


def test_softer_front_bar_is_toward_oversteer():
    res = compare(load_sensitive(), load_sensitive(bar=5000.0))
    assert res.direction == "toward oversteer"
    assert res.metrics["change"]["front_elastic_load_transfer_N"] < 0


def test_no_change_and_reference_beyond_the_limit():
    v = minimal()
    res = compare(v, v, ay_ref_g=3.0)
    assert res.direction == "no measurable change"
    assert res.reference_ay_g < res.base.limit["lateral_acceleration_g"]
    assert "beyond" in res.reference_note
