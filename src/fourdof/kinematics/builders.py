"""Registry builders for the vehicle file's ``[front.kinematics]`` / ``[rear.kinematics]`` tables.

Each builder has the signature ``(section, *, context) -> AxleKinematics``
(``context`` is a :class:`fourdof.kinematics.base.AxleContext`), and is
registered in :data:`fourdof.registry.KINEMATICS_TYPES` under the ``type``
name. See ``docs/kinematics.md`` for every key.

``type = "linear"``
    ``roll_centre_height_m`` (required), ``roll_centre_lateral_m`` (default 0,
    + = left), ``camber_gain_deg_per_m`` (default 0; negative = more negative
    camber in bump), ``bump_steer_deg_per_m`` (default 0; toe-in per metre of
    bump). Installation ratios come from the context (the ``[axle.spring]`` /
    ``[axle.bar]`` tables; 1 when absent), static camber / toe from the context
    (0 when absent).
"""

from __future__ import annotations

from ..config import Section
from ..registry import KINEMATICS_TYPES
from .base import AxleContext, AxleKinematics, IndependentAxle
from .linear import LinearCorner


def _or(v: float | None, default: float) -> float:
    return default if v is None else float(v)


@KINEMATICS_TYPES.register(
    "linear", "constant roll centre, camber gain, bump steer and installation ratios")
def build_linear(section: Section, *, context: AxleContext) -> AxleKinematics:
    """Linear kinematics from constant coefficients (see module docstring for the keys)."""
    section.string("type", None)
    h = section.number("roll_centre_height_m", min=-1.0, max=3.0)
    y = section.number("roll_centre_lateral_m", 0.0, min=-5.0, max=5.0)
    cg = section.number("camber_gain_deg_per_m", 0.0)
    bs = section.number("bump_steer_deg_per_m", 0.0)
    section.finish()
    half = 0.5 * context.track_m
    if abs(abs(y) - half) < 1e-6:
        raise section.error("roll_centre_lateral_m",
                            "roll centre lies above a contact patch: "
                            "its force line would be vertical")
    irs = context.spring_installation_ratio
    bar = _or(context.bar_installation_ratio, 1.0)
    corners = []
    for i, side in enumerate((1.0, -1.0)):
        corners.append(LinearCorner(
            side=side, track_m=context.track_m, roll_centre_height_m=h,
            roll_centre_lateral_m=y, camber_gain_rad_per_m=cg, bump_steer_rad_per_m=bs,
            static_camber_rad=_or(context.static_camber_rad[i], 0.0),
            static_toe_in_rad=_or(context.static_toe_in_rad[i], 0.0),
            spring_ir=_or(irs[i], 1.0), bar_ir=bar))
    return IndependentAxle(corners[0], corners[1])
