"""The one limit finder and its structured causes.

Every analysis that asks "how much lateral acceleration can this car hold"
(the ISO 4138 sweeps, the convergence ladder, the calibration audit, the
balance comparison, the report) asks :func:`search_limit` here, so one car on
one test gives one answer wherever it is asked.

The search: |ay| is stepped from ``START_M_S2`` (0.1 m/s^2) by ``STEP_M_S2``
(0.5 m/s^2), each point continued from the last, until a point cannot be held
(or the cap, 5 g, is reached); the limit is then bisected between the last
held and the first failing point to ``TOLERANCE_G`` (2.5e-4 g), each trial
continued from the highest held point. The limit point is the last held point
of the bisection; its cause is the failing neighbour's.

Batched (``batch``, :func:`held_batch`: the sweeps on a held radius or speed and
:func:`find_limit`, so every caller gets the same number): the steps are solved
``GRID_BATCH`` at a time as one array problem (``fourdof.analyses.held_batch``), each from
its own start estimate. The batch only ever holds points; a step it gives back
starts the narrowing (``held_batch.narrow``): rounds of up to ``ROUND_CANDIDATES``
candidates between the highest held point and the step (the step itself included
in the first round), each round one batch started on the secant through the two
highest held points; the highest held candidate becomes the bracket's bottom and
the next one above it its top. A top the batch gave back is solved on its own
(continued from the bottom, as the bisection solves a trial) once the bracket is
within the tolerance: its failure closes the bracket and is the limit's failing
neighbour; if it holds, the narrowing goes on above it (a step that holds this
way is a step of the sweep). Where the batch holds nothing of a first round, the
search goes on one point at a time as above. The limit is the highest held point
within ``TOLERANCE_G`` below a point that failed on its own, as in the bisection,
though not the same dyadic point of the bracket.

A point "cannot be held" when the solver does not converge or converges to a
state the car cannot keep (an axle past the peak of its tyres, a lifted
wheel). Why, is data: a :class:`LimitCause` with its ``kind``

* ``front axle saturation`` / ``rear axle saturation`` (``axle``; ``load_N``
  the force the axle must carry, ``capacity_N`` the most its tyres give at
  these loads and slip-angle split, ``margin`` = 1 - load/capacity, or the
  axle's cornering stiffness when a converged point is past the peak);
* ``inside-wheel lift`` (``corner``, ``load_N`` its wheel load, <= 0);
* ``travel limit`` (a bump stop in contact or wheel travel outside the
  kinematics' range: the solver's iterate left the block's valid range);
* ``non-physical solution`` (a converged state off the physical branch: roll beyond 15 deg,
  pitch or heave beyond their bounds, a wheel travel outside its kinematics' valid range, or
  a roll against the roll moment; ``fourdof.solver.branch``; ``quantity``, ``value``, ``bound``,
  ``corner`` say which);
* ``solver failure`` (no convergence without another named cause);

and, for the sweep's ends, ``cap`` (no limit up to the cap), ``no steady
state`` and ``speed cap`` (constant-steer test). ``text`` is the sentence the
solver and the sweep print.

Which axle saturates at the limit (:func:`limit_cause`): the axle whose
cornering stiffness dFy/dalpha (vehicle frame, at the limit point) has fallen
most relative to the first point of the search, when its utilisation (force
over the peak force its wheels give keeping their slip-angle split) is above
``SATURATION_UTILISATION`` (0.97) or the solver itself named a saturated axle.

Units: SI (N, m/s^2, rad) unless a key says g or deg.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..conventions import AXLES, CORNERS, G0
from ..errors import ConvergenceError, FourDofError, InputError, KinematicsError
from ..solver import SolveOptions, get_assembly, solve
from ..solver.diagnosis import (
    CAP,
    FRONT_SATURATION,
    KINDS,
    NO_CONVERGENCE,
    NO_STEADY_STATE,
    NON_PHYSICAL,
    REAR_SATURATION,
    SATURATION,
    SATURATION_UTILISATION,
    SPEED_CAP,
    TRAVEL_LIMIT,
    WHEEL_LIFT,
    LimitCause,
    PointFailedError,
    axle_capacity,
    axle_slopes,
    clearly_held,
    diagnose,
    finite_or_none,
    primary,
)
from ..sweep_ranges import CAP_G, MAX_ITERATIONS, START_M_S2, STEP_M_S2, TOLERANCE_G
from .held_batch import narrow, solve_held_batch


def axle_margins(vehicle, res, options=None) -> dict[str, dict[str, float]]:
    """Per axle at ``res``: lateral force [N], peak force at these loads and inclinations (the
    axle's wheels keeping their slip-angle split) [N], utilisation (force / peak) and the axle's
    cornering stiffness [N/rad] (vehicle frame, positive while the axle still gains force with
    slip, in either turn direction)."""
    asm = get_assembly(vehicle, options or SolveOptions())
    d = res.details
    fz = np.maximum(d["Fz"], 0.0)
    sgn = 1.0 if res.lateral_acceleration_m_s2 >= 0 else -1.0
    # minus dFy/dalpha: positive below the peak for a left and a right turn alike; the
    # one-sided step goes toward more slip in either turn, so a right turn mirrors a left one
    stiff = -axle_slopes(asm, d, -sgn * 1e-5)
    cap = axle_capacity(asm, d["alpha"], d["gamma"], fz, sgn)
    out = {}
    for i, name in enumerate(AXLES):
        f = float(np.sum(d["fy"][2 * i:2 * i + 2])) * sgn
        peak = float(cap[i])
        out[name] = {"lateral_force_N": f, "peak_force_N": peak,
                     "utilisation": f / peak if peak > 0 else float("nan"),
                     "cornering_stiffness_N_per_rad": float(stiff[i])}
    return out


def point_events(vehicle, res) -> list[str]:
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


# -- one point of a search ---------------------------------------------------------------------
def search_options(options=None):
    """The SolveOptions of a search point: the given ones, or Newton capped at MAX_ITERATIONS."""
    if options is not None:
        return options
    return SolveOptions(max_iterations=MAX_ITERATIONS)


def causes_of(vehicle, result, options=None) -> list[LimitCause]:
    """The structured causes of a solved (or flagged) ``result`` of ``vehicle``, solved with
    ``options`` (default ``SolveOptions()``): :func:`diagnose` on its assembly; the texts are
    the solver's ``result.limit_causes``. Empty when the point can be held."""
    asm = get_assembly(vehicle, options if options is not None else SolveOptions())
    return diagnose(asm, result.lateral_acceleration_m_s2, result)


def _failed(vehicle, options, res, message: str) -> PointFailedError:
    causes = causes_of(vehicle, res, options) if res is not None else []
    if not causes:
        causes = [LimitCause(NO_CONVERGENCE, message)]
    return PointFailedError(causes, message, res)


def solve_held(vehicle, ay_m_s2: float, initial=None, *, options=None,
               radius_m: float | None = None, speed_m_s: float | None = None,
               ax_m_s2: float | None = None):
    """Solve at ``ay_m_s2`` [m/s^2] on ``radius_m`` [m] or at ``speed_m_s`` [m/s], with the
    longitudinal acceleration ``ax_m_s2`` [m/s^2] along the path (None: 0, steady cornering;
    given, ``ay_m_s2`` = 0 at a speed is a straight).

    Returns the converged SolveResult; raises :class:`PointFailedError` with its causes when
    the point cannot be held. Bad input (``InputError``) propagates.
    """
    options = search_options(options)
    try:
        res = solve(vehicle, ay=ay_m_s2, radius=radius_m, speed=speed_m_s, options=options,
                    initial=initial, ax=ax_m_s2)
    except ConvergenceError as exc:
        raise _failed(vehicle, options, exc.result, str(exc)) from None
    except KinematicsError as exc:
        raise PointFailedError([LimitCause(TRAVEL_LIMIT, f"kinematics: {exc}")],
                               f"kinematics: {exc}") from None
    except InputError:
        raise
    except FourDofError as exc:
        raise PointFailedError([LimitCause(NO_CONVERGENCE, str(exc))], str(exc)) from None
    if not res.converged:
        raise _failed(vehicle, options, res, res.convergence.message or "did not converge")
    return res


# -- the search --------------------------------------------------------------------------------
@dataclass
class LimitSearch:
    """The result of :func:`search_limit`.

    points : held points in ascending |ay| (the steps, then the limit point when bracketed);
    kinds : "step" or "limit" per point; limit : JSON-ready summary (``cause`` the kind of
    :attr:`cause`, ``detail`` its text, ``limiting_cause`` its fields,
    ``failing_point_causes`` the failing neighbour's own diagnosis, ``bracket_g``,
    ``lateral_acceleration_m_s2``/``_g``, ``speed_m_s``, ``radius_m``, ``steer_deg``, and
    for an axle limit ``axles``, the per-axle margins); cause : the :class:`LimitCause`;
    solves : solver calls made.
    """

    points: list
    kinds: list[str]
    limit: dict[str, Any]
    cause: LimitCause
    solves: int = 0
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def lateral_acceleration_g(self) -> float:
        """The limit lateral acceleration [g], signed (negative in a right turn)."""
        return float(self.limit["lateral_acceleration_g"])

    @property
    def magnitude_g(self) -> float:
        """|limit lateral acceleration| [g]."""
        return abs(self.lateral_acceleration_g)


def limit_cause(vehicle, options, failure: PointFailedError, limit_point, first_point
                ) -> tuple[LimitCause, dict[str, Any]]:
    """The limit's cause from the failing neighbour ``failure`` of ``limit_point`` (the last
    held point) and the per-axle margins when an axle is in question (module docstring)."""
    cause = failure.cause
    extra: dict[str, Any] = {}
    ev = point_events(vehicle, limit_point)
    if cause.kind in (NO_CONVERGENCE, TRAVEL_LIMIT) and ev:
        return LimitCause(TRAVEL_LIMIT, "; ".join(ev) + f" (then: {failure.detail})"), extra
    if cause.kind not in (FRONT_SATURATION, REAR_SATURATION, NO_CONVERGENCE, TRAVEL_LIMIT):
        return cause, extra
    m0 = axle_margins(vehicle, first_point, options)
    m1 = axle_margins(vehicle, limit_point, options)
    ratios = {}
    for name in AXLES:
        k0 = m0[name]["cornering_stiffness_N_per_rad"]
        r = m1[name]["cornering_stiffness_N_per_rad"] / k0 if k0 > 0 else float("nan")
        m1[name]["stiffness_ratio_to_first_point"] = r
        ratios[name] = r
    extra["axles"] = {a: {k: finite_or_none(v) for k, v in m.items()} for a, m in m1.items()}
    worst = min(ratios, key=lambda k: ratios[k] if math.isfinite(ratios[k]) else math.inf)
    util = m1[worst]["utilisation"]
    named = cause.kind in (FRONT_SATURATION, REAR_SATURATION)
    if not (named or (math.isfinite(util) and util > SATURATION_UTILISATION)):
        return cause, extra
    if SATURATION[worst] != cause.kind:
        extra["solver_diagnosis"] = cause.kind
    parts = [f"{worst} axle"]
    parts.append(f"at {100 * util:.1f} % of its peak force" if math.isfinite(util)
                 else "with no peak force at these loads")
    if math.isfinite(ratios[worst]):
        parts.append(f"its cornering stiffness down to {100 * ratios[worst]:.0f} % of the first "
                     "point's")
    text = parts[0] + " " + ", ".join(parts[1:]) + f" (then: {failure.detail})"
    peak = m1[worst]["peak_force_N"]
    return LimitCause(SATURATION[worst], text, axle=worst,
                      margin=1.0 - util if math.isfinite(util) else None,
                      load_N=m1[worst]["lateral_force_N"], capacity_N=peak,
                      stiffness_N_per_rad=m1[worst]["cornering_stiffness_N_per_rad"],
                      stiffness_ratio=ratios[worst]), extra


#: grid steps solved per batch (when the caller gives a ``batch``): the batch's points past
#: the limit are given back at their first slow step, so a batch costs about one held point
GRID_BATCH = 32


def _grid(start: float, step: float, cap: float) -> list[float]:
    """The steps' |ay| [m/s^2]: ``start``, ``start + step``, ... up to ``cap`` (and ``cap``)."""
    out = []
    a = start
    while a <= cap + 1e-12:
        out.append(a)
        if a >= cap - 1e-12:
            break
        a = min(a + step, cap)
    return out


def search_limit(vehicle, point: Callable, *, sign: float = 1.0, options=None,
                 start_m_s2: float = START_M_S2, step_m_s2: float = STEP_M_S2,
                 cap_g: float = CAP_G, tolerance_g: float = TOLERANCE_G,
                 describe: str = "", progress=None, batch: Callable | None = None
                 ) -> LimitSearch:
    """Step and narrow |ay| to the limit (module docstring).

    ``point(ay_m_s2, initial)`` solves one point (``ay`` signed by ``sign``, +1 left turn,
    -1 right turn) and raises :class:`PointFailedError` when it cannot be held;
    ``options`` are the SolveOptions it uses (for the diagnosis); ``progress`` an optional
    ``analyses.progress.Progress`` to update. ``batch(ays_m_s2, starts, highest_only)``
    (optional, :func:`held_batch`) solves several points together and gives, per point,
    the held result or None (with ``highest_only`` only the highest held one): with it the
    search runs batched (module docstring). ``solves`` counts every point solved, a
    batched one included. Raises ``ConvergenceError`` when even the first point fails.
    """
    if not (0 < start_m_s2 <= cap_g * G0 and 0 < step_m_s2 and 0 < tolerance_g):
        raise InputError(f"the limit search needs 0 < start ({start_m_s2:g} m/s^2) <= cap "
                         f"({cap_g:g} g) and a positive step ({step_m_s2:g} m/s^2) and tolerance "
                         f"({tolerance_g:g} g)")
    options = search_options(options)
    cap = cap_g * G0
    points: list = []
    kinds: list[str] = []
    solves = 0

    def attempt(a: float, init):
        nonlocal solves
        solves += 1
        return point(sign * a, init)

    def together(ays: list[float], start, highest_only: bool = False) -> list:
        nonlocal solves
        solves += len(ays)
        return list(batch([sign * a for a in ays], start, highest_only))

    def tick(n: int, text: str) -> None:
        if progress is not None:
            progress.update(n, text)

    grid = _grid(start_m_s2, step_m_s2, cap)
    tol = tolerance_g * G0
    got: dict[int, Any] = {}
    failure: PointFailedError | None = None
    fail_a = None
    prev = None
    narrowed = None
    for i, a in enumerate(grid):
        if batch is not None and i not in got:
            chunk = [b for b in grid[i:i + GRID_BATCH]]
            got.update(enumerate(together(chunk, None), i))
        res = got.get(i) if batch is not None else None
        if res is None and batch is not None and prev is not None:
            # the batch gave this step back: narrow up to it, which also settles the step
            below = points[-2] if len(points) > 1 else None
            out = narrow(prev, below, [(a, False)], tol, together, attempt, tick)
            if out is None:  # the batch holds nothing here: one by one from now on
                batch = None
            else:
                lo, lo_res, hi, fail = out
                if fail is not None:
                    narrowed, failure, fail_a = (lo, lo_res, hi, fail), fail, hi
                    break
                res = lo_res
        if res is None:
            try:
                res = attempt(a, prev)
            except PointFailedError as exc:
                failure, fail_a = exc, a
                break
        points.append(res)
        kinds.append("step")
        prev = res
        tick(1, f"{a / G0:.3f} g")
    extra: dict[str, Any] = {}
    if failure is None:
        if not points:  # pragma: no cover - the loop always runs once
            raise ConvergenceError("the limit search produced no points")
        last_g = points[-1].lateral_acceleration_m_s2 / G0
        cause = LimitCause(CAP, f"no limit found up to the cap of {cap_g:g} g (tyres that never "
                           "saturate: e.g. linear tyres)")
        bracket = [abs(last_g), abs(last_g)]
    else:
        if prev is None:
            raise ConvergenceError(
                f"the first point ({sign * start_m_s2 / G0:.3f} g"
                + (f", {describe}" if describe else "") + f") could not be solved: "
                f"{failure.cause.kind}: {failure.detail}", result=failure.result)
        lo, hi = abs(prev.lateral_acceleration_m_s2), fail_a
        lo_res = prev
        if narrowed is not None:
            lo, lo_res, hi, failure = narrowed
        while hi - lo > tol:  # bisection, one point at a time (no batch)
            mid = 0.5 * (lo + hi)
            try:
                r = attempt(mid, lo_res)
            except PointFailedError as exc:
                hi, failure = mid, exc
            else:
                lo, lo_res = mid, r
            tick(0, f"limit {lo / G0:.4f}-{hi / G0:.4f} g")
        if lo_res is not prev:
            points.append(lo_res)
            kinds.append("limit")
        else:
            kinds[-1] = "limit"
        bracket = [lo / G0, hi / G0]
        cause, extra = limit_cause(vehicle, options, failure, lo_res, points[0])
    last = points[-1]
    limit: dict[str, Any] = {"cause": cause.kind, "detail": cause.text}
    limit.update(extra)
    limit["limiting_cause"] = cause.to_dict()
    limit["failing_point_causes"] = ([c.to_dict() for c in failure.causes]
                                     if failure is not None else [])
    limit.update({
        "bracket_g": [sign * bracket[0], sign * bracket[1]],
        "lateral_acceleration_m_s2": last.lateral_acceleration_m_s2,
        "lateral_acceleration_g": last.lateral_acceleration_m_s2 / G0,
        "speed_m_s": last.operating_point["speed_m_s"],
        "radius_m": last.operating_point["radius_m"],
        "steer_deg": last.body["steer_deg"],
    })
    return LimitSearch(points=points, kinds=kinds, limit=limit, cause=cause, solves=solves,
                       settings={"start_m_s2": start_m_s2, "step_m_s2": step_m_s2,
                                 "cap_g": cap_g, "limit_tolerance_g": tolerance_g})


def held_batch(vehicle, options, *, radius_m: float | None = None,
               speed_m_s: float | None = None) -> Callable | None:
    """The ``batch`` of :func:`search_limit` for points on ``radius_m`` [m] or at
    ``speed_m_s`` [m/s] (``fourdof.analyses.held_batch.solve_held_batch``); None for options the
    stacked Newton does not solve (fixed-point, combined drive: one point at a time)."""
    options = search_options(options)
    if options.method != "newton" or options.drive != "reported" or options.aero != "constant":
        return None

    def batch(ays, start, highest_only=False):
        return solve_held_batch(vehicle, ays, options=options, radius_m=radius_m,
                                speed_m_s=speed_m_s, start=start, highest_only=highest_only)
    return batch


def find_limit(vehicle, *, radius_m: float | None = None, speed_m_s: float | None = None,
               options=None, batched: bool = True, **search_kw) -> LimitSearch:
    """The limit on a constant radius ``radius_m`` [m] (negative: right turn) or at a constant
    speed ``speed_m_s`` [m/s] (negative: right turn): the same search the sweeps run
    (``batched=False``: every point one after the other)."""
    if (radius_m is None) == (speed_m_s is None):
        raise InputError("give one of radius and speed for the limit search")
    held = radius_m if radius_m is not None else speed_m_s
    if not math.isfinite(held) or held == 0:
        raise InputError(f"the held {'radius' if radius_m is not None else 'speed'} {held} must "
                         "be finite and non-zero")
    options = search_options(options)
    sign = -1.0 if held < 0 else 1.0
    if radius_m is not None:
        def point(ay, init):
            return solve_held(vehicle, ay, init, options=options, radius_m=radius_m)
        what = f"constant radius {radius_m:g} m"
        batch = held_batch(vehicle, options, radius_m=radius_m)
    else:
        def point(ay, init):
            return solve_held(vehicle, ay, init, options=options, speed_m_s=abs(speed_m_s))
        what = f"constant speed {abs(speed_m_s):g} m/s"
        batch = held_batch(vehicle, options, speed_m_s=abs(speed_m_s))
    search_kw.setdefault("batch", batch if batched else None)
    return search_limit(vehicle, point, sign=sign, options=options, describe=what, **search_kw)


# the diagnosis of one point (``fourdof.solver.diagnosis``) is part of this module's API
__all__ = ["CAP", "FRONT_SATURATION", "KINDS", "NON_PHYSICAL", "NO_CONVERGENCE", "NO_STEADY_STATE",
           "REAR_SATURATION", "SATURATION_UTILISATION", "SPEED_CAP", "TRAVEL_LIMIT", "WHEEL_LIFT",
           "LimitCause", "LimitSearch", "PointFailedError", "axle_capacity", "axle_margins",
           "causes_of", "clearly_held", "diagnose", "find_limit", "held_batch", "limit_cause",
           "point_events", "primary", "search_limit", "solve_held"]
