"""The solver core: the lesson's fixed-point loop, the pieces Newton's method shares with it
(forward-difference steps, the iteration record), the stack's operating points.

Fixed point (the lesson's block-by-block loop): the balance block (steer,
slip) at frozen loads and attitude, then the roll/load-transfer block
(attitude and wheel loads) by one chord step with the static stiffness,
relaxed by ``relaxation``; a linkage whose installation ratio moves away from
static makes that stiffness drift and costs iterations.

Newton's method is one function for one point and for many,
``fourdof.solver.stacked_newton.newton_problems`` (a single point is a stack of one, solved
on plain arrays); both methods fill one ``ConvergenceRecord``. Every state and residual
index comes from ``fourdof.solver.state.STATE``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import KinematicsError
from .assembly import Assembly
from .options import ConvergenceRecord
from .state import STATE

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
    """Operating points as (N, B) arrays (the stack's residual calls): lateral acceleration
    [m/s^2], speed [m/s] and the longitudinal acceleration along the path [m/s^2] (a number
    or an array of the same shape; 0: steady cornering)."""

    lateral_acceleration_m_s2: np.ndarray
    speed_m_s: np.ndarray
    longitudinal_acceleration_m_s2: np.ndarray | float = 0.0

    @property
    def yaw_rate_rad_s(self):
        return self.lateral_acceleration_m_s2 / self.speed_m_s
