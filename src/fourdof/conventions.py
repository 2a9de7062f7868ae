"""Conventions used everywhere in fourdof, stated once.

Axes (ISO 8855 vehicle frame)
    x forward, y left, z up. Origin on the ground, on the vehicle centreline,
    at the front-axle line. The rear axle is at x = -wheelbase.

Corners
    ``FL FR RL RR`` in that order in every array of four (index 0..3).
    Left corners have y > 0.

Signs
    A left-hand turn has positive lateral acceleration, positive yaw rate and
    positive roll angle. Roll is a rotation about +x: the left side rises and
    the right (outside, in a left turn) side goes down. Pitch is a rotation
    about +y: positive pitch puts the nose down. Steer is a rotation of the
    wheel about +z: positive steer turns the wheel's nose to the left.

Wheel travel
    Positive in bump: the wheel moves up relative to the body. Travel is
    measured from the static (design) ride position.

Camber (vehicle convention) and inclination (tyre ISO-W convention)
    Vehicle camber is negative when the top of the wheel leans toward the
    car's centreline. The tyre's inclination angle gamma is the ISO-W
    rotation of the wheel plane about the tyre's forward x axis: positive
    when the top of the wheel leans to the right. So for a left wheel
    ``gamma = -camber`` and for a right wheel ``gamma = +camber``; a left and
    a right wheel with the same vehicle camber have opposite inclination.

Slip angle (tyre ISO-W convention)
    ``alpha = atan2(v_sy, v_x)`` with the contact-patch velocity expressed in
    the wheel's heading frame. A contact patch sliding to the right
    (``v_sy < 0``) gives ``alpha < 0`` and a positive (leftward) Fy on a tyre
    whose cornering stiffness dFy/dalpha is negative, as for every ISO-fitted
    .tir file (PKY1 < 0).

Toe
    Files and reports give toe-in positive. As a steer angle: left wheel
    ``steer = -toe_in``, right wheel ``steer = +toe_in``.

Installation ratio (IR)
    IR = spring (or bar-arm) travel / wheel travel, so the wheel rate is
    ``k_spring * IR**2``. OptimumK and some other tools quote the inverse
    (wheel travel / spring travel); the vehicle file accepts that as
    ``motion_ratio_wheel_per_spring`` and converts with IR = 1 / MR.

Anti-roll bar
    Bench rate: force per displacement at one arm end with the other end
    held. The bar acts on the difference of the two arm-end travels, so it
    adds nothing in pure heave.

Units
    SI inside (m, N, kg, rad, s). Degrees, millimetres and imperial units only
    at the edges: files, CLI, reports.
"""

from __future__ import annotations

from typing import Final

import numpy as np

CORNERS: Final[tuple[str, str, str, str]] = ("FL", "FR", "RL", "RR")
"""Corner names in array order."""

FL, FR, RL, RR = 0, 1, 2, 3
LEFT: Final = np.array([True, False, True, False])
"""Mask of the left corners in array order."""
FRONT: Final = np.array([True, True, False, False])
SIDE_SIGN: Final = np.array([1.0, -1.0, 1.0, -1.0])
"""+1 for left corners (y > 0), -1 for right corners."""

AXLES: Final[tuple[str, str]] = ("front", "rear")

G0: Final[float] = 9.80665
"""Standard gravity [m/s^2]; `--ay` in g is converted with this value."""

AIR_DENSITY_KG_PER_M3: Final[float] = 1.225
"""Default air density [kg/m^3] (ISA sea level)."""


def inclination_from_camber(camber_rad, side_sign):
    """Tyre ISO-W inclination angle [rad] from vehicle camber [rad].

    ``side_sign`` is +1 for a left wheel and -1 for a right wheel.
    """
    return -np.asarray(side_sign) * np.asarray(camber_rad)


def camber_from_inclination(inclination_rad, side_sign):
    """Vehicle camber [rad] from the tyre ISO-W inclination angle [rad]."""
    return -np.asarray(side_sign) * np.asarray(inclination_rad)


def steer_from_toe_in(toe_in_rad, side_sign):
    """Wheel steer angle about +z [rad] from toe-in [rad] (toe-in positive)."""
    return -np.asarray(side_sign) * np.asarray(toe_in_rad)


def toe_in_from_steer(steer_rad, side_sign):
    """Toe-in [rad] from the wheel's steer angle about +z [rad]."""
    return -np.asarray(side_sign) * np.asarray(steer_rad)
