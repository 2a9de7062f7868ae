"""Solver benchmark: one steady-state point of each example car, Newton and fixed-point.

Each figure is a ratio to the overhead unit (``calibration.py``: 1,000 small numpy calls on
4-element arrays, timed in this process, best of several repeats) with the absolute time
beside it; the best of the repeated solves is comparable with the unit, the median is given
too (on a busy machine it is the one that moves). The vehicle's
kinematics tables and assembly are built once beforehand, as in a sweep; the point is solved
from the closed-form start. Run: ``python benchmarks/bench_solver.py``; ``main()`` returns
the figures (seconds and units).
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from calibration import calibrate

from fourdof.conventions import G0
from fourdof.solver import solve
from fourdof.vehicle.loader import load_vehicle

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
CARS = ("cart_indy", "formula_ford_a", "imsa_gts", "winston_cup", "minimal")


def _time_point(vehicle, ay_g: float, radius: float, method: str, n: int) -> dict:
    solve(vehicle, ay=ay_g * G0, radius=radius, method=method)  # build the assembly once
    times = []
    iters = 0
    for _ in range(n):
        t0 = time.perf_counter()
        res = solve(vehicle, ay=ay_g * G0, radius=radius, method=method)
        times.append(time.perf_counter() - t0)
        iters = res.convergence.iterations
    return {"median_s": statistics.median(times), "min_s": min(times), "iterations": iters}


def main() -> dict:
    cal = calibrate(refresh=True)
    print(cal.describe())
    out = {}
    for car in CARS:
        path = EXAMPLES / car / "vehicle.toml"
        if not path.exists():
            continue
        v = load_vehicle(path)
        v2 = load_vehicle(path)
        ay = 1.0 if car not in ("cart_indy",) else 2.5
        radius = 60.0 if car not in ("cart_indy", "winston_cup") else 150.0
        newton = _time_point(v, ay, radius, "newton", 200)
        fixed = _time_point(v2, ay, radius, "fixed-point", 20)
        for d in (newton, fixed):
            d["median_units"] = cal.ratio(d["median_s"])
            d["best_units"] = cal.ratio(d["min_s"])
        out[car] = {"newton": newton, "fixed_point": fixed}
        print(f"solve  {car:15s} {ay:.1f} g R {radius:.0f} m: Newton best "
              f"{cal.figure(newton['min_s'])}, median {cal.figure(newton['median_s'])} "
              f"({newton['iterations']} it); fixed-point best {cal.figure(fixed['min_s'])}, "
              f"median {cal.figure(fixed['median_s'])} ({fixed['iterations']} it)")
    return out


if __name__ == "__main__":
    main()
