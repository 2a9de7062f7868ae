"""The g-g envelope at one speed and the g-g-V envelope over speeds, with the cause of each limit.

A direction θ [deg] of the g-g plane sets the combined acceleration of the CG

    a_y = ρ cos θ,   a_x = ρ sin θ        (ISO 8855: a_y > 0 left turn, a_x > 0 speeding up)

so θ = 0 is pure cornering in a left turn, 90 pure drive, -90 pure braking, ±180 a right
turn. Each point is the quasi-steady state of ``fourdof.solve(vehicle, ay=a_y, speed=V,
ax=a_x)`` at the held speed V: a_y is the path-normal acceleration V^2/R, a_x the one along
the path. On the axes the components are exact: θ = 0 and 180 pass ``ax=0.0`` (the lateral
plane's own solve, so the envelope there is the lateral limit search's answer), θ = ±90 pass
``ay=0.0`` (a straight). A direction so near the longitudinal axis that a_y would need a
path radius beyond the solver's range (``RADIUS_RANGE_M``) is solved on the straight.

The limit of a direction (:func:`direction_limit`) is the largest ρ the car holds there (the
solve converges and the diagnosis finds nothing the car cannot keep: ``fourdof.analyses.limits``),
found as the lateral limit search finds its limit, to the same tolerance (``TOLERANCE_G``,
2.5e-4 g, on ρ):

1. *bracket*. Without a guess, ρ grows from ``START_M_S2`` (0.1 m/s^2) by steps from
   ``STEP_M_S2`` (0.5 m/s^2) doubling after each held point up to ``MAX_STEP_M_S2``
   (2 m/s^2), each point continued from the last held one (``initial=``), until a point
   cannot be held (or the cap, 5 g, is held). With a guess (the neighbouring directions'
   limits, extrapolated along θ), the first point is just inside it, continued from the
   neighbour's limit state, and the steps start at the guess band's width; a first point
   that fails makes it the bracket's top and the ramp from 0.1 m/s^2 its bottom.
2. *bisect* between the highest held and the lowest failing ρ to the tolerance, each trial
   continued from the highest held point.
3. *confirm* the top when its failure was solved from further than one ``STEP_M_S2`` below
   (a long step, or the neighbour's state): solved again from the bracket's bottom, a top
   that holds restarts the steps from there. So every limit has a failing neighbour within the
   tolerance that failed continued from within one lateral-search step, as the lateral search's.

The directions are taken in two chains from θ = 0 (searched from scratch, the lateral limit):
counter-clockwise through pure drive to 180 and clockwise through pure braking, each
direction guessed from the two before it in its chain and started from its neighbour's limit
state (continuation) when that neighbour is at most ``MAX_GUESS_ANGLE_DEG`` (15 deg) away,
else searched from 0.1 m/s^2; with 72 directions a direction costs about twelve solves. With
``mirror`` (a left/right symmetric car only, ``fourdof.analyses.audit_chassis.asymmetries``)
the directions with a_y < 0 are the mirror images (a_y -> -a_y, FL <-> FR, RL <-> RR) of
those with a_y > 0.

The cause of a limit is the failing neighbour's, read as the lateral search reads it
(``limits.limit_cause``: a lifted wheel, front or rear lock under braking, driven-wheel spin or
the power limit under drive, a brake torque limit, front or rear axle saturation judged by the
cornering stiffness lost relative to the envelope's first point, a travel limit, a solver
failure). A direction held up to the cap has the cause ``cap``. A direction where not even
the first point (0.1 m/s^2) is held (pure drive above the car's top speed, where the drive
gives less than the drag) is flagged: ``held`` False, ρ NaN, the cause that point's. There,
braking gently needs drive too (the drag alone decelerates more): a braking direction whose
first point fails for the power limit steps ρ out by ``STEP_M_S2`` until a point is held and
searches on from there (the held ρ then start above 0; the limit is their top).

The g-g-V envelope (:func:`ggv_envelope`) is one g-g per speed, with the table lap-time
tools read: per speed ``ax_max_mps2`` (the largest a_x at a_y = 0, θ = 90), ``ax_min_mps2``
(the braking limit at a_y = 0, θ = -90, negative) and ``ay_max_mps2`` (θ = 0).

Units: SI (m/s, m/s^2, N) unless a name says g or deg.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..conventions import G0
from ..envelope_ranges import DEFAULT_DIRECTIONS, check_directions, check_speed, parse_speeds
from ..errors import ConvergenceError, InputError
from ..solver import get_assembly
from ..solver.diagnosis import CAP, KINDS, POWER_LIMIT, LimitCause, PointFailedError
from ..solver.options import RADIUS_RANGE_M, OperatingPoint
from ..sweep_ranges import CAP_G, START_M_S2, STEP_M_S2, TOLERANCE_G
from .audit_chassis import asymmetries
from .held_batch import solve_held_batch
from .limits import limit_cause, search_options, solve_held
from .progress import make_progress

#: the largest step of the bracketing ramp [m/s^2]
MAX_STEP_M_S2 = 2.0
#: a failure solved from further below than this [m/s^2] is confirmed from the bracket's
#: bottom (the lateral search's own step: its failures are solved from one step below)
CONFIRM_DISTANCE_M_S2 = STEP_M_S2
#: the guess band: half its width is this share of the guess, or half the change between
#: the two neighbours before, or four tolerances, whichever is widest
GUESS_BAND = 0.01

#: a neighbour further than this [deg] gives no guess (its limit state is too far from this
#: direction's for a good start: the direction is searched from 0.1 m/s^2 instead)
MAX_GUESS_ANGLE_DEG = 15.0

_MIRROR_CORNER = {"FL": "FR", "FR": "FL", "RL": "RR", "RR": "RL"}


def unit_direction(theta_deg: float) -> tuple[float, float]:
    """(cos θ, sin θ) of ``theta_deg`` [deg], exactly 0 and ±1 on the axes."""
    q = theta_deg / 90.0
    if q == round(q):
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][round(q) % 4]
    t = math.radians(theta_deg)
    return math.cos(t), math.sin(t)


def components(rho_m_s2: float, theta_deg: float, speed_m_s: float) -> tuple[float, float]:
    """(a_y, a_x) [m/s^2] of ρ ``rho_m_s2`` in the direction ``theta_deg`` at ``speed_m_s``:
    exact zeros on the axes; an a_y whose path radius V^2/a_y would exceed the solver's
    range is 0 (the straight)."""
    c, s = unit_direction(theta_deg)
    ay = rho_m_s2 * c if c != 0.0 else 0.0
    ax = rho_m_s2 * s if s != 0.0 else 0.0
    if ay != 0.0 and speed_m_s**2 / abs(ay) > RADIUS_RANGE_M[1]:
        ay = 0.0
    return ay, ax


def directions_deg(n: int) -> list[float]:
    """The ``n`` directions k 360/n [deg], k = 0 .. n-1, as angles in (-180, 180], ascending."""
    out = []
    for k in range(n):
        t = k * 360.0 / n
        out.append(t - 360.0 if t > 180.0 else t)
    return sorted(out)


@dataclass
class DirectionLimit:
    """The limit of one direction of the g-g plane.

    theta_deg : the direction [deg]; rho_m_s2 : the largest held |a| there [m/s^2]; ay_m_s2,
    ax_m_s2 : its components [m/s^2]; cause : the :class:`LimitCause` (``cap`` when held up
    to the cap); failing_point_causes : the failing neighbour's own diagnosis; bracket_m_s2 :
    (highest held, lowest failing) ρ [m/s^2]; iterations : Newton iterations of the limit
    point's solve; max_scaled_residual : its final scaled residual; solves : solver calls
    this direction made; point : the limit point's SolveResult (None when mirrored);
    mirrored_from_deg : the direction this one mirrors (None when solved); held : False when
    not even the search's first point (0.1 m/s^2) is held (e.g. pure drive above the car's
    top speed): a flagged direction, its ρ and components NaN, ``cause`` why that point fails.
    """

    theta_deg: float
    rho_m_s2: float
    ay_m_s2: float
    ax_m_s2: float
    cause: LimitCause
    failing_point_causes: list[LimitCause]
    bracket_m_s2: tuple[float, float]
    iterations: int
    max_scaled_residual: float
    solves: int
    point: Any = None
    mirrored_from_deg: float | None = None
    held: bool = True

    @property
    def rho_g(self) -> float:
        return self.rho_m_s2 / G0

    @property
    def ay_g(self) -> float:
        return self.ay_m_s2 / G0

    @property
    def ax_g(self) -> float:
        return self.ax_m_s2 / G0

    def to_dict(self) -> dict[str, Any]:
        return {"theta_deg": self.theta_deg, "held": self.held,
                "rho_m_s2": _finite(self.rho_m_s2), "rho_g": _finite(self.rho_g),
                "ax_m_s2": _finite(self.ax_m_s2), "ax_g": _finite(self.ax_g),
                "ay_m_s2": _finite(self.ay_m_s2), "ay_g": _finite(self.ay_g),
                "cause": self.cause.to_dict(),
                "failing_point_causes": [c.to_dict() for c in self.failing_point_causes],
                "bracket_m_s2": list(self.bracket_m_s2),
                "convergence": {"iterations": self.iterations,
                                "max_scaled_residual": _finite(self.max_scaled_residual)},
                "solves": self.solves, "mirrored_from_deg": self.mirrored_from_deg}

    def mirrored(self) -> DirectionLimit:
        """This limit mirrored left/right: θ -> 180 - θ, a_y -> -a_y, FL <-> FR, RL <-> RR."""
        t = 180.0 - self.theta_deg
        t = t - 360.0 if t > 180.0 else t
        return replace(self, theta_deg=t, ay_m_s2=-self.ay_m_s2 if self.ay_m_s2 else 0.0,
                       cause=_mirror_cause(self.cause),
                       failing_point_causes=[_mirror_cause(c) for c in self.failing_point_causes],
                       solves=0, point=None, mirrored_from_deg=self.theta_deg)


def _finite(x) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def _mirror_cause(c: LimitCause) -> LimitCause:
    text = c.text
    for a, b in (("FL", "\0"), ("FR", "FL"), ("\0", "FR"), ("RL", "\0"), ("RR", "RL"),
                 ("\0", "RR")):
        text = text.replace(a, b)
    return replace(c, text=text, corner=_MIRROR_CORNER.get(c.corner, c.corner))


#: colours of the cause kinds in the plots
CAUSE_COLOURS = dict(zip(KINDS, ("C0", "C1", "C3", "C5", "k", "C7", "C8", "C9", "C6", "C2",
                                 "C4", "y", "m", "c")))


@dataclass
class Envelope:
    """The g-g envelope of ``vehicle`` at ``speed_m_s``: one :class:`DirectionLimit` per
    direction, ascending θ; ``solves`` solver calls in ``wall_time_s`` [s]."""

    vehicle: str
    speed_m_s: float
    limits: list[DirectionLimit]
    solves: int = 0
    wall_time_s: float = 0.0
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def theta_deg(self) -> np.ndarray:
        return np.array([d.theta_deg for d in self.limits])

    @property
    def rho_m_s2(self) -> np.ndarray:
        return np.array([d.rho_m_s2 for d in self.limits])

    @property
    def ax_m_s2(self) -> np.ndarray:
        return np.array([d.ax_m_s2 for d in self.limits])

    @property
    def ay_m_s2(self) -> np.ndarray:
        return np.array([d.ay_m_s2 for d in self.limits])

    def at(self, theta_deg: float) -> DirectionLimit:
        """The limit in the direction ``theta_deg`` [deg] (one of the envelope's; 180 and
        -180 are the same)."""
        t = theta_deg - 360.0 * math.floor((theta_deg + 180.0) / 360.0)
        t = 180.0 if t == -180.0 else t
        for d in self.limits:
            if abs(d.theta_deg - t) < 1e-9:
                return d
        raise KeyError(f"no direction {theta_deg:g} deg in this envelope")

    def cause_counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for d in self.limits:
            out[d.cause.kind] = out.get(d.cause.kind, 0) + 1
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"vehicle": self.vehicle, "speed_m_s": self.speed_m_s,
                "directions": [d.to_dict() for d in self.limits],
                "cause_counts": self.cause_counts(), "solves": self.solves,
                "wall_time_s": self.wall_time_s, "settings": dict(self.settings)}

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame(self.rows())

    def rows(self) -> list[dict[str, Any]]:
        """One flat row per direction (the CSV's and the g-g-V polar table's columns)."""
        return [{"v_mps": self.speed_m_s, "theta_deg": d.theta_deg, "rho_mps2": d.rho_m_s2,
                 "ax_mps2": d.ax_m_s2, "ay_mps2": d.ay_m_s2, "ax_g": d.ax_g, "ay_g": d.ay_g,
                 "cause": d.cause.kind, "cause_axle": d.cause.axle,
                 "cause_corner": d.cause.corner, "iterations": d.iterations,
                 "solves": d.solves, "mirrored": d.mirrored_from_deg is not None,
                 "held": d.held}
                for d in self.limits]

    def table(self) -> str:
        lines = [f"{self.vehicle}: g-g envelope at {self.speed_m_s:g} m/s, {len(self.limits)} "
                 f"directions, {self.solves} solves, {self.wall_time_s:.1f} s "
                 f"(limit tolerance {self.settings.get('tolerance_g', TOLERANCE_G):g} g)",
                 "θ: a_y = ρ cos θ, a_x = ρ sin θ (0 left turn, 90 drive, -90 braking, 180 "
                 "right turn)", "",
                 f"  {'θ [deg]':>8s}{'a_x [g]':>9s}{'a_y [g]':>9s}{'|a| [g]':>9s}  cause"]
        for d in self.limits:
            m = " (mirrored)" if d.mirrored_from_deg is not None else ""
            if not d.held:
                lines.append(f"  {d.theta_deg:8.1f}{'-':>9s}{'-':>9s}{'-':>9s}  no point held "
                             f"(not even {START_M_S2:g} m/s^2): {d.cause.kind}{m}")
                continue
            lines.append(f"  {d.theta_deg:8.1f}{d.ax_g:9.3f}{d.ay_g:9.3f}{d.rho_g:9.3f}  "
                         f"{d.cause.kind}{m}")
        lines.append("")
        for kind, k in self.cause_counts().items():
            lines.append(f"  {k} directions: {kind}")
        return "\n".join(lines)

    def plot(self):
        """The envelope polygon (a_y across, a_x up, in g), its points coloured by cause."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7.5, 7))
        _draw(ax, self, "k", label=None)
        ax.set_title(f"{self.vehicle}: g-g envelope at {self.speed_m_s:g} m/s "
                     f"({len(self.limits)} directions)", fontsize=10)
        ax.legend(fontsize=8, loc="best", title="limit cause", title_fontsize=8)
        fig.tight_layout()
        return fig


def _draw(ax, env: Envelope, colour, label, points: bool = True) -> None:
    order = np.argsort(env.theta_deg)
    ay = np.append(env.ay_m_s2[order], env.ay_m_s2[order][:1]) / G0
    axx = np.append(env.ax_m_s2[order], env.ax_m_s2[order][:1]) / G0
    ax.plot(ay, axx, "-", color=colour, lw=1.2, label=label)
    if points:
        for kind in env.cause_counts():
            sel = [d for d in env.limits if d.cause.kind == kind]
            ax.plot([d.ay_g for d in sel], [d.ax_g for d in sel], "o", ms=5,
                    color=CAUSE_COLOURS.get(kind, "grey"), label=kind)
    ax.axhline(0, color="grey", lw=0.6)
    ax.axvline(0, color="grey", lw=0.6)
    ax.set_xlabel("lateral acceleration a_y [g] (left turn +)")
    ax.set_ylabel("longitudinal acceleration a_x [g] (drive +, braking -)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)


# -- the search of one direction ---------------------------------------------------------------
def _point_solver(vehicle, speed_m_s: float, theta_deg: float, options):
    def solve_at(rho: float, initial):
        ay, ax = components(rho, theta_deg, speed_m_s)
        return solve_held(vehicle, ay, initial, options=options, speed_m_s=speed_m_s, ax_m_s2=ax)
    return solve_at


def direction_limit(vehicle, speed_m_s: float, theta_deg: float, *, options=None,
                    tolerance_g: float = TOLERANCE_G, cap_g: float = CAP_G,
                    guess_m_s2: float | None = None, band_m_s2: float | None = None,
                    seed=None, reference=None) -> tuple[DirectionLimit, Any]:
    """The limit of the direction ``theta_deg`` [deg] at ``speed_m_s`` [m/s] (module
    docstring): (the :class:`DirectionLimit`, the search's first held point).

    ``guess_m_s2`` [m/s^2] with ``seed`` (a held SolveResult, e.g. the neighbouring
    direction's limit point): start just inside the guess (half-band ``band_m_s2``, default
    ``GUESS_BAND`` of the guess) from the seed's state. ``reference``: the point the axles'
    cornering stiffness is compared with for the cause (default: this search's first point).
    When even the first point (0.1 m/s^2) cannot be held, the direction is
    flagged (``held`` False, ρ NaN, the cause that point's).
    """
    options = search_options(options)
    solve_at = _point_solver(vehicle, speed_m_s, theta_deg, options)
    tol = tolerance_g * G0
    cap = cap_g * G0
    start = START_M_S2
    solves = 0

    def attempt(rho, initial):
        nonlocal solves
        solves += 1
        return solve_at(rho, initial)

    lo = lo_res = first = None
    hi = failure = hi_from = None
    step = STEP_M_S2
    if guess_m_s2 is not None and seed is not None:
        w = band_m_s2 if band_m_s2 is not None else GUESS_BAND * guess_m_s2
        w = max(w, 4.0 * tol)
        r = min(guess_m_s2 - w, cap)
        if r > start:
            try:
                lo_res = attempt(r, seed)
                lo, first, step = r, lo_res, 2.0 * w
            except PointFailedError as exc:
                hi, failure, hi_from = r, exc, None  # from another direction's state: confirm
    if lo is None:
        try:
            lo_res = attempt(start, None)
        except PointFailedError as exc:
            if exc.cause.kind == POWER_LIMIT and unit_direction(theta_deg)[1] < 0.0:
                # braking gently at a speed where the drag alone decelerates more than that
                # needs drive the engine cannot give (above its top speed): the held ρ start
                # further out, where the brakes take over from the drag
                lo_res, start = _coast_down_start(attempt, start, cap)
            if lo_res is None:
                return _not_held(theta_deg, exc, start, solves), None
        lo, first, step = start, lo_res, STEP_M_S2
        if hi is not None and hi <= lo:  # the guess's failure was not this direction's limit
            hi = failure = hi_from = None

    while True:
        # 1. steps up from the highest held point until one fails (or the known top is near)
        while hi is None or lo + step < hi:
            if hi is None and lo >= cap - 1e-12:
                break
            r = min(lo + step, cap)
            try:
                res = attempt(r, lo_res)
            except PointFailedError as exc:
                hi, failure, hi_from = r, exc, lo
                break
            lo, lo_res = r, res
            step = min(2.0 * step, max(MAX_STEP_M_S2, step))
        if hi is None:  # held up to the cap
            break
        # 2. bisection, each trial from the highest held point
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            try:
                res = attempt(mid, lo_res)
            except PointFailedError as exc:
                hi, failure, hi_from = mid, exc, lo
            else:
                lo, lo_res = mid, res
        # 3. a failure solved from far below (or from another direction) is confirmed
        if hi_from is not None and hi - hi_from <= CONFIRM_DISTANCE_M_S2 + 1e-12:
            break
        try:
            res = attempt(hi, lo_res)
        except PointFailedError as exc:
            failure, hi_from = exc, lo
            break
        lo, lo_res, hi, failure, hi_from = hi, res, None, None, None
        step = STEP_M_S2
    ay, ax = components(lo, theta_deg, speed_m_s)
    if failure is None:
        cause = LimitCause(CAP, f"no limit found up to the cap of {cap_g:g} g")
        fails: list[LimitCause] = []
        bracket = (lo, lo)
    else:
        cause, _ = limit_cause(vehicle, options, failure, lo_res,
                               reference if reference is not None else first)
        fails = list(failure.causes)
        bracket = (lo, hi)
    rec = lo_res.convergence
    out = DirectionLimit(theta_deg=float(theta_deg), rho_m_s2=float(lo), ay_m_s2=float(ay),
                         ax_m_s2=float(ax), cause=cause, failing_point_causes=fails,
                         bracket_m_s2=(float(bracket[0]), float(bracket[1])),
                         iterations=int(rec.iterations),
                         max_scaled_residual=float(rec.max_scaled_residual), solves=solves,
                         point=lo_res)
    return out, first


def _coast_down_start(attempt, start: float, cap: float):
    """(the first held point, its ρ) stepping ρ out by ``STEP_M_S2`` from ``start`` [m/s^2],
    each point from the start estimate, while the points fail for the drive's power limit;
    (None, start) when none is held."""
    r = start
    while r < cap:
        r = min(r + STEP_M_S2, cap)
        try:
            return attempt(r, None), r
        except PointFailedError as exc:
            if exc.cause.kind != POWER_LIMIT:
                return None, start
    return None, start


def _not_held(theta_deg: float, exc: PointFailedError, start: float, solves: int
              ) -> DirectionLimit:
    """The flagged limit of a direction where no point is held (the first one's causes)."""
    nan = math.nan
    return DirectionLimit(theta_deg=float(theta_deg), rho_m_s2=nan, ay_m_s2=nan, ax_m_s2=nan,
                          cause=exc.cause, failing_point_causes=exc.causes,
                          bracket_m_s2=(0.0, start), iterations=0, max_scaled_residual=nan,
                          solves=solves, held=False)


def _key(theta_deg: float) -> float:
    return round(theta_deg, 9) + 0.0


def _guess(chain: list[DirectionLimit]) -> tuple[float, float]:
    """(guess, half-band) [m/s^2] of the next direction of a chain from its last two limits."""
    r1 = chain[-1].rho_m_s2
    if len(chain) < 2 or not chain[-2].held:
        return r1, GUESS_BAND * r1
    d = r1 - chain[-2].rho_m_s2
    g = min(max(r1 + d, 0.5 * r1), 1.5 * r1)
    return g, max(GUESS_BAND * g, 0.5 * abs(d))


# -- the envelopes -----------------------------------------------------------------------------
def gg_envelope(vehicle, speed_m_s: float, directions: int = DEFAULT_DIRECTIONS, *,
                options=None, tolerance_g: float = TOLERANCE_G, mirror: bool = False,
                progress=None, batched: bool = True) -> Envelope:
    """The g-g envelope at ``speed_m_s`` [m/s]: each of ``directions`` directions (θ = k
    360/n deg) taken to its limit (module docstring). ``mirror``: compute the directions with
    a_y >= 0 only and mirror the others (a symmetric car only; ``directions`` even).
    ``progress``: True for a bar on a terminal, or an ``analyses.progress.Progress``.
    ``batched`` (default, without ``mirror``): every direction searched at once, one held
    batch per round, with the lateral search's own steps (:func:`gg_envelope_batched`);
    False: the directions one after the other, each guessed from its neighbours."""
    check_speed(speed_m_s, "speed_m_s")
    check_directions(directions, name="directions", mirror=mirror)
    if not (isinstance(tolerance_g, int | float) and 0 < tolerance_g < 0.1):
        raise InputError(f"tolerance_g: found {tolerance_g}, expected a positive tolerance "
                         "below 0.1 g")
    if mirror:
        asym = asymmetries(vehicle)
        if asym:
            raise InputError("mirror: the car is not left/right symmetric (" + "; ".join(asym)
                             + "), so its right turns are not mirrored left turns")
    options = search_options(options)
    if batched and not mirror:
        return gg_envelope_batched(vehicle, speed_m_s, directions, options=options,
                                   tolerance_g=tolerance_g, progress=progress)
    t0 = time.perf_counter()
    thetas = directions_deg(directions)
    solved = [t for t in thetas if not mirror or unit_direction(t)[0] >= 0.0]
    bar = make_progress(progress, len(solved), f"g-g at {speed_m_s:g} m/s")
    found: dict[float, DirectionLimit] = {}  # by θ rounded to 1e-9 deg
    try:
        zero, reference = direction_limit(vehicle, speed_m_s, 0.0, options=options,
                                          tolerance_g=tolerance_g)
        if not zero.held:
            raise ConvergenceError(f"the car cannot hold {START_M_S2:g} m/s^2 of lateral "
                                   f"acceleration at {speed_m_s:g} m/s: {zero.cause.kind}: "
                                   f"{zero.cause.text}")
        found[_key(0.0)] = zero
        bar.update(1, f"0 deg: {zero.rho_g:.3f} g")
        for sign in (1.0, -1.0):
            chain = [zero]
            for t in sorted((t for t in solved if t * sign > 0), key=abs):
                g, w = _guess(chain)
                near = (chain[-1].held and abs(t - chain[-1].theta_deg)
                        <= MAX_GUESS_ANGLE_DEG + 1e-9)
                d, _ = direction_limit(vehicle, speed_m_s, t, options=options,
                                       tolerance_g=tolerance_g, guess_m_s2=g if near else None,
                                       band_m_s2=w, seed=chain[-1].point, reference=reference)
                found[_key(t)] = d
                chain.append(d)
                bar.update(1, f"{t:g} deg: {d.rho_g:.3f} g")
    finally:
        bar.close()
    if mirror:
        for d in list(found.values()):
            m = d.mirrored()
            if _key(m.theta_deg) not in found:
                m.theta_deg = next(t for t in thetas if _key(t) == _key(m.theta_deg))
                found[_key(m.theta_deg)] = m
    limits = [found[_key(t)] for t in thetas]
    return Envelope(vehicle=vehicle.name, speed_m_s=float(speed_m_s), limits=limits,
                    solves=sum(d.solves for d in limits), wall_time_s=time.perf_counter() - t0,
                    settings={"directions": directions, "mirror": mirror,
                              "tolerance_g": tolerance_g, "start_m_s2": START_M_S2,
                              "step_m_s2": STEP_M_S2, "max_step_m_s2": MAX_STEP_M_S2,
                              "cap_g": CAP_G, "guess_band": GUESS_BAND,
                              "max_iterations": options.max_iterations})


@dataclass
class GGVEnvelope:
    """The g-g-V envelope: one :class:`Envelope` per speed (ascending)."""

    vehicle: str
    envelopes: list[Envelope]
    wall_time_s: float = 0.0

    @property
    def speeds_m_s(self) -> list[float]:
        return [e.speed_m_s for e in self.envelopes]

    @property
    def solves(self) -> int:
        return sum(e.solves for e in self.envelopes)

    def table_rows(self) -> list[dict[str, Any]]:
        """The lap-time table: per speed ``v_mps``, ``ax_max_mps2`` (θ = 90, drive),
        ``ax_min_mps2`` (θ = -90, braking, negative), ``ay_max_mps2`` (θ = 0) and their causes;
        NaN where that direction holds no point (its cause says why: e.g. the power limit above
        the car's top speed)."""
        out = []
        for e in self.envelopes:
            up, down, side = e.at(90.0), e.at(-90.0), e.at(0.0)
            out.append({"v_mps": e.speed_m_s, "ax_max_mps2": up.ax_m_s2,
                        "ax_min_mps2": down.ax_m_s2, "ay_max_mps2": side.ay_m_s2,
                        "ax_max_cause": up.cause.kind, "ax_min_cause": down.cause.kind,
                        "ay_max_cause": side.cause.kind})
        return out

    def table_frame(self):
        import pandas as pd

        return pd.DataFrame(self.table_rows())

    def polar_frame(self):
        """ρ(V, θ): one row per speed and direction (``Envelope.rows``)."""
        import pandas as pd

        return pd.DataFrame([r for e in self.envelopes for r in e.rows()])

    to_pandas = table_frame

    def to_dict(self) -> dict[str, Any]:
        table = [{k: _finite(v) if isinstance(v, float) else v for k, v in r.items()}
                 for r in self.table_rows()]
        return {"vehicle": self.vehicle, "speeds_m_s": self.speeds_m_s, "table": table,
                "envelopes": [e.to_dict() for e in self.envelopes],
                "solves": self.solves, "wall_time_s": self.wall_time_s}

    def table(self) -> str:
        n = len(self.envelopes[0].limits) if self.envelopes else 0
        lines = [f"{self.vehicle}: g-g-V envelope, {len(self.envelopes)} speeds x {n} "
                 f"directions, {self.solves} solves, {self.wall_time_s:.1f} s", "",
                 f"  {'V [m/s]':>8s}{'ax_max [m/s^2]':>15s}{'ax_min [m/s^2]':>15s}"
                 f"{'ay_max [m/s^2]':>15s}  causes (drive / braking / lateral)"]
        for r in self.table_rows():
            lines.append(f"  {r['v_mps']:8.2f}{r['ax_max_mps2']:15.3f}{r['ax_min_mps2']:15.3f}"
                         f"{r['ay_max_mps2']:15.3f}  {r['ax_max_cause']} / {r['ax_min_cause']}"
                         f" / {r['ay_max_cause']}")
        return "\n".join(lines)

    def plot(self):
        """Left: each speed's g-g polygon (colour: speed); right: the lap-time table vs V."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (a0, a1) = plt.subplots(1, 2, figsize=(13, 6))
        cmap = plt.get_cmap("viridis")
        n = len(self.envelopes)
        for k, e in enumerate(self.envelopes):
            _draw(a0, e, cmap(k / max(n - 1, 1)), label=f"{e.speed_m_s:g} m/s", points=False)
        a0.set_title(f"{self.vehicle}: g-g envelope per speed", fontsize=10)
        a0.legend(fontsize=7, loc="best", ncol=2)
        rows = self.table_rows()
        v = [r["v_mps"] for r in rows]
        for key, lab in (("ay_max_mps2", "a_y max (θ = 0)"), ("ax_max_mps2", "a_x max (θ = 90)"),
                         ("ax_min_mps2", "a_x min (θ = -90)")):
            a1.plot(v, [r[key] / G0 for r in rows], "o-", label=lab)
        a1.axhline(0, color="grey", lw=0.6)
        a1.set_xlabel("speed [m/s]")
        a1.set_ylabel("acceleration [g]")
        a1.set_title("the lap-time table", fontsize=10)
        a1.grid(alpha=0.3)
        a1.legend(fontsize=8)
        fig.tight_layout()
        return fig


def ggv_envelope(vehicle, speeds_m_s, directions: int = DEFAULT_DIRECTIONS, *, options=None,
                 tolerance_g: float = TOLERANCE_G, mirror: bool = False,
                 progress=None, batched: bool = True) -> GGVEnvelope:
    """The g-g-V envelope: :func:`gg_envelope` at each of ``speeds_m_s`` [m/s] (a list, or
    ``"10:90:5"``); ``directions`` a multiple of 4 (the table reads θ = 0, 90, -90).
    ``batched`` (default, without ``mirror``): every speed's every direction searched
    together, one held batch per round."""
    speeds = parse_speeds(speeds_m_s, "speeds_m_s")
    check_directions(directions, name="directions", quadrants=True, mirror=mirror)
    t0 = time.perf_counter()
    if batched and not mirror:
        opts = search_options(options)
        thetas = directions_deg(directions)
        pairs = [(float(v), t) for v in speeds for t in thetas]
        limits = _search_together(vehicle, pairs, options=opts, tolerance_g=tolerance_g,
                                  progress=progress)
        n = len(thetas)
        share = (time.perf_counter() - t0) / len(speeds)
        envs = [_batched_envelope(vehicle, v, directions, limits[i * n:(i + 1) * n],
                                  tolerance_g, CAP_G, opts, share)
                for i, v in enumerate(speeds)]
        return GGVEnvelope(vehicle=vehicle.name, envelopes=envs,
                           wall_time_s=time.perf_counter() - t0)
    bar = make_progress(progress, len(speeds), "g-g-V")
    envs = []
    try:
        for v in speeds:
            envs.append(gg_envelope(vehicle, v, directions, options=options,
                                    tolerance_g=tolerance_g, mirror=mirror))
            bar.update(1, f"{v:g} m/s")
    finally:
        bar.close()
    return GGVEnvelope(vehicle=vehicle.name, envelopes=envs, wall_time_s=time.perf_counter() - t0)


def parquet_bytes(frame) -> bytes:
    """``frame`` as the bytes of a Parquet file (pyarrow), for an atomic write."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    sink = pa.BufferOutputStream()
    pq.write_table(pa.Table.from_pandas(frame, preserve_index=False), sink)
    return sink.getvalue().to_pybytes()


__all__ = ["DirectionLimit", "Envelope", "GGVEnvelope", "components", "direction_limit",
           "directions_deg", "gg_envelope", "ggv_envelope", "parquet_bytes",
           "unit_direction"]


# -- every direction at once ---------------------------------------------------------------------
# The g-g with every direction searched together, one held batch per search round.
#
# The g-g envelope with every direction searched at once: one held batch per search round.
#
# The lateral limit search's own steps in every direction (a ramp from ``START_M_S2`` by the
# steps ``STEP_M_S2`` of the sweep, each point continued from the last held one, then bisection
# to ``TOLERANCE_G``): a steady state need not be unique past an axle's peak, and a longer step
# can land on another branch beyond the limit the continuation meets (so at θ = 0 the envelope
# is the lateral search's limit). Each round solves the trial point of every direction still
# open together, as one stack of points through the one Newton
# (``fourdof.analyses.held_batch.solve_held_batch``, which takes the points' longitudinal
# accelerations), each continued from its direction's highest held
# point. A point the batch does not hold (it did not converge in the batch's iteration budget,
# or converged where the diagnosis finds the car cannot keep it) is a failure of the round.
#
# The limit of each direction is then confirmed on its own: its lowest failing point is solved
# alone from the highest held state (``limits.solve_held``), which gives the failure's causes
# and, through ``limits.limit_cause``, the limit's cause as the sequential search reads it. A
# failing point that the single solve holds after all (the batch gave up where a single solve
# goes on) hands the direction to the sequential search (``direction_limit``), guessed just
# below it and continued from that point, so the answer is always the single solve's.
#
# Units: SI (m/s, m/s^2) unless a name says g or deg.

#: the most search rounds (a round is one held batch): the ramp's steps to the cap (5 g in
#: 0.5 m/s^2 steps, 98) and the bisection's (about 12)
MAX_ROUNDS = 120


def _starts(asm, speeds_m_s, trials, held) -> np.ndarray:
    """One start state per trial point: its direction's highest held state, else the
    assembly's start estimate at the point (at its speed [m/s])."""
    out = []
    for v, (ay, ax), res in zip(speeds_m_s, trials, held, strict=True):
        if res is not None:
            out.append(np.array(res.state, float))
        else:
            out.append(asm.initial_state(OperatingPoint.from_any(ay, v, None, ax)))
    return np.array(out)


def gg_envelope_batched(vehicle, speed_m_s: float, directions: int, *, options=None,
                        tolerance_g: float = TOLERANCE_G, cap_g: float = CAP_G,
                        progress=None) -> Envelope:
    """The g-g envelope at ``speed_m_s`` [m/s] over ``directions`` directions, searched
    together (the comment above); the same :class:`Envelope` as ``gg_envelope``."""
    t0 = time.perf_counter()
    thetas = directions_deg(directions)
    limits = _search_together(vehicle, [(float(speed_m_s), t) for t in thetas], options=options,
                              tolerance_g=tolerance_g, cap_g=cap_g, progress=progress)
    return _batched_envelope(vehicle, speed_m_s, directions, limits, tolerance_g, cap_g,
                             search_options(options), time.perf_counter() - t0)


def _batched_envelope(vehicle, speed_m_s, directions, limits, tolerance_g, cap_g, options,
                      wall_time_s) -> Envelope:
    return Envelope(vehicle=vehicle.name, speed_m_s=float(speed_m_s), limits=limits,
                    solves=sum(d.solves for d in limits), wall_time_s=wall_time_s,
                    settings={"directions": directions, "mirror": False, "batched": True,
                              "tolerance_g": tolerance_g, "start_m_s2": START_M_S2,
                              "step_m_s2": STEP_M_S2, "max_step_m_s2": STEP_M_S2,
                              "cap_g": cap_g, "max_iterations": options.max_iterations})


def _search_together(vehicle, pairs, *, options=None, tolerance_g: float = TOLERANCE_G,
                     cap_g: float = CAP_G, progress=None) -> list[DirectionLimit]:
    """The limit of every (speed [m/s], direction [deg]) pair of ``pairs``, all searched
    together (the comment above): one :class:`DirectionLimit` per pair, in their order."""
    options = search_options(options)
    asm = get_assembly(vehicle, options)
    m = len(pairs)
    tol, cap = tolerance_g * G0, cap_g * G0
    lo = np.zeros(m)
    hi = np.full(m, np.inf)
    trial = np.full(m, START_M_S2)
    held: list = [None] * m
    first: list = [None] * m
    solves = np.zeros(m, int)
    done = np.zeros(m, bool)
    bar = make_progress(progress, None, f"g-g: {m} directions together")
    try:
        for _ in range(MAX_ROUNDS):
            open_ = np.nonzero(~done)[0]
            if open_.size == 0:
                break
            pts = [components(trial[k], pairs[k][1], pairs[k][0]) for k in open_]
            speeds = [pairs[k][0] for k in open_]
            out = solve_held_batch(vehicle, [p[0] for p in pts], options=options,
                                   speeds=speeds, axs=[p[1] for p in pts],
                                   start=_starts(asm, speeds, pts, [held[k] for k in open_]))
            for j, k in enumerate(open_):
                solves[k] += 1
                if out[j] is not None:
                    lo[k], held[k] = trial[k], out[j]
                    if first[k] is None:
                        first[k] = out[j]
                elif held[k] is None:  # not even the first point: the sequential search's
                    done[k] = True       # (a coast-down start, or a flagged direction)
                    continue
                else:
                    hi[k] = trial[k]
                if np.isinf(hi[k]):  # the ramp, by the lateral search's steps
                    if lo[k] >= cap - 1e-12:
                        done[k] = True
                        continue
                    trial[k] = min(lo[k] + STEP_M_S2, cap)
                elif hi[k] - lo[k] <= tol:
                    done[k] = True
                else:
                    trial[k] = 0.5 * (lo[k] + hi[k])
            bar.update(0, f"{int(done.sum())} of {m} directions bracketed")
        else:  # pragma: no cover - the rounds bound the ramp and the bisection
            raise ConvergenceError(f"the g-g search did not close in {MAX_ROUNDS} rounds")
        # the causes' reference: the first held point of each speed's lateral direction
        lateral = {v: first[q] for q, (v, t) in enumerate(pairs)
                   if t == 0.0 and first[q] is not None}
        limits = []
        for k, (v, t) in enumerate(pairs):
            ref = lateral.get(v) or first[k]
            if held[k] is None:
                d, _ = direction_limit(vehicle, v, t, options=options, tolerance_g=tolerance_g,
                                       reference=ref)
                d.solves += int(solves[k])
                limits.append(d)
            else:
                limits.append(_confirmed(vehicle, v, t, lo[k], hi[k], held[k], first[k], ref,
                                         int(solves[k]), options, tolerance_g))
            bar.update(1, f"{v:g} m/s, {t:g} deg: {limits[-1].rho_g:.3f} g")
    finally:
        bar.close()
    return limits


def _confirmed(vehicle, speed_m_s, theta, lo, hi, lo_res, first, reference, solves, options,
               tolerance_g) -> DirectionLimit:
    """One direction's limit from the batched bracket (lo, hi): its failing point solved on its
    own from the highest held state for the cause, or (held after all) the sequential search
    from there."""
    rec = lo_res.convergence
    ay, ax = components(lo, theta, speed_m_s)
    if np.isinf(hi):  # held up to the cap
        return DirectionLimit(theta_deg=float(theta), rho_m_s2=float(lo), ay_m_s2=float(ay),
                              ax_m_s2=float(ax),
                              cause=LimitCause(CAP, f"no limit found up to {lo / G0:g} g"),
                              failing_point_causes=[], bracket_m_s2=(float(lo), float(lo)),
                              iterations=int(rec.iterations),
                              max_scaled_residual=float(rec.max_scaled_residual), solves=solves,
                              point=lo_res)
    ay_hi, ax_hi = components(hi, theta, speed_m_s)
    try:
        res = solve_held(vehicle, ay_hi, lo_res, options=options, speed_m_s=speed_m_s,
                         ax_m_s2=ax_hi)
    except PointFailedError as failure:
        cause, _ = limit_cause(vehicle, options, failure, lo_res, reference or first)
        return DirectionLimit(theta_deg=float(theta), rho_m_s2=float(lo), ay_m_s2=float(ay),
                              ax_m_s2=float(ax), cause=cause,
                              failing_point_causes=list(failure.causes),
                              bracket_m_s2=(float(lo), float(hi)), iterations=int(rec.iterations),
                              max_scaled_residual=float(rec.max_scaled_residual),
                              solves=solves + 1, point=lo_res)
    # the batch gave this point up, a single solve holds it: the sequential search goes on
    d, _ = direction_limit(vehicle, speed_m_s, theta, options=options, tolerance_g=tolerance_g,
                           guess_m_s2=hi + 4.0 * tolerance_g * G0,
                           band_m_s2=2.0 * tolerance_g * G0, seed=res,
                           reference=reference or first)
    d.solves += solves + 1
    return d
