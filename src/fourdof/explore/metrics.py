"""The metrics each analysis gives per setup (unit-suffixed column names) and the identity columns.

Every result row carries the identity columns (which setup, which point, whether it
converged and why not) and the parameter values under their dotted keys; the metrics
listed here follow. A plan's ``metrics = [...]`` keeps a subset (default: all).
"""

from __future__ import annotations

from ..analyses.envelope_metrics import ENVELOPE_METRICS
from ..conventions import AXLES, CORNERS

#: columns every row has, whatever the analysis and the metrics kept
IDENTITY = ("setup_id", "point", "converged", "iterations", "max_scaled_residual", "limit_cause",
            "error")

_LT = tuple(f"{a}_{part}_load_transfer_N" for a in AXLES
            for part in ("geometric", "elastic", "unsprung", "total"))

POINT_METRICS = (
    "lateral_acceleration_g", "speed_m_s", "radius_m", "steer_deg", "understeer_angle_deg",
    "body_slip_deg", "roll_front_deg", "roll_rear_deg",
    *(f"{c}_normal_load_N" for c in CORNERS),
    "lateral_load_transfer_front_share", *_LT, "lateral_load_transfer_front_force_share",
)

SWEEP_METRICS = (
    "limit_ay_g", "limit_speed_m_s", "limit_steer_deg", "understeer_gradient_deg_per_g",
    "roll_front_gradient_deg_per_g", "roll_rear_gradient_deg_per_g",
    "body_slip_gradient_deg_per_g", "lateral_load_transfer_front_share",
    "characteristic_speed_m_s", "critical_speed_m_s", "sweep_points", "sweep_solves",
)

GRADIENT_METRICS = tuple(m for m in SWEEP_METRICS if m not in ("limit_speed_m_s",
                                                               "limit_steer_deg"))

METRICS: dict[str, tuple[str, ...]] = {"points": POINT_METRICS, "sweep": SWEEP_METRICS,
                                       "gradients": GRADIENT_METRICS,
                                       "envelope": (*ENVELOPE_METRICS, "envelope_solves")}
"""analysis type -> the metric columns it gives"""

#: what "better" means by default for the metrics a race engineer ranks setups by
DEFAULT_SENSE = {"limit_ay_g": "max", "understeer_gradient_deg_per_g": "min",
                 **dict.fromkeys(ENVELOPE_METRICS, "max")}

#: the metric a summary ranks by when none is named (when the plan keeps it)
DEFAULT_BY = {"points": "understeer_angle_deg", "sweep": "limit_ay_g",
              "gradients": "understeer_gradient_deg_per_g", "envelope": "gg_area_g2"}
