"""Figures of merit of a g-g envelope, for ranking setups (``explore``, ``optimise``) and for
comparing two cars (``compare --gg``).

An envelope here is anything with the per-direction arrays ``theta_deg`` [deg], ``ax_m_s2``
and ``ay_m_s2`` [m/s^2] in ascending θ over the whole circle (``fourdof.analyses.envelope``'s
``Envelope``), with a_y = ρ cos θ and a_x = ρ sin θ (θ = 0 pure left-turn cornering, 90 pure
drive, -90 pure braking).

* ``gg_area_g2``: the area inside the envelope's polygon [g^2] (the shoelace formula over the
  directions in order);
* ``max_braking_g``: the braking limit on a straight, −a_x at θ = −90 [g] (positive);
* ``max_drive_g``: the drive limit on a straight, a_x at θ = 90 [g];
* ``max_lateral_g``: the left-turn lateral limit, a_y at θ = 0 [g], and
  ``max_lateral_right_g`` the right-turn one, −a_y at θ = 180 [g];
* ``lateral_at_braking_g(b)``: the left-turn lateral acceleration on the envelope's boundary
  where the car brakes at ``b`` g, linearly interpolated along the boundary between the two
  directions of −90..0 deg whose braking brackets ``b`` [g]; NaN where the envelope does not
  brake that hard.
"""

from __future__ import annotations

import math

import numpy as np

from ..conventions import G0

ENVELOPE_METRICS = ("gg_area_g2", "max_braking_g", "max_drive_g", "max_lateral_g",
                    "max_lateral_right_g", "lateral_at_braking_g")
"""The metric columns of an envelope, in the order explore gives them."""


def _polygon(env) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    theta = np.asarray(env.theta_deg, float)
    order = np.argsort(theta)
    return (theta[order], np.asarray(env.ax_m_s2, float)[order] / G0,
            np.asarray(env.ay_m_s2, float)[order] / G0)


def gg_area_g2(env) -> float:
    """The area [g^2] of the polygon through the envelope's points in θ order."""
    _, ax, ay = _polygon(env)
    return float(0.5 * abs(np.dot(ay, np.roll(ax, -1)) - np.dot(ax, np.roll(ay, -1))))


def _at(env, theta_deg: float):
    theta, ax, ay = _polygon(env)
    hit = np.nonzero(np.abs(theta - theta_deg) < 1e-9)[0]
    if hit.size == 0 and abs(theta_deg) == 180.0:
        hit = np.nonzero(np.abs(np.abs(theta) - 180.0) < 1e-9)[0]
    if hit.size == 0:
        return math.nan, math.nan
    return float(ax[hit[0]]), float(ay[hit[0]])


def max_braking_g(env) -> float:
    """−a_x [g] at θ = −90 (pure braking on a straight); NaN without that direction."""
    return -_at(env, -90.0)[0]


def max_drive_g(env) -> float:
    """a_x [g] at θ = 90 (pure drive on a straight); NaN without that direction."""
    return _at(env, 90.0)[0]


def max_lateral_g(env) -> float:
    """a_y [g] at θ = 0 (pure cornering, left turn)."""
    return _at(env, 0.0)[1]


def max_lateral_right_g(env) -> float:
    """−a_y [g] at θ = 180 (pure cornering, right turn)."""
    return -_at(env, 180.0)[1]


def lateral_at_braking_g(env, braking_g: float) -> float:
    """The left-turn a_y [g] on the boundary where the car brakes at ``braking_g`` [g]
    (module docstring); NaN where the envelope's braking in −90..0 deg never reaches it."""
    theta, ax, ay = _polygon(env)
    quarter = (theta >= -90.0 - 1e-9) & (theta <= 1e-9)
    t, x, y = theta[quarter], ax[quarter], ay[quarter]
    target = -float(braking_g)
    for k in range(len(t) - 1):  # from pure braking toward pure cornering
        x0, x1 = x[k], x[k + 1]
        if min(x0, x1) <= target <= max(x0, x1) and x0 != x1:
            w = (target - x0) / (x1 - x0)
            return float(y[k] + w * (y[k + 1] - y[k]))
    return math.nan


def envelope_metrics(env, braking_g: float = 0.5) -> dict[str, float]:
    """Every metric of ``ENVELOPE_METRICS`` for one envelope (``lateral_at_braking_g`` at
    ``braking_g`` [g])."""
    return {"gg_area_g2": gg_area_g2(env), "max_braking_g": max_braking_g(env),
            "max_drive_g": max_drive_g(env), "max_lateral_g": max_lateral_g(env),
            "max_lateral_right_g": max_lateral_right_g(env),
            "lateral_at_braking_g": lateral_at_braking_g(env, braking_g)}
