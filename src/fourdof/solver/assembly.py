"""The assembly: the vehicle's blocks wired together, one named array to the next.

``Assembly.evaluate`` is a model chain. It owns no equation: each step calls
the block that owns it and hands its named outputs to the next block::

    state (STATE layout)
      -> roll.wheel_travel_rows                  heave, roll, tyre deflection -> travel
      -> kinematics (AxleKinematics)             travel -> camber, steer, y_cp, IR, force lines
      -> balance.wheel_slip                      steer input, body slip, yaw rate -> slip angles
      -> kinematics.wheel.wheel_angles           body camber, roll -> tyre inclination
      -> tyre (TireModel)                        slip, inclination, load -> Fy, Mz
         (tire.drive: a_x != 0, drive = "combined")
                                                 the x balance's demand, its share per wheel
                                                 (brakes / powertrain) -> κ, Fx, combined Fy
      -> balance.vehicle_forces                  vehicle frame; ΣFy - m a cos β, ΣMz
      -> roll.suspension_loads                   link forces, jacking (geometric), unsprung
         (roll.longitudinal_*: a_x, Fx)            the same through the side-view reaction lines
      -> springs.elastic_rows                    travel, IR -> elastic wheel forces
      -> springs.elements (each axle's)          travel -> third spring... wheel forces
      -> chassis.torsion_moments, roll.body_residuals, chassis.roll_residuals
                                                 heave, pitch and each half-body's roll
                                                 balance; Fz = static + dQ + J + U

The blocks' hot equations are compiled kernels on rows (``fourdof.<block>.kernels``);
their per-setup constants are laid out once (``kernel_layout``).
Every residual sits at its family's index of ``fourdof.solver.state.STATE``. Parameters
are plain attributes; a batch of setups (``fourdof.setups``) gives the same
attributes a leading setup axis and runs this same chain.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .. import balance, brakes, chassis, powertrain, roll, springs
from ..conventions import CORNERS, G0, SIDE_SIGN
from ..errors import InputError, KinematicsError
from ..kinematics import anti, wheel
from ..kinematics.base import CH, static_state
from ..per_setup import number_or_per_setup as _number
from ..per_setup import side_by_side
from ..registry import reused
from ..tire import drive
from ..tire.base import TireForces
from . import constants, start
from .kernel_layout import (
    NO_MATRICES,
    NO_ROWS,
    KernelConstants,
    flags,
    kernel_constants,
    pair_matrices,
    row_matrix,
    row_values,
)
from .options import OperatingPoint, SolveOptions
from .state import STATE
from .tyres import TireGroup, group_tire_forces, tire_groups

__all__ = ["Assembly", "TireGroup", "get_assembly", "group_tire_forces", "linkage_steer", "tire_groups"]


class Assembly:
    """The vehicle's blocks wired together; parameters precomputed once per vehicle and options."""

    def __init__(self, vehicle, options: SolveOptions | None = None) -> None:
        self.vehicle = vehicle
        self.options = options or SolveOptions()
        v = vehicle
        o = self.options
        kin_f, kin_r = v.front.kinematics, v.rear.kinematics
        if o.freeze_motion_ratio:
            kin_f, kin_r = kin_f.frozen_motion_ratio(), kin_r.frozen_motion_ratio()
        self.kin = (kin_f, kin_r)
        self.axles = (v.front, v.rear)
        self.aero = v.aero
        self.steered = (v.front.steered, v.rear.steered)
        self.linkage_steer, self.parametric_steer = linkage_steer(self.kin, self.steered,
                                                                  v.source_file)
        self.ackermann = v.steering.ackermann
        # a batch's per-setup static alignment, added to the kinematics' channels (None: none)
        self.alignment_offset = tuple(a.alignment_offset for a in self.axles)
        st0 = [static_state(k) for k in self.kin]
        self.static_kin = st0
        # the body's constants: masses, loads, positions, tyre rates (a batch of setups that
        # changes none of these shares them, ``fourdof.registry.reusing_values``)
        body = reused((v.mass, st0[0], st0[1]),
                      ("body constants", v.source_file, v.wheelbase_m,
                       v.chassis_torsional_stiffness_N_m_per_rad,
                       *((a.x_m, a.track_m, *a.tire_vertical_rate_N_per_m) for a in self.axles)),
                      lambda: constants.body_constants(v, st0))
        for name, value in body.items():
            setattr(self, name, value)
        q_s = self.Q_static
        # the axles' own (not frozen) kinematics at static, for the springs block
        st_axle = (st0 if not o.freeze_motion_ratio
                   else [static_state(a.kinematics) for a in self.axles])
        # the spring preloads carry the static sprung loads through the static installation
        # Jacobian, so setups that share the axle's kinematics and loads share them
        self.preload, self.Q0_gen = [], []
        for i, a in enumerate(self.axles):
            q_i = q_s[..., 2 * i:2 * i + 2]
            pre, q0 = reused((a.kinematics, st_axle[i], st0[i]),
                             ("spring preloads", q_i.shape, q_i.tobytes()),
                             lambda a=a, q_i=q_i, i=i: constants.spring_preloads(
                                 a, q_i, st_axle[i], st0[i]))
            self.preload.append(pre)
            self.Q0_gen.append(q0)
        # each axle's springs-block constants (shared by setups that share the axle)
        per_axle = [reused((a, st_axle[i], self.preload[i], self.Q0_gen[i]), "axle constants",
                           lambda a=a, i=i: constants.axle_constants(
                               a, self.preload[i], self.Q0_gen[i], st_axle[i]))
                    for i, a in enumerate(self.axles)]
        self.elastic = [c[0] for c in per_axle]
        # each axle's registered elastic elements (``springs.elements``: a third spring...)
        self.axle_elements = [springs.axle_elements(a) for a in self.axles]
        self.tire_groups = reused(
            tuple(t for a in self.axles for t in a.tires),
            ("tyre groups", v.source_file, *(p for a in self.axles for p in a.pressure_Pa)),
            lambda: tire_groups(self.axles, v.source_file))
        C0 = np.zeros(np.shape(self.Fz_static))  # (4,), or (N, 1, 4) per setup
        for g in self.tire_groups:
            fz_g = self.Fz_static[..., g.idx]
            C0[..., g.idx] = reused((g.tire,), ("static cornering stiffness", fz_g.shape,
                                                 fz_g.tobytes()),
                                    lambda t=g.tire, f=fz_g: np.abs(t.cornering_stiffness(
                                        f, np.zeros(f.shape))))
        self._static_cornering_stiffness = C0
        # the longitudinal plane's constants (brakes, drive, reaction lines), built on first
        # use: where the option asks for the drive that holds speed, now
        self._lon = None
        # (tyre model, mirror sign, pressure) per corner, for scalar calls
        self._corner_tyres = [None] * 4
        for g in self.tire_groups:
            for i, sign in zip(g.idx.tolist(), g.sign.tolist(), strict=True):
                self._corner_tyres[i] = (g.tire, float(sign), self.axles[i // 2].pressure_Pa[i % 2])
        self.pressure = [a.pressure_Pa[j] for a in self.axles for j in range(2)]
        self._static_heave_rate = side_by_side(*(c[2] for c in per_axle))
        self._static_roll = (
            np.maximum(side_by_side(*(c[1]["roll_stiffness_N_m_per_rad"] for c in per_axle)),
                       1.0),
            side_by_side(*(_number(st.roll_centre_height_m) for st in st0)))
        self._aero_cache: dict[float, tuple] = {}
        # the aero map at the solved ride heights (options.aero = "map"), else None
        self._aero_map = _aero_map(vehicle, self.options)
        if self.options.drive == "combined":
            self._longitudinal_plane()

    # -- the tyre block, called per group of corners ------------------------------------
    def tire_forces(self, alpha, gamma, fz):
        """Fy and Mz of the four corners (..., 4) in each tyre's ISO-W frame."""
        return group_tire_forces(self.tire_groups, alpha, gamma, fz, self.options.aligning_moment)

    def axle_channels(self, travel, delta=None, static: bool = False):
        """The kinematics block of each axle at the corners' travel (..., 4): AxleChannels.

        An axle that steers through its linkage (``linkage_steer``) is evaluated at the rack
        travel of the road-wheel angle ``delta`` [rad]: its steer channel is then each
        wheel's whole steer (Ackermann, steer camber and bump steer from the geometry).
        With ``static`` (kinematics "static": camber and force lines held at static) such an
        axle keeps every channel at static ride and rack 0 except the wheels' steer, which
        still comes from the rack through the tie rods.
        """
        out = []
        for i in range(2):
            tl, tr = travel[..., 2 * i], travel[..., 2 * i + 1]
            if not self.linkage_steer[i]:
                ch = self.kin[i].evaluate_channels(tl, tr)
            else:
                ch = self.kin[i].evaluate_channels_at_road_wheel_angle(tl, tr, delta)
                if static:
                    steer = ch.values[..., CH.steer]
                    ch = self.kin[i].evaluate_channels(tl, tr)
                    ch.values[..., CH.steer] = steer
            off = self.alignment_offset[i]
            out.append(ch if off is None else replace(ch, values=ch.values + off))
        return out

    def elastic_forces(self, i: int, ch, travel):
        """The springs & bars block of axle ``i``: total elastic wheel force change [N] (..., 2)."""
        return springs.elastic_total_from(self.elastic[i], ch, travel)

    def elastic_parts(self, i: int, ch, travel):
        """The springs & bars block's parts (spring, bar, bump stop) of axle ``i`` [N]."""
        return springs.elastic_parts_from(self.elastic[i], ch, travel)

    def element_forces(self, i: int, travel, channels=None):
        """Axle ``i``'s registered elements' wheel forces [N] at the corners' travel (..., 4)
        and the axle's kinematic channels: {element key: (left, right)}."""
        return {el.key: el.wheel_forces(travel[..., 2 * i], travel[..., 2 * i + 1], channels)
                for el in self.axle_elements[i]}

    def _add_element_forces(self, travel, chs, dq) -> None:
        """Add every axle's registered elements' wheel forces to the elastic forces ``dq``
        (..., 4) [N], in place (the one place the elements meet the chain)."""
        for i in range(2):
            for q_l, q_r in self.element_forces(i, travel, chs[i]).values():
                dq[..., 2 * i] += q_l
                dq[..., 2 * i + 1] += q_r

    def corner_slice(self, name: str, i: int):
        """Axle ``i``'s (left, right) pair of the per-corner parameter ``name``."""
        return getattr(self, name)[..., 2 * i:2 * i + 2]

    def _pair_constants(self):
        """The chassis stiffness with an axle axis, both axles' springs & bars constants in one
        (``springs.axle_pair``) and the rigid chassis' moment scale [N m/rad], for the
        blocks' whole-array calls (built on first use from this assembly's own attributes,
        so a stack of setups gets its own)."""
        c = self.__dict__.get("_pairs")
        if c is None:
            k = self.k_ch  # a number, or (N, 1) over a stack: then with an axle axis
            c = self.__dict__["_pairs"] = (k if np.ndim(k) == 0 else np.asarray(k)[..., None],
                                           springs.axle_pair(*self.elastic), self.W * self.L)
        return c

    def _kernel_constants(self) -> KernelConstants:
        """The blocks' per-setup parameters in the kernels' rows layout (``kernel_layout``),
        built on first use from this assembly's attributes (a stack's from its own)."""
        c = self.__dict__.get("_kernel_c")
        if c is None:
            c = self.__dict__["_kernel_c"] = kernel_constants(
                self, roll.half_body_weight_terms(self.m_half, self.y_cg_half, G0))
        return c

    def _row_values(self, *values):
        """``kernel_layout.row_values`` with this assembly's cache of single points."""
        return row_values(self.__dict__.setdefault("_rows_c", {}), values)

    # -- the chain --------------------------------------------------------------------
    def evaluate(self, X, op: OperatingPoint, *, full: bool = False):
        """Residuals (..., N) in physical units at states X (..., N); with ``full`` the details.

        The layout of X and of the residuals is ``fourdof.solver.state.STATE``.
        """
        o = self.options
        X = np.asarray(X, float)
        delta, beta = X[..., STATE.steer], X[..., STATE.body_slip]
        phi = X[..., STATE.roll]
        Fz = X[..., STATE.loads]
        a = op.lateral_acceleration_m_s2
        V = op.speed_m_s
        r = op.yaw_rate_rad_s
        body_on = o.loads == "full"
        kin_on = o.kinematics == "full"
        lead = delta.shape
        shape4 = lead + (4,)
        X2 = X.reshape(-1, STATE.size)
        nr = X2.shape[0]
        kc = self._kernel_constants()
        v_rows, r_rows, a_rows = self._row_values(V, r, a)
        # roll block's travel (heave, roll, tyre deflection), then the kinematics block
        travel = np.empty((nr, 4))
        roll.wheel_travel_rows(X2[:, STATE.heave], X2[:, STATE.roll], X2[:, STATE.loads],
                               kc.fz_static, kc.y0, kc.compliance, travel)
        travel = travel.reshape(shape4)
        travel_k = travel if kin_on else np.zeros(travel.shape)
        chs = self.axle_channels(travel_k, delta, static=not kin_on)
        kv = np.concatenate([chs[0].values, chs[1].values], -2)  # (..., 4 corners, CH.size)
        k3 = kv.reshape(nr, 4, kv.shape[-1])
        y_cp = kv[..., CH.cp_y]
        y_rows = k3[:, :, CH.cp_y]
        # balance block: each wheel's steer, its rotation and slip angle
        steer, cos_s, sin_s, alpha = np.empty((4, nr, 4))
        balance.wheel_slip(X2[:, STATE.steer], X2[:, STATE.body_slip], v_rows, r_rows, kc.x,
                           y_rows, k3[:, :, CH.steer], kc.track_front, kc.wheelbase, kc.ackermann,
                           *self.parametric_steer, steer, cos_s, sin_s, alpha)
        steer, alpha = steer.reshape(shape4), alpha.reshape(shape4)
        camber, gamma = np.empty((2, nr, 4))
        wheel.wheel_angles(k3[:, :, CH.camber], X2[:, STATE.roll], body_on, camber, gamma)
        camber, gamma = camber.reshape(shape4), gamma.reshape(shape4)
        # aero: constant coefficients, or the map at the ride heights (static + heave)
        if self._aero_map is None:
            df, dr_ = self._downforce(V)
            drag, aero_clamped = None, False
        else:
            amap, rh0 = self._aero_map
            f = amap.forces_N(np.broadcast_to(np.asarray(V, float), lead),
                              rh0[0] + X[..., STATE.heave_front], rh0[1] + X[..., STATE.heave_rear])
            df, dr_, drag = f.front_N, f.rear_N, f.drag_N
            aero_clamped = f.clamped
        # tyre block
        fz_t = np.maximum(Fz, 0.0)
        fy, mz = self.tire_forces(alpha, gamma, fz_t)
        a_t = op.longitudinal_acceleration_m_s2
        lon = None
        if self.options.drive == "combined" or (
                a_t != 0.0 if type(a_t) is float else np.any(a_t != 0.0)):
            # the longitudinal plane: the x balance's demand shared by the brakes or the
            # differential, each wheel's slip ratio for its share (``tire.drive``)
            lon = self._longitudinal_forces(alpha, gamma, fz_t, steer, fy, beta, a,
                                            np.broadcast_to(np.asarray(a_t, float), lead), V, r,
                                            drag)
            fx, fy, kappa = lon["fx"], lon["fy"], lon["kappa"]
            fx_rows = np.ascontiguousarray(fx).reshape(nr, 4)
        else:
            fx, kappa, fx_rows = 0.0, None, NO_ROWS
        # balance block: the forces in the vehicle frame, the two balance residuals
        R = np.empty(lead + (STATE.size,))
        R2 = R.reshape(nr, STATE.size)
        (fx_v, fy_v), ay_rows = np.empty((2, nr, 4)), np.empty(nr)
        balance.vehicle_forces(fx_rows, kappa is not None, fy.reshape(nr, 4),
                               mz.reshape(nr, 4), cos_s, sin_s, kc.x, y_rows, kc.mass, a_rows,
                               X2[:, STATE.body_slip], kc.x_cg, kc.y_cg, fx_v, fy_v,
                               R2[:, STATE.lateral_force], R2[:, STATE.yaw_moment], ay_rows)
        if lon is not None:
            # the path acceleration's vehicle-frame components replace the cornering ones
            ax_v, ay_v = balance.vehicle_frame_acceleration(a, lon["a_t"], beta)
            ay_rows[:] = np.broadcast_to(ay_v, lead).reshape(nr)
            m_rows = np.broadcast_to(self.m, lead).reshape(nr)  # a stack: (N, 1) per setup
            R2[:, STATE.lateral_force] = balance.lateral_balance_residual_N(fy_v, m_rows, ay_rows)
            lon["ax_vehicle"] = np.broadcast_to(ax_v, lead)
            # the inertia that pitches the body: the path acceleration's x part, a_t cos β
            # (the centripetal acceleration's x part, -a_n sin β, stays out of the pitch
            # balance as in the lateral plane, so that a_x = 0 answers are the lateral ones)
            lon["ax_pitch"] = np.broadcast_to(lon["a_t"] * np.cos(beta), lead)
            lon["residual_N"] = balance.longitudinal_balance_residual_N(
                fx_v.reshape(shape4), lon["drag_N"], self.m, lon["ax_vehicle"])
        # roll / load-transfer block (with springs & bars and chassis): the lateral force
        # through each corner's links, its jacking load and the unsprung load transfer
        c0, c1 = chs
        jm = (c0.jacking_matrix, c1.jacking_matrix)
        coupled_j = flags(jm[0] is not None, jm[1] is not None)
        f_link, jack, unspr = np.empty((3, nr, 4))
        roll.suspension_loads(fy_v, ay_rows, kc.m_u, k3[:, :, CH.force_line_tan],
                              NO_MATRICES if jm[0] is None and jm[1] is None else pair_matrices(jm, nr),
                              coupled_j, kc.unsprung_coef, f_link, jack, unspr)
        if lon is not None:
            # the tyres' longitudinal forces (their vehicle-x part, Fx cos δ: the lateral
            # forces' x part stays out, as in the lateral plane) through each corner's
            # side-view reaction line
            tan_x = self._reaction_tan(travel_k, fx)
            _, jack_x, unspr_x = roll.longitudinal_suspension_loads(
                fx * np.cos(steer), lon["ax_pitch"], self.m_u, tan_x,
                self._lon["unsprung_coefficient"])
            lon["jacking_N"], lon["unsprung_N"], lon["reaction_tan"] = jack_x, unspr_x, tan_x
            jack += jack_x.reshape(nr, 4)
            unspr += unspr_x.reshape(nr, 4)
        fx_v, fy_v, f_link = fx_v.reshape(shape4), fy_v.reshape(shape4), f_link.reshape(shape4)
        if body_on:
            k_ch, elastic_p, moment_scale = self._pair_constants()
            # both axles' springs & bars in one call, on (rows, 2 axles, 2 sides)
            sj = (c0.spring_jacobian, c1.spring_jacobian)
            bj = (c0.bar_jacobian, c1.bar_jacobian)
            coupled = flags(sj[0] is not None, bj[0] is not None, sj[1] is not None,
                             bj[1] is not None)
            out = np.empty((4, nr, 2, 2))
            springs.elastic_rows(k3.reshape(nr, 2, 2, k3.shape[-1]), travel.reshape(nr, 2, 2),
                                 *springs.elastic_rows_constants(elastic_p),
                                 springs.BUMP_STOP_SMOOTHING_M,
                                 NO_MATRICES if sj[0] is None and sj[1] is None else pair_matrices(sj, nr),
                                 NO_MATRICES if bj[0] is None and bj[1] is None else pair_matrices(bj, nr),
                                 coupled, out)
            dq = out[3].reshape(nr, 4)
            if self.axle_elements[0] or self.axle_elements[1]:
                self._add_element_forces(travel, chs, dq.reshape(shape4))
            # both half-bodies' roll balance: the chassis moment on each half is
            # K (phi_other - phi_own), the block's front moment on (own, other) pairs
            torsion = chassis.torsion_moments(phi, phi[..., ::-1], k_ch)[0]
            rc = np.empty((nr, 2))
            rc[:, 0] = c0.roll_centre_height_m.reshape(-1)
            rc[:, 1] = c1.roll_centre_height_m.reshape(-1)
            rr = np.empty((nr, 2))
            fz_model = np.empty((nr, 4))
            roll.body_residuals(kc.body, dq, jack, unspr, y_rows, X2[:, STATE.roll], rc,
                                np.ascontiguousarray(torsion).reshape(nr, 2), ay_rows,
                                (row_matrix(self.__dict__.setdefault("_rows_c", {}), (df, dr_))
                                 if self._aero_map is None else np.ascontiguousarray(
                                     np.stack([df, dr_], -1).reshape(nr, 2))),
                                R2[:, STATE.vertical_force], R2[:, STATE.pitch_moment], rr,
                                fz_model)
            rr = rr.reshape(lead + (2,))
            if lon is not None:  # the sprung mass's longitudinal inertia in the pitch balance
                R[..., STATE.pitch_moment] += roll.pitch_inertia_moment_N_m(
                    np.sum(self.m_half, axis=-1), lon["ax_pitch"], self.h_s)
            R[..., STATE.roll_moment_front], R[..., STATE.roll_moment_rear] = \
                chassis.roll_residuals(rr[..., 0], rr[..., 1], phi[..., 0], phi[..., 1],
                                       self.rigid, moment_scale)
            dq, jack, unspr = dq.reshape(shape4), jack.reshape(shape4), unspr.reshape(shape4)
            fz_model = fz_model.reshape(shape4)
        else:
            if lon is not None and np.any(lon["a_t"] != 0.0):
                raise InputError("a longitudinal acceleration needs the full load model "
                                 f"(loads = 'full'), found loads = '{o.loads}'", key="loads")
            (R[..., STATE.vertical_force], R[..., STATE.pitch_moment],
             R[..., STATE.roll_moment_front], R[..., STATE.roll_moment_rear]) = \
                roll.held_attitude_residuals(X[..., STATE.heave], phi, self.W, self.L)
            aero = roll.aero_corner_loads(df, dr_)
            if o.loads == "rigid_split":
                fz_model, dq = roll.rigid_split_loads(fy_v, self.cg_height, self.track,
                                                      self.Fz_static, aero)
            else:
                fz_model, dq = roll.static_loads(self.Fz_static, aero, Fz.shape)
            unspr = np.zeros_like(Fz)
            jack = np.zeros_like(Fz)
        np.subtract(Fz, fz_model, out=R[..., STATE.wheel_loads])
        if not full:
            return R
        return R, dict(alpha=alpha, gamma=gamma, camber=camber, steer=steer, fy=fy, fy_v=fy_v,
                       fx_v=fx_v, mz=mz, travel=travel, dq=dq, jack=jack, unsprung=unspr,
                       y_cp=y_cp, Fz=Fz, f_link=f_link, downforce=(df, dr_), channels=chs,
                       fx=np.zeros(fy.shape) if kappa is None else fx, kappa=kappa,
                       ay_vehicle=ay_rows.reshape(lead), longitudinal=lon,
                       drag_N=self.aero.drag_N(V) if drag is None else drag,
                       aero_map_clamped=aero_clamped)

    def _longitudinal_plane(self) -> dict:
        """The longitudinal plane's constants, built on first use: each wheel's brake share
        (``brakes``), the drive (``powertrain``; without a ``[drive]`` section an open
        differential on the driven axles with no power limit), the driven tyres' radius, each
        axle's side-view reaction lines (``kinematics.anti``) and the unsprung longitudinal
        load transfer (``roll.longitudinal``)."""
        if self._lon is not None:
            return self._lon
        v = self.vehicle
        L, h = (np.unique(np.asarray(q, float)) for q in (self.L, self.cg_height))
        if L.size != 1 or h.size != 1 or not getattr(self, "shares_longitudinal_data", True):
            raise InputError("a longitudinal acceleration (or drive = 'combined') is solved for "
                             "setups that share the wheelbase, CG height, brakes, drive and "
                             "kinematics; this stack does not", key="ax")
        driven = tuple(a.name for a in self.axles if a.driven)
        if self.options.drive == "combined" and not driven:
            raise InputError("drive = 'combined' needs a driven axle ([rear] driven = true)",
                             file=v.source_file, key="driven")
        pt = v.drive
        if pt is None and driven:
            pt = powertrain.Powertrain(driven_axles=driven, peak_power_W=math.inf)
        radius = tuple(sum(a.loaded_radius_m) / 2 for a in self.axles)
        brake_share = v.brakes.front_share if v.brakes is not None else 0.5
        drive_front = 0.0 if pt is None else (1.0 if pt.driven_axles == ("front",) else
                                              0.5 if len(pt.driven_axles) == 2 else 0.0)
        try:
            tables = tuple(anti.corner_reaction_tables(
                a.kinematics, a.name, wheelbase_m=float(L[0]), cg_height_m=float(h[0]),
                brake_front_share=brake_share, drive_front_share=drive_front)
                for a in self.axles)
        except ValueError as exc:
            raise InputError(str(exc), file=v.source_file, key="kinematics") from None
        # the drive's largest tractive force applies where it is finite (a power figure or a
        # torque curve), at the driven tyres' mean loaded radius
        driven_r = [radius[i] for i, a in enumerate(("front", "rear"))
                    if pt is not None and a in pt.driven_axles]
        self._lon = {
            "brakes": v.brakes, "powertrain": pt, "loaded_radius_m": radius, "tables": tables,
            "tractive_limited": pt is not None and math.isfinite(pt.peak_engine_power_W),
            "driven_radius_m": sum(driven_r) / len(driven_r) if driven_r else None,
            "brake_shares": None if v.brakes is None else brakes.wheel_shares(v.brakes),
            "unsprung_coefficient": roll.unsprung_longitudinal_coefficient(
                self.m_u, self.h_u, self.L)}
        return self._lon

    def _wheel_shares(self, lp, braking, fz, yaw_rate, demand, carried):
        """(each wheel's share of the demand, its share of a drive force) (..., 4): the brakes'
        where the demand brakes, the differential's where it drives (``carried``: the rows
        whose tyres carry it)."""
        pt = lp["powertrain"]
        if np.any(braking) and lp["brake_shares"] is None:
            raise InputError("a braking point needs the brakes' balance: add a [brakes] section "
                             "with front_share", file=self.vehicle.source_file, key="brakes")
        if np.any(carried & ~braking) and pt is None:
            raise InputError("a point under drive needs a driven axle ([rear] driven = true, or "
                             "a [drive] section)", file=self.vehicle.source_file, key="driven")
        drive_shares = np.zeros(np.shape(fz))
        if pt is not None:
            drive_shares = powertrain.drive_shares(pt, fz, yaw_rate, demand, lp["loaded_radius_m"])
        if lp["brake_shares"] is None:
            return drive_shares, drive_shares
        return np.where(braking[..., None], lp["brake_shares"], drive_shares), drive_shares

    def _check_longitudinal_tyres(self, corners) -> None:
        """Refuse a longitudinal force at a wheel (``corners``, indices) whose tyre model has
        none (one sentence)."""
        for i in corners:
            tire = self._corner_tyres[i][0]
            if not tire.gives_longitudinal_force:
                raise InputError("a longitudinal force at the tyres (braking, drive, or "
                                 "drive = 'combined') needs a tyre model with a longitudinal "
                                 f"force; found '{tire.name}' at {CORNERS[i]}",
                                 file=self.vehicle.source_file, key="tire")

    def _reaction_tan(self, travel, fx):
        """Each corner's side-view reaction-line slope [-] (..., 4) at its travel [m] and for
        the sign of its longitudinal force (``kinematics.anti.CornerReactionTables``)."""
        out = np.empty(np.shape(travel))
        for i, t in enumerate(self._lon["tables"]):
            out[..., 2 * i], out[..., 2 * i + 1] = t.reaction_tan(
                travel[..., 2 * i], travel[..., 2 * i + 1], fx[..., 2 * i], fx[..., 2 * i + 1])
        return out

    def _longitudinal_forces(self, alpha, gamma, fz, steer, fy, beta, a_n, a_t, V, r,
                             drag=None) -> dict:
        """The wheels' longitudinal forces and their combined-slip lateral forces (..., 4):
        the x balance's demand (``tire.drive.longitudinal_force_demand_N``) shared by the
        brakes (demand < 0) or the differential, each wheel's slip ratio for its share, and
        the flags of what cannot be given (a saturated wheel, the drive's largest tractive
        force, an axle's brake torque limit)."""
        lp = self._longitudinal_plane()
        if drag is None:  # constant coefficients (else the map's, at the ride heights)
            drag = self.aero.drag_N(V)
        pt = lp["powertrain"]
        fy_free, kappa, scale = fy, None, self.W
        # the rows whose tyres carry the demand: a_x != 0, or every row with drive =
        # "combined"; the others (a_x = 0 in a batch with other points) roll free, as alone
        carried = (np.ones(np.shape(a_t), bool) if self.options.drive == "combined"
                   else np.asarray(a_t != 0.0))
        for _ in range(drive.MAX_DEMAND_PASSES):
            demand = drive.longitudinal_force_demand_N(self.m, a_n, a_t, beta, drag, fy, steer)
            braking = np.asarray(demand < 0.0) & carried
            shares, drive_shares = self._wheel_shares(lp, braking, fz, r, demand, carried)
            target = np.where(carried[..., None],
                              drive.wheel_force_targets_N(demand, shares, steer), 0.0)
            # the wheels that carry a share somewhere (the tyre calls are made for these only)
            idx = np.nonzero(np.any(target != 0.0, axis=tuple(range(target.ndim - 1))))[0]
            if kappa is None:
                self._check_longitudinal_tyres(idx)
                kappa = np.zeros(np.shape(target))
            a_i, g_i, fz_i = alpha[..., idx], gamma[..., idx], fz[..., idx]
            k_i, fx_i, sat_i = drive.slip_ratios(
                lambda k, i=idx, a=a_i, g=g_i, f=fz_i: self._corner_fx(i, a, g, f, k),
                target[..., idx], fz_i,
                kappa[..., idx])
            kappa = np.zeros(np.shape(target))
            kappa[..., idx] = k_i
            saturated = np.zeros(np.shape(target), bool)
            saturated[..., idx] = sat_i
            on = target != 0.0
            fx = np.zeros(np.shape(target))
            fx[..., idx] = fx_i  # the tyres' Fx at the slip ratios found
            fx = np.where(on, fx, 0.0)
            fy = np.array(fy_free, float, copy=True)
            fy[..., idx] = np.where(on[..., idx], self._corner_fy(idx, a_i, g_i, fz_i, k_i),
                                    fy[..., idx])
            if np.any(saturated):  # a wheel cannot give its share: this state is past the limit,
                break              # and a closer demand would not change that
            moved = drive.longitudinal_force_demand_N(self.m, a_n, a_t, beta, drag, fy, steer)
            if np.all(np.abs(moved - demand) <= drive.DEMAND_TOLERANCE * scale):
                break
        power_limited = np.zeros(np.shape(demand), bool)
        f_max = np.full(np.shape(demand), np.inf)
        if lp["tractive_limited"]:
            f_max = powertrain.max_tractive_force_N(pt, V, lp["driven_radius_m"]).force_N
            power_limited = carried & ~braking & (demand > f_max)
        brake_limited = np.zeros(np.shape(demand) + (2,), bool)
        if lp["brakes"] is not None:
            brake_limited = braking[..., None] & brakes.axle_torque_limited(
                lp["brakes"], fx, lp["loaded_radius_m"])
        return {"fx": fx, "fy": fy, "kappa": np.where(on, kappa, 0.0), "a_t": a_t,
                "demand_N": demand, "target_N": target, "braking": braking,
                "saturated": saturated, "power_limited": power_limited,
                "brake_limited": brake_limited, "drag_N": drag, "tractive_limit_N": f_max,
                "brake_shares": (None if lp["brake_shares"] is None else
                                 np.broadcast_to(lp["brake_shares"], np.shape(target))),
                "drive_shares": drive_shares}

    def lateral_forces(self, alpha, gamma, fz, kappa=None):
        """Fy (..., 4) of the four tyres; with ``kappa`` the driven wheels' combined-slip Fy."""
        fy, _mz = self.tire_forces(alpha, gamma, fz)
        if kappa is not None and np.any(kappa != 0.0):
            idx = np.arange(4)
            fy = np.where(kappa != 0.0, self._corner_forces(idx, alpha, gamma, fz, kappa).fy, fy)
        return fy

    def _corner_forces(self, idx, a, g, fz, kappa):
        """Fx, Fy of the corners ``idx`` (vehicle-side ISO-W inputs (..., len(idx)); mirrored
        where mounted so)."""
        return TireForces(fx=self._corner_fx(idx, a, g, fz, kappa),
                          fy=self._corner_fy(idx, a, g, fz, kappa), mz=np.zeros(np.shape(a)))

    def _corner_fx(self, idx, a, g, fz, kappa):
        """Fx [N] of the corners ``idx`` (``_corner_forces``' inputs), the tyres' own."""
        fx = np.empty(np.shape(a))
        for j, i in enumerate(np.asarray(idx).tolist()):
            tire, sign, p = self._corner_tyres[i]
            fx[..., j] = tire.longitudinal_force(a[..., j] * sign, g[..., j] * sign, fz[..., j],
                                                 longitudinal_slip=kappa[..., j], pressure=p)
        return fx

    def _corner_fy(self, idx, a, g, fz, kappa):
        """Fy [N] of the corners ``idx`` (``_corner_forces``' inputs), vehicle-side sign."""
        fy = np.empty(np.shape(a))
        for j, i in enumerate(np.asarray(idx).tolist()):
            tire, sign, p = self._corner_tyres[i]
            fy[..., j] = sign * tire.lateral_force(a[..., j] * sign, g[..., j] * sign, fz[..., j],
                                                   longitudinal_slip=kappa[..., j], pressure=p)
        return fy

    def _downforce(self, V):
        if type(V) is not float and np.ndim(V):
            return self.aero.downforce_N(V)
        hit = self._aero_cache.get(V)
        if hit is None:
            if len(self._aero_cache) > 64:
                self._aero_cache.clear()
            hit = self._aero_cache[V] = tuple(float(x) for x in self.aero.downforce_N(V))
        return hit

    def scaled(self, X, op):
        return self.evaluate(X, op) / self.scale

    # -- initial estimate -----------------------------------------------------------
    def initial_state(self, op: OperatingPoint) -> np.ndarray:
        """Start estimate (STATE layout) at one operating point: ``initial_states`` of it."""
        return self.initial_states(op.lateral_acceleration_m_s2, op.speed_m_s, op.radius_m)

    def initial_states(self, A, V, R) -> np.ndarray:
        """Start estimates (``fourdof.solver.start.estimate``): bicycle steer/slip, the roll
        block's linear closed form for roll and load transfer, then steer/slip from the real
        tyres; at lateral accelerations ``A`` [m/s^2], speeds ``V`` [m/s] and radii ``R`` [m]
        (numbers: one state; M points: (M, STATE.size); a stack of setups: (N, M,
        STATE.size)), each exactly as at its point alone."""
        delta, beta, loads, heave, phi = start.estimate(self.start_constants(), A, V, R)
        if not isinstance(delta, np.ndarray):  # one point: plain floats
            X = np.zeros(STATE.size)
            X[STATE.steer], X[STATE.body_slip] = delta, beta
            X[STATE.loads] = loads
            if self.options.loads == "full":
                X[STATE.heave] = heave
                X[STATE.roll_front] = X[STATE.roll_rear] = phi
            return X
        shape = np.broadcast_shapes(*(np.shape(x) for x in (delta, beta, *loads)))
        X = np.zeros(shape + (STATE.size,))
        X[..., STATE.steer] = delta
        X[..., STATE.body_slip] = beta
        X[..., STATE.loads] = np.stack([np.broadcast_to(f, shape) for f in loads], axis=-1)
        if self.options.loads == "full":
            X[..., STATE.heave] = np.stack([np.broadcast_to(h, shape) for h in heave], -1)
            X[..., STATE.roll_front] = phi
            X[..., STATE.roll_rear] = phi
        return X

    def start_constants(self) -> start.StartConstants:
        """What the start estimate reads of this assembly (built on first use from its own
        attributes, so a stack of setups gets its own, per setup)."""
        c = self.__dict__.get("_start_c")
        if c is None:
            c = self.__dict__["_start_c"] = start.StartConstants(
                loads=self.options.loads, static_load_N=_columns(self.Fz_static),
                cornering_stiffness_N_per_rad=_columns(self._static_cornering_stiffness),
                weight_N=_number(self.W), mass_kg=_number(self.m), wheelbase_m=_number(self.L),
                cg_height_m=_number(self.cg_height),
                front_share=_number((np.reshape(self.x_cg, np.shape(self.L))
                                     - np.asarray(self.x)[..., 2].reshape(np.shape(self.L)))
                                    / self.L),
                downforce=self._downforce, heave_rate_N_per_m=_columns(self._static_heave_rate),
                roll=dict(half_mass_kg=self.m_half, sprung_cg_height_m=self.h_s,
                          roll_stiffness_N_m_per_rad=self._static_roll[0],
                          roll_centre_height_m=self._static_roll[1],
                          tyre_roll_stiffness_N_m_per_rad=self._tyre_roll_stiffness,
                          unsprung_axle_kg=2 * self.m_u[..., 0::2],
                          unsprung_cg_height_m=self.h_u, track_m=self.track),
                track_m=_columns(self.track), wheels=self._start_wheels())
        return c

    def _start_wheels(self) -> tuple:
        """Per corner (lateral force call, mirror sign, static steer [rad], static camber
        [rad], side sign, pressure [Pa] or None), for the start's tyre calls."""
        st = self.static_kin
        out = []
        for i in range(4):
            cs = (st[i // 2].left, st[i // 2].right)[i % 2]
            tire, sign, p = self._corner_tyres[i]
            steer, camber = cs.steer_rad, cs.camber_rad
            off = self.alignment_offset[i // 2]
            if off is not None:  # one value per setup: (N, 1)
                camber, steer = camber + off[..., i % 2, 0], steer + off[..., i % 2, 1]
            out.append((tire.lateral_force, sign, _number(steer), _number(camber),
                        float(SIDE_SIGN[i]), p))
        return tuple(out)


def linkage_steer(kin, steered, source_file=None) -> tuple[tuple, tuple]:
    """Per axle, (steers through its linkage, steers by the parametric Ackermann form).

    A steered axle whose kinematics steer each wheel through its tie rod
    (``steers_through_linkage``, hardpoint corners) has its travel x rack grid built here,
    once per assembly; every other steered axle keeps ``balance.wheel_steer_front``.
    """
    link = tuple(bool(steered[i] and getattr(kin[i], "steers_through_linkage", False))
                 for i in range(2))
    for i in range(2):
        if link[i]:
            try:
                kin[i].prepare()
            except KinematicsError as exc:  # the geometry cannot reach the rack range
                raise InputError(f"the steer grid cannot be built: {exc}", file=source_file,
                                 key=f"{('front', 'rear')[i]}.kinematics.rack_range_mm") from None
    return link, tuple(bool(steered[i] and not link[i]) for i in range(2))


def _aero_map(vehicle, options: SolveOptions):
    """(the vehicle's ``AeroMap``, its static (front, rear) ride heights [m]) where the options
    ask for the map; None for constant coefficients. A map needs the full load model and the
    axles' static ride heights (one sentence otherwise)."""
    if options.aero != "map":
        return None
    if vehicle.aero_map is None:
        raise InputError("aero = 'map' needs an [aero.map] table in the vehicle file",
                         file=vehicle.source_file, key="aero.map")
    if options.loads != "full":
        raise InputError(f"aero = 'map' needs the full load model (loads = 'full'), found "
                         f"loads = '{options.loads}'", key="aero")
    rh = []
    for a in (vehicle.front, vehicle.rear):
        sides = a.ride_height_m  # (left, right) [m]
        if any(h is None for h in sides):
            raise InputError(f"aero = 'map' needs the static ride heights: {a.name}."
                             "ride_height_m is not given", file=vehicle.source_file,
                             key=f"{a.name}.ride_height_m")
        rh.append(0.5 * (sides[0] + sides[1]))  # the axle's centreline ride height
    return vehicle.aero_map, (float(rh[0]), float(rh[1]))


def get_assembly(vehicle, options: SolveOptions) -> Assembly:
    """The vehicle's assembly for these options, built once and kept in the vehicle's cache.

    ``Vehicle.solver_cache`` is a per-instance dict that ``Vehicle.replace`` does not copy,
    so a changed car never meets an assembly of the old one.
    """
    cache = vehicle.solver_cache
    asm = cache.get(options)
    if asm is None:
        asm = cache[options] = Assembly(vehicle, options)
    return asm


def _columns(a) -> list:
    """The last axis of ``a`` as a list: plain floats for one car, per-setup (N, 1) arrays
    for a stack."""
    a = np.asarray(a, float)
    return a.tolist() if a.ndim == 1 else [a[..., k] for k in range(a.shape[-1])]
