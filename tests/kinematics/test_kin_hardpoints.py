"""Double-wishbone hardpoint corners against analytic linkages."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from kinhelpers import EXAMPLES, A, parallel_hp, rocker_hp

from fourdof.config import Section
from fourdof.errors import InputError, KinematicsError
from fourdof.kinematics import builders  # noqa: F401
from fourdof.kinematics.analysis import roll_centre_migration
from fourdof.kinematics.base import AxleContext, IndependentAxle
from fourdof.kinematics.hardpoints import Attachment, HardpointCorner
from fourdof.registry import KINEMATICS_TYPES


def ctx(track, r, **kw):
    return AxleContext(axle="front", track_m=track, x_m=0.0, loaded_radius_m=(r, r),
                       static_camber_rad=(None, None), static_toe_in_rad=(None, None), **kw)


def build_file(name, track, r, **kw):
    sec = Section({"type": "double_wishbone", "hardpoints": str(EXAMPLES / name), **kw},
                  file=str(EXAMPLES / "car.toml"), path="front.kinematics")
    return KINEMATICS_TYPES.get("double_wishbone")(sec, context=ctx(track, r))


def test_parallel_equal_wishbones_no_camber_change_rc_at_ground():
    hp = parallel_hp()
    ax = IndependentAxle(HardpointCorner(hp), HardpointCorner(hp.mirrored()))
    s = np.linspace(-0.05, 0.05, 11)
    st = ax.evaluate(s, s)
    assert np.max(np.abs(st.left.camber_rad)) < 1e-9
    assert np.max(np.abs(st.left.steer_rad)) < 1e-9
    h0 = ax.evaluate(0.0, 0.0)
    assert abs(float(h0.roll_centre_height_m)) < 1e-9
    assert abs(float(h0.left.force_line_tan)) < 1e-9


def test_rocker_closed_form_installation_ratio():
    a, b = 0.1, 0.08
    c = HardpointCorner(rocker_hp(a, b))
    assert math.isclose(float(c.evaluate(0.0).spring_ir), b / a, rel_tol=1e-6)


def test_bar_ir_from_wishbone_drop_link():
    hp = parallel_hp(bar=Attachment("lower", A(0, 0.5, 0.1), A(0, 0.5, 0.3)))
    c = HardpointCorner(hp)
    # the pickup is 0.3 of the 0.4 m lower arm from its axis; the arm's outer end moves with the wheel
    assert math.isclose(float(c.evaluate(0.0).bar_ir), 0.75, rel_tol=1e-6)
    assert math.isclose(c.alignment["bar_ir"], 0.75, rel_tol=1e-6)


def test_pushrod_ir_varies_and_matches_fine_difference():
    ax = build_file("indy_front_pushrod.toml", 1.727, 0.315)
    c = ax.left
    ir = c.evaluate(np.array([-0.04, 0.0, 0.04])).spring_ir
    assert ir[2] / ir[1] - 1 > 0.10 and 1 - ir[0] / ir[1] > 0.10
    # a fine sweep of the linkage itself, differenced, against the spline IR
    s = np.linspace(-0.04, 0.04, 161)
    tr = c.linkage.sweep(s)["spring_travel_m"]
    fd = np.gradient(tr, s)
    assert np.max(np.abs(fd[2:-2] - c.evaluate(s[2:-2]).spring_ir)) < 1e-4
    # spline spring travel (integrated IR) matches the linkage's spring travel
    assert np.max(np.abs(c.evaluate(s).spring_travel_m - tr)) < 1e-6


def test_sla_negative_camber_gain_rc_above_ground_falls_in_bump():
    ax = build_file("ff_front_outboard.toml", 1.36, 0.27)
    s = np.array([-0.02, 0.0, 0.02])
    st = ax.evaluate(s, s)
    assert np.all(np.diff(st.left.camber_rad) < 0) and np.all(np.diff(st.right.camber_rad) < 0)
    assert 0.02 < float(st.roll_centre_height_m[1]) < 0.05
    assert np.all(np.diff(st.roll_centre_height_m) < 0)
    # camber gain from the spline matches the implicit derivative of the linkage
    c = ax.left
    assert np.allclose(c._dpp(c.curves.travel_m)[:, 0], c.exact["camber_gain_rad_per_m"],
                       atol=2e-4)


def test_asymmetric_car_lateral_roll_centre():
    hp = parallel_hp()
    hp_sla = replace(hp, upper_front_inner=A(0.15, 0.3, 0.38), upper_rear_inner=A(-0.15, 0.3, 0.38),
                     lower_front_inner=A(0.15, 0.2, 0.12), lower_rear_inner=A(-0.15, 0.2, 0.12))
    ax = IndependentAxle(HardpointCorner(hp_sla), HardpointCorner(hp.mirrored()))
    st = ax.evaluate(0.0, 0.0)
    assert abs(float(st.roll_centre_lateral_m)) > 0.05


def test_symmetric_car_in_roll_matches_mirrored_check():
    ax = build_file("ff_front_outboard.toml", 1.36, 0.27)
    m = roll_centre_migration(ax, 1.36, roll_deg=np.array([-2.0, -1.0, 0.0, 1.0, 2.0]))
    h, y = m["rc_height_vs_roll_m"], m["rc_lateral_vs_roll_m"]
    assert np.allclose(h, h[::-1], atol=1e-9)
    assert np.allclose(y, -y[::-1], atol=1e-9)
    assert abs(y[2]) < 1e-9


def test_static_alignment_hand_calculation():
    hp = parallel_hp(upper_outer=A(-0.02, 0.57, 0.4), upper_front_inner=A(0.15, 0.17, 0.4),
                     upper_rear_inner=A(-0.15, 0.17, 0.4))
    al = HardpointCorner(hp).alignment
    assert math.isclose(al["kingpin_inclination_deg"], math.degrees(math.atan(0.03 / 0.3)), rel_tol=1e-9)
    assert math.isclose(al["caster_deg"], math.degrees(math.atan(0.02 / 0.3)), rel_tol=1e-9)
    # kingpin axis meets the ground at y = 0.6 + 0.01, x = 0.0067; contact patch at (0, 0.7, 0)
    assert math.isclose(al["scrub_radius_m"], 0.09, rel_tol=1e-9)
    assert math.isclose(al["mechanical_trail_m"], 0.02 / 3, rel_tol=1e-9)
    assert abs(al["camber_deg"]) < 1e-9 and abs(al["toe_deg"]) < 1e-9


def test_design_camber_toe_and_right_side_signs():
    hp = parallel_hp(design_camber_rad=math.radians(-2.0), design_toe_in_rad=math.radians(0.1))
    left, right = HardpointCorner(hp), HardpointCorner(hp.mirrored())
    for c in (left, right):
        assert math.isclose(c.alignment["camber_deg"], -2.0, rel_tol=1e-9)
        assert math.isclose(c.alignment["toe_deg"], 0.1, rel_tol=1e-9)
    assert float(left.evaluate(0.0).steer_rad) < 0 < float(right.evaluate(0.0).steer_rad)


def test_wishbone_planes_option_and_velocity_agree_at_static():
    ax_v = build_file("ff_front_outboard.toml", 1.36, 0.27)
    ax_p = build_file("ff_front_outboard.toml", 1.36, 0.27, roll_centre_method="wishbone_planes")
    assert ax_p.roll_centre_method == "wishbone_planes" and ax_v.roll_centre_method == "velocity"
    hv = float(ax_v.evaluate(0.0, 0.0).roll_centre_height_m)
    hp = float(ax_p.evaluate(0.0, 0.0).roll_centre_height_m)
    assert abs(hv - hp) < 2e-3


def test_cannot_assemble_names_corner_and_travel():
    hp = parallel_hp()
    with pytest.raises(KinematicsError, match=r"FL: at wheel travel .* mm"):
        HardpointCorner(hp, name="FL", travel_range_m=(-0.5, 0.5), step_m=0.01)


def test_rack_travel_steers_the_wheel():
    c = HardpointCorner(parallel_hp())
    st = c.corner_at(0.0, 0.01)
    assert abs(float(st.steer_rad)) > 1e-3
    assert math.isclose(float(c.corner_at(0.02).camber_rad), float(c.evaluate(0.02).camber_rad),
                        abs_tol=1e-9)


def test_two_sources_of_spring_ir_rejected():
    sec = Section({"type": "double_wishbone", "hardpoints": str(EXAMPLES / "ff_front_outboard.toml")},
                  file=str(EXAMPLES / "car.toml"), path="front.kinematics")
    with pytest.raises(InputError, match="given twice"):
        KINEMATICS_TYPES.get("double_wishbone")(sec, context=ctx(1.36, 0.27,
                                                spring_installation_ratio=(0.7, 0.7)))


def test_track_mismatch_rejected():
    with pytest.raises(InputError, match="track"):
        build_file("ff_front_outboard.toml", 1.50, 0.27)


@pytest.mark.parametrize("name,track,r,ir_lo,ir_hi,rc_lo,rc_hi", [
    ("ff_front_outboard.toml", 1.36, 0.270, 0.65, 0.75, 0.020, 0.050),
    ("ff_rear_outboard.toml", 1.34, 0.282, 0.65, 0.75, 0.040, 0.080),
    ("indy_front_pushrod.toml", 1.727, 0.315, 0.80, 1.00, 0.0, 0.040),
    ("indy_rear_pushrod.toml", 1.727, 0.335, 0.80, 1.00, 0.020, 0.060),
    ("gts_front_pushrod.toml", 1.60, 0.34, 0.80, 1.10, 0.020, 0.080),
    ("gts_rear_pushrod.toml", 1.60, 0.34, 0.80, 1.10, 0.030, 0.100),
    ("cup_front_dw.toml", 1.54, 0.34, 0.45, 0.55, 0.025, 0.100),
])
def test_example_hardpoint_files(name, track, r, ir_lo, ir_hi, rc_lo, rc_hi):
    ax = build_file(name, track, r)
    st = ax.evaluate(0.0, 0.0)
    assert ir_lo <= float(st.left.spring_ir) <= ir_hi
    assert rc_lo <= float(st.roll_centre_height_m) <= rc_hi


def test_corner_without_spring_takes_the_car_files_installation_ratio_without_editing_the_shared_corner():
    from fourdof.kinematics.builders import _hardpoint_corner, _with_spring_ir

    kw = dict(name="front left", travel_range_m=(-0.04, 0.04), step_m=0.002,
              roll_centre_method="velocity", extrapolate="error", default_bar_ir=1.0)
    c = _hardpoint_corner(parallel_hp(spring=None), **kw)
    again = _hardpoint_corner(parallel_hp(spring=None), **kw)
    assert again is c  # the solved linkage is shared
    before = c.evaluate(np.array([-0.03, 0.0, 0.03]))
    c2 = _with_spring_ir(c, 0.7)
    st = c2.evaluate(np.array([-0.03, 0.0, 0.03]))
    np.testing.assert_allclose(st.spring_ir, 0.7, rtol=1e-12)
    np.testing.assert_allclose(st.spring_travel_m, 0.7 * np.array([-0.03, 0.0, 0.03]), atol=1e-12)
    np.testing.assert_allclose(st.camber_rad, before.camber_rad, rtol=0, atol=1e-15)
    after = c.evaluate(np.array([-0.03, 0.0, 0.03]))  # the shared corner is unchanged
    np.testing.assert_array_equal(after.spring_ir, before.spring_ir)
