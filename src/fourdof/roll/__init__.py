"""Roll / load-transfer block: wheel loads, body equilibrium and the load-transfer split.

Owns: the four wheel loads, the roll of each half of the body, heave and
pitch, and the per-axle split of lateral load transfer into geometric
(through each corner's contact-patch -> instant-centre force line, jacking
included), elastic (springs + bars + bump stops) and unsprung parts.

Takes: lateral acceleration, tyre lateral forces, the kinematic state
(force lines, installation Jacobians), the elastic forces from the springs &
bars block, masses and CG heights.

Model (all moments about the vehicle x axis at ground level, y = z = 0):

* tyre load ``Fz_i = Fz_static_i + dQ_i + J_i + U_i`` where dQ is the elastic
  wheel force change, ``J = G @ F_link`` the jacking load of the force lines
  (``F_link = Fy_vehicle - m_u,i a_y``: the lateral force that reaches the
  body through the links) and ``U`` the unsprung mass's own load transfer,
  ``+-m_u,axle a_y h_u / t``;
* each half of the sprung mass (masses and lateral CG from the static sprung
  corner loads) is in roll equilibrium:
  ``m_h a_y h_s + m_h g (h_s - h_rc) sin φ_h + Σ y_cp,i (Q_i + J_i) - m_h g y_cg,h + T_h = 0``
  (inertia, the overturning of the CG shifting sideways as the body rolls
  about its roll centre, the suspension, static weight, chassis torsion T);
* the body as a whole is in vertical and pitch equilibrium with the
  suspension forces and the aero downforce at the axles.

Per-axle load transfer is half the change of (right - left) load, positive
in a left turn; its three parts sum to it exactly.
"""

from __future__ import annotations

import numpy as np


def unsprung_transfer(m_u_axle_kg: float, h_u_m: float, track_m: float, accel):
    """Unsprung load transfer (left, right) [N] of one axle at lateral acceleration [m/s^2]."""
    du = m_u_axle_kg * np.asarray(accel, float) * h_u_m / track_m
    return -du, du


def load_transfer(left, right):
    """Half the (right - left) difference [N]; positive in a left turn."""
    return 0.5 * (np.asarray(right) - np.asarray(left))


def half_body_roll_residual(mass_kg: float, accel, cg_height_m: float, rc_height, phi,
                            suspension_moment, cg_y_static_m: float, torsion, g: float):
    """Roll-moment residual [N m] of one half of the sprung mass (sum of moments about x).

    ``suspension_moment`` [N m] is the moment of the half's suspension forces
    about the x axis: the elastic wheel forces (static + change) at their
    travel lever arms ``y cos(phi)`` (virtual work) plus the jacking loads of
    the force lines at the contact patches.
    """
    inertia = mass_kg * accel * cg_height_m
    overturn = mass_kg * g * (cg_height_m - rc_height) * np.sin(phi)
    weight = -mass_kg * g * cg_y_static_m
    return inertia + overturn + suspension_moment + weight + torsion
