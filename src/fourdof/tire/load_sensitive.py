"""Load-sensitive saturating tyre (ladder pass 2): few, physical parameters.

    Fy = -mu(Fz) * Fz * sin(Cs * atan(B * (alpha + S_gamma)))

with, in the tyre's ISO-W frame (positive slip -> negative force, gamma > 0 ->
negative force as for ``LinearTire``):

* cornering stiffness magnitude ``C(Fz) = C0 * sin(2 atan(Fz/Fzc)) / sin(2 atan(Fz0/Fzc))``
  [N/rad]: C0 at the nominal load Fz0, rising, peaking at the load Fzc and
  falling beyond it (the Magic Formula's Kya shape, always >= 0);
* friction coefficient ``mu(Fz) = mu0 + mu1 * (Fz - Fz0)/Fz0`` with mu1 <= 0
  (load sensitivity: the peak force per unit load falls with load, so
  Fy_peak(2 Fz) < 2 Fy_peak(Fz)), floored at 0;
* camber stiffness magnitude ``Cg(Fz) = Cg0 * Fz/Fz0`` [N/rad], entering as the
  equivalent slip-angle shift ``S_gamma = Cg(Fz) * gamma / C(Fz)``, so that for
  small angles ``Fy = -C alpha - Cg gamma``;
* shape factor Cs (1 <= Cs < 2; 1.3 by default: a gentle fall after the peak)
  and ``B = C / (Cs mu Fz)`` so the slope at zero is exactly -C(Fz).

C/Fz and Cg/C are computed in closed form, so zero load gives zero force with
no 0/0; negative load is treated as zero (wheel lift). Smooth in alpha, gamma
and Fz > 0.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .base import FloatArray, TireModel


class LoadSensitiveTire(TireModel):
    """Saturating tyre with load-dependent cornering stiffness and friction.

    Parameters
    ----------
    nominal_load_N : Fz0 [N]
    cornering_stiffness_N_per_rad : C0, magnitude of dFy/dalpha at Fz0 [N/rad]
    friction_coefficient : mu0, peak Fy/Fz at Fz0 [-]
    friction_load_sensitivity : mu1, d mu / d(dfz) [-], <= 0 (default -0.1)
    stiffness_peak_load_N : Fzc, load of maximum cornering stiffness [N] (default 2 Fz0)
    camber_stiffness_N_per_rad : Cg0, magnitude of dFy/dgamma at Fz0 [N/rad] (default 0)
    shape_factor : Cs, 1 <= Cs < 2 (default 1.3)
    """

    name = "load_sensitive"

    def __init__(self, nominal_load_N: float, cornering_stiffness_N_per_rad: float,
                 friction_coefficient: float, *, friction_load_sensitivity: float = -0.1,
                 stiffness_peak_load_N: float | None = None,
                 camber_stiffness_N_per_rad: float = 0.0, shape_factor: float = 1.3,
                 unloaded_radius_m: float | None = None,
                 vertical_stiffness_N_per_m: float | None = None) -> None:
        fz0 = float(nominal_load_N)
        c0 = float(cornering_stiffness_N_per_rad)
        mu0 = float(friction_coefficient)
        mu1 = float(friction_load_sensitivity)
        fzc = 2.0 * fz0 if stiffness_peak_load_N is None else float(stiffness_peak_load_N)
        cg0 = float(camber_stiffness_N_per_rad)
        cs = float(shape_factor)
        checks = [(fz0 > 0, "nominal load must be > 0"),
                  (c0 > 0, "cornering stiffness must be > 0"),
                  (mu0 > 0, "friction coefficient must be > 0"),
                  (mu1 <= 0, "friction load sensitivity must be <= 0"),
                  (mu0 + 3.0 * mu1 > 0, "friction must stay positive up to 4x nominal load"),
                  (fzc > 0, "stiffness peak load must be > 0"),
                  (cg0 >= 0, "camber stiffness must be >= 0"),
                  (1.0 <= cs < 2.0, "shape factor must be in [1, 2)")]
        for ok, msg in checks:
            if not (ok and all(map(math.isfinite, (fz0, c0, mu0, mu1, fzc, cg0, cs)))):
                raise ValueError(msg)
        self.nominal_load_N = fz0
        self.C0, self.mu0, self.mu1, self.Fzc, self.Cg0, self.Cs = c0, mu0, mu1, fzc, cg0, cs
        u0 = fz0 / fzc
        # C(Fz) = K * 2 (Fz/Fzc) / (1 + (Fz/Fzc)^2) with C(Fz0) = C0
        self._K = c0 * (1.0 + u0 * u0) / (2.0 * u0)
        self.unloaded_radius_m = unloaded_radius_m
        self.vertical_stiffness_N_per_m = vertical_stiffness_N_per_m

    def _terms(self, g, fz):
        fz = np.maximum(np.asarray(fz, float), 0.0)
        u = fz / self.Fzc
        c_per_fz = self._K * 2.0 / self.Fzc / (1.0 + u * u)        # C(Fz)/Fz [1/rad]
        mu = np.maximum(self.mu0 + self.mu1 * (fz - self.nominal_load_N) / self.nominal_load_N,
                        0.0)
        B = c_per_fz / (self.Cs * np.maximum(mu, 1e-12))
        shift = (self.Cg0 / self.nominal_load_N) * np.asarray(g, float) / c_per_fz
        return fz, mu, B, shift

    def cornering_stiffness_magnitude(self, normal_load: ArrayLike) -> FloatArray:
        """C(Fz) [N/rad], the positive magnitude of the cornering stiffness at gamma = 0."""
        fz = np.maximum(np.asarray(normal_load, float), 0.0)
        u = fz / self.Fzc
        return self._K * 2.0 * u / (1.0 + u * u)

    def friction(self, normal_load: ArrayLike) -> FloatArray:
        """mu(Fz) [-]."""
        fz = np.asarray(normal_load, float)
        return np.maximum(self.mu0 + self.mu1 * (fz - self.nominal_load_N) / self.nominal_load_N,
                          0.0)

    def lateral_force(self, slip_angle: ArrayLike, inclination: ArrayLike,
                      normal_load: ArrayLike, *, longitudinal_slip: ArrayLike = 0.0,
                      pressure: ArrayLike | None = None) -> FloatArray:
        """Fy [N] at slip angle [rad], inclination [rad], load [N] (kappa, pressure ignored)."""
        a = np.asarray(slip_angle, float)
        fz, mu, B, shift = self._terms(inclination, normal_load)
        fy = -mu * fz * np.sin(self.Cs * np.arctan(B * (a + shift)))
        return fy + 0.0 * np.asarray(longitudinal_slip, float)

    def cornering_stiffness(self, normal_load: ArrayLike, inclination: ArrayLike = 0.0, *,
                            pressure: ArrayLike | None = None) -> FloatArray:
        """dFy/dalpha at alpha = 0 [N/rad] (analytic; = -C(Fz) at gamma = 0); no pressure
        terms."""
        fz, mu, B, shift = self._terms(inclination, normal_load)
        x = B * shift
        return -mu * fz * self.Cs * np.cos(self.Cs * np.arctan(x)) * B / (1.0 + x * x)

    def peak_lateral_force(self, normal_load: ArrayLike, inclination: ArrayLike = 0.0,
                           *, max_slip_rad: float = 0.5) -> FloatArray:
        """max |Fy| over slip [N] = mu(Fz) Fz (the sine reaches 1 for Cs >= 1)."""
        fz = np.maximum(np.asarray(normal_load, float), 0.0)
        out = self.friction(fz) * fz
        return np.broadcast_to(out, np.broadcast_shapes(out.shape, np.shape(inclination))).copy()

    def describe(self) -> dict:
        d = math.pi / 180.0
        return {"model": self.name, "nominal_load_N": self.nominal_load_N,
                "cornering_stiffness_N_per_deg": self.C0 * d, "friction_coefficient": self.mu0,
                "friction_load_sensitivity": self.mu1, "stiffness_peak_load_N": self.Fzc,
                "camber_stiffness_N_per_deg": self.Cg0 * d, "shape_factor": self.Cs}
