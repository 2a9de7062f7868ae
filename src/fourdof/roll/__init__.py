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

import math

import numpy as np

from ..springs import series
from .kernels import (
    BODY,
    HalfBody,
    HalfBodyRow,
    body_constants,
    body_residuals,
    suspension_loads,
    wheel_travel_rows,
)
from .longitudinal import (
    longitudinal_load_transfer_split,
    longitudinal_suspension_loads,
    pitch_inertia_moment_N_m,
    unsprung_longitudinal_coefficient,
)

__all__ = [
    "BODY",
    "HalfBody",
    "HalfBodyRow",
    "aero_corner_loads",
    "body_constants",
    "body_residuals",
    "half_body_weight_terms",
    "held_attitude_residuals",
    "load_transfer",
    "load_transfer_split",
    "longitudinal_load_transfer_split",
    "longitudinal_suspension_loads",
    "pitch_inertia_moment_N_m",
    "rigid_chassis_estimate",
    "rigid_split_loads",
    "roll_stability",
    "static_loads",
    "suspension_loads",
    "unsprung_longitudinal_coefficient",
    "unsprung_transfer",
    "wheel_travel_rows",
]


def unsprung_transfer(m_u_axle_kg: float, h_u_m: float, track_m: float, accel):
    """Unsprung load transfer (left, right) [N] of one axle at lateral acceleration [m/s^2]."""
    du = m_u_axle_kg * np.asarray(accel, float) * h_u_m / track_m
    return -du, du


def load_transfer(left, right):
    """Half the (right - left) difference [N]; positive in a left turn."""
    return 0.5 * (np.asarray(right) - np.asarray(left))


def half_body_weight_terms(mass_kg, cg_y_static_m, g: float):
    """The constant parts of a half-body's roll residual (``body_residuals``): (weight
    ``m g`` [N], the static weight's moment ``-m g y_cg`` [N m])."""
    return mass_kg * g, -mass_kg * g * cg_y_static_m


# -- the block's equations, as the assembly wires them (arrays broadcast over a batch) --------
# (the full model's: the kernels ``wheel_travel_rows``, ``suspension_loads``, ``body_residuals``)
def rigid_split_loads(fy_vehicle_N, cg_height_m, track_m, static_load_N, aero_corner_N):
    """The ladder's ``rigid_split`` load model: (tyre loads, their change) [N] (..., 4).

    Each axle transfers its own lateral force times the whole car's CG height over its
    track, ``ΔFz = F_y,axle h / t``, with no roll model; the downforce is split equally.
    """
    lt_f = (fy_vehicle_N[..., 0:2]).sum(-1) * cg_height_m / track_m[..., 0]
    lt_r = (fy_vehicle_N[..., 2:4]).sum(-1) * cg_height_m / track_m[..., 1]
    lt = np.stack([-lt_f, lt_f, -lt_r, lt_r], -1)
    return static_load_N + aero_corner_N + lt, lt + aero_corner_N


def static_loads(static_load_N, aero_corner_N, shape):
    """The ladder's ``static`` load model: (tyre loads, their change) [N], no load transfer."""
    fz = static_load_N + aero_corner_N + np.zeros(shape)
    return fz, fz - static_load_N


def aero_corner_loads(downforce_front_N, downforce_rear_N):
    """Downforce at each tyre [N] (..., 4): each axle's share split equally left/right."""
    df, dr = downforce_front_N, downforce_rear_N
    return np.stack(np.broadcast_arrays(df / 2, df / 2, dr / 2, dr / 2), -1)


def held_attitude_residuals(heave, phi, weight_N, wheelbase_m):
    """Residuals that hold heave and roll at zero when the roll block is switched off [N, N m]."""
    return (heave[..., 0] * weight_N, heave[..., 1] * weight_N * wheelbase_m,
            phi[..., 0] * weight_N * wheelbase_m, phi[..., 1] * weight_N * wheelbase_m)


def load_transfer_split(load_N, static_load_N, jacking_N, elastic_N, unsprung_N) -> dict:
    """One axle's lateral load transfer [N] and its geometric, elastic and unsprung parts.

    Each is half the (right - left) change of the (left, right) pair, positive in a left
    turn; the parts sum to the total because ``Fz - Fz_static = dQ + J + U``.
    """
    total = 0.5 * ((load_N[1] - static_load_N[1]) - (load_N[0] - static_load_N[0]))
    return {"total": float(total), "geometric": float(0.5 * (jacking_N[1] - jacking_N[0])),
            "elastic": float(0.5 * (elastic_N[1] - elastic_N[0])),
            "unsprung": float(0.5 * (unsprung_N[1] - unsprung_N[0]))}


def front_load_transfer_share(transfer_front_N, transfer_rear_N, track_front_m, track_rear_m):
    """The front share of the lateral load transfer, by moment [-]:
    ``eta_f = dF_f t_f / (dF_f t_f + dF_r t_r)``, with ``dF`` each axle's load transfer [N]
    (``load_transfer_split``'s total) and ``t`` its track [m]; NaN where the two moments sum
    to (almost) nothing (no lateral acceleration). Any shape (one per setup and point)."""
    moment_front = np.asarray(transfer_front_N * track_front_m, float)
    moment_rear = np.asarray(transfer_rear_N * track_rear_m, float)
    total = moment_front + moment_rear
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(np.abs(total) > 1e-9, moment_front / total, np.nan)
    return float(share) if share.ndim == 0 else share


def _two(x) -> list:
    """A per-axle value as two plain floats (a pair already, or one value for both), or as
    two per-setup arrays where it is one pair per setup (..., 2) of a stack."""
    a = np.asarray(x, float)
    if a.ndim > 1:
        return [a[..., 0], a[..., 1]]
    return (a if a.shape == (2,) else np.broadcast_to(a, (2,))).tolist()


def rigid_chassis_estimate(*, accel, half_mass_kg, sprung_cg_height_m, roll_stiffness_N_m_per_rad,
                           roll_centre_height_m, tyre_roll_stiffness_N_m_per_rad,
                           unsprung_axle_kg, unsprung_cg_height_m, track_m, g: float):
    """The block's linear closed form for a start estimate: (body roll [rad], ΔFz per axle [N]).

    Rigid chassis, roll about the mass-weighted roll axis, each axle's unsprung mass
    rolling ``theta_i`` on its tyres in series with the suspension:
    ``K_t theta = K_s (phi - theta) + M_u + M_g``; the body's moment balance gives
    ``phi = (m_s a h1 + Σ K d) / (Σ K (1 - c) - m_s g h1)`` with ``h1`` the CG height above
    the roll axis (Milliken & Milliken, RCVD ch. 18, extended for tyre compliance). The
    axle transfer is ``(M_g + K (phi - theta) + M_u) / t``. Only a seed for the solver:
    the answer comes from the full equations above.
    """
    # two axles: plain floats (the same operations, in the same order, as on arrays)
    m_half, K, rc, Kt, mu, hu, track = (
        _two(x) for x in
        (half_mass_kg, roll_stiffness_N_m_per_rad, roll_centre_height_m,
         tyre_roll_stiffness_N_m_per_rad, unsprung_axle_kg, unsprung_cg_height_m, track_m))
    # per-setup arrays (a stack of setups, or points as an array): the same operations
    # elementwise, each choice made per element
    vec = any(isinstance(v, np.ndarray) for v in (accel, sprung_cg_height_m, *m_half, *K, *rc,
                                                   *Kt, *mu, *hu, *track))
    accel = accel if vec else float(accel)
    h_s = sprung_cg_height_m if vec else float(sprung_cg_height_m)
    ms = m_half[0] + m_half[1]
    h_ra = (m_half[0] * rc[0] + m_half[1] * rc[1]) / ms
    h1 = h_s - h_ra
    Mu = [mu[i] * accel * hu[i] for i in range(2)]
    Mg = [m_half[i] * accel * rc[i] for i in range(2)]
    # a rigid tyre (K_t = inf) takes no roll: c = d = 0
    if vec:
        with np.errstate(invalid="ignore"):  # inf / inf of a rigid tyre: not taken
            c = [np.where(np.isinf(Kt[i]), 0.0, K[i] / (Kt[i] + K[i])) for i in range(2)]
            d = [np.where(np.isinf(Kt[i]), 0.0, (Mu[i] + Mg[i]) / (Kt[i] + K[i]))
                 for i in range(2)]
    else:
        c = [0.0 if math.isinf(Kt[i]) else K[i] / (Kt[i] + K[i]) for i in range(2)]
        d = [0.0 if math.isinf(Kt[i]) else (Mu[i] + Mg[i]) / (Kt[i] + K[i]) for i in range(2)]
    denom = (K[0] * (1 - c[0]) + K[1] * (1 - c[1])) - ms * g * h1
    num = ms * accel * h1 + (K[0] * d[0] + K[1] * d[1])
    if vec:
        with np.errstate(divide="ignore", invalid="ignore"):  # denom <= 0: not taken
            phi = np.where(denom > 0, num / denom, 0.0)
    else:
        phi = num / denom if denom > 0 else 0.0
    theta = [c[i] * phi + d[i] for i in range(2)]
    lt = [(Mg[i] + K[i] * (phi - theta[i]) + Mu[i]) / track[i] for i in range(2)]
    return phi, lt


def roll_stability(*, half_mass_kg, sprung_cg_height_m, roll_centre_height_m,
                   suspension_roll_stiffness_N_m_per_rad, tyre_roll_stiffness_N_m_per_rad,
                   g: float) -> dict:
    """The body's roll stability at static ride: its roll stiffness against the overturning
    stiffness of its own weight.

    Each half-body's roll balance (module docstring) has the overturning term
    ``m_h g (h_s - h_rc) sin φ``: rolled by φ, the sprung CG moves sideways about the roll
    centre and its weight pushes the body further over, a negative roll stiffness of
    ``O_h = m_h g (h_s - h_rc)`` [N m/rad] at small φ. The suspension's roll stiffness
    ``K_s`` (springs and bars through their installation ratios) acts in series with the
    tyres' ``K_t`` (body roll to the ground), ``K = K_s K_t / (K_s + K_t)`` per axle; the car
    can hold a steady roll only where ``K_f + K_r > O_f + O_r`` (the rigid-chassis form of
    ``rigid_chassis_estimate``'s denominator, whose ``m_s g h1`` term is the one of the roll
    gradient in Milliken & Milliken, RCVD ch. 18). Where it does not, the roll equation has no
    solution near zero roll: a solver can only land on a root rolled far over.

    Inputs are per axle (front, rear) pairs, or (..., 2) per setup; ``sprung_cg_height_m`` the
    sprung CG height [m]. Returns (SI, per-setup arrays where an input is one):
    ``axle_roll_stiffness_N_m_per_rad`` (front, rear: suspension and tyres in series),
    ``overturning_N_m_per_rad`` (front, rear halves), ``roll_stiffness_N_m_per_rad`` and
    ``overturning_stiffness_N_m_per_rad`` (their sums), ``roll_arm_m`` (sprung CG above the
    mass-weighted roll axis) and ``margin`` = roll stiffness / overturning stiffness (inf where
    the roll axis is at or above the sprung CG: the weight then rights the body).
    """
    m_half, ks, rc, kt = (_two(x) for x in (half_mass_kg, suspension_roll_stiffness_N_m_per_rad,
                                             roll_centre_height_m,
                                             tyre_roll_stiffness_N_m_per_rad))
    h_s = sprung_cg_height_m
    k_axle = [series(ks[i], kt[i]) for i in range(2)]  # the springs block's series rule
    over = [m_half[i] * g * (h_s - rc[i]) for i in range(2)]
    k_sum = k_axle[0] + k_axle[1]
    o_sum = over[0] + over[1]
    ms = m_half[0] + m_half[1]
    with np.errstate(divide="ignore", invalid="ignore"):
        margin = np.where(o_sum > 0, k_sum / np.where(o_sum > 0, o_sum, 1.0), math.inf)
    margin = float(margin) if np.ndim(margin) == 0 else margin
    return {"axle_roll_stiffness_N_m_per_rad": k_axle, "overturning_N_m_per_rad": over,
            "roll_stiffness_N_m_per_rad": k_sum, "overturning_stiffness_N_m_per_rad": o_sum,
            "roll_arm_m": o_sum / (ms * g), "sprung_mass_kg": ms, "margin": margin}

