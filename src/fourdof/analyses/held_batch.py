"""Several held points of one car, solved together as one array problem (the limit search's).

:func:`solve_held_batch` solves M operating points on one held radius (or at one held
speed) with the solver core's stacked Newton (``fourdof.solver.stacked_newton.newton_stacked``,
one setup x M points, each point its own problem with its own line search): one residual
call evaluates every point at once, which costs about what a single point costs.

It is an accelerator only: a point is returned when the batch converges it to a state
the car can hold (the same checks ``solve`` makes: converged to the tolerance and no limit
cause from ``fourdof.analyses.limits.diagnose``); every other point is returned as ``None``, and
the caller solves it the ordinary way (``fourdof.analyses.limits.solve_held``, continued from its
neighbour), which gives its answer, its flag and its causes. So the batch never decides
that a point fails. It gives up on a point early (``None``) as soon as a Newton step leaves
its residual above :data:`MIN_DESCENT` times what it was, an evaluation of it leaves the
kinematic tables, or it has taken ``max_iterations`` steps: a point that converges in the
batch converges quadratically, and one near or past the limit goes back to the single
solve, which has the stall stop and the full cap.

The batch is one call of ``newton_stacked`` (its iteration cap ``max_iterations``, its
early give-up ``give_up_descent`` = :data:`MIN_DESCENT`, and ``broyden=False``: every step
with its exact Jacobian, evaluated with the trial in one call), which keeps one convergence
record per point: its own iteration count, its own largest scaled residual at every
iteration, the residual calls that evaluated it (``function_evaluations``, plus the final
evaluation of the answers here; ``jacobian_evaluations`` those that carried its Jacobian
perturbations) and its share of the batch's wall time.

:func:`narrow` is the batched limit search's narrowing
(``fourdof.analyses.limits.search_limit``; the search is described there).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from ..conventions import G0
from ..errors import InputError, KinematicsError
from ..setups.setup_stack import SetupStack
from ..solver import get_assembly
from ..solver.core import ArrayPoint
from ..solver.detail_rows import row
from ..solver.diagnosis import PointFailedError, clearly_held
from ..solver.options import OperatingPoint
from ..solver.result import SolveResult, diagnose_limit
from ..solver.stacked_newton import newton_stacked

#: most candidates a round of the batched limit search (:func:`narrow`) tries at once
ROUND_CANDIDATES = 19
#: a batched point whose Newton step cuts its largest scaled residual by less than this
#: factor is given back to the single solve
MIN_DESCENT = 0.3
#: most Newton steps a point takes in the batch (held points continued from a neighbour
#: or from the start estimate converge in 2-6)
MAX_ITERATIONS = 8


def solve_held_batch(vehicle, ays, *, options, radius_m: float | None = None,
                     speed_m_s: float | None = None, start=None,
                     max_iterations: int = MAX_ITERATIONS, highest_only: bool = False,
                     axs=None, speeds=None) -> list:
    """Solve the points at lateral accelerations ``ays`` [m/s^2] together (module docstring).

    ``radius_m`` [m] or ``speed_m_s`` [m/s] is held; ``options`` the SolveOptions (Newton,
    reported drive; any other returns all ``None``); ``start`` a SolveResult or state vector
    every point starts from, or an array of one start per point (default: each point's own
    start estimate, ``Assembly.initial_state``). Returns one entry per point: the held ``SolveResult``
    (as ``solve`` builds it) or ``None`` where the caller must solve the point itself.
    ``highest_only``: return only the highest-|ay| held point (the others as ``None``), which
    saves building the results nobody asks for. ``axs``: the points' longitudinal
    accelerations [m/s^2] (None: steady cornering; with them, ``ay`` 0 at a held speed is a
    straight). ``speeds``: each point's own speed [m/s] instead of one held ``speed_m_s``.
    """
    ays = [float(a) for a in ays]
    axs = None if axs is None else [float(a) for a in axs]
    out: list = [None] * len(ays)
    if not ays or options.method != "newton" or options.drive != "reported" or \
            options.aero != "constant":
        return out
    t0 = time.perf_counter()
    asm = get_assembly(vehicle, options)
    ops, idx = [], []
    for k, a in enumerate(ays):
        try:
            ops.append(OperatingPoint.from_any(a, speed_m_s if speeds is None else
                                               float(speeds[k]), radius_m,
                                               None if axs is None else axs[k]))
            idx.append(k)
        except InputError:  # a point the search may never reach (e.g. past the speed range)
            continue
    if not ops:
        return out
    m = len(ops)
    A = np.array([o.lateral_acceleration_m_s2 for o in ops])
    V = np.array([o.speed_m_s for o in ops])
    AX = None if axs is None else np.array([o.longitudinal_acceleration_m_s2 for o in ops])
    if start is None:
        X = asm.initial_states(*(np.array([getattr(o, f) for o in ops]) for f in
                                 ("lateral_acceleration_m_s2", "speed_m_s", "radius_m")))
    else:
        x0 = np.array(getattr(start, "state", start), float)
        X = (np.repeat(x0[None, :], m, 0) if x0.ndim == 1 else x0[idx].copy())
    one = [np.array([0])]
    stack = SetupStack([asm], (one, one), one)
    tol = options.tolerance
    # a point outside its tables has inf residual rows (given up): no warnings for them
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        X, norm, _, _, _, recs = newton_stacked(
            stack, [asm], A, V, X[None], options, max_iterations=max_iterations,
            give_up_descent=MIN_DESCENT, broyden=False, records=True, AX=AX)
    X, recs = X[0], recs[0]
    share = (time.perf_counter() - t0) / m
    conv = np.nonzero(norm[0] < tol)[0]
    if conv.size == 0:
        return out
    try:  # the blocks' outputs at every converged state, in one call
        Rc, dc = asm.evaluate(X[conv], ArrayPoint(A[conv], V[conv],
                                                  0.0 if AX is None else AX[conv]), full=True)
    except KinematicsError:  # pragma: no cover - each state was just evaluated in the batch
        return out
    # the checks ``diagnose`` makes of a converged point, for all at once; any other point
    # is diagnosed on its own
    keys = ("Fz", "fy", "alpha", "gamma", "steer", "travel")
    clear = clearly_held(asm, {k: dc[k] for k in keys} | {"kappa": dc.get("kappa"),
                                                       "longitudinal": dc.get("longitudinal")},
                         X[conv], A[conv])
    order = range(conv.size - 1, -1, -1) if highest_only else range(conv.size)
    for c in order:
        j = conv[c]
        op = ops[j]
        # + the final evaluation of the answers above
        rec = replace(recs[j], function_evaluations=recs[j].function_evaluations + 1,
                      wall_time_s=share)
        res = SolveResult.build(asm, op, X[j].copy(), rec, details=(Rc[c], row(dc, conv.size, c)))
        if not clear[c] and diagnose_limit(asm, op, res.state, res):
            continue  # converged where the car cannot hold it: the single solve says why
        out[idx[j]] = res
        if highest_only:
            break
    return out


# -- the batched limit search's pieces (``fourdof.analyses.limits.search_limit``) ---------------
def narrow(lo_res, below, tops: list, tol: float, together, attempt, tick):
    """Narrow the bracket from the held point ``lo_res`` up to ``tops[-1]`` to ``tol``
    [m/s^2] by rounds of batched candidates.

    ``tops`` : (|ay|, confirmed) pairs, descending; an unconfirmed top is a point the batch
    gave back. A round places up to ``ROUND_CANDIDATES`` candidates evenly between lo and
    the top (the first round the top too when it is unconfirmed), each started on the
    secant through the two highest held points (``below`` and lo; from lo alone without
    ``below``). The highest one the batch holds becomes lo and the next one above it the
    new top, unconfirmed: the batch never decides that a point fails. When the bracket is
    within ``tol`` an unconfirmed top is solved on its own (``attempt``), continued from
    lo: if it fails it closes the bracket (its failure is the limit's neighbour); if it
    holds it becomes lo and the top above it is taken up again. Returns (lo, lo_res, hi,
    failure), failure None when even the lowest-listed top (``tops[0]``) held (lo is then
    that top); or None when the first round holds no candidate at all (the batch does not
    serve here: the caller goes on one point at a time).
    """
    def mag(r) -> float:
        return abs(r.lateral_acceleration_m_s2)

    lo = mag(lo_res)
    first = True
    while True:
        top, confirmed = tops[-1]
        if top - lo > tol:
            n = min(ROUND_CANDIDATES, max(1, math.ceil((top - lo) / tol) - 1))
            cands = [lo + (top - lo) * (j + 1) / (n + 1) for j in range(n)]
            if first and not confirmed:  # the step itself, continued this time
                cands.append(top)
            x = np.asarray(lo_res.state, float)
            slope = (0.0 if below is None else
                     (x - np.asarray(below.state, float)) / (lo - mag(below)))
            rs = together(cands, x[None, :] + (np.array(cands) - lo)[:, None] * slope, True)
            held = [j for j, r in enumerate(rs) if r is not None]
            if first and not held:
                return None
            first = False
            if held and held[-1] == n:  # the step held
                below, lo_res, lo = lo_res, rs[n], top
                tops.pop()
                if not tops:
                    return lo, lo_res, top, None
                continue
            if held:
                below, lo_res = lo_res, rs[held[-1]]
                lo = cands[held[-1]]
            above = held[-1] + 1 if held else 0
            if above < n:
                tops.append((cands[above], False))
            tick(0, f"limit {lo / G0:.4f}-{tops[-1][0] / G0:.4f} g")
            continue
        if confirmed:  # pragma: no cover - the search starts from an unconfirmed top
            return lo, lo_res, top, None
        try:
            r = attempt(top, lo_res)
        except PointFailedError as exc:
            return lo, lo_res, top, exc
        tops.pop()
        below, lo_res, lo = lo_res, r, top
        if not tops:
            return lo, lo_res, top, None
        tick(0, f"limit {lo / G0:.4f}-{tops[-1][0] / G0:.4f} g")
