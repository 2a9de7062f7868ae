"""The solver: assembles the blocks and owns their consistency.

Unknowns (state vector, in this order)::

    0 delta      steer input as a road-wheel angle [rad]
    1 beta       body slip angle [rad]
    2 z_f, 3 z_r body heave at the front and rear axle [m] (up +; pitch = (z_r - z_f)/L)
    4 phi_f, 5 phi_r  roll of the front and rear halves of the body [rad]
    6..9 Fz      the four tyre loads FL FR RL RR [N]

Residuals (same order, scaled by weight W and W*L inside the solver, reported in N and N m)::

    lateral force  ΣFy_vehicle - m a cos β
    yaw moment     ΣMz
    vertical force Σ(dQ + J) - downforce            (body heave)
    pitch moment   Σ x (dQ + J) + L * downforce_rear (body pitch)
    roll front, roll rear: half-body roll moments (rigid chassis: their sum, and φ_r - φ_f)
    wheel loads    Fz_i - (Fz_static_i + dQ_i + J_i + U_i)

Each residual evaluation is vectorised over a batch of states, so a Newton
trial point and the forward-difference perturbations of its Jacobian are one
batched call. The fixed-point method is the lesson's block-by-block loop:
the balance block (steer, slip) at frozen loads and attitude, then the
roll/load-transfer block (attitude and wheel loads) by one chord step with the
static stiffness, relaxed by ``relaxation``; a linkage whose installation
ratio moves away from static makes that stiffness drift and costs iterations.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from . import balance, chassis, roll, springs
from .conventions import CORNERS, G0, SIDE_SIGN
from .errors import ConvergenceError, InputError, KinematicsError, LimitExceededError
from .tire.base import MirroredTire, TireModel

N_STATES = 10
_SCALAR_LOOP_MAX = 8
STATE_NAMES = ("steer", "body_slip", "heave_front", "heave_rear", "roll_front", "roll_rear",
               "load_FL", "load_FR", "load_RL", "load_RR")


@dataclass(frozen=True)
class SolveOptions:
    """How to solve, and which blocks are connected (the convergence ladder switches them).

    method : "newton" (default) or "fixed-point"
    tolerance : on the scaled residuals (forces / weight, moments / (weight * wheelbase))
    max_iterations : iteration cap (default 60 Newton, 2000 fixed-point)
    relaxation : fixed-point relaxation factor in (0, 1]
    loads : "full" (roll/load-transfer block), "rigid_split" (axle load transfer =
            axle lateral force x CG height / track, no roll model) or "static"
    kinematics : "full" or "static" (camber, steer and force lines frozen at static)
    freeze_motion_ratio : hold every installation ratio at its static value
    aligning_moment : include tyre aligning moments in the yaw balance
    drive : "reported" (default: the drive force that holds speed is reported, the
            tyres run free-rolling) or "combined" (the driven wheels carry it, split
            equally as by an open differential, and their lateral force is the
            tyre model's combined-slip value at the longitudinal slip that gives it)
    raise_on_failure : raise ConvergenceError (default) or return a result flagged not converged
    """

    method: str = "newton"
    tolerance: float = 1e-9
    max_iterations: int | None = None
    relaxation: float = 1.0
    loads: str = "full"
    kinematics: str = "full"
    freeze_motion_ratio: bool = False
    aligning_moment: bool = False
    drive: str = "reported"
    raise_on_failure: bool = True

    def __post_init__(self) -> None:
        if self.method not in ("newton", "fixed-point"):
            raise InputError(f"method '{self.method}' is not known, expected 'newton' or "
                             "'fixed-point'", key="method")
        if not 0.0 < self.relaxation <= 1.0:
            raise InputError(f"relaxation {self.relaxation} is outside (0, 1]", key="relaxation")
        if self.loads not in ("full", "rigid_split", "static"):
            raise InputError(f"loads '{self.loads}' is not known", key="loads")
        if self.drive not in ("reported", "combined"):
            raise InputError(f"drive '{self.drive}' is not known, expected 'reported' or "
                             "'combined'", key="drive")
        if self.kinematics not in ("full", "static"):
            raise InputError(f"kinematics '{self.kinematics}' is not known", key="kinematics")
        if not self.tolerance > 0:
            raise InputError(f"tolerance {self.tolerance} must be positive", key="tolerance")


@dataclass(frozen=True)
class OperatingPoint:
    """Steady cornering: any two of lateral acceleration, speed and radius (ay = V^2/R).

    lateral_acceleration_m_s2 : centripetal acceleration V^2/R [m/s^2] (left turn +)
    speed_m_s : [m/s] (> 0)
    radius_m : path radius of the CG [m] (left turn +)
    """

    lateral_acceleration_m_s2: float
    speed_m_s: float
    radius_m: float

    @property
    def yaw_rate_rad_s(self) -> float:
        return self.speed_m_s / self.radius_m

    @classmethod
    def from_any(cls, ay: float | None = None, speed: float | None = None,
                 radius: float | None = None) -> OperatingPoint:
        given = sum(v is not None for v in (ay, speed, radius))
        if given != 2:
            raise InputError("give exactly two of lateral acceleration, speed and radius "
                             f"(got {given})", key="operating point")
        if speed is not None and not speed > 0:
            raise InputError(f"speed {speed} m/s must be positive", key="speed")
        if radius is not None and (radius == 0 or not math.isfinite(radius)):
            raise InputError(f"radius {radius} m must be finite and non-zero", key="radius")
        if ay is not None and not math.isfinite(ay):
            raise InputError(f"lateral acceleration {ay} is not finite", key="ay")
        if ay is None:
            ay = speed**2 / radius
        elif speed is None:
            if ay == 0 or (ay > 0) != (radius > 0):
                raise InputError(f"lateral acceleration {ay} m/s^2 and radius {radius} m must be "
                                 "non-zero with the same sign (left turns positive)", key="ay")
            speed = math.sqrt(ay * radius)
        else:
            if ay == 0:
                raise InputError("lateral acceleration must be non-zero when speed is given "
                                 "(straight running has no radius)", key="ay")
            radius = speed**2 / ay
        return cls(float(ay), float(speed), float(radius))


@dataclass
class ConvergenceRecord:
    """Evidence of a solve: method, tolerance, iterations, final residuals (N, N m), history."""

    method: str
    tolerance: float
    iterations: int = 0
    converged: bool = False
    residuals: dict[str, float] = field(default_factory=dict)
    max_scaled_residual: float = math.inf
    history: list[dict[str, float]] = field(default_factory=list)
    message: str = ""
    function_evaluations: int = 0
    jacobian_evaluations: int = 0
    wall_time_s: float = 0.0
    travel_limit: str | None = None

    def to_dict(self) -> dict:
        return {"method": self.method, "tolerance": self.tolerance, "iterations": self.iterations,
                "converged": self.converged, "residuals": dict(self.residuals),
                "max_scaled_residual": self.max_scaled_residual, "message": self.message,
                "function_evaluations": self.function_evaluations,
                "jacobian_evaluations": self.jacobian_evaluations,
                "wall_time_s": self.wall_time_s, "history": list(self.history)}


class Assembly:
    """The vehicle's blocks wired together; precomputed once per vehicle and options."""

    def __init__(self, vehicle, options: SolveOptions | None = None) -> None:
        self.vehicle = vehicle
        self.options = options or SolveOptions()
        v = vehicle
        o = self.options
        self.L = v.wheelbase_m
        self.W = v.weight_N
        self.m = v.mass.total_kg
        kin_f, kin_r = v.front.kinematics, v.rear.kinematics
        if o.freeze_motion_ratio:
            kin_f, kin_r = kin_f.frozen_motion_ratio(), kin_r.frozen_motion_ratio()
        self.kin = (kin_f, kin_r)
        self.axles = (v.front, v.rear)
        self.x = np.array([v.front.x_m, v.front.x_m, v.rear.x_m, v.rear.x_m])
        self._axle_of_corner = np.array([0, 0, 1, 1])
        # CG from the static loads (consistent with corner weights)
        fzs = v.static_loads_N
        self.x_cg = float(np.sum(fzs * self.x) / np.sum(fzs))
        self.y_cg = v.mass.cg_y_m
        st0 = [k.evaluate(0.0, 0.0) for k in self.kin]
        self.static_kin = st0
        self.y0 = np.array([float(st0[0].left.cp_y_m), float(st0[0].right.cp_y_m),
                            float(st0[1].left.cp_y_m), float(st0[1].right.cp_y_m)])
        self.Fz_static = v.static_loads_N.astype(float)
        self.m_u = v.unsprung_corner_kg
        self.h_u = v.mass.unsprung_cg_height_m
        q_s = v.static_sprung_loads_N
        if np.any(q_s <= 0):
            bad = CORNERS[int(np.argmin(q_s))]
            raise InputError(f"the static sprung load at {bad} is not positive: the unsprung mass "
                             "is larger than the corner weight", file=v.source_file, key="mass")
        self.Q_static = q_s
        self.preload = [springs.spring_preloads(a, q_s[2 * i:2 * i + 2])
                        for i, a in enumerate(self.axles)]
        self.kin_for_preload = self.kin
        self.Q0_gen = [np.asarray(self.preload[i], float)
                       @ np.asarray(st0[i].spring_jacobian, float).reshape(2, 2) for i in range(2)]
        # half bodies from the static sprung corner loads
        self.m_half = np.array([q_s[0] + q_s[1], q_s[2] + q_s[3]]) / G0
        self.ms = float(self.m_half.sum())
        self.y_cg_half = np.array([(self.y0[0] * q_s[0] + self.y0[1] * q_s[1]) / (q_s[0] + q_s[1]),
                                   (self.y0[2] * q_s[2] + self.y0[3] * q_s[3]) / (q_s[2] + q_s[3])])
        self.h_s = v.sprung_cg[2]
        self.k_ch = v.chassis_torsional_stiffness_N_m_per_rad
        self.rigid = math.isinf(self.k_ch)
        comp = []
        for a in self.axles:
            for k in a.tire_vertical_rate_N_per_m:
                comp.append(0.0 if math.isinf(k) else 1.0 / k)
        self.compliance = np.array(comp)
        self.track = np.array([v.front.track_m, v.rear.track_m])
        # tyres grouped by their base model so each model is called once per residual
        groups: dict[int, list] = {}
        for i, a in enumerate((v.front, v.front, v.rear, v.rear)):
            t = a.tires[i % 2]
            sign = 1.0
            if isinstance(t, MirroredTire):
                t, sign = t.base, -1.0
            groups.setdefault(id(t), [t, [], []])
            groups[id(t)][1].append(i)
            groups[id(t)][2].append(sign)
        self.tire_groups = [(t, np.array(idx), np.array(sg)) for t, idx, sg in groups.values()]
        # unsprung load transfer per unit lateral acceleration (roll block's formula, a = 1)
        self._unsprung_coef = np.concatenate([
            np.array(roll.unsprung_transfer(2 * self.m_u[2 * i], self.h_u[i], self.track[i], 1.0))
            for i in range(2)])
        self._aero_cache: dict[float, tuple] = {}
        C0 = np.zeros(4)
        for t, idx, _sg in self.tire_groups:
            C0[idx] = np.abs(t.cornering_stiffness(self.Fz_static[idx], np.zeros(idx.size)))
        self._static_cornering_stiffness = C0
        # combined slip at the driven wheels, where the option asks and the tyres have Fx
        self._drive_corners = None
        if self.options.drive == "combined":
            driven = [i for i in range(4) if self.axles[i // 2].driven]
            if not driven:
                raise InputError("drive = 'combined' needs a driven axle ([rear] driven = true)",
                                 file=vehicle.source_file, key="driven")
            if all(type(self.axles[i // 2].tires[i % 2]).longitudinal_force
                   is not TireModel.longitudinal_force for i in driven):
                self._drive_corners = np.array(driven)
            else:
                raise InputError("drive = 'combined' needs a tyre model with a longitudinal force "
                                 "(a Magic Formula .tir) at every driven wheel",
                                 file=vehicle.source_file, key="tire")
        # (tyre model, mirror sign, pressure) per corner, for scalar calls
        self._corner_tyres = []
        for i in range(4):
            for t, idx, sg in self.tire_groups:
                if i in idx:
                    k = int(np.nonzero(idx == i)[0][0])
                    self._corner_tyres.append((t, float(sg[k]), self.axles[i // 2].pressure_Pa[i % 2]))
        self._scalar_ok = {id(t): bool(getattr(t, "fast_scalar", False)) for t, _, _ in
                           self.tire_groups}
        self.pressure = [a.pressure_Pa[j] for a in self.axles for j in range(2)]
        # each corner's own inflation pressure (None: the tyre's nominal), per tyre group
        self._group_pressure = {}
        for t, idx, _sg in self.tire_groups:
            ps = [self.pressure[i] for i in idx]
            if all(p is None for p in ps):
                self._group_pressure[id(t)] = None
            elif any(p is None for p in ps):
                raise InputError("give the tyre pressure at every corner that shares a tyre "
                                 "model, or at none", file=vehicle.source_file,
                                 key="tire_pressure_kPa")
            else:
                self._group_pressure[id(t)] = np.array(ps, float)
        heave = []
        for ax in self.axles:
            k_susp = springs.static_rates(ax)["heave_rate_N_per_m"]
            k_tyre = sum(k for k in ax.tire_vertical_rate_N_per_m)
            heave.append(springs.series(k_susp, k_tyre) if k_susp > 0 else 1.0)
        self._static_heave_rate = np.array(heave)
        # roll stiffness of each axle's tyres [N m/rad] (inf: rigid)
        self._tyre_roll_stiffness = np.array([
            math.inf if any(math.isinf(k) for k in ax.tire_vertical_rate_N_per_m)
            else 0.5 * float(np.mean(ax.tire_vertical_rate_N_per_m)) * ax.track_m**2
            for ax in self.axles])
        self._static_roll = (
            np.maximum(np.array([springs.static_rates(ax)["roll_stiffness_N_m_per_rad"]
                                 for ax in self.axles]), 1.0),
            np.array([float(st.roll_centre_height_m) for st in st0]))
        self.scale = np.array([self.W, self.W * self.L, self.W, self.W * self.L,
                               self.W * self.L, self.W * self.L, self.W / 4, self.W / 4,
                               self.W / 4, self.W / 4])

    # -- pieces ---------------------------------------------------------------
    def tire_forces(self, alpha, gamma, fz):
        """Fy and Mz of the four corners (..., 4) in each tyre's ISO-W frame."""
        fy = np.empty(np.broadcast(alpha, gamma, fz).shape)
        mz = np.zeros_like(fy)
        for tire, idx, sign in self.tire_groups:
            a = alpha[..., idx] * sign
            g = gamma[..., idx] * sign
            p = self._group_pressure[id(tire)]
            if self.options.aligning_moment:
                f = tire.forces(a, g, fz[..., idx], pressure=p)
                fy[..., idx] = f.fy * sign
                mz[..., idx] = f.mz * sign
            elif a.size <= _SCALAR_LOOP_MAX and self._scalar_ok[id(tire)]:
                # a handful of contact patches: the tyre's scalar path is several times
                # cheaper than its array path (same equations, same results)
                fl = tire.lateral_force
                fzi = fz[..., idx]
                pp = (None if p is None else np.broadcast_to(p, a.shape).ravel().tolist())
                vals = [float(fl(aa, gg, ff, pressure=None if pp is None else pp[k]))
                        for k, (aa, gg, ff) in
                        enumerate(zip(a.ravel().tolist(), g.ravel().tolist(), fzi.ravel().tolist()))]
                fy[..., idx] = np.array(vals).reshape(a.shape) * sign
            else:
                fy[..., idx] = tire.lateral_force(a, g, fz[..., idx], pressure=p) * sign
        return fy, mz

    def evaluate(self, X, op: OperatingPoint, *, full: bool = False):
        """Residuals (..., 10) in physical units at states X (..., 10); with ``full`` the details."""
        o = self.options
        X = np.asarray(X, float)
        delta, beta = X[..., 0], X[..., 1]
        z = X[..., 2:4]
        phi = X[..., 4:6]
        Fz = X[..., 6:10]
        a = op.lateral_acceleration_m_s2
        V = op.speed_m_s
        r = op.yaw_rate_rad_s
        if np.ndim(V) or np.ndim(r):
            V = np.asarray(V, float)[..., None]
            r = np.asarray(r, float)[..., None]
        ay_v = a * np.cos(beta)
        body_on = o.loads == "full"
        kin_on = o.kinematics == "full"
        # wheel travel of each corner from body heave/roll and tyre deflection
        zc = z[..., self._axle_of_corner]
        phic = phi[..., self._axle_of_corner]
        # a tyre compresses under load, so its wheel drops: w = -(Fz - Fz_static) / k_tyre
        w = -self.compliance * (Fz - self.Fz_static)
        travel = w - (zc + self.y0 * np.sin(phic))
        if not (body_on and kin_on):
            travel_k = np.zeros_like(travel) if not kin_on else travel
        else:
            travel_k = travel
        shp = delta.shape
        chs = [self.kin[i].evaluate_channels(travel_k[..., 2 * i], travel_k[..., 2 * i + 1])
               for i in range(2)]
        kv = np.concatenate([chs[0].values, chs[1].values], -2)  # (..., 4 corners, 8 channels)
        camber_body = kv[..., 0]
        kin_steer = kv[..., 1]
        y_cp = kv[..., 2]
        # steer of each wheel
        v = self.vehicle
        dl, dr = balance.wheel_steer_front(delta, v.front.track_m, self.L, v.steering.ackermann)
        steer = kin_steer
        if v.front.steered:
            steer[..., 0] += dl
            steer[..., 1] += dr
        if v.rear.steered:
            steer[..., 2] += dl
            steer[..., 3] += dr
        # camber to the road and tyre inclination (ISO-W)
        roll_c = phic if body_on else np.zeros_like(phic)
        camber = camber_body - SIDE_SIGN * roll_c
        gamma = -SIDE_SIGN * camber
        alpha = balance.slip_angles(V, beta[..., None], r, self.x, y_cp, steer)
        V = op.speed_m_s
        fz_t = np.maximum(Fz, 0.0)
        fy, mz = self.tire_forces(alpha, gamma, fz_t)
        if self._drive_corners is not None:
            fx, fy, kappa = self._combined_drive(alpha, gamma, fz_t, steer, fy, beta, a, V)
        else:
            fx, kappa = 0.0, None
        fx_v, fy_v = balance.to_vehicle_frame(fx, fy, steer)
        r_y, r_mz = balance.balance_residuals(fx_v, fy_v, mz, self.x, y_cp, self.m, a, beta,
                                              self.x_cg, self.y_cg)
        # link forces and jacking
        f_link = fy_v - self.m_u * ay_v[..., None]
        R = np.empty(shp + (N_STATES,))
        R[..., 0] = r_y
        R[..., 1] = r_mz
        df, dr_ = self._downforce(V)
        dq = np.empty_like(Fz)
        jack = np.empty_like(Fz)
        unspr = self._unsprung_coef * ay_v[..., None]
        for i in range(2):
            ch = chs[i]
            sl = slice(2 * i, 2 * i + 2)
            if body_on:
                dq[..., sl] = springs.elastic_total(self.axles[i], ch, travel[..., sl],
                                                    self.preload[i], self.Q0_gen[i])
                G = ch.jacking_matrix
                if G is None:  # independent corners: each on its own force line
                    jack[..., sl] = ch.values[..., 3] * f_link[..., sl]
                else:
                    f0, f1 = f_link[..., 2 * i], f_link[..., 2 * i + 1]
                    jack[..., 2 * i] = G[..., 0, 0] * f0 + G[..., 0, 1] * f1
                    jack[..., 2 * i + 1] = G[..., 1, 0] * f0 + G[..., 1, 1] * f1
            else:
                dq[..., sl] = 0.0
                jack[..., sl] = 0.0
        if body_on:
            susp = dq + jack
            R[..., 2] = (susp).sum(-1) - (df + dr_)
            R[..., 3] = (self.x * susp).sum(-1) + self.L * dr_
            t_f, t_r = chassis.torsion_moments(phi[..., 0], phi[..., 1], self.k_ch)
            rc_h = [chs[0].roll_centre_height_m, chs[1].roll_centre_height_m]
            rr = []
            for i, tors in enumerate((t_f, t_r)):
                sl = slice(2 * i, 2 * i + 2)
                lever = self.y0[sl] * np.cos(phi[..., i])[..., None]
                m_susp = ((lever * (self.Q_static[sl] + dq[..., sl])).sum(-1)
                          + np.sum(y_cp[..., sl] * jack[..., sl], -1))
                rr.append(roll.half_body_roll_residual(
                    self.m_half[i], ay_v, self.h_s, rc_h[i], phi[..., i], m_susp,
                    self.y_cg_half[i], tors, G0))
            if self.rigid:
                R[..., 4] = rr[0] + rr[1]
                R[..., 5] = (phi[..., 1] - phi[..., 0]) * self.W * self.L
            else:
                R[..., 4] = rr[0]
                R[..., 5] = rr[1]
            fz_model = self.Fz_static + dq + jack + unspr
        else:
            R[..., 2] = z[..., 0] * self.W
            R[..., 3] = z[..., 1] * self.W * self.L
            R[..., 4] = phi[..., 0] * self.W * self.L
            R[..., 5] = phi[..., 1] * self.W * self.L
            aero = np.stack(np.broadcast_arrays(df / 2, df / 2, dr_ / 2, dr_ / 2), -1)
            if o.loads == "rigid_split":
                h = v.mass.cg_height_m
                lt_f = (fy_v[..., 0:2]).sum(-1) * h / self.track[0]
                lt_r = (fy_v[..., 2:4]).sum(-1) * h / self.track[1]
                lt = np.stack([-lt_f, lt_f, -lt_r, lt_r], -1)
                fz_model = self.Fz_static + aero + lt
                unspr = np.zeros_like(Fz)
                jack = np.zeros_like(Fz)
                dq = lt + aero
            else:
                fz_model = self.Fz_static + aero + np.zeros_like(Fz)
                dq = fz_model - self.Fz_static
                unspr = np.zeros_like(Fz)
                jack = np.zeros_like(Fz)
        R[..., 6:10] = Fz - fz_model
        if not full:
            return R
        return R, dict(alpha=alpha, gamma=gamma, camber=camber, steer=steer, fy=fy, fy_v=fy_v,
                       fx_v=fx_v, mz=mz, travel=travel, dq=dq, jack=jack, unsprung=unspr,
                       y_cp=y_cp, Fz=Fz, f_link=f_link, downforce=(df, dr_), channels=chs,
                       fx=np.broadcast_to(fx, fy.shape), kappa=kappa,
                       ay_vehicle=ay_v)

    def _combined_drive(self, alpha, gamma, fz, steer, fy, beta, a, V):
        """Driven wheels' (Fx, combined Fy) and longitudinal slip for the drive that holds speed.

        The drive force comes from the longitudinal balance with the free-rolling forces
        (ΣFx = -m a sin β + drag, the lateral forces' x components included) and is split
        equally between the driven wheels (open differential); each wheel's slip ratio is
        found by a few Newton steps on the tyre's own Fx(κ) at its slip angle and load.
        """
        idx = self._drive_corners
        n = idx.size
        drag = self.vehicle.aero.drag_N(V)
        fx_lat = -(fy * np.sin(steer)).sum(-1)
        f_req = -self.m * a * np.sin(beta) + drag - fx_lat
        target = (f_req / n)[..., None] / np.cos(steer[..., idx])
        a_i, g_i, fz_i = alpha[..., idx], gamma[..., idx], fz[..., idx]
        kappa = np.zeros_like(target)
        h = 1e-5
        for _ in range(4):
            f0 = self._corner_forces(idx, a_i, g_i, fz_i, kappa).fx
            f1 = self._corner_forces(idx, a_i, g_i, fz_i, kappa + h).fx
            slope = np.where(np.abs(f1 - f0) > 1e-9, (f1 - f0) / h, 1.0)
            kappa = np.clip(kappa + (target - f0) / slope, -0.3, 0.3)
        forces = self._corner_forces(idx, a_i, g_i, fz_i, kappa)
        fx = np.zeros_like(fy)
        fy = fy.copy()
        fx[..., idx] = forces.fx
        fy[..., idx] = forces.fy
        k_all = np.zeros_like(fy)
        k_all[..., idx] = kappa
        return fx, fy, k_all

    def lateral_forces(self, alpha, gamma, fz, kappa=None):
        """Fy (..., 4) of the four tyres; with ``kappa`` the driven wheels' combined-slip Fy."""
        fy, _mz = self.tire_forces(alpha, gamma, fz)
        if kappa is not None and self._drive_corners is not None:
            idx = self._drive_corners
            fy = fy.copy()
            fy[..., idx] = self._corner_forces(idx, alpha[..., idx], gamma[..., idx],
                                               fz[..., idx], kappa[..., idx]).fy
        return fy

    def _corner_forces(self, idx, a, g, fz, kappa):
        """Fx, Fy of the corners ``idx`` (vehicle-side ISO-W inputs; mirrored where mounted so)."""
        fx = np.empty_like(a)
        fy = np.empty_like(a)
        for j, i in enumerate(idx.tolist()):
            tire, sign, p = self._corner_tyres[i]
            f = tire.forces(a[..., j] * sign, g[..., j] * sign, fz[..., j],
                            longitudinal_slip=kappa[..., j], pressure=p)
            fx[..., j] = f.fx
            fy[..., j] = f.fy * sign
        from .tire.base import TireForces

        return TireForces(fx=fx, fy=fy, mz=np.zeros_like(fx))

    def _downforce(self, V):
        if np.ndim(V):
            return self.vehicle.aero.downforce_N(V)
        hit = self._aero_cache.get(V)
        if hit is None:
            if len(self._aero_cache) > 64:
                self._aero_cache.clear()
            hit = self._aero_cache[V] = tuple(float(x) for x in self.vehicle.aero.downforce_N(V))
        return hit

    def scaled(self, X, op):
        return self.evaluate(X, op) / self.scale

    # -- initial estimate -----------------------------------------------------------
    def initial_state(self, op: OperatingPoint) -> np.ndarray:
        """Rigid-chassis closed-form estimate: bicycle steer/slip, classic roll and load transfer."""
        v = self.vehicle
        a = op.lateral_acceleration_m_s2
        Fzs = self.Fz_static
        df, dr_ = v.aero.downforce_N(op.speed_m_s)
        Fz0 = Fzs + np.array([df / 2, df / 2, dr_ / 2, dr_ / 2])
        # cornering stiffness at static load, scaled with the load: only a seed for the
        # tyre-aware refinement below
        C = np.maximum(self._static_cornering_stiffness * Fz0 / Fzs, 1e-3 * self.W)
        m_f = (Fzs[0] + Fzs[1]) / G0
        m_r = self.m - m_f
        Cf, Cr = C[0] + C[1], C[2] + C[3]
        alpha_r = -m_r * a / Cr
        alpha_f = -m_f * a / Cf
        beta = alpha_r + self.L / op.radius_m
        delta = beta - alpha_f
        X = np.zeros(N_STATES)
        X[0], X[1] = delta, beta
        X[6:10] = Fz0
        if self.options.loads == "full":
            # the downforce compresses each axle's suspension and tyres in series
            for i, D in enumerate((df, dr_)):
                if D:
                    X[2 + i] = -D / self._static_heave_rate[i]
            K, rc = self._static_roll
            h_ra = (self.m_half[0] * rc[0] + self.m_half[1] * rc[1]) / self.ms
            h1 = self.h_s - h_ra
            # tyres in series: each axle's unsprung mass rolls theta_i on its tyres,
            # K_t theta = K_s (phi - theta) + M_u + geometric moment; the body rolls phi
            Kt = self._tyre_roll_stiffness
            Mu = 2 * self.m_u[0::2] * a * np.asarray(self.h_u)
            Mg = self.m_half * a * rc
            c = np.where(np.isinf(Kt), 0.0, K / np.where(np.isinf(Kt), 1.0, Kt + K))
            d = np.where(np.isinf(Kt), 0.0, (Mu + Mg) / np.where(np.isinf(Kt), 1.0, Kt + K))
            denom = float(np.sum(K * (1 - c))) - self.ms * G0 * h1
            phi = (self.ms * a * h1 + float(np.sum(K * d))) / denom if denom > 0 else 0.0
            theta = c * phi + d
            X[4] = X[5] = phi
            for i, ax in enumerate(self.axles):
                lt = (Mg[i] + K[i] * (phi - theta[i]) + Mu[i]) / ax.track_m
                X[6 + 2 * i] -= lt
                X[7 + 2 * i] += lt
        elif self.options.loads == "rigid_split":
            for i, ax in enumerate(self.axles):
                lt = (m_f if i == 0 else m_r) * a * v.mass.cg_height_m / ax.track_m
                X[6 + 2 * i] -= lt
                X[7 + 2 * i] += lt
        self._refine_balance_estimate(X, op)
        return X

    def _refine_balance_estimate(self, X, op: OperatingPoint) -> None:
        """Steer and slip of the start from the real tyres at the estimated loads.

        Each axle's common slip angle is found (Newton on the tyre curve alone, a
        few scalar tyre calls) so that it carries its yaw-balance share of m a; body
        slip and steer follow from the bicycle kinematics. Left as the linear
        estimate where an axle cannot carry its share (beyond the limit).
        """
        a = float(op.lateral_acceleration_m_s2)
        share_f = float((self.x_cg - self.x[2]) / self.L)  # plain floats: the tyres' scalar path
        st = self.static_kin
        phi = (float(X[4]), float(X[5])) if self.options.loads == "full" else (0.0, 0.0)
        corners = self._corner_tyres
        alpha_ax = [float(X[1] - X[0]), float(X[1] - self.L / op.radius_m)]
        m = float(self.m)
        h = 1e-6
        for ax in range(2):
            demand = m * a * (share_f if ax == 0 else 1.0 - share_f)
            wheels = []
            for j, cs in enumerate((st[ax].left, st[ax].right)):
                i = 2 * ax + j
                side = float(SIDE_SIGN[i])
                gamma = -side * (float(cs.camber_rad) - side * phi[ax])
                tire, sign, p = corners[i]
                wheels.append((tire.lateral_force, sign, float(cs.steer_rad), sign * gamma,
                               max(float(X[6 + i]), 0.0), p))
            al = alpha_ax[ax]
            for _ in range(8):
                f0 = f1 = 0.0
                for fl, sign, off, g, fz, p in wheels:
                    a0 = sign * (al - off)
                    f0 += sign * float(fl(a0, g, fz, pressure=p))
                    f1 += sign * float(fl(a0 + sign * h, g, fz, pressure=p))
                k = (f1 - f0) / h
                if not (k < 0.0 and math.isfinite(k)):
                    return  # past a peak: keep the linear estimate
                step = min(max((demand - f0) / k, -0.02), 0.02)
                al += step
                if abs(step) < 1e-5:  # a start, not the answer
                    break
            else:
                return
            if abs(al) > 0.3:
                return
            alpha_ax[ax] = al
        beta = alpha_ax[1] + self.L / op.radius_m
        X[1] = beta
        X[0] = beta - alpha_ax[0]


def get_assembly(vehicle, options: SolveOptions) -> Assembly:
    """The vehicle's assembly for these options, built once and kept on the (immutable) vehicle."""
    cache = vehicle.__dict__.get("_assembly_cache")
    if cache is None:
        cache = {}
        object.__setattr__(vehicle, "_assembly_cache", cache)
    asm = cache.get(options)
    if asm is None:
        asm = cache[options] = Assembly(vehicle, options)
    return asm


# --------------------------------------------------------------------------------------
_FD_STEP = np.array([1e-7, 1e-7, 1e-7, 1e-7, 1e-7, 1e-7, 0, 0, 0, 0])


def _fd_jacobian(asm: Assembly, X, op, R0):
    h = _FD_STEP.copy()
    h[6:] = 1e-7 * asm.W
    Xb = X[None, :] + np.diag(h)
    Rb = asm.scaled(Xb, op)
    return (Rb - R0[None, :]).T / h[None, :]


def _batch_with_jacobian(asm: Assembly, X, op):
    """Residuals at X and their forward-difference Jacobian, from one batched evaluation.

    Returns (scaled R, J, physical R, details at X).
    """
    h = _FD_STEP.copy()
    h[6:] = 1e-7 * asm.W
    Xb = np.empty((N_STATES + 1, N_STATES))
    Xb[0] = X
    Xb[1:] = X[None, :] + np.diag(h)
    Rb, det = asm.evaluate(Xb, op, full=True)
    Rs = Rb / asm.scale
    J = (Rs[1:] - Rs[0][None, :]).T / h[None, :]
    return Rs[0], J, Rb[0], det


_MAX_STALLS = 3
"""Newton stops after this many steps in a row that cut the residual by less than 0.1 %."""

_NEAR_CONVERGED = 1e-4
"""Scaled residual below which the next Newton point is evaluated on its own (its Jacobian
then carried by Broyden's update while the residual keeps falling tenfold a step)."""


class _BatchRow:
    """Details of a single (not batched) evaluation, marked so they are not sliced again."""

    __slots__ = ("row",)

    def __init__(self, row) -> None:
        self.row = row


def _row0(obj, n: int):
    """The first batch row of every array inside ``obj`` (dicts, tuples, lists, dataclasses)."""
    import dataclasses

    if isinstance(obj, np.ndarray):
        return obj[0] if obj.ndim and obj.shape[0] == n else obj
    if isinstance(obj, dict):
        return {k: _row0(v, n) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return type(obj)(_row0(v, n) for v in obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return dataclasses.replace(obj, **{f.name: _row0(getattr(obj, f.name), n)
                                           for f in dataclasses.fields(obj) if f.init})
    return obj


def _record(rec: ConvergenceRecord, it: int, norm: float, tol: float, max_it: int,
            method: str) -> bool:
    """Log iteration ``it``'s largest scaled residual; True when the iteration must stop."""
    rec.history.append({"iteration": it, "max_scaled_residual": norm})
    if not np.isfinite(norm):
        rec.message = "residual became non-finite"
        return True
    if norm < tol:
        rec.converged = True
        rec.iterations = it
        return True
    if it == max_it:
        rec.iterations = it
        rec.message = f"no convergence in {max_it} {method} iterations"
        return True
    return False


def _newton(asm: Assembly, op, X0, rec: ConvergenceRecord):
    """Newton's method with a backtracking line search.

    Every trial point is evaluated together with the forward-difference
    perturbations of its Jacobian in one batched residual call, so an accepted
    step already carries the exact Jacobian for the next one. Close to the
    answer (scaled residual < 1e-4) the point is evaluated alone and the
    Jacobian updated by Broyden's rank-one formula, refreshed by a batch as
    soon as a step fails to cut the residual tenfold.
    Returns (X, (physical residuals, details) at X).
    """
    o = asm.options
    max_it = o.max_iterations or 60
    X = X0.copy()
    try:
        R, J, Rp, det = _batch_with_jacobian(asm, X, op)
    except KinematicsError as exc:
        # the start put a wheel outside its kinematic tables: start from static attitude
        rec.message = f"start moved to static attitude ({exc})"
        X[2:6] = 0.0
        X[6:10] = asm.Fz_static
        R, J, Rp, det = _batch_with_jacobian(asm, X, op)
    nfev = 1
    n_jac = 1
    if float(np.max(np.abs(R))) < o.tolerance:  # already converged (a continuation start)
        rec.history.append({"iteration": 0, "max_scaled_residual": float(np.max(np.abs(R)))})
        rec.converged = True
        rec.function_evaluations = nfev
        rec.jacobian_evaluations = n_jac
        return X, (Rp, _row0(det, N_STATES + 1))
    travel_error = None
    stalls = 0
    for it in range(max_it + 1):
        norm = float(np.max(np.abs(R)))
        if _record(rec, it, norm, o.tolerance, max_it, "Newton"):
            break
        try:
            dx = np.linalg.solve(J, -R)
        except np.linalg.LinAlgError:
            dx = np.linalg.lstsq(J, -R, rcond=None)[0]
        # limit the steer/slip step to keep the tyres in a sane range
        big = np.max(np.abs(dx[:2]))
        if big > 0.05:
            dx *= 0.05 / big
        t = 1.0
        # close to the answer a Newton step lands inside the tolerance: try the point alone
        # before paying for its Jacobian
        final_guess = norm < _NEAR_CONVERGED
        while True:
            Xn = X + t * dx
            try:
                if final_guess:
                    Rpn, detn = asm.evaluate(Xn, op, full=True)
                    Rn = Rpn / asm.scale
                    nn = float(np.max(np.abs(Rn)))
                    detn = _BatchRow(detn)
                    if nn < o.tolerance:
                        Jn = J  # converged: the Jacobian is not needed again
                    elif nn < 0.1 * norm:
                        # still converging fast: carry the Jacobian by Broyden's update
                        step = Xn - X
                        Jn = J + np.outer(Rn - R - J @ step, step) / float(step @ step)
                    else:
                        Rn, Jn, Rpn, detn = _batch_with_jacobian(asm, Xn, op)
                        n_jac += 1
                        nfev += 1
                elif t < 1.0:
                    # a backtracking trial: its Jacobian is only wanted if it is accepted
                    Rpn, detn = asm.evaluate(Xn, op, full=True)
                    Rn = Rpn / asm.scale
                    Jn = None
                else:
                    Rn, Jn, Rpn, detn = _batch_with_jacobian(asm, Xn, op)
                    n_jac += 1
                nn = float(np.max(np.abs(Rn)))
            except KinematicsError as exc:  # a trial point outside the kinematic tables
                travel_error, nn = str(exc), math.inf
            nfev += 1
            if np.isfinite(nn) and (nn < (1 - 1e-4 * t) * norm or t < 1.0 / 64):
                break
            if t < 1.0 / 64:
                break
            t *= 0.5
        if not np.isfinite(nn):
            rec.iterations = it + 1
            rec.message = (f"wheel travel limit: {travel_error}" if travel_error
                           else "residual became non-finite")
            rec.travel_limit = travel_error
            break
        if nn > 0.999 * norm:  # no real descent
            stalls += 1
            if stalls >= _MAX_STALLS:
                rec.iterations = it + 1
                rec.message = (f"Newton stalled: {stalls} steps in a row cut the residual by "
                               f"less than 0.1 % (largest scaled residual {norm:.1e})")
                break
        else:
            stalls = 0
        if Jn is None:  # accepted after backtracking: the exact Jacobian at the new point
            Rn, Jn, Rpn, detn = _batch_with_jacobian(asm, Xn, op)
            n_jac += 1
            nfev += 1
        X, R, J, Rp, det = Xn, Rn, Jn, Rpn, detn
        rec.iterations = it + 1
    rec.function_evaluations = nfev
    rec.jacobian_evaluations = n_jac
    return X, (Rp, det.row if isinstance(det, _BatchRow) else _row0(det, N_STATES + 1))


def _fixed_point(asm: Assembly, op, X0, rec: ConvergenceRecord):
    """The lesson's loop: balance block -> roll/load-transfer block (chord step), relaxed."""
    o = asm.options
    max_it = o.max_iterations or 2000
    w = o.relaxation
    X = X0.copy()
    body = slice(2, 10)  # the roll/load-transfer block's states: attitude and wheel loads
    body_on = o.loads == "full"
    nfev = 0
    # chord matrix of the roll/load-transfer equations w.r.t. attitude and loads, at the static
    # attitude with the static installation ratios: a linkage whose ratio moves away from its
    # static value makes the real stiffness drift from this matrix, and costs iterations
    if body_on:
        Xs = X.copy()
        Xs[2:6] = 0.0
        Xs[6:10] = asm.Fz_static
        R0 = asm.scaled(Xs, op)
        J = _fd_jacobian(asm, Xs, op, R0)
        nfev += 2
        Kb_inv = np.linalg.inv(J[body, body])
    try:
        asm.scaled(X, op)
    except KinematicsError as exc:
        rec.message = f"start moved to static attitude ({exc})"
        X[2:6] = 0.0
        X[6:10] = asm.Fz_static
    X_ok = X.copy()
    for it in range(max_it + 1):
        try:
            R = asm.scaled(X, op)
            X_ok = X.copy()
            nfev += 1
            norm = float(np.max(np.abs(R)))
            if _record(rec, it, norm, o.tolerance, max_it, "fixed-point"):
                break
            # 1. balance block: steer and body slip at frozen loads and attitude (inner Newton)
            for _ in range(20):
                Rb = asm.scaled(X, op)
                nfev += 1
                if np.max(np.abs(Rb[:2])) < 0.1 * o.tolerance:
                    break
                h = 1e-7
                Xb = X[None, :] + np.diag(np.r_[h, h, np.zeros(8)])[:2]
                Rp = asm.scaled(Xb, op)
                nfev += 1
                J2 = (Rp[:, :2] - Rb[None, :2]).T / h
                try:
                    d = np.linalg.solve(J2, -Rb[:2])
                except np.linalg.LinAlgError:
                    break
                big = np.max(np.abs(d))
                if big > 0.05:
                    d *= 0.05 / big
                X[:2] += d
            # 2. roll / load-transfer block: attitude and wheel loads from the forces, one chord
            #    step with the static stiffness (tyre compliance and jacking included)
            Rb = asm.scaled(X, op)
            nfev += 1
            if body_on:
                X[body] -= w * (Kb_inv @ Rb[body])
            else:
                X[6:10] -= w * Rb[6:10] * asm.scale[6:10]
            rec.iterations = it + 1
        except KinematicsError as exc:  # an iterate outside the kinematic tables
            X = X_ok
            rec.iterations = it + 1
            rec.message = f"wheel travel limit: {exc}"
            rec.travel_limit = str(exc)
            break
    rec.function_evaluations = nfev
    return X, None


def solve(vehicle, ay: float | None = None, speed: float | None = None,
          radius: float | None = None, method: str = "newton", *,
          options: SolveOptions | None = None, initial=None, assembly: Assembly | None = None,
          **option_kwargs):
    """Solve one steady-state cornering point.

    Parameters (SI): ``ay`` lateral acceleration [m/s^2], ``speed`` [m/s], ``radius`` [m];
    give exactly two. ``method`` "newton" or "fixed-point". Further keyword
    arguments set ``SolveOptions`` fields (``tolerance``, ``relaxation``,
    ``freeze_motion_ratio``, ``raise_on_failure`` ...). ``initial`` is a state
    vector (or a previous result) to start from, for continuation.

    Returns a ``fourdof.result.SolveResult``. A point that does not converge
    raises ``ConvergenceError`` (``LimitExceededError`` when the car cannot
    hold it: a saturated axle or a lifted wheel), carrying the flagged result;
    with ``raise_on_failure=False`` the flagged result is returned instead.
    """
    from .result import SolveResult, diagnose_limit

    if options is None:
        options = SolveOptions(method=method, **option_kwargs)
    elif option_kwargs or method != "newton":
        options = replace(options, method=method if method != "newton" else options.method,
                          **option_kwargs)
    op = OperatingPoint.from_any(ay, speed, radius)
    asm = assembly if assembly is not None and assembly.options == options else get_assembly(
        vehicle, options)
    t0 = time.perf_counter()
    if initial is None:
        X0 = asm.initial_state(op)
    elif hasattr(initial, "state"):
        X0 = np.array(initial.state, float)
    else:
        X0 = np.array(initial, float)
    rec = ConvergenceRecord(method=options.method, tolerance=options.tolerance)
    if initial is not None:
        try:
            asm.evaluate(X0, op)
        except KinematicsError:
            X0 = asm.initial_state(op)
    if options.method == "newton":
        X, det = _newton(asm, op, X0, rec)
    else:
        X, det = _fixed_point(asm, op, X0, rec)
    rec.wall_time_s = time.perf_counter() - t0
    result = SolveResult.build(asm, op, X, rec, details=det)  # records the final residuals
    limit = diagnose_limit(asm, op, X, result)
    if limit:
        result.limit_causes.extend(limit)
        result.converged = False
        if not rec.message:
            rec.message = "; ".join(limit)
    if not result.converged and options.raise_on_failure:
        cls = LimitExceededError if result.limit_causes else ConvergenceError
        why = "; ".join(result.limit_causes) or rec.message or "did not converge"
        raise cls(f"the point at {op.lateral_acceleration_m_s2 / G0:.3f} g "
                  f"({op.speed_m_s:.2f} m/s, R {op.radius_m:.1f} m) was not solved: {why}",
                  result=result)
    return result


# re-exported: the batch solver is part of the solver's API
from .batch import BatchResult, solve_batch  # noqa: E402

__all__ = ["Assembly", "BatchResult", "ConvergenceRecord", "OperatingPoint", "SolveOptions",
           "get_assembly", "solve", "solve_batch"]
