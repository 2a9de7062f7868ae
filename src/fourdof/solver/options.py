"""How to solve (``SolveOptions``), where (``OperatingPoint``) and the evidence (``ConvergenceRecord``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import InputError

MAX_TOLERANCE = 1e-3
"""Largest accepted tolerance on the scaled residuals: a looser one can pass a starting
estimate (off by up to some per cent of the weight) as converged."""

MAX_SPEED_M_S = 1000.0
"""Largest accepted speed [m/s] (no car on tyres goes near it; it keeps V^2 finite)."""

RADIUS_RANGE_M = (0.1, 1e7)
"""Accepted range of |path radius| [m]."""

MAX_LATERAL_ACCELERATION_M_S2 = 50.0 * 9.80665
"""Largest accepted |lateral acceleration| [m/s^2] (50 g)."""

MAX_ITERATIONS_CAP = 100_000
"""Largest accepted iteration cap."""

@dataclass(frozen=True)
class SolveOptions:
    """How to solve, and which blocks are connected (the convergence ladder switches them).

    method : "newton" (default) or "fixed-point"
    tolerance : on the scaled residuals (forces / weight, moments / (weight * wheelbase)),
                in (0, 1e-3]
    max_iterations : iteration cap, 1..100000 (default 60 Newton, 2000 fixed-point); Newton
                     also stops after 3 steps in a row that cut the residual by < 0.1 %, the
                     fixed-point loop after 100 iterations that cut it by < 1 %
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
        if self.kinematics == "static" and self.loads == "full":
            raise InputError("kinematics 'static' needs loads 'static' or 'rigid_split': with the "
                             "roll model on, the springs act through the kinematics, and frozen "
                             "kinematics leave the body without stiffness", key="kinematics")
        if not (isinstance(self.tolerance, int | float) and 0.0 < self.tolerance <= MAX_TOLERANCE):
            raise InputError(f"tolerance {self.tolerance} is outside (0, {MAX_TOLERANCE:g}]: "
                             "a looser tolerance can pass a starting estimate as converged",
                             key="tolerance")
        mi = self.max_iterations
        if mi is not None and (isinstance(mi, bool) or not isinstance(mi, int)
                               or not 1 <= mi <= MAX_ITERATIONS_CAP):
            raise InputError(f"max_iterations {mi!r} must be a whole number from 1 to "
                             f"{MAX_ITERATIONS_CAP} (or absent for the method's default)",
                             key="max_iterations")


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
        ay, speed, radius = (None if v is None else _number(v, k) for v, k in
                             ((ay, "ay"), (speed, "speed"), (radius, "radius")))
        _check_point(ay, speed, radius)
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
        _check_point(ay, speed, radius)
        return cls(float(ay), float(speed), float(radius))


def _number(value, key: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{key} {value!r} is not a number", key=key) from None
    if not math.isfinite(x):
        raise InputError(f"{key} {value!r} is not finite", key=key)
    return x


def _check_point(ay: float | None, speed: float | None, radius: float | None) -> None:
    """Refuse speeds, radii and accelerations outside the model's physical range (one sentence)."""
    if speed is not None and not 0.0 < speed <= MAX_SPEED_M_S:
        raise InputError(f"speed {speed:g} m/s is outside (0, {MAX_SPEED_M_S:g}] m/s",
                         key="speed")
    lo, hi = RADIUS_RANGE_M
    if radius is not None and not lo <= abs(radius) <= hi:
        raise InputError(f"radius {radius:g} m is outside {lo:g}..{hi:g} m in magnitude "
                         "(left turns positive, right turns negative)", key="radius")
    if ay is not None and not abs(ay) <= MAX_LATERAL_ACCELERATION_M_S2:
        raise InputError(f"lateral acceleration {ay:g} m/s^2 is beyond "
                         f"{MAX_LATERAL_ACCELERATION_M_S2 / 9.80665:g} g in magnitude", key="ay")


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


