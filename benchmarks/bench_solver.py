"""Solver benchmark: one steady-state point of a Magic Formula, hardpoint-kinematics car.

Target: under 2 ms median per point (Newton, from the closed-form start; the
vehicle's kinematics tables and assembly are built once, as in a sweep).
Run: ``python benchmarks/bench_solver.py``; ``main()`` returns the figures.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from fourdof.conventions import G0
from fourdof.kinematics.builders import _CORNER_CACHE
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
    return {"median_ms": 1e3 * statistics.median(times), "min_ms": 1e3 * min(times),
            "iterations": iters}


def main() -> dict:
    out = {}
    for car in CARS:
        path = EXAMPLES / car / "vehicle.toml"
        if not path.exists():
            continue
        _CORNER_CACHE.clear()  # time the first load: hardpoint linkages solved and tabulated
        t0 = time.perf_counter()
        v = load_vehicle(path)
        load_s = time.perf_counter() - t0
        v2 = load_vehicle(path)
        ay = 1.0 if car not in ("cart_indy",) else 2.5
        radius = 60.0 if car not in ("cart_indy", "winston_cup") else 150.0
        newton = _time_point(v, ay, radius, "newton", 200)
        fixed = _time_point(v2, ay, radius, "fixed-point", 20)
        out[car] = {"load_vehicle_s": load_s, "newton": newton, "fixed_point": fixed}
        print(f"solve  {car:15s} {ay:.1f} g R {radius:.0f} m: Newton median {newton['median_ms']:.2f} ms "
              f"({newton['iterations']} it), fixed-point median {fixed['median_ms']:.2f} ms "
              f"({fixed['iterations']} it); first load_vehicle {load_s * 1e3:.0f} ms")
    return out


if __name__ == "__main__":
    main()
