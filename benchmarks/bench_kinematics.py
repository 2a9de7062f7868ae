"""Kinematics benchmark: the first load of each hardpoint car (linkages solved and tabulated).

The corner cache is emptied before every timed load, so each figure includes solving every
hardpoint linkage over its travel range (and, for steered corners, the travel x rack grid).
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
    return out


if __name__ == "__main__":
    main()
