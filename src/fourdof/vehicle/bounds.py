"""The physical range of every number in a vehicle file: one table, checked in one place.

The loader gives :data:`VEHICLE_BOUNDS` to the root section of the file, so
every number read from the file (or set with ``--set``), after unit
conversion and the reader's own checks, must lie in its key's range here, or
in the range of its kind of quantity for a key without an entry (a hardpoint
coordinate, say). A number outside is refused in one sentence naming the
file, the key, the value found and the range expected.

The ranges are deliberately wide: they hold every racing car from a kart to
a heavy stock car with room to spare, and refuse only values no car can
have (a 1e300 m bar arm, a 1e19 kg car) or that would overflow or divide by
zero in the model. They are in SI; ``docs/vehicle_file.md`` lists them in
the key's own unit (``tests/vehicle/test_vehicle_bounds.py`` checks that the
two agree).

Keys are normalised before lookup: ``left``/``right`` parts of a dotted key
are dropped (``front.spring.left.rate_N_per_m`` -> ``front.spring.rate_N_per_m``)
and the axle name becomes ``axle`` (``axle.spring.rate_N_per_m``).
"""

from __future__ import annotations

import functools
import math

from ..config import Bound, BoundsTable
from ..springs import REGISTERED
from ..units import parse_unit, unit_of_key

_DEG = math.pi / 180.0
_SIDES = ("left", "right")
_AXLES = ("front", "rear")


@functools.lru_cache(maxsize=4096)
def normalise_key(key: str) -> str:
    """``front.spring.left.rate_N_per_m`` -> ``axle.spring.rate_N_per_m`` (the table's form)."""
    parts = [p for p in key.split(".") if p not in _SIDES]
    if parts and parts[0] in _AXLES:
        parts[0] = "axle"
    return ".".join(parts)


def key_unit(key: str) -> str:
    """The unit a dotted key's number is in: that of its last part naming one, else ``"1"``.

    ``mass.corner_weights_kg.FL`` -> ``kg``; ``front.static_camber_deg.left`` -> ``deg``.
    """
    for part in reversed(key.split(".")):
        u = unit_of_key(part)
        if u is not None:
            return u
    return "1"


def _b(lo: float, hi: float, what: str) -> Bound:
    return Bound(float(lo), float(hi), what)


# Each range is in SI (an angle in rad): ``10.0 / _DEG`` N m/rad is 10 N m/deg.
_CORNERING = _b(1.0 / _DEG, 1e5 / _DEG, "cornering stiffness of one tyre")
_CAMBER_STIFFNESS = _b(0.0, 1e4 / _DEG, "camber stiffness of one tyre")
_TYRE_LOAD = _b(10.0, 1e5, "a tyre load")
_TYRE_RADIUS = _b(0.1, 1.0, "a tyre radius")
_TYRE_RATE = _b(1e4, 1e8, "a tyre's vertical rate (10 to 100 000 N/mm), or inf for rigid")
_PRESSURE = _b(1e4, 1e6, "an inflation pressure (10 to 1000 kPa)")
_CHASSIS = _b(10.0 / _DEG, 1e7 / _DEG, "the chassis torsional stiffness, or inf for rigid")
_KEYS: dict[str, Bound] = {
    # [mass]
    "mass.total_kg": _b(20.0, 10000.0, "the car's mass"),
    "mass.corner_weights_kg.FL": _b(0.0, 5000.0, "one corner's weight"),
    "mass.corner_weights_kg.FR": _b(0.0, 5000.0, "one corner's weight"),
    "mass.corner_weights_kg.RL": _b(0.0, 5000.0, "one corner's weight"),
    "mass.corner_weights_kg.RR": _b(0.0, 5000.0, "one corner's weight"),
    "mass.front_weight_fraction": _b(0.0, 1.0, "a fraction strictly between 0 and 1"),
    "mass.cg_lateral_m": _b(-1.0, 1.0, "the CG's offset to the left"),
    "mass.cg_height_m": _b(0.05, 2.0, "the CG height"),
    "mass.unsprung_front_kg": _b(0.0, 1000.0, "both front wheels' unsprung mass"),
    "mass.unsprung_rear_kg": _b(0.0, 1000.0, "both rear wheels' unsprung mass"),
    "mass.unsprung_front_cg_height_m": _b(0.0, 2.0, "an unsprung CG height"),
    "mass.unsprung_rear_cg_height_m": _b(0.0, 2.0, "an unsprung CG height"),
    "mass.driver.mass_kg": _b(1.0, 500.0, "the driver's mass"),
    "mass.driver.x_m": _b(-5.0, 0.0, "x is forward from the front axle, so behind it "
                                     "is negative"),
    "mass.driver.y_m": _b(-1.5, 1.5, "the driver's offset to the left"),
    "mass.driver.height_m": _b(0.0, 2.0, "the driver's CG height"),
    # [geometry], [chassis], [aero], [steering]
    "geometry.wheelbase_m": _b(1.0, 5.0, "the wheelbase"),
    "chassis.torsional_stiffness_N_m_per_deg": _CHASSIS,
    "chassis.torsional_stiffness_N_m_per_rad": _CHASSIS,
    "aero.downforce_area_m2": _b(-5.0, 20.0, "the lift coefficient times area (negative: lift)"),
    "aero.front_share": _b(0.0, 1.0, "a fraction"),
    "aero.drag_area_m2": _b(0.0, 10.0, "the drag coefficient times area"),
    "aero.air_density_kg_per_m3": _b(0.5, 2.0, "the air density"),
    "steering.ackermann": _b(0.0, 1.0, "a fraction of full Ackermann"),
    "steering.steering_ratio": _b(1.0, 50.0, "steering-wheel angle per road-wheel angle"),
    # [front] / [rear]
    "axle.track_m": _b(0.5, 3.0, "the track"),
    "axle.loaded_radius_m": _TYRE_RADIUS,
    "axle.static_camber_deg": _b(-15 * _DEG, 15 * _DEG, "a static camber"),
    "axle.static_toe_in_deg": _b(-10 * _DEG, 10 * _DEG, "a static toe"),
    "axle.tire_vertical_rate_N_per_m": _TYRE_RATE,
    "axle.tire_pressure_kPa": _PRESSURE,
    "axle.ride_height_m": _b(0.0, 1.0, "a ride height"),
    # (the corner springs', the bar's and the stops' keys are their elements' bounds, below)
    # [front.tire] (linear and load_sensitive; the .tir coefficients are the tyre file's)
    "axle.tire.cornering_stiffness_N_per_deg": _CORNERING,
    "axle.tire.cornering_stiffness_N_per_rad": _CORNERING,
    "axle.tire.camber_stiffness_N_per_deg": _CAMBER_STIFFNESS,
    "axle.tire.camber_stiffness_N_per_rad": _CAMBER_STIFFNESS,
    "axle.tire.nominal_load_N": _TYRE_LOAD,
    "axle.tire.stiffness_peak_load_N": _TYRE_LOAD,
    "axle.tire.friction_coefficient": _b(0.05, 5.0, "a friction coefficient"),
    "axle.tire.friction_load_sensitivity": _b(-1.0, 0.0, "friction change per nominal load"),
    "axle.tire.shape_factor": _b(1.0, 1.999, "the Magic Formula shape factor C"),
    "axle.tire.longitudinal_stiffness_N": _b(100.0, 1e7, "a tyre's longitudinal slip "
                                                         "stiffness, dFx/dkappa"),
    "axle.tire.longitudinal_friction_ratio": _b(0.1, 10.0, "the ratio of longitudinal to "
                                                           "lateral friction"),
    "axle.tire.pressure_Pa": _PRESSURE,
    "axle.tire.unloaded_radius_m": _TYRE_RADIUS,
    "axle.tire.vertical_rate_N_per_m": _TYRE_RATE,
    # [front.kinematics]
    "axle.kinematics.roll_centre_height_m": _b(-1.0, 3.0, "a roll-centre height"),
    "axle.kinematics.roll_centre_lateral_m": _b(-1.5, 1.5, "a roll centre's offset to the left"),
    "axle.kinematics.camber_gain_deg_per_m": _b(-300 * _DEG, 300 * _DEG,
                                               "camber change per wheel travel"),
    "axle.kinematics.bump_steer_deg_per_m": _b(-300 * _DEG, 300 * _DEG,
                                              "steer change per wheel travel"),
    "axle.kinematics.travel_range_mm": _b(-0.3, 0.3, "a wheel-travel limit"),
    "axle.kinematics.travel_range_m": _b(-0.3, 0.3, "a wheel-travel limit"),
    "axle.kinematics.travel_step_mm": _b(1e-4, 0.05, "a wheel-travel step"),
    "axle.kinematics.travel_step_m": _b(1e-4, 0.05, "a wheel-travel step"),
    "axle.kinematics.spring_base_m": _b(0.1, 3.0, "the spacing of a beam axle's springs"),
    "axle.kinematics.bar_base_m": _b(0.1, 3.0, "the spacing of a beam axle's bar links"),
    # [aero.map], [brakes], [drive] (the longitudinal plane's data, ``vehicle.longitudinal``)
    "aero.map.front_ride_height_mm": _b(-0.05, 0.5, "a ride height on the aero map"),
    "aero.map.rear_ride_height_mm": _b(-0.05, 0.5, "a ride height on the aero map"),
    "aero.map.downforce_area_front_m2": _b(-5.0, 20.0, "an axle's lift coefficient times area"),
    "aero.map.downforce_area_rear_m2": _b(-5.0, 20.0, "an axle's lift coefficient times area"),
    "aero.map.downforce_area_m2": _b(-5.0, 20.0, "the lift coefficient times area"),
    "aero.map.front_share": _b(0.0, 1.0, "a fraction"),
    "aero.map.drag_area_m2": _b(0.0, 10.0, "the drag coefficient times area"),
    "brakes.front_share": _b(0.0, 1.0, "the front axle's share of the brake force"),
    "brakes.front_torque_limit_N_m": _b(10.0, 1e5, "an axle's largest brake torque"),
    "brakes.rear_torque_limit_N_m": _b(10.0, 1e5, "an axle's largest brake torque"),
    "brakes.front_disc_effective_radius_m": _b(0.02, 0.5, "a disc's pad-centre radius"),
    "brakes.rear_disc_effective_radius_m": _b(0.02, 0.5, "a disc's pad-centre radius"),
    "drive.preload_N_m": _b(0.0, 5000.0, "a differential's preload"),
    "drive.locking_ratio": _b(0.0, 0.99, "the share of the axle torque the clutch transfers"),
    "drive.efficiency": _b(0.3, 1.0, "the driveline efficiency"),
    "drive.peak_power_kW": _b(1e3, 5e6, "an engine's peak power (1 to 5000 kW)"),
    "drive.gear_ratios": _b(0.1, 20.0, "a gear ratio"),
    "drive.final_drive_ratio": _b(0.5, 20.0, "the final drive ratio"),
    "drive.torque_curve.engine_speed_rpm": _b(0.0, 30000 * 2 * math.pi / 60,
                                              "an engine speed (0 to 30 000 rpm)"),
    "drive.torque_curve.torque_N_m": _b(0.0, 1e4, "an engine's torque"),
    "axle.kinematics.panhard_body_end_height_m": _b(0.0, 2.0, "a Panhard-bar end height"),
    "axle.kinematics.panhard_axle_end_height_m": _b(0.0, 2.0, "a Panhard-bar end height"),
    "axle.kinematics.panhard_length_m": _b(0.2, 3.0, "the Panhard bar's length"),
    "axle.kinematics.watts_pivot_height_m": _b(0.0, 2.0, "the Watt's-link pivot height"),
    "axle.kinematics.roll_steer_deg_per_deg": _b(-1.0, 1.0, "axle steer per degree of roll"),
    "axle.kinematics.anti_dive_percent": _b(-200.0, 200.0, "an anti-geometry percentage"),
    "axle.kinematics.anti_lift_percent": _b(-200.0, 200.0, "an anti-geometry percentage"),
    "axle.kinematics.anti_squat_percent": _b(-200.0, 200.0, "an anti-geometry percentage"),
}
# every registered elastic element's keys (``fourdof.springs.elements``: the corner springs,
# the bar, the bump stops, a third spring...), from their classes
_KEYS.update({f"axle.{key}.{name}": _b(lo, hi, what) for key, cls in REGISTERED.items()
              for name, (lo, hi, what) in cls.bounds.items()})


def _dim(unit: str) -> tuple[int, int, int, int]:
    return parse_unit(unit)[1]


#: ranges by kind of quantity, for a key without its own entry (hardpoints given inline, say)
_BY_DIMENSION: dict[tuple[int, int, int, int], Bound] = {
    _dim("m"): _b(-10.0, 10.0, "a length or position on the car"),
    _dim("rad"): _b(-2 * math.pi, 2 * math.pi, "an angle"),
    _dim("1"): _b(-1e3, 1e3, "a pure number"),
    _dim("kg"): _b(0.0, 1e4, "a mass"),
    _dim("N"): _b(-1e6, 1e6, "a force"),
    _dim("N/m"): _b(0.0, 1e9, "a rate"),
}

VEHICLE_BOUNDS = BoundsTable(_KEYS, _BY_DIMENSION,
                             generic=_b(-1e9, 1e9, "a number on a car"),
                             normalise=normalise_key)
"""The bounds of every number in a vehicle file (SI); see the module docstring."""
