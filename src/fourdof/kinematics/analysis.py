"""Kinematic analyses of an axle: roll-centre migration and travel sweeps (for reports and CLI).

Body roll ``phi`` (positive: left side rises) gives the wheel travels
``s_L = -(t/2) sin(phi)``, ``s_R = +(t/2) sin(phi)`` (the left wheel droops
relative to the rising body); body heave ``h`` (body up positive) gives
``s = -h`` at both wheels (droop).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .base import AxleKinematics, CornerKinematics


def roll_travels(track_m: float, roll_deg: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Wheel travels (left, right) [m] in pure body roll [deg]."""
    s = 0.5 * track_m * np.sin(np.radians(np.asarray(roll_deg, float)))
    return -s, s


def roll_centre_migration(axle_kin: AxleKinematics, track_m: float,
                          roll_deg: ArrayLike | None = None,
                          heave_m: ArrayLike | None = None) -> dict[str, np.ndarray]:
    """Roll-centre height and lateral position [m] vs body roll [deg] and vs body heave [m].

    Returns arrays ``roll_deg``, ``rc_height_vs_roll_m``, ``rc_lateral_vs_roll_m``,
    ``heave_m``, ``rc_height_vs_heave_m``, ``rc_lateral_vs_heave_m``. Roll defaults to
    -3..3 deg in 31 steps; the heave
    range defaults to +-80 % of the axle's valid travel, at most +-40 mm.
    """
    roll = np.linspace(-3.0, 3.0, 31) if roll_deg is None else np.asarray(roll_deg, float)
    if heave_m is None:
        lo, hi = axle_kin.travel_range_m
        lim = min(0.04, 0.8 * min(-lo, hi))
        heave_m = np.linspace(-lim, lim, 21)
    heave = np.asarray(heave_m, float)
    sl, sr = roll_travels(track_m, roll)
    st_r = axle_kin.evaluate(sl, sr)
    st_h = axle_kin.evaluate(-heave, -heave)
    return {"roll_deg": roll,
            "rc_height_vs_roll_m": np.asarray(st_r.roll_centre_height_m, float),
            "rc_lateral_vs_roll_m": np.asarray(st_r.roll_centre_lateral_m, float),
            "heave_m": heave,
            "rc_height_vs_heave_m": np.asarray(st_h.roll_centre_height_m, float),
            "rc_lateral_vs_heave_m": np.asarray(st_h.roll_centre_lateral_m, float)}


def corner_sweep(corner: CornerKinematics, travel_m: ArrayLike) -> dict[str, np.ndarray]:
    """One corner's curves vs travel [m]: camber and toe [deg], scrub [m], IRs, jacking angle [deg].

    ``toe_deg`` is toe-in positive; ``scrub_m`` is the contact-patch shift from static,
    positive outboard; ``jacking_angle_deg`` is the angle of the contact-patch -> IC line
    above the ground, positive rising inboard.
    """
    s = np.asarray(travel_m, float)
    st = corner.evaluate(s)
    st0 = corner.evaluate(0.0)
    side = corner.side
    return {"travel_m": s,
            "camber_deg": np.degrees(st.camber_rad),
            "toe_deg": np.degrees(-side * np.asarray(st.steer_rad)),
            "scrub_m": side * (np.asarray(st.cp_y_m) - float(st0.cp_y_m)),
            "spring_travel_m": np.asarray(st.spring_travel_m),
            "spring_ir": np.asarray(st.spring_ir),
            "bar_travel_m": np.asarray(st.bar_travel_m),
            "bar_ir": np.asarray(st.bar_ir),
            "jacking_angle_deg": np.degrees(np.arctan(-side * np.asarray(st.force_line_tan)))}


def axle_sweep(axle_kin: AxleKinematics, travel_m: ArrayLike) -> dict[str, dict[str, np.ndarray]]:
    """Both corners of an axle in parallel travel (heave of the wheels, ``s_L = s_R``)."""
    s = np.asarray(travel_m, float)
    st = axle_kin.evaluate(s, s)
    out = {}
    for name, cs, side in (("left", st.left, 1.0), ("right", st.right, -1.0)):
        out[name] = {"travel_m": s, "camber_deg": np.degrees(cs.camber_rad),
                     "toe_deg": np.degrees(-side * np.asarray(cs.steer_rad)),
                     "cp_y_m": np.asarray(cs.cp_y_m) + 0 * s,
                     "spring_ir": np.asarray(cs.spring_ir) + 0 * s,
                     "bar_ir": np.asarray(cs.bar_ir) + 0 * s,
                     "jacking_angle_deg": np.degrees(np.arctan(-side * np.asarray(
                         cs.force_line_tan))) + 0 * s}
    return out
