"""Every bad vehicle file gives one clear error naming the file, the key and what was expected."""

from __future__ import annotations

import pytest

from fourdof.config import Section
from fourdof.errors import FourDofError, InputError, KinematicsError
from fourdof.registry import KINEMATICS_TYPES
from fourdof.vehicle.loader import load_vehicle

# test-only kinematics builders (registered under names no real builder uses)
_BAD_ASSEMBLY = "_test_vehicle_cannot_assemble"
_BAD_TABLE = "_test_vehicle_not_monotone"


def _cannot_assemble(section: Section, *, context):
    raise KinematicsError("front left: the upper wishbone cannot reach the upright at 0 mm "
                          "travel")


def _not_monotone(section: Section, *, context):
    raise ValueError("column travel_m is not increasing at row 4")


if _BAD_ASSEMBLY not in KINEMATICS_TYPES.names():
    KINEMATICS_TYPES.register(_BAD_ASSEMBLY)(_cannot_assemble)
    KINEMATICS_TYPES.register(_BAD_TABLE)(_not_monotone)

FRONT_KIN = ('[front.kinematics]\ntype = "linear"\nroll_centre_height_m = 0.03\n'
             'roll_centre_lateral_m = 0.0\ncamber_gain_deg_per_m = -20\n'
             'bump_steer_deg_per_m = 0')

CASES = [
    # (id, edits, error class, key, text in the message)
    ("missing key", [("cg_height_m = 0.30\n", "")], InputError, "mass.cg_height_m", "missing"),
    ("missing table", [("[chassis]\ntorsional_stiffness_N_m_per_deg = 3000\n", "")],
     InputError, "chassis", "missing"),
    ("wrong unit", [("track_m = 1.50", 'track_m = "1.5 kg"')], InputError, "front.track_m",
     "not the same kind of quantity as m"),
    ("unknown unit", [("rate_N_per_m = 60000", 'rate_N_per_m = "60 furlong"')], InputError,
     "front.spring.rate_N_per_m", "unknown unit"),
    ("negative mass", [("total_kg = 600", "total_kg = -600")], InputError, "mass.total_kg",
     "expected a positive value"),
    ("negative unsprung", [("unsprung_rear_kg = 34", "unsprung_rear_kg = -34")], InputError,
     "mass.unsprung_rear_kg", "expected at least 0"),
    ("track too wide", [("track_m = 1.50", "track_m = 3.5")], InputError, "front.track_m",
     "expected at most 3 m"),
    ("track too narrow", [("track_m = 1.45", "track_m = 0.3")], InputError, "rear.track_m",
     "expected at least 0.5 m"),
    ("wheelbase long", [("wheelbase_m = 2.60", "wheelbase_m = 7")], InputError,
     "geometry.wheelbase_m", "expected at most 5 m"),
    ("wheelbase short", [("wheelbase_m = 2.60", "wheelbase_m = 0.8")], InputError,
     "geometry.wheelbase_m", "expected at least 1 m"),
    ("cg high", [("cg_height_m = 0.30", "cg_height_m = 2.5")], InputError, "mass.cg_height_m",
     "expected at most 2 m"),
    ("cg low", [("cg_height_m = 0.30", "cg_height_m = 0.01")], InputError, "mass.cg_height_m",
     "expected at least 0.05 m"),
    ("front fraction 1.2", [("front_weight_fraction = 0.45", "front_weight_fraction = 1.2")],
     InputError, "mass.front_weight_fraction", "strictly between 0 and 1"),
    ("front fraction 0", [("front_weight_fraction = 0.45", "front_weight_fraction = 0")],
     InputError, "mass.front_weight_fraction", "strictly between 0 and 1"),
    ("unsprung >= total", [("unsprung_front_kg = 30", "unsprung_front_kg = 300"),
                           ("unsprung_rear_kg = 34", "unsprung_rear_kg = 300")],
     InputError, "mass.unsprung_front_kg", "not less than the car's mass 600 kg"),
    ("spring rate zero", [("rate_N_per_m = 60000", "rate_N_per_m = 0")], InputError,
     "front.spring.rate_N_per_m", "expected a positive value"),
    ("spring rate negative", [("rate_N_per_m = 70000", "rate_N_per_m = -70000")], InputError,
     "rear.spring.rate_N_per_m", "expected a positive value"),
    ("spring rate not a number", [("rate_N_per_m = 70000", "rate_N_per_m = true")], InputError,
     "rear.spring.rate_N_per_m", "expected a number"),
    ("spring IR missing", [("rate_N_per_m = 70000\ninstallation_ratio = 0.8",
                            "rate_N_per_m = 70000")], InputError,
     "rear.spring.installation_ratio", "give one of installation_ratio, "
     "motion_ratio_wheel_per_spring"),
    ("spring IR twice", [("rate_N_per_m = 70000\ninstallation_ratio = 0.8",
                          "rate_N_per_m = 70000\ninstallation_ratio = 0.8\n"
                          "motion_ratio_wheel_per_spring = 1.25")], InputError,
     "rear.spring.motion_ratio_wheel_per_spring", "give only one of"),
    ("spring preload", [("rate_N_per_m = 70000", "rate_N_per_m = 70000\npreload_N = 500")],
     InputError, "rear.spring.preload_N", "preload is not an input"),
    ("bar two forms", [("bench_rate_N_per_m = 20000", "bench_rate_N_per_m = 20000\n"
                        "diameter_m = 0.02")], InputError, "front.bar.diameter_m",
     "give only one of"),
    ("bar no rate", [("bench_rate_N_per_m = 20000\n", "")], InputError,
     "front.bar.bench_rate_N_per_m", "missing"),
    ("bar diameter without length", [("bench_rate_N_per_m = 20000",
                                      "diameter_m = 0.02\narm_length_m = 0.2")],
     InputError, "front.bar.active_length_m", "missing"),
    ("one-sided spring table", [("[rear.spring]", "[rear.spring.left]")], InputError,
     "rear.spring.right", "required too"),
    ("per-side value without right", [("track_m = 1.50", "track_m = 1.50\n"
                                       "static_camber_deg = {left = -2}")], InputError,
     "front.static_camber_deg.right", "missing"),
    ("mixed per-side table", [("rate_N_per_m = 70000", "rate_N_per_m = 70000\n"
                               "left = {rate_N_per_m = 1}")], InputError,
     "rear.spring.rate_N_per_m", "not both"),
    ("corner weights and fraction", [("total_kg = 600 ",
                                      "corner_weights_kg = {FL=1,FR=1,RL=1,RR=1} #")],
     InputError, "mass.front_weight_fraction", "not allowed with corner_weights_kg"),
    ("corner weights and total", [("total_kg = 600 ", "total_kg = 600\n"
                                   "corner_weights_kg = {FL=1,FR=1,RL=1,RR=1} #")],
     InputError, "mass.corner_weights_kg", "not both"),
    ("corner weight negative", [("total_kg = 600                 # with driver\n"
                                 "front_weight_fraction = 0.45\n",
                                 "corner_weights_kg = {FL=140, FR=-130, RL=170, RR=160}\n")],
     InputError, "mass.corner_weights_kg.FR", "expected at least 0"),
    ("corner weight missing", [("total_kg = 600                 # with driver\n"
                                "front_weight_fraction = 0.45\n",
                                "corner_weights_kg = {FL=140, FR=130, RL=170}\n")],
     InputError, "mass.corner_weights_kg.RR", "missing"),
    ("driver ahead of the front axle", [("unsprung_rear_kg = 34\n",
                                         "unsprung_rear_kg = 34\n[mass.driver]\nmass_kg = 75\n"
                                         "x_m = 1.2\nheight_m = 0.3\n")],
     InputError, "mass.driver.x_m", "behind it is negative"),
    ("corner lighter than its unsprung mass", [("front_weight_fraction = 0.45",
                                                "front_weight_fraction = 0.45\n"
                                                "cg_lateral_m = 0.70")],
     InputError, "mass.cg_lateral_m", "corner FR carries"),
    ("chassis not positive", [("torsional_stiffness_N_m_per_deg = 3000",
                               "torsional_stiffness_N_m_per_deg = 0")], InputError,
     "chassis.torsional_stiffness_N_m_per_deg", "expected a positive value"),
    ("tyre type missing", [('[front.tire]\ntype = "linear"\n', "[front.tire]\n")], InputError,
     "front.tire.type", "missing; expected one of"),
    ("tyre stiffness missing", [("cornering_stiffness_N_per_deg = 500",
                                 "camber_stiffness_N_per_deg = 10")], InputError,
     "front.tire.cornering_stiffness_N_per_deg", "missing"),
    ("kinematics key missing", [("roll_centre_height_m = 0.06\n", "")], InputError,
     "rear.kinematics.roll_centre_height_m", "missing"),
    ("kinematics type misspelt", [(FRONT_KIN, '[front.kinematics]\ntype = "lineer"\n'
                                   "roll_centre_height_m = 0.03")], InputError,
     "front.kinematics.type", "did you mean 'linear'"),
    ("hardpoints cannot assemble", [(FRONT_KIN, f'[front.kinematics]\ntype = "{_BAD_ASSEMBLY}"')],
     KinematicsError, "front.kinematics", "cannot reach the upright"),
    ("table not monotone", [(FRONT_KIN, f'[front.kinematics]\ntype = "{_BAD_TABLE}"')],
     InputError, "front.kinematics", "not increasing"),
    ("aero share", [("[geometry]", "[aero]\nfront_share = 1.4\n[geometry]")], InputError,
     "aero.front_share", "expected at most 1"),
    ("ackermann", [("[geometry]", "[steering]\nackermann = -0.2\n[geometry]")], InputError,
     "steering.ackermann", "expected at least 0"),
    ("steered not a bool", [("track_m = 1.45", 'track_m = 1.45\nsteered = "no"')], InputError,
     "rear.steered", "expected true or false"),
]


@pytest.mark.parametrize(("edits", "cls", "key", "text"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_bad_file_gives_one_line_naming_file_and_key(car_with, edits, cls, key, text):
    p = car_with(*edits)
    with pytest.raises(FourDofError) as ei:
        load_vehicle(p)
    err = ei.value
    msg = str(err)
    assert isinstance(err, cls), msg
    assert "\n" not in msg
    assert str(p) in msg
    assert f"key '{key}'" in msg, msg
    assert text in msg, msg


UNKNOWN = [
    ("top level", ("[geometry]", "[geometri]\n[geometry]"), "geometri", "geometry"),
    ("table name", ("[front.bar]", "[front.barr]"), "front.barr", "bar"),
    ("mass", ("total_kg = 600", "totl_kg = 1\ntotal_kg = 600"), "mass.totl_kg", "total_kg"),
    ("axle", ("track_m = 1.50", "track_m = 1.50\ntrak_m = 1.5"), "front.trak_m", "track_m"),
    ("spring", ("rate_N_per_m = 60000", "rate_N_per_m = 60000\nrate_N_per_mm = 60"),
     "front.spring.rate_N_per_mm", "rate_N_per_m"),
    ("bar", ("bench_rate_N_per_m = 20000", "bench_rate_N_per_m = 20000\nbench_rat_N_per_m = 1"),
     "front.bar.bench_rat_N_per_m", "bench_rate_N_per_m"),
    ("tyre", ("cornering_stiffness_N_per_deg = 600",
              "cornering_stiffness_N_per_deg = 600\ncamber_stifness_N_per_deg = 5"),
     "rear.tire.camber_stifness_N_per_deg", "camber_stiffness_N_per_deg"),
    ("kinematics", ("camber_gain_deg_per_m = -15", "camber_gain_deg_per_m = -15\n"
                    "camber_gian_deg_per_m = 1"),
     "rear.kinematics.camber_gian_deg_per_m", "camber_gain_deg_per_m"),
    ("chassis", ("torsional_stiffness_N_m_per_deg = 3000",
                 "torsional_stiffness_N_m_per_deg = 3000\ntorsion_stiffness_N_m_per_deg = 1"),
     "chassis.torsion_stiffness_N_m_per_deg", "torsional_stiffness_N_m_per_deg"),
    ("driver", ("unsprung_rear_kg = 34\n", "unsprung_rear_kg = 34\n[mass.driver]\nmass_kg = 75\n"
                "x_m = -1.2\nheight_m = 0.3\nheigth_m = 0.3\n"),
     "mass.driver.heigth_m", "height_m"),
]


@pytest.mark.parametrize(("edit", "key", "suggestion"), [u[1:] for u in UNKNOWN],
                         ids=[u[0] for u in UNKNOWN])
def test_unknown_keys_are_errors_with_did_you_mean(car_with, edit, key, suggestion):
    p = car_with(edit)
    with pytest.raises(InputError) as ei:
        load_vehicle(p)
    msg = str(ei.value)
    assert "\n" not in msg and str(p) in msg
    assert f"key '{key}': unknown key" in msg, msg
    assert f"did you mean '{suggestion}'" in msg, msg


def test_toml_syntax_error_names_file_and_line(car_with):
    p = car_with(("wheelbase_m = 2.60", "wheelbase_m = = 2.60"))
    with pytest.raises(InputError) as ei:
        load_vehicle(p)
    msg = str(ei.value)
    line = p.read_text().splitlines().index("wheelbase_m = = 2.60") + 1
    assert msg.startswith(f"{p}, line {line}: TOML syntax error"), msg
    assert "\n" not in msg and ei.value.line == line


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="vehicle file not found"):
        load_vehicle(tmp_path / "nope.toml")
