"""The result of one solved point: every output with its unit, and its convergence record.

``SolveResult.to_dict()`` gives the documented JSON structure (keys binding);
``summary()`` the force-path text a race engineer reads (the lesson's final
check); ``to_pandas()`` a one-row tidy frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import balance, chassis, roll, springs
from ..conventions import AXLES, CORNERS, G0
from ..kinematics.base import CH
from ..tire import drive as tire_drive
from .diagnosis import diagnose
from .state import RESIDUAL_FAMILIES, STATE

__all__ = ["MODEL_SCOPE", "RESIDUAL_FAMILIES", "SolveResult", "diagnose_limit",
           "flatten", "force_path_summary"]

RAD2DEG = 180.0 / math.pi

MODEL_SCOPE = (
    "steady state only: no dampers, no transient turn-in, no time response, no driver model",
    "quasi-steady braking and drive (a_x): the brake balance and the differential share the "
    "longitudinal force, each wheel at the slip ratio that gives its share; at a_x = 0 the "
    "drive force that holds speed is reported (carried by the driven tyres only when drive = "
    "'combined')",
    "no bushing compliance, no compliance steer; drag's pitching moment is in the aero's "
    "front/rear downforce split",
    "constant aero coefficients: no ride-height or attitude sensitivity",
)
CONSTANT_AERO = MODEL_SCOPE[-1]
MAPPED_AERO = ("aero from the ride-height map at the solved front and rear ride heights "
               "(static + heave); no roll or yaw sensitivity")


_VIEWS = ("body", "corners", "axles", "balance", "notes")


def _lazy(name: str, doc: str) -> property:
    """A table of the result, built (with the others) on first read; settable."""

    def get(self):
        return self._view(name)

    def put(self, value) -> None:
        self._view(name)
        self._views[name] = value

    return property(get, put, doc=doc)


@dataclass(repr=False)
class SolveResult:
    """One solved steady-state point. All values SI unless the key names another unit.

    ``body``, ``corners``, ``axles``, ``balance`` and ``notes`` are built from the
    solution's details on first read (a solve that only checks convergence or limits
    never pays for them); they read, print and serialise as stored fields do.
    """

    vehicle: str
    operating_point: dict
    converged: bool
    convergence: object  # ConvergenceRecord
    state: np.ndarray
    limits: list[str] = field(default_factory=list)
    limit_causes: list[str] = field(default_factory=list)
    options: dict = field(default_factory=dict)
    details: dict = field(default_factory=dict)
    # (assembly, operating point, residuals) the tables are built from, until they are
    _source: tuple | None = field(default=None, compare=False)
    _views: dict | None = field(default=None, compare=False)

    body = _lazy("body", "Body outputs: steer, body slip, roll, heave, pitch, yaw rate "
                 "[deg, m, deg/s], chassis torque [N m], rack travel [m] where steered so.")
    corners = _lazy("corners", "Per-corner outputs (FL, FR, RL, RR), SI unless the key says.")
    axles = _lazy("axles", "Per-axle outputs (front, rear): force, roll stiffness, load "
                  "transfer, roll centre, downforce (SI unless the key says).")
    balance = _lazy("balance", "The force and moment balance at the solution [N, N m].")
    notes = _lazy("notes", "Sentences on tyre inputs outside a model's fitted range.")

    # -- construction ---------------------------------------------------------------
    @classmethod
    def build(cls, asm, op, X, rec, details=None) -> SolveResult:
        """The result at state X from the blocks' outputs there.

        ``details`` = (residuals, the blocks' named outputs) where the solver already
        evaluated X; otherwise the assembly evaluates it once. The convergence record
        gets its residuals here; the tables (``_VIEWS``) are built from ``details`` when
        first read, so the arrays in them must not be changed afterwards (the limit
        diagnosis reads them later too).
        """
        R, d = details if details is not None else asm.evaluate(X, op, full=True)
        rec.residuals = STATE.residuals_as_dict(R)
        rec.max_scaled_residual = float(np.abs(R / asm.scale).max())
        limits = list(MODEL_SCOPE)
        if asm.options.aero == "map":
            limits[limits.index(CONSTANT_AERO)] = MAPPED_AERO
        if not asm.options.aligning_moment:
            limits.append("tyre aligning moments are not in the yaw balance")
        o = asm.options
        return cls(
            vehicle=asm.vehicle.name, operating_point={
                "lateral_acceleration_m_s2": op.lateral_acceleration_m_s2,
                "lateral_acceleration_g": op.lateral_acceleration_m_s2 / G0,
                "speed_m_s": op.speed_m_s, "radius_m": op.radius_m,
                "longitudinal_acceleration_m_s2": op.longitudinal_acceleration_m_s2,
                "longitudinal_acceleration_g": op.longitudinal_acceleration_m_s2 / G0},
            converged=bool(rec.converged), convergence=rec, state=np.array(X, float),
            limits=limits,
            options={"method": o.method, "loads": o.loads, "drive": o.drive, "aero": o.aero,
                     "kinematics": o.kinematics, "freeze_motion_ratio": o.freeze_motion_ratio,
                     "relaxation": o.relaxation},
            details=dict(d), _source=(asm, op, R),
        )

    def _view(self, name: str):
        """The table ``name``; all of them are built on the first call."""
        if self._views is None:
            asm, op, R = self._source
            self._views = _tables(asm, op, self.state, R, self.details)
            self._source = None
        return self._views[name]

    def __repr__(self) -> str:
        shown = ("vehicle", "operating_point", "converged", "convergence", "state", "body",
                 "corners", "axles", "balance", "limits", "limit_causes", "notes", "options")
        return f"SolveResult({', '.join(f'{k}={getattr(self, k)!r}' for k in shown)})"

    # -- views ------------------------------------------------------------------------
    @property
    def lateral_acceleration_m_s2(self) -> float:
        return self.operating_point["lateral_acceleration_m_s2"]

    def to_dict(self, *, history: bool = True) -> dict:
        conv = self.convergence.to_dict()
        if not history:
            conv.pop("history", None)
        # a straight has no radius and no lateral load-transfer share: null, not inf / NaN
        op = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
              for k, v in self.operating_point.items()}
        bal = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
               for k, v in self.balance.items()}
        return {
            "vehicle": self.vehicle,
            "operating_point": op,
            "converged": self.converged,
            "convergence": conv,
            "body": dict(self.body),
            "corners": {k: dict(v) for k, v in self.corners.items()},
            "axles": {k: dict(v) for k, v in self.axles.items()},
            "balance": bal,
            "limits": list(self.limit_causes) + list(self.limits),
            "limit_causes": list(self.limit_causes),
            "notes": list(self.notes),
            "options": dict(self.options),
        }

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame([flatten(self)])

    def summary(self) -> str:
        return force_path_summary(self)


def _tables(asm, op, X, R, d: dict) -> dict:
    """The result's tables at state X from the blocks' outputs ``d`` there (residuals R):
    body, corners, axles, balance and the tyres' range notes. Adds the springs block's
    breakdown of the elastic forces to ``d`` as ``d["elastic"]``."""
    corners = {}
    chs = d["channels"]  # the kinematics block's packed state at the solution
    # the springs & bars block's breakdown of the elastic forces (spring, bar, stop)
    elastic = ([asm.elastic_parts(i, chs[i], d["travel"][2 * i:2 * i + 2]) for i in range(2)]
               if asm.options.loads == "full" else [None, None])
    d["elastic"] = elastic
    # plain Python lists once (cheaper than a float() per element): one array of the
    # per-corner outputs, one of the angles
    keys = ("Fz", "fy", "fy_v", "mz", "travel", "jack", "dq", "y_cp", "fx", "unsprung")
    L = dict(zip(keys, np.array([d[k] for k in keys], float).reshape(len(keys), 4).tolist(),
                 strict=True))
    kappa = ([0.0] * 4 if d.get("kappa") is None
             else np.asarray(d["kappa"], float).tolist())
    angles = ("alpha", "camber", "gamma", "steer")
    deg = dict(zip(angles, (np.array([d[k] for k in angles], float).reshape(4, 4)
                            * RAD2DEG).tolist(), strict=True))
    parts = [None if el is None else
             np.array([el.spring, el.bar, el.bump_stop], float).reshape(3, 2).tolist()
             for el in elastic]
    cvs = [ch.values.reshape(2, -1).tolist() for ch in chs]
    fz_static = asm.Fz_static.tolist()
    lon = d.get("longitudinal")
    zeros = [0.0] * 4
    jack_x, unspr_x, tan_x = ((zeros, zeros, zeros) if lon is None else
                              (np.asarray(lon[k], float).reshape(4).tolist()
                               for k in ("jacking_N", "unsprung_N", "reaction_tan")))
    for i, name in enumerate(CORNERS):
        ax, j = divmod(i, 2)
        cv = cvs[ax][j]
        axle = asm.axles[ax]
        ir = cv[CH.spring_ir]
        k = axle.springs[j].rate_N_per_m
        el = parts[ax]
        corners[name] = {
            "normal_load_N": L["Fz"][i],
            "load_change_N": L["Fz"][i] - fz_static[i],
            "lateral_force_N": L["fy"][i],
            "lateral_force_vehicle_N": L["fy_v"][i],
            "longitudinal_force_N": L["fx"][i],
            "longitudinal_slip": kappa[i],
            "aligning_moment_N_m": L["mz"][i],
            "slip_angle_deg": deg["alpha"][i],
            "camber_deg": deg["camber"][i],
            "inclination_deg": deg["gamma"][i],
            "steer_deg": deg["steer"][i],
            "wheel_travel_m": L["travel"][i],
            "installation_ratio": ir,
            "bar_installation_ratio": cv[CH.bar_ir],
            "wheel_rate_N_per_m": springs.wheel_rate(k, ir),
            "jacking_force_N": L["jack"][i],
            "longitudinal_jacking_force_N": jack_x[i],
            "reaction_line_tan": tan_x[i],
            "brake_share": (0.0 if lon is None or lon["brake_shares"] is None
                            else float(lon["brake_shares"][i])),
            "drive_share": 0.0 if lon is None else float(np.reshape(lon["drive_shares"], 4)[i]),
            "elastic_force_N": L["dq"][i],
            "spring_force_change_N": el[0][j] if el is not None else 0.0,
            "bar_force_N": el[1][j] if el is not None else 0.0,
            "bump_stop_force_N": el[2][j] if el is not None else 0.0,
            "contact_patch_y_m": L["y_cp"][i],
            "tire_model": axle.tires[j].name,
            "pressure_Pa": (axle.pressure_Pa[j] if axle.pressure_Pa[j] is not None
                            else axle.tires[j].inflation_pressure_Pa),
        }
    # the registered elastic elements' wheel forces (a third spring...), per corner: a key
    # on all four corners where either axle has the element (0 on an axle without)
    travel = np.asarray(d["travel"], float)
    for ax in range(2):
        for key, q in asm.element_forces(ax, travel, chs[ax]).items():
            for i, name in enumerate(CORNERS):
                corners[name].setdefault(f"{key}_force_N", 0.0)
                if i // 2 == ax and asm.options.loads == "full":
                    corners[name][f"{key}_force_N"] = float(q[i % 2])
    axles = {}
    for ax, name in enumerate(AXLES):
        sl = slice(2 * ax, 2 * ax + 2)
        ch = chs[ax]
        split = roll.load_transfer_split(L["Fz"][sl], fz_static[sl], L["jack"][sl],
                                         L["dq"][sl], L["unsprung"][sl])
        ks = springs.roll_stiffness(asm.axles[ax], ch)
        fy_ax = L["fy_v"][sl]
        axles[name] = {
            "lateral_force_N": fy_ax[0] + fy_ax[1],
            "roll_stiffness_N_m_per_deg": ks["total"] / RAD2DEG,
            "spring_roll_stiffness_N_m_per_deg": ks["spring"] / RAD2DEG,
            "bar_roll_stiffness_N_m_per_deg": ks["bar"] / RAD2DEG,
            "roll_centre_height_m": float(ch.roll_centre_height_m),
            "roll_centre_lateral_m": float(ch.roll_centre_lateral_m),
            "load_transfer_N": split,
            "track_m": float(asm.axles[ax].track_m),
            "downforce_N": float(d["downforce"][ax]),
            "longitudinal_load_transfer_N": roll.longitudinal_load_transfer_split(
                np.subtract(L["Fz"][sl], fz_static[sl]), d["downforce"][ax], jack_x[sl],
                unspr_x[sl]),
        }
    share = roll.front_load_transfer_share(
        axles["front"]["load_transfer_N"]["total"], axles["rear"]["load_transfer_N"]["total"],
        axles["front"]["track_m"], axles["rear"]["track_m"])
    x = STATE.as_dict(X)
    phi_f, phi_r = x["roll_front"], x["roll_rear"]
    body = {
        "steer_deg": x["steer"] * RAD2DEG,
        "body_slip_deg": x["body_slip"] * RAD2DEG,
        "roll_front_deg": phi_f * RAD2DEG,
        "roll_rear_deg": phi_r * RAD2DEG,
        "heave_front_m": x["heave_front"],
        "heave_rear_m": x["heave_rear"],
        "pitch_deg": float((x["heave_rear"] - x["heave_front"]) / asm.L * RAD2DEG),
        "yaw_rate_deg_s": op.yaw_rate_rad_s * RAD2DEG,
        "chassis_torque_N_m": float(chassis.torsion_moments(phi_f, phi_r, asm.k_ch)[0]),
    }
    body.update(_rack_and_steering_wheel(asm, x["steer"]))
    beta = x["body_slip"]
    a = op.lateral_acceleration_m_s2
    a_t = op.longitudinal_acceleration_m_s2
    drag = float(d["drag_N"])  # the aero's: constant coefficients, or the map's
    ax_v, ay_v = (float(q) for q in balance.vehicle_frame_acceleration(a, a_t, beta))
    fx_v = float(np.sum(d["fx_v"]))
    fy_sum = float(np.sum(d["fy_v"]))
    # the drive force that holds speed: the x balance with the free-rolling forces; with
    # drive = "combined" the driven tyres carry it and the x residual shows how well
    drive = float(tire_drive.drive_force_to_hold_speed_N(
        asm.m, a, beta, drag, np.asarray(d["fy"]), np.asarray(d["steer"])))
    x_residual = float(balance.longitudinal_balance_residual_N(d["fx_v"], drag, asm.m, ax_v))
    out = {
        "sum_lateral_force_N": fy_sum,
        "required_lateral_force_N": asm.m * ay_v,
        "sum_yaw_moment_N_m": float(R[STATE.yaw_moment]),
        "sum_normal_load_N": float(np.sum(d["Fz"])),
        "weight_plus_downforce_N": asm.W + float(sum(d["downforce"])),
        "drag_N": drag,
        "drive_force_N": drive,
        "longitudinal_force_residual_N": x_residual if lon is not None else None,
        "sum_longitudinal_force_N": fx_v,
        "required_longitudinal_force_N": asm.m * ax_v + drag,
        "longitudinal_force_demand_N": None if lon is None else float(lon["demand_N"]),
        "tractive_force_limit_N": (None if lon is None or not math.isfinite(lon["tractive_limit_N"])
                                   else float(lon["tractive_limit_N"])),
        "lateral_load_transfer_front_share": share,
        "lateral_acceleration_vehicle_m_s2": float(d["ay_vehicle"]),
        "longitudinal_acceleration_vehicle_m_s2": ax_v,
    }
    notes = []
    if np.any(d.get("aero_map_clamped", False)):
        notes.append("aero map: a ride height lies outside the map; its coefficients are held "
                     "at the map's edge there")
    for i, name in enumerate(CORNERS):
        t = asm.axles[i // 2].tires[i % 2]
        chk = getattr(t, "out_of_range", None)
        if chk is not None:
            try:
                msgs = chk(d["alpha"][i], d["gamma"][i], d["Fz"][i])
            except TypeError:
                msgs = []
            for m in msgs or []:
                notes.append(f"{name}: {m}")
    return {"body": body, "corners": corners, "axles": axles, "balance": out,
            "notes": notes}


def _rack_and_steering_wheel(asm, delta_rad: float) -> dict:
    """``rack_travel_m`` [m] and ``steering_wheel_angle_deg`` where the front wheels steer
    through the linkage: the rack travel that gives the road-wheel angle, and the
    steering-wheel angle from the rack's travel per revolution (or the steering ratio);
    otherwise the steering-wheel angle as the road-wheel angle times the steering ratio,
    where the car gives one (else nothing)."""
    if not asm.linkage_steer[0]:
        ratio = asm.vehicle.steering.steering_ratio
        return {} if not ratio else {"steering_wheel_angle_deg": delta_rad * ratio * 180.0
                                     / math.pi}
    st = asm.kin[0].steer_summary(delta_rad, asm.vehicle.steering.steering_ratio)
    out = {"rack_travel_m": st["rack_travel_m"]}
    if st["steering_wheel_angle_rad"] is not None:
        out["steering_wheel_angle_deg"] = st["steering_wheel_angle_rad"] * 180.0 / math.pi
    return out


def flatten(res: SolveResult) -> dict:
    """One flat, unit-suffixed row of a result (for sweeps' tidy frames)."""
    row = {"lateral_acceleration_g": res.operating_point["lateral_acceleration_g"],
           "lateral_acceleration_m_s2": res.operating_point["lateral_acceleration_m_s2"],
           "speed_m_s": res.operating_point["speed_m_s"],
           "radius_m": res.operating_point["radius_m"], "converged": res.converged,
           "iterations": res.convergence.iterations,
           "max_scaled_residual": res.convergence.max_scaled_residual}
    row.update(res.body)
    for k, v in res.balance.items():
        row[k] = v
    for c, vals in res.corners.items():
        for k, v in vals.items():
            if isinstance(v, int | float):
                row[f"{c}_{k}"] = v
    for a, vals in res.axles.items():
        for k, v in vals.items():
            if isinstance(v, dict):
                for kk, vv in v.items():
                    row[f"{a}_{k.replace('_N', '')}_{kk}_N"] = vv
            else:
                row[f"{a}_{k}"] = v
    return row


def diagnose_limit(asm, op, X, result: SolveResult) -> list[str]:
    """Why a point cannot be held, as sentences (empty if it can).

    The structured causes are ``fourdof.solver.diagnosis.diagnose``; this gives their texts
    for the solver's ``limit_causes``. ``X`` is unused (the result carries its state).
    """
    return [c.text for c in diagnose(asm, op.lateral_acceleration_m_s2, result)]


def force_path_summary(res: SolveResult) -> str:
    """The lesson's final check as text: tyres -> balance -> load-transfer split -> limits."""
    op = res.operating_point
    c = res.convergence
    lines = []
    status = "converged" if res.converged else "NOT CONVERGED"
    lon = res.balance["longitudinal_force_demand_N"] is not None
    ax_g = op.get("longitudinal_acceleration_g", 0.0)
    along = f", a_x {ax_g:+.3f} g" if ax_g else ""
    where = (f"on R {op['radius_m']:.1f} m" if math.isfinite(op["radius_m"]) else
             "on a straight")
    lines.append(f"{res.vehicle}: {op['lateral_acceleration_g']:.3f} g at {op['speed_m_s']:.2f} m/s "
                 f"{where}{along}: {status} ({c.method}, {c.iterations} "
                 f"iterations, max scaled residual {c.max_scaled_residual:.1e}, tolerance "
                 f"{c.tolerance:.0e})")
    if res.limit_causes:
        lines.append("  limit: " + "; ".join(res.limit_causes))
    lines.append("")
    lines.append("Tyres (what each tyre saw and made; slip and inclination in its ISO-W frame)")
    hdr = f"  {'':22s}" + "".join(f"{n:>10s}" for n in CORNERS)
    lines.append(hdr)

    def row(label, key, fmt="{:10.2f}", scale=1.0):
        return f"  {label:22s}" + "".join(fmt.format(res.corners[n][key] * scale) for n in CORNERS)

    lines.append(row("slip angle [deg]", "slip_angle_deg"))
    lines.append(row("camber [deg]", "camber_deg"))
    lines.append(row("inclination [deg]", "inclination_deg"))
    lines.append(row("steer [deg]", "steer_deg", "{:10.3f}"))
    lines.append(row("load [N]", "normal_load_N", "{:10.0f}"))
    lines.append(row("lateral force [N]", "lateral_force_N", "{:10.0f}"))
    if lon:
        lines.append(row("longitudinal force [N]", "longitudinal_force_N", "{:10.0f}"))
        lines.append(row("slip ratio [%]", "longitudinal_slip", "{:10.2f}", 100.0))
    lines.append(row("wheel travel [mm]", "wheel_travel_m", "{:10.1f}", 1e3))
    lines.append(row("installation ratio", "installation_ratio", "{:10.3f}"))
    lines.append(row("wheel rate [N/mm]", "wheel_rate_N_per_m", "{:10.1f}", 1e-3))
    lines.append(row("jacking force [N]", "jacking_force_N", "{:10.0f}"))
    b = res.balance
    lines.append("")
    lines.append("Balance")
    lines.append(f"  ΣFy = {b['sum_lateral_force_N']:.1f} N against m·a·cos β = "
                 f"{b['required_lateral_force_N']:.1f} N; ΣMz = {b['sum_yaw_moment_N_m']:.2e} N·m")
    lines.append(f"  axle forces: front {res.axles['front']['lateral_force_N']:.0f} N, rear "
                 f"{res.axles['rear']['lateral_force_N']:.0f} N")
    lines.append(f"  steer {res.body['steer_deg']:.3f} deg (road wheel), body slip "
                 f"{res.body['body_slip_deg']:.3f} deg, drive force to hold speed "
                 f"{b['drive_force_N']:.0f} N (drag {b['drag_N']:.0f} N)")
    if "rack_travel_m" in res.body:
        sw = res.body.get("steering_wheel_angle_deg")
        lines.append(f"  rack travel {res.body['rack_travel_m'] * 1e3:.2f} mm (front wheels steer "
                     "through the linkage)" + ("" if sw is None else
                                               f", steering wheel {sw:.1f} deg"))
    lines.append(f"  ΣFz = {b['sum_normal_load_N']:.1f} N = weight + downforce "
                 f"{b['weight_plus_downforce_N']:.1f} N")
    if lon:
        lines.append(f"  ΣFx = {b['sum_longitudinal_force_N']:.1f} N against m·a_x + drag = "
                     f"{b['required_longitudinal_force_N']:.1f} N (residual "
                     f"{b['longitudinal_force_residual_N']:.2e} N); the wheels' demand "
                     f"{b['longitudinal_force_demand_N']:.0f} N")
    lines.append("")
    lines.append("Load transfer (half the right-minus-left change, N) = geometric + elastic + unsprung")
    for name in AXLES:
        a = res.axles[name]
        lt = a["load_transfer_N"]
        lines.append(f"  {name:5s}: {lt['total']:8.1f} = {lt['geometric']:8.1f} + {lt['elastic']:8.1f}"
                     f" + {lt['unsprung']:7.1f}   roll centre {a['roll_centre_height_m'] * 1e3:6.1f} mm"
                     f" ({a['roll_centre_lateral_m'] * 1e3:+.1f} mm lateral), roll stiffness "
                     f"{a['roll_stiffness_N_m_per_deg']:.0f} N·m/deg "
                     f"(bar {a['bar_roll_stiffness_N_m_per_deg']:.0f})")
    share = b["lateral_load_transfer_front_share"]
    lines.append("  front share of lateral load transfer: " + (
        f"{100 * share:.1f} %" if math.isfinite(share) else "none (no lateral load transfer)"))
    if lon:
        lt = res.axles["front"]["longitudinal_load_transfer_N"]
        lines.append(f"  longitudinal (front axle's load change less its downforce, N) = geometric "
                     f"+ elastic + unsprung: {lt['total']:.1f} = {lt['geometric']:.1f} + "
                     f"{lt['elastic']:.1f} + {lt['unsprung']:.1f}; pitch "
                     f"{res.body['pitch_deg']:.3f} deg")
    bd = res.body
    lines.append(f"  roll front {bd['roll_front_deg']:.3f} deg, rear {bd['roll_rear_deg']:.3f} deg; "
                 f"chassis torque {bd['chassis_torque_N_m']:.1f} N·m; heave front "
                 f"{bd['heave_front_m'] * 1e3:.2f} mm, rear {bd['heave_rear_m'] * 1e3:.2f} mm")
    if res.notes:
        lines.append("")
        lines.append("Notes")
        lines.extend(f"  {n}" for n in res.notes)
    lines.append("")
    lines.append("Outside this model")
    lines.extend(f"  - {t}" for t in res.limits)
    return "\n".join(lines)
