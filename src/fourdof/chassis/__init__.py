"""Chassis block: the torsion spring between the front and rear roll paths.

Owns: how much of the roll moment reaches each axle. The front and rear
halves of the sprung mass roll by φ_f and φ_r; the chassis of torsional
stiffness K_ch [N m/rad] carries the moment K_ch (φ_r - φ_f) from one half
to the other. K_ch = inf is a rigid chassis (φ_f = φ_r).
"""

from __future__ import annotations

import math

import numpy as np


def torsion_moments(phi_front, phi_rear, stiffness_N_m_per_rad: float):
    """Roll moments [N m] the chassis puts on the (front, rear) halves: ``K_ch (φ_r - φ_f)`` on
    the front and its opposite on the rear; zero for a rigid chassis (K_ch = inf).

    ``stiffness_N_m_per_rad`` may be an array (a batch of setups) that broadcasts with the rolls.
    Given (front, rear) pairs of rolls as ``phi_front`` and the same pairs reversed as
    ``phi_rear``, the first result is each half's moment ``K_ch (φ_other - φ_own)``.
    """
    k = stiffness_N_m_per_rad
    if type(k) is float or isinstance(k, int) or np.ndim(k) == 0:
        if math.isinf(k):
            z = np.zeros(np.broadcast(phi_front, phi_rear).shape)
            return z, z
        m = k * (np.asarray(phi_rear) - np.asarray(phi_front))
        return m, -m
    k = np.asarray(k, float)
    m = np.where(np.isinf(k), 0.0, np.where(np.isinf(k), 0.0, k)
                 * (np.asarray(phi_rear) - np.asarray(phi_front)))
    return m, -m


def delivered_fraction(k_total_N_m_per_rad: float, k_chassis_N_m_per_rad: float,
                       front_share: float = 0.5, moment_front_share: float = 0.5) -> float:
    """Fraction of a roll-stiffness-split change that reaches the load-transfer split.

    Two-half-body model: front and rear suspension roll springs K_f = s K, K_r = (1 - s) K
    joined by the chassis K_ch, the roll moment split ``moment_front_share`` : rest between
    the halves. Returns d(elastic LLTD)/d(s) at the split ``front_share`` (1 for a rigid
    chassis). Deakin et al., SAE 2000-01-3554: a chassis is stiff enough when at least 80 %
    of the change arrives; at a 50/50 moment split this gives 67, 80, 89, 92, 95 and 98 % at
    K_ch / K = 0.5, 1, 2, 3, 5 and 10.
    """
    if math.isinf(k_chassis_N_m_per_rad):
        return 1.0
    eps = 1e-6
    mf, mr = moment_front_share, 1.0 - moment_front_share

    def lltd(share: float) -> float:
        kf, kr = share * k_total_N_m_per_rad, (1 - share) * k_total_N_m_per_rad
        kc = k_chassis_N_m_per_rad
        # solve [[kf+kc, -kc], [-kc, kr+kc]] phi = [mf, mr]
        a = np.array([[kf + kc, -kc], [-kc, kr + kc]])
        phi = np.linalg.solve(a, np.array([mf, mr]))
        return kf * phi[0] / (kf * phi[0] + kr * phi[1])

    return (lltd(front_share + eps) - lltd(front_share - eps)) / (2 * eps)


def roll_residuals(roll_residual_front, roll_residual_rear, phi_front, phi_rear, rigid: bool,
                   moment_scale_N_m):
    """The two roll residuals [N m] the solver closes, from the half-bodies' roll residuals.

    A torsionally flexible chassis keeps each half's own balance; a rigid one (K = inf)
    has one body: the two halves' moments summed, and ``phi_r = phi_f`` held (scaled by
    ``moment_scale_N_m`` [N m/rad] so it weighs like a moment).
    """
    if rigid:
        return (roll_residual_front + roll_residual_rear,
                (phi_rear - phi_front) * moment_scale_N_m)
    return roll_residual_front, roll_residual_rear
