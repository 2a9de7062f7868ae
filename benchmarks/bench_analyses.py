"""Benchmark of the analyses: a ~30-point constant-radius sweep to the limit and a 41 x 41 YMD.

Targets: sweep < 0.5 s, YMD < 3 s. Run ``.venv/bin/python benchmarks/bench_analyses.py``;
prints the best of a few repeats (the car is loaded, and its assembly built, once beforehand).
"""

from __future__ import annotations

import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CARS = ("formula_ford_a", "minimal")


def _best(fn, repeat: int = 3) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main() -> None:
    from fourdof.analyses import sweep
    from fourdof.analyses.ymd import ymd
    from fourdof.vehicle.loader import load_vehicle

    for name in CARS:
        path = REPO / "examples" / name / "vehicle.toml"
        if not path.exists():
            continue
        t = time.perf_counter()
        v = load_vehicle(path)
        t_load = time.perf_counter() - t
        first = sweep(v, radius_m=50.0)  # warm-up: builds the assembly
        # the step that gives ~30 points to the limit (never above 0.5 m/s^2)
        step = min(0.5, first.limit["lateral_acceleration_m_s2"] / 30.0)
        t_sw, sw = _best(lambda v=v, step=step: sweep(v, radius_m=50.0, step_m_s2=step))
        t_ymd, d = _best(lambda v=v: ymd(v, 40.0, n=41), repeat=2)
        print(f"{name}: load {t_load:.2f} s")
        print(f"  constant-radius sweep (R 50 m) to the limit: {len(sw.points)} points, "
              f"{sw.solves} solves, limit {sw.limit['lateral_acceleration_g']:.3f} g "
              f"({sw.limit['cause']}): {t_sw:.3f} s (target < 0.5 s)")
        print(f"  41 x 41 yaw moment diagram at 40 m/s: {d.converged.sum()} converged, "
              f"{d.n_failed} failed (flagged): {t_ymd:.3f} s (target < 3 s)")


if __name__ == "__main__":
    main()
