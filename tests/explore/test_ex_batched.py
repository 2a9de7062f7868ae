"""The batched chunk evaluator (``solve_setups``) gives the rows one-by-one solves give."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd

from fourdof.explore import evaluate
from fourdof.explore.plan import Point
from fourdof.solver import SolveOptions

REPO = Path(__file__).resolve().parents[2]
G = 9.80665


def _both(car: Path, frame: pd.DataFrame, points):
    opts = {}
    batched = evaluate._solve_points_chunk(car, {}, frame, points, opts)
    data = tomllib.loads(car.read_text())
    keys = [c for c in frame.columns if c != "setup_id"]
    single = evaluate._single_points(data, car, {}, frame, keys, points,
                                     SolveOptions(raise_on_failure=False))
    return batched, single


def _assert_same(batched: pd.DataFrame, single: pd.DataFrame) -> None:
    assert list(batched.columns) == list(single.columns)
    assert list(batched["setup_id"]) == list(single["setup_id"])
    assert list(batched["point"]) == list(single["point"])
    assert list(batched["converged"]) == list(single["converged"])
    for col in batched.columns:
        a, b = batched[col].to_numpy(), single[col].to_numpy()
        if col in ("max_scaled_residual", "iterations"):
            continue  # evidence of the path taken, not the answer
        if a.dtype.kind in "fi":
            np.testing.assert_allclose(a.astype(float), b.astype(float), rtol=1e-9, atol=1e-9,
                                       err_msg=col)
        else:
            assert list(a) == list(b), col


def test_batched_rows_equal_single_solves_on_a_hardpoint_car():
    car = REPO / "examples" / "formula_ford_a" / "vehicle.toml"
    frame = pd.DataFrame({"setup_id": [3, 7, 11],
                          "front.bar.bench_rate_N_per_m": [10000.0, 14000.0, 21000.0],
                          "rear.spring.rate_N_per_m": [45000.0, 52540.0, 60000.0]})
    points = [Point("mid", 0.8 * G, None, 50.0), Point("high", 1.2 * G, None, 50.0)]
    batched, single = _both(car, frame, points)
    assert batched["converged"].all()
    _assert_same(batched, single)


def test_a_failing_member_is_a_flagged_row_in_both_paths():
    # Formula Ford A at 1.345 g on R 50 m: its limit is 1.353 g with the 14 N/mm front bar;
    # a 40 N/mm bar saturates the front axle below that point
    car = REPO / "examples" / "formula_ford_a" / "vehicle.toml"
    frame = pd.DataFrame({"setup_id": [0, 1, 2],
                          "front.bar.bench_rate_N_per_m": [5000.0, 14000.0, 40000.0]})
    points = [Point("near_limit", 1.345 * G, None, 50.0)]
    batched, single = _both(car, frame, points)
    _assert_same(batched, single)
    assert list(batched["converged"]) == [True, True, False]
    failed = batched.iloc[2]
    assert math.isnan(failed["steer_deg"]) and failed["error"]
    assert "front axle saturated" in failed["limit_cause"]
    assert list(batched.loc[:1, "limit_cause"]) == ["", ""]
