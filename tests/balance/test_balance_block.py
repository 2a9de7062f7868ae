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


def test_wheel_slip_kernel_by_hand_with_rows_that_repeat_their_first():
    """The kernel on rows: each wheel's steer (kinematic + input with the Ackermann
    correction at the front) and slip angle by the formulas written here; a row whose inputs
    repeat the first row's (a Jacobian perturbation that does not reach it) gives the same."""
    x = np.array([[1.2, 1.2, -1.4, -1.4]])
    y = np.array([[0.7, -0.7, 0.7, -0.7], [0.7, -0.7, 0.7, -0.7], [0.71, -0.7, 0.7, -0.7]])
    kin = np.array([[-0.001, 0.001, 0.002, -0.002]] * 3)
    delta = np.array([0.05, 0.05, 0.05])
    beta = np.array([0.01, 0.02, 0.01])
    V, r = np.array([20.0]), np.array([0.4])
    track, L, ack = np.array([1.5]), np.array([2.5]), np.array([0.5])
    out = [np.empty((3, 4)) for _ in range(4)]
    balance.wheel_slip(delta, beta, V, r, x, y, kin, track, L, ack, True, False, *out)
    steer, _c, _s, alpha = out
    extra = 0.5 * 0.05 * 0.05 * 1.5 / (2.0 * 2.5)
    for b in range(3):
        for k in range(4):
            st = kin[b, k] + ((0.05 + extra if k % 2 == 0 else 0.05 - extra) if k < 2 else 0.0)
            vx = 20.0 * math.cos(beta[b]) - 0.4 * y[b, k]
            vy = 20.0 * math.sin(beta[b]) + 0.4 * x[0, k]
            want = math.atan2(vy * math.cos(st) - vx * math.sin(st),
                              vx * math.cos(st) + vy * math.sin(st))
            assert steer[b, k] == pytest.approx(st, abs=1e-15)
            assert alpha[b, k] == pytest.approx(want, abs=1e-15)
    np.testing.assert_array_equal(alpha[2, 1:], alpha[0, 1:])  # the repeated corners


def test_vehicle_forces_kernel_by_hand():
    fy = np.array([[1000.0, 1200.0, 1400.0, 1500.0]])
    fx = np.array([[0.0, 0.0, 100.0, 100.0]])
    mz = np.array([[10.0, 12.0, 0.0, 0.0]])
    st = np.array([[0.03, 0.02, 0.0, 0.0]])
    x = np.array([[1.2, 1.2, -1.4, -1.4]])
    y = np.array([[0.7, -0.7, 0.7, -0.7]])
    fx_v, fy_v = np.empty((1, 4)), np.empty((1, 4))
    r_y, r_mz, ay = np.empty(1), np.empty(1), np.empty(1)
    balance.vehicle_forces(fx, True, fy, mz, np.cos(st), np.sin(st), x, y, np.array([500.0]),
                           np.array([10.0]), np.array([0.02]), np.array([-0.1]),
                           np.array([0.01]), fx_v, fy_v, r_y, r_mz, ay)
    want_x = fx * np.cos(st) - fy * np.sin(st)
    want_y = fx * np.sin(st) + fy * np.cos(st)
    assert fx_v == pytest.approx(want_x) and fy_v == pytest.approx(want_y)
    assert r_y[0] == pytest.approx(want_y.sum() - 500 * 10 * math.cos(0.02))
    want_mz = ((x + 0.1) * want_y - (y - 0.01) * want_x + mz).sum()
    assert r_mz[0] == pytest.approx(want_mz)
    assert ay[0] == pytest.approx(10 * math.cos(0.02))
