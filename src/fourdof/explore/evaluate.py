"""How one chunk of setups is evaluated: the only place that knows how setups are solved.

A chunk is a small table of setups (``setup_id`` and one column per varied key). Its
evaluator returns one row per setup x point with the identity columns of
``fourdof.explore.metrics.IDENTITY``, the parameter values and the analysis's metrics.
A setup whose car cannot be built, whose point does not converge or whose sweep fails
is a row with ``converged = False`` and its ``error`` text, never dropped, never a
silent number.

The evaluators are top-level functions of plain data (paths, dicts, frames) so Dask
can ship them to worker processes or to a cluster (whose workers must see the vehicle
file, and the files it refers to, at the same path).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..conventions import AXLES, CORNERS, G0
from ..errors import ConvergenceError, FourDofError
from .metrics import IDENTITY, METRICS
from .plan import Point

_EVALUATORS: dict[str, Callable[[dict[str, Any]], pd.DataFrame]] = {}


def _register(name: str):
    def deco(fn):
        _EVALUATORS[name] = fn
        return fn
    return deco


def _read(vehicle_path: str | Path) -> tuple[dict[str, Any], Path]:
    p = Path(vehicle_path)
    return tomllib.loads(p.read_text(encoding="utf-8")), p


def _car(data: dict[str, Any], path: Path, base: Mapping[str, Any], setup: Mapping[str, Any]):
    from ..vehicle.loader import load_vehicle_data

    return load_vehicle_data(data, source=str(path), base_dir=path.parent,
                             overrides={**base, **setup})


def _params(row: pd.Series, keys: Sequence[str]) -> dict[str, Any]:
    out = {}
    for k in keys:
        v = row[k]
        out[k] = v.item() if isinstance(v, np.generic) else v
    return out


def _blank(setup_id: int, point: str, params: dict[str, Any], metrics: Sequence[str],
           error: str, cause: str = "") -> dict[str, Any]:
    row = {"setup_id": setup_id, "point": point, "converged": False, "iterations": 0,
           "max_scaled_residual": math.nan, "limit_cause": cause, "error": error, **params}
    row.update({m: math.nan for m in metrics})
    return row


def _point_row(res, wheelbase_m: float) -> dict[str, Any]:
    op, body = res.operating_point, res.body
    row = {"lateral_acceleration_g": op["lateral_acceleration_g"], "speed_m_s": op["speed_m_s"],
           "radius_m": op["radius_m"], "steer_deg": body["steer_deg"],
           "understeer_angle_deg": body["steer_deg"] - math.degrees(wheelbase_m / op["radius_m"]),
           "body_slip_deg": body["body_slip_deg"], "roll_front_deg": body["roll_front_deg"],
           "roll_rear_deg": body["roll_rear_deg"],
           "lateral_load_transfer_front_share": res.balance["lateral_load_transfer_front_share"]}
    for c in CORNERS:
        row[f"{c}_normal_load_N"] = res.corners[c]["normal_load_N"]
    for a in AXLES:
        for part, v in res.axles[a]["load_transfer_N"].items():
            row[f"{a}_{part}_load_transfer_N"] = v
    row["lateral_load_transfer_front_force_share"] = float(force_share(
        row["front_total_load_transfer_N"], row["rear_total_load_transfer_N"]))
    return row


def force_share(front_N, rear_N):
    """The front share of the lateral load transfer as forces, dFz_f / (dFz_f + dFz_r), of
    the axles' total transfers [N] (NaN where they sum to nothing): the usual LLTD, where
    ``lateral_load_transfer_front_share`` weighs each axle's transfer by its track (the
    share of the overturning moment, dFz t)."""
    f, r = np.asarray(front_N, float), np.asarray(rear_N, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.abs(f + r) > 1e-9, f / (f + r), np.nan)


def _solve_points_chunk(vehicle_path: str | Path, base_overrides: Mapping[str, Any],
                        setups_frame: pd.DataFrame, points: Sequence[Point],
                        options: Mapping[str, Any]) -> pd.DataFrame:
    """Solve every setup of the chunk at every named point: one row per setup x point.

    A point that does not converge is a row with converged False, its error and limit
    cause, iterations and residual, and NaN metrics.

    The chunk is solved by the engine's batched path (``fourdof.solve_setups``: all its
    setups at one point as one array problem, equal to single solves to 1e-9) where every
    varied key is a scalar setup key and the batch takes the solver options; otherwise,
    or when the batch refuses a setup as a whole (a combination the loader rejects), one
    car build and one ``fourdof.solve`` per setup and point, which names the bad setup.
    """
    return pd.DataFrame(_points_columns(vehicle_path, base_overrides, setups_frame, points,
                                        options))


def _points_columns(vehicle_path: str | Path, base_overrides: Mapping[str, Any],
                    setups_frame: pd.DataFrame, points: Sequence[Point],
                    options: Mapping[str, Any]) -> dict[str, Any]:
    """``_solve_points_chunk``'s rows as columns (name -> array or Series, in its order)."""
    from ..setups import batchable
    from ..solver import SolveOptions
    from ..vehicle.loader import reusing_builds

    data, path = _read(vehicle_path)
    opts = SolveOptions(**{**dict(options), "raise_on_failure": False})
    keys = [c for c in setups_frame.columns if c != "setup_id"]
    if len(setups_frame) and keys and all(batchable(k) for k in keys):
        try:
            # the base car's sections and models, built once, serve every setup and point
            with reusing_builds():
                base = _car(data, path, base_overrides, {})
                return _batched_points(base, setups_frame, keys, points, opts)
        except FourDofError:
            pass  # solved one by one below, where each setup's own error is kept
    frame = _single_points(data, path, base_overrides, setups_frame, keys, points, opts)
    return {c: frame[c] for c in frame.columns}


def _batched_points(base, setups_frame: pd.DataFrame, keys: Sequence[str],
                    points: Sequence[Point], opts) -> dict[str, np.ndarray]:
    """``solve_setups`` at each named point; the columns of the rows ``_single_points``
    makes (in the order its first row gives them), built column by column."""
    from ..setups import solve_setups

    ids = setups_frame["setup_id"].to_numpy()
    n, m = len(ids), len(points)
    values = {k: setups_frame[k].to_numpy(dtype=float) for k in keys}
    deg = math.degrees(1.0)
    parts: list[dict[str, np.ndarray]] = []
    first_converged = True
    for j, p in enumerate(points):
        b = solve_setups(base, values, options=opts, **p.kwargs())
        c = b.columns
        conv = np.asarray(c["converged"][:, 0], bool)
        if j == 0:
            first_converged = bool(conv[0])
        radius = float(b.radius_m[0])
        col: dict[str, np.ndarray] = {
            "setup_id": ids.astype(int), "point": np.full(n, p.name, dtype=object),
            "converged": conv, "iterations": np.asarray(c["iterations"][:, 0], int),
            "max_scaled_residual": np.asarray(c["max_scaled_residual"][:, 0], float),
            "limit_cause": np.full(n, "", dtype=object), "error": np.full(n, "", dtype=object),
            "lateral_acceleration_g": np.full(n, float(b.lateral_acceleration_m_s2[0]) / G0),
            "speed_m_s": np.full(n, float(b.speed_m_s[0])), "radius_m": np.full(n, radius)}
        steer = np.asarray(c["steer_deg"][:, 0], float)
        col["steer_deg"] = steer
        col["understeer_angle_deg"] = steer - deg * base.wheelbase_m / radius
        for name in ("body_slip_deg", "roll_front_deg", "roll_rear_deg",
                     "lateral_load_transfer_front_share",
                     *(f"{corner}_normal_load_N" for corner in CORNERS)):
            col[name] = np.asarray(c[name][:, 0], float)
        for a in AXLES:
            for part in ("total", "geometric", "elastic", "unsprung"):  # as SolveResult
                col[f"{a}_{part}_load_transfer_N"] = np.asarray(
                    c[f"{a}_load_transfer_{part}_N"][:, 0], float)
        col["lateral_load_transfer_front_force_share"] = force_share(
            col["front_total_load_transfer_N"], col["rear_total_load_transfer_N"])
        for i in np.nonzero(~conv)[0]:
            res = b.result(int(i), 0)  # the flagged result, as a single solve gives it
            col["iterations"][i] = int(res.convergence.iterations)
            col["max_scaled_residual"][i] = float(res.convergence.max_scaled_residual)
            col["limit_cause"][i] = "; ".join(res.limit_causes)
            col["error"][i] = res.convergence.message or "did not converge"
            for name in METRICS["points"]:
                col[name][i] = math.nan
        parts.append(col)
    # the columns in the order the first row's dict gives them (a converged row lists its
    # metrics as _point_row does, a failed one in METRICS order), setups then points
    metrics = (_POINT_ROW_ORDER if first_converged else METRICS["points"])
    order = [*IDENTITY, *keys, *metrics]
    # the parameter values as a row of the frame gives them (its columns' common type)
    rows = setups_frame.to_numpy()
    params = {k: rows[:, setups_frame.columns.get_loc(k)] for k in keys}
    out = {}
    for name in order:
        if name in params:
            out[name] = np.repeat(params[name], m)
        else:
            out[name] = np.stack([part[name] for part in parts], axis=1).reshape(-1)
    return out


_POINT_ROW_ORDER = (
    "lateral_acceleration_g", "speed_m_s", "radius_m", "steer_deg", "understeer_angle_deg",
    "body_slip_deg", "roll_front_deg", "roll_rear_deg", "lateral_load_transfer_front_share",
    *(f"{c}_normal_load_N" for c in CORNERS),
    *(f"{a}_{part}_load_transfer_N" for a in AXLES
      for part in ("total", "geometric", "elastic", "unsprung")),
    "lateral_load_transfer_front_force_share")
"""The metric columns in the order ``_point_row`` (a single solve's row) gives them."""


def _single_points(data, path, base_overrides, setups_frame: pd.DataFrame, keys: Sequence[str],
                   points: Sequence[Point], opts) -> pd.DataFrame:
    """One car build and one ``fourdof.solve`` per setup and point (failures flagged)."""
    from ..solver import solve

    metrics = METRICS["points"]
    rows: list[dict[str, Any]] = []
    for _, s in setups_frame.iterrows():
        sid, params = int(s["setup_id"]), _params(s, keys)
        try:
            car = _car(data, path, base_overrides, params)
        except FourDofError as exc:
            rows.extend(_blank(sid, p.name, params, metrics, f"car not built: {exc}")
                        for p in points)
            continue
        for p in points:
            try:
                res = solve(car, options=opts, **p.kwargs())
            except (ConvergenceError, FourDofError) as exc:
                rows.append(_blank(sid, p.name, params, metrics, str(exc)))
                continue
            row = {"setup_id": sid, "point": p.name, "converged": bool(res.converged),
                   "iterations": int(res.convergence.iterations),
                   "max_scaled_residual": float(res.convergence.max_scaled_residual),
                   "limit_cause": "; ".join(res.limit_causes),
                   "error": "" if res.converged else (res.convergence.message or
                                                      "did not converge"), **params}
            # a point that did not converge keeps its evidence, not its (meaningless) numbers
            row.update(_point_row(res, car.wheelbase_m) if res.converged
                       else dict.fromkeys(metrics, math.nan))
            rows.append(row)
    return pd.DataFrame(rows)


@_register("points")
def _points(task: dict[str, Any]) -> dict[str, Any]:
    return _points_columns(task["vehicle_path"], task["base_overrides"], task["setups"],
                           task["points"], task["solver"])


def _per_setup(task: dict[str, Any], name: str, metrics: Sequence[str], analyse) -> pd.DataFrame:
    """One row per setup of the chunk: ``analyse(car, sid, params)`` on each setup's car, or
    the setup's blank row with its error where the car or the analysis is refused."""
    data, path = _read(task["vehicle_path"])
    keys = [c for c in task["setups"].columns if c != "setup_id"]
    rows = []
    for _, s in task["setups"].iterrows():
        sid, params = int(s["setup_id"]), _params(s, keys)
        try:
            rows.append(analyse(_car(data, path, task["base_overrides"], params), sid, params))
        except FourDofError as exc:
            rows.append(_blank(sid, name, params, metrics, str(exc)))
    return pd.DataFrame(rows)


def _sweep_rows(task: dict[str, Any], *, gradients_only: bool) -> pd.DataFrame:
    from ..analyses.sweep import SWEEP_MAX_ITERATIONS, SweepSpec, sweep
    from ..solver import SolveOptions

    a = task["analysis"]
    solver = {"max_iterations": SWEEP_MAX_ITERATIONS, **task["solver"]}
    opts = SolveOptions(**solver)
    value = math.radians(a["value"]) if a["test"] == "steer_deg" else a["value"]
    mode = {"radius_m": "constant_radius", "speed_m_s": "constant_speed",
            "steer_deg": "constant_steer"}[a["test"]]
    spec = SweepSpec(mode, value)
    cap = a["up_to_g"] if gradients_only else a["cap_g"]
    kw = {"step_m_s2": a["step_m_s2"], "cap_g": cap,
          "linear_fraction": 1.0 if gradients_only else 0.4}
    metrics = METRICS["gradients" if gradients_only else "sweep"]
    name = "gradients" if gradients_only else "sweep"

    def analyse(car, sid, params):
        sw = sweep(car, spec, options=opts, **kw)
        g, lim = sw.gradients, sw.limit
        cause = lim["cause"]
        row = {"setup_id": sid, "point": name, "converged": True,
               # a solve's iterations, as in a points row: the most any point of the sweep
               # took (the number of solves is the metric sweep_solves)
               "iterations": max((int(p.convergence.iterations) for p in sw.points), default=0),
               "max_scaled_residual": max(p.convergence.max_scaled_residual for p in sw.points),
               "limit_cause": "" if gradients_only and cause == "cap" else cause, "error": "",
               **params,
               "limit_ay_g": (math.nan if gradients_only and cause == "cap"
                              else lim["lateral_acceleration_g"]),
               "limit_speed_m_s": lim["speed_m_s"], "limit_steer_deg": lim["steer_deg"],
               "understeer_gradient_deg_per_g": g["understeer_deg_per_g"],
               "roll_front_gradient_deg_per_g": g["roll_front_deg_per_g"],
               "roll_rear_gradient_deg_per_g": g["roll_rear_deg_per_g"],
               "body_slip_gradient_deg_per_g": g["body_slip_deg_per_g"],
               "lateral_load_transfer_front_share": g["lateral_load_transfer_front_share"],
               "characteristic_speed_m_s": g["characteristic_speed_m_s"] or math.nan,
               "critical_speed_m_s": g["critical_speed_m_s"] or math.nan,
               "sweep_points": len(sw.points), "sweep_solves": int(sw.solves)}
        return {k: v for k, v in row.items() if k in metrics or k not in METRICS["sweep"]}

    return _per_setup(task, name, metrics, analyse)


@_register("sweep")
def _sweep(task: dict[str, Any]) -> pd.DataFrame:
    return _sweep_rows(task, gradients_only=False)


@_register("gradients")
def _gradients(task: dict[str, Any]) -> pd.DataFrame:
    return _sweep_rows(task, gradients_only=True)


@_register("envelope")
def _envelope(task: dict[str, Any]) -> pd.DataFrame:
    """Each setup's g-g at the analysis's speed (``fourdof.analyses.envelope``) and its figures
    of merit (``fourdof.analyses.envelope_metrics``); ``limit_cause`` is pure braking's."""
    from ..analyses.envelope import gg_envelope
    from ..analyses.envelope_metrics import envelope_metrics
    from ..solver import SolveOptions

    a = task["analysis"]
    opts = SolveOptions(**task["solver"])

    def analyse(car, sid, params):
        env = gg_envelope(car, a["speed_m_s"], a["directions"], options=opts)
        return {"setup_id": sid, "point": "envelope", "converged": True,
                "iterations": max(d.iterations for d in env.limits),
                "max_scaled_residual": max(d.max_scaled_residual for d in env.limits),
                "limit_cause": env.at(-90.0).cause.kind, "error": "", **params,
                **envelope_metrics(env, a["braking_g"]), "envelope_solves": int(env.solves)}

    return _per_setup(task, "envelope", METRICS["envelope"], analyse)


def evaluate_chunk(task: dict[str, Any]) -> pd.DataFrame:
    """Evaluate one chunk (the unit of work Dask ships): rows with fixed columns and dtypes.

    ``task``: vehicle_path, base_overrides, setups (frame), analysis (dict), points,
    solver (SolveOptions fields), metrics (kept columns; empty = all).
    """
    kind = task["analysis"]["type"]
    got = _EVALUATORS[kind](task)  # a frame, or its columns (name -> array or Series)
    if isinstance(got, pd.DataFrame):
        n, got = len(got), {c: got[c] for c in got.columns}
    else:
        n = len(next(iter(got.values()))) if got else 0
    keys = [c for c in task["setups"].columns if c != "setup_id"]
    kept = list(task.get("metrics") or METRICS[kind])
    cols = [*IDENTITY[:2], *keys, *IDENTITY[2:], *kept]
    types: dict[str, Any] = {"setup_id": np.int64, "iterations": np.int64, "converged": bool,
                             "point": str, "limit_cause": str, "error": str}
    types.update(dict.fromkeys(kept, float))
    types["max_scaled_residual"] = float
    out: dict[str, Any] = {}
    for c in cols:  # each column once, cast when not already of its type (text: always)
        v = got[c] if c in got else np.full(n, math.nan)
        t = types.get(c)
        if t is str or (t is not None and v.dtype != np.dtype(t)):
            v = pd.Series(v, copy=False).astype(t)
        out[c] = v
    return pd.DataFrame(out, index=pd.RangeIndex(n), copy=False)
