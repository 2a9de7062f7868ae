"""Overrides: dotted keys set in the raw file before building; parse_set_options; rebuilds."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from fourdof.errors import InputError
from fourdof.kinematics.base import AxleContext
from fourdof.registry import KINEMATICS_TYPES
from fourdof.springs import static_rates
from fourdof.vehicle.loader import load_vehicle, load_vehicle_data, with_overrides
from fourdof.vehicle.overrides import apply_overrides, parse_set_options

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "minimal" / "vehicle.toml"

_RECORD = "_test_vehicle_record_context"
SEEN: list[AxleContext] = []


def _record(section, *, context):
    SEEN.append(context)
    return KINEMATICS_TYPES.get("linear")(section, context=context)


if _RECORD not in KINEMATICS_TYPES.names():
    KINEMATICS_TYPES.register(_RECORD)(_record)


def test_overrides_set_values():
    v = load_vehicle(EXAMPLE, overrides={"front.bar.bench_rate_N_per_m": 12000,
                                         "mass.cg_height_m": "320 mm"})
    assert v.front.bar.bench_rate_N_per_m == 12000
    assert v.mass.cg_height_m == pytest.approx(0.32)
    assert v.source_data["front"]["bar"]["bench_rate_N_per_m"] == 12000
    base = load_vehicle(EXAMPLE)
    assert base.front.bar.bench_rate_N_per_m == 20000


def test_overrides_create_tables():
    v = load_vehicle(EXAMPLE, overrides={"rear.bar.bench_rate_N_per_m": 5000,
                                         "rear.bar.installation_ratio": 0.6,
                                         "front.bump_stop.gap_m": 0.02,
                                         "front.bump_stop.rate_N_per_m": 1e5})
    assert v.rear.bar.bench_rate_N_per_m == 5000
    assert static_rates(v.rear)["bar_installation_ratio"] == pytest.approx([0.6, 0.6])
    assert v.front.bump_stops[1].gap_m == 0.02


def test_bad_override_key_fails_validation():
    with pytest.raises(InputError) as ei:
        load_vehicle(EXAMPLE, overrides={"front.bar.bench_rate": 12000})
    msg = str(ei.value)
    assert str(EXAMPLE) in msg and "key 'front.bar.bench_rate': unknown key" in msg
    assert "did you mean 'bench_rate_N_per_m'" in msg
    with pytest.raises(InputError, match=r"key 'front\.track_m'"):
        load_vehicle(EXAMPLE, overrides={"front.track_m": "2 kg"})
    with pytest.raises(InputError, match="is a value"):
        load_vehicle(EXAMPLE, overrides={"front.track_m.x": 1.0})
    with pytest.raises(InputError, match="not a dotted key"):
        load_vehicle(EXAMPLE, overrides={"front..track_m": 1.0})


def test_one_side_override_splits_a_both_sides_value():
    v = load_vehicle(EXAMPLE, overrides={"front.spring.right.rate_N_per_m": 80000,
                                         "rear.static_camber_deg": -2.0,
                                         "rear.static_camber_deg.left": -1.5})
    assert [s.rate_N_per_m for s in v.front.springs] == [60000, 80000]
    assert v.source_data["front"]["spring"]["left"]["installation_ratio"] == 0.8
    st = v.rear.kinematics.evaluate(0.0, 0.0)
    assert float(st.left.camber_rad) == pytest.approx(math.radians(-1.5))
    assert float(st.right.camber_rad) == pytest.approx(math.radians(-2.0))
    # a one-sided value on a key that was absent leaves the other side missing: an error
    with pytest.raises(InputError, match=r"rear\.static_camber_deg\.right'"):
        load_vehicle(EXAMPLE, overrides={"rear.static_camber_deg.left": -1.5})


def test_apply_overrides_does_not_touch_the_input():
    data = {"front": {"spring": {"rate_N_per_m": 1}}}
    out = apply_overrides(data, {"front.spring.rate_N_per_m": 2, "aero.drag_area_m2": 0.5})
    assert data == {"front": {"spring": {"rate_N_per_m": 1}}}
    assert out == {"front": {"spring": {"rate_N_per_m": 2}}, "aero": {"drag_area_m2": 0.5}}


def test_parse_set_options():
    got = parse_set_options([
        "front.bar.bench_rate_N_per_m=12000",
        "front.spring.rate_N_per_m=450 lbf/in",
        "rear.spring.rate_N_per_m='5.2 in'",
        'name="my car"',
        "front.mirror_right_tire=false",
        "chassis.torsional_stiffness_N_m_per_deg=inf",
        "mass.cg_height_m = 0.31",
        "front.static_camber_deg={left = -2, right = -2.5}",
        "steering.ackermann=0.5",
    ])
    assert got == {
        "front.bar.bench_rate_N_per_m": 12000,
        "front.spring.rate_N_per_m": "450 lbf/in",
        "rear.spring.rate_N_per_m": "5.2 in",
        "name": "my car",
        "front.mirror_right_tire": False,
        "chassis.torsional_stiffness_N_m_per_deg": math.inf,
        "mass.cg_height_m": 0.31,
        "front.static_camber_deg": {"left": -2, "right": -2.5},
        "steering.ackermann": 0.5,
    }
    for bad in ("nokey", "=3", "a b=3", "front.x="):
        with pytest.raises(InputError):
            parse_set_options([bad])


def test_with_overrides_and_load_vehicle_data():
    v = load_vehicle(EXAMPLE)
    v2 = with_overrides(v, {"rear.spring.rate_N_per_m": 90000})
    assert v2.rear.springs[0].rate_N_per_m == 90000 and v.rear.springs[0].rate_N_per_m == 70000
    v3 = with_overrides(v2, {"front.track_m": 1.6})
    assert v3.rear.springs[0].rate_N_per_m == 90000 and v3.front.track_m == 1.6
    assert v3.source_file == v.source_file
    data = dict(v.source_data)
    v4 = load_vehicle_data(data, source="variant.toml", base_dir=EXAMPLE.parent,
                           overrides={"geometry.wheelbase_m": 2.7})
    assert v4.wheelbase_m == 2.7 and v4.source_file == str(EXAMPLE.parent / "variant.toml")
    with pytest.raises(InputError) as ei:
        load_vehicle_data(data, source="variant.toml", base_dir=EXAMPLE.parent,
                          overrides={"geometry.wheelbase_m": 9})
    assert "variant.toml key 'geometry.wheelbase_m'" in str(ei.value)


def test_kinematics_builder_receives_the_axle_context():
    SEEN.clear()
    ov = {"front.kinematics.type": _RECORD, "rear.kinematics.type": _RECORD,
          "front.static_camber_deg": {"left": -2.0, "right": -2.5},
          "front.static_toe_in_deg": 0.1, "front.loaded_radius_m": 0.27,
          "rear.bar.bench_rate_N_per_m": 4000, "rear.bar.motion_ratio_wheel_per_arm": 2.0}
    v = load_vehicle(EXAMPLE, overrides=ov)
    front, rear = SEEN
    assert front.axle == "front" and rear.axle == "rear"
    assert front.x_m == 0.0 and rear.x_m == pytest.approx(-2.6)
    assert front.track_m == 1.5 and rear.track_m == 1.45
    assert front.steered and not rear.steered
    assert front.spring_installation_ratio == (0.8, 0.8)
    assert front.bar_installation_ratio == 0.5 and rear.bar_installation_ratio == 0.5
    assert front.static_camber_rad == pytest.approx((math.radians(-2.0), math.radians(-2.5)))
    assert front.static_toe_in_rad == pytest.approx((math.radians(0.1),) * 2)
    assert rear.static_camber_rad == (None, None) and rear.static_toe_in_rad == (None, None)
    assert front.loaded_radius_m == (0.27, 0.27) and rear.loaded_radius_m == (0.30, 0.30)
    assert v.front.kinematics_type == _RECORD


def test_override_in_one_form_replaces_the_other_forms_of_a_bar(tmp_path):
    from fourdof.vehicle.overrides import apply_overrides

    data = {"front": {"bar": {"diameter_m": 0.03, "active_length_m": 0.6, "arm_length_m": 0.2}}}
    out = apply_overrides(data, {"front.bar.bench_rate_N_per_m": 12000})
    assert out["front"]["bar"] == {"bench_rate_N_per_m": 12000}
    out = apply_overrides(data, {"front.bar.diameter_m": 0.032})
    assert out["front"]["bar"] == {"diameter_m": 0.032, "active_length_m": 0.6, "arm_length_m": 0.2}
    out = apply_overrides({"rear": {"spring": {"motion_ratio_wheel_per_spring": 1.4}}},
                          {"rear.spring.installation_ratio": 0.7})
    assert out["rear"]["spring"] == {"installation_ratio": 0.7}
