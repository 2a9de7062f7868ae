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
    """Roll moments [N m] the chassis puts on the (front, rear) halves; zero for a rigid chassis."""
    if math.isinf(stiffness_N_m_per_rad):
        z = np.zeros(np.broadcast(phi_front, phi_rear).shape)
        return z, z
    m = stiffness_N_m_per_rad * (np.asarray(phi_rear) - np.asarray(phi_front))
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
