"""Solid axle: spring base, Panhard roll centre, jacking balance, camber to road."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fourdof.config import Section
from fourdof.errors import InputError
from fourdof.kinematics import builders  # noqa: F401
from fourdof.kinematics.analysis import roll_travels
from fourdof.kinematics.base import AxleContext
from fourdof.kinematics.solid_axle import SolidAxle
from fourdof.registry import KINEMATICS_TYPES

T = 1.54


def build(data, **kw):
    c = dict(axle="rear", track_m=T, x_m=-2.794, loaded_radius_m=(0.34, 0.34),
             static_camber_rad=(None, None), static_toe_in_rad=(None, None))
    c.update(kw)
    sec = Section({"type": "solid_axle", **data}, file="cup.toml", path="rear.kinematics")
    return KINEMATICS_TYPES.get("solid_axle")(sec, context=AxleContext(**c))


PANHARD = {"spring_base_m": 1.0, "locating": "panhard", "panhard_body_end_height_m": 0.30,
           "panhard_axle_end_height_m": 0.22, "panhard_body_side": "right"}


def test_spring_roll_stiffness_from_spring_base():
    ax = build(PANHARD)
    k = 60000.0
    phi = math.radians(1.0)
    sl, sr = -0.5 * T * phi, 0.5 * T * phi
    st = ax.evaluate(sl, sr)
    J = st.spring_jacobian
    x = J @ np.array([sl, sr])
    assert np.allclose(x, [-0.5 * phi, 0.5 * phi])  # spring travel = +-(b/2) phi
    # roll stiffness by virtual work: k * sum (dx_i/dphi)^2
    dx = J @ np.array([-0.5 * T, 0.5 * T])
    K = k * float(dx @ dx)
    assert math.isclose(K, k * 1.0 ** 2 / 2, rel_tol=1e-12)
    assert math.isclose(K, ax.spring_roll_stiffness(k), rel_tol=1e-12)
    # pure heave: both springs move with the wheels
    assert np.allclose(J @ np.array([0.01, 0.01]), [0.01, 0.01])


def test_roll_centre_at_panhard_height_and_jacking_balance():
    ax = build(PANHARD)
    st = ax.evaluate(0.0, 0.0)
    h = float(st.roll_centre_height_m)
    assert math.isclose(h, 0.26, rel_tol=1e-12)  # centred bar crosses the centreline mid-way
    tan = (0.30 - 0.22) / (-T)  # body end on the right (y < 0), higher
    G = st.jacking_matrix
    F = np.array([3000.0, 5000.0])
    dFz = G @ F
    y = np.array([0.5 * T, -0.5 * T])
    assert math.isclose(float(y @ dFz), -h * F.sum(), rel_tol=1e-12)
    assert math.isclose(float(dFz.sum()), F.sum() * tan, rel_tol=1e-12)
    assert dFz[1] > dFz[0]  # the outside (right) tyre gains load in a left turn


def test_panhard_rc_moves_with_axle_and_watts_at_pivot():
    ax = build(PANHARD)
    h0 = float(ax.evaluate(0.0, 0.0).roll_centre_height_m)
    h1 = float(ax.evaluate(0.02, 0.02).roll_centre_height_m)
    assert math.isclose(h1 - h0, 0.01, rel_tol=1e-9)  # the axle end rose 20 mm
    w = build({"spring_base_m": 1.0, "locating": "watts", "watts_pivot_height_m": 0.3})
    st = w.evaluate(-0.01, -0.01)
    assert math.isclose(float(st.roll_centre_height_m), 0.29)
    assert np.allclose(st.jacking_matrix.sum(axis=0), 0.0)


def test_camber_to_road_constant_in_pure_roll_and_roll_steer():
    ax = build({**PANHARD, "roll_steer_deg_per_deg": 0.1},
               static_camber_rad=(math.radians(0.5), math.radians(-0.5)))
    phi = math.radians(2.0)
    sl, sr = -0.5 * T * phi, 0.5 * T * phi
    st = ax.evaluate(sl, sr)
    assert math.isclose(float(st.left.camber_rad) - phi, math.radians(0.5), abs_tol=1e-12)
    assert math.isclose(float(st.right.camber_rad) + phi, math.radians(-0.5), abs_tol=1e-12)
    # axle roll relative to body is -phi: steer = 0.1 * (-phi) on both wheels
    assert math.isclose(float(st.left.steer_rad), -0.1 * phi, abs_tol=1e-12)
    assert math.isclose(float(st.right.steer_rad), -0.1 * phi, abs_tol=1e-12)


def test_roll_travels_convention():
    sl, sr = roll_travels(T, 2.0)
    assert sl < 0 < sr  # left rises in positive roll: left wheel droops


def test_solid_axle_bad_input():
    with pytest.raises(InputError, match="panhard_body_side"):
        build({**PANHARD, "panhard_body_side": "middle"})
    with pytest.raises(InputError, match="spring_base_m"):
        build({**PANHARD, "spring_base_m": 2.0})
    assert isinstance(build(PANHARD), SolidAxle)


def test_travel_outside_the_declared_range_is_a_kinematics_error():
    from fourdof.errors import KinematicsError

    ax = build({**PANHARD, "travel_range_m": [-0.08, 0.10]})
    assert ax.travel_range_m == (-0.08, 0.10)
    ax.evaluate(np.array([-0.08, 0.10]), np.array([0.10, -0.08]))  # the ends are inside
    with pytest.raises(KinematicsError, match=r"rear solid axle: right wheel travel -85\.0 mm "
                                              r"is outside the axle's travel range -80\.\.100 mm"):
        ax.evaluate(0.0, -0.085)
    with pytest.raises(KinematicsError, match=r"left wheel travel 101\.0 mm"):
        ax.evaluate_channels(np.array([0.0, 0.101]), 0.0)
    with pytest.raises(InputError, match=r"travel_range_m.*droop < 0 < bump"):
        build({**PANHARD, "travel_range_m": [0.01, 0.10]})
