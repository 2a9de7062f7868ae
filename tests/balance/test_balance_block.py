"""The lateral & yaw balance block against hand calculations written here."""

import math

import numpy as np
import pytest

from fourdof import balance


def test_ackermann_correction_by_hand():
    left, right = balance.wheel_steer_front(0.1, 1.5, 2.5, 1.0)
    extra = 0.1**2 * 1.5 / (2 * 2.5)  # 0.003 rad
    assert left == pytest.approx(0.1 + extra) and right == pytest.approx(0.1 - extra)
    left, right = balance.wheel_steer_front(-0.1, 1.5, 2.5, 1.0)  # right turn: left is outside
    assert left == pytest.approx(-0.1 + extra) and right == pytest.approx(-0.1 - extra)


def test_wheel_steer_adds_the_input_at_steered_axles_only():
    kin = np.array([-0.001, 0.001, 0.002, -0.002])
    s = balance.wheel_steer(0.05, kin, 1.5, 2.5, 0.0, True, False)
    assert s == pytest.approx([0.049, 0.051, 0.002, -0.002])
    assert kin == pytest.approx([-0.001, 0.001, 0.002, -0.002])  # input left untouched


def test_slip_angle_of_a_contact_patch_by_hand():
    V, beta, r, x, y, steer = 20.0, 0.05, 0.4, 1.2, 0.7, 0.03
    vx = V * math.cos(beta) - r * y
    vy = V * math.sin(beta) + r * x
    want = math.atan2(-vx * math.sin(steer) + vy * math.cos(steer),
                      vx * math.cos(steer) + vy * math.sin(steer))
    assert balance.slip_angles(V, beta, r, x, y, steer) == pytest.approx(want)
    assert balance.slip_angles(20.0, 0.0, 0.0, 1.2, 0.7, 0.0) == pytest.approx(0.0)


def test_balance_residuals_by_hand():
    fx = np.array([0.0, 0.0, 100.0, 100.0])
    fy = np.array([1000.0, 1200.0, 1400.0, 1500.0])
    mz = np.array([10.0, 12.0, 0.0, 0.0])
    x = np.array([0.0, 0.0, -2.5, -2.5])
    y = np.array([0.7, -0.7, 0.7, -0.7])
    r_y, r_mz = balance.balance_residuals(fx, fy, mz, x, y, 500.0, 10.0, 0.02, -1.4, 0.0)
    assert r_y == pytest.approx(5100.0 - 500 * 10 * math.cos(0.02))
    want = (1.4 * 2200.0 - 1.1 * 2900.0) - (0.7 * 100.0 - 0.7 * 100.0) + 22.0
    assert r_mz == pytest.approx(want)
    f, r = balance.axle_lateral_forces(fy)
    assert (f, r) == pytest.approx((2200.0, 2900.0))


def test_wheel_to_vehicle_frame_rotation():
    fxv, fyv = balance.to_vehicle_frame(100.0, 1000.0, 0.1)
    assert fxv == pytest.approx(100 * math.cos(0.1) - 1000 * math.sin(0.1))
    assert fyv == pytest.approx(100 * math.sin(0.1) + 1000 * math.cos(0.1))
