"""The vehicle file loads into the Vehicle object: minimal form, units, masses, per-side values."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import fourdof
from fourdof.conventions import G0
from fourdof.springs import static_rates
from fourdof.tire.base import MirroredTire
from fourdof.vehicle import Vehicle
from fourdof.vehicle.loader import load_vehicle, load_vehicle_data

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "minimal" / "vehicle.toml"


def test_minimal_example_loads():
    v = fourdof.load_vehicle(EXAMPLE)
    assert isinstance(v, Vehicle)
    assert v.name == "minimal"
    assert v.mass.total_kg == pytest.approx(600.0)
    assert v.wheelbase_m == pytest.approx(2.6)
    assert v.front.track_m == pytest.approx(1.5) and v.rear.track_m == pytest.approx(1.45)
    assert v.front.x_m == 0.0 and v.rear.x_m == pytest.approx(-2.6)
    assert v.front.steered and not v.rear.steered
    assert v.chassis_torsional_stiffness_N_m_per_rad == pytest.approx(3000 * 180 / math.pi)
    assert sum(v.mass.corner_loads_N) == pytest.approx(600 * G0)
    assert v.mass.cg_x_m == pytest.approx(-0.55 * 2.6)
    assert v.rear.bar is None and v.front.bar.bench_rate_N_per_m == pytest.approx(20000)
    assert isinstance(v.front.tires[1], MirroredTire)  # mirror_right_tire defaults to true
    assert v.front.tire_vertical_rate_N_per_m == (math.inf, math.inf)  # absent = rigid
    # defaults that were assumed are noted
    assert "loaded radius" in v.notes and "unsprung CG height" in v.notes
    assert v.mass.unsprung_cg_height_m == pytest.approx((0.30, 0.30))
    assert v.source_file == str(EXAMPLE)
    assert v.source_data["front"]["track_m"] == 1.5


def test_vehicle_is_immutable():
    v = load_vehicle(EXAMPLE)
    with pytest.raises(dataclasses.FrozenInstanceError):
        v.wheelbase_m = 3.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        v.front.track_m = 2.0  # type: ignore[misc]
    assert isinstance(v.front.springs, tuple) and isinstance(v.mass.corner_loads_N, tuple)


def test_static_loads_from_fraction_and_lateral_cg(car_with):
    p = car_with(("front_weight_fraction = 0.45", "front_weight_fraction = 0.45\n"
                  "cg_lateral_m = 0.05"))
    v = load_vehicle(p)
    W = 600 * G0
    wf, wr = 0.45 * W, 0.55 * W
    expect = [wf * (0.5 + 0.05 / 1.5), wf * (0.5 - 0.05 / 1.5),
              wr * (0.5 + 0.05 / 1.45), wr * (0.5 - 0.05 / 1.45)]
    assert v.mass.corner_loads_N == pytest.approx(expect)
    assert v.mass.cg_y_m == pytest.approx(0.05)


def test_unit_strings_convert(car_with):
    p = car_with(("rate_N_per_m = 60000", 'rate_N_per_m = "450 lbf/in"'),
                 ("cg_height_m = 0.30", 'cg_height_m = "11.8 in"'),
                 ("track_m = 1.50", 'track_m = "1500 mm"'),
                 ("front_weight_fraction = 0.45", 'front_weight_fraction = "45 %"'))
    v = load_vehicle(p)
    assert v.front.springs[0].rate_N_per_m == pytest.approx(78807, abs=0.5)
    assert v.front.springs[0].rate_N_per_m == pytest.approx(450 * 4.4482216152605 / 0.0254)
    assert v.mass.cg_height_m == pytest.approx(11.8 * 0.0254)
    assert v.front.track_m == pytest.approx(1.5)
    assert v.mass.corner_loads_N[0] + v.mass.corner_loads_N[1] == pytest.approx(0.45 * 600 * G0)


def test_chassis_stiffness_inf_forms(car_with):
    for text in ('"inf"', "inf"):
        v = load_vehicle(car_with(("torsional_stiffness_N_m_per_deg = 3000",
                                   f"torsional_stiffness_N_m_per_deg = {text}")))
        assert math.isinf(v.chassis_torsional_stiffness_N_m_per_rad)
        assert "infinite" in v.notes


def test_corner_weights_give_loads_cg_and_cross_weight(car_with):
    p = car_with(("total_kg = 600                 # with driver\n"
                  "front_weight_fraction = 0.45\n",
                  "corner_weights_kg = {FL = 140, FR = 130, RL = 175, RR = 155}\n"))
    v = load_vehicle(p)
    w = np.array([140, 130, 175, 155.0])
    m = w.sum()
    assert v.mass.total_kg == pytest.approx(m)
    assert v.mass.corner_loads_N == pytest.approx(tuple(w * G0))
    assert v.mass.cg_x_m == pytest.approx(-2.6 * (175 + 155) / m)
    y = (1.5 / 2 * (140 - 130) + 1.45 / 2 * (175 - 155)) / m
    assert v.mass.cg_y_m == pytest.approx(y)
    assert v.from_corner_weights
    from fourdof.vehicle.summary import vehicle_summary

    s = vehicle_summary(v)
    assert s["mass"]["cross_weight_fraction"] == pytest.approx((130 + 175) / m)
    assert s["mass"]["front_weight_fraction"] == pytest.approx(270 / m)


def test_driver_is_added_to_corner_weights(car_with):
    p = car_with(("total_kg = 600                 # with driver\n"
                  "front_weight_fraction = 0.45\n",
                  "corner_weights_kg = {FL = 120, FR = 110, RL = 150, RR = 140}\n"),
                 ("unsprung_rear_kg = 34\n",
                  "unsprung_rear_kg = 34\n[mass.driver]\nmass_kg = 80\nx_m = -1.3\n"
                  "y_m = 0.1\nheight_m = 0.35\n"))
    v = load_vehicle(p)
    wd = 80 * G0
    front_d, rear_d = wd * (1 - 1.3 / 2.6), wd * 1.3 / 2.6
    expect = np.array([120, 110, 150, 140.0]) * G0 + [
        front_d * (0.5 + 0.1 / 1.5), front_d * (0.5 - 0.1 / 1.5),
        rear_d * (0.5 + 0.1 / 1.45), rear_d * (0.5 - 0.1 / 1.45)]
    assert v.mass.corner_loads_N == pytest.approx(tuple(expect))
    assert v.mass.total_kg == pytest.approx(600.0)
    assert v.driver_kg == 80
    assert v.mass.cg_height_m == pytest.approx((520 * 0.30 + 80 * 0.35) / 600)
    y_car = (1.5 / 2 * 10 + 1.45 / 2 * 10) / 520
    assert v.mass.cg_y_m == pytest.approx((520 * y_car + 80 * 0.1) / 600)


def test_unsprung_cg_height_defaults_to_loaded_radius(car_with):
    p = car_with(("[front]\ntrack_m = 1.50", "[front]\ntrack_m = 1.50\nloaded_radius_m = 0.27"))
    v = load_vehicle(p)
    assert v.front.loaded_radius_m == (0.27, 0.27)
    assert v.mass.unsprung_cg_height_m == pytest.approx((0.27, 0.30))
    assert "front unsprung CG height not given: taken as the loaded radius 270 mm" in v.notes
    # the tyre's unloaded radius is the next fallback
    p = car_with(("cornering_stiffness_N_per_deg = 600",
                  "cornering_stiffness_N_per_deg = 600\nunloaded_radius_m = 0.29"))
    v = load_vehicle(p)
    assert v.rear.loaded_radius_m == (0.29, 0.29)
    assert v.mass.unsprung_cg_height_m[1] == pytest.approx(0.29)
    assert "rear loaded radius not given; taken as the tyre's unloaded radius 290 mm" in v.notes


def test_left_right_springs_stay_different(car_with):
    p = car_with(("[front.spring]\nrate_N_per_m = 60000\ninstallation_ratio = 0.8",
                  "[front.spring.left]\nrate_N_per_m = 60000\ninstallation_ratio = 0.8\n"
                  "[front.spring.right]\nrate_N_per_m = 90000\n"
                  "motion_ratio_wheel_per_spring = 1.25"),
                 ("[rear.spring]\nrate_N_per_m = 70000",
                  "[rear.spring]\nrate_N_per_m = {left = 70000, right = 80000}"))
    v = load_vehicle(p)
    assert [s.rate_N_per_m for s in v.front.springs] == [60000, 90000]
    assert [s.rate_N_per_m for s in v.rear.springs] == [70000, 80000]
    f = static_rates(v.front)["wheel_rate_N_per_m"]
    assert f == pytest.approx([60000 * 0.64, 90000 * 0.8**2])
    r = static_rates(v.rear)["wheel_rate_N_per_m"]
    assert r == pytest.approx([70000 * 0.64, 80000 * 0.64])


def test_per_side_scalars_and_tyres(car_with):
    p = car_with(("[front]\ntrack_m = 1.50",
                  "[front]\ntrack_m = 1.50\nstatic_camber_deg = {left = -2.0, right = -3.0}\n"
                  "static_toe_in_deg = 0.1\nloaded_radius_m = {left = 0.27, right = 0.28}\n"
                  "tire_vertical_rate_N_per_m = \"1500 lbf/in\"\nmirror_right_tire = false"),
                 ("[front.tire]\ntype = \"linear\"\ncornering_stiffness_N_per_deg = 500",
                  "[front.tire.left]\ntype = \"linear\"\ncornering_stiffness_N_per_deg = 500\n"
                  "[front.tire.right]\ntype = \"linear\"\ncornering_stiffness_N_per_deg = 550"))
    v = load_vehicle(p)
    st = v.front.kinematics.evaluate(0.0, 0.0)
    assert float(st.left.camber_rad) == pytest.approx(math.radians(-2.0))
    assert float(st.right.camber_rad) == pytest.approx(math.radians(-3.0))
    # toe-in 0.1 deg: left steers right (negative), right steers left
    assert float(st.left.steer_rad) == pytest.approx(-math.radians(0.1))
    assert float(st.right.steer_rad) == pytest.approx(math.radians(0.1))
    assert v.front.loaded_radius_m == (0.27, 0.28)
    assert v.front.tire_vertical_rate_N_per_m[0] == pytest.approx(1500 * 4.4482216152605 / 0.0254)
    left, right = v.front.tires
    assert not isinstance(right, MirroredTire)
    assert -float(left.cornering_stiffness(3000.0)) == pytest.approx(500 * 180 / math.pi)
    assert -float(right.cornering_stiffness(3000.0)) == pytest.approx(550 * 180 / math.pi)


def test_bump_stops_and_bar_installation_ratio_inverse(car_with):
    p = car_with(("bench_rate_N_per_m = 20000\ninstallation_ratio = 0.5",
                  "bench_rate_N_per_m = 20000\nmotion_ratio_wheel_per_arm = 2.0"),
                 ("[rear.spring]", "[rear.bump_stop]\ngap_m = \"25 mm\"\nrate_N_per_m = 200000\n"
                  "[rear.spring]"))
    v = load_vehicle(p)
    assert static_rates(v.front)["bar_installation_ratio"] == pytest.approx([0.5, 0.5])
    assert v.rear.bump_stops[0].gap_m == pytest.approx(0.025)
    assert v.rear.bump_stops == (v.rear.bump_stops[0], v.rear.bump_stops[0])
    assert v.front.bump_stops == (None, None)


def test_bar_from_diameter_matches_hand_calculation(car_with):
    p = car_with(("bench_rate_N_per_m = 20000",
                  "diameter_m = \"20 mm\"\nactive_length_m = 0.5\narm_length_m = 0.2"))
    v = load_vehicle(p)
    # K_t = G pi d^4 / (32 L) = 79.3e9 * pi * 0.02**4 / 16 = 2491.3 N m/rad; bench = K_t / arm^2
    kt = 79.3e9 * 3.141592653589793 * 1.6e-7 / 16.0
    assert kt == pytest.approx(2491.3, abs=0.1)
    assert v.front.bar.bench_rate_N_per_m == pytest.approx(kt / 0.04)
    assert v.front.bar.torsional_rate_N_m_per_rad == pytest.approx(kt)
    # a tube of another material
    p = car_with(("bench_rate_N_per_m = 20000",
                  "diameter_m = 0.025\ninner_diameter_m = 0.019\nactive_length_m = 0.6\n"
                  "arm_length_m = 0.15\nshear_modulus_GPa = 41"))
    v = load_vehicle(p)
    kt = 41e9 * math.pi * (0.025**4 - 0.019**4) / (32 * 0.6)
    assert v.front.bar.bench_rate_N_per_m == pytest.approx(kt / 0.15**2)


def test_bar_from_torsional_rate(car_with):
    p = car_with(("bench_rate_N_per_m = 20000",
                  "torsional_rate_N_m_per_deg = 100\narm_length_m = 0.25"))
    v = load_vehicle(p)
    assert v.front.bar.bench_rate_N_per_m == pytest.approx(100 * 180 / math.pi / 0.25**2)


def test_aero_and_steering(car_with):
    p = car_with(("[geometry]", "[aero]\ndownforce_area_m2 = 1.2\nfront_share = 0.42\n"
                  "drag_area_m2 = 0.8\n[steering]\nackermann = 0.5\nsteering_ratio = 12\n"
                  "[geometry]"))
    v = load_vehicle(p)
    assert v.aero.downforce_area_m2 == 1.2 and v.aero.front_share == 0.42
    assert v.aero.air_density_kg_per_m3 == pytest.approx(1.225)
    assert v.steering.ackermann == 0.5 and v.steering.steering_ratio == 12


def test_load_vehicle_data_rebuilds_the_same_car():
    v = load_vehicle(EXAMPLE)
    v2 = load_vehicle_data(v.source_data, source=v.source_file, base_dir=EXAMPLE.parent)
    from fourdof.vehicle.summary import vehicle_summary

    assert vehicle_summary(v2) == vehicle_summary(v)
    assert v2.mass == v.mass and v2.source_file == v.source_file
    assert v2.source_data == v.source_data and v2.source_data is not v.source_data
