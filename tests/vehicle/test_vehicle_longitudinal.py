"""The longitudinal plane's vehicle-file sections ([aero.map], [brakes], [drive]): loaded into
the blocks, refused in one sentence when wrong, shown by ``check``, and without effect on a
lateral point (a_x = 0, the drive force reported, the constant aero coefficients): every
example solves it bit for bit as without them. Their use at a_x != 0 (and the map's with
aero = "map") is tested in ``tests/solver/test_longitudinal_plane.py``."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import fourdof
from fourdof.aero import AERO_MODELS, AeroMap
from fourdof.cli import main
from fourdof.vehicle import longitudinal
from fourdof.vehicle.loader import load_vehicle, load_vehicle_data

REPO = Path(__file__).resolve().parents[2]
EX = REPO / "examples"
MINIMAL = EX / "minimal" / "vehicle.toml"
G = 9.80665
CARS = ("cart_indy", "formula_ford_a", "formula_ford_b", "imsa_gts", "winston_cup")


def _timeless(o):
    """``o`` without its wall-clock times (the one thing two solves may differ in)."""
    if isinstance(o, dict):
        return {k: _timeless(v) for k, v in o.items() if k != "wall_time_s"}
    if isinstance(o, list | tuple):
        return [_timeless(v) for v in o]
    return o


def _without_sections(data: dict) -> dict:
    d = copy.deepcopy(data)
    d.pop("brakes", None)
    d.pop("drive", None)
    d.get("aero", {}).pop("map", None)
    return d


@pytest.mark.parametrize("car", CARS)
def test_every_example_has_the_sections_and_solves_exactly_as_without_them(car):
    path = EX / car / "vehicle.toml"
    v = load_vehicle(path)
    assert v.brakes is not None and v.drive is not None
    bare = load_vehicle_data(_without_sections(v.source_data), source=str(path),
                             base_dir=path.parent)
    assert bare.brakes is None and bare.drive is None and bare.aero_map is None
    a = _timeless(fourdof.solve(v, ay=0.8 * G, radius=50.0).to_dict(history=False))
    b = _timeless(fourdof.solve(bare, ay=0.8 * G, radius=50.0).to_dict(history=False))
    assert "wall_time_s" in json.dumps(fourdof.solve(v, ay=0.8 * G, radius=50.0).to_dict())
    assert json.dumps(a, sort_keys=True, default=str) == json.dumps(b, sort_keys=True,
                                                                    default=str)


@pytest.mark.parametrize("car, front_m, rear_m", [("cart_indy", 0.030, 0.045),
                                                  ("imsa_gts", 0.060, 0.070)])
def test_the_example_maps_give_the_constant_coefficients_at_static_ride(car, front_m, rear_m):
    v = load_vehicle(EX / car / "vehicle.toml")
    assert isinstance(v.aero_map, AeroMap)
    assert (v.front.ride_height_m[0], v.rear.ride_height_m[0]) == (front_m, rear_m)
    (cf, cr, cd), clamped = v.aero_map.coefficients_m2(front_m, rear_m)
    a = v.aero
    assert float(cf[0]) == pytest.approx(a.downforce_area_m2 * a.front_share, abs=1e-9)
    assert float(cr[0]) == pytest.approx(a.downforce_area_m2 * (1 - a.front_share), abs=1e-9)
    assert float(cd[0]) == pytest.approx(a.drag_area_m2, abs=1e-9)
    assert not bool(clamped)
    # and the forces are the constant model's at that ride height
    f = v.aero_map.forces_N(40.0, front_m, rear_m)
    df, dr = a.downforce_N(40.0)
    assert float(f.front_N) == pytest.approx(float(df)) and float(f.rear_N) == pytest.approx(
        float(dr))


def test_check_prints_the_new_sections(capsys):
    assert main(["check", str(EX / "cart_indy" / "vehicle.toml")]) == 0
    out = capsys.readouterr().out
    assert "brakes: balance 56.0% front (ideal at 1 g" in out
    assert "limited_slip (preload 80 N·m, locking ratio 0.35)" in out
    # P η / V at 40 m/s: 670 kW x 0.92 / 40
    assert f"40 m/s {670e3 * 0.92 / 40 / 1e3:.2f} kN" in out
    assert "aero map (inline table): front 20-40 mm x rear 35-55 mm, 9 points" in out
    assert "(brakes and drive: used by the solve at a_x ≠ 0 (solve --ax)" in out
    assert "(aero map: used by the solve with --aero map; by default it takes the constant" in out
    assert main(["check", "--json", str(EX / "imsa_gts" / "vehicle.toml")]) == 0
    lo = json.loads(capsys.readouterr().out)["longitudinal"]
    v = load_vehicle(EX / "imsa_gts" / "vehicle.toml")
    L = v.wheelbase_m
    want = ((L + v.mass.cg_x_m) + 1.0 * v.mass.cg_height_m) / L
    assert lo["brakes"]["ideal_front_share_at_1g"] == pytest.approx(want)
    assert lo["aero_map"]["source"] == "aero_map.csv"


def test_a_car_without_the_sections_prints_none_of_them(capsys):
    assert main(["check", str(MINIMAL)]) == 0
    out = capsys.readouterr().out
    assert "brakes:" not in out and "drive:" not in out and "aero map" not in out


def _write(tmp_path, extra: str, csv: str | None = None) -> Path:
    p = tmp_path / "car.toml"
    p.write_text(MINIMAL.read_text(encoding="utf-8") + "\n" + extra, encoding="utf-8")
    if csv is not None:
        (tmp_path / "map.csv").write_text(csv, encoding="utf-8")
    return p


def _refused(capsys, path, says: str, key: str | None = None) -> str:
    rc = main(["check", str(path)])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "Traceback" not in err and err.count("\n") == 1, err
    assert says in err, err
    if key:
        assert f"key '{key}'" in err, err
    return err


GRID = ("front_ride_height_mm = [30, 30, 50, 50]\nrear_ride_height_mm = [40, 60, 40, 60]\n"
        "drag_area_m2 = [1, 1, 1, 1]\n")


@pytest.mark.parametrize("extra, says, key", [
    ("[brakes]\nfront_share = 0.6\nrear_share = 0.4\n", "unknown key", "brakes.rear_share"),
    ("[brakes]\nfront_share = 1.3\n", "expected", "brakes.front_share"),
    ("[brakes]\nfront_torque_limit_N_m = 100\n", "missing", "brakes.front_share"),
    ("[drive]\ndifferential = \"viscous\"\npeak_power_kW = 100\n", "expected one of",
     "drive.differential"),
    ("[drive]\ndifferential = \"limited_slip\"\npeak_power_kW = 100\n", "missing",
     "drive.locking_ratio"),
    ("[drive]\npreload_N_m = 20\npeak_power_kW = 100\n", "only with differential",
     "drive.preload_N_m"),
    ("[drive]\nefficiency = 0.9\n", "one of the two", "drive"),
    ("[drive]\npeak_power_kW = 100\ngear_ratios = [2.0]\n", "only with a [drive.torque_curve]",
     "drive.gear_ratios"),
    ("[drive]\nfinal_drive_ratio = 3.0\ngear_ratios = [2.0]\n[drive.torque_curve]\n"
     "engine_speed_rpm = [3000, 2000]\ntorque_N_m = [100, 120]\n", "strictly increasing",
     "drive.torque_curve.engine_speed_rpm"),
    ("[drive]\nfinal_drive_ratio = 3.0\ngear_ratios = [2.0]\n[drive.torque_curve]\n"
     "engine_speed_rpm = [3000, 5000]\ntorque_N_m = [100]\n", "one torque per speed",
     "drive.torque_curve.torque_N_m"),
    ("[drive]\npeak_power_kW = 1e9\n", "expected", "drive.peak_power_kW"),
    ("[aero.map]\n" + GRID, "expected the downforce as", "aero.map"),
    ("[aero.map]\n" + GRID + "downforce_area_m2 = [1, 1, 1, 1]\nfront_share = [0.4, 0.4, 0.4]\n",
     "expected one per row", "aero.map.front_share"),
    ("[aero.map]\nfront_ride_height_mm = [30, 30, 50]\nrear_ride_height_mm = [40, 60, 40]\n"
     "drag_area_m2 = [1, 1, 1]\ndownforce_area_m2 = [1, 1, 1]\nfront_share = [0.4, 0.4, 0.4]\n",
     "a full grid", "aero.map"),
    ("[aero.map]\n" + GRID + "downforce_area_m2 = [1, 1, 1, 1]\nfront_share = [0.4, 0.4, 0.4, 0.4]\n"
     "extrapolation = \"extend\"\n", "expected one of", "aero.map.extrapolation"),
    ("[aero.map]\n" + GRID + "downforce_area_m2 = [1, 1, 1, 1]\nfront_share = [0.4, 0.4, 0.4, 0.4]\n"
     "balance = 1\n", "unknown key", "aero.map.balance"),
])
def test_bad_sections_are_refused_in_one_sentence(capsys, tmp_path, extra, says, key):
    # the minimal car has [aero]: its map goes under it
    text = extra
    if extra.startswith("[aero.map]") and "[aero]" not in MINIMAL.read_text(encoding="utf-8"):
        text = "[aero]\n" + extra
    _refused(capsys, _write(tmp_path, text), says, key)


def test_a_drive_needs_a_driven_axle(capsys, tmp_path):
    p = tmp_path / "car.toml"
    text = MINIMAL.read_text(encoding="utf-8").replace("[rear]\n", "[rear]\ndriven = false\n", 1)
    p.write_text(text + "\n[drive]\npeak_power_kW = 100\n", encoding="utf-8")
    _refused(capsys, p, "no driven axle", "drive")


def test_a_csv_map_is_read_with_its_header_units(tmp_path):
    csv = ("front_ride_height_mm,rear_ride_height_mm,downforce_area_front_m2,"
           "downforce_area_rear_m2,drag_area_m2\n"
           "30,40,0.5,0.7,0.9\n30,60,0.4,0.8,0.9\n50,40,0.3,0.7,1.0\n50,60,0.2,0.8,1.0\n")
    extra = "[aero.map]\nfile = \"map.csv\"\nextrapolation = \"refuse\"\n"
    if "[aero]" not in MINIMAL.read_text(encoding="utf-8"):
        extra = "[aero]\n" + extra
    v = load_vehicle(_write(tmp_path, extra, csv))
    am = v.aero_map
    assert am.range_m == ((0.030, 0.050), (0.040, 0.060))
    assert am.extrapolation == "refuse" and am.source == "map.csv"
    (cf, cr, cd), _ = am.coefficients_m2(np.array([0.030, 0.050]), np.array([0.060, 0.040]))
    assert cf[0].tolist() == pytest.approx([0.4, 0.3])
    assert cr[0].tolist() == pytest.approx([0.8, 0.7])
    assert cd[0].tolist() == pytest.approx([0.9, 1.0])


@pytest.mark.parametrize("csv, says", [
    ("front_ride_height_mm,rear_ride_height_mm,downforce_area_m2,front_share,drag,x\n1,2,3,4,5,6\n",
     "unknown column"),
    ("front_ride_height_mm,rear_ride_height_mm\n30,abc\n", "expected a number"),
    ("front_ride_height_mm,rear_ride_height_mm\n30\n", "expected 2"),
    ("front_ride_height_mm\n", "found no rows"),
])
def test_a_bad_csv_map_is_refused_in_one_sentence(capsys, tmp_path, csv, says):
    extra = "[aero.map]\nfile = \"map.csv\"\n"
    if "[aero]" not in MINIMAL.read_text(encoding="utf-8"):
        extra = "[aero]\n" + extra
    err = _refused(capsys, _write(tmp_path, extra, csv), says)
    assert "map.csv" in err


def test_power_in_horsepower_and_engine_speed_in_rpm_are_converted(tmp_path):
    extra = ("[drive]\npeak_power_kW = \"900 hp\"\n")
    v = load_vehicle(_write(tmp_path, extra))
    assert v.drive.peak_power_W == pytest.approx(900 * 745.69987158227022)
    extra = ("[drive]\nfinal_drive_ratio = 3.0\ngear_ratios = [2.0, 1.0]\n[drive.torque_curve]\n"
             "engine_speed_rpm = [3000, \"6000 rpm\"]\ntorque_N_m = [100, 120]\n")
    v = load_vehicle(_write(tmp_path, extra))
    assert v.drive.engine_speed_rad_s == pytest.approx((3000 * math.pi / 30, 6000 * math.pi / 30))
    assert v.drive.driven_axles == ("rear",)


def test_the_minimal_example_stays_without_the_sections():
    data = tomllib.loads(MINIMAL.read_text(encoding="utf-8"))
    assert "brakes" not in data and "drive" not in data


@pytest.mark.parametrize("car", CARS)
def test_the_constant_aero_model_gives_each_example_car_s_downforce_bit_for_bit(car):
    a = load_vehicle(EX / car / "vehicle.toml").aero
    model = AERO_MODELS.get("constant")(**dataclasses.asdict(a))
    v = np.linspace(0.0, 90.0, 37)
    for old, new in zip(a.downforce_N(v), model.downforce_N(v)):
        assert np.array_equal(old, new)
    assert np.array_equal(a.drag_N(v), model.forces_N(v).drag_N)


def test_an_oversized_csv_map_is_refused_before_it_is_read(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(longitudinal, "MAX_MAP_BYTES", 50)
    extra = "[aero.map]\nfile = \"map.csv\"\n"
    if "[aero]" not in MINIMAL.read_text(encoding="utf-8"):
        extra = "[aero]\n" + extra
    _refused(capsys, _write(tmp_path, extra, "front_ride_height_mm\n" + "30\n" * 40),
             "larger than", "aero.map.file")
