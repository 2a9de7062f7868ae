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
residual calls it took part in (``function_evaluations``, each call evaluating the whole
batch; ``jacobian_evaluations`` those that carried the Jacobian perturbations) and its
share of the batch's wall time.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from .errors import InputError, KinematicsError
from .state import STATE

#: a batched point whose Newton step cuts its largest scaled residual by less than this
#: factor is given back to the single solve
MIN_DESCENT = 0.2
#: most Newton steps a point takes in the batch (held points continued from a neighbour
#: or from the start estimate converge in 2-6)
MAX_ITERATIONS = 8


class _CountingStack:
    """The one-setup stack of ``asm`` whose residual calls are counted (all and Jacobian)."""

    def __init__(self, asm) -> None:
        from .setups.stack import SetupStack

        one = [np.array([0])]
        self.stack = SetupStack([asm], (one, one), one)
        self.calls = 0
        self.jacobian_calls = 0
        self._m = 1
        inner = self.stack.evaluate

        def evaluate(Xs, op, **kw):
            self.calls += 1
            if Xs.shape[-2] == self._m * (STATE.size + 1):
                self.jacobian_calls += 1
            return inner(Xs, op, **kw)

        self.stack.evaluate = evaluate  # type: ignore[method-assign]


def solve_held_batch(vehicle, ays, *, options, radius_m: float | None = None,
                     speed_m_s: float | None = None, start=None,
                     max_iterations: int = MAX_ITERATIONS) -> list:
    """Solve the points at lateral accelerations ``ays`` [m/s^2] together (module docstring).

    ``radius_m`` [m] or ``speed_m_s`` [m/s] is held; ``options`` the SolveOptions (Newton,
    reported drive; any other returns all ``None``); ``start`` a SolveResult or state vector
    every point starts from, or an array of one start per point (default: each point's own
    start estimate, ``Assembly.initial_state``). Returns one entry per point: the held ``SolveResult``
    (as ``solve`` builds it) or ``None`` where the caller must solve the point itself.
    """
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
    cs = _CountingStack(asm)
    tol = options.tolerance
    norm0 = np.full(m, np.inf)
    try:
        R = cs.stack.evaluate(X[None], ArrayPoint(A[None], V[None]))[0]
        norm0 = np.max(np.abs(R / asm.scale), -1)
    except KinematicsError:  # each point on its own: one outside the tables is left out
        for j, o in enumerate(ops):
            try:
                norm0[j] = float(np.max(np.abs(asm.evaluate(X[j], o) / asm.scale)))
            except KinematicsError:
                pass
    hist = [[float(x)] for x in norm0]
    calls = np.ones(m, int)
    jac = np.zeros(m, int)
    done = norm0 < tol
    active = np.isfinite(norm0) & ~done
    one = replace(options, max_iterations=1)
    for _ in range(max_iterations):
        act = np.nonzero(active)[0]
        if act.size == 0:
            break
        c0, j0 = cs.calls, cs.jacobian_calls
        cs._m = act.size
        Xa, na, _, msgs, _ = newton_stacked(cs.stack, [asm], A[act], V[act], X[act][None], one)
        calls[act] += cs.calls - c0
        jac[act] += cs.jacobian_calls - j0
        for j, k in enumerate(act):
            n = float(na[0, j])
            prev = hist[k][-1]
            hist[k].append(n)
            X[k] = Xa[0, j]
            if msgs[0][j].startswith("start moved"):  # the single solve restarts it
                active[k] = False
            elif n < tol:
                done[k], active[k] = True, False
            elif not np.isfinite(n) or n > MIN_DESCENT * prev:
                active[k] = False
    share = (time.perf_counter() - t0) / m
    conv = np.nonzero(done)[0]
    if conv.size == 0:
        return out
    try:  # the blocks' outputs at every converged state, in one call
        Rc, dc = asm.evaluate(X[conv], ArrayPoint(A[conv], V[conv]), full=True)
    except KinematicsError:  # pragma: no cover - each state was just evaluated in the batch
        return out
    for c, j in enumerate(conv):
        op = ops[j]
        rec = ConvergenceRecord(
            method="newton", tolerance=tol, iterations=len(hist[j]) - 1, converged=True,
            history=[{"iteration": i, "max_scaled_residual": h} for i, h in enumerate(hist[j])],
            function_evaluations=int(calls[j]), jacobian_evaluations=int(jac[j]),
            wall_time_s=share)
        res = SolveResult.build(asm, op, X[j].copy(), rec, details=(Rc[c], row(dc, conv.size, c)))
        if diagnose_limit(asm, op, res.state, res):
            continue  # converged where the car cannot hold it: the single solve says why
        out[idx[j]] = res
    return out
