"""The g-g envelope with every direction searched at once: one held batch per search round.

The lateral limit search's own steps in every direction (a ramp from ``START_M_S2`` by the
steps ``STEP_M_S2`` of the sweep, each point continued from the last held one, then bisection
to ``TOLERANCE_G``): a steady state need not be unique past an axle's peak, and a longer step
can land on another branch beyond the limit the continuation meets (so at θ = 0 the envelope
is the lateral search's limit). Each round solves the trial point of every direction still
open together, as one stack of points through the one Newton
(``fourdof.analyses.held_batch.solve_held_batch``, which takes the points' longitudinal
accelerations), each continued from its direction's highest held
point. A point the batch does not hold (it did not converge in the batch's iteration budget,
or converged where the diagnosis finds the car cannot keep it) is a failure of the round.

The limit of each direction is then confirmed on its own: its lowest failing point is solved
alone from the highest held state (``limits.solve_held``), which gives the failure's causes
and, through ``limits.limit_cause``, the limit's cause as the sequential search reads it. A
failing point that the single solve holds after all (the batch gave up where a single solve
goes on) hands the direction to the sequential search (``direction_limit``), guessed just
below it and continued from that point, so the answer is always the single solve's.

Units: SI (m/s, m/s^2) unless a name says g or deg.
"""

from __future__ import annotations

import time

import numpy as np

from ..conventions import G0
from ..errors import ConvergenceError
from ..solver import get_assembly
from ..solver.diagnosis import CAP, LimitCause, PointFailedError
from ..solver.options import OperatingPoint
from ..sweep_ranges import CAP_G, START_M_S2, STEP_M_S2, TOLERANCE_G
from .envelope import (
    DirectionLimit,
    Envelope,
    components,
    direction_limit,
    directions_deg,
)
from .held_batch import solve_held_batch
from .limits import limit_cause, search_options, solve_held
from .progress import make_progress

#: the most search rounds (a round is one held batch): the ramp's steps to the cap (5 g in
#: 0.5 m/s^2 steps, 98) and the bisection's (about 12)
MAX_ROUNDS = 120


def _starts(asm, speed_m_s: float, trials, held) -> np.ndarray:
    """One start state per trial point: its direction's highest held state, else the
    assembly's start estimate at the point."""
    out = []
    for (ay, ax), res in zip(trials, held, strict=True):
        if res is not None:
            out.append(np.array(res.state, float))
        else:
            out.append(asm.initial_state(OperatingPoint.from_any(ay, speed_m_s, None, ax)))
    return np.array(out)


def gg_envelope_batched(vehicle, speed_m_s: float, directions: int, *, options=None,
                        tolerance_g: float = TOLERANCE_G, cap_g: float = CAP_G,
                        progress=None) -> Envelope:
    """The g-g envelope at ``speed_m_s`` [m/s] over ``directions`` directions, searched
    together (module docstring); the same :class:`Envelope` as ``gg_envelope``."""
    options = search_options(options)
    asm = get_assembly(vehicle, options)
    t0 = time.perf_counter()
    thetas = directions_deg(directions)
    m = len(thetas)
    tol, cap = tolerance_g * G0, cap_g * G0
    lo = np.zeros(m)
    hi = np.full(m, np.inf)
    step = np.full(m, STEP_M_S2)
    trial = np.full(m, START_M_S2)
    held: list = [None] * m
    first: list = [None] * m
    solves = np.zeros(m, int)
    done = np.zeros(m, bool)
    bar = make_progress(progress, None, f"g-g at {speed_m_s:g} m/s, {m} directions together")
    try:
        for _ in range(MAX_ROUNDS):
            open_ = np.nonzero(~done)[0]
            if open_.size == 0:
                break
            pts = [components(trial[k], thetas[k], speed_m_s) for k in open_]
            out = solve_held_batch(vehicle, [p[0] for p in pts], options=options,
                                   speed_m_s=speed_m_s, axs=[p[1] for p in pts],
                                   start=_starts(asm, speed_m_s, pts, [held[k] for k in open_]))
            for j, k in enumerate(open_):
                solves[k] += 1
                if out[j] is not None:
                    lo[k], held[k] = trial[k], out[j]
                    if first[k] is None:
                        first[k] = out[j]
                elif held[k] is None:
                    raise ConvergenceError(
                        f"the first point of the direction {thetas[k]:g} deg ({START_M_S2:g} "
                        f"m/s^2 at {speed_m_s:g} m/s) could not be held")
                else:
                    hi[k] = trial[k]
                if np.isinf(hi[k]):  # the ramp
                    if lo[k] >= cap - 1e-12:
                        done[k] = True
                        continue
                    trial[k] = min(lo[k] + step[k], cap)
                elif hi[k] - lo[k] <= tol:
                    done[k] = True
                else:
                    trial[k] = 0.5 * (lo[k] + hi[k])
            bar.update(0, f"{int(done.sum())} of {m} directions bracketed")
        else:  # pragma: no cover - the rounds bound the ramp and the bisection
            raise ConvergenceError(f"the g-g search did not close in {MAX_ROUNDS} rounds")
        reference = first[thetas.index(0.0)] if 0.0 in thetas else first[0]
        limits = []
        for k, t in enumerate(thetas):
            limits.append(_confirmed(vehicle, speed_m_s, t, lo[k], hi[k], held[k], first[k],
                                     reference, int(solves[k]), options, tolerance_g))
            bar.update(1, f"{t:g} deg: {limits[-1].rho_g:.3f} g")
    finally:
        bar.close()
    return Envelope(vehicle=vehicle.name, speed_m_s=float(speed_m_s), limits=limits,
                    solves=sum(d.solves for d in limits), wall_time_s=time.perf_counter() - t0,
                    settings={"directions": directions, "mirror": False, "batched": True,
                              "tolerance_g": tolerance_g, "start_m_s2": START_M_S2,
                              "step_m_s2": STEP_M_S2, "max_step_m_s2": STEP_M_S2,
                              "cap_g": cap_g, "max_iterations": options.max_iterations})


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
