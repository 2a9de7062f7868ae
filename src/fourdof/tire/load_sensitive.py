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

Longitudinal and combined slip (the slip ratio kappa, ISO: > 0 driving, < 0
braking), by the normalised-slip ("similarity") construction of Pacejka, *Tire and
Vehicle Dynamics*, 3rd ed. (2012), ch. 4 (the similarity method: combined-slip forces from
the pure-slip curves through slips normalised by their stiffness and friction), on the
friction-ellipse bound of ch. 3 (the brush model: at combined slip the resultant force is
the one curve of the resultant slip, and it cannot leave the friction ellipse):

* pure longitudinal ``Fx0 = mu_x(Fz) Fz sin(Cs atan(Bx kappa))`` with
  ``mu_x(Fz) = r_x mu(Fz)`` (``longitudinal_friction_ratio`` r_x = mu_x/mu_y, default 1),
  the longitudinal slip stiffness ``C_kappa(Fz) = C_kappa0 Fz/Fz0`` [N per unit slip] and
  ``Bx = C_kappa / (Cs mu_x Fz)``, so dFx/dkappa(0) = C_kappa(Fz) exactly; the default
  ``C_kappa0 = 20 Fz0`` is the order of the Magic Formula's PKX1 (Kx/Fz at the nominal load:
  21.7 in Pacejka's book tyre of Appendix 3, 14.8 to 32.9 in the reference files of
  ``tests/data``);
* the normalised slips are the arguments of the two pure-slip curves,
  ``u_y = B (alpha + S_gamma)`` and ``u_x = Bx kappa`` (each slip over its reference slip
  ``1/B``, ``1/Bx``: the slip at which the linear force would reach Cs mu Fz), and the
  resultant ``u = sqrt(u_x^2 + u_y^2)``;
* combined: ``Fx = mu_x Fz sin(Cs atan u) u_x/u``, ``Fy = -mu Fz sin(Cs atan u) u_y/u``:
  the pure-slip curve of the resultant slip, shared in the ratio of the normalised slips.
  So ``(Fx/mu_x)^2 + (Fy/mu)^2 = (Fz sin(Cs atan u))^2 <= Fz^2`` (the friction ellipse),
  at kappa = 0 Fy is the pure lateral force above, at alpha + S_gamma = 0 Fx is Fx0, and
  since ``sin(Cs atan u)/u`` falls strictly with u (Cs < 2), |Fy| falls as |kappa| grows at a
  fixed alpha (and |Fx| as |alpha| grows at a fixed kappa). Fx is odd in kappa, zero at
  kappa = 0 (no rolling resistance), and smooth: ``sin(Cs atan u)/u`` is an even analytic
  function of u, hence smooth in u^2. With ``friction_load_sensitivity = 0`` Bx does not
  depend on the load, so every wheel peaks at the same slip ratio
  ``kappa* = tan(pi/(2 Cs)) / Bx`` with ``|Fx| = mu_x Fz`` there.

C/Fz and Cg/C are computed in closed form, so zero load gives zero force with
no 0/0; negative load is treated as zero (wheel lift). Smooth in alpha, gamma,
kappa and Fz > 0. At kappa = 0 the lateral force is computed by the pure-slip
expression itself (the same numbers, bit for bit, as before the longitudinal path).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .base import FloatArray, TireForces, TireModel


def _is_zero_slip(longitudinal_slip) -> bool:
    """True for the default kappa = 0 (a plain number, or an array of zeros)."""
    if type(longitudinal_slip) in (float, int):
        return longitudinal_slip == 0
    return not np.any(longitudinal_slip)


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
    longitudinal_stiffness_N : C_kappa0, dFx/dkappa at kappa = 0 at Fz0 [N per unit slip
        ratio], > 0 (default 20 Fz0); it scales with the load as Fz/Fz0
    longitudinal_friction_ratio : mu_x/mu_y [-], > 0 (default 1.0)
    """

    name = "load_sensitive"
    gives_longitudinal_force = True

    def __init__(self, nominal_load_N: float, cornering_stiffness_N_per_rad: float,
                 friction_coefficient: float, *, friction_load_sensitivity: float = -0.1,
                 stiffness_peak_load_N: float | None = None,
                 camber_stiffness_N_per_rad: float = 0.0, shape_factor: float = 1.3,
                 unloaded_radius_m: float | None = None,
                 vertical_stiffness_N_per_m: float | None = None,
                 longitudinal_stiffness_N: float | None = None,
                 longitudinal_friction_ratio: float = 1.0) -> None:
        fz0 = float(nominal_load_N)
        c0 = float(cornering_stiffness_N_per_rad)
        mu0 = float(friction_coefficient)
        mu1 = float(friction_load_sensitivity)
        fzc = 2.0 * fz0 if stiffness_peak_load_N is None else float(stiffness_peak_load_N)
        cg0 = float(camber_stiffness_N_per_rad)
        cs = float(shape_factor)
        ck0 = 20.0 * fz0 if longitudinal_stiffness_N is None else float(longitudinal_stiffness_N)
        rx = float(longitudinal_friction_ratio)
        checks = [(fz0 > 0, "nominal load must be > 0"),
                  (c0 > 0, "cornering stiffness must be > 0"),
                  (mu0 > 0, "friction coefficient must be > 0"),
                  (mu1 <= 0, "friction load sensitivity must be <= 0"),
                  (mu0 + 3.0 * mu1 > 0, "friction must stay positive up to 4x nominal load"),
                  (fzc > 0, "stiffness peak load must be > 0"),
                  (cg0 >= 0, "camber stiffness must be >= 0"),
                  (1.0 <= cs < 2.0, "shape factor must be in [1, 2)"),
                  (ck0 > 0, "longitudinal stiffness must be > 0"),
                  (rx > 0, "longitudinal friction ratio must be > 0")]
        values = {"nominal load": fz0, "cornering stiffness": c0, "friction coefficient": mu0,
                  "friction load sensitivity": mu1, "stiffness peak load": fzc,
                  "camber stiffness": cg0, "shape factor": cs, "longitudinal stiffness": ck0,
                  "longitudinal friction ratio": rx}
        for what, v in values.items():
            if not math.isfinite(v):
                raise ValueError(f"{what} must be finite, got {v}")
        for ok, msg in checks:
            if not ok:
                raise ValueError(msg)
        self.nominal_load_N = fz0
        self.C0, self.mu0, self.mu1, self.Fzc, self.Cg0, self.Cs = c0, mu0, mu1, fzc, cg0, cs
        self.C_kappa0, self.mu_x_ratio = ck0, rx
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

    def _combined(self, a, g, fz, k):
        """(Fx, Fy) [N] at combined slip (the module docstring), kappa != 0 anywhere."""
        fz, mu, B, shift = self._terms(g, fz)
        k = np.asarray(k, float)
        uy = B * (np.asarray(a, float) + shift)
        # Bx = C_kappa(Fz) / (Cs mu_x Fz) with C_kappa/Fz = C_kappa0/Fz0 (closed form, no 0/0)
        ux = (self.C_kappa0 / self.nominal_load_N) / (
            self.Cs * self.mu_x_ratio * np.maximum(mu, 1e-12)) * k
        u = np.sqrt(ux * ux + uy * uy)
        pos = u > 0.0
        u_safe = np.where(pos, u, 1.0)
        # sin(Cs atan u)/u, whose limit at u = 0 is Cs
        share = np.where(pos, np.sin(self.Cs * np.arctan(u_safe)) / u_safe, self.Cs)
        f = mu * fz * share
        fx = self.mu_x_ratio * f * ux
        fy = -f * uy
        # at kappa = 0 the pure lateral force itself (the same numbers as the lateral plane)
        fy = np.where(k == 0.0, -mu * fz * np.sin(self.Cs * np.arctan(uy)), fy)
        return fx, fy

    def lateral_force(self, slip_angle: ArrayLike, inclination: ArrayLike,
                      normal_load: ArrayLike, *, longitudinal_slip: ArrayLike = 0.0,
                      pressure: ArrayLike | None = None) -> FloatArray:
        """Fy [N] at slip angle [rad], inclination [rad], load [N] and slip ratio [-]
        (combined slip; pressure ignored)."""
        if not _is_zero_slip(longitudinal_slip):
            return self._combined(slip_angle, inclination, normal_load, longitudinal_slip)[1]
        a = np.asarray(slip_angle, float)
        fz, mu, B, shift = self._terms(inclination, normal_load)
        fy = -mu * fz * np.sin(self.Cs * np.arctan(B * (a + shift)))
        return fy + 0.0 * np.asarray(longitudinal_slip, float)

    def longitudinal_force(self, slip_angle: ArrayLike, inclination: ArrayLike,
                           normal_load: ArrayLike, *, longitudinal_slip: ArrayLike = 0.0,
                           pressure: ArrayLike | None = None) -> FloatArray:
        """Fx [N] at slip angle [rad], inclination [rad], load [N] and slip ratio [-]
        (combined slip; zero at kappa = 0; pressure ignored)."""
        return self._combined(slip_angle, inclination, normal_load, longitudinal_slip)[0]

    def forces(self, slip_angle: ArrayLike, inclination: ArrayLike, normal_load: ArrayLike, *,
               longitudinal_slip: ArrayLike = 0.0,
               pressure: ArrayLike | None = None) -> TireForces:
        """Fx, Fy [N] from one evaluation of the combined-slip terms; Mz = 0 (none)."""
        if _is_zero_slip(longitudinal_slip):
            fy = self.lateral_force(slip_angle, inclination, normal_load,
                                    longitudinal_slip=longitudinal_slip)
            return TireForces(fx=np.zeros(fy.shape), fy=fy, mz=np.zeros(fy.shape))
        fx, fy = self._combined(slip_angle, inclination, normal_load, longitudinal_slip)
        return TireForces(fx=fx, fy=fy, mz=np.zeros(fy.shape))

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

    def longitudinal_stiffness(self, normal_load: ArrayLike) -> FloatArray:
        """C_kappa(Fz) = C_kappa0 Fz/Fz0 [N per unit slip ratio], dFx/dkappa at kappa = 0 and
        alpha + S_gamma = 0."""
        return self.C_kappa0 * np.maximum(np.asarray(normal_load, float), 0.0) / self.nominal_load_N

    def peak_longitudinal_force(self, normal_load: ArrayLike) -> FloatArray:
        """max |Fx| over kappa at alpha + S_gamma = 0 [N] = mu_x(Fz) Fz (pure longitudinal
        slip; the sine reaches 1 at kappa* = tan(pi/(2 Cs))/Bx for Cs > 1)."""
        fz = np.maximum(np.asarray(normal_load, float), 0.0)
        return self.mu_x_ratio * self.friction(fz) * fz

    def describe(self) -> dict:
        d = math.pi / 180.0
        return {"model": self.name, "nominal_load_N": self.nominal_load_N,
                "cornering_stiffness_N_per_deg": self.C0 * d, "friction_coefficient": self.mu0,
                "friction_load_sensitivity": self.mu1, "stiffness_peak_load_N": self.Fzc,
                "camber_stiffness_N_per_deg": self.Cg0 * d, "shape_factor": self.Cs,
                "longitudinal_stiffness_N": self.C_kappa0,
                "longitudinal_friction_ratio": self.mu_x_ratio}
