"""Double-wishbone corner from hardpoints: a constraint solve, once, into smooth tables.

Geometry (vehicle frame, ISO 8855: x forward from the front axle, y left, z
up from the ground, metres): the lower and upper wishbones (two inner points
each and an outer ball joint), the tie rod (inner point on the rack, outer
point on the upright), the wheel centre and the loaded radius. Actuation:
an outboard spring (pickup on the lower or upper wishbone or the upright to a
chassis point) or a pushrod/pullrod from a wishbone or upright pickup to a
rocker (bell-crank) turning about a fixed axis, with the spring between the
rocker and the chassis. An anti-roll bar is driven by a drop link from a
pickup on a wishbone, the upright or the rocker; its travel is the change of
the drop link's length (the pickup's displacement along the link), signed so
that it is positive in bump at static.

The unknowns are the three upright ball joints (lower outer, upper outer,
tie-rod outer; 9 coordinates) and, with a rocker, its rotation angle. The
constraints hold every link length (2 per wishbone, the tie rod, the three
sides of the upright triangle, the pushrod) and drive the wheel centre's
height to ``z0 + s``. They are quadratic, with an analytic Jacobian; each
travel step is a Newton solve warm-started from the last. Derivatives
(installation ratios, camber gain, bump steer, contact-patch velocity) come
from the linearised constraints, ``J dq/ds = -dc/ds``, not from differences.

Rack travel moves the tie-rod inner point along +y (positive = rack to the
left). Tables are generated at rack = 0; :meth:`Linkage.corner_at` solves the
linkage at any (travel, rack) for steer sweeps.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import KinematicsError
from .base import CornerState
from .table import CornerCurves, TableCorner

MEMBERS = ("lower", "upper", "upright", "rocker")


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _mirror(p: np.ndarray | None) -> np.ndarray | None:
    return None if p is None else np.asarray(p, float) * np.array([1.0, -1.0, 1.0])


@dataclass(frozen=True)
class Attachment:
    """A link from a pickup on a moving member to another point.

    on : "lower" | "upper" | "upright" | "rocker"
    pickup : the pickup point on the member [m] (None on the rocker: the rocker's own pickup)
    other : the link's other end [m] (chassis point for a spring, bar-arm end for a drop link;
            for a pushrod, unused: the rocker's pushrod pickup)
    """

    on: str
    pickup: np.ndarray | None
    other: np.ndarray | None

    def mirrored(self) -> Attachment:
        return Attachment(self.on, _mirror(self.pickup), _mirror(self.other))


@dataclass(frozen=True)
class Rocker:
    """A bell-crank turning about a body-fixed axis (point + direction), pickups in metres."""

    pivot: np.ndarray
    axis: np.ndarray
    pushrod_pickup: np.ndarray
    spring_pickup: np.ndarray | None = None
    bar_pickup: np.ndarray | None = None

    def mirrored(self) -> Rocker:
        return Rocker(_mirror(self.pivot), _mirror(self.axis), _mirror(self.pushrod_pickup),
                      _mirror(self.spring_pickup), _mirror(self.bar_pickup))


@dataclass(frozen=True)
class Hardpoints:
    """One corner's hardpoints [m] in the vehicle frame and its actuation."""

    lower_front_inner: np.ndarray
    lower_rear_inner: np.ndarray
    lower_outer: np.ndarray
    upper_front_inner: np.ndarray
    upper_rear_inner: np.ndarray
    upper_outer: np.ndarray
    tie_rod_inner: np.ndarray
    tie_rod_outer: np.ndarray
    wheel_centre: np.ndarray
    loaded_radius_m: float
    design_camber_rad: float = 0.0
    design_toe_in_rad: float = 0.0
    spring: Attachment | None = None
    pushrod: Attachment | None = None
    rocker: Rocker | None = None
    bar: Attachment | None = None
    extra: dict = field(default_factory=dict)

    POINTS = ("lower_front_inner", "lower_rear_inner", "lower_outer", "upper_front_inner",
              "upper_rear_inner", "upper_outer", "tie_rod_inner", "tie_rod_outer", "wheel_centre")

    @property
    def side(self) -> float:
        return float(np.sign(self.wheel_centre[1]))

    def mirrored(self) -> Hardpoints:
        """The other side's hardpoints by reflection y -> -y (only when the user asks for it)."""
        kw = {p: _mirror(getattr(self, p)) for p in self.POINTS}
        return replace(self, **kw,
                       spring=self.spring.mirrored() if self.spring else None,
                       pushrod=self.pushrod.mirrored() if self.pushrod else None,
                       rocker=self.rocker.mirrored() if self.rocker else None,
                       bar=self.bar.mirrored() if self.bar else None)


class _Point:
    """A point fixed in a moving member: position and d(position)/dq (3 x n)."""

    def __init__(self, link: Linkage, member: str, p0: np.ndarray, q0: np.ndarray,
                 direction: bool = False) -> None:
        self.link, self.member, self.direction = link, member, direction
        p0 = np.asarray(p0, float)
        if member == "upright":
            lo, e1, e2, n = link._upright_frame(q0)
            ref = np.zeros(3) if direction else lo
            self.coef = np.linalg.solve(np.column_stack([e1, e2, n]), p0 - ref)
        elif member in ("lower", "upper"):
            fi, f, g, m = link._wishbone_frame(q0, member)
            self.coef = np.linalg.solve(np.column_stack([f, g, m]), p0 - fi)
        elif member == "rocker":
            if link.rocker is None:
                raise KinematicsError(f"{link.name}: a pickup is on the rocker but there is none")
            self.r0 = p0 - link.rocker.pivot
        else:
            raise ValueError(member)

    def __call__(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        link = self.link
        dp = np.zeros((3, link.n))
        if self.member == "upright":
            lo, e1, e2, n = link._upright_frame(q)
            a, b, c = self.coef
            p = (np.zeros(3) if self.direction else lo) + a * e1 + b * e2 + c * n
            s1, s2 = _skew(e1), _skew(e2)
            eye = np.eye(3)
            dp[:, 0:3] = (0.0 if self.direction else 1.0) * eye - (a + b) * eye + c * (s2 - s1)
            dp[:, 3:6] = a * eye - c * s2
            dp[:, 6:9] = b * eye + c * s1
            return p, dp
        if self.member in ("lower", "upper"):
            fi, f, g, m = link._wishbone_frame(q, self.member)
            a, b, c = self.coef
            p = fi + a * f + b * g + c * m
            j = 0 if self.member == "lower" else 3
            dp[:, j:j + 3] = b * np.eye(3) + c * _skew(f)
            return p, dp
        k = link.rocker.axis
        th = q[9]
        v = self.r0
        rv = v * np.cos(th) + np.cross(k, v) * np.sin(th) + k * (k @ v) * (1 - np.cos(th))
        dp[:, 9] = np.cross(k, rv)
        return link.rocker.pivot + rv, dp


class Linkage:
    """The constraint problem of one double-wishbone corner (see module docstring)."""

    def __init__(self, hp: Hardpoints, *, name: str = "corner") -> None:
        self.hp, self.name = hp, name
        self.side = hp.side
        if self.side == 0:
            raise KinematicsError(f"{name}: wheel centre is on the centreline (y = 0)")
        P = {p: np.asarray(getattr(hp, p), float) for p in Hardpoints.POINTS}
        self.P = P
        self.rocker = hp.rocker
        if hp.rocker is not None:
            ax = np.asarray(hp.rocker.axis, float)
            if np.linalg.norm(ax) == 0:
                raise KinematicsError(f"{name}: rocker axis direction is zero")
            self.rocker = replace(hp.rocker, axis=ax / np.linalg.norm(ax),
                                  pivot=np.asarray(hp.rocker.pivot, float))
        if (hp.pushrod is None) != (hp.rocker is None):
            raise KinematicsError(f"{name}: a pushrod needs a rocker and a rocker needs a pushrod")
        self.n = 10 if self.rocker is not None else 9
        q0 = np.zeros(self.n)
        q0[0:3], q0[3:6], q0[6:9] = P["lower_outer"], P["upper_outer"], P["tie_rod_outer"]
        self.q0 = q0
        _lo, e1, e2, n = self._upright_frame(q0)
        if np.linalg.norm(n) < 1e-6 * max(np.linalg.norm(e1), 1e-3) ** 2:
            raise KinematicsError(f"{name}: lower outer, upper outer and tie-rod outer points "
                                  "are collinear; the upright is undefined")
        for mem in ("lower", "upper"):
            _, _f, _g, m = self._wishbone_frame(q0, mem)
            if np.linalg.norm(m) < 1e-9:
                raise KinematicsError(f"{name}: the {mem} wishbone's three points are collinear")
        self.wc = _Point(self, "upright", P["wheel_centre"], q0)
        c, t = hp.design_camber_rad, hp.design_toe_in_rad
        axis0 = np.array([np.cos(c) * np.sin(t), self.side * np.cos(c) * np.cos(t), -np.sin(c)])
        self.spin = _Point(self, "upright", axis0, q0, direction=True)
        self.R = float(hp.loaded_radius_m)
        self.L = {
            "lfi": np.linalg.norm(P["lower_outer"] - P["lower_front_inner"]),
            "lri": np.linalg.norm(P["lower_outer"] - P["lower_rear_inner"]),
            "ufi": np.linalg.norm(P["upper_outer"] - P["upper_front_inner"]),
            "uri": np.linalg.norm(P["upper_outer"] - P["upper_rear_inner"]),
            "tr": np.linalg.norm(P["tie_rod_outer"] - P["tie_rod_inner"]),
            "lu": np.linalg.norm(e1), "lt": np.linalg.norm(e2),
            "ut": np.linalg.norm(P["upper_outer"] - P["tie_rod_outer"]),
        }
        self.pushrod_pick = None
        if self.rocker is not None:
            pr = hp.pushrod
            self.pushrod_pick = self._member_point(pr.on, pr.pickup, "pushrod")
            self.rocker_pr = _Point(self, "rocker", self.rocker.pushrod_pickup, q0)
            self.L["pr"] = np.linalg.norm(self.pushrod_pick(q0)[0] - self.rocker_pr(q0)[0])
        self.spring = self._link(hp.spring, "spring")
        self.bar = self._link(hp.bar, "bar")
        self.z0 = float(P["wheel_centre"][2])
        self.bar_sign = 1.0

    # -- frames -----------------------------------------------------------------------
    def _upright_frame(self, q):
        lo, uo, tro = q[0:3], q[3:6], q[6:9]
        e1, e2 = uo - lo, tro - lo
        return lo, e1, e2, np.cross(e1, e2)

    def _wishbone_frame(self, q, member):
        if member == "lower":
            fi, ri, o = self.P["lower_front_inner"], self.P["lower_rear_inner"], q[0:3]
        else:
            fi, ri, o = self.P["upper_front_inner"], self.P["upper_rear_inner"], q[3:6]
        f, g = ri - fi, o - fi
        return fi, f, g, np.cross(f, g)

    def _member_point(self, on: str, pickup, what: str) -> _Point:
        if on not in MEMBERS:
            raise KinematicsError(f"{self.name}: {what} is on '{on}', expected one of "
                                  f"{', '.join(MEMBERS)}")
        if on == "rocker":
            if self.rocker is None:
                raise KinematicsError(f"{self.name}: {what} is on the rocker but there is none")
            pickup = {"spring": self.rocker.spring_pickup, "bar": self.rocker.bar_pickup}.get(what)
            if pickup is None:
                raise KinematicsError(f"{self.name}: {what} is on the rocker but the rocker has "
                                      f"no {what}_pickup")
        if pickup is None:
            raise KinematicsError(f"{self.name}: {what} needs a pickup point")
        return _Point(self, on, pickup, self.q0)

    def _link(self, att: Attachment | None, what: str):
        if att is None:
            return None
        pt = self._member_point(att.on, att.pickup, what)
        other = np.asarray(att.other, float)
        L0 = float(np.linalg.norm(pt(self.q0)[0] - other))
        if L0 < 1e-6:
            raise KinematicsError(f"{self.name}: {what} has zero length")
        return pt, other, L0

    # -- constraints --------------------------------------------------------------------
    def residual(self, q, s, rack):
        """Constraint values c (n,), Jacobian dc/dq (n, n), dc/ds and dc/drack (n,)."""
        P, L = self.P, self.L
        n = self.n
        c = np.zeros(n)
        J = np.zeros((n, n))
        dcs = np.zeros(n)
        dcr = np.zeros(n)
        lo, uo, tro = q[0:3], q[3:6], q[6:9]
        tri = P["tie_rod_inner"] + np.array([0.0, rack, 0.0])
        rows = [(lo, P["lower_front_inner"], 0, L["lfi"]), (lo, P["lower_rear_inner"], 0, L["lri"]),
                (uo, P["upper_front_inner"], 3, L["ufi"]), (uo, P["upper_rear_inner"], 3, L["uri"]),
                (tro, tri, 6, L["tr"])]
        for i, (a, b, j, ln) in enumerate(rows):
            d = a - b
            c[i] = 0.5 * (d @ d - ln * ln)
            J[i, j:j + 3] = d
        dcr[4] = -(tro - tri)[1]
        for i, (ja, jb, ln) in enumerate(((0, 3, L["lu"]), (0, 6, L["lt"]), (3, 6, L["ut"]))):
            d = q[ja:ja + 3] - q[jb:jb + 3]
            c[5 + i] = 0.5 * (d @ d - ln * ln)
            J[5 + i, ja:ja + 3] = d
            J[5 + i, jb:jb + 3] = -d
        wc, dwc = self.wc(q)
        c[8] = wc[2] - self.z0 - s
        J[8] = dwc[2]
        dcs[8] = -1.0
        if self.rocker is not None:
            a, da = self.pushrod_pick(q)
            b, db = self.rocker_pr(q)
            d = a - b
            c[9] = 0.5 * (d @ d - L["pr"] ** 2)
            J[9] = d @ (da - db)
        return c, J, dcs, dcr

    def solve(self, s: float, rack: float, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Newton solve from the guess ``q``; returns (q, Jacobian). Raises KinematicsError."""
        q = q.copy()
        for _ in range(30):
            c, J, _, _ = self.residual(q, s, rack)
            try:
                dq = np.linalg.solve(J, -c)
            except np.linalg.LinAlgError:
                raise self._fail(s, rack, "the constraint Jacobian is singular (toggle point "
                                 "or locked linkage)") from None
            q += dq
            if not np.all(np.isfinite(q)) or np.max(np.abs(dq)) > 0.5:
                raise self._fail(s, rack, "the linkage cannot assemble (Newton step diverged)")
            if np.max(np.abs(dq)) < 1e-13:
                break
        c, J, _, _ = self.residual(q, s, rack)
        if np.max(np.abs(c)) > 1e-12:
            raise self._fail(s, rack, f"the linkage cannot assemble (residual {np.max(np.abs(c)):.2e}"
                             " m^2)")
        cond = np.linalg.cond(J)
        if not np.isfinite(cond) or cond > 1e9:
            raise self._fail(s, rack, f"the constraint Jacobian is near-singular (condition "
                             f"{cond:.1e}): a toggle point or locked linkage")
        return q, J

    def _fail(self, s, rack, why) -> KinematicsError:
        extra = f", rack {rack * 1e3:.1f} mm" if rack else ""
        return KinematicsError(f"{self.name}: at wheel travel {s * 1e3:.1f} mm{extra}: {why}")

    def march(self, targets: np.ndarray, *, rack: float = 0.0, max_step: float = 0.002):
        """Solve at each travel of ``targets`` (sorted, containing 0), warm-started outward."""
        targets = np.asarray(targets, float)
        qs: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        i0 = int(np.argmin(np.abs(targets)))
        for order in (range(i0, targets.size), range(i0, -1, -1)):
            q, s_prev = self.q0.copy(), 0.0
            if rack:
                q = self._continue(q, 0.0, 0.0, 0.0, rack, max_step)
            for i in order:
                q = self._continue(q, s_prev, targets[i], rack, rack, max_step)
                s_prev = targets[i]
                qs[i] = self.solve(targets[i], rack, q)
        return [qs[i] for i in range(targets.size)]

    def _continue(self, q, s_a, s_b, r_a, r_b, max_step):
        n = max(1, int(np.ceil(max(abs(s_b - s_a), abs(r_b - r_a)) / max_step)))
        for k in range(1, n + 1):
            f = k / n
            q, _ = self.solve(s_a + f * (s_b - s_a), r_a + f * (r_b - r_a), q)
        return q

    # -- outputs ------------------------------------------------------------------------
    def pose(self, q: np.ndarray, s: float, rack: float = 0.0, J: np.ndarray | None = None) -> dict:
        """Every corner quantity at a solved pose, with derivatives from the linearisation."""
        _c, J_, dcs, dcr = self.residual(q, s, rack)
        J = J_ if J is None else J
        dq_ds = np.linalg.solve(J, -dcs)
        dq_dr = np.linalg.solve(J, -dcr)
        side = self.side
        wc, _ = self.wc(q)
        D, dD = self.spin(q)
        nd = np.linalg.norm(D)
        a = D / nd
        da_ds = (dD @ dq_ds - a * (a @ (dD @ dq_ds))) / nd
        da_dr = (dD @ dq_dr - a * (a @ (dD @ dq_dr))) / nd
        camber = -np.arcsin(a[2])
        dcamber = -da_ds[2] / np.sqrt(1 - a[2] ** 2)
        steer = np.arctan2(-side * a[0], side * a[1])

        def dsteer(da):
            x, y = -side * a[0], side * a[1]
            return (y * (-side * da[0]) - x * (side * da[1])) / (x * x + y * y)

        ez = np.array([0.0, 0.0, 1.0])
        up = ez - a[2] * a
        down = -up / np.linalg.norm(up)
        cp = wc + self.R * down
        cp_pt = _Point(self, "upright", cp, q)
        _, dcp = cp_pt(q)
        v = dcp @ dq_ds
        _lo, e1, e2, _n = self._upright_frame(q)
        de1 = (dq_ds[3:6] - dq_ds[0:3])
        de2 = (dq_ds[6:9] - dq_ds[0:3])
        A = np.vstack([-_skew(e1), -_skew(e2)])
        omega = np.linalg.lstsq(A, np.concatenate([de1, de2]), rcond=None)[0]
        tan_vel = -v[1] / v[2]
        if abs(omega[0]) > 1e-9:
            ic_vel = (cp[1] - v[2] / omega[0], cp[2] + v[1] / omega[0])
        else:
            ic_vel = (np.inf, np.inf)
        tan_wp, ic_wp = self._wishbone_planes(q, wc, cp)
        out = {"travel_m": s, "rack_m": rack, "q": q, "wheel_centre": wc, "spin_axis": a,
               "camber_rad": camber, "camber_gain_rad_per_m": dcamber, "steer_rad": steer,
               "bump_steer_rad_per_m": dsteer(da_ds), "steer_per_rack": dsteer(da_dr),
               "cp": cp, "cp_velocity": v, "omega": omega,
               "force_line_tan_velocity": tan_vel, "ic_velocity": ic_vel,
               "force_line_tan_wishbone_planes": tan_wp, "ic_wishbone_planes": ic_wp,
               "spring_travel_m": 0.0, "spring_ir": np.nan, "bar_travel_m": 0.0,
               "bar_ir": np.nan, "dq_ds": dq_ds}
        for kind, lk in (("spring", self.spring), ("bar", self.bar)):
            if lk is None:
                continue
            pt, other, L0 = lk
            p, dp = pt(q)
            d = p - other
            ln = np.linalg.norm(d)
            sign = self.bar_sign if kind == "bar" else 1.0
            out[f"{kind}_travel_m"] = sign * (L0 - ln)
            out[f"{kind}_ir"] = sign * (-(d / ln) @ (dp @ dq_ds))
        return out

    def _wishbone_planes(self, q, wc, cp):
        """IC where the two wishbone planes meet the wheel's transverse plane x = x_wc."""
        rows, rhs = [], []
        for mem in ("lower", "upper"):
            fi, _f, _g, m = self._wishbone_frame(q, mem)
            m = m / np.linalg.norm(m)
            rows.append(m)
            rhs.append(m @ fi)
        rows.append(np.array([1.0, 0.0, 0.0]))
        rhs.append(wc[0])
        M = np.array(rows)
        # parallel when the planes' traces in x = const have the same slope
        t_l, t_u = (np.array([-r[2], r[1]]) for r in rows[:2])  # trace directions (y, z)
        cross = t_l[0] * t_u[1] - t_l[1] * t_u[0]
        if abs(cross) < 1e-9 * np.linalg.norm(t_l) * np.linalg.norm(t_u):
            tan = 0.5 * (-rows[0][1] / rows[0][2] - rows[1][1] / rows[1][2])
            return tan, (np.inf, np.inf)
        ic = np.linalg.solve(M, np.array(rhs))
        return (ic[2] - cp[2]) / (ic[1] - cp[1]), (ic[1], ic[2])

    def static_alignment(self) -> dict:
        """Kingpin inclination, caster, scrub radius, mechanical trail, camber, toe at static."""
        q, _ = self.solve(0.0, 0.0, self.q0)
        p = self.pose(q, 0.0)
        k = q[3:6] - q[0:3]
        k = k / np.linalg.norm(k)
        side = self.side
        kpi = np.degrees(np.arctan2(-side * k[1], k[2]))
        caster = np.degrees(np.arctan2(-k[0], k[2]))
        cp = p["cp"]
        g = q[0:3] + k * (cp[2] - q[2]) / k[2]
        return {"kingpin_inclination_deg": float(kpi), "caster_deg": float(caster),
                "scrub_radius_m": float(side * (cp[1] - g[1])),
                "mechanical_trail_m": float(g[0] - cp[0]),
                "camber_deg": float(np.degrees(p["camber_rad"])),
                "toe_deg": float(np.degrees(-side * p["steer_rad"])),
                "contact_patch_m": [float(x) for x in cp],
                "kingpin_ground_intercept_m": [float(x) for x in g],
                "spring_ir": float(p["spring_ir"]), "bar_ir": float(p["bar_ir"])}

    def sweep(self, travels: np.ndarray, *, rack: float = 0.0) -> list[dict]:
        """Poses at each travel [m] (sorted, containing 0)."""
        sol = self.march(travels, rack=rack)
        return [self.pose(q, float(s), rack, J) for s, (q, J) in zip(travels, sol)]

    def corner_at(self, travel_m: float, rack_m: float = 0.0,
                  method: str = "velocity") -> CornerState:
        """The corner solved at (travel, rack) directly (slow: for steer sweeps, not the solver)."""
        sol = self.march(np.array([0.0, float(travel_m)]) if travel_m else np.array([0.0]),
                         rack=float(rack_m))
        q, J = sol[-1]
        p = self.pose(q, float(travel_m), float(rack_m), J)
        return _state_from_pose(p, method)


def _state_from_pose(p: dict, method: str) -> CornerState:
    ic = p["ic_velocity"] if method == "velocity" else p["ic_wishbone_planes"]
    f = np.asarray
    return CornerState(camber_rad=f(p["camber_rad"]), steer_rad=f(p["steer_rad"]),
                       cp_y_m=f(p["cp"][1]), force_line_tan=f(p[f"force_line_tan_{method}"]),
                       spring_travel_m=f(p["spring_travel_m"]), spring_ir=f(p["spring_ir"]),
                       bar_travel_m=f(p["bar_travel_m"]), bar_ir=f(p["bar_ir"]),
                       ic_y_m=f(ic[0]), ic_z_m=f(ic[1]))


class HardpointCorner(TableCorner):
    """A double-wishbone corner: its linkage solved over the travel range into smooth tables.

    ``evaluate`` is a spline evaluation (rack ignored: tables are at rack = 0);
    :meth:`corner_at` solves the linkage at any (travel, rack).
    """

    def __init__(self, hp: Hardpoints, *, name: str = "corner",
                 travel_range_m: tuple[float, float] = (-0.06, 0.06), step_m: float = 0.002,
                 roll_centre_method: str = "velocity", extrapolate: str = "error",
                 default_bar_ir: float | None = None) -> None:
        if roll_centre_method not in ("velocity", "wishbone_planes"):
            raise ValueError(f"roll_centre_method must be 'velocity' or 'wishbone_planes', "
                             f"got {roll_centre_method!r}")
        lo, hi = travel_range_m
        if not lo < 0 < hi:
            raise KinematicsError(f"{name}: travel range must span the static position 0")
        self.linkage = Linkage(hp, name=name)
        link = self.linkage
        if link.bar is not None:
            q, _ = link.solve(0.0, 0.0, link.q0)
            link.bar_sign = 1.0 if link.pose(q, 0.0)["bar_ir"] >= 0 else -1.0
        n_lo, n_hi = round(-lo / step_m), round(hi / step_m)
        s = np.concatenate([np.linspace(lo, 0.0, n_lo + 1)[:-1], np.linspace(0.0, hi, n_hi + 1)])
        poses = link.sweep(s)
        self.poses = poses
        get = lambda k: np.array([p[k] for p in poses])  # noqa: E731
        if link.spring is not None and not get("spring_ir")[np.argmin(np.abs(s))] > 0:
            raise KinematicsError(f"{name}: the spring extends in bump at static (installation "
                                  "ratio <= 0): check the spring pickups")
        ic = np.array([p[f"ic_{'velocity' if roll_centre_method == 'velocity' else 'wishbone_planes'}"]
                       for p in poses])
        curves = CornerCurves(
            travel_m=s, camber_rad=get("camber_rad"), steer_rad=get("steer_rad"),
            cp_y_m=np.array([p["cp"][1] for p in poses]),
            force_line_tan=get(f"force_line_tan_{roll_centre_method}"),
            ic_y_m=ic[:, 0], ic_z_m=ic[:, 1],
            spring_ir=get("spring_ir") if link.spring is not None else None,
            bar_ir=get("bar_ir") if link.bar is not None else None)
        self.exact = {k: get(k) for k in ("camber_gain_rad_per_m", "bump_steer_rad_per_m",
                                          "spring_travel_m", "spring_ir", "bar_travel_m",
                                          "bar_ir")}
        super().__init__(curves, side=hp.side, half_track_m=abs(float(poses[0]["cp"][1])),
                         name=name, extrapolate=extrapolate,
                         default_spring_ir=1.0,
                         default_bar_ir=1.0 if default_bar_ir is None else default_bar_ir,
                         roll_centre_method=roll_centre_method, source="hardpoints")
        self.has_spring = link.spring is not None
        self.has_bar = link.bar is not None
        self.alignment = link.static_alignment()

    def corner_at(self, travel_m: float, rack_m: float = 0.0) -> CornerState:
        """The corner at (travel [m], rack [m]) from the linkage itself (slow, exact)."""
        return self.linkage.corner_at(travel_m, rack_m, self.roll_centre_method)

    def describe(self) -> dict:
        d = super().describe()
        d.update(type="double_wishbone", static_alignment=self.alignment,
                 actuation=("rocker" if self.linkage.rocker is not None else
                            "outboard" if self.has_spring else "none"))
        return d
