"""Shared geometry for the kinematics tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fourdof.kinematics.hardpoints import Attachment, Hardpoints, Rocker

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "hardpoints"

#: an exported kinematic table (curves vs travel, inverse motion ratio), shared by the table
#: tests and the kinematics contract
TABLE_CSV = """# exported table
travel_mm,camber_deg,toe_deg,scrub_mm,jacking_angle_deg,spring_motion_ratio_wheel_per_spring
-40,0.8,0.02,-1.0,5.0,1.5
-20,0.4,0.01,-0.3,4.0,1.45
0,0.0,0.0,0.0,3.0,1.4
20,-0.45,-0.01,-0.2,2.0,1.35
40,-0.9,-0.02,-0.9,1.0,1.3
"""


def A(*v: float) -> np.ndarray:
    return np.array(v, float)


def parallel_hp(**kw) -> Hardpoints:
    """Equal-length parallel horizontal wishbones (a parallelogram), wheel centre at y = 0.7 m."""
    base = dict(lower_front_inner=A(0.15, 0.2, 0.1), lower_rear_inner=A(-0.15, 0.2, 0.1),
                lower_outer=A(0, 0.6, 0.1), upper_front_inner=A(0.15, 0.2, 0.4),
                upper_rear_inner=A(-0.15, 0.2, 0.4), upper_outer=A(0, 0.6, 0.4),
                tie_rod_inner=A(-0.1, 0.2, 0.25), tie_rod_outer=A(-0.1, 0.6, 0.25),
                wheel_centre=A(0, 0.7, 0.28), loaded_radius_m=0.28,
                spring=Attachment("lower", A(0, 0.5, 0.1), A(0, 0.5, 0.5)))
    base.update(kw)
    return Hardpoints(**base)


def rocker_hp(a: float = 0.1, b: float = 0.08) -> Hardpoints:
    """Parallelogram + vertical pushrod on the upright to a rocker with arms a (pushrod), b (spring)."""
    return parallel_hp(
        spring=Attachment("rocker", None, A(0, 0.1, 0.6 + b)),
        pushrod=Attachment("upright", A(0, 0.5, 0.3), None),
        rocker=Rocker(pivot=A(0, 0.5 - a, 0.6), axis=A(1, 0, 0), pushrod_pickup=A(0, 0.5, 0.6),
                      spring_pickup=A(0, 0.5 - a, 0.6 + b)))


