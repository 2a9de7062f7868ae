"""Steer through the linkage: the travel x rack grid of steered double-wishbone axles."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from kinhelpers import EXAMPLES, A, parallel_hp

from fourdof.balance import wheel_steer_front
from fourdof.config import Section
from fourdof.errors import InputError, KinematicsError
from fourdof.kinematics.base import AxleContext
from fourdof.kinematics.hardpoints import HardpointCorner
from fourdof.kinematics.steer import SteeredAxle
from fourdof.registry import KINEMATICS_TYPES
from fourdof.vehicle.loader import load_vehicle

CARS = Path(__file__).resolve().parents[2] / "examples"


def axle(hp, **kw) -> SteeredAxle:
    rng = kw.pop("travel_range_m", (-0.04, 0.04))
    return SteeredAxle(HardpointCorner(hp, travel_range_m=rng),
                       HardpointCorner(hp.mirrored(), travel_range_m=rng), **kw)


def steer_change(ax: SteeredAxle, rack: float) -> tuple[float, float]:
    v = ax.evaluate_channels_at_rack(0.0, 0.0, rack).values
    v0 = ax.evaluate_channels(0.0, 0.0).values
    return float(v[0, 1] - v0[0, 1]), float(v[1, 1] - v0[1, 1])


@pytest.fixture(scope="module")
def ff_front():
    v = load_vehicle(CARS / "formula_ford_a" / "vehicle.toml")
    return v, v.front.kinematics.prepare()


def test_grid_equals_the_linkage_off_the_nodes(ff_front):
    _v, ax = ff_front
    rng = np.random.default_rng(3)
    s = rng.uniform(-0.045, 0.045, 12)
    r = rng.uniform(-0.025, 0.025, 12)
    for side, corner, i in (("left", ax.left, 0), ("right", ax.right, 1)):
        grid = ax.corner_state_at_rack(side, s, r)
        exact = corner.corner_at(s, r)
        np.testing.assert_allclose(grid.steer_rad - ax._steer_shift[i], exact.steer_rad,
                                   rtol=0, atol=1e-8)
        np.testing.assert_allclose(grid.camber_rad - ax._camber_shift[i], exact.camber_rad,
                                   rtol=0, atol=1e-8)
        np.testing.assert_allclose(grid.cp_y_m, exact.cp_y_m, rtol=0, atol=1e-8)
        np.testing.assert_allclose(grid.force_line_tan, exact.force_line_tan, rtol=0, atol=1e-7)
        np.testing.assert_allclose(grid.spring_ir, exact.spring_ir, rtol=0, atol=1e-7)


def test_grid_at_zero_rack_is_the_travel_table(ff_front):
    _v, ax = ff_front
    s = np.linspace(-0.05, 0.05, 17)
    steered = ax.evaluate_channels_at_rack(s, s[::-1], 0.0)
    plain = ax.evaluate_channels(s, s[::-1])
    np.testing.assert_allclose(steered.values, plain.values, rtol=0, atol=1e-9)
    np.testing.assert_allclose(steered.roll_centre_height_m, plain.roll_centre_height_m,
                               rtol=0, atol=1e-9)


def _ackermann_hp(toward_rear_axle: bool, wheelbase: float = 2.0):
    """Rear-steer arms 0.1 m long, straight back or pointing at the rear axle's centre."""
    y_out = 0.6 - 0.1 * 0.6 / wheelbase if toward_rear_axle else 0.6
    return parallel_hp(tie_rod_inner=A(-0.1, 0.2, 0.25), tie_rod_outer=A(-0.1, y_out, 0.25))


def test_ackermann_comes_from_the_steering_arms():
    L, t_kp = 2.0, 1.2  # wheelbase, kingpin track (kingpins at y = +-0.6 m)
    ack, par = axle(_ackermann_hp(True)), axle(_ackermann_hp(False))
    delta = math.radians(10.0)
    out = {}
    for name, ax in (("ackermann", ack), ("parallel", par)):
        dl, dr = steer_change(ax, float(ax.rack_for_road_wheel_angle(delta)))
        assert math.isclose(0.5 * (dl + dr), delta, rel_tol=1e-9)  # the map's definition
        out[name] = dl - dr  # left = inside wheel in a left turn
    # ideal Ackermann at this mean angle: cot(outside) - cot(inside) = t / L
    inside = math.atan(1.0 / (1.0 / math.tan(delta) - 0.5 * t_kp / L))
    outside = math.atan(1.0 / (1.0 / math.tan(delta) + 0.5 * t_kp / L))
    ideal = inside - outside
    assert out["ackermann"] > 0.5 * ideal  # the inside wheel steers more: most of the ideal
    assert abs(out["parallel"]) < 0.25 * ideal


def test_steer_camber_from_castor_closed_form():
    """Centre-point steering (wheel centre on the kingpin): the upright turns about the kingpin.

    Kingpin with castor nu and no inclination; a rotation d about it turns the spin axis to
    (-cos nu sin d, cos d, -sin nu sin d) (left wheel): steer tan(theta) = cos nu tan d, camber
    = asin(sin nu sin d). Inside (left, in a left turn) gains positive camber, outside negative.
    """
    nu = math.atan(0.02 / 0.3)
    hp = parallel_hp(upper_outer=A(-0.02, 0.6, 0.4), upper_front_inner=A(0.13, 0.2, 0.4),
                     upper_rear_inner=A(-0.17, 0.2, 0.4),
                     wheel_centre=A(-0.02 * 0.18 / 0.3, 0.6, 0.28))
    ax = axle(hp)
    for rack in (-0.02, 0.01, 0.025):
        for side, i in (("left", 0), ("right", 1)):
            ex = (ax.left, ax.right)[i].corner_at(0.0, rack)
            theta = float(ex.steer_rad)
            d = math.atan(math.tan(theta) / math.cos(nu))
            sgn = 1.0 if side == "left" else -1.0
            want = sgn * math.asin(math.sin(nu) * math.sin(d))
            assert math.isclose(float(ex.camber_rad), want, abs_tol=1e-9)
            got = float(ax.corner_state_at_rack(side, 0.0, rack).camber_rad)
            assert math.isclose(got, want, abs_tol=1e-7)
    rack = float(ax.rack_for_road_wheel_angle(math.radians(8.0)))
    dl, dr = steer_change(ax, rack)
    assert dl > 0 and dr > 0  # a left turn
    cam = ax.evaluate_channels_at_rack(0.0, 0.0, rack).values[:, 0]
    assert cam[0] > 0 > cam[1]  # left turn: inside (left) positive, outside (right) negative


def test_bump_steer_at_steer_comes_from_the_geometry():
    # tie rod outer 30 mm above its inner point: bump steer at straight ahead, changing with rack
    hp = parallel_hp(tie_rod_inner=A(-0.1, 0.2, 0.22), tie_rod_outer=A(-0.1, 0.6, 0.25))
    ax = axle(hp)
    corner = ax.left
    s = np.array([-0.01, 0.0, 0.012])
    for rack in (0.0, 0.02):
        poses = corner.linkage.sweep(s, rack)
        h = 1e-5
        g = ax.corner_state_at_rack("left", s + h, rack).steer_rad
        g0 = ax.corner_state_at_rack("left", s - h, rack).steer_rad
        np.testing.assert_allclose((g - g0) / (2 * h), poses["bump_steer_rad_per_m"], atol=2e-5)
    at0 = corner.linkage.sweep(0.0, 0.0)["bump_steer_rad_per_m"][0]
    at_r = corner.linkage.sweep(0.0, 0.02)["bump_steer_rad_per_m"][0]
    assert abs(at0) > 0.05 and abs(at_r - at0) > 0.01 * abs(at0)


def test_rack_map_round_trip_and_steering_wheel_angle():
    ax = axle(_ackermann_hp(True), rack_travel_per_rev_m=0.08)
    lo, hi = ax.road_wheel_range_rad
    assert lo < -math.radians(10) and hi > math.radians(10)
    d = np.radians([-9.0, -2.0, 0.0, 3.0, 9.0])
    r = ax.rack_for_road_wheel_angle(d)
    np.testing.assert_allclose(ax.road_wheel_angle(r), d, atol=1e-9)
    assert r[2] == pytest.approx(0.0, abs=1e-12)
    sw = ax.steering_wheel_angle(r)
    # rear-steer arms: the rack moves right (-y) for a left turn; the wheel turns left (+)
    assert np.all(np.sign(sw) == np.sign(d)) and np.all(np.sign(r) == -np.sign(d))
    np.testing.assert_allclose(np.abs(sw), 2 * math.pi * np.abs(r) / 0.08, rtol=1e-12)
    assert axle(_ackermann_hp(True)).steering_wheel_angle(0.01) is None
    with pytest.raises(KinematicsError, match="outside what the rack range"):
        ax.rack_for_road_wheel_angle(hi + 0.01)


def test_formula_ford_hairpin_geometric_against_parametric(ff_front):
    """R 15 m hairpin at the kinematic steer L/R (about 8.7 deg) on Formula Ford A.

    The parametric model adds A delta^2 t / (2L) (A = 0.4) to the inside wheel and keeps the
    camber of the travel table; the linkage gives its own toe-out on turn and the camber that
    castor and kingpin inclination give a steered wheel. For a wheel turning about its kingpin
    (castor nu, inclination s) by d, the camber changes by about -+ nu sin d + s (1 - cos d)
    (outside / inside); the wheel centre is off the kingpin, so the linkage differs a little.
    """
    v, ax = ff_front
    L = -v.rear.x_m
    delta = L / 15.0
    rack = float(ax.rack_for_road_wheel_angle(delta))
    vals = ax.evaluate_channels_at_rack(0.0, 0.0, rack).values
    base = ax.evaluate_channels(0.0, 0.0).values
    d_steer = vals[:, 1] - base[:, 1]
    d_camber = vals[:, 0] - base[:, 0]
    pl, pr = wheel_steer_front(delta, v.front.track_m, L, v.steering.ackermann)
    # the parametric Ackermann puts the inside wheel ahead; these hardpoints have none built in
    assert pl - pr == pytest.approx(v.steering.ackermann * delta**2 * v.front.track_m / L,
                                    rel=1e-12)
    assert d_steer[0] - d_steer[1] < 0.25 * (pl - pr)
    nu = math.radians(ax.left.alignment["caster_deg"])
    s_kp = math.radians(ax.left.alignment["kingpin_inclination_deg"])
    est_in = nu * math.sin(delta) + s_kp * (1 - math.cos(delta))
    est_out = -nu * math.sin(delta) + s_kp * (1 - math.cos(delta))
    assert d_camber[0] == pytest.approx(est_in, abs=math.radians(0.06))  # inside (left)
    assert d_camber[1] == pytest.approx(est_out, abs=math.radians(0.06))  # outside (right)
    assert math.degrees(d_camber[1]) < -0.2  # the outside wheel's steer camber is not small


def ctx(steered: bool) -> AxleContext:
    return AxleContext(axle="front", track_m=1.36, x_m=0.0, loaded_radius_m=(0.27, 0.27),
                       static_camber_rad=(None, None), static_toe_in_rad=(None, None),
                       steered=steered)


def build(steered: bool, **kw):
    sec = Section({"type": "double_wishbone",
                   "hardpoints": str(EXAMPLES / "ff_front_outboard.toml"), **kw},
                  file=str(EXAMPLES / "car.toml"), path="front.kinematics")
    return KINEMATICS_TYPES.get("double_wishbone")(sec, context=ctx(steered))


def test_builder_keys():
    ax = build(True, rack_range_mm=[-20, 25], rack_step_mm=2.5, rack_travel_per_rev_mm=90)
    assert isinstance(ax, SteeredAxle) and ax.steers_through_linkage
    assert ax.rack_range_m == pytest.approx((-0.02, 0.025))
    assert ax.rack_travel_per_rev_m == pytest.approx(0.09)
    assert not getattr(build(False), "steers_through_linkage", False)
    with pytest.raises(InputError, match="not steered"):
        build(False, rack_travel_per_rev_mm=90)
    with pytest.raises(InputError, match="rack_range_mm"):
        build(True, rack_range_mm=[5, 25])


def test_frozen_copy_keeps_the_grid_and_freezes_the_ratios():
    ax = axle(replace(parallel_hp(), tie_rod_outer=A(-0.1, 0.58, 0.25))).prepare()
    fz = ax.frozen_motion_ratio()
    v = fz.evaluate_channels_at_rack(np.array([-0.02, 0.03]), 0.0, 0.01).values
    ir0 = ax.left.static_spring_ir
    np.testing.assert_allclose(v[:, 0, 5], ir0, rtol=1e-12)
    np.testing.assert_allclose(v[:, 0, 4], ir0 * np.array([-0.02, 0.03]), rtol=1e-12)


def test_paired_axle_evaluation_equals_each_corner(ff_front):
    _v, ax = ff_front
    sl = np.array([[-0.03, 0.0, 0.02], [0.01, 0.04, -0.045]])
    sr = sl[::-1]
    rack = np.array([[0.01], [-0.02]])
    v = ax.evaluate_channels_at_rack(sl, sr, rack).values
    assert v.shape == (2, 3, 2, 8)
    for k, (side, s) in enumerate((("left", sl), ("right", sr))):
        st = ax.corner_state_at_rack(side, s, rack)
        for c, name in enumerate(("camber_rad", "steer_rad", "cp_y_m", "force_line_tan",
                                  "spring_travel_m", "spring_ir", "bar_travel_m", "bar_ir")):
            np.testing.assert_allclose(v[..., k, c], getattr(st, name), rtol=0, atol=1e-14)
    with pytest.raises(KinematicsError, match=r"rack travel .* outside the steer grid"):
        ax.evaluate_channels_at_rack(0.0, 0.0, 0.05)
