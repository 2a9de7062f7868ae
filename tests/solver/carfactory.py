"""Cars built in code for the solver tests (no file I/O; independent of the loader)."""

from __future__ import annotations

import math

import numpy as np

from fourdof.conventions import G0
from fourdof.kinematics.base import IndependentAxle
from fourdof.kinematics.linear import LinearCorner
from fourdof.tire.base import TireModel
from fourdof.vehicle.model import (
    Aero,
    AntiRollBar,
    Axle,
    BumpStop,
    MassProperties,
    Spring,
    Steering,
    Vehicle,
)


class LinearFixtureTire(TireModel):
    """Fy = -C alpha - Cg gamma; load-insensitive (defined here so the tests need no tyre block)."""

    name = "test-linear"

    def __init__(self, c_per_rad: float, cg_per_rad: float = 0.0) -> None:
        self.c = c_per_rad
        self.cg = cg_per_rad

    def lateral_force(self, slip_angle, inclination, normal_load, *, longitudinal_slip=0.0,
                      pressure=None):
        a = np.asarray(slip_angle, float)
        return -self.c * a - self.cg * np.asarray(inclination, float) + 0.0 * np.asarray(
            normal_load, float)

    def cornering_stiffness(self, normal_load, inclination=0.0):
        return -self.c + 0.0 * np.asarray(normal_load, float)


class SensitiveFixtureTire(TireModel):
    """A saturating, load-sensitive tyre: Fy = -mu(Fz) Fz sin(C atan(B alpha))."""

    name = "test-sensitive"

    def __init__(self, fz0=3000.0, mu0=1.6, dmu=-0.15, kfz=18.0):
        self.fz0, self.mu0, self.dmu, self.kfz = fz0, mu0, dmu, kfz

    def _bcd(self, fz):
        fz = np.maximum(np.asarray(fz, float), 0.0)
        mu = self.mu0 + self.dmu * (fz - self.fz0) / self.fz0
        D = mu * fz
        C = 1.4
        K = self.kfz * self.fz0 * np.sin(2 * np.arctan(fz / (2.0 * self.fz0)))
        B = K / np.maximum(C * D, 1e-9)
        return B, C, D

    def lateral_force(self, slip_angle, inclination, normal_load, *, longitudinal_slip=0.0,
                      pressure=None):
        B, C, D = self._bcd(normal_load)
        a = np.asarray(slip_angle, float) + 0.1 * np.asarray(inclination, float)
        return -D * np.sin(C * np.arctan(B * a))

    def cornering_stiffness(self, normal_load, inclination=0.0):
        B, C, D = self._bcd(normal_load)
        return -B * C * D


def make_car(*, mass=600.0, front_frac=0.45, h=0.35, L=2.5, tf=1.5, tr=1.45,
             muf=40.0, mur=45.0, huf=0.28, hur=0.30, kf=60e3, kr=70e3, irf=1.0, irr=1.0,
             barf=0.0, barr=0.0, bar_irf=1.0, bar_irr=1.0, rcf=0.04, rcr=0.08,
             rcf_lat=0.0, rcr_lat=0.0, camber_gain_f=0.0, camber_gain_r=0.0,
             bump_steer_f=0.0, bump_steer_r=0.0, kch=math.inf, tire_f=None, tire_r=None,
             ktyre=math.inf, clA=0.0, front_share=0.5, static_camber=(0.0, 0.0),
             corner_loads=None, bump_stop=None, name="test car") -> Vehicle:
    tire_f = tire_f or LinearFixtureTire(30000.0)
    tire_r = tire_r or LinearFixtureTire(35000.0)
    W = mass * G0
    if corner_loads is None:
        cl = (W * front_frac / 2, W * front_frac / 2, W * (1 - front_frac) / 2,
              W * (1 - front_frac) / 2)
    else:
        cl = tuple(corner_loads)
    mp = MassProperties(total_kg=mass, cg_x_m=-(1 - front_frac) * L, cg_y_m=0.0, cg_height_m=h,
                        unsprung_kg=(muf, mur), unsprung_cg_height_m=(huf, hur),
                        corner_loads_N=cl)

    def axle(name, t, x, rc, rclat, cg, bs, k, ir, bar, bir, tire):
        left = LinearCorner(side=1, track_m=t, roll_centre_height_m=rc,
                            roll_centre_lateral_m=rclat, camber_gain_rad_per_m=cg,
                            bump_steer_rad_per_m=bs, static_camber_rad=static_camber[0],
                            spring_ir=ir, bar_ir=bir)
        right = LinearCorner(side=-1, track_m=t, roll_centre_height_m=rc,
                             roll_centre_lateral_m=rclat, camber_gain_rad_per_m=cg,
                             bump_steer_rad_per_m=bs, static_camber_rad=static_camber[1],
                             spring_ir=ir, bar_ir=bir)
        return Axle(name=name, track_m=t, x_m=x, kinematics=IndependentAxle(left, right),
                    tires=(tire, tire.mirrored()), springs=(Spring(k), Spring(k)),
                    bar=AntiRollBar(bar) if bar else None,
                    bump_stops=(bump_stop, bump_stop) if bump_stop else (None, None),
                    tire_vertical_rate_N_per_m=(ktyre, ktyre), loaded_radius_m=(0.3, 0.3),
                    steered=(name == "front"))

    return Vehicle(name=name, mass=mp, wheelbase_m=L,
                   front=axle("front", tf, 0.0, rcf, rcf_lat, camber_gain_f, bump_steer_f, kf, irf,
                              barf, bar_irf, tire_f),
                   rear=axle("rear", tr, -L, rcr, rcr_lat, camber_gain_r, bump_steer_r, kr, irr,
                             barr, bar_irr, tire_r),
                   chassis_torsional_stiffness_N_m_per_rad=kch,
                   aero=Aero(downforce_area_m2=clA, front_share=front_share),
                   steering=Steering())


__all__ = ["BumpStop", "LinearFixtureTire", "SensitiveFixtureTire", "make_car"]


class RisingRateCorner(LinearCorner):
    """A linear corner whose spring installation ratio rises with bump: IR = IR0 (1 + c s).

    Stands in for a pushrod bell-crank in the solver tests (spring travel = IR0 (s + c s^2 / 2)).
    """

    def __init__(self, *, rise_per_m: float, **kw) -> None:
        super().__init__(**kw)
        self.rise = rise_per_m

    def evaluate(self, travel_m, rack_m=0.0):
        st = super().evaluate(travel_m, rack_m)
        s = np.asarray(travel_m, float)
        from fourdof.kinematics.base import CornerState

        return CornerState(camber_rad=st.camber_rad, steer_rad=st.steer_rad, cp_y_m=st.cp_y_m,
                           force_line_tan=st.force_line_tan,
                           spring_travel_m=self.spring_ir0 * (s + 0.5 * self.rise * s * s),
                           spring_ir=self.spring_ir0 * (1 + self.rise * s),
                           bar_travel_m=self.bar_ir0 * (s + 0.5 * self.rise * s * s),
                           bar_ir=self.bar_ir0 * (1 + self.rise * s),
                           ic_y_m=st.ic_y_m, ic_z_m=st.ic_z_m)

    def frozen_motion_ratio(self):
        return LinearCorner(side=self.side, track_m=self.track_m, roll_centre_height_m=self.h,
                            roll_centre_lateral_m=self.y_rc, camber_gain_rad_per_m=self.camber_gain,
                            bump_steer_rad_per_m=self.bump_steer, static_camber_rad=self.camber0,
                            static_toe_in_rad=self.toe0, spring_ir=self.spring_ir0,
                            bar_ir=self.bar_ir0)


def with_rising_rate(car: Vehicle, rise_per_m: float) -> Vehicle:
    """The same car with every corner's installation ratios rising by ``rise_per_m`` per metre of bump."""
    from dataclasses import replace

    axles = {}
    for name in ("front", "rear"):
        ax = getattr(car, name)
        corners = []
        for c in (ax.kinematics.left, ax.kinematics.right):
            corners.append(RisingRateCorner(
                rise_per_m=rise_per_m, side=c.side, track_m=c.track_m, roll_centre_height_m=c.h,
                roll_centre_lateral_m=c.y_rc, camber_gain_rad_per_m=c.camber_gain,
                bump_steer_rad_per_m=c.bump_steer, static_camber_rad=c.camber0,
                static_toe_in_rad=c.toe0, spring_ir=c.spring_ir0, bar_ir=c.bar_ir0))
        axles[name] = replace(ax, kinematics=IndependentAxle(*corners))
    return replace(car, **axles)
