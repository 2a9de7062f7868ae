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

Both fill one ``ConvergenceRecord``. Every state and residual index comes from
``fourdof.state.STATE``.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import KinematicsError
from ..state import STATE
from .assembly import Assembly
from .options import ConvergenceRecord

N_STATES = STATE.size

def _fd_steps(asm: Assembly) -> np.ndarray:
    """Forward-difference steps of each unknown: 1e-7 rad or m, loads 1e-7 of the weight."""
    h = np.full(STATE.size, 1e-7)
    h[STATE.loads] = 1e-7 * asm.W
    return h


def _fd_jacobian(asm: Assembly, X, op, R0):
    h = _fd_steps(asm)
    Xb = X[None, :] + np.diag(h)
    Rb = asm.scaled(Xb, op)
    return (Rb - R0[None, :]).T / h[None, :]


def _batch_with_jacobian(asm: Assembly, X, op):
    """Residuals at X and their forward-difference Jacobian, from one batched evaluation.

    Returns (scaled R, J, physical R, details at X).
    """
    h = _fd_steps(asm)
    Xb = np.empty((N_STATES + 1, N_STATES))
    Xb[0] = X
    Xb[1:] = X[None, :] + np.diag(h)
    Rb, det = asm.evaluate(Xb, op, full=True)
    Rs = Rb / asm.scale
    J = (Rs[1:] - Rs[0][None, :]).T / h[None, :]
    return Rs[0], J, Rb[0], det


_MAX_STALLS = 3
"""Newton stops after this many steps in a row that cut the residual by less than 0.1 %."""

_NEAR_CONVERGED = 1e-4
"""Scaled residual below which the next Newton point is evaluated on its own (its Jacobian
then carried by Broyden's update while the residual keeps falling tenfold a step)."""


class _BatchRow:
    """Details of a single (not batched) evaluation, marked so they are not sliced again."""

    __slots__ = ("row",)

    def __init__(self, row) -> None:
        self.row = row


def _row0(obj, n: int):
    """The first batch row of every array inside ``obj`` (dicts, tuples, lists, dataclasses)."""
    import dataclasses

    if isinstance(obj, np.ndarray):
        return obj[0] if obj.ndim and obj.shape[0] == n else obj
    if isinstance(obj, dict):
        return {k: _row0(v, n) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return type(obj)(_row0(v, n) for v in obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return dataclasses.replace(obj, **{f.name: _row0(getattr(obj, f.name), n)
                                           for f in dataclasses.fields(obj) if f.init})
    return obj


def _record(rec: ConvergenceRecord, it: int, norm: float, tol: float, max_it: int,
            method: str) -> bool:
    """Log iteration ``it``'s largest scaled residual; True when the iteration must stop."""
    rec.history.append({"iteration": it, "max_scaled_residual": norm})
    if not np.isfinite(norm):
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


def newton(asm: Assembly, op, X0, rec: ConvergenceRecord):
    """Newton's method with a backtracking line search.

    Every trial point is evaluated together with the forward-difference
    perturbations of its Jacobian in one batched residual call, so an accepted
    step already carries the exact Jacobian for the next one. Close to the
    answer (scaled residual < 1e-4) the point is evaluated alone and the
    Jacobian updated by Broyden's rank-one formula, refreshed by a batch as
    soon as a step fails to cut the residual tenfold.
    Returns (X, (physical residuals, details) at X).
    """
    o = asm.options
    max_it = o.max_iterations or 60
    X = X0.copy()
    try:
        R, J, Rp, det = _batch_with_jacobian(asm, X, op)
    except KinematicsError as exc:
        # the start put a wheel outside its kinematic tables: start from static attitude
        rec.message = f"start moved to static attitude ({exc})"
        X[STATE.attitude] = 0.0
        X[STATE.loads] = asm.Fz_static
        R, J, Rp, det = _batch_with_jacobian(asm, X, op)
    nfev = 1
    n_jac = 1
    if float(np.max(np.abs(R))) < o.tolerance:  # already converged (a continuation start)
        rec.history.append({"iteration": 0, "max_scaled_residual": float(np.max(np.abs(R)))})
        rec.converged = True
        rec.function_evaluations = nfev
        rec.jacobian_evaluations = n_jac
        return X, (Rp, _row0(det, N_STATES + 1))
    travel_error = None
    stalls = 0
    for it in range(max_it + 1):
        norm = float(np.max(np.abs(R)))
        if _record(rec, it, norm, o.tolerance, max_it, "Newton"):
            break
        try:
            dx = np.linalg.solve(J, -R)
        except np.linalg.LinAlgError:
            dx = np.linalg.lstsq(J, -R, rcond=None)[0]
        # limit the steer/slip step to keep the tyres in a sane range
        big = np.max(np.abs(dx[STATE.balance]))
        if big > 0.05:
            dx *= 0.05 / big
        t = 1.0
        # close to the answer a Newton step lands inside the tolerance: try the point alone
        # before paying for its Jacobian
        final_guess = norm < _NEAR_CONVERGED
        while True:
            Xn = X + t * dx
            try:
                if final_guess:
                    Rpn, detn = asm.evaluate(Xn, op, full=True)
                    Rn = Rpn / asm.scale
                    nn = float(np.max(np.abs(Rn)))
                    detn = _BatchRow(detn)
                    if nn < o.tolerance:
                        Jn = J  # converged: the Jacobian is not needed again
                    elif nn < 0.1 * norm:
                        # still converging fast: carry the Jacobian by Broyden's update
                        step = Xn - X
                        Jn = J + np.outer(Rn - R - J @ step, step) / float(step @ step)
                    else:
                        Rn, Jn, Rpn, detn = _batch_with_jacobian(asm, Xn, op)
                        n_jac += 1
                        nfev += 1
                elif t < 1.0:
                    # a backtracking trial: its Jacobian is only wanted if it is accepted
                    Rpn, detn = asm.evaluate(Xn, op, full=True)
                    Rn = Rpn / asm.scale
                    Jn = None
                else:
                    Rn, Jn, Rpn, detn = _batch_with_jacobian(asm, Xn, op)
                    n_jac += 1
                nn = float(np.max(np.abs(Rn)))
            except KinematicsError as exc:  # a trial point outside the kinematic tables
                travel_error, nn = str(exc), math.inf
            nfev += 1
            if np.isfinite(nn) and (nn < (1 - 1e-4 * t) * norm or t < 1.0 / 64):
                break
            if t < 1.0 / 64:
                break
            t *= 0.5
        if not np.isfinite(nn):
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
            Rn, Jn, Rpn, detn = _batch_with_jacobian(asm, Xn, op)
            n_jac += 1
            nfev += 1
        X, R, J, Rp, det = Xn, Rn, Jn, Rpn, detn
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
        Kb_inv = np.linalg.inv(J[body, body])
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


