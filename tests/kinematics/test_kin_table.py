"""Table corners: CSV columns, smoothness, range errors, round trip from hardpoints."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from kinhelpers import TABLE_CSV, parallel_hp

from fourdof.config import Section
from fourdof.errors import InputError, KinematicsError
from fourdof.kinematics import builders  # noqa: F401
from fourdof.kinematics.base import AxleContext, IndependentAxle
from fourdof.kinematics.hardpoints import HardpointCorner
from fourdof.kinematics.table import CornerCurves, TableCorner, write_table_csv
from fourdof.registry import KINEMATICS_TYPES


def ctx(**kw):
    base = dict(axle="rear", track_m=1.4, x_m=-2.5, loaded_radius_m=(0.3, 0.3),
                static_camber_rad=(None, None), static_toe_in_rad=(None, None))
    base.update(kw)
    return AxleContext(**base)


def build(tmp_path, data, **kw):
    sec = Section(data, file=str(tmp_path / "car.toml"), path="rear.kinematics")
    return KINEMATICS_TYPES.get("table")(sec, context=ctx(**kw))


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


CSV = TABLE_CSV


def test_table_columns_and_inverse_motion_ratio(tmp_path):
    write(tmp_path, "k.csv", CSV)
    ax = build(tmp_path, {"type": "table", "file": "k.csv", "mirror_from": "left"})
    st = ax.evaluate(np.array([0.0, 0.02]), np.array([0.0, 0.02]))
    assert np.allclose(st.left.spring_ir, [1 / 1.4, 1 / 1.35])
    assert np.allclose(st.left.camber_rad, np.radians([0.0, -0.45]))
    assert np.allclose(st.right.camber_rad, np.radians([0.0, -0.45]))
    # toe-in: left steer negative, right positive
    assert np.allclose(st.left.steer_rad, [0.0, np.radians(0.01)])
    assert np.allclose(st.right.steer_rad, [0.0, -np.radians(0.01)])
    assert np.allclose(st.left.cp_y_m, [0.7, 0.7 - 0.0002])
    assert np.allclose(st.right.cp_y_m, [-0.7, -0.7 + 0.0002])
    # jacking angle 3 deg rising inboard -> left slope negative, right positive
    assert math.isclose(float(st.left.force_line_tan[0]), -math.tan(math.radians(3)))
    assert math.isclose(float(st.right.force_line_tan[0]), math.tan(math.radians(3)))
    assert math.isclose(float(st.roll_centre_height_m[0]), 0.7 * math.tan(math.radians(3)))
    # spring travel is the integral of the IR (consistent with wheel rate k IR^2)
    s = np.linspace(-0.04, 0.04, 801)
    c = ax.left
    tr = c.evaluate(s).spring_travel_m
    assert abs(float(c.evaluate(0.0).spring_travel_m)) < 1e-15
    assert np.max(np.abs(np.gradient(tr, s) - c.evaluate(s).spring_ir)[1:-1]) < 1e-6


def test_one_file_needs_explicit_mirror(tmp_path):
    write(tmp_path, "k.csv", CSV)
    with pytest.raises(InputError, match="mirror_from"):
        build(tmp_path, {"type": "table", "file": "k.csv"})


def test_non_increasing_travel_names_file_row_value(tmp_path):
    bad = CSV.replace("20,-0.45", "-20,-0.45")
    write(tmp_path, "bad.csv", bad)
    with pytest.raises(InputError, match=r"bad\.csv, line 6: travel must be strictly increasing: "
                                         r"found -20 mm"):
        build(tmp_path, {"type": "table", "file": "bad.csv", "mirror_from": "left"})


def test_unknown_column_and_bad_number(tmp_path):
    write(tmp_path, "u.csv", CSV.replace("scrub_mm", "scrubb_mm"))
    with pytest.raises(InputError, match="unknown column 'scrubb_mm'"):
        build(tmp_path, {"type": "table", "file": "u.csv", "mirror_from": "left"})
    write(tmp_path, "n.csv", CSV.replace("0.4,0.01", "x,0.01"))
    with pytest.raises(InputError, match="line 4"):
        build(tmp_path, {"type": "table", "file": "n.csv", "mirror_from": "left"})


def test_out_of_range_error_and_linear_extrapolation(tmp_path):
    write(tmp_path, "k.csv", CSV)
    ax = build(tmp_path, {"type": "table", "file": "k.csv", "mirror_from": "left"})
    with pytest.raises(KinematicsError, match=r"rear left .*wheel travel 50\.0 mm is outside"):
        ax.evaluate(0.05, 0.0)
    ax2 = build(tmp_path, {"type": "table", "file": "k.csv", "mirror_from": "left",
                           "extrapolate": "linear"})
    a, b, c = (float(ax2.left.evaluate(x).camber_rad) for x in (0.04, 0.05, 0.06))
    assert math.isclose(b - a, c - b, rel_tol=1e-9)
    assert math.isclose(float(ax2.left.evaluate(0.06).spring_ir), 1 / 1.3, rel_tol=1e-9)


def test_two_sources_and_defaults(tmp_path):
    write(tmp_path, "k.csv", CSV)
    with pytest.raises(InputError, match="given twice"):
        build(tmp_path, {"type": "table", "file": "k.csv", "mirror_from": "left"},
              spring_installation_ratio=(0.7, 0.7))
    write(tmp_path, "c.csv", "travel_mm,camber_deg\n-20,0.4\n-10,0.2\n0,0\n10,-0.2\n20,-0.4\n")
    ax = build(tmp_path, {"type": "table", "file_left": "c.csv", "file_right": "c.csv"},
               spring_installation_ratio=(0.6, 0.65), bar_installation_ratio=0.4)
    st = ax.evaluate(0.01, 0.01)
    assert math.isclose(float(st.left.spring_ir), 0.6) and math.isclose(float(st.right.spring_ir), 0.65)
    assert math.isclose(float(st.left.bar_ir), 0.4)


def test_ir_sign_change_is_a_toggle_error():
    s = np.linspace(-0.04, 0.04, 9)
    with pytest.raises(KinematicsError, match="toggle"):
        TableCorner(CornerCurves(travel_m=s, spring_ir=0.5 - 20 * s), side=1, half_track_m=0.7,
                    name="front left")


def test_round_trip_hardpoints_to_csv_to_table(tmp_path):
    hp = parallel_hp(upper_front_inner=np.array([0.15, 0.3, 0.38]),
                     upper_rear_inner=np.array([-0.15, 0.3, 0.38]))
    for side_hp, side in ((hp, "left"), (hp.mirrored(), "right")):
        c = HardpointCorner(side_hp)
        write_table_csv(tmp_path / f"{side}.csv", c.curves, side=c.side)
    axt = build(tmp_path, {"type": "table", "file_left": "left.csv", "file_right": "right.csv"})
    axh = IndependentAxle(HardpointCorner(hp), HardpointCorner(hp.mirrored()))
    s = np.linspace(-0.055, 0.055, 37)
    a, b = axh.evaluate(s, -s), axt.evaluate(s, -s)
    for f in ("camber_rad", "steer_rad", "cp_y_m", "force_line_tan", "spring_ir", "spring_travel_m"):
        assert np.allclose(getattr(a.left, f), getattr(b.left, f), atol=1e-7), f
        assert np.allclose(getattr(a.right, f), getattr(b.right, f), atol=1e-7), f
    assert np.allclose(a.roll_centre_height_m, b.roll_centre_height_m, atol=1e-6)


def test_frozen_motion_ratio():
    c = HardpointCorner(parallel_hp())
    f = c.frozen_motion_ratio()
    assert f.motion_ratio_frozen and not c.motion_ratio_frozen
    st = f.evaluate(np.array([-0.04, 0.04]))
    assert np.allclose(st.spring_ir, c.static_spring_ir)
    assert np.allclose(st.spring_travel_m, c.static_spring_ir * np.array([-0.04, 0.04]))


def test_evaluation_speed_arrays_of_20():
    hp = parallel_hp()
    ax = IndependentAxle(HardpointCorner(hp), HardpointCorner(hp.mirrored()))
    s = np.linspace(-0.03, 0.03, 20)
    ax.evaluate(s, -s)
    n = 2000
    t0 = time.perf_counter()
    for _ in range(n):
        ax.evaluate(s, -s)
    us = (time.perf_counter() - t0) / n * 1e6
    print(f"AxleKinematics.evaluate on arrays of 20: {us:.1f} us")
    assert us < 1000
