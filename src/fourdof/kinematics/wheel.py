"""Wheel-plane angles to the road: the kinematics block's camber and inclination outputs.

Camber to the road is the body camber the kinematics gives at the corner's
travel less the body roll at the corner's side; the tyre's inclination
(ISO-W) is the camber with the sign of its side (``fourdof.conventions.SIDE_SIGN``).
The travel itself is the roll block's (``fourdof.roll.wheel_travel_rows``).
"""

from __future__ import annotations

from ..conventions import SIDE_SIGN

_MINUS_SIDE_SIGN = -SIDE_SIGN  # the four corners' -side_sign, negated once


def road_camber(body_camber_rad, roll_rad, side_sign):
    """Camber to the road [rad]: the body camber less the roll at the corner's side."""
    return body_camber_rad - side_sign * roll_rad


def inclination(camber_rad, side_sign):
    """Tyre inclination (ISO-W) [rad] from the vehicle camber of a corner on side ``side_sign``."""
    minus = _MINUS_SIDE_SIGN if side_sign is SIDE_SIGN else -side_sign
    return minus * camber_rad
