"""The longitudinal forces at the tyres: the force the x balance needs, its share per wheel
(from the brakes or the differential), and each wheel's slip ratio κ for its share.

Equations (quasi-steady state, vehicle frame, x forward; Milliken & Milliken, *Race Car
Vehicle Dynamics*, 1995, ch. 5 on the steady-state force balance):

* the CG's acceleration has a component ``a_n`` normal to its path (V²/R, left +) and ``a_t``
  along it (+ speeding up); with the body slip angle β (the path's direction in the vehicle
  frame) its vehicle-frame components are ``a_x,v = a_t cos β − a_n sin β`` and
  ``a_y,v = a_n cos β + a_t sin β``;
* x balance: ``Σ_i (Fx_i cos δ_i − Fy_i sin δ_i) − D = m a_x,v``, so the wheels' longitudinal
  forces along their headings must add up to
  ``F_x = m (a_t cos β − a_n sin β) + D + Σ_i Fy_i sin δ_i`` [N] (``D`` the drag, along −x;
  ``δ_i`` each wheel's steer). At ``a_t = 0`` this is the drive force that holds speed;
* each wheel carries the share ``s_i`` of it (``Σ s_i = 1``: the brake balance when
  ``F_x < 0``, the differential's split over the driven wheels when ``F_x > 0``), so
  ``Fx_i = s_i F_x / Σ_j s_j cos δ_j`` (equal torque at the two wheels of an open
  differential or of one brake circuit);
* each wheel's slip ratio solves ``Fx_tyre(κ_i; α_i, γ_i, Fz_i) = Fx_i`` by Newton steps on the
  tyre's own Fx(κ) from κ = 0, κ held within ±``KAPPA_LIMIT``; a wheel whose target the tyre
  cannot reach (past its peak: a locked or spinning wheel) is flagged ``saturated``;
* the demand reads the lateral forces, which combined slip changes, so the demand and the
  slip ratios are repeated (from the last κ) until the demand moves by less than
  ``DEMAND_TOLERANCE`` of the weight-scale force it is given.

The functions broadcast over any leading axes (points, setups); the last axis is the
corners (or the driven corners).
"""

from __future__ import annotations

import numpy as np

KAPPA_LIMIT = 0.3
"""The largest slip ratio magnitude the drive's Newton steps take [-]."""
MAX_NEWTON_STEPS = 30
"""Most Newton steps of ``slip_ratios`` (a wheel's Fx(κ) is concave toward its peak, so the
steps from κ = 0 climb to the target from below and slow near the peak)."""
FORCE_TOLERANCE = 1e-9
"""``slip_ratios`` stops when every wheel's |Fx − target| is below this share of its load [-]."""
SATURATION_TOLERANCE = 1e-6
"""A wheel whose |Fx − target| is still above this share of its load [-] (and 1 N) after the
steps is saturated: its tyre cannot give the force."""
DEMAND_TOLERANCE = 1e-12
"""The demand's passes stop when it moves by less than this share of its scale [-]."""
MAX_DEMAND_PASSES = 6
"""Most passes of the demand and the slip ratios."""
PEAK_BRACKET = 1e-5
"""Slip-ratio width [-] at which a wheel past its curve's peak stops (``slip_ratios``)."""
KAPPA_STEP = 1e-5
"""The finite-difference step in κ for the tyre's dFx/dκ [-]."""


def drive_force_to_hold_speed_N(mass_kg, lateral_acceleration_m_s2, body_slip_rad, drag_N,
                                lateral_force_N, steer_rad):
    """``F_drive = -m a_y sin β + D + Σ Fy_i sin δ_i`` [N] (the module docstring)."""
    fx_from_lateral_N = -(lateral_force_N * np.sin(steer_rad)).sum(-1)
    return -mass_kg * lateral_acceleration_m_s2 * np.sin(body_slip_rad) + drag_N \
        - fx_from_lateral_N


def longitudinal_force_demand_N(mass_kg, normal_acceleration_m_s2, path_acceleration_m_s2,
                                body_slip_rad, drag_N, lateral_force_N, steer_rad):
    """``F_x = m (a_t cos β − a_n sin β) + D + Σ Fy_i sin δ_i`` [N]: what the wheels'
    longitudinal forces along their headings must add up to (the module docstring); the
    drive force that holds speed plus ``m a_t cos β``."""
    hold = drive_force_to_hold_speed_N(mass_kg, normal_acceleration_m_s2, body_slip_rad, drag_N,
                                       lateral_force_N, steer_rad)
    return hold + mass_kg * path_acceleration_m_s2 * np.cos(body_slip_rad)


def wheel_force_targets_N(demand_N, shares, steer_rad):
    """Each wheel's longitudinal force [N] (..., 4): ``Fx_i = s_i F_x / Σ_j s_j cos δ_j`` for
    the demand ``F_x`` [N] (...), the shares ``s`` (..., 4) (summing to 1) and the wheels'
    steer [rad] (..., 4)."""
    along = (shares * np.cos(steer_rad)).sum(-1)
    return shares * (np.asarray(demand_N, float) / along)[..., None]


def slip_ratios(fx_of_kappa, target_N, load_N, start=None):
    """(κ, Fx, saturated) (..., n) for the targets ``target_N``: Newton steps on the tyres'
    ``fx_of_kappa(κ)`` [N] (a forward-difference slope) from κ = 0, κ within ±``KAPPA_LIMIT``,
    until every |Fx − target| < ``FORCE_TOLERANCE`` × load (``load_N``, [N]) or
    ``MAX_NEWTON_STEPS``; ``saturated`` where the target is still missed by more than
    ``SATURATION_TOLERANCE`` × load (and 1 N): the tyre cannot give it. A zero target keeps
    κ = 0 (a free-rolling wheel). ``start``: slip ratios to start from instead of 0.

    Safeguards: a slip ratio past the curve's peak (no slope toward the target) is halved
    back toward the last one short of the target, and a wheel whose bracket has closed to
    ``PEAK_BRACKET`` there, or that sits at ±``KAPPA_LIMIT`` still short, stops (saturated):
    the other wheels go on without it."""
    target = np.asarray(target_N, float)
    kappa = np.zeros_like(target) if start is None else np.where(target != 0.0, start, 0.0)
    scale = np.maximum(np.asarray(load_N, float), 1.0)
    active = target != 0.0
    sign = np.where(target < 0.0, -1.0, 1.0)
    short_of = np.zeros_like(kappa)  # a slip ratio whose force falls short of the target
    stopped = np.zeros(target.shape, bool)
    f0 = fx_of_kappa(kappa)
    for _ in range(MAX_NEWTON_STEPS):
        miss = np.where(active, target - f0, 0.0)
        open_ = active & ~stopped & (np.abs(miss) > FORCE_TOLERANCE * scale)
        if not np.any(open_):
            break
        short = sign * miss > 0.0
        short_of = np.where(open_ & short, kappa, short_of)
        f1 = fx_of_kappa(kappa + sign * KAPPA_STEP)
        slope = (f1 - f0) / (sign * KAPPA_STEP)
        rising = slope > 1e-9 * scale
        newton = kappa + miss / np.where(rising, slope, 1.0)
        # past the peak: back toward the last slip short of the target, or stop there
        closed = np.abs(kappa - short_of) <= PEAK_BRACKET
        stopped |= open_ & ~rising & closed
        nxt = np.where(rising, newton, 0.5 * (short_of + kappa))
        new = np.where(open_ & ~stopped, np.clip(nxt, -KAPPA_LIMIT, KAPPA_LIMIT), kappa)
        stopped |= open_ & short & (new == kappa)  # at the limit and still short
        kappa = new
        f0 = fx_of_kappa(kappa)
    saturated = active & (np.abs(target - f0) > np.maximum(SATURATION_TOLERANCE * scale, 1.0))
    return kappa, f0, saturated
