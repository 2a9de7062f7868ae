"""Brakes: the balance, per-axle torque limits, the demand at each wheel, the ideal balance.

Conventions: a braking force is positive [N] (it decelerates the car); the balance
``front_share`` φ is the front axle's share of the total brake force at the tyres.

* Demand for a total brake force F: ``F_front = φ F``, ``F_rear = (1 − φ) F``, half of each per
  wheel; a wheel's brake torque is its force times its loaded radius, ``T = F_wheel r``. An
  axle whose torque would exceed its limit is held at the limit and flagged (the car then
  brakes with less than was asked).
* Disc: with an effective (pad centre) radius r_d the pads' tangential force is ``T / r_d``.
* Ideal distribution of a rigid car in pure braking at deceleration D = −a_x/g (Limpert,
  *Brake Design and Safety*, 3rd ed., 2011, ch. 7; Milliken & Milliken, *Race Car Vehicle
  Dynamics*, 1995, ch. 18): the axle loads are ``Fz_f = W (b/L + D h/L)`` and
  ``Fz_r = W (a/L − D h/L)`` (a, b: CG to front and rear axle, h: CG height, L = a + b),
  and both axles reach their friction together when the brake forces are in the ratio of
  the loads, so the ideal front share is ``φ_ideal(D) = b/L + D h/L``.
* Lock-up with a fixed φ on tyres of one friction coefficient μ (load-insensitive): the front
  locks at ``D_f = μ (b/L) / (φ − μ h/L)``, the rear at ``D_r = μ (a/L) / (1 − φ + μ h/L)``;
  the car's limit is the smaller, and both equal μ at ``φ = φ_ideal(μ)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Brakes:
    """A car's brakes.

    front_share : brake balance, the front axle's share of the brake force [-]
    torque_limit_N_m : (front, rear) largest brake torque of each axle, both wheels [N m]
                       (inf: no limit but the tyres)
    disc_effective_radius_m : (front, rear) pad-centre radius of the discs [m], or None
    """

    front_share: float
    torque_limit_N_m: tuple[float, float] = (np.inf, np.inf)
    disc_effective_radius_m: tuple[float | None, float | None] = (None, None)


@dataclass(frozen=True)
class BrakeDemand:
    """The brake demand at the wheels for a requested total brake force.

    wheel_force_N, wheel_torque_N_m : FL FR RL RR (..., 4), after the axle limits
    pad_force_N : FL FR RL RR tangential pad force (torque / disc radius), NaN without a radius
    limited : (..., 2) front, rear: the axle's torque limit was reached
    delivered_N : the total brake force the limits allow [N]
    """

    wheel_force_N: np.ndarray
    wheel_torque_N_m: np.ndarray
    pad_force_N: np.ndarray
    limited: np.ndarray
    delivered_N: np.ndarray


def brake_demand(brakes: Brakes, total_force_N, loaded_radius_m) -> BrakeDemand:
    """The demand at each wheel for a total brake force [N] (any shape), the wheels' loaded
    radii [m] ``(front, rear)`` (the module docstring)."""
    F = np.asarray(total_force_N, float)
    phi = brakes.front_share
    axle_force = np.stack([phi * F, (1.0 - phi) * F], -1)
    r = np.asarray(loaded_radius_m, float)
    limit = np.asarray(brakes.torque_limit_N_m, float)
    torque = axle_force * r
    limited = torque > limit
    torque = np.minimum(torque, limit)
    axle_force = torque / r
    wheel_torque = np.repeat(torque / 2.0, 2, axis=-1)
    wheel_force = np.repeat(axle_force / 2.0, 2, axis=-1)
    rd = np.array([np.nan if x is None else x for x in brakes.disc_effective_radius_m], float)
    pad = wheel_torque / np.repeat(rd, 2)
    return BrakeDemand(wheel_force, wheel_torque, pad, limited, axle_force.sum(-1))


def wheel_shares(brakes: Brakes) -> np.ndarray:
    """Each wheel's share of the total brake force (FL FR RL RR) [-]: ``φ/2, φ/2, (1−φ)/2,
    (1−φ)/2`` (one pressure per axle: equal torque at its two wheels)."""
    phi = float(brakes.front_share)
    return np.array([phi / 2, phi / 2, (1.0 - phi) / 2, (1.0 - phi) / 2])


def axle_torque_limited(brakes: Brakes, wheel_force_N, loaded_radius_m) -> np.ndarray:
    """(..., 2) front, rear: the axle's brake torque ``|Fx_left + Fx_right| r`` for the wheels'
    brake forces ``wheel_force_N`` (..., 4) [N] and loaded radii (front, rear) [m] is above
    its limit ``torque_limit_N_m``."""
    f = np.abs(np.asarray(wheel_force_N, float))
    axle = np.stack([f[..., 0] + f[..., 1], f[..., 2] + f[..., 3]], -1)
    return axle * np.asarray(loaded_radius_m, float) > np.asarray(brakes.torque_limit_N_m, float)


def ideal_front_share(deceleration_g, cg_to_rear_axle_m, cg_height_m, wheelbase_m):
    """``φ_ideal = b/L + D h/L`` [-] at deceleration D [g] (the module docstring)."""
    return (cg_to_rear_axle_m + np.asarray(deceleration_g, float) * cg_height_m) / wheelbase_m


def lock_decelerations_g(front_share, friction, cg_to_rear_axle_m, cg_height_m, wheelbase_m):
    """(front, rear) deceleration [g] at which each axle locks with balance φ on tyres of
    friction μ: ``D_f = μ (b/L)/(φ − μ h/L)`` (inf where the denominator is not positive: the
    front cannot lock first), ``D_r = μ (a/L)/(1 − φ + μ h/L)``."""
    L, h, b = wheelbase_m, cg_height_m, cg_to_rear_axle_m
    a = L - b
    mu = np.asarray(friction, float)
    phi = np.asarray(front_share, float)
    den_f = phi - mu * h / L
    den_r = 1.0 - phi + mu * h / L
    with np.errstate(divide="ignore"):
        d_f = np.where(den_f > 0, mu * (b / L) / np.where(den_f > 0, den_f, 1.0), np.inf)
        d_r = np.where(den_r > 0, mu * (a / L) / np.where(den_r > 0, den_r, 1.0), np.inf)
    return d_f, d_r


def braking_limit_g(front_share, friction, cg_to_rear_axle_m, cg_height_m, wheelbase_m):
    """(deceleration [g], which axle locks first: "front", "rear" or "both") in pure braking of
    a rigid car with balance φ on load-insensitive tyres of friction μ."""
    d_f, d_r = lock_decelerations_g(front_share, friction, cg_to_rear_axle_m, cg_height_m,
                                    wheelbase_m)
    d_f, d_r = float(d_f), float(d_r)
    if np.isclose(d_f, d_r, rtol=1e-12, atol=0.0):
        return d_f, "both"
    return (d_f, "front") if d_f < d_r else (d_r, "rear")
