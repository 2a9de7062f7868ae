"""The powertrain block: tractive force limited by power or by a torque curve through the
gears, and the differential's left/right torque split (``fourdof.powertrain.model``). Pure
physics; the solve takes each wheel's share of the drive (``drive_shares``) and the largest
tractive force (``max_tractive_force_N``), ``fourdof.tire.drive`` the slip ratios."""

from .model import (
                    DIFFERENTIALS,
                    Differential,
                    DiffSplit,
                    Powertrain,
                    Tractive,
                    acceleration_limit_m_s2,
                    differential_split,
                    drive_shares,
                    max_tractive_force_N,
)

__all__ = ["DIFFERENTIALS", "DiffSplit", "Differential", "Powertrain", "Tractive",
           "acceleration_limit_m_s2", "differential_split", "drive_shares", "max_tractive_force_N"]
