"""The solver core: Newton's method and the lesson's fixed-point loop, one convergence record.

Newton: every trial point is evaluated together with the forward-difference
perturbations of its Jacobian in one batched residual call (so an accepted
step already carries the exact Jacobian for the next one); a backtracking line
search; near the answer the point is evaluated alone and the Jacobian carried
by Broyden's rank-one update; a stall stop after three steps in a row that cut
the residual by less than 0.1 %.

Fixed point (the lesson's block-by-block loop): the balance block (steer,
slip) at frozen loads and attitude, then the roll/load-transfer block
(attitude and wheel loads) by one chord step with the static stiffness,
relaxed by ``relaxation``; a linkage whose installation ratio moves away from
static makes that stiffness drift and costs iterations.

Both fill one ``ConvergenceRecord``. ``newton_stacked`` runs the same Newton steps
over a stack of setups (``fourdof.setups``), problem by problem in one array. Every
state and residual index comes from ``fourdof.state.STATE``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import KinematicsError
from ..state import STATE
from .assembly import Assembly
from .options import ConvergenceRecord, OperatingPoint
from .rows import BatchRow as _BatchRow
from .rows import LazyRow as _LazyRow
from .rows import row0 as _row0

N_STATES = STATE.size

def _fd_steps(asm: Assembly) -> np.ndarray:
    """Forward-difference steps of each unknown: 1e-7 rad or m, loads 1e-7 of the weight."""
    h = np.full(STATE.size, 1e-7)
    h[STATE.loads] = 1e-7 * asm.W
    return h


def _fd_constants(asm: Assembly):
    """(steps ``_fd_steps``, their diagonal matrix, the residual scale) of a single assembly,
    computed once and kept on it."""
    c = asm.__dict__.get("_fd_constants")
    if c is None:
        h = _fd_steps(asm)
        c = asm.__dict__["_fd_constants"] = (h, np.diag(h), asm.scale)
    return c


def _fd_jacobian(asm: Assembly, X, op, R0):
    h = _fd_steps(asm)
    Xb = X[None, :] + np.diag(h)
    Rb = asm.scaled(Xb, op)
    return (Rb - R0[None, :]).T / h[None, :]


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


_MAX_STALLS = 3
"""Newton stops after this many steps in a row that cut the residual by less than 0.1 %."""

_NEAR_CONVERGED = 1e-3
"""Scaled residual below which the next Newton point is evaluated on its own (its Jacobian
then carried by Broyden's update while the residual keeps falling tenfold a step)."""


def _max_abs(R) -> float:
    """The largest absolute residual (NaN if any is NaN)."""
    return float(np.abs(R).max())


def _record(rec: ConvergenceRecord, it: int, norm: float, tol: float, max_it: int,
            method: str) -> bool:
    """Log iteration ``it``'s largest scaled residual; True when the iteration must stop."""
    rec.history.append({"iteration": it, "max_scaled_residual": norm})
    if not math.isfinite(norm):
        rec.message = "residual became non-finite"
        return True
    if norm < tol:
        rec.converged = True
        rec.iterations = it
        return True
    if it == max_it:
        rec.iterations = it
        rec.message = f"no convergence in {max_it} {method} iterations"
        return True
    return False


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
    last trial (t < 1/64)."""
    return bool(math.isfinite(nn) and (nn < (1 - 1e-4 * t) * norm or t < 1.0 / 64))


def _outside_tables(asm: Assembly, X, op) -> bool:
    """True when the point X alone puts a wheel outside its kinematic tables."""
    try:
        asm.evaluate(X, op)
    except KinematicsError:
        return True
    return False


def newton(asm: Assembly, op, X0, rec: ConvergenceRecord, restart=None):
    """Newton's method with a backtracking line search.

    Every trial point is evaluated together with the forward-difference
    perturbations of its Jacobian in one batched residual call, so an accepted
    step already carries the exact Jacobian for the next one. Close to the
    answer (scaled residual < 1e-3) the point is evaluated alone and the
    Jacobian updated by Broyden's rank-one formula, refreshed by a batch as
    soon as a step fails to cut the residual tenfold.
    ``restart`` (optional, a callable giving a new start) replaces a start X0 that is itself
    outside the kinematic tables.
    Returns (X, (physical residuals, details) at X).
    """
    o = asm.options
    max_it = o.max_iterations or 60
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
    if norm < o.tolerance:  # already converged (a continuation start)
        rec.history.append({"iteration": 0, "max_scaled_residual": norm})
        rec.converged = True
        rec.function_evaluations = nfev
        rec.jacobian_evaluations = n_jac
        return X, (Rp, _row0(det, N_STATES + 1))
    travel_error = None
    stalls = 0
    at_end = False  # the last iteration's line search ran to its end
    for it in range(max_it + 1):
        norm = _max_abs(R)
        if _record(rec, it, norm, o.tolerance, max_it, "Newton"):
            break
        try:
            dx = np.linalg.solve(J, -R)
        except np.linalg.LinAlgError:
            dx = np.linalg.lstsq(J, -R, rcond=None)[0]
        # limit the steer/slip step to keep the tyres in a sane range
        big = float(np.abs(dx[STATE.balance]).max())
        if big > 0.05:
            dx *= 0.05 / big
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
                if final_guess:
                    nn = _max_abs(Rn)
                    if nn < o.tolerance:
                        Jn = J  # converged: the Jacobian is not needed again
                    elif nn < 0.1 * norm:
                        # still converging fast: carry the Jacobian by Broyden's update
                        step = Xn - X
                        Jn = J + np.outer(Rn - R - J @ step, step) / float(step @ step)
                    elif _accepted(nn, norm, t):
                        # the batch's row 0 is this very evaluation (bit for bit): pay for the
                        # Jacobian only for a trial the line search keeps
                        (Rn, Jn, Rpn, detn), calls = _kept_with_jacobian(asm, Xn, op, t, jac_last)
                        nfev += calls
                        n_jac += 1
                elif t >= 1.0 and (t not in pre or _accepted(_max_abs(Rn), norm, t)):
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
            if t < 1.0 / 64:
                break
            t *= 0.5
        if not math.isfinite(nn):
            rec.iterations = it + 1
            rec.message = (f"wheel travel limit: {travel_error}" if travel_error
                           else "residual became non-finite")
            rec.travel_limit = travel_error
            break
        if nn > 0.999 * norm:  # no real descent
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
        X, R, J, Rp, det = Xn, Rn, Jn, Rpn, detn
        at_end = t == _LAST
        rec.iterations = it + 1
    rec.function_evaluations = nfev
    rec.jacobian_evaluations = n_jac
    return X, (Rp, det.row if isinstance(det, _BatchRow) else _row0(det, N_STATES + 1))


FP_INNER_STEPS = 20
"""Most Newton steps of the balance block (steer, slip) inside one fixed-point iteration."""

FP_STALL_WINDOW = 100
FP_STALL_GAIN = 0.01
"""The fixed-point loop stops, flagged, when ``FP_STALL_WINDOW`` iterations in a row cut the
best residual so far by less than ``FP_STALL_GAIN`` (a point past the limit, where the loop
circles instead of converging). With the iteration cap this bounds every fixed-point solve to
``max_iterations * (2 + 2 * FP_INNER_STEPS)`` residual evaluations, and in practice to about
``FP_STALL_WINDOW`` iterations when it cannot converge."""


def fixed_point(asm: Assembly, op, X0, rec: ConvergenceRecord):
    """The lesson's loop: balance block -> roll/load-transfer block (chord step), relaxed."""
    o = asm.options
    max_it = o.max_iterations or 2000
    w = o.relaxation
    X = X0.copy()
    body = slice(STATE.attitude.start, STATE.loads.stop)  # the roll block's: attitude, loads
    body_on = o.loads == "full"
    nfev = 0
    # chord matrix of the roll/load-transfer equations w.r.t. attitude and loads, at the static
    # attitude with the static installation ratios: a linkage whose ratio moves away from its
    # static value makes the real stiffness drift from this matrix, and costs iterations
    if body_on:
        Xs = X.copy()
        Xs[STATE.attitude] = 0.0
        Xs[STATE.loads] = asm.Fz_static
        R0 = asm.scaled(Xs, op)
        J = _fd_jacobian(asm, Xs, op, R0)
        nfev += 2
        try:
            Kb_inv = np.linalg.inv(J[body, body])
        except np.linalg.LinAlgError:
            rec.message = ("the roll/load-transfer block's static stiffness is singular (no "
                           "stiffness against heave or roll): the fixed-point loop cannot step")
            rec.function_evaluations = nfev
            return X, None
    try:
        asm.scaled(X, op)
    except KinematicsError as exc:
        rec.message = f"start moved to static attitude ({exc})"
        X[STATE.attitude] = 0.0
        X[STATE.loads] = asm.Fz_static
    X_ok = X.copy()
    bal = STATE.balance
    best: list[float] = []  # the best residual so far, per iteration (the stall test)
    for it in range(max_it + 1):
        try:
            R = asm.scaled(X, op)
            X_ok = X.copy()
            nfev += 1
            norm = float(np.max(np.abs(R)))
            if _record(rec, it, norm, o.tolerance, max_it, "fixed-point"):
                break
            best.append(min(norm, best[-1]) if best else norm)
            if it >= FP_STALL_WINDOW and best[-1] > (1.0 - FP_STALL_GAIN) * best[-1 - FP_STALL_WINDOW]:
                rec.iterations = it
                rec.message = (f"fixed-point stalled: {FP_STALL_WINDOW} iterations cut the "
                               f"residual by less than {FP_STALL_GAIN:.0%} (largest scaled "
                               f"residual {norm:.1e})")
                break
            # 1. balance block: steer and body slip at frozen loads and attitude (inner Newton)
            Rb = R  # at X: the residuals just evaluated
            prev = math.inf
            for k in range(FP_INNER_STEPS):
                if k:
                    Rb = asm.scaled(X, op)
                    nfev += 1
                nb = float(np.max(np.abs(Rb[bal])))
                if nb < 0.1 * o.tolerance or nb >= prev:  # balanced, or no longer improving
                    break
                prev = nb
                h = 1e-7
                Xb = X[None, :] + h * np.eye(STATE.size)[bal]
                Rp = asm.scaled(Xb, op)
                nfev += 1
                J2 = (Rp[:, bal] - Rb[None, bal]).T / h
                try:
                    d = np.linalg.solve(J2, -Rb[bal])
                except np.linalg.LinAlgError:
                    break
                big = np.max(np.abs(d))
                if big > 0.05:
                    d *= 0.05 / big
                X[bal] += d
                Rb = None
            # 2. roll / load-transfer block: attitude and wheel loads from the forces, one chord
            #    step with the static stiffness (tyre compliance and jacking included)
            if Rb is None:  # the last balance step moved X after its residuals were taken
                Rb = asm.scaled(X, op)
                nfev += 1
            if body_on:
                X[body] -= w * (Kb_inv @ Rb[body])
            else:
                X[STATE.loads] -= w * Rb[STATE.wheel_loads] * asm.scale[STATE.wheel_loads]
            rec.iterations = it + 1
        except KinematicsError as exc:  # an iterate outside the kinematic tables
            X = X_ok
            rec.iterations = it + 1
            rec.message = f"wheel travel limit: {exc}"
            rec.travel_limit = str(exc)
            break
    rec.function_evaluations = nfev
    return X, None


# -- the same Newton over a stack of setups (fourdof.setups) ------------------------------
@dataclass(frozen=True)
class ArrayPoint:
    """Operating points as (N, B) arrays (the stack's residual calls)."""

    lateral_acceleration_m_s2: np.ndarray
    speed_m_s: np.ndarray

    @property
    def yaw_rate_rad_s(self):
        return self.lateral_acceleration_m_s2 / self.speed_m_s


def newton_stacked(stack, members, A, V, X0, options, *, max_iterations: int | None = None,
                   give_up_descent: float | None = None, broyden: bool = True,
                   records: bool = False):
    """Newton over (N, M) problems of a stack of setups, each following ``newton``'s steps.

    ``stack`` is a ``fourdof.setups.SetupStack`` (states (N, B, STATE.size)), ``members``
    the setups' own assemblies, ``A``/``V`` the M points' lateral accelerations [m/s^2] and
    speeds [m/s], ``X0`` (N, M, STATE.size) the starts. The control flow is ``newton``'s,
    per problem and vectorised:
    the same step limit, backtracking, Broyden update near the answer and stall stop, so
    each member lands where its single solve lands. A residual call evaluates only the
    problems (the points of any setup) that need it.

    ``max_iterations`` (default ``options.max_iterations`` or 60) caps each problem's
    Newton steps. ``give_up_descent`` (optional, a factor in (0, 1)) gives a problem up
    early: as soon as an accepted step leaves its largest scaled residual above this
    factor times the one before (not converged), or one of its evaluations leaves the
    kinematic tables (its start included, which is then not moved to static attitude);
    its message says so (``"given up: ..."``) and it keeps the last state it reached.
    ``broyden=False``: every full step is evaluated with its exact Jacobian in one call,
    near the answer too (no Broyden update): a problem that converges then converges
    quadratically, which the give-up test assumes.

    Returns (X, norm, iterations, messages, travel-limit texts); with ``records`` also
    one ``ConvergenceRecord`` per problem ((N, M) nested lists): its own iterations, its
    largest scaled residual at every iterate (``history``, iteration 0 the start), the
    residual calls that evaluated it (``function_evaluations``; ``jacobian_evaluations``
    those that carried its Jacobian perturbations), its message and travel-limit text.
    """
    n, m, ns = X0.shape
    tol = options.tolerance
    max_it = max_iterations or options.max_iterations or 60
    give_up = give_up_descent is not None
    hs = np.broadcast_to(np.full(ns, 1e-7), (n, ns)).copy()
    hs[:, STATE.loads] = 1e-7 * stack.W.reshape(n, 1)
    eye = np.eye(ns)
    msgs = [["" for _ in range(m)] for _ in range(n)]
    travel: list[list[str | None]] = [[None for _ in range(m)] for _ in range(n)]
    hist: list[list[list[float]]] = [[[] for _ in range(m)] for _ in range(n)]
    fev = np.zeros((n, m), int)  # residual calls that evaluated each problem
    jev = np.zeros((n, m), int)  # ... with its Jacobian perturbations
    gone = np.zeros((n, m), bool)  # given up (``give_up_descent``)
    scale = stack.scale.reshape(n, 1, ns)

    def resid(Xs, k, rows):
        """Scaled residuals at Xs (n, m, k, ns) of the problems ``rows`` (n, m): the points
        any setup needs are evaluated (the others are NaN); a problem outside its tables
        gets inf (and its error text)."""
        cols = np.nonzero(rows.any(0))[0]
        out = np.full((n, m, k, ns), np.nan)
        if cols.size == 0:
            return out, None
        fev[:, cols] += 1
        if k == ns + 1:
            jev[:, cols] += 1
        op = ArrayPoint(np.repeat(A[cols], k)[None, :].repeat(n, 0),
                        np.repeat(V[cols], k)[None, :].repeat(n, 0))
        try:
            R = stack.evaluate(Xs[:, cols].reshape(n, cols.size * k, ns), op)
            out[:, cols] = (R / scale).reshape(n, cols.size, k, ns)
            return out, None
        except KinematicsError:
            pass
        out[:, cols] = np.inf
        err = {}
        for i, j in zip(*np.nonzero(rows), strict=True):
            a = members[i]
            opj = OperatingPoint(float(A[j]), float(V[j]), float(V[j] ** 2 / A[j]))
            try:
                out[i, j] = a.evaluate(Xs[i, j], opj) / a.scale
            except KinematicsError as exc:
                err[(i, j)] = str(exc)
        return out, err

    def with_jacobian(Xs, rows):
        Xb = np.empty((n, m, ns + 1, ns))
        Xb[:, :, 0] = Xs
        Xb[:, :, 1:] = Xs[:, :, None, :] + (eye[None] * hs[:, None, :])[:, None]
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
            X[i, j, STATE.attitude] = 0.0
            X[i, j, STATE.loads] = members[i].Fz_static
        rows = np.zeros((n, m), bool)
        for i, j in err:
            rows[i, j] = True
        R2, J2, _ = with_jacobian(X, rows)
        R, J = np.where(rows[..., None], R2, R), np.where(rows[..., None, None], J2, J)
    norm = np.max(np.abs(R), -1)
    for i, j in zip(*np.nonzero(np.isfinite(norm)), strict=True):
        hist[i][j].append(float(norm[i, j]))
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
        Jr = np.where(active[..., None, None], J, eye)
        Rr = np.where(active[..., None], R, 0.0)
        try:
            dx = np.linalg.solve(Jr, -Rr[..., None])[..., 0]
        except np.linalg.LinAlgError:
            dx = np.zeros_like(X)
            for i, j in zip(*np.nonzero(active), strict=True):
                try:
                    dx[i, j] = np.linalg.solve(J[i, j], -R[i, j])
                except np.linalg.LinAlgError:
                    dx[i, j] = np.linalg.lstsq(J[i, j], -R[i, j], rcond=None)[0]
        big = np.max(np.abs(dx[..., STATE.balance]), -1)
        dx = np.where((big > 0.05)[..., None], dx * (0.05 / np.where(big > 0.05, big, 1.0))[..., None],
                      dx)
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
            Jt = J.copy()
            jt = np.zeros((n, m), bool)
            # which trials carry their Jacobian, as the single solve decides
            by_update = pending & final_guess & (nt >= tol) & (nt < 0.1 * norm)
            need = pending & ((final_guess & ~(nt < tol) & ~by_update) | (~final_guess & (t == 1.0)))
            need &= np.isfinite(nt)
            if by_update.any():
                step = Xt - X
                num = Rt - R - np.einsum("...ij,...j->...i", J, step)
                den = np.einsum("...i,...i->...", step, step)
                upd = J + num[..., :, None] * step[..., None, :] / np.where(den > 0, den, 1.0
                                                                            )[..., None, None]
                Jt = np.where(by_update[..., None, None], upd, Jt)
                jt |= by_update
            if need.any():
                Rj, Jj, e2 = with_jacobian(Xt, need)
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
            ok = np.isfinite(nt) & (nt < (1 - 1e-4 * t) * norm)
            take = pending & (ok | (t < 1.0 / 64))
            Xn[take], Rn[take], nn[take] = Xt[take], Rt[take], nt[take]
            Jn[take] = Jt[take]
            has_j[take] = jt[take]
            pending &= ~take
            t = np.where(pending, 0.5 * t, t)
        iters[active] += 1
        active &= ~gone
        bad = active & ~np.isfinite(nn)
        for i, j in zip(*np.nonzero(bad), strict=True):
            text = terr.get((i, j))
            msgs[i][j] = f"wheel travel limit: {text}" if text else "residual became non-finite"
            travel[i][j] = text
        no_descent = active & ~bad & (nn > 0.999 * norm)
        stalls = np.where(no_descent, stalls + 1, np.where(active & ~bad, 0, stalls))
        stop = no_descent & (stalls >= _MAX_STALLS)
        for i, j in zip(*np.nonzero(stop), strict=True):
            msgs[i][j] = (f"Newton stalled: {_MAX_STALLS} steps in a row cut the residual by "
                          f"less than 0.1 % (largest scaled residual {norm[i, j]:.1e})")
        move = active & ~bad & ~stop
        if give_up:  # a step that cut the residual too little: given up at the new point
            slow = move & (nn >= tol) & (nn > give_up_descent * norm)
            for i, j in zip(*np.nonzero(slow), strict=True):
                msgs[i][j] = (f"given up: a Newton step cut the largest scaled residual only "
                              f"from {norm[i, j]:.1e} to {nn[i, j]:.1e}")
                X[i, j], norm[i, j] = Xn[i, j], nn[i, j]
                hist[i][j].append(float(nn[i, j]))
            gone |= slow
            move &= ~slow
        late = move & ~has_j  # accepted after backtracking: the exact Jacobian at the new point
        if late.any():
            Rl, Jl, _ = with_jacobian(Xn, late)
            Rn = np.where(late[..., None], Rl, Rn)
            Jn = np.where(late[..., None, None], Jl, Jn)
            nn = np.where(late, np.max(np.abs(Rl), -1), nn)
        X[move], R[move], J[move], norm[move] = Xn[move], Rn[move], Jn[move], nn[move]
        for i, j in zip(*np.nonzero(move & np.isfinite(norm)), strict=True):
            hist[i][j].append(float(norm[i, j]))
        norm = np.where(bad, np.inf, norm)
        active = move & (norm >= tol)
        for i, j in zip(*np.nonzero(move & ~np.isfinite(norm)), strict=True):
            msgs[i][j] = "residual became non-finite"
    if not records:
        return X, norm, iters, msgs, travel
    recs = [[ConvergenceRecord(
        method="newton", tolerance=tol, iterations=int(iters[i, j]),
        converged=bool(norm[i, j] < tol), max_scaled_residual=float(norm[i, j]),
        history=[{"iteration": k, "max_scaled_residual": h} for k, h in enumerate(hist[i][j])],
        message=msgs[i][j], function_evaluations=int(fev[i, j]),
        jacobian_evaluations=int(jev[i, j]), travel_limit=travel[i][j])
        for j in range(m)] for i in range(n)]
    return X, norm, iters, msgs, travel, recs
