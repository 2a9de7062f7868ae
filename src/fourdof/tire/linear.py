"""Linear tyre (ladder pass 1): load-insensitive, no saturation.

``Fy = -C_alpha * alpha - C_gamma * gamma`` in the ISO-W frame, with the
magnitudes ``C_alpha``, ``C_gamma`` > 0 [N/rad]: a positive slip angle gives a
negative force, and a wheel leaning with its top to the right (gamma > 0)
pushes to the right (negative Fy). The cornering stiffness dFy/dalpha is
therefore ``-C_alpha``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .base import FloatArray, TireModel


class LinearTire(TireModel):
    """Linear, load-insensitive tyre.

    Parameters
    ----------
    cornering_stiffness_N_per_rad : magnitude of dFy/dalpha [N/rad], >= 0
    camber_stiffness_N_per_rad : magnitude of dFy/dgamma [N/rad], >= 0
    unloaded_radius_m : optional unloaded radius [m]
    vertical_stiffness_N_per_m : optional tyre vertical rate [N/m] (None = rigid)
    nominal_load_N : nominal load [N] (only for reports)
    """

    name = "linear"

    def __init__(
        self,
        cornering_stiffness_N_per_rad: float,
        camber_stiffness_N_per_rad: float = 0.0,
        *,
        unloaded_radius_m: float | None = None,
        vertical_stiffness_N_per_m: float | None = None,
        nominal_load_N: float = 4000.0,
    ) -> None:
        ca = float(cornering_stiffness_N_per_rad)
        cg = float(camber_stiffness_N_per_rad)
        if not (math.isfinite(ca) and ca >= 0.0):
            raise ValueError(f"cornering stiffness must be a finite magnitude >= 0, got {ca}")
        if not (math.isfinite(cg) and cg >= 0.0):
            raise ValueError(f"camber stiffness must be a finite magnitude >= 0, got {cg}")
        self.C_alpha = ca
        self.C_gamma = cg
        self.unloaded_radius_m = unloaded_radius_m
        self.vertical_stiffness_N_per_m = vertical_stiffness_N_per_m
        self.nominal_load_N = float(nominal_load_N)

    def lateral_force(self, slip_angle: ArrayLike, inclination: ArrayLike, normal_load: ArrayLike,
                      *, longitudinal_slip: ArrayLike = 0.0,
                      pressure: ArrayLike | None = None) -> FloatArray:
        """Fy [N] = -C_alpha*alpha - C_gamma*gamma (load ignored, but broadcast)."""
        a = np.asarray(slip_angle, float)
        g = np.asarray(inclination, float)
        fz = np.asarray(normal_load, float)
        fy = -self.C_alpha * a - self.C_gamma * g
        return fy + 0.0 * fz + 0.0 * np.asarray(longitudinal_slip, float)

    def cornering_stiffness(self, normal_load: ArrayLike, inclination: ArrayLike = 0.0, *,
                            pressure: ArrayLike | None = None) -> FloatArray:
        """dFy/dalpha [N/rad] = -C_alpha (negative, ISO); no pressure terms."""
        shape = np.broadcast(np.asarray(normal_load), np.asarray(inclination)).shape
        return np.full(shape, -self.C_alpha)

    def peak_lateral_force(self, normal_load: ArrayLike, inclination: ArrayLike = 0.0,
                           *, max_slip_rad: float = 0.5) -> FloatArray:
        """A linear tyre never saturates: +inf."""
        shape = np.broadcast(np.asarray(normal_load), np.asarray(inclination)).shape
        return np.full(shape, np.inf)

    def describe(self) -> dict:
        return {"model": self.name,
                "cornering_stiffness_N_per_deg": self.C_alpha * math.pi / 180.0,
                "camber_stiffness_N_per_deg": self.C_gamma * math.pi / 180.0}
