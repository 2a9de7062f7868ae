"""The workbench's g-g envelope (issue 18, item 9): ``POST /api/gg`` gives the baseline's and
the active variant's envelopes at one speed over the same directions, with the figures and
the verdict of ``compare_envelopes`` (the call of ``fourdof compare BASE --gg SPEED``); a
request not shaped as the page sends it is a 400 in one sentence, a speed typed wrong a 422.

On examples/formula_ford_b (load-sensitive tyres, cheap) with 4 directions (the axes' ends),
so each envelope costs a few dozen solves.
"""

from __future__ import annotations

import pytest
from starlette.testclient import TestClient
from wb_paths import copy_car

from fourdof.analyses.envelope_compare import compare_envelopes
from fourdof.conventions import G0
from fourdof.vehicle.loader import load_vehicle
from fourdof.workbench.app import create_app
from fourdof.workbench.save import save_setup

BALANCE = "brakes.front_share"
SPEED = 25.0
N = 4


@pytest.fixture(scope="module")
def car(tmp_path_factory):
    return copy_car(tmp_path_factory.mktemp("wbgg"), "formula_ford_b")


@pytest.fixture(scope="module")
def client(car):
    return TestClient(create_app(car), base_url="http://127.0.0.1")


def _post(client, body):
    return client.post("/api/gg", json=body)


def test_gg_of_base_and_variant_equals_compare_envelopes(client, car):
    r = _post(client, {"fields": {BALANCE: "0.7"}, "speed_m_s": SPEED, "directions": N})
    assert r.status_code == 200, r.text
    d = r.json()
    assert d["ok"] and d["speed_m_s"] == SPEED and d["directions"] == N
    # both envelopes over the same directions: the axes' four ends
    assert d["base"]["theta_deg"] == d["edited"]["theta_deg"] == [-90.0, 0.0, 90.0, 180.0]
    ref = compare_envelopes(load_vehicle(car), load_vehicle(car, overrides={BALANCE: 0.7}),
                            SPEED, N)
    for side, env in (("base", ref.base), ("edited", ref.changed)):
        got = d[side]
        assert got["cause"] == [x.cause.kind for x in env.limits], side
        assert got["ay_g"] == pytest.approx([x.ay_m_s2 / G0 for x in env.limits], abs=1e-12)
        assert got["ax_g"] == pytest.approx([x.ax_m_s2 / G0 for x in env.limits], abs=1e-12)
    m = ref.metrics()
    for key in ("max_braking_g", "max_lateral_g", "max_drive_g", "gg_area_g2"):
        for part in ("base", "changed", "change"):
            assert d["metrics"][key][part] == pytest.approx(m[key][part], abs=1e-12), key
    assert d["verdict"] == ref.verdict()
    # the physics the verdict states: more front brake locks the front earlier (less braking,
    # the front's lock the cause of pure braking), cornering on a_x = 0 untouched
    assert d["metrics"]["max_braking_g"]["change"] < -0.05
    assert d["edited"]["cause"][0] == d["base"]["cause"][0] == "front lock"
    assert d["metrics"]["max_lateral_g"]["change"] == 0.0
    assert "braking -" in d["verdict"]


def test_gg_reuses_the_envelopes_computed(client):
    # the variant of the test above with the base's own balance: both envelopes are the base
    # file's (computed above), none is solved again
    r = _post(client, {"fields": {}, "speed_m_s": SPEED, "directions": N})
    d = r.json()
    assert r.status_code == 200 and d["cached"] and d["solves"] == 0
    assert d["base"] == d["edited"]
    assert all(v["change"] == 0.0 for v in d["metrics"].values())


def test_gg_against_a_setup_file_baseline(client, car):
    save_setup(car, "fwd_bias.toml", {BALANCE: 0.7})
    r = _post(client, {"fields": {}, "speed_m_s": SPEED, "directions": N,
                       "baseline": {"file": "fwd_bias.toml"}})
    assert r.status_code == 200, r.text
    d = r.json()
    # the base file against the forward-biased file: the braking comes back (the cache holds
    # the base's envelope; the file's is solved, and equals the variant's of the first test)
    assert d["metrics"]["max_braking_g"]["change"] > 0.05
    assert d["base"]["cause"][0] == "front lock"


@pytest.mark.parametrize(("body", "words"), [
    ({"speed_m_s": SPEED, "colour": 1}, "unknown key 'colour'"),
    ({"speed_m_s": SPEED, "fields": ["x"]}, "fields: expected an object"),
    ({"speed_m_s": SPEED, "fields": {BALANCE: 0.7}}, "fields: expected an object"),
    ({"speed_m_s": SPEED, "directions": 6}, "directions: found 6, expected a multiple of 4"),
    ({"speed_m_s": SPEED, "directions": "8"}, "directions: found '8'"),
    ({"speed_m_s": SPEED, "directions": True}, "directions: found True"),
    ({"speed_m_s": SPEED, "directions": 360}, "from 4 to 72"),
    ({"speed_m_s": SPEED, "baseline": "base"}, "baseline: expected null"),
])
def test_gg_malformed_requests_are_400_in_one_sentence(client, body, words):
    r = _post(client, body)
    assert r.status_code == 400, r.text
    msg = r.json()["message"]
    assert words in msg and "\n" not in msg and msg.count(". ") == 0


@pytest.mark.parametrize("speed", [0, -3, "fast", 1e6, None, True])
def test_gg_bad_speed_is_refused_in_one_sentence(client, speed):
    r = _post(client, {"fields": {}, "speed_m_s": speed, "directions": N})
    assert r.status_code == 422
    msg = r.json()["message"]
    assert msg.startswith("g-g speed: found ") and "expected a number of m/s in [1, 150]" in msg


def test_gg_refused_value_and_baseline_are_one_sentence(client):
    r = _post(client, {"fields": {BALANCE: "1.7"}, "speed_m_s": SPEED, "directions": N})
    assert r.status_code == 422 and BALANCE in r.json()["message"]
    r = _post(client, {"fields": {}, "speed_m_s": SPEED, "directions": N,
                       "baseline": {"file": "missing.toml"}})
    assert r.status_code == 422 and "not found in the car's folder" in r.json()["message"]
    r = _post(client, {"fields": {"front.tire.file": "x.tir"}, "speed_m_s": SPEED,
                       "directions": N})
    assert r.status_code == 422 and "file reference" in r.json()["message"]
