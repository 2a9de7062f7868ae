"""The worked questions of docs/worked_examples.md: their direction is asserted."""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

from fourdof.analyses.audit import chassis_sweep, frozen_and_active
from fourdof.conventions import G0
from fourdof.solver import solve
from fourdof.vehicle.loader import load_vehicle, with_overrides

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@cache
def car(name: str):
    return load_vehicle(EXAMPLES / name / "vehicle.toml")


def test_ff_front_bar_raises_front_elastic_load_transfer():
    for name in ("formula_ford_a", "formula_ford_b"):
        v = car(name)
        base = solve(v, ay=1.0 * G0, radius=50)
        bench = v.source_data["front"]["bar"]["bench_rate_N_per_m"]
        stiff = solve(with_overrides(v, {"front.bar.bench_rate_N_per_m": 1.5 * bench}),
                      ay=1.0 * G0, radius=50)
        e0 = base.axles["front"]["load_transfer_N"]["elastic"]
        e1 = stiff.axles["front"]["load_transfer_N"]["elastic"]
        assert e1 > e0 + 10.0
        assert (stiff.axles["rear"]["load_transfer_N"]["elastic"]
                < base.axles["rear"]["load_transfer_N"]["elastic"])
        assert stiff.body["steer_deg"] > base.body["steer_deg"]  # toward understeer


def test_ff_outside_front_camber_recovers_part_of_the_roll():
    # the wishbones gain negative camber in bump, so the laden FR loses less camber to the road
    # than the body rolls: d(camber FR to road) is positive but smaller than the roll angle
    for name in ("formula_ford_a", "formula_ford_b"):
        v = car(name)
        r = solve(v, ay=1.0 * G0, radius=50)
        static = math.degrees(v.front.kinematics.evaluate(0.0, 0.0).right.camber_rad)
        d_cam = r.corners["FR"]["camber_deg"] - static
        roll = r.body["roll_front_deg"]
        assert 0.0 < d_cam < roll
        assert r.corners["FL"]["camber_deg"] < math.degrees(
            v.front.kinematics.evaluate(0.0, 0.0).left.camber_rad)


def test_ff_converges_fast():
    for name in ("formula_ford_a", "formula_ford_b"):
        r = solve(car(name), ay=1.0 * G0, radius=50, method="fixed-point")
        assert r.converged and 1 < r.convergence.iterations <= 20
        assert solve(car(name), ay=1.0 * G0, radius=50).convergence.iterations <= 8


def test_pushrod_frozen_and_active_both_converge_active_needs_more_iterations():
    for name, ay_g in (("cart_indy", 1.3), ("imsa_gts", 0.8)):
        v = car(name)
        fr, ac, w = frozen_and_active(v, ay_g * G0, radius=50)
        assert w == 1.0
        assert fr.converged and ac.converged
        assert ac.convergence.iterations > fr.convergence.iterations
        # the bell-crank rises in bump: the laden corners get a stiffer wheel rate
        assert ac.corners["FR"]["wheel_rate_N_per_m"] > 1.02 * fr.corners["FR"]["wheel_rate_N_per_m"]
        assert (ac.axles["front"]["roll_stiffness_N_m_per_deg"]
                > fr.axles["front"]["roll_stiffness_N_m_per_deg"])
        assert ac.body["roll_front_deg"] < fr.body["roll_front_deg"]


def test_cup_bar_change_reaches_the_rear_on_a_stiff_chassis_not_on_a_flexible_one():
    v = car("winston_cup")
    sw = chassis_sweep(v, 0.8 * G0, 50, factor=0.6, k_values_N_m_per_deg=[1000.0, 1.0e6])
    flexible, stiff, rigid = sw["rows"]
    # softer front bar: front LT share down (less understeer) in every case
    for r in sw["rows"]:
        assert r["converged"] and r["d_lt_front_share"] < 0
    assert abs(stiff["d_lt_front_share"]) > abs(flexible["d_lt_front_share"])
    assert abs(stiff["d_lt_front_share"]) > 0.99 * abs(rigid["d_lt_front_share"])
    assert flexible["delivered_fraction"] < 0.8 < stiff["delivered_fraction"]
