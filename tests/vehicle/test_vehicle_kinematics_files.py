"""The vehicle file with the real table / hardpoint builders: files beside the car, their errors."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from fourdof.errors import FourDofError, KinematicsError
from fourdof.registry import KINEMATICS_TYPES
from fourdof.springs import static_rates
from fourdof.vehicle.loader import load_vehicle

REPO = Path(__file__).resolve().parents[2]
FRONT_KIN = ('[front.kinematics]\ntype = "linear"\nroll_centre_height_m = 0.03\n'
             'roll_centre_lateral_m = 0.0\ncamber_gain_deg_per_m = -20\n'
             'bump_steer_deg_per_m = 0')
TABLE = "travel_mm,camber_deg,toe_deg,spring_ir\n" + "\n".join(
    f"{s},{-1.0 - 0.02 * s:.3f},0,{0.8 + 0.001 * s:.4f}" for s in range(-50, 51, 10)) + "\n"


def _need(name: str) -> None:
    if name not in KINEMATICS_TYPES.names():
        pytest.skip(f"kinematics type '{name}' not available")


def test_table_kinematics_beside_the_car(car_with, tmp_path):
    _need("table")
    (tmp_path / "front.csv").write_text(TABLE)
    p = car_with((FRONT_KIN, '[front.kinematics]\ntype = "table"\nfile = "front.csv"\n'
                  'mirror_from = "left"'),
                 ("rate_N_per_m = 60000\ninstallation_ratio = 0.8", "rate_N_per_m = 60000"))
    v = load_vehicle(p)
    assert static_rates(v.front)["spring_installation_ratio"] == pytest.approx([0.8, 0.8])
    assert "front spring installation ratio from the table kinematics" in v.notes


def test_table_not_monotone_names_the_file(car_with, tmp_path):
    _need("table")
    lines = TABLE.splitlines()
    lines[3], lines[4] = lines[4], lines[3]
    (tmp_path / "front.csv").write_text("\n".join(lines) + "\n")
    p = car_with((FRONT_KIN, '[front.kinematics]\ntype = "table"\nfile = "front.csv"\n'
                  'mirror_from = "left"'),
                 ("rate_N_per_m = 60000\ninstallation_ratio = 0.8", "rate_N_per_m = 60000"))
    with pytest.raises(FourDofError) as ei:
        load_vehicle(p)
    msg = str(ei.value)
    assert "\n" not in msg and "front.csv" in msg, msg


def test_table_file_missing_names_car_and_key(car_with):
    _need("table")
    p = car_with((FRONT_KIN, '[front.kinematics]\ntype = "table"\nfile = "nope.csv"\n'
                  'mirror_from = "left"'))
    with pytest.raises(FourDofError) as ei:
        load_vehicle(p)
    assert str(p) in str(ei.value) and "front.kinematics.file" in str(ei.value)


def _hardpoint_car(car_with, tmp_path, hp_text: str) -> Path:
    (tmp_path / "front_hp.toml").write_text(hp_text)
    return car_with((FRONT_KIN, '[front.kinematics]\ntype = "double_wishbone"\n'
                     'hardpoints = "front_hp.toml"'),
                    ("track_m = 1.50", "track_m = 1.36"),
                    ("rate_N_per_m = 60000\ninstallation_ratio = 0.8", "rate_N_per_m = 60000"))


def test_hardpoint_car_loads(car_with, tmp_path):
    _need("double_wishbone")
    hp = (REPO / "examples" / "hardpoints" / "ff_front_outboard.toml").read_text()
    v = load_vehicle(_hardpoint_car(car_with, tmp_path, hp))
    ir = static_rates(v.front)["spring_installation_ratio"]
    assert 0.3 < ir[0] < 1.2 and ir[0] == pytest.approx(ir[1])
    assert v.front.kinematics_type == "double_wishbone"


def test_hardpoints_that_cannot_assemble(car_with, tmp_path):
    _need("double_wishbone")
    hp = (REPO / "examples" / "hardpoints" / "ff_front_outboard.toml").read_text()
    # both upper inner pivots at the same point: the upper wishbone is not a wishbone
    hp = hp.replace("upper_front_inner_mm = [140.0, 310.0, 345.0]",
                    "upper_front_inner_mm = [-140.0, 310.0, 345.0]")
    p = _hardpoint_car(car_with, tmp_path, hp)
    with pytest.raises(KinematicsError) as ei:
        load_vehicle(p)
    msg = str(ei.value)
    assert "\n" not in msg and "front_hp.toml" in msg and str(p) in msg, msg
    assert "key 'front.kinematics'" in msg


def test_solid_axle_needs_the_spring_installation_ratio(car_with):
    _need("solid_axle")
    rear = ('[rear.kinematics]\ntype = "linear"\nroll_centre_height_m = 0.06\n'
            'roll_centre_lateral_m = 0.0\ncamber_gain_deg_per_m = -15\nbump_steer_deg_per_m = 0')
    p = car_with((rear, '[rear.kinematics]\ntype = "solid_axle"\nspring_base_m = 1.0\n'
                  'locating = "panhard"\npanhard_body_end_height_m = 0.3\n'
                  'panhard_axle_end_height_m = 0.25\npanhard_body_side = "left"'),
                 ("rate_N_per_m = 70000\ninstallation_ratio = 0.8", "rate_N_per_m = 70000"))
    with pytest.raises(FourDofError, match=r"rear\.spring\.installation_ratio"):
        load_vehicle(p)


def test_tir_tyre_beside_the_car(car_with, tmp_path):
    from fourdof.registry import TIRE_TYPES
    from fourdof.tire.base import MirroredTire

    if "tir" not in TIRE_TYPES.names():
        pytest.skip("tyre type 'tir' not available")
    (tmp_path / "front.tir").write_text(
        (REPO / "examples" / "tires" / "ff_front_treaded.tir").read_text())
    p = car_with(('[front.tire]\ntype = "linear"\ncornering_stiffness_N_per_deg = 500',
                  '[front.tire]\ntype = "tir"\nfile = "front.tir"'))
    v = load_vehicle(p)
    left, right = v.front.tires
    # one specification for both sides: the same model, mounted mirrored on the right
    assert isinstance(right, MirroredTire) and right.base is left
    assert v.front.loaded_radius_m[0] == pytest.approx(left.unloaded_radius_m)
    assert "front loaded radius not given; taken as the tyre's unloaded radius" in v.notes
    # absent = rigid tyre, even when the .tir file has a vertical stiffness
    assert v.front.tire_vertical_rate_N_per_m == (math.inf, math.inf)
    if left.vertical_stiffness_N_per_m is not None:
        p2 = car_with(('[front.tire]\ntype = "linear"\ncornering_stiffness_N_per_deg = 500',
                       '[front.tire]\ntype = "tir"\nfile = "front.tir"'),
                      ('track_m = 1.50', 'track_m = 1.50\ntire_vertical_rate_N_per_m = "from_tire"'))
        v2 = load_vehicle(p2)
        assert v2.front.tire_vertical_rate_N_per_m[0] == left.vertical_stiffness_N_per_m
        assert "front left tyre vertical rate from the tyre model" in v2.notes
    p = car_with(('[front.tire]\ntype = "linear"\ncornering_stiffness_N_per_deg = 500',
                  '[front.tire]\ntype = "tir"\nfile = "missing.tir"'))
    with pytest.raises(FourDofError) as ei:
        load_vehicle(p)
    assert str(p) in str(ei.value) and "front.tire.file" in str(ei.value)
