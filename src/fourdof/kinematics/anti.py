"""Anti-geometry: anti-dive, anti-squat and anti-lift from the side view of each corner.

Pure physics of the kinematics block. The solver's longitudinal plane (a_x != 0, or
drive = "combined") takes each corner's side-view reaction line from here
(``corner_reaction_tables``: the braking and the drive line's slope against travel, chosen by
the sign of the corner's Fx), as the lateral plane takes the front-view ``force_line_tan``;
the roll block turns it into the longitudinal jacking (``fourdof.roll.longitudinal``).

Conventions (ISO 8855 vehicle frame: x forward, z up, y left; a_x > 0 accelerating; pitch
about +y, nose down positive; ``Fx`` the road's longitudinal force on a tyre, > 0 driving,
< 0 braking; wheel travel s > 0 in bump):

* **Side-view instant centre (SVIC)** of a corner: the point of the side view (x-z plane)
  about which the upright instantaneously turns relative to the body as the wheel travels.
  From the linkage's exact first-order motion (``Linkage.pose``: the contact-patch point of the
  upright moves at ``v = d(cp)/ds`` and the upright turns at ``omega = d(angle)/ds``), the
  planar velocity field ``v_x = w_y (z - z_ic)``, ``v_z = -w_y (x - x_ic)`` gives
  ``x_ic = x_cp + v_z / w_y`` and ``z_ic = z_cp - v_x / w_y`` (at infinity where
  ``|w_y|`` < 1e-9 rad/m: the upright translates in the side view). For a linkage whose
  motion is planar in the side view (pivot axes along y) this is the crossing of the two
  links' lines, the textbook construction (Milliken & Milliken, *Race Car Vehicle
  Dynamics*, 1995, ch. 17, "anti" features; Dixon, *Suspension Geometry and
  Computation*, 2009, ch. 6).
* **Reaction lines.** With the brake on the upright (outboard brakes), or a live axle's drive
  torque reacted by the axle housing, the tyre force acts on the upright at the contact patch:
  its line is **contact patch -> SVIC**, slope ``tan_contact_patch = dz/dx = -v_x / v_z``
  (the virtual-work form, finite even where the SVIC is at infinity). With the torque
  reacted by the chassis (inboard brakes, or drive through a halfshaft from a chassis-
  mounted differential) only the force reaches the upright, at the hub: its line is
  **wheel centre -> SVIC**, slope ``tan_wheel_centre = -v_wc,x / v_wc,z``.
* **Longitudinal jacking.** A longitudinal tyre force ``Fx`` on a corner whose reaction
  line has slope ``tan`` puts ``dFz = Fx * tan`` vertically into the body through the links
  (positive = lifts the body at that corner), bypassing the spring, as ``force_line_tan``
  does for a lateral force (``pitch_jacking_force_N``). A front SVIC behind and above the
  contact patch gives tan < 0: braking (Fx < 0) lifts the front (anti-dive), drive (Fx > 0)
  pulls it down (anti-lift). A rear SVIC ahead and above gives tan > 0: drive lifts the
  rear (anti-squat), braking pulls it down (anti-lift).
* **Percentages** (Milliken ch. 17): the share of the axle's longitudinal load transfer
  ``m a_x h / L`` carried by the links when the axle carries the share ``f`` of the total
  longitudinal force, ``anti % = 100 * f * (-tan) * L / h`` at the front and
  ``100 * f * tan * L / h`` at the rear (``percent_from_tan``). ``f`` is the brake share of
  the axle under braking and its drive share under drive; ``L`` the wheelbase, ``h`` the
  whole car's CG height. 100 % anti-dive: the front does not dive under braking.

``linear``, ``table`` and ``solid_axle`` axles have no side-view linkage here: the vehicle
file may give their anti percentages (``AntiSpec``); ``tan_from_percent`` turns them into
the equivalent line slopes at a given share, wheelbase and CG height.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .base import AntiSpec, AxleKinematics, IndependentAxle
from .linkage import Linkage, _matvec

#: the upright's side-view turning rate [rad/m] below which the SVIC is at infinity
PARALLEL_PITCH_RATE_RAD_PER_M = 1e-9

_SIGN = {"front": -1.0, "rear": 1.0}
#: the names of the two cases at each axle: (braking, drive)
CASE_NAMES = {"front": ("anti_dive", "anti_lift"), "rear": ("anti_lift", "anti_squat")}


@dataclass(frozen=True)
class SideView:
    """A corner's side view at wheel travels ``travel_m`` (arrays over the travels).

    svic_x_m, svic_z_m : side-view instant centre [m] (``inf`` where the upright translates)
    tan_contact_patch : dz/dx of the contact patch -> SVIC line [-] (reaction on the upright)
    tan_wheel_centre : dz/dx of the wheel centre -> SVIC line [-] (reaction on the chassis)
    pitch_rate_rad_per_m : the upright's side-view turning rate per wheel travel [rad/m]
    contact_patch_x_m, wheel_centre_x_m, wheel_centre_z_m : where the lines start [m]
    """

    travel_m: np.ndarray
    svic_x_m: np.ndarray
    svic_z_m: np.ndarray
    tan_contact_patch: np.ndarray
    tan_wheel_centre: np.ndarray
    pitch_rate_rad_per_m: np.ndarray
    contact_patch_x_m: np.ndarray
    wheel_centre_x_m: np.ndarray
    wheel_centre_z_m: np.ndarray

    def tan(self, reaction_on_chassis: bool) -> np.ndarray:
        """The reaction line's slope: wheel centre line if on the chassis, else contact patch."""
        return self.tan_wheel_centre if reaction_on_chassis else self.tan_contact_patch


def side_view_from_poses(link: Linkage, poses: dict) -> SideView:
    """The side view at solved poses (``Linkage.sweep`` output)."""
    q, dq = poses["q"], poses["dq_ds"]
    v = poses["cp_velocity"]
    cp = poses["cp"]
    wc, dwc = link.wc(q)
    vw = _matvec(dwc, dq)
    wy = poses["omega"][:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        ok = np.abs(wy) > PARALLEL_PITCH_RATE_RAD_PER_M
        w = np.where(ok, wy, 1.0)
        x_ic = np.where(ok, cp[:, 0] + v[:, 2] / w, np.inf)
        z_ic = np.where(ok, cp[:, 2] - v[:, 0] / w, np.inf)
        tan_cp = -v[:, 0] / v[:, 2]
        tan_wc = -vw[:, 0] / vw[:, 2]
    return SideView(travel_m=np.asarray(poses["travel_m"], float), svic_x_m=x_ic, svic_z_m=z_ic,
                    tan_contact_patch=tan_cp, tan_wheel_centre=tan_wc, pitch_rate_rad_per_m=wy,
                    contact_patch_x_m=cp[:, 0], wheel_centre_x_m=wc[:, 0],
                    wheel_centre_z_m=wc[:, 2])


def side_view(corner, travel_m: ArrayLike = 0.0) -> SideView | None:
    """A hardpoint corner's side view at wheel travel [m] (1-D), from its linkage (exact).

    None for a corner without a side-view linkage (linear, table): its axle's anti
    percentages (``AxleKinematics.anti``) stand in for it.
    """
    if not isinstance(getattr(corner, "linkage", None), Linkage):
        return None
    return corner.side_view(travel_m)


def pitch_jacking_force_N(fx_N: ArrayLike, tan: ArrayLike) -> np.ndarray:
    """Vertical force the links put into the body at a corner [N] (+ lifts the body):
    ``Fx * tan`` for a longitudinal tyre force ``Fx`` [N] (ISO, + driving) on a reaction
    line of slope ``tan`` = dz/dx [-]."""
    return np.asarray(fx_N, float) * np.asarray(tan, float)


def percent_from_tan(tan: ArrayLike, axle: str, share: float, wheelbase_m: float,
                     cg_height_m: float) -> np.ndarray:
    """Anti percentage of an axle whose reaction line has slope ``tan`` and which carries the
    share ``share`` [-] of the car's longitudinal force (module docstring)."""
    return 100.0 * share * _SIGN[axle] * np.asarray(tan, float) * wheelbase_m / cg_height_m


def tan_from_percent(percent: float, axle: str, share: float, wheelbase_m: float,
                     cg_height_m: float) -> float:
    """The reaction-line slope [-] equivalent to an anti percentage at ``share`` (the inverse
    of ``percent_from_tan``); NaN where the share is 0 (no force: the percentage says
    nothing about the line), unless the percentage is 0 too."""
    if share == 0.0:
        return 0.0 if percent == 0.0 else float("nan")
    return float(percent) / (100.0 * share * _SIGN[axle]) * cg_height_m / wheelbase_m


@dataclass(frozen=True)
class AxleAnti:
    """An axle's anti-geometry at wheel travels (both wheels at the same travel).

    ``braking_tan`` / ``drive_tan`` (the mean of the two corners' reaction-line slopes [-])
    and the percentages ``braking_percent`` / ``drive_percent`` at the shares given
    (``case_names``: what the two are called at this axle). ``source``: "hardpoints",
    "percent" (the vehicle file's keys) or "none" (no side-view data: 0 %).
    ``corners``: each hardpoint corner's ``SideView`` (left, right), else None.
    """

    axle: str
    source: str
    travel_m: np.ndarray
    brakes_inboard: bool
    brake_share: float
    drive_share: float
    braking_tan: np.ndarray
    drive_tan: np.ndarray
    braking_percent: np.ndarray
    drive_percent: np.ndarray
    case_names: tuple[str, str]
    corners: tuple[SideView, SideView] | None = None


def anti_geometry(axle_kin: AxleKinematics, axle: str, travel_m: ArrayLike = 0.0, *,
                  wheelbase_m: float, cg_height_m: float, brake_front_share: float,
                  drive_front_share: float, brakes_inboard: bool | None = None) -> AxleAnti:
    """Anti-dive / anti-squat / anti-lift of one axle at wheel travels [m] (both wheels).

    ``brake_front_share`` and ``drive_front_share`` [-] are the front axle's shares of the
    total braking and drive force (the rear takes the rest). A hardpoint axle's lines come
    from its linkage (braking: contact-patch line, or the wheel-centre line with
    ``brakes_inboard``; drive: the wheel-centre line, a halfshaft's reaction on the chassis);
    any other axle's from the vehicle file's percentages (``axle_kin.anti``), converted to
    slopes at the given shares. ``brakes_inboard`` None: the axle's own setting.
    """
    if axle not in _SIGN:
        raise ValueError(f"axle must be 'front' or 'rear', got {axle!r}")
    for name, f in (("brake_front_share", brake_front_share),
                    ("drive_front_share", drive_front_share)):
        if not 0.0 <= f <= 1.0:
            raise ValueError(f"{name} must be in [0, 1], got {f!r}")
    if not (wheelbase_m > 0 and cg_height_m > 0):
        raise ValueError("wheelbase_m and cg_height_m must be positive")
    spec: AntiSpec = getattr(axle_kin, "anti", AntiSpec())
    inboard = spec.brakes_inboard if brakes_inboard is None else bool(brakes_inboard)
    fb = brake_front_share if axle == "front" else 1.0 - brake_front_share
    fd = drive_front_share if axle == "front" else 1.0 - drive_front_share
    s = np.atleast_1d(np.asarray(travel_m, float))
    geo = (isinstance(axle_kin, IndependentAxle)
           and isinstance(getattr(axle_kin.left, "linkage", None), Linkage)
           and isinstance(getattr(axle_kin.right, "linkage", None), Linkage))
    corners = None
    if geo:
        corners = (side_view(axle_kin.left, s), side_view(axle_kin.right, s))
        tb = 0.5 * (corners[0].tan(inboard) + corners[1].tan(inboard))
        td = 0.5 * (corners[0].tan_wheel_centre + corners[1].tan_wheel_centre)
        source = "hardpoints"
    else:
        pb, pd = spec.braking_percent, spec.drive_percent
        source = "percent" if (pb is not None or pd is not None) else "none"
        args = (axle, wheelbase_m, cg_height_m)
        tb = np.full(s.shape, tan_from_percent(pb or 0.0, args[0], fb, *args[1:]))
        td = np.full(s.shape, tan_from_percent(pd or 0.0, args[0], fd, *args[1:]))
    return AxleAnti(axle=axle, source=source, travel_m=s, brakes_inboard=inboard,
                    brake_share=fb, drive_share=fd, braking_tan=tb, drive_tan=td,
                    braking_percent=percent_from_tan(tb, axle, fb, wheelbase_m, cg_height_m),
                    drive_percent=percent_from_tan(td, axle, fd, wheelbase_m, cg_height_m),
                    case_names=CASE_NAMES[axle], corners=corners)


#: wheel travels [m] over which ``corner_reaction_tables`` tabulates a hardpoint corner's lines
REACTION_TABLE_TRAVEL_M = np.linspace(-0.08, 0.08, 33)


@dataclass(frozen=True)
class CornerReactionTables:
    """Each corner's side-view reaction-line slopes [-] against its wheel travel [m], for the
    solve (``reaction_tan``): ``travel_m`` (n,), ``braking_tan`` and ``drive_tan`` (2, n)
    (left, right) of one axle, from its hardpoints (moving with travel) or its percentages
    (constant)."""

    travel_m: np.ndarray
    braking_tan: np.ndarray
    drive_tan: np.ndarray
    source: str

    def reaction_tan(self, travel_left_m, travel_right_m, fx_left_N, fx_right_N):
        """(left, right) slopes [-] at the wheels' travels [m] (held at the table's ends
        beyond it): the braking line where a wheel's force is negative, else the drive line."""
        out = []
        for j, (s, fx) in enumerate(((travel_left_m, fx_left_N), (travel_right_m, fx_right_N))):
            tb = np.interp(s, self.travel_m, self.braking_tan[j])
            td = np.interp(s, self.travel_m, self.drive_tan[j])
            out.append(np.where(np.asarray(fx) < 0.0, tb, td))
        return out[0], out[1]


def corner_reaction_tables(axle_kin: AxleKinematics, axle: str, *, wheelbase_m: float,
                           cg_height_m: float, brake_front_share: float,
                           drive_front_share: float) -> CornerReactionTables:
    """One axle's ``CornerReactionTables`` (``anti_geometry`` on ``REACTION_TABLE_TRAVEL_M``
    within the axle's travel range; a percentage axle whose share of a case is 0 takes a
    level line for it: no force, no jacking)."""
    lo, hi = getattr(axle_kin, "travel_range_m", (-np.inf, np.inf))
    s = REACTION_TABLE_TRAVEL_M
    s = np.unique(np.clip(s, max(lo, s[0]), min(hi, s[-1])))
    a = anti_geometry(axle_kin, axle, s, wheelbase_m=wheelbase_m, cg_height_m=cg_height_m,
                      brake_front_share=brake_front_share, drive_front_share=drive_front_share)
    if a.corners is not None:
        tb = np.stack([c.tan(a.brakes_inboard) for c in a.corners])
        td = np.stack([c.tan_wheel_centre for c in a.corners])
    else:
        tb = np.repeat(np.nan_to_num(a.braking_tan, nan=0.0)[None], 2, 0)
        td = np.repeat(np.nan_to_num(a.drive_tan, nan=0.0)[None], 2, 0)
    if not (np.all(np.isfinite(tb)) and np.all(np.isfinite(td))):
        raise ValueError(f"the {axle} axle's side-view reaction lines are not finite over its "
                         "travel (a link vertical in the side view?)")
    return CornerReactionTables(s, tb, td, a.source)
