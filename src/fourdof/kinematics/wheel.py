"""Wheel travel and wheel-plane angles from the body's attitude (the kinematics block's inputs).

Each corner's wheel travel (bump +) comes from the body's heave and roll at
that axle and the tyre's own deflection: a loaded tyre compresses, so its
wheel drops toward the ground relative to the body,

    s_i = -(Fz_i - Fz_static,i) / k_tyre,i - (z_axle + y_i sin φ_axle),

with ``y_i`` the static contact-patch lateral position (left +) and heave z up +.
Camber to the road is the body camber the kinematics gives less the roll at
the corner's side; the tyre's inclination (ISO-W) is the camber with the sign
of its side (``fourdof.conventions.SIDE_SIGN``).
"""

from __future__ import annotations

import numpy as np


def wheel_travel(heave_m, roll_rad, load_N, static_load_N, y_static_m, tyre_compliance_m_per_N):
    """Wheel travel of each corner [m] (..., 4) from heave and roll at its axle (..., 4)."""
    w = -tyre_compliance_m_per_N * (load_N - static_load_N)
    return w - (heave_m + y_static_m * np.sin(roll_rad))


def road_camber(body_camber_rad, roll_rad, side_sign):
    """Camber to the road [rad]: the body camber less the roll at the corner's side."""
    return body_camber_rad - side_sign * roll_rad


def inclination(camber_rad, side_sign):
    """Tyre inclination (ISO-W) [rad] from the vehicle camber of a corner on side ``side_sign``."""
    return -side_sign * camber_rad
