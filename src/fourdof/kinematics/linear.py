"""Linear kinematics: constant coefficients (the convergence ladder's early passes).

The roll centre is a fixed point (height, lateral position) in the body
frame; each corner's force line runs from its contact patch through it.
Camber and steer change linearly with the corner's own travel; installation
ratios are constant (spring and bar travel = IR x wheel travel). Scrub is
not modelled (the contact patch stays at the half-track). A corner with a finite
``travel_range_m`` (a vehicle file's ``linear`` axle: +-150 mm unless it says) raises a
``KinematicsError`` for a travel outside it, as a table does by default.
"""

from __future__ import annotations

import numpy as np

from ..errors import KinematicsError
from .base import CornerKinematics, CornerState

TRAVEL_TOLERANCE_M = 1e-9
"""Travel [m] past an end of the range still accepted (as a table's)."""


class LinearCorner(CornerKinematics):
    """One wheel station with constant kinematic coefficients.

    Parameters
    ----------
    side : +1 left, -1 right
    track_m : axle track [m]
    roll_centre_height_m, roll_centre_lateral_m : fixed roll centre [m] (lateral + = left)
    camber_gain_rad_per_m : d(camber)/d(travel) [rad/m] (negative = more negative camber in bump)
    bump_steer_rad_per_m : d(toe-in)/d(travel) [rad/m] (toe-in positive)
    static_camber_rad, static_toe_in_rad : alignment at zero travel [rad]
    spring_ir, bar_ir : installation ratios [-]
    travel_range_m : (droop, bump) [m] the coefficients are valid over; a travel outside a
        finite range is a ``KinematicsError`` (default unbounded)
    name : the corner's name in messages
    """

    roll_centre_method = "fixed"

    def __init__(self, *, side: float, track_m: float, roll_centre_height_m: float,
                 roll_centre_lateral_m: float = 0.0, camber_gain_rad_per_m: float = 0.0,
                 bump_steer_rad_per_m: float = 0.0, static_camber_rad: float = 0.0,
                 static_toe_in_rad: float = 0.0, spring_ir: float = 1.0, bar_ir: float = 1.0,
                 travel_range_m: tuple[float, float] = (-np.inf, np.inf),
                 name: str = "linear corner") -> None:
        self.side = float(np.sign(side))
        # the track, the installation ratios, the roll centre and the camber and steer
        # coefficients may be one per setup of a batch ((N, 1) arrays, ``fourdof.setups``):
        # the channels broadcast over them
        self.track_m = _coefficient(track_m)
        self.h = _coefficient(roll_centre_height_m)
        self.y_rc = _coefficient(roll_centre_lateral_m)
        self.camber_gain = _coefficient(camber_gain_rad_per_m)
        self.bump_steer = _coefficient(bump_steer_rad_per_m)
        self.camber0 = float(static_camber_rad)
        self.toe0 = float(static_toe_in_rad)
        self.spring_ir0 = _coefficient(spring_ir)
        self.bar_ir0 = _coefficient(bar_ir)
        self.travel_range_m = travel_range_m
        self.name = name
        self._bounded = bool(np.isfinite(travel_range_m[0]) or np.isfinite(travel_range_m[1]))
        self.y_cp = self.side * 0.5 * self.track_m
        dy = self.y_rc - self.y_cp
        if np.any(np.abs(dy) < 1e-9):
            raise ValueError("roll centre lies above the contact patch: force line is vertical")
        self.tan = self.h / dy

    def _check_travel(self, s: np.ndarray) -> None:
        """Refuse a travel outside a finite ``travel_range_m`` (KinematicsError)."""
        lo, hi = self.travel_range_m
        if s.size and (s.min() < lo - TRAVEL_TOLERANCE_M or s.max() > hi + TRAVEL_TOLERANCE_M):
            bad = s[(s < lo - TRAVEL_TOLERANCE_M) | (s > hi + TRAVEL_TOLERANCE_M)]
            raise KinematicsError(f"{self.name}: wheel travel {float(bad.flat[0]) * 1e3:.1f} mm "
                                  f"is outside the linear kinematics' travel range "
                                  f"{lo * 1e3:g}..{hi * 1e3:g} mm (travel_range_mm)")

    def evaluate(self, travel_m, rack_m=0.0) -> CornerState:
        s = np.asarray(travel_m, dtype=float)
        if self._bounded:
            self._check_travel(s)
        one = np.ones_like(s)
        return CornerState(
            camber_rad=self.camber0 + self.camber_gain * s,
            # steer about +z = -side * toe-in
            steer_rad=-self.side * (self.toe0 + self.bump_steer * s),
            cp_y_m=self.y_cp * one,
            force_line_tan=self.tan * one,
            spring_travel_m=self.spring_ir0 * s,
            spring_ir=self.spring_ir0 * one,
            bar_travel_m=self.bar_ir0 * s,
            bar_ir=self.bar_ir0 * one,
            ic_y_m=self.y_rc * one,
            ic_z_m=self.h * one,
        )

    @property
    def raw_into(self) -> bool:
        """Whether ``raw`` can write into a given array of the travel's shape + (8,): this
        corner's own curves with one value per coefficient (not one per setup)."""
        return type(self).evaluate is LinearCorner.evaluate and all(
            type(c) is float for c in (self.tan, self.spring_ir0, self.bar_ir0, self.y_cp,
                                       self.camber0, self.camber_gain, self.toe0,
                                       self.bump_steer))

    def raw(self, travel_m, out=None) -> np.ndarray:
        """The solver's channels (``RAW_CHANNELS``), shape (..., 8); written into ``out``
        (the travel's shape + (8,)) where given (``raw_into``)."""
        if type(self).evaluate is not LinearCorner.evaluate:  # a subclass with its own curves
            return super().raw(travel_m)
        s = np.asarray(travel_m, dtype=float)
        if self._bounded:
            self._check_travel(s)
        per = (self.tan, self.spring_ir0, self.bar_ir0, self.y_cp)
        shape = (s.shape if all(type(c) is float for c in per)
                 else np.broadcast_shapes(s.shape, *(np.shape(c) for c in per)))
        if out is None:
            out = np.empty(shape + (8,))
        out[..., 0] = self.camber0 + self.camber_gain * s
        out[..., 1] = -self.side * (self.toe0 + self.bump_steer * s)
        out[..., 2] = self.y_cp
        out[..., 3] = self.tan
        out[..., 4] = self.spring_ir0 * s
        out[..., 5] = self.spring_ir0
        out[..., 6] = self.bar_ir0 * s
        out[..., 7] = self.bar_ir0
        return out

    def describe(self) -> dict:
        return {"type": "linear", "roll_centre_height_m": self.h,
                "roll_centre_lateral_m": self.y_rc, "camber_gain_rad_per_m": self.camber_gain,
                "bump_steer_rad_per_m": self.bump_steer, "spring_ir": self.spring_ir0,
                "bar_ir": self.bar_ir0}


def _coefficient(x):
    """A coefficient as a float, or one per setup as an (N, 1) array of floats."""
    return float(x) if np.ndim(x) == 0 else np.asarray(x, float)
