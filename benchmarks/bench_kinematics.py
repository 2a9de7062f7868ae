"""Kinematics benchmark: the first load of each hardpoint car (linkages solved and tabulated).

The corner cache is emptied before every timed load, so each figure includes solving every
hardpoint linkage over its travel range. The steer grid of a steered hardpoint axle (travel x
rack, built on first use, not at load) is timed separately, with one steered evaluation at a
rack travel, one at a road-wheel angle (the solver's call: rack inverse, then the grid) and a
batch of 41 x 41 x 9 states (a yaw moment diagram's Jacobian batch) per state.
Figures are ratios to the overhead unit (``calibration.py``, timed in this process) with the
absolute time beside them; best of a few repeats. Run: ``.venv/bin/python
benchmarks/bench_kinematics.py``; ``main()`` returns the figures.
"""

from __future__ import annotations

import time
from pathlib import Path

from calibration import best_time, calibrate

from fourdof.kinematics.builders import clear_corner_cache
from fourdof.vehicle.loader import load_vehicle

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
CARS = ("formula_ford_a", "formula_ford_b", "cart_indy", "imsa_gts", "winston_cup")


def _first_load(path: Path, repeat: int = 3) -> tuple[float, float]:
    """(best uncached load [s], best cached load [s])."""
    first, cached = float("inf"), float("inf")
    for _ in range(repeat):
        clear_corner_cache()
        t0 = time.perf_counter()
        load_vehicle(path)
        first = min(first, time.perf_counter() - t0)
        t0 = time.perf_counter()
        load_vehicle(path)
        cached = min(cached, time.perf_counter() - t0)
    return first, cached


def _per_call(fn, calls: int) -> float:
    """Best mean seconds per call of ``fn`` over 5 runs of ``calls`` calls."""
    return best_time(fn, repeat=5, number=calls)


def _steer_grid(path: Path, repeat: int = 3) -> dict | None:
    """Best grid build and steered evaluation times [s] (batch: per state), or None."""
    import numpy as np

    from fourdof.kinematics.steer import SteeredAxle

    best = float("inf")
    ax = None
    for _ in range(repeat):
        ax = load_vehicle(path).front.kinematics
        if not isinstance(ax, SteeredAxle):
            return None
        ax = SteeredAxle(ax.left, ax.right, ax.static_camber_rad, ax.static_toe_in_rad,
                         rack_range_m=ax.rack_range_m, rack_step_m=ax.rack_step_m)
        t0 = time.perf_counter()
        ax.prepare()
        best = min(best, time.perf_counter() - t0)
    lo, hi = ax.road_wheel_range_rad
    rng = np.random.default_rng(1)
    shape = (41 * 41, 9)
    tl, tr = rng.uniform(-0.01, 0.01, shape), rng.uniform(-0.01, 0.01, shape)
    d = rng.uniform(0.2 * lo, 0.2 * hi, shape)
    batch = _per_call(lambda: ax.evaluate_channels_at_road_wheel_angle(tl, tr, d), 2)
    return {"grid_s": best,
            "eval_s": _per_call(lambda: ax.evaluate_channels_at_rack(0.01, -0.01, 0.012), 100),
            "eval_angle_s": _per_call(
                lambda: ax.evaluate_channels_at_road_wheel_angle(0.01, -0.01, 0.1 * hi), 100),
            "batch_per_state_s": batch / tl.size}


def main() -> dict:
    cal = calibrate(refresh=True)
    print(cal.describe())
    out = {}
    for car in CARS:
        path = EXAMPLES / car / "vehicle.toml"
        if not path.exists():
            continue
        load_vehicle(path)  # imports and file caches warm
        first, cached = _first_load(path)
        out[car] = {"first_load_s": first, "first_load_units": cal.ratio(first),
                    "cached_load_s": cached, "cached_load_units": cal.ratio(cached)}
        print(f"load   {car:15s} first (linkages solved): {cal.figure(first)}; "
              f"again (corners cached): {cal.figure(cached)}")
        grid = _steer_grid(path)
        if grid is not None:
            out[car].update(steer_grid_s=grid["grid_s"], steer_grid_units=cal.ratio(grid["grid_s"]),
                            steered_eval_s=grid["eval_s"], steered_eval_units=cal.ratio(grid["eval_s"]),
                            steered_eval_angle_s=grid["eval_angle_s"],
                            steered_batch_per_state_s=grid["batch_per_state_s"])
            print(f"steer  {car:15s} front travel x rack grid (built on first use): "
                  f"{cal.figure(grid['grid_s'])}; one steered axle evaluation: "
                  f"{cal.figure(grid['eval_s'])}; at a road-wheel angle: "
                  f"{cal.figure(grid['eval_angle_s'])}; batch of 41 x 41 x 9: "
                  f"{grid['batch_per_state_s'] * 1e9:.0f} ns a state")
    return out


if __name__ == "__main__":
    main()
