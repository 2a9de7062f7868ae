"""``solve``: one steady-state cornering point, from the assembly through the solver core."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..conventions import G0
from ..errors import ConvergenceError, KinematicsError, LimitExceededError
from .assembly import Assembly, get_assembly
from .core import fixed_point
from .options import ConvergenceRecord, OperatingPoint, SolveOptions
from .result import SolveResult, diagnose_limit
from .stacked_newton import PointProblem, newton_problems

_DEFAULT = SolveOptions()
"""The default options (frozen: one object serves every call that gives none)."""


def solve(vehicle, ay: float | None = None, speed: float | None = None,
          radius: float | None = None, method: str = "newton", *,
          options: SolveOptions | None = None, initial=None, assembly: Assembly | None = None,
          ax: float | None = None, **option_kwargs):
    """Solve one quasi-steady point: steady cornering, or with ``ax`` braking or accelerating.

    Parameters (SI): ``ay`` lateral acceleration [m/s^2], ``speed`` [m/s], ``radius`` [m];
    give exactly two. ``ax`` [m/s^2] the longitudinal acceleration along the path (ISO: < 0
    braking; with ``ax`` given, ``ay=0`` with a speed is a straight). ``method`` "newton" or
    "fixed-point". Further keyword
    arguments set ``SolveOptions`` fields (``tolerance``, ``relaxation``,
    ``freeze_motion_ratio``, ``raise_on_failure`` ...). ``initial`` is a state
    vector (or a previous result) to start from, for continuation.

    Returns a ``fourdof.solver.result.SolveResult``. A point that does not converge
    raises ``ConvergenceError`` (``LimitExceededError`` when the car cannot
    hold it: a saturated axle or a lifted wheel), carrying the flagged result;
    with ``raise_on_failure=False`` the flagged result is returned instead.
    """
    if options is None:
        options = (_DEFAULT if method == "newton" and not option_kwargs
                   else SolveOptions(method=method, **option_kwargs))
    elif option_kwargs or method != "newton":
        options = replace(options, method=method if method != "newton" else options.method,
                          **option_kwargs)
    op = OperatingPoint.from_any(ay, speed, radius, ax)
    asm = assembly if assembly is not None and assembly.options == options else get_assembly(
        vehicle, options)
    t0 = time.perf_counter()
    if initial is None:
        X0 = asm.initial_state(op)
    elif hasattr(initial, "state"):
        X0 = np.array(initial.state, float)
    else:
        X0 = np.array(initial, float)
    if options.method == "newton":
        # a start outside the kinematic tables is replaced by the start estimate; Newton's
        # first evaluation shows it (and checks the start alone only when that one fails)
        restart = (lambda: asm.initial_state(op)) if initial is not None else None
        # one problem of the one Newton (a stack of one)
        problem = PointProblem(asm, op, restart)
        Xs, _, _, _, _, recs = newton_problems(problem, X0[None, None], options, records=True)
        X, rec, det = Xs[0, 0], recs[0][0], problem.details
    else:
        if initial is not None:
            try:
                asm.evaluate(X0, op)
            except KinematicsError:
                X0 = asm.initial_state(op)
        rec = ConvergenceRecord(method=options.method, tolerance=options.tolerance)
        X, det = fixed_point(asm, op, X0, rec)
    rec.wall_time_s = time.perf_counter() - t0
    result = SolveResult.build(asm, op, X, rec, details=det)  # records the final residuals
    limit = diagnose_limit(asm, op, X, result)
    if limit:
        result.limit_causes.extend(limit)
        result.converged = False
        if not rec.message:
            rec.message = "; ".join(limit)
    if not result.converged and options.raise_on_failure:
        cls = LimitExceededError if result.limit_causes else ConvergenceError
        why = "; ".join(result.limit_causes) or rec.message or "did not converge"
        a_x = op.longitudinal_acceleration_m_s2
        along = f", a_x {a_x / G0:.3f} g" if a_x else ""
        raise cls(f"the point at {op.lateral_acceleration_m_s2 / G0:.3f} g "
                  f"({op.speed_m_s:.2f} m/s, R {op.radius_m:.1f} m{along}) was not solved: "
                  f"{why}", result=result)
    return result
