"""The one Newton method: ``newton_problems`` solves (N x M) independent problems, each
following the same steps, one convergence record per problem; a single point is a stack of
one.

The steps (per problem): the Newton step from the Jacobian, its steer/slip part held to a
step limit; a backtracking line search (sufficient decrease, halving to 1/128); every full
step far from the answer evaluated together with its Jacobian's forward-difference
perturbations, so an accepted step carries the exact Jacobian for the next one; near the
answer (scaled residual < ``_NEAR_CONVERGED``) the point alone, its Jacobian carried by
Broyden's rank-one update while the residual keeps falling tenfold a step; the exact
Jacobian at a point accepted after backtracking; a stall stop after ``_MAX_STALLS`` steps in
a row that cut the residual by less than 0.1 %. The rules are written once (the constants
below) and run on arrays of problems, or, for one problem (``PointProblem``: ``solve``'s
point), on plain arrays of one point: the same decisions, cheaper than masks over a stack of
one, which also batch the line search's trials into one residual call.

Its callers: ``fourdof.solver.point.solve`` (``PointProblem``), ``newton_stacked`` (N setups
x M points of a ``SetupStack``, ``SetupsProblem``: ``fourdof.setups``, and the held batch of
the limit search, ``fourdof.analyses.held_batch``, which also uses the iteration cap, the
early give-up per problem and exact Jacobians at every step) and
``fourdof.solver.independent_points.solve_batch`` (the yaw moment diagram's points: the
lateral acceleration and the free states as unknowns).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.linalg.lapack import dgesv as _dgesv

from ..errors import KinematicsError
from .assembly import Assembly
from .core import N_STATES, ArrayPoint, _fd_steps, _record
from .detail_rows import BatchRow as _BatchRow
from .detail_rows import LazyRow as _LazyRow
from .detail_rows import row0 as _row0
from .options import ConvergenceRecord, OperatingPoint
from .state import STATE

_MAX_STALLS = 3
"""Newton stops after this many steps in a row that cut the residual by less than 0.1 %."""

_NO_DESCENT = 0.999
"""A step whose new largest scaled residual is above this factor of the old one is no real
descent (a stall)."""

_NEAR_CONVERGED = 1e-3
"""Scaled residual below which the next Newton point is evaluated on its own (its Jacobian
then carried by Broyden's update while the residual keeps falling tenfold a step)."""

_BROYDEN_GAIN = 0.1
"""Near the answer, a step that cuts the largest scaled residual below this factor of the old
one carries its Jacobian by Broyden's update (otherwise the exact Jacobian is evaluated)."""

_DECREASE = 1e-4
"""The line search's sufficient decrease: a trial of step fraction t is kept when its largest
scaled residual is below (1 - _DECREASE t) times the current one."""

_LAST_FRACTION = 1.0 / 64
"""A trial of step fraction below this (1/128, the seventh halving) is kept whatever it
gives: the line search's end."""

STEP_LIMIT_RAD = 0.05
"""The largest steer or body-slip step [rad] of a Newton step (the whole step is scaled
with it), which keeps the tyres in a sane range."""


class PointProblem:
    """One operating point ``op`` of one assembly ``asm``: the problem of a single solve
    (the whole state, STATE layout), for ``newton_problems``' path on plain arrays.
    ``restart`` (optional, a callable giving a new start) replaces a start that is itself
    outside the kinematic tables. After the solve ``details`` holds the (physical
    residuals, details) at the answer (``SolveResult.build``'s)."""

    step_limited = STATE.balance
    step_limit = STEP_LIMIT_RAD

    def __init__(self, asm: Assembly, op, restart=None) -> None:
        self.asm, self.op, self.restart = asm, op, restart
        self.details = None

    @property
    def steps(self):
        return _fd_constants(self.asm)[0][None]

    def evaluate(self, Us, cols, k):
        """Scaled residuals (1, k, ns) at states Us (1, k, ns)."""
        return (self.asm.evaluate(Us[0], self.op) / self.asm.scale)[None]

    def evaluate_one(self, i, j, u):
        return self.asm.evaluate(u, self.op) / self.asm.scale

    def static_start(self, i, j, u) -> None:
        """The start moved to static attitude, in place."""
        u[STATE.attitude] = 0.0
        u[STATE.loads] = self.asm.Fz_static


class SetupsProblem:
    """The (N, M) problems of a stack of setups at M points, for ``newton_problems``: the
    unknowns are the whole state (STATE layout), the residuals the stack's, scaled."""

    def __init__(self, stack, members, A, V, AX=None) -> None:
        self.stack, self.members, self.A, self.V = stack, members, A, V
        #: the points' longitudinal accelerations [m/s^2] (None: all 0, steady cornering)
        self.AX = AX
        n = stack.n
        ns = STATE.size
        hs = np.broadcast_to(np.full(ns, 1e-7), (n, ns)).copy()
        hs[:, STATE.loads] = 1e-7 * stack.W.reshape(n, 1)
        self.steps = hs  # forward-difference steps (n, k)
        self.scale = stack.scale.reshape(n, 1, ns)
        #: the steer and body-slip steps are limited (the single solve's limit)
        self.step_limited = STATE.balance
        self.step_limit = STEP_LIMIT_RAD

    def evaluate(self, Us, cols, k):
        """Scaled residuals (n, cols.size * k, ns) at states Us (n, cols.size * k, ns) of the
        points ``cols`` (each repeated k times); KinematicsError where one leaves its tables."""
        n = Us.shape[0]
        op = ArrayPoint(np.repeat(self.A[cols], k)[None, :].repeat(n, 0),
                        np.repeat(self.V[cols], k)[None, :].repeat(n, 0),
                        0.0 if self.AX is None else
                        np.repeat(self.AX[cols], k)[None, :].repeat(n, 0))
        R = self.stack.evaluate(Us, op)
        return np.divide(R, self.scale, out=R)

    def evaluate_one(self, i, j, u):
        """Problem (i, j)'s scaled residuals at u alone (its member's own evaluation)."""
        a = self.members[i]
        A, V = self.A, self.V
        ax = 0.0 if self.AX is None else float(self.AX[j])
        opj = OperatingPoint(float(A[j]), float(V[j]),
                             float(V[j] ** 2 / A[j]) if A[j] != 0 else math.inf, ax)
        return a.evaluate(u, opj) / a.scale

    def static_start(self, i, j, u) -> None:
        """Problem (i, j)'s start moved to static attitude, in place."""
        u[STATE.attitude] = 0.0
        u[STATE.loads] = self.members[i].Fz_static


def newton_stacked(stack, members, A, V, X0, options, *, max_iterations: int | None = None,
                   give_up_descent: float | None = None, broyden: bool = True,
                   records: bool = False, AX=None):
    """Newton over (N, M) problems of a stack of setups, each following the one Newton's steps.

    ``stack`` is a ``fourdof.setups.SetupStack`` (states (N, B, STATE.size)), ``members``
    the setups' own assemblies, ``A``/``V`` the M points' lateral accelerations [m/s^2] and
    speeds [m/s], ``AX`` (optional) their longitudinal accelerations [m/s^2], ``X0`` (N, M,
    STATE.size) the starts: ``newton_problems`` of their ``SetupsProblem`` (see there for the
    options and what it returns).
    """
    return newton_problems(SetupsProblem(stack, members, A, V, AX), X0, options,
                           max_iterations=max_iterations, give_up_descent=give_up_descent,
                           broyden=broyden, records=records)


def newton_problems(problem, X0, options, *, max_iterations: int | None = None,
                    give_up_descent: float | None = None, broyden: bool = True,
                    records: bool = False, tolerance: float | None = None):
    """The one Newton method: (N, M) independent problems, each following the steps of the
    module docstring; a single point (``PointProblem``) is a stack of one.

    ``problem`` gives the residuals: ``evaluate(U, cols, k)`` (scaled residuals of unknowns
    U (N, cols.size * k, n_u) at the points ``cols``, each repeated k times),
    ``evaluate_one(i, j, u)`` (one problem alone, where a batch leaves the kinematic tables),
    ``static_start(i, j, u)`` (a start outside the tables moved, in place), ``steps`` (the
    forward-difference steps (N, n_u)) and ``step_limited``/``step_limit`` (the unknowns
    whose largest step, times ``step_weights`` where the problem gives them, is held to the
    limit, the whole step scaled with it). ``X0`` (N, M, n_u) are the starts: a single
    point (``fourdof.solver.point.solve``), a stack of setups (``newton_stacked``), the
    steps of the limit search (``fourdof.analyses.held_batch``) and the yaw moment
    diagram's points (``fourdof.solver.independent_points.solve_batch``) are all solved by
    it. The control flow is the same per problem, vectorised: the same step limit,
    backtracking, Broyden update near the answer and stall stop, so each problem lands where
    its single solve lands. A residual call evaluates only the problems (the points of any
    setup) that need it.

    ``max_iterations`` (default ``options.max_iterations`` or 60) caps each problem's
    Newton steps; ``tolerance`` (default ``options.tolerance``) is the largest scaled
    residual of convergence. ``give_up_descent`` (optional, a factor in (0, 1)) gives a
    problem up early: as soon as an accepted step leaves its largest scaled residual above
    this factor times the one before (not converged), or one of its evaluations leaves the
    kinematic tables (its start included, which is then not moved to static attitude);
    its message says so (``"given up: ..."``) and it keeps the last state it reached.
    ``broyden=False``: every full step is evaluated with its exact Jacobian in one call,
    near the answer too (no Broyden update): a problem that converges then converges
    quadratically, which the give-up test assumes.

    A ``PointProblem`` (one problem, Broyden's update near the answer, no give-up) is solved
    on plain arrays (``_one_problem``: the same steps).

    Returns (X, norm, iterations, messages, travel-limit texts); with ``records`` also
    one ``ConvergenceRecord`` per problem ((N, M) nested lists): its own iterations, its
    largest scaled residual at every iterate (``history``, iteration 0 the start), the
    residual calls that evaluated it (``function_evaluations``; ``jacobian_evaluations``
    those that carried its Jacobian perturbations), its message and travel-limit text.
    """
    n, m, ns = X0.shape
    tol = options.tolerance if tolerance is None else tolerance
    max_it = max_iterations or options.max_iterations or 60
    if isinstance(problem, PointProblem):  # a stack of one, on plain arrays
        if n * m != 1 or give_up_descent is not None or not broyden:
            raise ValueError("a PointProblem is one problem solved with Broyden's update "
                             "near the answer and no early give-up")
        x, rec, norm1 = _one_problem(problem, X0[0, 0], tol, max_it)
        out = (x[None, None], np.array([[norm1]]),
               np.array([[rec.iterations]]), [[rec.message]], [[rec.travel_limit]])
        return out + ([[rec]],) if records else out
    give_up = give_up_descent is not None
    hs = problem.steps
    eye = np.eye(ns)
    dh = (eye[None] * hs[:, None, :])[:, None]  # each problem's perturbations (n, 1, ns, ns)
    msgs = [["" for _ in range(m)] for _ in range(n)]
    travel: list[list[str | None]] = [[None for _ in range(m)] for _ in range(n)]
    fev = np.zeros((n, m), int)  # residual calls that evaluated each problem
    jev = np.zeros((n, m), int)  # ... with its Jacobian perturbations
    gone = np.zeros((n, m), bool)  # given up (``give_up_descent``)
    limited, limit = problem.step_limited, problem.step_limit
    weights = getattr(problem, "step_weights", None)

    def resid(Xs, k, rows):
        """Scaled residuals at Xs (n, m, k, ns) of the problems ``rows`` (n, m): the points
        any setup needs are evaluated (the others are NaN); a problem outside its tables
        gets inf (and its error text)."""
        cols = np.nonzero(rows.any(0))[0]
        if cols.size == 0:
            return np.full((n, m, k, ns), np.nan), None
        fev[:, cols] += 1
        if k == ns + 1:
            jev[:, cols] += 1
        try:
            R = problem.evaluate(Xs[:, cols].reshape(n, cols.size * k, ns), cols, k)
            if cols.size == m:  # every point: the scaled residuals are the answer
                return R.reshape(n, m, k, ns), None
            out = np.full((n, m, k, ns), np.nan)
            out[:, cols] = R.reshape(n, cols.size, k, ns)
            return out, None
        except KinematicsError:
            pass
        out = np.full((n, m, k, ns), np.nan)
        out[:, cols] = np.inf
        err = {}
        for i, j in zip(*np.nonzero(rows), strict=True):
            try:
                out[i, j] = problem.evaluate_one(i, j, Xs[i, j])
            except KinematicsError as exc:
                err[(i, j)] = str(exc)
        return out, err

    def with_jacobian(Xs, rows):
        Xb = np.empty((n, m, ns + 1, ns))
        Xb[:, :, 0] = Xs
        np.add(Xs[:, :, None, :], dh, out=Xb[:, :, 1:])
        Rb, err = resid(Xb, ns + 1, rows)
        R0 = Rb[:, :, 0]
        with np.errstate(invalid="ignore"):  # inf rows (outside the tables) stay non-finite
            J = np.swapaxes(Rb[:, :, 1:] - R0[:, :, None, :], -1, -2) / hs[:, None, None, :]
        return R0, J, err

    def given_up(err) -> None:
        """Give up the problems whose evaluation left the kinematic tables."""
        for (i, j), text in err.items():
            if not gone[i, j]:
                gone[i, j] = True
                msgs[i][j] = f"given up: wheel travel limit: {text}"

    X = X0.copy()
    R, J, err = with_jacobian(X, np.ones((n, m), bool))
    if err and give_up:
        given_up(err)
    elif err:  # the start put a wheel outside its tables: those start from static attitude
        for (i, j), text in err.items():
            msgs[i][j] = f"start moved to static attitude ({text})"
            problem.static_start(i, j, X[i, j])
        rows = np.zeros((n, m), bool)
        for i, j in err:
            rows[i, j] = True
        R2, J2, _ = with_jacobian(X, rows)
        R, J = np.where(rows[..., None], R2, R), np.where(rows[..., None, None], J2, J)
    norm = np.max(np.abs(R), -1)
    log = [np.where(np.isfinite(norm), norm, np.nan)]  # each iterate's norm (NaN: none)
    iters = np.zeros((n, m), int)
    stalls = np.zeros((n, m), int)
    active = np.isfinite(norm) & (norm >= tol) & ~gone
    for i, j in zip(*np.nonzero(~np.isfinite(norm) & ~gone), strict=True):
        msgs[i][j] = "residual became non-finite"
    for it in range(max_it + 1):
        if it == max_it:
            for i, j in zip(*np.nonzero(active), strict=True):
                msgs[i][j] = f"no convergence in {max_it} Newton iterations"
            break
        if not active.any():
            break
        every = active.all()  # (the masks below: all true takes the array itself)
        Jr = J if every else np.where(active[..., None, None], J, eye)
        Rr = R if every else np.where(active[..., None], R, 0.0)
        try:
            dx = np.linalg.solve(Jr, -Rr[..., None])[..., 0]
        except np.linalg.LinAlgError:
            dx = np.zeros_like(X)
            for i, j in zip(*np.nonzero(active), strict=True):
                try:
                    dx[i, j] = np.linalg.solve(J[i, j], -R[i, j])
                except np.linalg.LinAlgError:
                    dx[i, j] = np.linalg.lstsq(J[i, j], -R[i, j], rcond=None)[0]
        big = np.abs(dx[..., limited])
        if weights is not None:
            big = big * weights
        big = np.max(big, -1)
        dx = np.where((big > limit)[..., None],
                      dx * (limit / np.where(big > limit, big, 1.0))[..., None], dx)
        final_guess = (norm < _NEAR_CONVERGED) if broyden else np.zeros((n, m), bool)
        t = np.ones((n, m))
        pending = active.copy()
        Xn, Rn, Jn, nn = X.copy(), R.copy(), J.copy(), norm.copy()
        has_j = np.zeros((n, m), bool)
        terr: dict = {}
        while pending.any():
            Xt = np.where(pending[..., None], X + t[..., None] * dx, X)
            if t[pending].min() == 1.0 and not final_guess[pending].any():
                # every trial is a full step far from the answer: each carries its Jacobian
                # (row 0 is the trial itself), one call
                Rt, e1 = np.full(R.shape, np.nan), None
                Rt[pending] = 0.0
            else:
                Rt, e1 = resid(Xt[:, :, None, :], 1, pending)
                Rt = Rt[:, :, 0]
            if e1 and give_up:
                given_up(e1)
                pending &= ~gone
            nt = np.max(np.abs(Rt), -1)
            Jt = J  # replaced, never written in place
            jt = np.zeros((n, m), bool)
            # which trials carry their Jacobian, as the single solve decides
            by_update = pending & final_guess & (nt >= tol) & (nt < _BROYDEN_GAIN * norm)
            need = pending & ((final_guess & ~(nt < tol) & ~by_update) | (~final_guess & (t == 1.0)))
            need &= np.isfinite(nt)
            if by_update.any():
                step = Xt - X
                num = Rt - R - np.einsum("...ij,...j->...i", J, step)
                den = np.einsum("...i,...i->...", step, step)
                upd = J + num[..., :, None] * step[..., None, :] / np.where(den > 0, den, 1.0
                                                                            )[..., None, None]
                Jt = upd if by_update.all() else np.where(by_update[..., None, None], upd, Jt)
                jt |= by_update
            if need.any():
                Rj, Jj, e2 = with_jacobian(Xt, need)
                if need.all():
                    Rt, nt, Jt = Rj, np.max(np.abs(Rj), -1), Jj
                else:
                    Rt = np.where(need[..., None], Rj, Rt)
                    nt = np.where(need, np.max(np.abs(Rj), -1), nt)
                    Jt = np.where(need[..., None, None], Jj, Jt)
                jt |= need
                if e2 and give_up:
                    given_up(e2)
                    pending &= ~gone
                for key, text in (e2 or {}).items():
                    terr[key] = text
            jt |= pending & final_guess & (nt < tol)
            for key, text in (e1 or {}).items():
                terr[key] = text
            ok = np.isfinite(nt) & (nt < (1 - _DECREASE * t) * norm)
            take = pending & (ok | (t < _LAST_FRACTION))
            np.copyto(Xn, Xt, where=take[..., None])
            np.copyto(Rn, Rt, where=take[..., None])
            np.copyto(nn, nt, where=take)
            np.copyto(Jn, Jt, where=take[..., None, None])
            np.copyto(has_j, jt, where=take)
            pending &= ~take
            t = np.where(pending, 0.5 * t, t)
        iters[active] += 1
        active &= ~gone
        bad = active & ~np.isfinite(nn)
        for i, j in zip(*np.nonzero(bad), strict=True):
            text = terr.get((i, j))
            msgs[i][j] = f"wheel travel limit: {text}" if text else "residual became non-finite"
            travel[i][j] = text
        no_descent = active & ~bad & (nn > _NO_DESCENT * norm)
        stalls = np.where(no_descent, stalls + 1, np.where(active & ~bad, 0, stalls))
        stop = no_descent & (stalls >= _MAX_STALLS)
        for i, j in zip(*np.nonzero(stop), strict=True):
            msgs[i][j] = (f"Newton stalled: {_MAX_STALLS} steps in a row cut the residual by "
                          f"less than 0.1 % (largest scaled residual {norm[i, j]:.1e})")
        move = active & ~bad & ~stop
        slow = np.zeros((n, m), bool)
        if give_up:  # a step that cut the residual too little: given up at the new point
            slow = move & (nn >= tol) & (nn > give_up_descent * norm)
            for i, j in zip(*np.nonzero(slow), strict=True):
                msgs[i][j] = (f"given up: a Newton step cut the largest scaled residual only "
                              f"from {norm[i, j]:.1e} to {nn[i, j]:.1e}")
                X[i, j], norm[i, j] = Xn[i, j], nn[i, j]
            gone |= slow
            move &= ~slow
        late = move & ~has_j  # accepted after backtracking: the exact Jacobian at the new point
        if late.any():
            Rl, Jl, _ = with_jacobian(Xn, late)
            Rn = np.where(late[..., None], Rl, Rn)
            Jn = np.where(late[..., None, None], Jl, Jn)
            nn = np.where(late, np.max(np.abs(Rl), -1), nn)
        np.copyto(X, Xn, where=move[..., None])
        np.copyto(R, Rn, where=move[..., None])
        np.copyto(J, Jn, where=move[..., None, None])
        np.copyto(norm, nn, where=move)
        log.append(np.where((move & np.isfinite(norm)) | slow, norm, np.nan))
        norm = np.where(bad, np.inf, norm)
        active = move & (norm >= tol)
        for i, j in zip(*np.nonzero(move & ~np.isfinite(norm)), strict=True):
            msgs[i][j] = "residual became non-finite"
    if not records:
        return X, norm, iters, msgs, travel
    recs = StackedRecords(np.stack(log, -1), iters, norm, msgs, fev, jev, travel, tol)
    return X, norm, iters, msgs, travel, recs


# -- the path on plain arrays for one problem (a single solve) ---------------------------
def _fd_constants(asm: Assembly):
    """(steps ``_fd_steps``, their diagonal matrix, the residual scale) of a single assembly,
    computed once and kept on it."""
    c = asm.__dict__.get("_fd_constants")
    if c is None:
        h = _fd_steps(asm)
        c = asm.__dict__["_fd_constants"] = (h, np.diag(h), asm.scale)
    return c


def _batch_with_jacobian(asm: Assembly, X, op):
    """Residuals at X and their forward-difference Jacobian, from one batched evaluation.

    Returns (scaled R, J, physical R, details at X).
    """
    h, dh, scale = _fd_constants(asm)
    Xb = np.empty((N_STATES + 1, N_STATES))
    Xb[0] = X
    np.add(X, dh, out=Xb[1:])
    Rb, det = asm.evaluate(Xb, op, full=True)
    Rs = Rb / scale
    J = (Rs[1:] - Rs[0]).T / h
    return Rs[0], J, Rb[0], det


def _newton_step(J, R) -> np.ndarray:
    """The Newton step dx solving J dx = -R: LAPACK's dgesv called directly (the routine
    ``numpy.linalg.solve`` runs, bit for bit, without its wrapper's cost); a singular J, or a
    step that is not finite, takes ``numpy.linalg.solve`` (least squares where J is singular)."""
    dx, info = _dgesv(J, -R)[2:]
    if info == 0 and math.isfinite(sum(dx.tolist())):  # a sum that overflows: numpy's way
        return dx
    try:
        return np.linalg.solve(J, -R)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(J, -R, rcond=None)[0]


def _max_abs(R) -> float:
    """The largest absolute residual (NaN if any is NaN)."""
    return float(_maximum(np.abs(R)))


_maximum = np.maximum.reduce


_PREFETCH_FROM = 0.5
"""When the line search has rejected the full step, every remaining trial (step fractions 1/2
down to 1/128) is evaluated in one batched call, together with the Jacobian perturbations of
the last trial (kept whenever no earlier one is: the search's end, which a point past the
limit reaches at every iteration). One call of 20 rows costs about what two points cost."""

_TRIALS = tuple(0.5 ** k for k in range(1, 8))
_LAST = _TRIALS[-1]
_ALL_TRIALS = (1.0,) + _TRIALS
"""After an iteration whose line search ran to its end, the next one's full step is prefetched
with the rest (a point past the limit ends there every time)."""


def _kept_with_jacobian(asm, Xn, op, t: float, jac_last):
    """A kept trial's (scaled R, J, physical R, details) and the residual calls it cost: the
    last backtracking trial's come with the prefetched batch, any other is one batched call."""
    if t == _LAST and jac_last is not None:
        return jac_last, 0
    return _batch_with_jacobian(asm, Xn, op), 1


def _prefetch(asm: Assembly, X, dx, op, trials: tuple[float, ...] = _TRIALS):
    """The line-search trials X + t dx (``trials``, ending at ``_LAST``) and the last one's
    Jacobian, in
    one batched evaluation: ({t: (physical residuals, details)}, (scaled R, J, physical R,
    details) at the last trial), row for row the numbers single evaluations and
    ``_batch_with_jacobian`` give. ({}, None) when a row leaves the kinematic tables (the
    trials are then evaluated one by one)."""
    t = np.array(trials)
    h, dh, _ = _fd_constants(asm)
    nt = len(trials)
    Xb = np.empty((nt + N_STATES, N_STATES))
    Xb[:nt] = X[None, :] + t[:, None] * dx[None, :]
    Xl = X + _LAST * dx
    Xb[nt:] = Xl[None, :] + dh
    n = Xb.shape[0]
    try:
        Rb, det = asm.evaluate(Xb, op, full=True)
    except KinematicsError:
        return {}, None
    pre = {tk: (Rb[k], _LazyRow(det, n, k)) for k, tk in enumerate(trials)}
    Rs = Rb / asm.scale
    k = nt - 1
    J = (Rs[nt:] - Rs[k][None, :]).T / h[None, :]
    return pre, (Rs[k], J, Rb[k], pre[_LAST][1])


def _accepted(nn: float, norm: float, t: float) -> bool:
    """The line search keeps a trial of step fraction ``t`` whose largest scaled residual is
    ``nn`` (``norm`` at the current point): a finite residual with sufficient decrease, or the
    last trial (t < ``_LAST_FRACTION``)."""
    return bool(math.isfinite(nn) and (nn < (1 - _DECREASE * t) * norm or t < _LAST_FRACTION))


def _outside_tables(asm: Assembly, X, op) -> bool:
    """True when the point X alone puts a wheel outside its kinematic tables."""
    try:
        asm.evaluate(X, op)
    except KinematicsError:
        return True
    return False


def _largest_abs(values) -> float:
    """The largest absolute value of a list of floats (NaN if any is NaN)."""
    big = 0.0
    for v in values:
        v = abs(v)
        if v > big or v != v:
            big = v
            if v != v:
                break
    return big


def _one_problem(problem: PointProblem, X0, tol: float, max_it: int):
    """``newton_problems``' steps for its one problem on plain arrays of one point (see the
    module docstring): returns (X, its ConvergenceRecord, its largest scaled residual) and
    leaves the (physical residuals, details) at X in ``problem.details``. The line search's trials from the
    first halving on are evaluated in one call with the last one's Jacobian (``_prefetch``:
    the numbers single evaluations give), and after a search that ran to its end the next
    full step with them."""
    asm, op, restart = problem.asm, problem.op, problem.restart
    limited, limit = problem.step_limited, problem.step_limit
    rec = ConvergenceRecord(method="newton", tolerance=tol)
    X = X0.copy()
    try:
        R, J, Rp, det = _batch_with_jacobian(asm, X, op)
    except KinematicsError as exc:
        err: KinematicsError | None = exc
        if restart is not None and _outside_tables(asm, X, op):
            # the start itself is outside the tables (not only a perturbation of it): the
            # new start, as if it had been given
            X = np.array(restart(), float)
            try:
                R, J, Rp, det = _batch_with_jacobian(asm, X, op)
                err = None
            except KinematicsError as exc2:
                err = exc2
        if err is not None:
            # the start put a wheel outside its kinematic tables: start from static attitude
            rec.message = f"start moved to static attitude ({err})"
            X[STATE.attitude] = 0.0
            X[STATE.loads] = asm.Fz_static
            R, J, Rp, det = _batch_with_jacobian(asm, X, op)
    nfev = 1
    n_jac = 1
    norm = _max_abs(R)
    if norm < tol:  # already converged (a continuation start)
        rec.history.append({"iteration": 0, "max_scaled_residual": norm})
        rec.converged = True
        rec.function_evaluations = nfev
        rec.jacobian_evaluations = n_jac
        problem.details = (Rp, _row0(det, N_STATES + 1))
        return X, rec, norm
    travel_error = None
    stalls = 0
    at_end = False  # the last iteration's line search ran to its end
    for it in range(max_it + 1):
        # norm is _max_abs(R) (kept from the step that gave R)
        if _record(rec, it, norm, tol, max_it, "Newton"):
            break
        dx = _newton_step(J, R)
        big = _largest_abs(dx[limited].tolist())  # the step limit
        if big > limit:
            dx *= limit / big
        t = 1.0
        # close to the answer a Newton step lands inside the tolerance: try the point alone
        # before paying for its Jacobian
        final_guess = norm < _NEAR_CONVERGED
        pre: dict = {}
        jac_last = None
        while True:
            Xn = X + t * dx
            if t == 1.0 and at_end:
                pre, jac_last = _prefetch(asm, X, dx, op, _ALL_TRIALS)
            elif t == _PREFETCH_FROM and not pre:
                pre, jac_last = _prefetch(asm, X, dx, op)
            try:
                if final_guess or t < 1.0 or t in pre:
                    # the point alone (or its row of the prefetched trials: the same numbers)
                    if t in pre:
                        Rpn, detn = pre[t]
                    else:
                        Rpn, detn = asm.evaluate(Xn, op, full=True)
                        detn = _BatchRow(detn)
                    Rn = Rpn / asm.scale
                    Jn = None  # a backtracking trial: its Jacobian is only wanted if it is kept
                    nn = _max_abs(Rn)
                if final_guess:
                    if nn < tol:
                        Jn = J  # converged: the Jacobian is not needed again
                    elif nn < _BROYDEN_GAIN * norm:
                        # still converging fast: carry the Jacobian by Broyden's update
                        step = Xn - X
                        Jn = J + (Rn - R - J @ step)[:, None] * step / float(step @ step)
                    elif _accepted(nn, norm, t):
                        # the batch's row 0 is this very evaluation (bit for bit): pay for the
                        # Jacobian only for a trial the line search keeps
                        (Rn, Jn, Rpn, detn), calls = _kept_with_jacobian(asm, Xn, op, t, jac_last)
                        nfev += calls
                        n_jac += 1
                        nn = _max_abs(Rn)
                elif t >= 1.0 and (t not in pre or _accepted(nn, norm, t)):
                    # the full step with its Jacobian (a prefetched one only when it is kept:
                    # the Jacobian's perturbations may leave the tables, which rejects it)
                    Rn, Jn, Rpn, detn = _batch_with_jacobian(asm, Xn, op)
                    n_jac += 1
                    nn = _max_abs(Rn)
            except KinematicsError as exc:  # a trial point outside the kinematic tables
                travel_error, nn = str(exc), math.inf
            nfev += 1
            if _accepted(nn, norm, t):
                break
            if t < _LAST_FRACTION:
                break
            t *= 0.5
        if not math.isfinite(nn):
            rec.iterations = it + 1
            rec.message = (f"wheel travel limit: {travel_error}" if travel_error
                           else "residual became non-finite")
            rec.travel_limit = travel_error
            norm = math.inf
            break
        if nn > _NO_DESCENT * norm:  # no real descent
            stalls += 1
            if stalls >= _MAX_STALLS:
                rec.iterations = it + 1
                rec.message = (f"Newton stalled: {stalls} steps in a row cut the residual by "
                               f"less than 0.1 % (largest scaled residual {norm:.1e})")
                break
        else:
            stalls = 0
        if Jn is None:  # accepted after backtracking: the exact Jacobian at the new point
            (Rn, Jn, Rpn, detn), calls = _kept_with_jacobian(asm, Xn, op, t, jac_last)
            nfev += calls
            n_jac += 1
            nn = _max_abs(Rn)
        X, R, J, Rp, det, norm = Xn, Rn, Jn, Rpn, detn, nn
        at_end = t == _LAST
        rec.iterations = it + 1
    rec.function_evaluations = nfev
    rec.jacobian_evaluations = n_jac
    problem.details = (Rp, det.row if isinstance(det, _BatchRow) else _row0(det, N_STATES + 1))
    return X, rec, norm



class StackedRecords(Sequence):
    """The ``ConvergenceRecord`` of each of the (N, M) problems of ``newton_stacked``,
    ``records[i][j]``: its iterations, its largest scaled residual at every iterate
    (``history``, iteration 0 the start), its own residual and Jacobian call counts, its
    message and travel-limit text. A setup's row of records is built on first read (a
    batch of thousands reads few)."""

    def __init__(self, history, iterations, norm, messages, fev, jev, travel, tol) -> None:
        self._a = (history, iterations, norm, messages, fev, jev, travel, tol)
        self._rows: dict[int, list[ConvergenceRecord]] = {}

    def __len__(self) -> int:
        return self._a[1].shape[0]

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(len(self))[i]]
        i = range(len(self))[i]
        row = self._rows.get(i)
        if row is None:
            hist, iters, norm, msgs, fev, jev, travel, tol = self._a
            row = self._rows[i] = [ConvergenceRecord(
                method="newton", tolerance=tol, iterations=int(iters[i, j]),
                converged=bool(norm[i, j] < tol), max_scaled_residual=float(norm[i, j]),
                history=[{"iteration": k, "max_scaled_residual": float(h)}
                         for k, h in enumerate(hist[i, j][~np.isnan(hist[i, j])])],
                message=msgs[i][j], function_evaluations=int(fev[i, j]),
                jacobian_evaluations=int(jev[i, j]), travel_limit=travel[i][j])
                for j in range(iters.shape[1])]
        return row
