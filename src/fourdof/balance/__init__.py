"""Lateral & yaw balance block: slip angles, axle forces, and the residuals of ΣFy = m a_y and ΣMz = 0.

Owns: body slip angle, steer angle, the axle lateral forces and the two
balance residuals. Takes: tyre forces, contact-patch positions, each wheel's
steer, speed and radius.

Steady cornering at speed V on radius R: yaw rate r = V/R and the centripetal
acceleration a = V^2/R acts toward the turn centre, perpendicular to the
velocity. In the vehicle frame it has components (-a sin β, a cos β), so the
balance is ΣFy = m a cos β, ΣFx = -m a sin β (+ drag, the drive force makes up
the difference), ΣMz = 0.
"""

from __future__ import annotations

import numpy as np


def _sum(a):
    """Sum over the last axis: ``a.sum(-1)``, the same reduction without the method's wrapper."""
    return np.add.reduce(a, -1)


def wheel_steer_front(delta, track_m: float, wheelbase_m: float, ackermann: float):
    """Road-wheel steer of the (left, right) front wheels [rad] from the steer input [rad].

    ``ackermann`` = 0 is parallel steer; 1 gives the inside wheel
    ``delta**2 * track / (2 * wheelbase)`` more and the outside that much less,
    the small-angle form of full Ackermann geometry. The left wheel is the inside
    one in a left turn (delta > 0) and the outside one in a right turn, so the
    correction ``A delta^2 t / 2L`` is added to the left wheel's angle in both.
    """
    d = np.asarray(delta, float)
    extra = ackermann * d * d * track_m / (2.0 * wheelbase_m)
    return d + extra, d - extra


def steer_rotation(steer):
    """(cos, sin) of each wheel's steer [rad]: the rotation between the wheel's heading frame
    and the vehicle frame, computed once for ``slip_angles`` and ``to_vehicle_frame``."""
    return np.cos(steer), np.sin(steer)


def slip_angles(speed, beta, yaw_rate, x, y, steer, rotation=None):
    """ISO-W slip angle [rad] of contact patches at (x, y) [m] of wheels steered by ``steer`` [rad].

    The contact-patch velocity is V (cos β, sin β) + r × p, expressed in the
    wheel's heading frame; α = atan2(v_sy, v_x). ``rotation`` is ``steer_rotation(steer)``
    where the caller already has it.
    """
    vx = speed * np.cos(beta) - yaw_rate * y
    vy = speed * np.sin(beta) + yaw_rate * x
    c, s = steer_rotation(steer) if rotation is None else rotation
    vxw = vx * c + vy * s
    vyw = vy * c - vx * s
    return np.arctan2(vyw, vxw)


def to_vehicle_frame(fx, fy, steer, rotation=None):
    """Wheel-frame (Fx, Fy) [N] rotated by the wheel's steer into the vehicle frame.

    ``fx`` may be the number 0 (free-rolling wheels): the rotation of Fy alone.
    ``rotation`` is ``steer_rotation(steer)`` where the caller already has it.
    """
    c, s = steer_rotation(steer) if rotation is None else rotation
    if isinstance(fx, int | float) and fx == 0:
        return -(fy * s), fy * c
    return fx * c - fy * s, fx * s + fy * c


def balance_residuals(fx_v, fy_v, mz, x, y, mass_kg: float, accel, beta, x_cg: float = 0.0,
                      y_cg: float = 0.0):
    """(ΣFy - m a cos β [N], ΣMz about the CG [N m]) over the last axis (the four corners).

    Moments are taken about the CG (x_cg, y_cg), where the inertial force acts,
    so the steady-state yaw balance is simply ΣMz = 0.
    """
    r_y = _sum(fy_v) - mass_kg * accel * np.cos(beta)
    r_mz = _sum((x - x_cg) * fy_v - (y - y_cg) * fx_v + mz)
    return r_y, r_mz


def wheel_steer(delta, kinematic_steer, track_m, wheelbase_m, ackermann: float,
                front_steered: bool, rear_steered: bool):
    """Steer of the four wheels [rad] (..., 4): the steer input at the steered axles
    (with the Ackermann correction of ``wheel_steer_front``) added to each wheel's own
    kinematic steer (toe, bump steer) from the kinematics block."""
    steer = np.array(kinematic_steer, dtype=float)
    if not (front_steered or rear_steered):
        return steer  # the kinematic steer is each wheel's whole steer (e.g. a rack linkage)
    dl, dr = wheel_steer_front(delta, track_m, wheelbase_m, ackermann)
    if front_steered:
        steer[..., 0] += dl
        steer[..., 1] += dr
    if rear_steered:
        steer[..., 2] += dl
        steer[..., 3] += dr
    return steer


def axle_lateral_forces(fy_vehicle_N):
    """(front, rear) axle lateral forces [N] in the vehicle frame from the four corners."""
    f = np.asarray(fy_vehicle_N, float)
    return f[..., 0:2].sum(-1), f[..., 2:4].sum(-1)
