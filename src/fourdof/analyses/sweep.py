"""ISO 4138 steady-state circular tests: constant radius, constant speed, constant steer angle.

Each sweep steps the lateral acceleration ay [m/s^2] from near zero (``start``,
default 0.1 m/s^2) in increments of ``step`` (at most 0.5 m/s^2), continuing
every point from the last (``solve(initial=previous)``), until a point cannot
be held. The limit is then bracketed between the last converged point and the
first failing one and bisected on ay to ``limit_tolerance_g`` (default
2.5e-4 g); the last converged point of the bisection is the limit point and
its cause is the failing neighbour's diagnosis (front/rear axle saturation,
inside-wheel lift, solver failure at a bump stop or travel limit). Bump-stop
contact and wheel travel outside the kinematics' ``travel_range_m`` are
reported as *events* with the ay where they start, without stopping the sweep.
A car that never fails (linear tyres with a wheel that never lifts) stops at
``cap_g`` (default 5 g), reported as cause "cap".

The three tests (road-wheel steer delta [rad] is the solver's steer state):

* constant radius R: speed V = sqrt(ay R);
* constant speed V: radius R = V^2 / ay;
* constant steer delta0: at each ay the path curvature 1/R is found by a
  secant iteration on delta(1/R) = delta0 (a few solves per point). The speed
  is capped at ``max_speed_m_s``; an understeering car whose required radius
  becomes infinite has no steady state there (reported as the limit).

Gradients (``gradients`` and the per-point ``local`` arrays; ay in g):

* understeer angle u = delta - L/R [deg] and understeer gradient
  K = du/d(ay) [deg/g]; for constant radius this is d(delta)/d(ay), in general
  d(delta)/d(ay) - d(L/R)/d(ay). Positive K = understeer.
* steering-wheel understeer gradient = K * steering ratio (when the file gives one);
* roll gradients d(phi_f)/d(ay), d(phi_r)/d(ay) [deg/g]; body-slip gradient [deg/g]
  (depends on the test: body slip changes with speed at constant ay);
* characteristic speed sqrt(L g / K) (K in rad/g, understeer) or critical
  speed sqrt(-L g / K) (oversteer) [m/s];
* lateral load-transfer distribution: front share of the total lateral load
  transfer moment (Delta Fz_f t_f / (Delta Fz_f t_f + Delta Fz_r t_r)).

The headline gradients are least-squares slopes over the *linear range*: the
points with |ay| <= ``linear_fraction`` (0.4) x |ay_limit| (at least the first
three points). The ``local`` arrays are finite differences along the sweep
(``numpy.gradient``, second order on the non-uniform ay spacing).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..conventions import CORNERS, G0
from ..errors import ConvergenceError, FourDofError, InputError, KinematicsError
from ..result import SolveResult, flatten
from .progress import Progress, make_progress

RAD2DEG = 180.0 / math.pi
MODES = ("constant_radius", "constant_speed", "constant_steer")
MODE_UNITS = {"constant_radius": "m", "constant_speed": "m/s", "constant_steer": "rad"}
MAX_STEP_M_S2 = 0.5
#: Newton iteration cap of a sweep point (continued points converge in 2-5; a point that needs
#: more is treated as failing, and the limit bisection brackets it)
SWEEP_MAX_ITERATIONS = 20


class PointFailedError(Exception):
    """A sweep point that could not be held (internal; carries a cause and detail)."""

    def __init__(self, cause: str, detail: str, result: SolveResult | None = None) -> None:
        super().__init__(detail)
        self.cause = cause
        self.detail = detail
        self.result = result


# -- one point --------------------------------------------------------------------------------
def classify_causes(causes: list[str], message: str = "") -> str:
    """Map solver limit messages to one category: front/rear axle saturation, inside-wheel lift."""
    text = " ".join(causes).lower()
    if "lift" in text:
        return "inside-wheel lift"
    if "front axle saturated" in text:
        return "front axle saturation"
    if "rear axle saturated" in text:
        return "rear axle saturation"
    return "solver failure"


@dataclass(frozen=True)
class SweepSpec:
    """Which ISO 4138 test: ``mode`` in MODES and its held value (m, m/s or rad road-wheel)."""

    mode: str
    value: float

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise InputError(f"sweep mode '{self.mode}' is not one of {', '.join(MODES)}")
        if not math.isfinite(self.value) or self.value == 0:
            raise InputError(f"the held {self.mode.replace('_', ' ')} value {self.value} must be "
                             "finite and non-zero")
        if self.mode == "constant_speed" and self.value <= 0:
            raise InputError(f"speed {self.value} m/s must be positive", key="speed")

    @classmethod
    def from_args(cls, radius_m: float | None = None, speed_m_s: float | None = None,
                  steer_rad: float | None = None, default_radius_m: float = 50.0) -> SweepSpec:
        given = [(m, v) for m, v in (("constant_radius", radius_m), ("constant_speed", speed_m_s),
                                     ("constant_steer", steer_rad)) if v is not None]
        if len(given) > 1:
            raise InputError("give only one of radius, speed and steer for the sweep")
        if not given:
            return cls("constant_radius", default_radius_m)
        return cls(*given[0])

    @property
    def sign(self) -> float:
        """+1 for a left turn, -1 for a right turn (constant speed sweeps turn left)."""
        return -1.0 if self.mode != "constant_speed" and self.value < 0 else 1.0

    def describe(self) -> str:
        if self.mode == "constant_radius":
            return f"constant radius {self.value:g} m"
        if self.mode == "constant_speed":
            return f"constant speed {self.value:g} m/s"
        return f"constant steer {self.value * RAD2DEG:g} deg (road wheel)"


def _check_result(res: SolveResult) -> None:
    if not res.converged:
        raise PointFailedError(classify_causes(res.limit_causes), res.convergence.message or
                           "did not converge", res)


def solve_point(vehicle, spec: SweepSpec, ay: float, initial: SolveResult | None = None, *,
                options=None, max_speed_m_s: float = 150.0) -> SolveResult:
    """Solve the sweep's operating point at lateral acceleration ``ay`` [m/s^2].

    Raises ``PointFailedError`` (with a cause category) when the point cannot be held.
    """
    from ..solver import solve

    def one(init, **kw) -> SolveResult:
        try:
            res = solve(vehicle, ay=ay, options=options, initial=init, **kw)
        except ConvergenceError as exc:
            r = exc.result
            causes = r.limit_causes if r is not None else []
            raise PointFailedError(classify_causes(causes), str(exc), r) from None
        except KinematicsError as exc:
            raise PointFailedError("travel limit", f"kinematics: {exc}") from None
        except InputError:
            raise
        except FourDofError as exc:
            raise PointFailedError("solver failure", str(exc)) from None
        _check_result(res)
        return res

    if spec.mode == "constant_radius":
        return one(initial, radius=spec.value)
    if spec.mode == "constant_speed":
        return one(initial, speed=spec.value)
    return _solve_constant_steer(vehicle, spec.value, ay, initial, one, max_speed_m_s)


def _solve_constant_steer(vehicle, delta0: float, ay: float, initial, one, vmax: float):
    """Secant on the path curvature k = 1/R [1/m] so that the steer equals delta0 [rad]."""
    L = vehicle.wheelbase_m
    if initial is not None:
        u_prev = float(initial.state[0]) - L / initial.operating_point["radius_m"]
        ay_prev = initial.lateral_acceleration_m_s2
        k = (delta0 - u_prev * ay / ay_prev) / L
    else:
        k = delta0 / L
    slope = L
    last = initial
    k_prev = f_prev = None
    for _ in range(40):
        if not k * ay > 0:
            raise PointFailedError("no steady state", "at this steer the required radius is infinite "
                               "(the steer is used up by understeer)", last)
        if math.sqrt(ay / k) > vmax:
            raise PointFailedError("speed cap", f"the speed would exceed {vmax:g} m/s", last)
        res = one(last, radius=1.0 / k)
        f = float(res.state[0]) - delta0
        if abs(f) < 1e-9:
            return res
        if k_prev is not None and f != f_prev:
            s = (f - f_prev) / (k - k_prev)
            if math.isfinite(s) and abs(s) > 1e-6 * L:
                slope = s
        k_prev, f_prev = k, f
        last = res
        k = k - f / slope
    raise PointFailedError("solver failure", "the constant-steer radius iteration did not converge",
                       last)


# -- which axle saturates --------------------------------------------------------------------
def axle_margins(vehicle, res: SolveResult, options=None) -> dict[str, dict[str, float]]:
    """Per axle at ``res``: lateral force, peak force at these loads/inclinations (the axle's
    wheels keeping their slip-angle split), utilisation
    (force / peak) and the axle's cornering stiffness dFy/dalpha [N/rad] (vehicle frame, sign
    such that a positive value means the axle still gains force with slip)."""
    from ..result import axle_capacity
    from ..solver import SolveOptions, get_assembly

    asm = get_assembly(vehicle, options or SolveOptions())
    d = res.details
    fz = np.maximum(d["Fz"], 0.0)
    h = 1e-5
    fy0 = asm.lateral_forces(d["alpha"], d["gamma"], fz, d.get("kappa"))
    fy1 = asm.lateral_forces(d["alpha"] - h, d["gamma"], fz, d.get("kappa"))
    slope = (fy1 - fy0) / h * np.cos(d["steer"])
    sgn = 1.0 if res.lateral_acceleration_m_s2 >= 0 else -1.0
    cap = axle_capacity(asm, d["alpha"], d["gamma"], fz, sgn)
    out = {}
    for i, name in enumerate(("front", "rear")):
        sl = slice(2 * i, 2 * i + 2)
        f = float(np.sum(d["fy"][sl])) * sgn
        peak = float(cap[i])
        out[name] = {"lateral_force_N": f, "peak_force_N": peak,
                     "utilisation": f / peak if peak > 0 else float("nan"),
                     "cornering_stiffness_N_per_rad": float(np.sum(slope[sl])) * sgn}
    return out


def _saturating_axle(vehicle, first: SolveResult, last: SolveResult, options) -> tuple[str, dict]:
    """The axle whose cornering stiffness has fallen most (relative to the first point)."""
    m0 = axle_margins(vehicle, first, options)
    m1 = axle_margins(vehicle, last, options)
    ratios = {}
    for name in ("front", "rear"):
        k0 = m0[name]["cornering_stiffness_N_per_rad"]
        m1[name]["stiffness_ratio_to_first_point"] = (m1[name]["cornering_stiffness_N_per_rad"] / k0
                                                      if k0 > 0 else float("nan"))
        ratios[name] = m1[name]["stiffness_ratio_to_first_point"]
    worst = min(ratios, key=lambda k: ratios[k] if math.isfinite(ratios[k]) else math.inf)
    return worst, m1


# -- events -----------------------------------------------------------------------------------
def point_events(vehicle, res: SolveResult) -> list[str]:
    """Bump stops in contact and wheel travel outside the kinematics' travel range at ``res``."""
    out = []
    for i, name in enumerate(CORNERS):
        c = res.corners[name]
        if c.get("bump_stop_force_N", 0.0) > 1e-3:
            out.append(f"bump stop at {name} in contact")
        axle = vehicle.front if i < 2 else vehicle.rear
        lo, hi = axle.kinematics.travel_range_m
        s = c["wheel_travel_m"]
        if s < lo or s > hi:
            out.append(f"travel limit at {name}: {s * 1e3:+.1f} mm outside the kinematics' range "
                       f"[{lo * 1e3:.0f}, {hi * 1e3:.0f}] mm")
    return out


def _event_key(text: str) -> str:
    return text.split(":")[0]


# -- the result -------------------------------------------------------------------------------
@dataclass
class SweepResult:
    """A steady-state circular test: its points, the limit and the gradients.

    points : SolveResults in ascending |ay|; the last one is the limit point when
             the limit was bracketed (``kinds`` says "step" or "limit")
    limit : lateral_acceleration_m_s2/_g, cause (category), detail, bracket_g,
            speed_m_s, radius_m, steer_deg at the limit point
    gradients : linear-range least-squares gradients (see the module docstring)
    local : per-point finite-difference gradients (arrays, one entry per point)
    events : bump-stop / travel-limit events with the ay [g] where each begins
    """

    vehicle: str
    spec: SweepSpec
    points: list[SolveResult]
    kinds: list[str]
    limit: dict[str, Any]
    gradients: dict[str, Any]
    local: dict[str, np.ndarray]
    events: list[dict[str, Any]]
    wheelbase_m: float
    steering_ratio: float | None
    settings: dict[str, Any] = field(default_factory=dict)
    solves: int = 0
    wall_time_s: float = 0.0

    # -- arrays ---------------------------------------------------------------------
    @property
    def ay_m_s2(self) -> np.ndarray:
        return np.array([p.lateral_acceleration_m_s2 for p in self.points])

    @property
    def ay_g(self) -> np.ndarray:
        return self.ay_m_s2 / G0

    def series(self, key: str) -> np.ndarray:
        """One flattened column (``flatten`` names) over the points."""
        return np.array([flatten(p)[key] for p in self.points], float)

    # -- views ----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {
            "vehicle": self.vehicle,
            "test": self.spec.mode,
            "held_value": self.spec.value,
            "held_unit": MODE_UNITS[self.spec.mode],
            "description": self.spec.describe(),
            "settings": dict(self.settings),
            "points": [p.to_dict(history=False) for p in self.points],
            "point_kinds": list(self.kinds),
            "limit": dict(self.limit),
            "gradients": dict(self.gradients),
            "local_gradients": {k: [_num(x) for x in v] for k, v in self.local.items()},
            "events": list(self.events),
            "solves": self.solves,
            "wall_time_s": self.wall_time_s,
        }

    def to_pandas(self):
        import pandas as pd

        rows = []
        for i, p in enumerate(self.points):
            row = {"point": i, "kind": self.kinds[i]}
            row.update(flatten(p))
            for k, v in self.local.items():
                row[k] = v[i]
            rows.append(row)
        return pd.DataFrame(rows)

    def table(self) -> str:
        """A readable text table of the points plus the headline figures."""
        out = [f"{self.vehicle}: {self.spec.describe()} sweep, {len(self.points)} points "
               f"({self.solves} solves, {self.wall_time_s:.2f} s)"]
        hdr = (f"{'ay [g]':>8s}{'V [m/s]':>9s}{'R [m]':>9s}{'steer':>8s}{'u':>7s}{'slip':>7s}"
               f"{'roll f':>8s}{'roll r':>8s}" + "".join(f"{c + ' [N]':>9s}" for c in CORNERS)
               + f"{'LLTD f':>8s}{'it':>4s}{'resid':>9s}")
        out.append(hdr)
        u = self.local["understeer_angle_deg"]
        for i, p in enumerate(self.points):
            b = p.body
            op = p.operating_point
            mark = " limit" if self.kinds[i] == "limit" else ""
            out.append(f"{op['lateral_acceleration_g']:8.3f}{op['speed_m_s']:9.2f}"
                       f"{_fmt_radius(op['radius_m'])}{b['steer_deg']:8.3f}{u[i]:7.3f}"
                       f"{b['body_slip_deg']:7.2f}{b['roll_front_deg']:8.3f}{b['roll_rear_deg']:8.3f}"
                       + "".join(f"{p.corners[c]['normal_load_N']:9.0f}" for c in CORNERS)
                       + f"{100 * p.balance['lateral_load_transfer_front_share']:7.1f}%"
                       f"{p.convergence.iterations:4d}{p.convergence.max_scaled_residual:9.1e}"
                       + mark)
        out.append("")
        out.extend(self.headline_lines())
        return "\n".join(out)

    def headline_lines(self) -> list[str]:
        lim = self.limit
        g = self.gradients
        lines = [f"limit: {lim['lateral_acceleration_g']:.4f} g ({lim['cause']}; bracket "
                 f"{lim['bracket_g'][0]:.4f}-{lim['bracket_g'][1]:.4f} g)"]
        if lim.get("detail"):
            lines.append(f"  {lim['detail']}")
        lines.append(f"understeer gradient {g['understeer_deg_per_g']:+.3f} deg/g (road wheel)"
                     + (f", {g['understeer_steering_wheel_deg_per_g']:+.2f} deg/g at the steering "
                        "wheel" if g.get("understeer_steering_wheel_deg_per_g") is not None else "")
                     + f"; linear range up to {g['linear_range_g']:.3f} g ({g['linear_points']} points)")
        lines.append(f"roll gradient front {g['roll_front_deg_per_g']:.3f}, rear "
                     f"{g['roll_rear_deg_per_g']:.3f} deg/g; body slip gradient "
                     f"{g['body_slip_deg_per_g']:+.3f} deg/g")
        if g.get("characteristic_speed_m_s") is not None:
            lines.append(f"characteristic speed {g['characteristic_speed_m_s']:.1f} m/s")
        if g.get("critical_speed_m_s") is not None:
            lines.append(f"critical speed {g['critical_speed_m_s']:.1f} m/s (oversteer)")
        lines.append(f"front share of lateral load transfer (linear range) "
                     f"{100 * g['lateral_load_transfer_front_share']:.1f} %")
        for e in self.events:
            lines.append(f"event from {e['lateral_acceleration_g']:.3f} g: {e['event']}")
        return lines

    def plot(self):
        """Steer, roll, wheel loads and load-transfer split vs ay (2 x 2); returns the figure."""
        from .plots import sweep_figure

        return sweep_figure([self])


def _fmt_radius(r: float) -> str:
    return f"{r:9.1f}" if abs(r) < 1e5 else f"{'>1e5':>9s}"


def _num(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


# -- the sweep --------------------------------------------------------------------------------
def sweep(vehicle, spec: SweepSpec | None = None, *, radius_m: float | None = None,
          speed_m_s: float | None = None, steer_rad: float | None = None,
          step_m_s2: float = MAX_STEP_M_S2, start_m_s2: float = 0.1, cap_g: float = 5.0,
          limit_tolerance_g: float = 2.5e-4, linear_fraction: float = 0.4,
          max_speed_m_s: float = 150.0, options=None,
          progress: bool | Progress | None = False) -> SweepResult:
    """Run one ISO 4138 steady-state circular test to the limit (see the module docstring).

    Give ``spec`` or one of ``radius_m`` [m], ``speed_m_s`` [m/s], ``steer_rad``
    [rad, road wheel] (default: constant radius 50 m). ``options`` are the
    SolveOptions (default: Newton, ``max_iterations=SWEEP_MAX_ITERATIONS``). ``step_m_s2`` in
    (0, 0.5] m/s^2, ``start_m_s2`` > 0 the first point's |ay|, ``cap_g`` the
    highest ay tried [g].
    """
    if spec is None:
        spec = SweepSpec.from_args(radius_m, speed_m_s, steer_rad)
    if not 0 < step_m_s2 <= MAX_STEP_M_S2:
        raise InputError(f"sweep step {step_m_s2} m/s^2 must be in (0, {MAX_STEP_M_S2}]",
                         key="step")
    if not 0 < start_m_s2 <= step_m_s2 * 4:
        raise InputError(f"sweep start {start_m_s2} m/s^2 must be positive and near zero",
                         key="start")
    if not cap_g > 0:
        raise InputError(f"cap {cap_g} g must be positive", key="cap")
    if not 0 < limit_tolerance_g <= 1e-3:
        raise InputError(f"limit tolerance {limit_tolerance_g} g must be in (0, 0.001]",
                         key="limit_tolerance")
    if options is None:
        from ..solver import SolveOptions

        options = SolveOptions(max_iterations=SWEEP_MAX_ITERATIONS)
    t0 = time.perf_counter()
    sgn = spec.sign
    cap = cap_g * G0
    bar = make_progress(progress, int(cap / step_m_s2) + 1, f"sweep {spec.describe()}")
    points: list[SolveResult] = []
    kinds: list[str] = []
    events: dict[str, dict] = {}
    solves = 0

    def attempt(a: float, init):
        nonlocal solves
        solves += 1
        return solve_point(vehicle, spec, sgn * a, init, options=options,
                           max_speed_m_s=max_speed_m_s)

    def record(res: SolveResult, kind: str) -> None:
        points.append(res)
        kinds.append(kind)
        for e in point_events(vehicle, res):
            k = _event_key(e)
            if k not in events:
                events[k] = {"lateral_acceleration_g": res.operating_point["lateral_acceleration_g"],
                             "event": e}

    a = start_m_s2
    failure: PointFailedError | None = None
    fail_a = None
    prev = None
    with bar:
        while True:
            if a > cap + 1e-12:
                break
            try:
                res = attempt(a, prev)
            except PointFailedError as exc:
                failure, fail_a = exc, a
                break
            record(res, "step")
            prev = res
            bar.update(1, f"{a / G0:.3f} g")
            if a >= cap - 1e-12:
                break
            a = min(a + step_m_s2, cap)
        if failure is None:
            if not points:  # pragma: no cover - the loop always runs once
                raise ConvergenceError("the sweep produced no points")
            last = points[-1]
            limit = {"cause": "cap", "detail": f"no limit found up to the cap of {cap_g:g} g "
                     "(tyres that never saturate: e.g. linear tyres)",
                     "bracket_g": [last.lateral_acceleration_m_s2 / G0,
                                   last.lateral_acceleration_m_s2 / G0]}
        else:
            if prev is None:
                raise ConvergenceError(
                    f"the first sweep point ({sgn * start_m_s2 / G0:.3f} g, "
                    f"{spec.describe()}) could not be solved: {failure.cause}: {failure.detail}",
                    result=failure.result)
            lo, hi = prev.lateral_acceleration_m_s2 * sgn, fail_a
            lo_res = prev
            tol = limit_tolerance_g * G0
            while hi - lo > tol:
                mid = 0.5 * (lo + hi)
                try:
                    r = attempt(mid, lo_res)
                except PointFailedError as exc:
                    hi, failure = mid, exc
                else:
                    lo, lo_res = mid, r
                bar.update(0, f"limit {lo / G0:.4f}-{hi / G0:.4f} g")
            if lo_res is not prev:
                record(lo_res, "limit")
            else:
                kinds[-1] = "limit"
            cause, detail = failure.cause, failure.detail
            ev = point_events(vehicle, lo_res)
            if cause == "solver failure" and ev:
                cause = "travel limit"
                detail = "; ".join(ev) + f" (then: {failure.detail})"
            limit = {"cause": cause, "detail": detail, "bracket_g": [lo / G0, hi / G0]}
            if cause in ("front axle saturation", "rear axle saturation", "solver failure"):
                worst, margins = _saturating_axle(vehicle, points[0], lo_res, options)
                limit["axles"] = margins
                util = margins[worst]["utilisation"]
                if cause != "solver failure" or util > 0.97:
                    if f"{worst} axle saturation" != cause:
                        limit["solver_diagnosis"] = cause
                    limit["cause"] = f"{worst} axle saturation"
                    limit["detail"] = (f"{worst} axle at {100 * util:.1f} % of its peak force, its "
                                       "cornering stiffness down to "
                                       f"{100 * margins[worst]['stiffness_ratio_to_first_point']:.0f}"
                                       " % of the first point's (then: " + detail + ")")
    last = points[-1]
    limit.update({
        "lateral_acceleration_m_s2": last.lateral_acceleration_m_s2,
        "lateral_acceleration_g": last.lateral_acceleration_m_s2 / G0,
        "speed_m_s": last.operating_point["speed_m_s"],
        "radius_m": last.operating_point["radius_m"],
        "steer_deg": last.body["steer_deg"],
    })
    limit["bracket_g"] = [sgn * limit["bracket_g"][0], sgn * limit["bracket_g"][1]]
    result = SweepResult(
        vehicle=vehicle.name, spec=spec, points=points, kinds=kinds, limit=limit, gradients={},
        local={}, events=sorted(events.values(), key=lambda e: abs(e["lateral_acceleration_g"])),
        wheelbase_m=vehicle.wheelbase_m, steering_ratio=vehicle.steering.steering_ratio,
        settings={"step_m_s2": step_m_s2, "start_m_s2": start_m_s2, "cap_g": cap_g,
                  "limit_tolerance_g": limit_tolerance_g, "linear_fraction": linear_fraction,
                  "max_speed_m_s": max_speed_m_s},
        solves=solves)
    from .gradients import compute_gradients

    result.gradients, result.local = compute_gradients(result, linear_fraction)
    result.wall_time_s = time.perf_counter() - t0
    return result
