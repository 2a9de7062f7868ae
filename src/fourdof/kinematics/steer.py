"""Steer through the linkage: hardpoint corners tabulated on a wheel-travel x rack-travel grid.

A steered double-wishbone axle turns each wheel through its own tie rod from one rack travel
``r`` [m] (positive = rack moved to the left, +y). Each corner's linkage is solved once on a
grid of wheel travel x rack travel (every pose in one batched solve,
:meth:`fourdof.kinematics.linkage.Linkage.solve`) and its channels are splined over the grid
(tensor-product cubic splines, not-a-knot in both directions, C2 for a Newton solver).
At a (travel, rack) pair the grid gives every kinematic channel of the corner: steer (so
Ackermann and bump steer at steer come from the geometry), camber (with the camber a steered
wheel gains from castor and kingpin inclination), contact-patch position (scrub), force line,
instant centre and the installation ratios.

The axle (:class:`SteeredAxle`) maps a **road-wheel angle** to rack travel: the road-wheel
angle is defined as the mean of the two wheels' steer change from static, at static ride
(both wheel travels zero), positive = nose left. It also gives a **steering-wheel angle** from
the rack's travel per steering-wheel revolution (key ``rack_travel_per_rev_mm``, the rack's
"c-factor"), signed like the road-wheel angle it gives.

The travel-only tables (rack = 0) stay the ones the solver uses today; the grid is built the
first time it is asked for (:meth:`SteeredAxle.prepare`), so loading a car does not pay for it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from ..errors import KinematicsError
from .base import RAW_CHANNELS, AxleChannels, CornerState, IndependentAxle, roll_centre_from_lines

_PAIR = np.array([0, 1])

#: channels of the grid: the solver's RAW_CHANNELS, then the instant centre
GRID_CHANNELS = RAW_CHANNELS + ("ic_y_m", "ic_z_m")


class GridSpline:
    """Tensor-product cubic spline of many channels over a (travel, rack) grid.

    ``values`` (n_s, n_r, m) at the nodes ``travel_m`` (n_s,) x ``rack_m`` (n_r,), both
    strictly increasing with at least 4 nodes. Evaluation outside the grid is an error
    naming the corner.
    """

    def __init__(self, travel_m: np.ndarray, rack_m: np.ndarray, values: np.ndarray,
                 name: str = "corner") -> None:
        self.s, self.r, self.name = np.asarray(travel_m, float), np.asarray(rack_m, float), name
        cs = CubicSpline(self.s, values, axis=0)  # c: (4, n_s - 1, n_r, m)
        cr = CubicSpline(self.r, cs.c, axis=2)  # c: (4_r, n_r - 1, 4_s, n_s - 1, m)
        self.c = np.ascontiguousarray(np.transpose(cr.c, (3, 1, 2, 0, 4)))  # (i, j, p_s, q_r, m)
        self.s_inner, self.r_inner = self.s[1:-1].copy(), self.r[1:-1].copy()

    def check(self, s: np.ndarray, r: np.ndarray) -> None:
        """Raise KinematicsError for a travel or rack outside the grid."""
        tol = 1e-9
        if s.size and (s.min() < self.s[0] - tol or s.max() > self.s[-1] + tol):
            bad = s[(s < self.s[0] - tol) | (s > self.s[-1] + tol)].flat[0]
            raise KinematicsError(f"{self.name}: wheel travel {bad * 1e3:.1f} mm is outside the "
                                  f"steer grid's range {self.s[0] * 1e3:g}..{self.s[-1] * 1e3:g} mm")
        if r.size and (r.min() < self.r[0] - tol or r.max() > self.r[-1] + tol):
            bad = r[(r < self.r[0] - tol) | (r > self.r[-1] + tol)].flat[0]
            raise KinematicsError(f"{self.name}: rack travel {bad * 1e3:.1f} mm is outside the "
                                  f"steer grid's range {self.r[0] * 1e3:g}..{self.r[-1] * 1e3:g} "
                                  "mm (set rack_range_mm on the axle's kinematics)")

    def locate(self, s: np.ndarray, r: np.ndarray):
        """Cell indices and local coordinates: (i, j, s - s_i, r - r_j)."""
        i = np.searchsorted(self.s_inner, s, side="right")
        j = np.searchsorted(self.r_inner, r, side="right")
        return i, j, s - self.s[i], r - self.r[j]

    def __call__(self, travel_m: ArrayLike, rack_m: ArrayLike) -> np.ndarray:
        """Channels (..., m) at wheel travel [m] and rack travel [m] (broadcast)."""
        s, r = np.broadcast_arrays(np.asarray(travel_m, float), np.asarray(rack_m, float))
        self.check(s, r)
        i, j, t, u = self.locate(s, r)
        return _horner2(self.c[i, j], t, u)


def _horner2(cc: np.ndarray, t: np.ndarray, u: np.ndarray) -> np.ndarray:
    """sum_pq cc[..., p, q, :] t^(3-p) u^(3-q): cc (..., 4, 4, m), t and u (...)."""
    uu = u[..., None, None]
    w = cc[..., 0, :]
    for k in range(1, 4):  # Horner in rack, for each travel power
        w = w * uu + cc[..., k, :]
    tt = t[..., None]
    v = w[..., 0, :]
    for k in range(1, 4):  # Horner in travel
        v = v * tt + w[..., k, :]
    return v


def rack_grid(rack_range_m: tuple[float, float], step_m: float) -> np.ndarray:
    """Rack-travel nodes [m] from ``lo < 0 < hi`` at ``step_m``, containing 0."""
    lo, hi = rack_range_m
    n_lo, n_hi = max(2, round(-lo / step_m)), max(2, round(hi / step_m))
    return np.concatenate([np.linspace(lo, 0.0, n_lo + 1)[:-1], np.linspace(0.0, hi, n_hi + 1)])


def build_corner_grid(corner, rack_m: np.ndarray, q_start: np.ndarray | None = None):
    """Solve ``corner``'s linkage on its table's travel nodes x ``rack_m`` (one batch), spline it.

    The travel nodes are the travel-only table's, so at rack 0 the grid is that table.
    ``q_start`` (poses known otherwise, checked by Newton) skips the continuation. Returns
    the :class:`GridSpline` and the solved poses q (n_s * n_r, n).
    """
    from .hardpoints import _state_from_pose

    s = np.asarray(corner.curves.travel_m, float)
    S, R = np.meshgrid(s, rack_m, indexing="ij")
    poses = corner.linkage.sweep(S, R, q_start=q_start)  # bar signed as in the corner's table
    st = _state_from_pose(poses, corner.roll_centre_method)
    cols = []
    for name in GRID_CHANNELS:
        a = np.asarray(getattr(st, name), float)
        if name in ("spring_ir", "spring_travel_m") and not corner.has_spring:
            a = np.zeros_like(a)  # replaced by the corner's own travel-only values
        if name in ("bar_ir", "bar_travel_m") and not corner.has_bar:
            a = np.zeros_like(a)
        if name in ("ic_y_m", "ic_z_m") and not np.all(np.isfinite(a)):
            a = np.zeros_like(a)  # parallel wishbones: the instant centre is at infinity
        cols.append(a)
    values = np.stack(cols, -1).reshape(s.size, rack_m.size, len(GRID_CHANNELS))
    return GridSpline(s, rack_m, values, name=corner.name), poses["q"]


def _is_mirror(left, right) -> bool:
    """Whether the right corner's hardpoints are the left's mirrored (loaded radius aside)."""
    import pickle
    from dataclasses import replace

    a = replace(left.linkage.hp.mirrored(), loaded_radius_m=0.0)
    b = replace(right.linkage.hp, loaded_radius_m=0.0)
    return pickle.dumps(a) == pickle.dumps(b)


class SteeredAxle(IndependentAxle):
    """Two hardpoint corners steered by one rack (see module docstring).

    Parameters
    ----------
    left, right : :class:`~fourdof.kinematics.hardpoints.HardpointCorner`
    static_camber_rad, static_toe_in_rad : as :class:`IndependentAxle` (shims)
    rack_range_m : (lo, hi) rack travel of the grid [m], lo < 0 < hi
    rack_step_m : grid spacing in rack travel [m]
    rack_travel_per_rev_m : rack travel per steering-wheel revolution [m] (None = not given)
    """

    steers_through_linkage = True

    def __init__(self, left, right, static_camber_rad=(None, None),
                 static_toe_in_rad=(None, None), *, rack_range_m=(-0.03, 0.03),
                 rack_step_m: float = 0.0025, rack_travel_per_rev_m: float | None = None,
                 _grids=None) -> None:
        super().__init__(left, right, static_camber_rad, static_toe_in_rad)
        self.rack_range_m = (float(rack_range_m[0]), float(rack_range_m[1]))
        self.rack_step_m = float(rack_step_m)
        self.rack_travel_per_rev_m = rack_travel_per_rev_m
        self._grids = _grids if _grids is not None else {}  # shared with the frozen copy

    # -- the grid -----------------------------------------------------------------------
    def prepare(self) -> SteeredAxle:
        """Solve both linkages on the travel x rack grid now (otherwise done on first use)."""
        if "left" not in self._grids:
            r = rack_grid(self.rack_range_m, self.rack_step_m)
            self._grids["left"], q_l = build_corner_grid(self.left, r)
            seed = None
            if np.allclose(r, -r[::-1], rtol=0, atol=1e-12) and _is_mirror(self.left, self.right):
                # mirrored hardpoints: the right side at (s, r) is the left at (s, -r) reflected
                ns = self.left.curves.travel_m.size
                q_flip = q_l.reshape(ns, r.size, -1)[:, ::-1].reshape(ns * r.size, -1)
                seed = self.left.linkage.mirrored_poses(q_flip)
            self._grids["right"], _q = build_corner_grid(self.right, r, q_start=seed)
            self._grids["map"] = self._road_wheel_map(r)
            gl, gr = self._grids["left"], self._grids["right"]
            same = (np.array_equal(gl.s, gr.s) and np.array_equal(gl.r, gr.r))
            self._grids["pair"] = np.stack([gl.c[..., :8], gr.c[..., :8]]) if same else None
        return self

    def _fix_channels(self, v: np.ndarray, s: np.ndarray, i: int, rack=None) -> np.ndarray:
        """Corner ``i``'s spring/bar channels where they are not the linkage's, and the shims.

        A frozen corner (installation ratios held at static) keeps its frozen travel tables
        plus the spring and bar travel the rack itself gives at that wheel travel (the
        steer's jacking from castor and kingpin inclination is geometry, not a ratio).
        """
        corner = (self.left, self.right)[i]
        if not corner.has_spring or not corner.has_bar or corner._frozen:
            v1 = corner.raw(s)
            steer_travel = None
            if corner._frozen and rack is not None and np.any(rack):
                g = self._grids[("left", "right")[i]]
                steer_travel = v[..., [4, 6]] - g(s, np.zeros_like(s))[..., [4, 6]]
            if not corner.has_spring or corner._frozen:
                v[..., 4:6] = v1[..., 4:6]
            if not corner.has_bar or corner._frozen:
                v[..., 6:8] = v1[..., 6:8]
            if steer_travel is not None:
                if corner.has_spring:
                    v[..., 4] += steer_travel[..., 0]
                if corner.has_bar:
                    v[..., 6] += steer_travel[..., 1]
        v[..., 0] += self._camber_shift[i]
        v[..., 1] += self._steer_shift[i]
        return v

    def _corner_values(self, i: int, travel, rack) -> np.ndarray:
        self.prepare()
        v = self._grids[("left", "right")[i]](travel, rack)
        s = np.broadcast_to(np.asarray(travel, float), v.shape[:-1])
        return self._fix_channels(v, s, i, np.broadcast_to(np.asarray(rack, float), s.shape))

    def evaluate_channels_at_rack(self, travel_left: ArrayLike, travel_right: ArrayLike,
                                  rack_m: ArrayLike) -> AxleChannels:
        """Both corners' solver channels at their travels [m] and the rack travel [m].

        The same packing as ``evaluate_channels`` (values (..., 2, 8) in ``RAW_CHANNELS``
        order, diagonal matrices); the steer channel is each wheel's whole steer angle
        (static toe, bump steer and the rack's steer), so nothing is added to it.
        """
        self.prepare()
        pair = self._grids["pair"]
        if pair is None:
            vl = self._corner_values(0, travel_left, rack_m)[..., :8]
            vr = self._corner_values(1, travel_right, rack_m)[..., :8]
            v = np.stack(np.broadcast_arrays(vl, vr), -2)
        else:  # both corners in one search and one gather
            g = self._grids["left"]
            s = np.stack(np.broadcast_arrays(np.asarray(travel_left, float),
                                             np.asarray(travel_right, float),
                                             np.asarray(rack_m, float))[:2], -1)
            r = np.broadcast_to(np.asarray(rack_m, float)[..., None], s.shape)
            g.check(s, r)  # the pair shares its nodes (checked in prepare): one check for both
            i, j, t, u = g.locate(s, r)
            v = _horner2(pair[_PAIR, i, j], t, u)
            for k in range(2):
                self._fix_channels(v[..., k, :], s[..., k], k, r[..., k])
        h, y, _par = roll_centre_from_lines(v[..., 0, 2], v[..., 0, 3], v[..., 1, 2],
                                            v[..., 1, 3])
        return AxleChannels(values=v, spring_jacobian=None, bar_jacobian=None,
                            jacking_matrix=None, roll_centre_height_m=h, roll_centre_lateral_m=y)

    def corner_state_at_rack(self, side: str, travel_m: ArrayLike, rack_m: ArrayLike) -> CornerState:
        """One corner's state (``"left"`` / ``"right"``) at travel [m] and rack [m] (grid)."""
        i = ("left", "right").index(side)
        v = self._corner_values(i, travel_m, rack_m)
        corner = (self.left, self.right)[i]
        kw = {name: v[..., k] for k, name in enumerate(RAW_CHANNELS)}
        has_ic = corner.has_ic
        return CornerState(**kw, ic_y_m=v[..., 8] if has_ic else None,
                           ic_z_m=v[..., 9] if has_ic else None)

    def evaluate(self, travel_left, travel_right, rack_m=0.0):
        """As :meth:`IndependentAxle.evaluate`; a non-zero rack travel [m] is steered (grid)."""
        if not np.any(np.asarray(rack_m, float)):
            return super().evaluate(travel_left, travel_right)
        from .base import AxleState

        sl = self.corner_state_at_rack("left", travel_left, rack_m)
        sr = self.corner_state_at_rack("right", travel_right, rack_m)
        shape = np.broadcast(sl.spring_ir, sr.spring_ir).shape
        mats = []
        for a, b in ((sl.spring_ir, sr.spring_ir), (sl.bar_ir, sr.bar_ir),
                     (sl.force_line_tan, sr.force_line_tan)):
            m = np.zeros(shape + (2, 2))
            m[..., 0, 0], m[..., 1, 1] = a, b
            mats.append(m)
        h, y, par = roll_centre_from_lines(sl.cp_y_m, sl.force_line_tan, sr.cp_y_m,
                                           sr.force_line_tan)
        return AxleState(left=sl, right=sr, spring_jacobian=mats[0], bar_jacobian=mats[1],
                         jacking_matrix=mats[2], roll_centre_height_m=h,
                         roll_centre_lateral_m=y, roll_centre_parallel=par)

    # -- road-wheel angle, rack travel, steering-wheel angle ----------------------------
    def _road_wheel_map(self, r: np.ndarray):
        gl, gr = self._grids["left"], self._grids["right"]
        dl = gl(0.0, r)[..., 1] - gl(0.0, 0.0)[..., 1]
        dr = gr(0.0, r)[..., 1] - gr(0.0, 0.0)[..., 1]
        delta = 0.5 * (dl + dr)
        d = np.diff(delta)
        if not (np.all(d > 0) or np.all(d < 0)):
            raise KinematicsError(f"{self.left.name} / {self.right.name}: the road-wheel angle "
                                  "is not monotonic in rack travel over the steer grid "
                                  f"{self.rack_range_m[0] * 1e3:g}..{self.rack_range_m[1] * 1e3:g}"
                                  " mm; reduce rack_range_mm")
        sign = 1.0 if d[0] > 0 else -1.0
        order = slice(None) if sign > 0 else slice(None, None, -1)
        f = CubicSpline(r, delta)
        # where static ride (travel 0) is a travel node of both grids, the grid's road-wheel
        # angle along the rack is exactly this 1-D spline (the same not-a-knot spline through
        # the same node values), so the inverse can iterate on it cheaply
        exact = bool(np.any(gl.s == 0.0) and np.any(gr.s == 0.0))
        return {"delta": delta, "rack": r, "sign": sign,
                "rack_of_delta": CubicSpline(delta[order], r[order]),
                "delta_of_rack": f, "slope_of_rack": f.derivative(), "exact_1d": exact,
                "range": (float(delta.min()), float(delta.max()))}

    @property
    def road_wheel_range_rad(self) -> tuple[float, float]:
        """Road-wheel angles [rad] the rack range covers (lowest, highest)."""
        self.prepare()
        return self._grids["map"]["range"]

    def rack_for_road_wheel_angle(self, delta_rad: ArrayLike) -> np.ndarray:
        """Rack travel [m] that gives the road-wheel angle [rad] (mean of both wheels' steer
        change from static at static ride), to rounding. Outside the grid's range:
        KinematicsError."""
        lo, hi = self.road_wheel_range_rad
        d = np.asarray(delta_rad, float)
        if d.size and (d.min() < lo - 1e-12 or d.max() > hi + 1e-12):
            raise KinematicsError(
                f"{self.left.name} / {self.right.name}: road-wheel angle "
                f"{math.degrees(float(d.flat[np.argmax(np.abs(d))])):.2f} deg is outside what "
                f"the rack range {self.rack_range_m[0] * 1e3:g}..{self.rack_range_m[1] * 1e3:g} "
                f"mm gives ({math.degrees(lo):.2f}..{math.degrees(hi):.2f} deg)")
        m = self._grids["map"]
        r = m["rack_of_delta"](d)  # the spline inverse, then Newton on the grid's own angle
        dd = m["slope_of_rack"]
        angle = m["delta_of_rack"] if m["exact_1d"] else self.road_wheel_angle
        # the spline inverse is within about 1e-7 rad of the angle; Newton is quadratic, so two
        # steps reach rounding on the 1-D spline (measured on every shipped car: 1e-16 rad)
        for _ in range(2 if m["exact_1d"] else 3):
            r = r - (angle(r) - d) / dd(r)
        return r

    def road_wheel_angle(self, rack_m: ArrayLike) -> np.ndarray:
        """Road-wheel angle [rad] at rack travel [m]: the mean of both wheels' steer change
        from static at static ride, from the grid."""
        self.prepare()
        gl, gr = self._grids["left"], self._grids["right"]
        r = np.asarray(rack_m, float)
        return 0.5 * (gl(0.0, r)[..., 1] - gl(0.0, 0.0)[1] + gr(0.0, r)[..., 1] - gr(0.0, 0.0)[1])

    def steering_wheel_angle(self, rack_m: ArrayLike) -> np.ndarray | None:
        """Steering-wheel angle [rad] at rack travel [m] from ``rack_travel_per_rev_m``.

        Positive where the rack gives a positive (nose-left) road-wheel angle. None when the
        car file gives no rack travel per revolution.
        """
        if self.rack_travel_per_rev_m is None:
            return None
        self.prepare()
        sign = self._grids["map"]["sign"]
        return sign * 2.0 * math.pi * np.asarray(rack_m, float) / self.rack_travel_per_rev_m

    def evaluate_channels_at_road_wheel_angle(self, travel_left: ArrayLike,
                                              travel_right: ArrayLike,
                                              delta_rad: ArrayLike) -> AxleChannels:
        """Both corners' solver channels at their travels [m] and the rack travel that gives
        the road-wheel angle ``delta_rad`` [rad] (:meth:`rack_for_road_wheel_angle`); the
        steer channel is each wheel's whole steer (see :meth:`evaluate_channels_at_rack`)."""
        return self.evaluate_channels_at_rack(travel_left, travel_right,
                                              self.rack_for_road_wheel_angle(delta_rad))

    def steer_summary(self, delta_rad: float, steering_ratio: float | None = None) -> dict:
        """Rack travel [m] and steering-wheel angle [rad] at road-wheel angle ``delta_rad``.

        The steering-wheel angle comes from the rack's travel per revolution where the car
        file gives it, else from ``steering_ratio`` x road-wheel angle, else None.
        """
        rack = float(self.rack_for_road_wheel_angle(delta_rad))
        sw = self.steering_wheel_angle(rack)
        if sw is None and steering_ratio:
            sw = steering_ratio * float(delta_rad)
        return {"rack_travel_m": rack,
                "steering_wheel_angle_rad": None if sw is None else float(sw)}

    def frozen_motion_ratio(self) -> SteeredAxle:
        return SteeredAxle(self.left.frozen_motion_ratio(), self.right.frozen_motion_ratio(),
                           self.static_camber_rad, self.static_toe_in_rad,
                           rack_range_m=self.rack_range_m, rack_step_m=self.rack_step_m,
                           rack_travel_per_rev_m=self.rack_travel_per_rev_m, _grids=self._grids)

    def describe(self) -> dict:
        d = super().describe()
        d.update(steer="through the linkage (rack travel)",
                 rack_range_mm=[1e3 * x for x in self.rack_range_m],
                 rack_travel_per_rev_mm=(None if self.rack_travel_per_rev_m is None
                                         else 1e3 * self.rack_travel_per_rev_m))
        return d
