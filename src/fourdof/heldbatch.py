"""Several held points of one car, solved together as one array problem (the limit search's).

:func:`solve_held_batch` solves M operating points on one held radius (or at one held
speed) with the solver core's stacked Newton (``fourdof.solver.core.newton_stacked``,
one setup x M points, each point its own problem with its own line search): one residual
call evaluates every point at once, which costs about what a single point costs.

It is an accelerator only: a point is returned when the batch converges it to a state
the car can hold (the same checks ``solve`` makes: converged to the tolerance and no limit
cause from ``fourdof.limits.diagnose``); every other point is returned as ``None``, and
the caller solves it the ordinary way (``fourdof.limits.solve_held``, continued from its
neighbour), which gives its answer, its flag and its causes. So the batch never decides
that a point fails. It gives up on a point early (``None``) as soon as a Newton step cuts
its residual by less than half (:data:`MIN_DESCENT`) or it has taken ``max_iterations``
steps: a point that converges in the batch converges quadratically, and one near or past
the limit goes back to the single solve, which has the stall stop and the full cap.

The batch is driven one Newton iteration at a time (``newton_stacked`` with an iteration
cap of 1, continued from its own states), so that every point carries its own convergence
record: its own iteration count, its own largest scaled residual at every iteration, the
residual calls that evaluated it (``function_evaluations``; ``jacobian_evaluations``
those that carried its Jacobian perturbations) and its share of the batch's wall time.
Each call starts with the Jacobian at its states, which the previous call evaluated at
the very same rows: those are remembered, not evaluated again.

:func:`narrow` is the batched limit search's narrowing
(``fourdof.limits.search_limit``; the search is described there).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from .conventions import G0
from .errors import InputError, KinematicsError

#: most candidates a round of the batched limit search (:func:`narrow`) tries at once
ROUND_CANDIDATES = 19
#: a batched point whose Newton step cuts its largest scaled residual by less than this
#: factor is given back to the single solve
MIN_DESCENT = 0.3
#: most Newton steps a point takes in the batch (held points continued from a neighbour
#: or from the start estimate converge in 2-6)
MAX_ITERATIONS = 8
#: how far below zero both axles' cornering stiffness [N/rad] must be for a converged point
#: to be passed without its own diagnosis (which flags a stiffness >= 0; an evaluation of
#: many points may differ from one of a single point in the last bits, ~1e-4 N/rad at the
#: difference step, so 1 N/rad leaves no doubt about the sign)
CLEAR_SLOPE_N_PER_RAD = 1.0


class _BatchStack:
    """The one-setup stack of ``asm`` (``fourdof.setups.SetupStack``), its residual calls
    remembered and counted.

    Driving the stacked Newton one iteration at a time makes each call start with the
    Jacobian at its states, which the previous call evaluated at the very same rows (the
    accepted step's Jacobian): a problem's rows evaluated before, at the same operating
    point, are taken from the memory (the same numbers), and only the others are evaluated.
    ``calls[p]`` / ``jacobian_calls[p]`` count the residual calls that evaluated rows of
    problem p (``active`` gives the global index of each problem of the current call). A
    problem with a row outside the kinematic tables is marked in ``out`` and its rows are
    inf from then on (the batch gives it back, the single solve handles the tables), so
    the others are not evaluated one by one.
    """

    def __init__(self, asm, m: int) -> None:
        from .setups.stack import SetupStack
        from .solver.core import ArrayPoint

        one = [np.array([0])]
        self.stack = SetupStack([asm], (one, one), one)
        self.calls = np.zeros(m, int)
        self.jacobian_calls = np.zeros(m, int)
        self.active = np.arange(m)
        #: problems with a row outside the kinematic tables: given back (their rows are inf)
        self.out = np.zeros(m, bool)
        self.memory: dict[bytes, np.ndarray] = {}  # a problem's rows of one call -> residuals
        self.first_rows: dict[bytes, np.ndarray] = {}  # the first of those rows -> its residual
        inner = self.stack.evaluate

        def evaluate(Xs, op, **kw):
            n, rows, ns = Xs.shape
            m_act = self.active.size
            if kw or n != 1 or rows % m_act:  # pragma: no cover - not the stacked Newton's
                return inner(Xs, op, **kw)
            per = rows // m_act  # each problem's rows, one after the other
            A = np.broadcast_to(op.lateral_acceleration_m_s2, (n, rows)).reshape(rows)
            V = np.broadcast_to(op.speed_m_s, (n, rows)).reshape(rows)
            Xr = Xs.reshape(rows, ns)
            Z = np.column_stack([Xr, A, V]).reshape(m_act, per * (ns + 2))
            keys = [z.tobytes() for z in Z]
            R = np.empty((m_act, per, ns))
            miss = np.zeros(m_act, bool)
            out = self.out[self.active]
            for p, key in enumerate(keys):
                got = self.memory.get(key)
                if got is not None:
                    R[p] = got
                elif out[p]:
                    R[p] = np.inf
                else:
                    miss[p] = True
            if miss.any():
                sel = np.repeat(miss, per)
                try:
                    R[miss] = inner(Xr[sel][None], ArrayPoint(A[sel][None], V[sel][None])
                                    )[0].reshape(-1, per, ns)
                except KinematicsError:  # find the problems outside their tables, once
                    for p in np.nonzero(miss)[0]:
                        sl = slice(p * per, (p + 1) * per)
                        try:
                            R[p] = inner(Xr[sl][None], ArrayPoint(A[sl][None], V[sl][None]))[0]
                        except KinematicsError:
                            R[p] = np.inf
                            self.out[self.active[p]] = True
                for p in np.nonzero(miss)[0]:
                    if not self.out[self.active[p]]:
                        self.memory[keys[p]] = R[p].copy()
                        self.first_rows[Z[p, :ns + 2].tobytes()] = R[p, 0].copy()
                hit = self.active[miss]
                self.calls[hit] += 1
                if per == ns + 1:
                    self.jacobian_calls[hit] += 1
            return R.reshape(1, rows, ns)

        self.stack.evaluate = evaluate  # type: ignore[method-assign]

    @staticmethod
    def keys(X, A, V) -> list[bytes]:
        """One key per row (``first_rows``): its state and operating point, bit for bit."""
        Z = np.ascontiguousarray(np.column_stack([X, A, V]))
        return [z.tobytes() for z in Z]


def solve_held_batch(vehicle, ays, *, options, radius_m: float | None = None,
                     speed_m_s: float | None = None, start=None,
                     max_iterations: int = MAX_ITERATIONS, highest_only: bool = False) -> list:
    """Solve the points at lateral accelerations ``ays`` [m/s^2] together (module docstring).

    ``radius_m`` [m] or ``speed_m_s`` [m/s] is held; ``options`` the SolveOptions (Newton,
    reported drive; any other returns all ``None``); ``start`` a SolveResult or state vector
    every point starts from, or an array of one start per point (default: each point's own
    start estimate, ``Assembly.initial_state``). Returns one entry per point: the held ``SolveResult``
    (as ``solve`` builds it) or ``None`` where the caller must solve the point itself.
    ``highest_only``: return only the highest-|ay| held point (the others as ``None``), which
    saves building the results nobody asks for.
    """
    from .limits import axle_slopes
    from .result import SolveResult, diagnose_limit
    from .solver import get_assembly
    from .solver.core import ArrayPoint, newton_stacked
    from .solver.options import ConvergenceRecord, OperatingPoint
    from .solver.rows import row

    ays = [float(a) for a in ays]
    out: list = [None] * len(ays)
    if not ays or options.method != "newton" or options.drive != "reported":
        return out
    t0 = time.perf_counter()
    asm = get_assembly(vehicle, options)
    ops, idx = [], []
    for k, a in enumerate(ays):
        try:
            ops.append(OperatingPoint.from_any(a, speed_m_s, radius_m))
            idx.append(k)
        except InputError:  # a point the search may never reach (e.g. past the speed range)
            continue
    if not ops:
        return out
    m = len(ops)
    A = np.array([o.lateral_acceleration_m_s2 for o in ops])
    V = np.array([o.speed_m_s for o in ops])
    if start is None:
        X = np.array([asm.initial_state(o) for o in ops])
    else:
        x0 = np.array(getattr(start, "state", start), float)
        X = (np.repeat(x0[None, :], m, 0) if x0.ndim == 1 else x0[idx].copy())
    cs = _BatchStack(asm, m)
    tol = options.tolerance
    hist: list[list[float]] = [[] for _ in range(m)]
    done = np.zeros(m, bool)
    active = np.ones(m, bool)
    one = replace(options, max_iterations=1)
    for it in range(max_iterations):
        act = np.nonzero(active)[0]
        if act.size == 0:
            break
        cs.active = act
        # a point outside its tables has inf residual rows (given back): no warnings for them
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            Xa, na, steps, msgs, _ = newton_stacked(cs.stack, [asm], A[act], V[act],
                                                    X[act][None], one)
        if it == 0:  # the start's residual: the first call's first row of each point
            for k, n0 in zip(act, _start_norms(cs, asm, X[act], A[act], V[act], ops, act),
                             strict=True):
                hist[k].append(n0)
        for j, k in enumerate(act):
            n = float(na[0, j])
            prev = hist[k][-1]
            if steps[0, j] == 0:  # no step: converged at the start, or a start it cannot use
                active[k] = False
                done[k] = prev < tol and not cs.out[k]
                continue
            hist[k].append(n)
            X[k] = Xa[0, j]
            if msgs[0][j].startswith("start moved") or cs.out[k]:  # the single solve's
                active[k] = False
            elif n < tol:
                done[k], active[k] = True, False
            elif not np.isfinite(n) or n > MIN_DESCENT * prev:
                active[k] = False
    calls, jac = cs.calls + 1, cs.jacobian_calls  # + the final evaluation of the answers
    share = (time.perf_counter() - t0) / m
    conv = np.nonzero(done)[0]
    if conv.size == 0:
        return out
    try:  # the blocks' outputs at every converged state, in one call
        Rc, dc = asm.evaluate(X[conv], ArrayPoint(A[conv], V[conv]), full=True)
    except KinematicsError:  # pragma: no cover - each state was just evaluated in the batch
        return out
    # the checks ``diagnose`` makes of a converged point, for all at once: every wheel
    # loaded and both axles' cornering stiffness clearly negative (see CLEAR_SLOPE_N_PER_RAD);
    # any other point is diagnosed on its own
    keys = ("Fz", "fy", "alpha", "gamma", "steer")
    slopes = axle_slopes(asm, {k: dc[k] for k in keys} | {"kappa": dc.get("kappa")})
    clear = np.all(dc["Fz"] > 0.0, -1) & np.all(slopes < -CLEAR_SLOPE_N_PER_RAD, -1)
    order = range(conv.size - 1, -1, -1) if highest_only else range(conv.size)
    for c in order:
        j = conv[c]
        op = ops[j]
        rec = ConvergenceRecord(
            method="newton", tolerance=tol, iterations=len(hist[j]) - 1, converged=True,
            history=[{"iteration": i, "max_scaled_residual": h} for i, h in enumerate(hist[j])],
            function_evaluations=int(calls[j]), jacobian_evaluations=int(jac[j]),
            wall_time_s=share)
        res = SolveResult.build(asm, op, X[j].copy(), rec, details=(Rc[c], row(dc, conv.size, c)))
        if not clear[c] and diagnose_limit(asm, op, res.state, res):
            continue  # converged where the car cannot hold it: the single solve says why
        out[idx[j]] = res
        if highest_only:
            break
    return out


def _start_norms(cs: _BatchStack, asm, X, A, V, ops, act) -> list[float]:
    """Largest scaled residual at each start X [rows] (from the memory of the first call;
    a start the stacked call could not evaluate, e.g. outside the kinematic tables, is
    evaluated on its own, inf when it cannot be)."""
    out: list[float] = []
    for j, (x, key) in enumerate(zip(X, cs.keys(X, A, V), strict=True)):
        r = cs.first_rows.get(key)
        if r is None:
            try:
                r = asm.evaluate(x, ops[int(act[j])])
            except KinematicsError:
                out.append(float("inf"))
                continue
        out.append(float(np.max(np.abs(r / asm.scale))))
    return out


# -- the batched limit search's pieces (``fourdof.limits.search_limit``) ---------------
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
    from . import limits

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
        except limits.PointFailedError as exc:
            return lo, lo_res, top, exc
        tops.pop()
        below, lo_res, lo = lo_res, r, top
        if not tops:
            return lo, lo_res, top, None
        tick(0, f"limit {lo / G0:.4f}-{tops[-1][0] / G0:.4f} g")
