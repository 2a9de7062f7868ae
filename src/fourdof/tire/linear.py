"""Linear tyre (ladder pass 1): load-insensitive, no saturation.

``Fy = -C_alpha * alpha - C_gamma * gamma`` in the ISO-W frame, with the
magnitudes ``C_alpha``, ``C_gamma`` > 0 [N/rad]: a positive slip angle gives a
negative force, and a wheel leaning with its top to the right (gamma > 0)
pushes to the right (negative Fy). The cornering stiffness dFy/dalpha is
therefore ``-C_alpha``.

Longitudinal: ``Fx = C_kappa * kappa`` with the longitudinal slip stiffness ``C_kappa`` >= 0
[N per unit slip ratio] (ISO: kappa > 0 driving gives Fx > 0), load-insensitive and
unsaturated like Fy. The two directions are not coupled: a linear tyre has no friction
limit to share, so Fy does not depend on kappa and Fx not on alpha (combined slip needs a
saturating tyre: ``LoadSensitiveTire`` or the Magic Formula).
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
    nominal_load_N : nominal load [N] (reports, and the default longitudinal stiffness)
    longitudinal_stiffness_N : C_kappa, dFx/dkappa [N per unit slip ratio], >= 0
        (default 20 x nominal_load_N, the order of a Magic Formula PKX1: Kx/Fz at the
        nominal load)
    """

    name = "linear"
    gives_longitudinal_force = True

    def __init__(
        self,
        cornering_stiffness_N_per_rad: float,
        camber_stiffness_N_per_rad: float = 0.0,
        *,
        unloaded_radius_m: float | None = None,
        vertical_stiffness_N_per_m: float | None = None,
        nominal_load_N: float = 4000.0,
        longitudinal_stiffness_N: float | None = None,
    ) -> None:
        ca = float(cornering_stiffness_N_per_rad)
        cg = float(camber_stiffness_N_per_rad)
        ck = (20.0 * float(nominal_load_N) if longitudinal_stiffness_N is None
              else float(longitudinal_stiffness_N))
        if not (math.isfinite(ca) and ca >= 0.0):
            raise ValueError(f"cornering stiffness must be a finite magnitude >= 0, got {ca}")
        if not (math.isfinite(cg) and cg >= 0.0):
            raise ValueError(f"camber stiffness must be a finite magnitude >= 0, got {cg}")
        if not (math.isfinite(ck) and ck >= 0.0):
            raise ValueError(f"longitudinal stiffness must be a finite magnitude >= 0, got {ck}")
        self.C_alpha = ca
        self.C_gamma = cg
        self.unloaded_radius_m = unloaded_radius_m
        self.vertical_stiffness_N_per_m = vertical_stiffness_N_per_m
        self.nominal_load_N = float(nominal_load_N)
        self.C_kappa = ck

    def lateral_force(self, slip_angle: ArrayLike, inclination: ArrayLike, normal_load: ArrayLike,
                      *, longitudinal_slip: ArrayLike = 0.0,
                      pressure: ArrayLike | None = None) -> FloatArray:
        """Fy [N] = -C_alpha*alpha - C_gamma*gamma (load ignored, but broadcast)."""
        a = np.asarray(slip_angle, float)
        g = np.asarray(inclination, float)
        fz = np.asarray(normal_load, float)
        fy = -self.C_alpha * a - self.C_gamma * g
        return fy + 0.0 * fz + 0.0 * np.asarray(longitudinal_slip, float)

    def longitudinal_force(self, slip_angle: ArrayLike, inclination: ArrayLike,
                           normal_load: ArrayLike, *, longitudinal_slip: ArrayLike = 0.0,
                           pressure: ArrayLike | None = None) -> FloatArray:
        """Fx [N] = C_kappa*kappa (slip angle, inclination and load ignored, but broadcast)."""
        k = np.asarray(longitudinal_slip, float)
        zero = 0.0 * (np.asarray(slip_angle, float) + np.asarray(inclination, float)
                      + np.asarray(normal_load, float))
        return self.C_kappa * k + zero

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
                "camber_stiffness_N_per_deg": self.C_gamma * math.pi / 180.0,
                "longitudinal_stiffness_N": self.C_kappa}
