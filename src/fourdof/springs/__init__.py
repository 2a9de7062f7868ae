"""Springs & bars block: elastic wheel forces from wheel travel through the installation ratios.

Owns: the wheel rate of each corner (spring rate x IR^2, varying with
travel), the anti-roll bar's roll-only wheel force converted from its bench
rate through its installation ratio, bump stops, and the static spring
preloads that hold the car at its design ride position.

Takes: the spring/bar/stop data of an axle and the kinematic state (spring
and bar travels and their 2x2 installation Jacobians) from the kinematics
block.

Forces are *generalised* wheel forces by virtual work: a spring of force
F_s whose compression x depends on the wheel travels s gives the wheels
``Q_j = sum_i F_s,i * dx_i/ds_j``. For an independent corner that is
``F_s * IR``; for a solid axle the spring base couples the two sides.

Formulas (stated once; tested against hand calculations):

* spring wheel rate ``k_w = k_s * IR^2``; two springs give roll stiffness
  ``K = k_w * t^2 / 2`` [N m/rad];
* anti-roll bar of bench rate ``k_b`` (force per displacement at one arm end,
  the other held) acts on the arm-end travel difference: arm force
  ``F_L = k_b * (x_L - x_R)``, ``F_R = -F_L``; with arm/wheel ratio ``r`` on
  track ``t`` it gives ``K_bar = k_b * r^2 * t^2`` [N m/rad] and nothing in heave;
* bump stop of rate ``k`` at wheel-travel gap ``g``: ``k * softplus(s - g)``,
  smoothed over 0.5 mm so that Newton's Jacobian stays continuous.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..kinematics.base import AxleState, channels_from_state
from ..kinematics.base import static_state as _static
from ..per_setup import number_or_per_setup as _number
from ..per_setup import side_by_side

# the registered elastic elements, one import line each (the import registers the class)
from . import anti_roll_bar as _anti_roll_bar  # noqa: F401
from . import bump_stop as _bump_stop
from . import corner_spring as _corner_spring  # noqa: F401
from . import third_spring as _third_spring  # noqa: F401
from .bump_stop import softplus_array as softplus_array
from .elements import ELEMENTS as ELEMENTS
from .elements import LINKAGE_ELEMENTS as LINKAGE_ELEMENTS
from .elements import REGISTERED as REGISTERED
from .elements import AxleElement as AxleElement
from .elements import axle_elements, linkage_elements, square_jacobian, transposed_times
from .elements import in_read_order as in_read_order
from .kernels import elastic_rows

BUMP_STOP_SMOOTHING_M = _bump_stop.SMOOTHING_M


@dataclass(frozen=True)
class ElasticForces:
    """Generalised wheel forces of one axle, change from static [N], shape (..., 2) (left, right).

    Positive pushes the wheel down and the body up.
    """

    spring: np.ndarray
    bar: np.ndarray
    bump_stop: np.ndarray

    @property
    def total(self) -> np.ndarray:
        return self.spring + self.bar + self.bump_stop


@dataclass(frozen=True)
class ElasticConstants:
    """What the springs & bars block needs of one axle, computed once (SI, shape (..., 2)).

    A leading setup axis is allowed on every array (a batch of setups): the
    formulas broadcast over it.

    spring_rate_N_per_m : (left, right) spring rates at the springs [N/m]
    bar_rate_N_per_m : bar bench rate [N/m] (0 where the axle has no bar)
    stop_rate_N_per_m, stop_gap_m, stop_force_static_N : bump stops (rate 0 where none),
        or None when no corner of the axle has one
    preload_N : spring forces at static [N] (left, right)
    static_generalised_N : generalised spring wheel forces at static [N] (left, right)
    bar_axles : for both axles' constants in one (``axle_pair``), which axles have a bar
        ((2, 1) booleans), or None (every axle the constants cover has one where ``has_bar``)
    axle_count : 1 (one axle's constants), or 2 (both axles', ``axle_pair``)
    """

    spring_rate_N_per_m: np.ndarray
    bar_rate_N_per_m: np.ndarray | float
    stop_rate_N_per_m: np.ndarray | None
    stop_gap_m: np.ndarray | None
    stop_force_static_N: np.ndarray | None
    preload_N: np.ndarray
    static_generalised_N: np.ndarray
    has_bar: bool = True
    bar_axles: np.ndarray | None = None
    axle_count: int = 1

    #: the fields with one value per side (left, right), and per axle; the stops' three
    #: are None where the axle has none (a stack of setups and its checks iterate these)
    PER_SIDE: ClassVar[tuple[str, ...]] = ("spring_rate_N_per_m", "preload_N",
                                           "static_generalised_N")
    STOPS: ClassVar[tuple[str, ...]] = ("stop_rate_N_per_m", "stop_gap_m",
                                        "stop_force_static_N")
    PER_AXLE: ClassVar[tuple[str, ...]] = ("bar_rate_N_per_m",)


def elastic_constants(axle, preload_N, static_generalised_N) -> ElasticConstants:
    """The springs & bars block's constants of ``axle`` (rates, stops, static preloads), from
    its linkage elements (``linkage_elements``: corner springs, bar, bump stops)."""
    els = linkage_elements(axle, preload_N, static_generalised_N)
    springs_, bar, stops = els["spring"], els["bar"], els["bump_stop"]
    kb = bar.bench_rate_N_per_m if bar is not None else 0.0
    has_bar = bar is not None and bool(np.any(kb > 0.0))
    k_bs, gap, f0 = ((None, None, None) if stops is None
                     else (stops.rate_N_per_m, stops.gap_m, stops.static_force_N))
    return ElasticConstants(spring_rate_N_per_m=springs_.rate_N_per_m, bar_rate_N_per_m=kb,
                            stop_rate_N_per_m=k_bs, stop_gap_m=gap, stop_force_static_N=f0,
                            preload_N=springs_.preload_N,
                            static_generalised_N=springs_.static_generalised_N,
                            has_bar=has_bar)


def elastic_rows_constants(c: ElasticConstants) -> tuple:
    """The constants of ``c`` as the kernel ``elastic_rows`` reads them (rows layout, P
    setups): spring rates, preloads, static generalised forces (P, A, 2), bar rates (P, A),
    stop rates, gaps and static forces (P', A, 2) (zeros where there are none); built once
    per constants object."""
    hit = c.__dict__.get("_rows")
    if hit is not None:
        return hit
    A = c.axle_count
    side = [np.asarray(x, float) for x in (c.spring_rate_N_per_m, c.preload_N,
                                           c.static_generalised_N)]
    kb = np.asarray(c.bar_rate_N_per_m, float)
    lead = np.broadcast_shapes(*(x.shape[:-1] for x in side), kb.shape)
    # one setup count P for the four: broadcast over their leading shapes
    # C order whatever the inputs' (a stack's per-setup arrays may come in any): the kernel
    # reads C-contiguous rows
    k, pre, q0 = (np.array(np.broadcast_to(x, lead + (2,)), order="C").reshape(-1, A, 2)
                  for x in side)
    kb = np.array(np.broadcast_to(kb, lead), order="C").reshape(-1, A)
    if c.stop_rate_N_per_m is None:
        stops = (_NO_STOPS[A],) * 3
    else:
        st = [np.asarray(x, float) for x in (c.stop_rate_N_per_m, c.stop_gap_m,
                                             c.stop_force_static_N)]
        sl = np.broadcast_shapes(*(x.shape for x in st))
        stops = tuple(np.array(np.broadcast_to(x, sl), order="C").reshape(-1, A, 2)
                      for x in st)
    out = c.__dict__["_rows"] = (k, pre, q0, kb, *stops)  # a cache, not a field
    return out


_NO_STOPS = {1: np.zeros((1, 1, 2)), 2: np.zeros((1, 2, 2))}
_NO_MATRICES = np.zeros((1, 1, 2, 2))


def elastic_terms(c: ElasticConstants, ch, travel):
    """(spring, bar or None, bump stop or None) wheel force changes [N] (..., 2).

    ``ch`` is the axle's packed kinematic state (``AxleChannels``): spring and bar
    travels and installation ratios, with 2x2 Jacobians where the sides are coupled
    (for ``axle_pair`` constants, both axles' channels (..., 2 axles, 2 sides, CH.size), not
    coupled). The kernel ``elastic_rows`` on its rows.
    """
    A = c.axle_count
    v = np.asarray(ch.values, float)
    lead = v.shape[:v.ndim - 1 - A]
    v4 = v.reshape((-1, A, 2, v.shape[-1]))
    n = v4.shape[0]
    t = np.empty(lead + (A, 2) if A == 2 else lead + (2,))
    t[...] = travel
    mats = []
    for m in (ch.spring_jacobian, ch.bar_jacobian):
        mats.append(_NO_MATRICES if m is None else
                    np.array(np.broadcast_to(m, lead + (2, 2)), float, order="C").reshape(n, 1, 2, 2))
    coupled = np.array([[ch.spring_jacobian is not None, ch.bar_jacobian is not None]] * A)
    out = np.empty((4, n, A, 2))
    elastic_rows(v4, t.reshape(n, A, 2), *elastic_rows_constants(c), BUMP_STOP_SMOOTHING_M,
                 *mats, coupled, out)
    shape = t.shape
    spring = out[0].reshape(shape)
    bar = out[1].reshape(shape) if c.has_bar else None
    bump = out[2].reshape(shape) if c.stop_rate_N_per_m is not None else None
    return spring, bar, bump


def axle_pair(front: ElasticConstants, rear: ElasticConstants) -> ElasticConstants:
    """Both axles' constants as one, an axle axis before the side axis (per-side arrays
    (..., 2 axles, 2 sides), per-axle numbers (..., 2 axles)): ``elastic_terms`` then gives
    both axles in one call on channels of shape (..., 2 axles, 2 sides, CH.size) whose sides are
    not coupled (no installation Jacobians). An axle without bump stops gets rate 0."""
    cs = (front, rear)

    def sides(vals):
        return np.stack(np.broadcast_arrays(*(np.asarray(x, float) for x in vals)), -2)

    with_stops = [c for c in cs if c.stop_rate_N_per_m is not None]
    stops: dict = {}
    for name in ElasticConstants.STOPS:
        stops[name] = (None if not with_stops else sides(
            [getattr(c, name) if c.stop_rate_N_per_m is not None
             else np.zeros_like(getattr(with_stops[0], name)) for c in cs]))
    bars = [c.has_bar for c in cs]
    return ElasticConstants(
        spring_rate_N_per_m=sides([c.spring_rate_N_per_m for c in cs]),
        bar_rate_N_per_m=np.stack(np.broadcast_arrays(
            *(np.asarray(c.bar_rate_N_per_m, float) for c in cs)), -1),
        preload_N=sides([c.preload_N for c in cs]),
        static_generalised_N=sides([c.static_generalised_N for c in cs]),
        has_bar=any(bars), bar_axles=None if all(bars) else np.array(bars)[:, None],
        axle_count=2, **stops)


def elastic_total_from(c: ElasticConstants, ch, travel) -> np.ndarray:
    """Total elastic wheel force change [N] (..., 2): spring + bar + bump stop."""
    q, bar, bump = elastic_terms(c, ch, travel)
    if bar is not None:
        q = q + bar
    if bump is not None:
        q = q + bump
    return q


def elastic_parts_from(c: ElasticConstants, ch, travel) -> ElasticForces:
    """Spring, bar and bump-stop wheel force changes [N] (..., 2)."""
    spring, bar, bump = elastic_terms(c, ch, travel)
    zero = np.zeros_like(spring)
    return ElasticForces(spring=spring, bar=zero if bar is None else bar,
                         bump_stop=zero if bump is None else bump)


def elastic_parts(axle, ch, travel, preload_N, static_generalised_N) -> ElasticForces:
    """Spring, bar and bump-stop wheel force changes [N] (..., 2) from packed kinematics."""
    return elastic_parts_from(elastic_constants(axle, preload_N, static_generalised_N), ch,
                              travel)


def elastic_total(axle, ch, travel, preload_N, static_generalised_N) -> np.ndarray:
    """Total elastic wheel force change [N] (..., 2) from packed kinematics."""
    return elastic_total_from(elastic_constants(axle, preload_N, static_generalised_N), ch,
                              travel)


def _spring_rates(axle) -> np.ndarray:
    """(left, right) spring rates [N/m]: (2,), or (N, 1, 2) for one rate per setup."""
    return side_by_side(axle.springs[0].rate_N_per_m, axle.springs[1].rate_N_per_m)


def spring_preloads(axle, static_sprung_loads_N, static_state: AxleState | None = None
                    ) -> np.ndarray:
    """Spring forces at static [N] (left, right) that carry the static sprung corner loads.

    Solves ``J(0)^T F = N`` with the static installation Jacobian (``static_state``: the
    axle's kinematic state at static, if already evaluated).
    """
    st = _static(axle.kinematics) if static_state is None else static_state
    J = square_jacobian(st.spring_jacobian)  # (2, 2), or (..., 2, 2) per setup
    q = np.asarray(static_sprung_loads_N, float)  # (2,), or one pair per setup (..., 2)
    return np.linalg.solve(np.swapaxes(J, -1, -2), q[..., None])[..., 0]


def elastic_forces(axle, state: AxleState, travel, preload_N, static_generalised_N=None
                   ) -> ElasticForces:
    """Elastic wheel forces (change from static) at wheel travel ``travel`` (..., 2) [m].

    ``static_generalised_N`` (from ``axle_static_generalised``) may be passed to skip
    re-evaluating the static kinematics in a hot loop.
    """

    static = (axle_static_generalised(axle, preload_N) if static_generalised_N is None
              else static_generalised_N)
    return elastic_parts(axle, channels_from_state(state), travel, preload_N, static)


def roll_stiffness(axle, ch) -> dict:
    """Suspension roll stiffness [N m/rad] (spring, bar, total) at one kinematic state.

    ``ch`` is the axle's packed state (``AxleChannels``) at one point (or one per setup of a
    batch: leading axes): the installation Jacobians (diagonal when independent) and the
    contact-patch lever arms y. The corner springs' and the bar's own
    ``roll_stiffness_N_m_per_rad`` (``corner_spring``, ``anti_roll_bar``):
    K = y^T J^T k J y for the springs and y^T Jb^T k_b [[1, -1], [-1, 1]] Jb y for the bar.
    """
    track = getattr(axle, "track_m", None)  # the lever arms are the channels' own y
    ks = LINKAGE_ELEMENTS["spring"].from_axle(axle).roll_stiffness_N_m_per_rad(track, ch)
    bar = LINKAGE_ELEMENTS["bar"].from_axle(axle)
    kbar = bar.roll_stiffness_N_m_per_rad(track, ch) if bar is not None else _no_roll(ch)
    return {"spring": ks, "bar": kbar, "total": ks + kbar}


def _no_roll(ch):
    """No roll stiffness [N m/rad] (an axle without a bar), shaped as ``ch``'s points."""
    return _number(np.zeros(np.shape(ch.values)[:-2]))


def _listed(x):
    """(left, right) as a list where they are two numbers; per-setup values stay an array."""
    return x.tolist() if np.ndim(x) == 1 else x


def axle_static_generalised(axle, preload_N) -> np.ndarray:
    """Generalised spring wheel forces at static travel [N] (left, right)."""
    st = _static(axle.kinematics)
    return transposed_times(preload_N, st.spring_jacobian)


def static_rates(axle, static_state: AxleState | None = None) -> dict:
    """Static rates of an axle (rigid tyres): wheel rates and roll stiffnesses.

    Returns a dict (SI): ``wheel_rate_N_per_m`` (left, right) = k_s IR^2,
    ``bar_wheel_rate_N_per_m`` (roll-only, per wheel), ``spring_roll_stiffness_N_m_per_rad``,
    ``bar_roll_stiffness_N_m_per_rad``, ``roll_stiffness_N_m_per_rad``,
    ``heave_rate_N_per_m`` (both wheels together), and ``elements``: each registered
    element's (``fourdof.springs.elements``) own heave rate and roll stiffness, included in
    the axle's.
    """
    st = _static(axle.kinematics) if static_state is None else static_state
    ch = channels_from_state(st)
    k = _spring_rates(axle)
    kb = axle.bar.bench_rate_N_per_m if axle.bar is not None else 0.0
    # the installation ratios: (2,), or (N, 1, 2) where one is per setup (linear corners)
    ir = side_by_side(_number(st.left.spring_ir), _number(st.right.spring_ir))
    irb = side_by_side(_number(st.left.bar_ir), _number(st.right.bar_ir))
    # every element's static rates: the linkage ones (springs, bar, stops), then the ones the
    # axle carries (a third spring...), each its own ``heave_rate_N_per_m`` and
    # ``roll_stiffness_N_m_per_rad``
    linkage = {key: el for key, el in linkage_elements(axle, None, None).items()
               if el is not None}
    rates = {key: (el.heave_rate_N_per_m(ch), el.roll_stiffness_N_m_per_rad(axle.track_m, ch))
             for key, el in linkage.items()}
    heave, spring_roll = rates.pop("spring")
    bar_roll = rates["bar"][1] if "bar" in rates else _no_roll(ch)
    for dh, _dk in rates.values():  # the bar and the stops add no static heave rate
        heave = _number(heave + dh)
    elements, element_roll = {}, 0.0
    for el in axle_elements(axle):
        dh, dk = (el.heave_rate_N_per_m(ch), el.roll_stiffness_N_m_per_rad(axle.track_m, ch))
        heave, element_roll = _number(heave + dh), _number(element_roll + dk)
        elements[el.key] = {"heave_rate_N_per_m": dh, "roll_stiffness_N_m_per_rad": dk}
    return {
        "wheel_rate_N_per_m": _listed(wheel_rate(k, ir)),
        "spring_installation_ratio": _listed(ir),
        "bar_installation_ratio": _listed(irb),
        "bar_wheel_rate_N_per_m": _listed(wheel_rate(kb, irb)),
        "spring_roll_stiffness_N_m_per_rad": spring_roll,
        "bar_roll_stiffness_N_m_per_rad": bar_roll,
        "roll_stiffness_N_m_per_rad": spring_roll + bar_roll + element_roll,
        "heave_rate_N_per_m": heave,
        "elements": elements,
    }


def series(k1, k2):
    """Two rates in series [same unit]; inf is rigid (either may be one per setup)."""
    if np.ndim(k1) or np.ndim(k2):
        with np.errstate(invalid="ignore", divide="ignore"):  # inf / inf where rigid: not taken
            return np.where(np.isinf(k1), k2, np.where(np.isinf(k2), k1, k1 * k2 / (k1 + k2)))
    if np.isinf(k1):
        return k2
    if np.isinf(k2):
        return k1
    return k1 * k2 / (k1 + k2)


def tyre_roll_stiffness(tyre_rates_N_per_m, track_m) -> float:
    """Roll stiffness of an axle's two tyres [N m/rad], ``K_t = k_t t^2 / 2`` with ``k_t`` the
    mean of the (left, right) vertical rates [N/m] and ``t`` the track [m]; inf where a tyre
    is rigid."""
    if any(math.isinf(k) for k in tyre_rates_N_per_m):
        return math.inf
    return 0.5 * float(np.mean(tyre_rates_N_per_m)) * _number(track_m)**2


def heave_rate_with_tyres(suspension_heave_N_per_m, tyre_rates_N_per_m):
    """An axle's heave rate [N/m] (both wheels) with its tyres in series,
    ``series(k_susp, k_L + k_R)`` (inf tyres: rigid); 1 N/m where the suspension has no heave
    rate (the start estimate's guard). ``suspension_heave_N_per_m`` may be one per setup."""
    k_susp = suspension_heave_N_per_m
    k_tyre = sum(k for k in tyre_rates_N_per_m)
    if np.ndim(k_susp) == 0:
        return series(k_susp, k_tyre) if k_susp > 0 else 1.0
    return np.where(k_susp > 0, series(k_susp, k_tyre), 1.0)


def wheel_rate(spring_rate_N_per_m, installation_ratio):
    """Wheel rate [N/m] of a spring through its installation ratio: ``k_w = k_s IR^2``."""
    return spring_rate_N_per_m * installation_ratio * installation_ratio
