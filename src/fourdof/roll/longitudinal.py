"""The roll / load-transfer block's longitudinal plane: pitch inertia, the longitudinal forces
through the links (anti-geometry) and the unsprung mass's own longitudinal load transfer.

Model (ISO 8855 vehicle frame, x forward, z up; front axle at x = 0, rear at x = −L; moments
about the y axis at the ground taken as ``Σ x F_z`` as the pitch balance is written in
``fourdof.roll.kernels.pitch_residual_N_m``; Milliken & Milliken, *Race Car Vehicle
Dynamics*, 1995, ch. 17 "anti" features and ch. 18 load transfer):

* the sprung mass m_s at its CG height h_s has the inertia force ``−m_s a_x`` (a_x the
  vehicle-frame longitudinal acceleration), whose moment adds ``m_s a_x h_s`` to the pitch
  balance (braking, a_x < 0, loads the front and unloads the rear);
* each corner's longitudinal tyre force (its vehicle-x part ``Fx cos δ``; the lateral force's
  x part, ``−Fy sin δ``, stays out as it does in the lateral plane) less what accelerates its
  unsprung mass, ``F_link,x = Fx cos δ − m_u a_x``, reaches the body through the links along the corner's
  side-view reaction line (slope ``tan`` = dz/dx, ``fourdof.kinematics.anti``); its vertical
  part ``J_x = tan F_link,x`` goes into the body at that corner, bypassing the springs (the
  anti-dive, anti-squat and anti-lift share of the load transfer);
* the unsprung masses' own inertia ``−m_u,a a_x`` at their CG heights h_u,a goes straight to
  the ground: ``U_x = −(Σ_a m_u,a h_u,a) a_x / L`` at the front axle, the opposite at the rear,
  half at each wheel.

With no anti-geometry and a rigid suspension these give the rigid car's
``ΔFz_front = −m a_x h / L`` exactly (m h = m_s h_s + Σ m_u,a h_u,a).
"""

from __future__ import annotations

import numpy as np


def pitch_inertia_moment_N_m(sprung_mass_kg, longitudinal_acceleration_m_s2, sprung_cg_height_m):
    """``m_s a_x h_s`` [N m]: the sprung mass's inertia in the pitch balance (``Σ x F_z`` form)."""
    return sprung_mass_kg * np.asarray(longitudinal_acceleration_m_s2, float) * sprung_cg_height_m


def unsprung_longitudinal_coefficient(unsprung_corner_kg, unsprung_cg_height_m, wheelbase_m):
    """Per corner (FL FR RL RR) the unsprung longitudinal load transfer per unit a_x [N s²/m]:
    ``∓(Σ_a m_u,a h_u,a) / (2 L)`` (front −, rear +), with ``unsprung_corner_kg`` (..., 4),
    ``unsprung_cg_height_m`` (..., 2) (front, rear) and the wheelbase [m]."""
    m_u = np.asarray(unsprung_corner_kg, float)
    h_u = np.asarray(unsprung_cg_height_m, float)
    moment = (m_u[..., 0] + m_u[..., 1]) * h_u[..., 0] + (m_u[..., 2] + m_u[..., 3]) * h_u[..., 1]
    per_wheel = moment / (2.0 * np.asarray(wheelbase_m, float))
    return np.stack([-per_wheel, -per_wheel, per_wheel, per_wheel], -1)


def longitudinal_suspension_loads(tyre_fx_along_x_N, longitudinal_acceleration_m_s2,
                                  unsprung_corner_kg, reaction_tan, unsprung_coefficient):
    """(F_link,x, J_x, U_x) [N] (..., 4): the longitudinal force through each corner's links,
    its vertical part into the body along the reaction line of slope ``reaction_tan`` (..., 4)
    and the unsprung mass's own load transfer (module docstring); ``tyre_fx_along_x_N``
    (..., 4) the tyres' own longitudinal forces' x parts, Fx cos δ, the acceleration (...)
    [m/s²] the one that pitches the body."""
    ax = np.asarray(longitudinal_acceleration_m_s2, float)[..., None]
    link = tyre_fx_along_x_N - unsprung_corner_kg * ax
    jacking = reaction_tan * link
    unsprung = unsprung_coefficient * ax
    return link, jacking, unsprung


def longitudinal_load_transfer_split(load_change_N, downforce_N, jacking_x_N,
                                     unsprung_x_N) -> dict:
    """One axle's longitudinal load transfer [N]: its load change from static less its
    downforce (``total``), the part through the links' reaction lines (``geometric``, Σ J_x),
    the unsprung part (Σ U_x) and the rest (``elastic``: through the springs; it includes the
    vertical effect of any lateral jacking). The three parts sum to the total exactly."""
    total = float(np.sum(load_change_N)) - float(downforce_N)
    geometric = float(np.sum(jacking_x_N))
    unsprung = float(np.sum(unsprung_x_N))
    return {"total": total, "geometric": geometric, "elastic": total - geometric - unsprung,
            "unsprung": unsprung}
