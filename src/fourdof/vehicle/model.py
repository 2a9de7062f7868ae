"""The vehicle object: validated, immutable, SI. Built by ``fourdof.vehicle.load_vehicle``.

Positions follow ``fourdof.conventions``: x forward from the front axle, y left,
z up from the ground. Arrays of four are in corner order FL FR RL RR; pairs are
(left, right).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..conventions import G0
from ..kinematics.base import AxleKinematics
from ..per_setup import side_by_side
from ..tire.base import TireModel


@dataclass(frozen=True)
class Spring:
    """A coil (or torsion-bar) spring at one corner.

    rate_N_per_m : spring rate at the spring [N/m] (linear)
    """

    rate_N_per_m: float


@dataclass(frozen=True)
class AntiRollBar:
    """An anti-roll bar on one axle.

    bench_rate_N_per_m : force per displacement at one arm end, other end held [N/m]

    Where the bench rate was worked out from the bar (``bench = K_t / arm^2``,
    ``K_t = G pi (d^4 - d_i^4) / (32 L)``) the inputs are kept for reports:
    torsional_rate_N_m_per_rad [N m/rad], arm_length_m [m], diameter_m,
    inner_diameter_m, active_length_m [m], shear_modulus_Pa [Pa]; else None.
    """

    bench_rate_N_per_m: float
    torsional_rate_N_m_per_rad: float | None = None
    arm_length_m: float | None = None
    diameter_m: float | None = None
    inner_diameter_m: float | None = None
    active_length_m: float | None = None
    shear_modulus_Pa: float | None = None


@dataclass(frozen=True)
class BumpStop:
    """A bump stop at one corner, in wheel travel.

    gap_m : wheel travel from static at which it touches [m]
    rate_N_per_m : rate at the wheel once touched [N/m]
    """

    gap_m: float
    rate_N_per_m: float


@dataclass(frozen=True)
class Axle:
    """One axle: track, tyres, kinematics, springs, bar, stops, tyre vertical rates.

    ``kinematics`` supplies the installation ratios and the force path; the
    spring and bar here are the bench items acting through them.
    """

    name: str  # "front" | "rear"
    track_m: float
    x_m: float  # 0 front, -wheelbase rear
    kinematics: AxleKinematics
    tires: tuple[TireModel, TireModel]
    springs: tuple[Spring, Spring]
    bar: AntiRollBar | None
    bump_stops: tuple[BumpStop | None, BumpStop | None]
    tire_vertical_rate_N_per_m: tuple[float, float]  # inf = rigid
    loaded_radius_m: tuple[float, float]
    steered: bool
    driven: bool = False
    solid: bool = False
    pressure_Pa: tuple[float | None, float | None] = (None, None)
    ride_height_m: tuple[float | None, float | None] = (None, None)  # information only
    kinematics_type: str | None = None  # the registry name it was built from
    #: a batch of setups' static alignment, one value per setup (``fourdof.setups``): offsets
    #: (N, 1, 2, 8) on the kinematics' channels (``kinematics.base.alignment_offsets``),
    #: which were built without it; None for one car
    alignment_offset: np.ndarray | None = field(default=None, compare=False, repr=False)
    elements: tuple = ()  # the axle's registered elastic elements (``fourdof.springs.elements``)


@dataclass(frozen=True)
class MassProperties:
    """Masses and centres of gravity.

    total_kg : whole car incl. driver [kg]
    cg_x_m : CG x (negative, behind the front axle) [m]
    cg_y_m : CG y (left +) [m]
    cg_height_m : CG height of the whole car [m]
    unsprung_kg : (front axle, rear axle), both wheels together [kg]
    unsprung_cg_height_m : (front, rear) [m]
    corner_loads_N : static corner loads FL FR RL RR [N] (sum = total weight)
    """

    total_kg: float
    cg_x_m: float
    cg_y_m: float
    cg_height_m: float
    unsprung_kg: tuple[float, float]
    unsprung_cg_height_m: tuple[float, float]
    corner_loads_N: tuple[float, float, float, float]


@dataclass(frozen=True)
class Aero:
    """Constant-coefficient aerodynamics.

    downforce_area_m2 : C_L * A [m^2] (downforce positive)
    front_share : fraction of the downforce on the front axle [-]
    drag_area_m2 : C_D * A [m^2]
    air_density_kg_per_m3 : [kg/m^3]
    """

    downforce_area_m2: float = 0.0
    front_share: float = 0.5
    drag_area_m2: float = 0.0
    air_density_kg_per_m3: float = 1.225

    def downforce_N(self, speed_m_s):
        """(front, rear) downforce [N] at speed [m/s]."""
        q = 0.5 * self.air_density_kg_per_m3 * np.asarray(speed_m_s, float) ** 2
        d = q * self.downforce_area_m2
        return d * self.front_share, d * (1.0 - self.front_share)

    def drag_N(self, speed_m_s):
        """Drag [N] at speed [m/s]."""
        q = 0.5 * self.air_density_kg_per_m3 * np.asarray(speed_m_s, float) ** 2
        return q * self.drag_area_m2


@dataclass(frozen=True)
class Steering:
    """Steering geometry.

    ackermann : 0 parallel, 1 full Ackermann (the inside wheel steers
                ``A * delta**2 * track / (2 * wheelbase)`` more, the outside less)
    steering_ratio : steering-wheel angle per road-wheel angle [-] (None = unknown)
    """

    ackermann: float = 0.0
    steering_ratio: float | None = None


@dataclass(frozen=True)
class Vehicle:
    """A validated car. Immutable; ``replace()`` gives a modified copy."""

    name: str
    mass: MassProperties
    wheelbase_m: float
    front: Axle
    rear: Axle
    chassis_torsional_stiffness_N_m_per_rad: float = math.inf
    aero: Aero = field(default_factory=Aero)
    steering: Steering = field(default_factory=Steering)
    #: the longitudinal plane's data (``[aero.map]``, ``[brakes]``, ``[drive]``); None where
    #: the file has no such section. The solver uses the brakes and the drive at a_x != 0 and
    #: with drive = "combined"; the aero map with aero = "map" only (by default the constant
    #: ``aero`` coefficients)
    aero_map: Any = field(default=None, compare=False)
    brakes: Any = field(default=None, compare=False)
    drive: Any = field(default=None, compare=False)
    source_file: str | None = None
    source_data: dict[str, Any] | None = field(default=None, compare=False, repr=False)
    notes: str = ""
    driver_kg: float = 0.0  # driver mass included in ``mass`` [kg]
    from_corner_weights: bool = False  # masses given as four corner weights
    #: the loader's warnings (a small roll stability margin, ``fourdof.vehicle.stability``),
    #: printed by the CLI on standard error
    warnings: tuple[str, ...] = ()
    #: the solver's assemblies of this car, by options (per instance: ``replace`` starts empty)
    solver_cache: dict[Any, Any] = field(default_factory=dict, init=False, repr=False,
                                         compare=False)
    #: the loader's builds of this car's sections (``fourdof.vehicle.reuse.section_once``
    #: entries), so that rebuilding it with overrides (``reusing_builds(vehicle)``) builds
    #: again only the sections an override touches
    section_builds: dict[Any, Any] = field(default_factory=dict, init=False, repr=False,
                                           compare=False)

    # -- derived quantities -------------------------------------------------------
    @property
    def axles(self) -> tuple[Axle, Axle]:
        return (self.front, self.rear)

    @property
    def weight_N(self) -> float:
        return self.mass.total_kg * G0

    @property
    def sprung_mass_kg(self) -> float:
        return self.mass.total_kg - sum(self.mass.unsprung_kg)

    @property
    def sprung_cg(self) -> tuple[float, float, float]:
        """(x, y, z) of the sprung mass CG [m]; unsprung CGs on the axle centrelines."""
        m = self.mass
        ms = self.sprung_mass_kg
        x = (m.total_kg * m.cg_x_m - m.unsprung_kg[1] * (-self.wheelbase_m)) / ms
        y = m.total_kg * m.cg_y_m / ms
        z = (m.total_kg * m.cg_height_m - m.unsprung_kg[0] * m.unsprung_cg_height_m[0]
             - m.unsprung_kg[1] * m.unsprung_cg_height_m[1]) / ms
        return x, y, z

    @property
    def static_loads_N(self) -> np.ndarray:
        """FL FR RL RR [N]: (4,), or (N, 1, 4) where they are one per setup."""
        return side_by_side(*self.mass.corner_loads_N)

    @property
    def unsprung_corner_kg(self) -> np.ndarray:
        uf, ur = self.mass.unsprung_kg
        return side_by_side(uf / 2, uf / 2, ur / 2, ur / 2)

    @property
    def static_sprung_loads_N(self) -> np.ndarray:
        """Static load each corner's suspension carries (tyre load minus unsprung weight) [N]."""
        return self.static_loads_N - self.unsprung_corner_kg * G0

    def replace(self, **changes: Any) -> Vehicle:
        return replace(self, **changes)
