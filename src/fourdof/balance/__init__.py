"""Lateral & yaw balance block: slip angles, axle forces, and the residuals of ΣFy = m a_y and ΣMz = 0.

Owns: body slip angle, steer angle, the axle lateral forces and the two
balance residuals. Takes: tyre forces, contact-patch positions, each wheel's
steer, speed and radius.

Steady cornering at speed V on radius R: yaw rate r = V/R and the centripetal
acceleration a = V^2/R acts toward the turn centre, perpendicular to the
velocity. In the vehicle frame it has components (-a sin β, a cos β), so the
balance is ΣFy = m a cos β, ΣFx = -m a sin β (+ drag, the drive force makes up
the difference), ΣMz = 0.

With a longitudinal acceleration a_t along the path (braking, power), the CG's acceleration
is ``a_t`` along the velocity and ``a_n = V²/R`` normal to it, so in the vehicle frame
``a_x,v = a_t cos β − a_n sin β`` and ``a_y,v = a_n cos β + a_t sin β``
(``vehicle_frame_acceleration``): ΣFy = m a_y,v, ΣFx − D = m a_x,v, ΣMz = 0.
"""

from __future__ import annotations

import numpy as np

from .kernels import vehicle_forces, wheel_slip

__all__ = ["axle_lateral_forces", "balance_residuals", "lateral_balance_residual_N",
           "longitudinal_balance_residual_N", "slip_angles", "to_vehicle_frame",
           "vehicle_forces", "vehicle_frame", "vehicle_frame_acceleration", "wheel_slip",
           "wheel_slip_angles", "wheel_steer", "wheel_steer_front"]


def _filled(shape, a) -> np.ndarray:
    """``a`` broadcast to ``shape`` as a new C-contiguous float64 array."""
    out = np.empty(shape)
    out[...] = a
    return out


def _corners(shape, *arrays):
    """Per-corner (..., 4) broadcast of ``arrays`` against ``shape`` as rows (R, 4)."""
    return [_filled(shape, a).reshape(-1, 4) for a in arrays]


def _per_row(shape, *arrays):
    """Per-row values (...) broadcast against ``shape`` (..., 4) as (R,) arrays."""
    return [_filled(shape[:-1], a).reshape(-1) for a in arrays]


def wheel_slip_angles(delta, beta, speed, yaw_rate, x, y, kinematic_steer, track_m,
                      wheelbase_m, ackermann, front_steered: bool, rear_steered: bool):
    """(steer, cos steer, sin steer, slip angle) of the four wheels (..., 4) [rad, -, -, rad].

    Each wheel's steer is its kinematic steer (toe, bump steer) plus, at a steered axle,
    the steer input ``delta`` [rad] with the Ackermann correction
    (``wheel_steer_front``); its contact patch at (x, y) [m] moves at
    V (cos b, sin b) + r x p (speed [m/s], body slip ``beta`` [rad], yaw rate [rad/s]),
    and the slip angle is that velocity's angle in the wheel's heading frame (ISO-W).
    Every argument broadcasts (per-wheel ones over the last axis of 4): the kernel
    ``kernels.wheel_slip`` on its rows.
    """
    shape = np.broadcast_shapes(np.shape(x), np.shape(y), np.shape(kinematic_steer),
                                np.shape(delta) + (1,), np.shape(beta) + (1,),
                                np.shape(speed) + (1,), np.shape(yaw_rate) + (1,), (4,))
    xr, yr, kr = _corners(shape, x, y, kinematic_steer)
    d, b, v, w, t, L, a = _per_row(shape, delta, beta, speed, yaw_rate, track_m, wheelbase_m,
                                   ackermann)
    out = [np.empty(xr.shape) for _ in range(4)]
    wheel_slip(d, b, v, w, xr, yr, kr, t, L, a, bool(front_steered), bool(rear_steered), *out)
    if np.broadcast_shapes(np.shape(x), np.shape(y), np.shape(kinematic_steer),
                           np.shape(delta), np.shape(beta)) == ():
        return tuple(o[0, 0] for o in out)  # plain numbers in, numbers out
    return tuple(o.reshape(shape) for o in out)


def wheel_steer_front(delta, track_m: float, wheelbase_m: float, ackermann: float):
    """Road-wheel steer of the (left, right) front wheels [rad] from the steer input [rad].

    ``ackermann`` = 0 is parallel steer; 1 gives the inside wheel
    ``delta**2 * track / (2 * wheelbase)`` more and the outside that much less,
    the small-angle form of full Ackermann geometry. The left wheel is the inside
    one in a left turn (delta > 0) and the outside one in a right turn, so the
    correction ``A delta^2 t / 2L`` is added to the left wheel's angle in both.
    """
    steer = wheel_steer(delta, np.zeros(4), track_m, wheelbase_m, ackermann, True, False)
    return steer[..., 0], steer[..., 1]


def wheel_steer(delta, kinematic_steer, track_m, wheelbase_m, ackermann: float,
                front_steered: bool, rear_steered: bool):
    """Steer of the four wheels [rad] (..., 4): the steer input at the steered axles
    (with the Ackermann correction of ``wheel_steer_front``) added to each wheel's own
    kinematic steer (toe, bump steer) from the kinematics block (``wheel_slip_angles``)."""
    return wheel_slip_angles(delta, 0.0, 1.0, 0.0, 0.0, 0.0, kinematic_steer, track_m,
                             wheelbase_m, ackermann, front_steered, rear_steered)[0]


def slip_angles(speed, beta, yaw_rate, x, y, steer):
    """ISO-W slip angle [rad] of contact patches at (x, y) [m] of wheels steered by ``steer``
    [rad] (``wheel_slip_angles`` with ``steer`` as each wheel's whole steer)."""
    return wheel_slip_angles(0.0, beta, speed, yaw_rate, x, y, steer, 1.0, 1.0, 0.0,
                             False, False)[3]


def vehicle_frame(fx, fy, mz, steer, x, y, mass_kg, accel, beta, x_cg=0.0, y_cg=0.0):
    """The wheels' forces in the vehicle frame and the balance residuals, any shapes.

    (Fx, Fy) [N] of each wheel (its frame; ``fx`` may be the number 0, free rolling) rotated
    by its steer [rad] into the vehicle frame; ``r_y = ΣFy - m a cos b`` [N] and
    ``r_mz = Σ((x - x_cg) Fy - (y - y_cg) Fx + Mz)`` [N m] over the four corners (moments
    about the CG, where the inertial force acts, so that the yaw balance is ΣMz = 0).
    Returns (fx_v, fy_v, r_y, r_mz): the kernel ``kernels.vehicle_forces`` on its rows.
    """
    has_fx = not (isinstance(fx, int | float) and fx == 0)
    shape = np.broadcast_shapes(np.shape(fx), np.shape(fy), np.shape(mz), np.shape(steer),
                                np.shape(x), np.shape(y), np.shape(beta) + (1,),
                                np.shape(accel) + (1,), (4,))
    fxr, fyr, mzr, sr, xr, yr = _corners(shape, fx, fy, mz, steer, x, y)
    m, a, b, xc, yc = _per_row(shape, mass_kg, accel, beta, x_cg, y_cg)
    out = [np.empty(xr.shape) for _ in range(2)] + [np.empty(xr.shape[0]) for _ in range(3)]
    vehicle_forces(fxr, has_fx, fyr, mzr, np.cos(sr), np.sin(sr), xr, yr, m, a, b, xc, yc, *out)
    lead = shape[:-1]
    return (out[0].reshape(shape), out[1].reshape(shape), out[2].reshape(lead),
            out[3].reshape(lead))


def to_vehicle_frame(fx, fy, steer):
    """Wheel-frame (Fx, Fy) [N] rotated by the wheel's steer into the vehicle frame
    (``vehicle_frame``); ``fx`` may be the number 0 (free-rolling wheels)."""
    fxv, fyv = vehicle_frame(fx, fy, 0.0, steer, 0.0, 0.0, 0.0, 0.0, 0.0)[:2]
    if np.broadcast_shapes(np.shape(fx), np.shape(fy), np.shape(steer)) == ():
        return fxv[0], fyv[0]
    return fxv, fyv


def balance_residuals(fx_v, fy_v, mz, x, y, mass_kg: float, accel, beta, x_cg: float = 0.0,
                      y_cg: float = 0.0):
    """(ΣFy - m a cos β [N], ΣMz about the CG [N m]) over the last axis (the four corners),
    of forces already in the vehicle frame (``vehicle_frame`` at zero steer)."""
    return vehicle_frame(fx_v, fy_v, mz, 0.0, x, y, mass_kg, accel, beta, x_cg, y_cg)[2:]


def vehicle_frame_acceleration(normal_m_s2, path_m_s2, beta_rad):
    """(a_x,v, a_y,v) [m/s²]: the CG's acceleration, ``a_n`` normal to its path and ``a_t``
    along it, in the vehicle frame at body slip β [rad] (the module docstring)."""
    cb, sb = np.cos(beta_rad), np.sin(beta_rad)
    return path_m_s2 * cb - normal_m_s2 * sb, normal_m_s2 * cb + path_m_s2 * sb


def lateral_balance_residual_N(fy_vehicle_N, mass_kg, lateral_acceleration_vehicle_m_s2):
    """``ΣFy − m a_y,v`` [N] over the last axis (the four corners) of vehicle-frame forces."""
    return np.asarray(fy_vehicle_N, float).sum(-1) - mass_kg * lateral_acceleration_vehicle_m_s2


def longitudinal_balance_residual_N(fx_vehicle_N, drag_N, mass_kg,
                                    longitudinal_acceleration_vehicle_m_s2):
    """``ΣFx − D − m a_x,v`` [N] over the last axis (the four corners) of vehicle-frame forces."""
    return (np.asarray(fx_vehicle_N, float).sum(-1) - drag_N
            - mass_kg * longitudinal_acceleration_vehicle_m_s2)


def axle_lateral_forces(fy_vehicle_N):
    """(front, rear) axle lateral forces [N] in the vehicle frame from the four corners."""
    f = np.asarray(fy_vehicle_N, float)
    return f[..., 0:2].sum(-1), f[..., 2:4].sum(-1)
