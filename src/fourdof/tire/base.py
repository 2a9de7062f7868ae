"""The tyre block's interface: what every tyre model takes and gives.

Takes: slip angle alpha [rad], inclination gamma [rad], vertical load Fz [N]
(longitudinal slip kappa [-] and inflation pressure p [Pa] optional), all
numpy-broadcast. Gives: lateral force Fy [N], and where the model has them
aligning moment Mz [N m] and longitudinal force Fx [N]. Everything is in the
tyre's own ISO-W (TYDEX W) frame; see ``fourdof.conventions``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class TireForces:
    """Forces of one or many contact patches, ISO-W frame.

    Attributes
    ----------
    fx : longitudinal force [N]
    fy : lateral force [N]
    mz : aligning moment [N m] (zeros where the model has none)
    """

    fx: FloatArray
    fy: FloatArray
    mz: FloatArray


class TireModel(ABC):
    """One interface for every tyre model (linear, load-sensitive, Magic Formula)."""

    #: short name of the model for reports
    name: str = "tire"
    #: unloaded radius [m], or None if the model does not know it
    unloaded_radius_m: float | None = None
    #: vertical stiffness [N/m], or None (rigid) if the model does not know it
    vertical_stiffness_N_per_m: float | None = None
    #: nominal load [N] the model was characterised around
    nominal_load_N: float = 4000.0

    # -- capabilities (declared by each model; the solver reads them, never probes) --
    #: the model has a scalar path (plain floats in, float out) with the array path's numbers
    fast_scalar: bool = False
    #: the model gives a longitudinal force (combined slip); set automatically for a model
    #: that overrides ``longitudinal_force`` unless it declares otherwise
    gives_longitudinal_force: bool = False
    #: the inflation pressure [Pa] the model runs at when none is passed (None: the model
    #: has no pressure input)
    inflation_pressure_Pa: float | None = None

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        if ("gives_longitudinal_force" not in cls.__dict__
                and "longitudinal_force" in cls.__dict__ and cls.__name__ != "MirroredTire"):
            cls.gives_longitudinal_force = True

    @abstractmethod
    def lateral_force(
        self,
        slip_angle: ArrayLike,
        inclination: ArrayLike,
        normal_load: ArrayLike,
        *,
        longitudinal_slip: ArrayLike = 0.0,
        pressure: ArrayLike | None = None,
    ) -> FloatArray:
        """Lateral force Fy [N] at slip angle [rad], inclination [rad], load [N]."""

    @abstractmethod
    def cornering_stiffness(self, normal_load: ArrayLike, inclination: ArrayLike = 0.0, *,
                            pressure: ArrayLike | None = None) -> FloatArray:
        """dFy/dalpha at alpha = 0 [N/rad] (negative for an ISO-fitted tyre), at inflation
        ``pressure`` [Pa] (None: the tyre's own; models without pressure terms ignore it)."""

    def longitudinal_force(
        self,
        slip_angle: ArrayLike,
        inclination: ArrayLike,
        normal_load: ArrayLike,
        *,
        longitudinal_slip: ArrayLike = 0.0,
        pressure: ArrayLike | None = None,
    ) -> FloatArray:
        """Longitudinal force Fx [N]; zero for models without a longitudinal path."""
        return np.zeros(np.broadcast(slip_angle, inclination, normal_load, longitudinal_slip).shape)

    def aligning_moment(
        self,
        slip_angle: ArrayLike,
        inclination: ArrayLike,
        normal_load: ArrayLike,
        *,
        longitudinal_slip: ArrayLike = 0.0,
        pressure: ArrayLike | None = None,
    ) -> FloatArray:
        """Aligning moment Mz [N m]; zero for models without one."""
        return np.zeros(np.broadcast(slip_angle, inclination, normal_load, longitudinal_slip).shape)

    def forces(
        self,
        slip_angle: ArrayLike,
        inclination: ArrayLike,
        normal_load: ArrayLike,
        *,
        longitudinal_slip: ArrayLike = 0.0,
        pressure: ArrayLike | None = None,
    ) -> TireForces:
        """All forces at once (models override this to share intermediate terms)."""
        kw = dict(longitudinal_slip=longitudinal_slip, pressure=pressure)
        return TireForces(
            fx=np.asarray(self.longitudinal_force(slip_angle, inclination, normal_load, **kw),
                          float),
            fy=np.asarray(self.lateral_force(slip_angle, inclination, normal_load, **kw), float),
            mz=np.asarray(self.aligning_moment(slip_angle, inclination, normal_load, **kw), float),
        )

    def mirrored(self) -> TireModel:
        """The same tyre mounted on the other side: Fy(a, g) -> -Fy(-a, -g), Mz likewise."""
        return MirroredTire(self)

    def peak_lateral_force(self, normal_load: ArrayLike, inclination: ArrayLike = 0.0,
                           *, max_slip_rad: float = 0.5) -> FloatArray:
        """Largest |Fy| [N] over slip angle in [-max_slip_rad, max_slip_rad], numerically.

        A dense grid (0.1 deg) followed by a parabolic refinement around the
        best point; broadcast over ``normal_load`` and ``inclination``. The
        solver uses it to say which axle saturates. Pure slip (kappa = 0).
        """
        fz, g = np.broadcast_arrays(np.asarray(normal_load, float), np.asarray(inclination, float))
        n = round(2 * max_slip_rad / np.radians(0.1)) + 1
        alpha = np.linspace(-max_slip_rad, max_slip_rad, n)
        shape = (*fz.shape, 1)
        fy = np.abs(np.asarray(self.lateral_force(alpha, g.reshape(shape), fz.reshape(shape)),
                               float))
        fy = np.broadcast_to(fy, (*fz.shape, n))
        i = np.clip(np.argmax(fy, axis=-1), 1, n - 2)
        f0 = np.take_along_axis(fy, (i - 1)[..., None], -1)[..., 0]
        f1 = np.take_along_axis(fy, i[..., None], -1)[..., 0]
        f2 = np.take_along_axis(fy, (i + 1)[..., None], -1)[..., 0]
        den = f0 - 2.0 * f1 + f2
        with np.errstate(divide="ignore", invalid="ignore"):
            peak = np.where(den < 0.0, f1 - 0.125 * (f2 - f0) ** 2 / den, f1)
        return np.maximum(peak, np.max(fy, axis=-1))

    def lateral_force_corners(self, pressure):
        """A compiled call ``f(idx, sign, alpha, gamma, fz, out)`` for the corners that share
        this tyre (see ``MagicFormula.lateral_force_corners``), or None: the model has none."""
        return None

    def describe(self) -> dict:
        """A small dict for reports (name and headline parameters)."""
        return {"model": self.name}


class MirroredTire(TireModel):
    """A tyre mounted on the other side of the car.

    Reflecting the wheel in its own x-z plane flips the sign of y: slip angle,
    inclination, Fy and Mz change sign, Fx does not. A tyre whose coefficient
    set is symmetric is unchanged by this; an asymmetric one (conicity,
    ply-steer: PHY1, PVY1, PHY2...) has those terms mirrored.
    """

    def __init__(self, base: TireModel) -> None:
        self.base = base
        self.name = f"{base.name} (mirrored)"
        self.fast_scalar = base.fast_scalar
        self.gives_longitudinal_force = base.gives_longitudinal_force
        self.inflation_pressure_Pa = base.inflation_pressure_Pa
        self.unloaded_radius_m = base.unloaded_radius_m
        self.vertical_stiffness_N_per_m = base.vertical_stiffness_N_per_m
        self.nominal_load_N = base.nominal_load_N

    def lateral_force(self, slip_angle, inclination, normal_load, *, longitudinal_slip=0.0,
                      pressure=None):
        a = -np.asarray(slip_angle, float)
        g = -np.asarray(inclination, float)
        return -self.base.lateral_force(a, g, normal_load, longitudinal_slip=longitudinal_slip,
                                        pressure=pressure)

    def cornering_stiffness(self, normal_load, inclination=0.0, *, pressure=None):
        # d(-Fy(-a, -g))/da = Fy'(-a, -g): same stiffness at the mirrored inclination
        return self.base.cornering_stiffness(normal_load, -np.asarray(inclination, float),
                                             pressure=pressure)

    def longitudinal_force(self, slip_angle, inclination, normal_load, *, longitudinal_slip=0.0,
                           pressure=None):
        return self.base.longitudinal_force(-np.asarray(slip_angle, float),
                                            -np.asarray(inclination, float), normal_load,
                                            longitudinal_slip=longitudinal_slip, pressure=pressure)

    def aligning_moment(self, slip_angle, inclination, normal_load, *, longitudinal_slip=0.0,
                        pressure=None):
        return -self.base.aligning_moment(-np.asarray(slip_angle, float),
                                          -np.asarray(inclination, float), normal_load,
                                          longitudinal_slip=longitudinal_slip, pressure=pressure)

    def forces(self, slip_angle, inclination, normal_load, *, longitudinal_slip=0.0, pressure=None):
        f = self.base.forces(-np.asarray(slip_angle, float), -np.asarray(inclination, float),
                             normal_load, longitudinal_slip=longitudinal_slip, pressure=pressure)
        return TireForces(fx=f.fx, fy=-f.fy, mz=-f.mz)

    def peak_lateral_force(self, normal_load, inclination=0.0, *, max_slip_rad=0.5):
        return self.base.peak_lateral_force(normal_load, -np.asarray(inclination, float),
                                            max_slip_rad=max_slip_rad)

    def mirrored(self) -> TireModel:
        return self.base

    def describe(self) -> dict:
        d = dict(self.base.describe())
        d["mirrored"] = True
        return d
