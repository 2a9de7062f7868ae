"""The drive at the tyres (``fourdof.tire.drive``), the half-body masses (mass block) and the
one front load-transfer share, against hand calculations written here."""

import math

import numpy as np
import pytest

from fourdof import roll, springs
from fourdof.conventions import G0
from fourdof.tire import drive
from fourdof.vehicle.mass import half_body_masses


def test_drive_force_is_the_x_balance():
    # m a sin(beta) with beta -2 deg, drag 300 N, a steered front carrying Fy against travel
    m, a, beta, drag = 800.0, 12.0, math.radians(-2.0), 300.0
    fy = np.array([2000.0, 1500.0, 2500.0, 2300.0])
    steer = np.array([0.05, 0.04, 0.0, 0.0])
    want = -m * a * math.sin(beta) + drag + 2000.0 * math.sin(0.05) + 1500.0 * math.sin(0.04)
    assert drive.drive_force_to_hold_speed_N(m, a, beta, drag, fy, steer) == pytest.approx(want)


def test_open_differential_shares_the_force_equally_by_torque():
    # two driven wheels, half each: the same force at both, adding up along the headings
    f = drive.wheel_force_targets_N(np.asarray(1000.0), np.array([0.5, 0.5]),
                                    np.array([0.0, 0.1]))
    assert f[0] == pytest.approx(f[1], rel=1e-15)
    assert f[0] + f[1] * math.cos(0.1) == pytest.approx(1000.0, rel=1e-12)


def test_slip_ratio_of_a_linear_tyre_is_force_over_stiffness():
    c_kappa = np.array([60000.0, 80000.0])  # dFx/dkappa [N]
    target = np.array([600.0, -400.0])
    kappa, fx, saturated = drive.slip_ratios(lambda k: c_kappa * k, target, np.full(2, 3000.0))
    assert kappa == pytest.approx(target / c_kappa, rel=1e-9)
    assert fx == pytest.approx(target, rel=1e-9) and not saturated.any()
    # beyond the limit it holds at +-0.3, flagged
    k, _, sat = drive.slip_ratios(lambda k: 10.0 * k, np.array([100.0]), np.array([3000.0]))
    assert k[0] == 0.3 and sat[0]


def test_half_body_masses_from_the_static_sprung_loads():
    q = np.array([1500.0, 1300.0, 2000.0, 2100.0])
    y = np.array([0.75, -0.75, 0.72, -0.72])
    m, ycg = half_body_masses(q, y)
    assert m == pytest.approx([2800.0 / G0, 4100.0 / G0])
    assert ycg == pytest.approx([0.75 * 200.0 / 2800.0, -0.72 * 100.0 / 4100.0])


def test_tyre_rates_in_roll_and_in_series_with_the_heave_rate():
    assert springs.tyre_roll_stiffness((200e3, 220e3), 1.5) == pytest.approx(
        0.5 * 210e3 * 1.5**2)
    assert springs.tyre_roll_stiffness((200e3, math.inf), 1.5) == math.inf
    assert springs.heave_rate_with_tyres(100e3, (200e3, 200e3)) == pytest.approx(
        100e3 * 400e3 / 500e3)
    assert springs.heave_rate_with_tyres(100e3, (math.inf, math.inf)) == 100e3
    assert springs.wheel_rate(60000.0, 0.8) == pytest.approx(38400.0)


def test_front_share_of_the_load_transfer_by_moment():
    assert roll.front_load_transfer_share(500.0, 700.0, 1.5, 1.4) == pytest.approx(
        750.0 / (750.0 + 980.0))
    assert math.isnan(roll.front_load_transfer_share(0.0, 0.0, 1.5, 1.4))
    both = roll.front_load_transfer_share(np.array([500.0, 0.0]), np.array([700.0, 0.0]),
                                          1.5, 1.4)
    assert both[0] == pytest.approx(750.0 / 1730.0) and math.isnan(both[1])
