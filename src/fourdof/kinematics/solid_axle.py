"""Solid (beam) axle located laterally by a Panhard bar or a Watt's link.

Both wheels are fixed to the axle, so the axle has two motions relative to
the body, from the two wheel travels ``s_L, s_R`` [m] (bump positive):

* heave ``z_a = (s_L + s_R) / 2``
* roll relative to the body ``psi = (s_L - s_R) / t`` [rad] (about +x: the
  axle's left end rises relative to the body; small-angle)

Springs at a spring base ``b`` (narrower than the track) see
``spring travel_L = IR * (z_a + (b/2) psi)``, ``travel_R = IR * (z_a - (b/2) psi)``,
the 2x2 ``spring_jacobian``; so the spring roll stiffness is ``k b^2 / 2``
(per radian, with ``IR = 1``) rather than ``k t^2 / 2``. The same for a bar
with ``bar_base``.

Camber: the wheels stay perpendicular to the axle, so relative to the body
``camber_L = c0_L - psi`` and ``camber_R = c0_R + psi``. The solver adds body
roll to get camber to the road (``camber_road_L = camber_L - phi``,
``camber_road_R = camber_R + phi``); in pure body roll with rigid tyres,
``s_L = -(t/2) phi``, ``s_R = +(t/2) phi``, so ``psi = -phi`` and the camber to
the road stays at its static value.

Roll steer: both wheels steer (about +z) by ``kappa * psi``, kappa [deg/deg]
= axle steer per axle roll relative to the body.

Roll centre and jacking. The whole axle's lateral link force
``F = F_L + F_R`` is reacted by the locating link. A Panhard bar is a
two-force member: the force it puts on the body is along the bar,
``(F, F tan(theta))`` with ``tan(theta) = dz/dy`` of the bar; its line crosses
the centreline at ``h_p`` (the roll centre). Taking moments about the
centreline at the ground, the tyre load changes that carry it are

    dFz_L = -h_p F / t + F tan(theta) / 2,   dFz_R = +h_p F / t + F tan(theta) / 2

so ``G = [[-h/t + tan/2, -h/t + tan/2], [h/t + tan/2, h/t + tan/2]]`` and
``sum_i y_i dFz_i = -h_p F``: the roll moment on the body equals the force
applied at the roll-centre height. The bar's axle end moves with the axle, so
h_p and tan(theta) move with heave and axle roll. A Watt's link has its roll
centre at the centre pivot (on the axle by default: it moves with heave) and
no vertical component (tan = 0).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import KinematicsError
from .base import RAW_CHANNELS, AxleChannels, AxleKinematics, AxleState, CornerState
from .pieces import SOLID_PARAMS, flat, solid_axle

_FIELDS = RAW_CHANNELS + ("ic_y_m", "ic_z_m")


class SolidAxle(AxleKinematics):
    """Beam axle kinematics (see module docstring).

    Parameters
    ----------
    track_m : wheel track [m]
    spring_base_m : lateral distance between the two springs [m]
    locating : "panhard" or "watts"
    panhard_body_end_height_m, panhard_axle_end_height_m : heights above ground at static [m]
    panhard_body_side : "left" or "right": the side of the car the body end is on
    panhard_length_m : lateral length of the bar [m] (its ends at +-length/2)
    watts_pivot_height_m : centre-pivot height [m]; watts_pivot_on : "axle" | "body"
    roll_steer_deg_per_deg : axle steer per axle roll relative to the body [-]
    spring_ir : IR of each spring relative to the axle's motion at the spring [-]
    bar_base_m, bar_ir : the bar's arm-end base [m] and IR (None: no bar, IR 1 at spring base)
    static_camber_rad, static_toe_in_rad : per side (left, right) [rad]
    travel_range_m : wheel travels (droop, bump) [m] the axle is valid over; a travel outside
        it is a ``KinematicsError`` naming the axle (as a table's default ``extrapolate``)
    name : the axle's name in messages
    """

    roll_centre_method = "solid_axle"
    solid = True

    def __init__(self, *, track_m: float, spring_base_m: float, locating: str = "panhard",
                 panhard_body_end_height_m: float = 0.25, panhard_axle_end_height_m: float = 0.25,
                 panhard_body_side: str = "right", panhard_length_m: float | None = None,
                 watts_pivot_height_m: float = 0.25, watts_pivot_on: str = "axle",
                 roll_steer_deg_per_deg: float = 0.0, spring_ir: tuple[float, float] = (1.0, 1.0),
                 bar_base_m: float | None = None, bar_ir: float = 1.0,
                 static_camber_rad: tuple[float, float] = (0.0, 0.0),
                 static_toe_in_rad: tuple[float, float] = (0.0, 0.0),
                 travel_range_m: tuple[float, float] = (-0.15, 0.15),
                 name: str = "solid axle") -> None:
        if locating not in ("panhard", "watts"):
            raise ValueError(f"locating must be 'panhard' or 'watts', got {locating!r}")
        if panhard_body_side not in ("left", "right"):
            raise ValueError("panhard_body_side must be 'left' or 'right'")
        if watts_pivot_on not in ("axle", "body"):
            raise ValueError("watts_pivot_on must be 'axle' or 'body'")
        self.t = float(track_m)
        self.b = float(spring_base_m)
        self.locating = locating
        self.h_body = float(panhard_body_end_height_m)
        self.h_axle = float(panhard_axle_end_height_m)
        self.body_side = panhard_body_side
        self.L_p = float(panhard_length_m if panhard_length_m is not None else track_m)
        self.h_watts = float(watts_pivot_height_m)
        self.watts_on = watts_pivot_on
        self.kappa = float(roll_steer_deg_per_deg)
        self.ir = (float(spring_ir[0]), float(spring_ir[1]))
        self.bar_b = float(bar_base_m if bar_base_m is not None else spring_base_m)
        self.bar_ir = float(bar_ir)
        self.c0 = (float(static_camber_rad[0]), float(static_camber_rad[1]))
        self.toe0 = (float(static_toe_in_rad[0]), float(static_toe_in_rad[1]))
        self._range = (float(travel_range_m[0]), float(travel_range_m[1]))
        if not self._range[0] < 0.0 < self._range[1]:
            raise ValueError("travel_range_m must be (droop, bump) with droop < 0 < bump")
        self.name = name

    @property
    def travel_range_m(self) -> tuple[float, float]:
        return self._range

    def locator(self, sl, sr) -> tuple[np.ndarray, np.ndarray]:
        """Roll-centre height [m] and the locating link's slope dz/dy at travels (sl, sr)."""
        hz = self._packed(sl, sr, check=False)[5]
        return hz[..., 0], hz[..., 1]

    @property
    def _params(self) -> np.ndarray:
        """The compiled kernel's parameters (``pieces.SOLID_PARAMS``), built on first use."""
        p = self.__dict__.get("_p")
        if p is None:
            t = self.t
            sb = 1.0 if self.body_side == "left" else -1.0
            rb, rbb = self.b / t, self.bar_b / t
            vals = {"t": t, "half": 0.5 * t, "c0_l": self.c0[0], "c0_r": self.c0[1],
                    "steer0_l": -self.toe0[0], "steer0_r": self.toe0[1], "kappa": self.kappa,
                    "sb_l": 1.0 * 0.5 * self.b, "sb_r": -1.0 * 0.5 * self.b,
                    "ir_l": self.ir[0], "ir_r": self.ir[1],
                    "jl0": 0.5 * (1 + rb), "jl1": 0.5 * (1 - rb), "bar_ir": self.bar_ir,
                    "sbb_l": 1.0 * 0.5 * self.bar_b, "sbb_r": -1.0 * 0.5 * self.bar_b,
                    "jbl0": 0.5 * (1 + rbb), "jbl1": 0.5 * (1 - rbb),
                    "watts": float(self.locating == "watts"),
                    "watts_on_axle": float(self.watts_on == "axle"), "h_watts": self.h_watts,
                    "h_body": self.h_body, "h_axle": self.h_axle,
                    "y_a": -sb * 0.5 * self.L_p, "y_b": sb * 0.5 * self.L_p,
                    "lo": self._range[0], "hi": self._range[1]}
            p = self.__dict__["_p"] = np.array([float(vals[k]) for k in SOLID_PARAMS])
        return p

    def _packed(self, travel_left: ArrayLike, travel_right: ArrayLike, check: bool = True):
        """Every quantity at the travels [m]: (corner channels (..., 2, 10) in
        ``RAW_CHANNELS`` + (ic_y, ic_z) order, spring and bar Jacobians and G (..., 2, 2),
        roll-centre height (...), (roll-centre height, locating link slope) (..., 2)), in one
        compiled pass (``pieces.solid_axle``: each side's equations are the module
        docstring's). With ``check`` a wheel travel outside ``travel_range_m`` is a
        KinematicsError naming the axle."""
        sl, sr = np.asarray(travel_left, float), np.asarray(travel_right, float)
        shape = sl.shape if sl.shape == sr.shape else np.broadcast_shapes(sl.shape, sr.shape)
        fl, fr = flat(sl, shape), flat(sr, shape)
        n = fl.size
        v, mats, hz = np.empty(shape + (2, 10)), np.empty((3,) + shape + (2, 2)), np.empty(shape + (2,))
        bad = solid_axle(self._params, fl, fr, 1e-9 if check else np.inf, v.reshape(n, 2, 10),
                         mats.reshape(3, n, 2, 2), hz.reshape(n, 2))
        if bad >= 0:
            side, s = ("left", fl[bad]) if bad < n else ("right", fr[bad - n])
            lo, hi = self._range
            raise KinematicsError(f"{self.name}: {side} wheel travel {s * 1e3:.1f} mm is "
                                  f"outside the axle's travel range {lo * 1e3:g}.."
                                  f"{hi * 1e3:g} mm (travel_range_m)")
        return v, mats[0], mats[1], mats[2], hz[..., 0], hz

    def evaluate(self, travel_left: ArrayLike, travel_right: ArrayLike,
                 rack_m: ArrayLike = 0.0) -> AxleState:
        v, sj, bj, G, h, _hz = self._packed(travel_left, travel_right)
        corners = [CornerState(**{name: v[..., i, k] for k, name in enumerate(_FIELDS)})
                   for i in range(2)]
        return AxleState(left=corners[0], right=corners[1], spring_jacobian=sj,
                         bar_jacobian=bj, jacking_matrix=G, roll_centre_height_m=h,
                         roll_centre_lateral_m=np.zeros(h.shape),
                         roll_centre_parallel=np.zeros(h.shape, bool))

    def evaluate_channels(self, travel_left: ArrayLike, travel_right: ArrayLike) -> AxleChannels:
        """The axle packed for the solver (``evaluate``'s values, from the same packing)."""
        v, sj, bj, G, h, _hz = self._packed(travel_left, travel_right)
        return AxleChannels(values=v[..., :8], spring_jacobian=sj, bar_jacobian=bj,
                            jacking_matrix=G, roll_centre_height_m=h,
                            roll_centre_lateral_m=np.zeros(h.shape))

    def frozen_motion_ratio(self) -> SolidAxle:
        """The spring base makes the installation constant already: the same axle."""
        return self

    def describe(self) -> dict:
        d = {"type": "solid_axle", "track_m": self.t, "spring_base_m": self.b,
             "locating": self.locating, "roll_steer_deg_per_deg": self.kappa,
             "spring_ir": list(self.ir), "bar_base_m": self.bar_b, "bar_ir": self.bar_ir,
             "roll_centre_method": self.roll_centre_method}
        h, tan = self.locator(np.asarray(0.0), np.asarray(0.0))
        d["static_roll_centre_height_m"] = float(h)
        d["locating_link_slope"] = float(tan)
        if self.locating == "panhard":
            d.update(panhard_body_end_height_m=self.h_body,
                     panhard_axle_end_height_m=self.h_axle,
                     panhard_body_side=self.body_side, panhard_length_m=self.L_p)
        else:
            d.update(watts_pivot_height_m=self.h_watts, watts_pivot_on=self.watts_on)
        return d

    def spring_roll_stiffness(self, spring_rate_N_per_m: float) -> float:
        """Spring roll stiffness [N m/rad] of two springs at the spring base (body roll)."""
        half_b = 0.5 * self.b
        return spring_rate_N_per_m * (self.ir[0] ** 2 + self.ir[1] ** 2) * half_b ** 2
