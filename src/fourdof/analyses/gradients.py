"""Gradients from a steady-state sweep (definitions in ``fourdof.analyses.sweep``; ay in g).

``compute_gradients(sweep, linear_fraction)`` returns

* ``gradients``: least-squares slopes over the linear range (|ay| <=
  ``linear_fraction`` x |ay_limit|, at least the first three points; fewer
  points only when the sweep has fewer), plus characteristic/critical speed
  and the mean front share of lateral load transfer over that range;
* ``local``: per-point arrays — the understeer angle u = delta - L/R [deg] and
  finite-difference gradients along the sweep (``numpy.gradient``, second
  order on the non-uniform spacing) of u, roll front/rear, body slip [deg/g],
  and the front share of lateral load transfer.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..conventions import G0

RAD2DEG = 180.0 / math.pi


def _slope(x: np.ndarray, y: np.ndarray) -> float:
    if x.size < 2:
        return float("nan")
    A = np.vstack([x, np.ones_like(x)]).T
    return float(np.linalg.lstsq(A, y, rcond=None)[0][0])


def _slope_share(x: np.ndarray, front: np.ndarray, rear: np.ndarray) -> float:
    """d(front)/dx / (d(front)/dx + d(rear)/dx) by least squares (NaN where undefined)."""
    sf, sr = _slope(x, front), _slope(x, rear)
    total = sf + sr
    return float(sf / total) if math.isfinite(total) and abs(total) > 1e-12 else float("nan")


def _grad(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    if x.size < 2:
        return np.full_like(y, np.nan)
    if x.size == 2:
        return np.full_like(y, (y[1] - y[0]) / (x[1] - x[0]))
    return np.gradient(y, x, edge_order=2)


def compute_gradients(sw, linear_fraction: float = 0.4) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """(linear-range gradients, per-point finite-difference gradients) of a SweepResult."""
    pts = sw.points
    L = sw.wheelbase_m
    ay_g = np.array([p.operating_point["lateral_acceleration_g"] for p in pts])
    R = np.array([p.operating_point["radius_m"] for p in pts])
    steer = np.array([p.body["steer_deg"] for p in pts])
    u = steer - L / R * RAD2DEG
    roll_f = np.array([p.body["roll_front_deg"] for p in pts])
    roll_r = np.array([p.body["roll_rear_deg"] for p in pts])
    slip = np.array([p.body["body_slip_deg"] for p in pts])
    share = np.array([p.balance["lateral_load_transfer_front_share"] for p in pts])
    # each axle's load-transfer moment [N m]: its load transfer times its track
    moment = {a: np.array([p.axles[a]["load_transfer_N"]["total"] * p.axles[a]["track_m"]
                           for p in pts]) for a in ("front", "rear")}
    lim = abs(sw.limit["lateral_acceleration_g"])
    sel = np.abs(ay_g) <= linear_fraction * lim + 1e-12
    if sel.sum() < 3:
        sel = np.zeros(ay_g.size, bool)
        sel[: min(3, ay_g.size)] = True
    x = ay_g[sel]
    K = _slope(x, u[sel])
    Kr = K / RAD2DEG  # rad per g
    grads: dict[str, Any] = {
        "understeer_deg_per_g": K,
        "understeer_steering_wheel_deg_per_g": (K * sw.steering_ratio if sw.steering_ratio
                                                else None),
        "roll_front_deg_per_g": _slope(x, roll_f[sel]),
        "roll_rear_deg_per_g": _slope(x, roll_r[sel]),
        "body_slip_deg_per_g": _slope(x, slip[sel]),
        "steer_deg_per_g": _slope(x, steer[sel]),
        "characteristic_speed_m_s": (math.sqrt(L * G0 / Kr) if Kr > 0 else None),
        "critical_speed_m_s": (math.sqrt(-L * G0 / Kr) if Kr < 0 else None),
        # the front axle's share of the load-transfer moment's growth with ay (slope ratio):
        # a load transfer present at zero ay (diagonal jacking from steering a castored
        # wheel at constant radius) is not lateral load transfer and does not count
        "lateral_load_transfer_front_share": _slope_share(x, moment["front"][sel],
                                                          moment["rear"][sel]),
        "linear_range_g": float(np.max(np.abs(x))),
        "linear_points": int(sel.sum()),
        "linear_fraction": linear_fraction,
        "method": (f"least squares over the points with |ay| <= {linear_fraction:g} x the limit "
                   "(at least three points)"),
    }
    local = {
        "understeer_angle_deg": u,
        "understeer_gradient_deg_per_g": _grad(u, ay_g),
        "steer_gradient_deg_per_g": _grad(steer, ay_g),
        "roll_front_gradient_deg_per_g": _grad(roll_f, ay_g),
        "roll_rear_gradient_deg_per_g": _grad(roll_r, ay_g),
        "body_slip_gradient_deg_per_g": _grad(slip, ay_g),
        "lateral_load_transfer_front_share": share,
    }
    return grads, local
