"""The kinematics block's interface: wheel-plane conditions from wheel travel.

Per wheel station (``CornerKinematics``), from that corner's own wheel travel
``s`` [m] (bump positive; measured from the static ride position) and, at a
steered corner, rack travel [m]:

* ``camber_rad``      vehicle camber relative to the body (negative = top toward
                      the centreline), absolute (static included)
* ``steer_rad``       wheel steer about +z relative to the body from static toe
                      and bump steer (positive = nose left)
* ``cp_y_m``          contact-patch lateral position in the body frame [m]
                      (design half-track with its sign, plus scrub)
* ``force_line_tan``  slope dz/dy of the front-view line from the contact patch
                      through the instant centre: a lateral link force F on
                      that corner puts ``F * force_line_tan`` vertically into
                      the body and the tyre (jacking)
* ``ic_y_m, ic_z_m``  the front-view instant centre [m] (``inf`` when the
                      wishbones are parallel)
* ``spring_travel_m`` spring compression from static [m]; ``spring_ir`` its
                      derivative d(spring travel)/d(wheel travel), the
                      installation ratio IR
* ``bar_travel_m``    anti-roll-bar arm-end travel from static [m]; ``bar_ir``
                      its derivative

Per axle (``AxleKinematics``), from the left and right travels **together**:
the two corner states, the installation Jacobians (2x2, so a solid axle's
spring base couples the sides), the jacking matrix G (jacking load on each
tyre = G @ lateral link forces) and the kinematic roll centre (height and
lateral position), which moves with travel.

Every non-linear source (tables, hardpoints, solid axle) is evaluated from
smooth precomputed curves; the tables and the steer grid are piecewise polynomials
evaluated by one compiled kernel (:mod:`fourdof.kinematics.pieces`), both corners of
an axle in one pass.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .pieces import finish_axle, flat, roll_centres

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CornerState:
    """Kinematic state of one wheel station (arrays broadcast over a batch)."""

    camber_rad: FloatArray
    steer_rad: FloatArray
    cp_y_m: FloatArray
    force_line_tan: FloatArray
    spring_travel_m: FloatArray
    spring_ir: FloatArray
    bar_travel_m: FloatArray
    bar_ir: FloatArray
    ic_y_m: FloatArray | None = None
    ic_z_m: FloatArray | None = None


@dataclass(frozen=True)
class AxleState:
    """Kinematic state of an axle: both corners and what couples them."""

    left: CornerState
    right: CornerState
    spring_jacobian: FloatArray
    """d(spring travel_i)/d(wheel travel_j), shape (..., 2, 2), i/j = left, right."""
    bar_jacobian: FloatArray
    """d(bar arm travel_i)/d(wheel travel_j), shape (..., 2, 2)."""
    jacking_matrix: FloatArray
    """G, shape (..., 2, 2): jacking load on tyre i = sum_j G_ij * lateral link force_j [N]."""
    roll_centre_height_m: FloatArray
    roll_centre_lateral_m: FloatArray
    roll_centre_parallel: FloatArray = field(default_factory=lambda: np.asarray(False))
    """True where the two force lines are parallel (roll centre taken on the centreline)."""


RAW_CHANNELS = ("camber_rad", "steer_rad", "cp_y_m", "force_line_tan", "spring_travel_m",
                "spring_ir", "bar_travel_m", "bar_ir")
"""The corner quantities the solver needs, in the order of ``CornerKinematics.raw``."""


@dataclass(frozen=True)
class ChannelLayout:
    """The named per-corner channels of ``AxleChannels.values`` (the last axis), as
    ``fourdof.solver.state.STATE`` names the state: every module outside the kinematics package
    addresses a channel by its name here (``values[..., CH.spring_ir]``), never by its
    position. Units: camber, steer [rad]; contact-patch y [m]; force-line slope [-]; spring
    and bar arm travel [m] (positive in bump); installation ratios [-] (spring or arm travel
    per wheel travel)."""

    camber: ClassVar[int] = RAW_CHANNELS.index("camber_rad")
    steer: ClassVar[int] = RAW_CHANNELS.index("steer_rad")
    cp_y: ClassVar[int] = RAW_CHANNELS.index("cp_y_m")
    force_line_tan: ClassVar[int] = RAW_CHANNELS.index("force_line_tan")
    spring_travel: ClassVar[int] = RAW_CHANNELS.index("spring_travel_m")
    spring_ir: ClassVar[int] = RAW_CHANNELS.index("spring_ir")
    bar_travel: ClassVar[int] = RAW_CHANNELS.index("bar_travel_m")
    bar_ir: ClassVar[int] = RAW_CHANNELS.index("bar_ir")
    size: ClassVar[int] = len(RAW_CHANNELS)
    names: ClassVar[tuple[str, ...]] = RAW_CHANNELS


CH = ChannelLayout()
"""The kinematics channels' names -> positions (``ChannelLayout``)."""


@dataclass(frozen=True)
class AxleChannels:
    """An axle's kinematic state packed for the solver's hot loop.

    values : (..., 2, 8) left/right corner quantities in ``RAW_CHANNELS`` order
    spring_jacobian, bar_jacobian : (..., 2, 2), or None where they are diagonal
        (each corner's own installation ratio, the ``spring_ir``/``bar_ir`` channels)
    jacking_matrix : (..., 2, 2), or None where it is diagonal (``force_line_tan``)
    roll_centre_height_m, roll_centre_lateral_m : (...) [m]
    """

    values: FloatArray
    spring_jacobian: FloatArray | None
    bar_jacobian: FloatArray | None
    jacking_matrix: FloatArray | None
    roll_centre_height_m: FloatArray
    roll_centre_lateral_m: FloatArray


def channels_from_state(st: AxleState) -> AxleChannels:
    """Pack an ``AxleState`` (the general form, e.g. a solid axle's coupled matrices)."""
    cols = [[getattr(cs, name) for name in RAW_CHANNELS] for cs in (st.left, st.right)]
    shapes = {np.shape(a) for side in cols for a in side}
    shape = shapes.pop() if len(shapes) == 1 else np.broadcast_shapes(*shapes)
    v = np.empty(shape + (2, len(RAW_CHANNELS)))
    for i, side in enumerate(cols):
        for k, a in enumerate(side):
            v[..., i, k] = a
    return AxleChannels(values=v, spring_jacobian=st.spring_jacobian,
                        bar_jacobian=st.bar_jacobian, jacking_matrix=st.jacking_matrix,
                        roll_centre_height_m=np.asarray(st.roll_centre_height_m, float),
                        roll_centre_lateral_m=np.asarray(st.roll_centre_lateral_m, float))


@dataclass(frozen=True)
class AxleContext:
    """What a kinematics builder needs to know about the axle it serves."""

    axle: str  # "front" or "rear"
    track_m: float
    x_m: float  # axle position (0 front, -wheelbase rear)
    loaded_radius_m: tuple[float, float]
    static_camber_rad: tuple[float | None, float | None]
    static_toe_in_rad: tuple[float | None, float | None]
    spring_installation_ratio: tuple[float | None, float | None] = (None, None)
    bar_installation_ratio: float | None = None
    steered: bool = False
    has_bar: bool | None = None
    """Whether the axle has an anti-roll bar (None: the caller does not say)."""


class CornerKinematics(ABC):
    """Kinematics of one wheel station, from its own travel only."""

    #: +1 for a left corner, -1 for a right corner
    side: float = 1.0
    #: wheel-travel range [m] over which the description is valid
    travel_range_m: tuple[float, float] = (-np.inf, np.inf)
    #: which roll-centre construction the force line uses
    #: ("fixed", "velocity", "wishbone_planes", "table")
    roll_centre_method: str = "fixed"
    #: a frozen-motion-ratio variant exists and this flag says whether it is frozen
    motion_ratio_frozen: bool = False
    #: capability: the corner is a tabulated curve set that ``table.pair_raw`` can evaluate
    #: together with the other corner of its axle in one polynomial evaluation
    pairable_table: bool = False

    @abstractmethod
    def evaluate(self, travel_m: ArrayLike, rack_m: ArrayLike = 0.0) -> CornerState:
        """Corner state at wheel travel [m] (and rack travel [m])."""

    def frozen_motion_ratio(self) -> CornerKinematics:
        """The same corner with its installation ratios held at their static values."""
        return self

    def raw(self, travel_m: ArrayLike) -> FloatArray:
        """The ``RAW_CHANNELS`` at wheel travel [m], shape (..., 8) (a packed ``evaluate``)."""
        st = self.evaluate(travel_m)
        s = np.asarray(travel_m, float)
        out = np.empty(s.shape + (len(RAW_CHANNELS),))
        for k, name in enumerate(RAW_CHANNELS):
            out[..., k] = getattr(st, name)
        return out

    def pair_with(self, right: CornerKinematics):
        """Both corners of an axle evaluated as one pair: ``(coefficients, evaluate)`` where
        this model can do that with ``right`` (``pairable_table``), else None (the corners are
        evaluated one by one). ``evaluate(left, right, travel_left, travel_right, coefficients,
        shift)`` gives what ``table.pair_channels`` gives."""
        return None

    def describe(self) -> dict:
        return {"type": type(self).__name__}


@dataclass(frozen=True)
class AntiSpec:
    """An axle's anti-geometry as the vehicle file states it (``fourdof.kinematics.anti``).

    brakes_inboard : the brake torque is reacted by the chassis (inboard brakes), not by the
        upright: a hardpoint axle's braking line runs from the wheel centre, not the contact
        patch, to the side-view instant centre
    braking_percent : anti-dive (front) or anti-lift (rear) under braking [%], for an axle
        without a side-view linkage (linear, table, solid axle); None: not given (0 %)
    drive_percent : anti-lift (front) or anti-squat (rear) under drive [%], likewise
    """

    brakes_inboard: bool = False
    braking_percent: float | None = None
    drive_percent: float | None = None


class AxleKinematics(ABC):
    """Kinematics of an axle: left and right evaluated together."""

    roll_centre_method: str = "fixed"
    #: the vehicle file's anti-geometry keys (``AntiSpec``; the builders set it)
    anti: AntiSpec = AntiSpec()
    #: capability: the two wheels are on one beam (a solid axle)
    solid: bool = False
    #: True where each wheel steers through its own tie rod from one rack travel
    #: (``fourdof.kinematics.steer.SteeredAxle``: ``evaluate_channels_at_rack`` and
    #: ``rack_for_road_wheel_angle``); False where steer is the parametric Ackermann form
    steers_through_linkage: bool = False

    @abstractmethod
    def evaluate(self, travel_left: ArrayLike, travel_right: ArrayLike,
                 rack_m: ArrayLike = 0.0) -> AxleState:
        """Axle state at the two wheel travels [m]."""

    def evaluate_channels(self, travel_left: ArrayLike, travel_right: ArrayLike) -> AxleChannels:
        """The axle state packed for the solver (same values as ``evaluate``)."""
        return channels_from_state(self.evaluate(travel_left, travel_right))

    @abstractmethod
    def frozen_motion_ratio(self) -> AxleKinematics:
        """This axle with every installation ratio held at its static value."""

    @property
    @abstractmethod
    def travel_range_m(self) -> tuple[float, float]:
        """Wheel-travel range [m] valid for both corners."""

    def describe(self) -> dict:
        return {"type": type(self).__name__}


def roll_centre_from_lines(y_left, tan_left, y_right, tan_right, *, parallel_tol: float = 1e-9):
    """Intersection of the two force lines z = tan_i * (y - y_i) through the contact patches.

    Returns (height [m], lateral position [m], parallel flag). Where the lines
    are parallel the intersection is at infinity; the height is then taken
    where the mean line crosses the centreline and the lateral position is 0.
    (The compiled ``pieces._roll_centre``, which the packed axle evaluations use too.)
    """
    args = [np.asarray(v, float) for v in (y_left, tan_left, y_right, tan_right)]
    shape = np.broadcast_shapes(*(a.shape for a in args))
    z, y, par = np.empty(shape), np.empty(shape), np.empty(shape)
    roll_centres(*(flat(a, shape) for a in args), float(parallel_tol), z.reshape(-1),
                 y.reshape(-1), par.reshape(-1))
    return z, y, par.astype(bool)


class IndependentAxle(AxleKinematics):
    """Two independent corners, each evaluated at its own travel, never mirrored.

    ``static_camber_rad`` / ``static_toe_in_rad`` (per side, or None) set the
    static alignment: the corner's own curve supplies the change with travel
    and the static value is shifted to the given one (a shim), so a
    hardpoint corner can be run at the alignment set on the car.
    """

    def __init__(self, left: CornerKinematics, right: CornerKinematics,
                 static_camber_rad: tuple[float | None, float | None] = (None, None),
                 static_toe_in_rad: tuple[float | None, float | None] = (None, None)) -> None:
        if left.side <= 0 or right.side >= 0:
            raise ValueError("IndependentAxle needs a left corner (side +1) "
                             "and a right corner (side -1)")
        self.left = left
        self.right = right
        self.static_camber_rad = static_camber_rad
        self.static_toe_in_rad = static_toe_in_rad
        self.roll_centre_method = left.roll_centre_method
        self._pair = None  # both corners' coefficients, where they can be evaluated as a pair
        paired = left.pair_with(right) if left.pairable_table and right.pairable_table else None
        if paired is not None:
            self._pair, self._pair_fn = paired
        s0l, s0r = left.evaluate(0.0), right.evaluate(0.0)
        self._camber_shift = (
            0.0 if static_camber_rad[0] is None else static_camber_rad[0] - float(s0l.camber_rad),
            0.0 if static_camber_rad[1] is None else static_camber_rad[1] - float(s0r.camber_rad),
        )
        # toe-in -> steer: left steer = -toe_in, right steer = +toe_in
        self._steer_shift = (
            0.0 if static_toe_in_rad[0] is None else -static_toe_in_rad[0] - float(s0l.steer_rad),
            0.0 if static_toe_in_rad[1] is None else static_toe_in_rad[1] - float(s0r.steer_rad),
        )
        #: (2, 2): the shims added to each corner's (camber, steer) channels
        self._shims = np.array([[self._camber_shift[0], self._steer_shift[0]],
                                [self._camber_shift[1], self._steer_shift[1]]])

    @property
    def travel_range_m(self) -> tuple[float, float]:
        a, b = self.left.travel_range_m, self.right.travel_range_m
        return (max(a[0], b[0]), min(a[1], b[1]))

    def _shift(self, st: CornerState, i: int) -> CornerState:
        if self._camber_shift[i] == 0.0 and self._steer_shift[i] == 0.0:
            return st
        return CornerState(
            camber_rad=st.camber_rad + self._camber_shift[i],
            steer_rad=st.steer_rad + self._steer_shift[i],
            cp_y_m=st.cp_y_m, force_line_tan=st.force_line_tan,
            spring_travel_m=st.spring_travel_m, spring_ir=st.spring_ir,
            bar_travel_m=st.bar_travel_m, bar_ir=st.bar_ir, ic_y_m=st.ic_y_m, ic_z_m=st.ic_z_m,
        )

    def evaluate(self, travel_left, travel_right, rack_m=0.0) -> AxleState:
        sl = self._shift(self.left.evaluate(travel_left, rack_m), 0)
        sr = self._shift(self.right.evaluate(travel_right, rack_m), 1)
        # each matrix the shape of its channels: the travel's, or a batch's setups where a
        # coefficient is one per setup
        def both(f):
            return np.broadcast_shapes(np.shape(getattr(sl, f)), np.shape(getattr(sr, f)))

        sj = np.zeros(both("spring_ir") + (2, 2))
        sj[..., 0, 0] = sl.spring_ir
        sj[..., 1, 1] = sr.spring_ir
        bj = np.zeros(both("bar_ir") + (2, 2))
        bj[..., 0, 0] = sl.bar_ir
        bj[..., 1, 1] = sr.bar_ir
        G = np.zeros(both("force_line_tan") + (2, 2))
        G[..., 0, 0] = sl.force_line_tan
        G[..., 1, 1] = sr.force_line_tan
        h, y, par = roll_centre_from_lines(sl.cp_y_m, G[..., 0, 0], sr.cp_y_m, G[..., 1, 1])
        return AxleState(left=sl, right=sr, spring_jacobian=sj, bar_jacobian=bj,
                         jacking_matrix=G, roll_centre_height_m=h, roll_centre_lateral_m=y,
                         roll_centre_parallel=par)

    def evaluate_channels(self, travel_left, travel_right) -> AxleChannels:
        """Both corners' raw channels stacked; the matrices are diagonal (independent corners)."""
        out = None
        if self._pair is not None:  # tables on one travel grid: one compiled pass
            out = self._pair_fn(self.left, self.right, travel_left, travel_right,
                                self._pair, self._shims)
        if out is None and getattr(self.left, "raw_into", False) and getattr(
                self.right, "raw_into", False) and np.shape(travel_left) == np.shape(travel_right):
            # both corners write their channels straight into the pair's array
            v = np.empty(np.shape(travel_left) + (2, 8))
            self.left.raw(travel_left, out=v[..., 0, :])
            self.right.raw(travel_right, out=v[..., 1, :])
            h, y = np.empty(v.shape[:-2]), np.empty(v.shape[:-2])
            finish_axle(self._shims, v.reshape(-1, 2, 8), h.reshape(-1), y.reshape(-1))
        elif out is None:
            v = np.stack(np.broadcast_arrays(self.left.raw(travel_left),
                                             self.right.raw(travel_right)), -2)
            h, y = np.empty(v.shape[:-2]), np.empty(v.shape[:-2])
            finish_axle(self._shims, v.reshape(-1, 2, 8), h.reshape(-1), y.reshape(-1))
        else:
            v, h, y = out
        return AxleChannels(values=v, spring_jacobian=None, bar_jacobian=None,
                            jacking_matrix=None, roll_centre_height_m=h, roll_centre_lateral_m=y)

    def frozen_motion_ratio(self) -> IndependentAxle:
        out = IndependentAxle(self.left.frozen_motion_ratio(), self.right.frozen_motion_ratio(),
                              self.static_camber_rad, self.static_toe_in_rad)
        out.anti = self.anti
        return out

    def describe(self) -> dict:
        return {"type": "independent", "left": self.left.describe(), "right": self.right.describe(),
                "roll_centre_method": self.roll_centre_method}


def alignment_offsets(static: AxleState, camber_rad, toe_in_rad):
    """Per-setup static alignment as offsets on an axle's channels: (N, 1, 2, 8) or None.

    ``camber_rad`` and ``toe_in_rad`` are (left, right) pairs in which a side's value may be
    one per setup (an (N, 1) array, ``fourdof.setups``); ``static`` is the axle's state at
    static ride built without those sides' alignment. Each such side gets, on its camber and
    steer channels (``RAW_CHANNELS`` 0 and 1), the difference between the setup's value and
    the axle's own static value (left steer = -toe-in, right steer = +toe-in), the shim
    ``IndependentAxle`` adds for a number: the change with travel and rack stays the
    geometry's. Every other channel gets 0. None where no side's value is an array.
    """
    per = [isinstance(v, np.ndarray) for v in (*camber_rad, *toe_in_rad)]
    if not any(per):
        return None
    n = next(np.shape(v)[0] for v in (*camber_rad, *toe_in_rad) if isinstance(v, np.ndarray))
    out = np.zeros((n, 1, 2, len(RAW_CHANNELS)))
    for i, cs in enumerate((static.left, static.right)):
        if isinstance(camber_rad[i], np.ndarray):
            out[..., i, 0] = np.asarray(camber_rad[i], float) - cs.camber_rad
        if isinstance(toe_in_rad[i], np.ndarray):
            sign = -1.0 if i == 0 else 1.0
            out[..., i, 1] = sign * np.asarray(toe_in_rad[i], float) - cs.steer_rad
    return out


def static_state(kin) -> AxleState:
    """``kin.evaluate(0.0, 0.0)``: the axle at static ride, kept on the model after the first
    call (the built models are immutable; a batch of setups shares one model across its
    members and asks for this state several times per member)."""
    st = getattr(kin, "_static_state_memo", None)
    if st is None:
        st = kin.evaluate(0.0, 0.0)
        try:
            kin._static_state_memo = st
        except AttributeError:  # pragma: no cover - a model without an instance dict
            pass
    return st

