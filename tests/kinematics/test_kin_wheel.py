"""Wheel travel (roll block) and wheel-plane angles (kinematics) from the attitude, by hand."""

import math

import numpy as np
import pytest

from fourdof import roll
from fourdof.conventions import SIDE_SIGN
from fourdof.kinematics import wheel


def test_wheel_travel_from_heave_roll_and_tyre_deflection():
    # left wheel at y = +0.7: body rolls 0.02 rad (left side rises) -> the wheel droops;
    # its tyre gains 400 N at 200 N/mm -> 2 mm less travel
    s = np.empty((1, 4))
    roll.wheel_travel_rows(np.array([[-0.005, 0.001]]), np.array([[0.02, 0.01]]),
                           np.array([[2400.0, 1600.0, 2000.0, 2000.0]]),
                           np.array([[2000.0, 2000.0, 2000.0, 2000.0]]),
                           np.array([[0.7, -0.7, 0.7, -0.7]]),
                           np.array([[1 / 200000.0, 1 / 200000.0, 0.0, 0.0]]), s)
    s = s[0]
    assert s[0] == pytest.approx(-0.002 - (-0.005 + 0.7 * math.sin(0.02)))
    assert s[1] == pytest.approx(0.002 - (-0.005 - 0.7 * math.sin(0.02)))
    # the rear axle on its own heave and roll, rigid tyres
    assert s[2] == pytest.approx(-(0.001 + 0.7 * math.sin(0.01)))
    assert s[3] == pytest.approx(-(0.001 - 0.7 * math.sin(0.01)))


def test_camber_to_road_and_inclination_signs():
    body = np.array([[-0.02, -0.02, -0.01, -0.01]])  # top toward the centreline
    cam, inc = np.empty((1, 4)), np.empty((1, 4))
    wheel.wheel_angles(body, np.array([[0.01, 0.01]]), True, cam, inc)
    assert cam[0] == pytest.approx([-0.03, -0.01, -0.02, 0.0])
    assert inc[0] == pytest.approx([0.03, -0.01, 0.02, 0.0])
    assert np.array_equal(inc[0], -SIDE_SIGN * cam[0])
    # each axle its own roll; without the roll the body camber itself
    wheel.wheel_angles(body, np.array([[0.01, -0.02]]), True, cam, inc)
    assert cam[0] == pytest.approx([-0.03, -0.01, 0.01, -0.03])
    wheel.wheel_angles(body, np.array([[0.01, -0.02]]), False, cam, inc)
    assert np.array_equal(cam, body)
