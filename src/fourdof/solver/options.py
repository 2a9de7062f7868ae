"""How to solve (``SolveOptions``), where (``OperatingPoint``) and the evidence (``ConvergenceRecord``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import InputError
from ..solve_ranges import check_point_signs, check_solve_options

MAX_SPEED_M_S = 1000.0
"""Largest accepted speed [m/s] (no car on tyres goes near it; it keeps V^2 finite)."""

RADIUS_RANGE_M = (0.1, 1e7)
"""Accepted range of |path radius| [m]."""

MAX_LATERAL_ACCELERATION_M_S2 = 50.0 * 9.80665
"""Largest accepted |lateral acceleration| [m/s^2] (50 g)."""

MAX_LONGITUDINAL_ACCELERATION_M_S2 = 50.0 * 9.80665
"""Largest accepted |longitudinal acceleration| [m/s^2] (50 g)."""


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
            tyres run free-rolling) or "combined" (the driven wheels carry it, split by
            the file's differential, open unless its [drive] says otherwise, and their
            lateral force is the tyre model's combined-slip value at the longitudinal
            slip that gives it); any a_x != 0 carries the longitudinal forces whatever
            this option
    aero : "constant" (default: the [aero] coefficients) or "map" (the vehicle file's
           [aero.map]: downforce front and rear and drag at the solved front and rear ride
           heights, static ride height + heave, so the platform feeds back into the loads)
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
    aero: str = "constant"
    raise_on_failure: bool = True

    def __post_init__(self) -> None:
        # the ranges and choices are ``fourdof.solve_ranges``'s, which the CLI checks too
        check_solve_options(method=self.method, tolerance=self.tolerance,
                            max_iterations=self.max_iterations, relaxation=self.relaxation,
                            loads=self.loads, kinematics=self.kinematics, drive=self.drive,
                            aero=self.aero)


@dataclass(frozen=True)
class OperatingPoint:
    """A quasi-steady state: any two of lateral acceleration, speed and radius (ay = V^2/R),
    and the longitudinal acceleration along the path.

    lateral_acceleration_m_s2 : centripetal acceleration V^2/R [m/s^2] (left turn +), normal
                                to the CG's path
    speed_m_s : [m/s] (> 0)
    radius_m : path radius of the CG [m] (left turn +; ``inf`` on a straight, where the
               lateral acceleration is 0)
    longitudinal_acceleration_m_s2 : the CG's acceleration along its path [m/s^2] (ISO: > 0
                                     speeding up, < 0 braking); 0 is steady cornering, the
                                     lateral plane alone
    """

    lateral_acceleration_m_s2: float
    speed_m_s: float
    radius_m: float
    longitudinal_acceleration_m_s2: float = 0.0

    @property
    def yaw_rate_rad_s(self) -> float:
        return self.speed_m_s / self.radius_m

    @classmethod
    def from_any(cls, ay: float | None = None, speed: float | None = None,
                 radius: float | None = None, ax: float | None = None) -> OperatingPoint:
        """The point from two of ``ay`` [m/s^2], ``speed`` [m/s], ``radius`` [m], and ``ax``
        [m/s^2] (None: 0). With ``ax`` given, ``ay`` = 0 with a speed is a straight."""
        given = sum(v is not None for v in (ay, speed, radius))
        if given != 2:
            raise InputError("give exactly two of lateral acceleration, speed and radius "
                             f"(got {given})", key="operating point")
        ay, speed, radius = (None if v is None else _number(v, k) for v, k in
                             ((ay, "ay"), (speed, "speed"), (radius, "radius")))
        a_x = 0.0 if ax is None else _number(ax, "ax")
        if not abs(a_x) <= MAX_LONGITUDINAL_ACCELERATION_M_S2:
            raise InputError(f"found longitudinal acceleration {a_x:g} m/s^2, expected at most "
                             f"{MAX_LONGITUDINAL_ACCELERATION_M_S2 / 9.80665:g} g in magnitude",
                             key="ax")
        _check_point(ay, speed, radius)
        if ax is not None and ay == 0.0 and speed is not None:  # a straight
            return cls(0.0, float(speed), math.inf, a_x)
        check_point_signs(ay, speed, radius)  # the CLI's check too (``fourdof.solve_ranges``)
        if ay is None:
            ay = speed**2 / radius
        elif speed is None:
            speed = math.sqrt(ay * radius)
        else:
            radius = speed**2 / ay
        _check_point(ay, speed, radius)
        return cls(float(ay), float(speed), float(radius), a_x)


def _number(value, key: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"found {key} {value!r}, expected a number", key=key) from None
    if not math.isfinite(x):
        raise InputError(f"found {key} {value!r}, expected a finite number", key=key)
    return x


def _check_point(ay: float | None, speed: float | None, radius: float | None) -> None:
    """Refuse speeds, radii and accelerations outside the model's physical range (one sentence)."""
    if speed is not None and not 0.0 < speed <= MAX_SPEED_M_S:
        raise InputError(f"found speed {speed:g} m/s, expected a value in "
                         f"(0, {MAX_SPEED_M_S:g}] m/s", key="speed")
    lo, hi = RADIUS_RANGE_M
    if radius is not None and not lo <= abs(radius) <= hi:
        raise InputError(f"found radius {radius:g} m, expected a magnitude from {lo:g} to "
                         f"{hi:g} m (left turns positive, right turns negative)", key="radius")
    if ay is not None and not abs(ay) <= MAX_LATERAL_ACCELERATION_M_S2:
        raise InputError(f"found lateral acceleration {ay:g} m/s^2, expected at most "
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


