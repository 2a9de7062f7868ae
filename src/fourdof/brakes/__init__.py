"""The brakes block: balance, per-axle torque limits, the demand per wheel, the ideal balance
of a rigid car and the lock-up decelerations (``fourdof.brakes.model``). Pure physics; the
solve takes each wheel's share (``wheel_shares``) and the axles' torque limits."""

from .model import (
    BrakeDemand,
    Brakes,
    axle_torque_limited,
    brake_demand,
    braking_limit_g,
    ideal_front_share,
    lock_decelerations_g,
    wheel_shares,
)

__all__ = ["BrakeDemand", "Brakes", "axle_torque_limited", "brake_demand", "braking_limit_g",
           "ideal_front_share", "lock_decelerations_g", "wheel_shares"]
