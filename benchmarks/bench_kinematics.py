"""Kinematics benchmark: the first load of each hardpoint car (linkages solved and tabulated).

The corner cache is emptied before every timed load, so each figure includes solving every
hardpoint linkage over its travel range. The steer grid of a steered hardpoint axle (travel x
rack, built on first use, not at load) is timed separately, with one steered evaluation.
Figures are ratios to the overhead unit (``calibration.py``, timed in this process) with the
absolute time beside them; best of a few repeats. Run: ``.venv/bin/python
benchmarks/bench_kinematics.py``; ``main()`` returns the figures.
"""

from __future__ import annotations

import time
from pathlib import Path

from calibration import calibrate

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


def _steer_grid(path: Path, repeat: int = 3) -> tuple[float, float] | None:
    """(best grid build [s], best steered channel evaluation at one point [s]) or None."""
    from fourdof.kinematics.steer import SteeredAxle

    best, ev = float("inf"), float("inf")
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
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(100):
            ax.evaluate_channels_at_rack(0.01, -0.01, 0.012)
        ev = min(ev, (time.perf_counter() - t0) / 100)
    return best, ev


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
            out[car].update(steer_grid_s=grid[0], steer_grid_units=cal.ratio(grid[0]),
                            steered_eval_s=grid[1], steered_eval_units=cal.ratio(grid[1]))
            print(f"steer  {car:15s} front travel x rack grid (built on first use): "
                  f"{cal.figure(grid[0])}; one steered axle evaluation: {cal.figure(grid[1])}")
    return out


if __name__ == "__main__":
    main()
