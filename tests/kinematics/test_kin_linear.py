"""Linear kinematics builder."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fourdof.config import Section
from fourdof.errors import InputError
from fourdof.kinematics import builders  # noqa: F401  (registers the builders)
from fourdof.kinematics.base import AxleContext
from fourdof.registry import KINEMATICS_TYPES


def ctx(**kw) -> AxleContext:
    base = dict(axle="front", track_m=1.5, x_m=0.0, loaded_radius_m=(0.3, 0.3),
                static_camber_rad=(None, None), static_toe_in_rad=(None, None))
    base.update(kw)
    return AxleContext(**base)


def build(data: dict, **kw):
    return KINEMATICS_TYPES.get("linear")(Section(data, file="car.toml", path="front.kinematics"),
                                          context=ctx(**kw))


def test_linear_roll_centre_and_coefficients():
    ax = build({"type": "linear", "roll_centre_height_m": 0.05, "camber_gain_deg_per_m": -20.0,
                "bump_steer_deg_per_m": 2.0},
               spring_installation_ratio=(0.7, 0.8), bar_installation_ratio=0.5,
               static_camber_rad=(math.radians(-2), math.radians(-2.5)),
               static_toe_in_rad=(0.001, 0.002))
    st = ax.evaluate(np.array([0.01, -0.02]), np.array([-0.01, 0.02]))
    assert np.allclose(st.roll_centre_height_m, 0.05)
    assert np.allclose(st.roll_centre_lateral_m, 0.0)
    expect = math.radians(-2) + math.radians(-20) * np.array([0.01, -0.02])
    assert np.allclose(st.left.camber_rad, expect)
    # toe-in on the left wheel is negative steer
    assert np.allclose(st.left.steer_rad, -(0.001 + math.radians(2) * np.array([0.01, -0.02])))
    assert np.allclose(st.right.steer_rad, 0.002 + math.radians(2) * np.array([-0.01, 0.02]))
    assert np.allclose(st.spring_jacobian[..., 0, 0], 0.7)
    assert np.allclose(st.spring_jacobian[..., 1, 1], 0.8)
    assert np.allclose(st.bar_jacobian[..., 0, 0], 0.5)
    assert np.allclose(st.left.force_line_tan, -0.05 / 0.75)
    assert np.allclose(st.right.force_line_tan, 0.05 / 0.75)


def test_linear_defaults_and_units():
    ax = build({"type": "linear", "roll_centre_height_m": "30 mm",
                "camber_gain_deg_per_m": "-0.02 deg/mm"})
    st = ax.evaluate(0.0, 0.0)
    assert math.isclose(float(st.roll_centre_height_m), 0.03)
    assert math.isclose(float(st.left.camber_rad), 0.0)
    assert math.isclose(float(st.left.spring_ir), 1.0)
    assert math.isclose(ax.left.camber_gain, math.radians(-20.0))


def test_linear_unknown_key_and_missing():
    with pytest.raises(InputError, match="roll_centre_hieght_m"):
        build({"type": "linear", "roll_centre_height_m": 0.03, "roll_centre_hieght_m": 0.03})
    with pytest.raises(InputError, match="roll_centre_height_m"):
        build({"type": "linear"})
