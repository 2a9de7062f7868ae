"""Engine benchmark (issue 9 "Speed"): figures as ratios to calibration work timed here.

Overhead unit: 1,000 small numpy calls on 4-element arrays, timed in this process (the
median of several runs). Each figure is printed as the ratio and the absolute time.

* one operating point, Newton, from the start estimate (assembly built once, as in a
  sweep): formula_ford_a 1 g, cart_indy 2.5 g, imsa_gts 1 g, winston_cup 1 g at R 50 m
  (targets <= 1.0 unit, winston_cup <= 1.2);
* the constant-radius sweep to the limit, formula_ford_a at R 50 m (target <= 100 units);
* batched setups: 1,000 setups of formula_ford_a (front spring, front bar, front pressure
  varied) at one point, setup-points per unit (target >= 20).

Run: ``python benchmarks/bench_engine.py`` (``make bench`` runs it too).
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np

import fourdof
from fourdof.analyses.sweep import sweep
from fourdof.conventions import G0

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
POINTS = (("formula_ford_a", 1.0), ("cart_indy", 2.5), ("imsa_gts", 1.0), ("winston_cup", 1.0))


def overhead_unit_s(repeats: int = 7) -> float:
    """Seconds for 1,000 small numpy calls on 4-element arrays (median of ``repeats``).

    The calls are the kinds the solver makes, a quarter each: an arithmetic operator, a
    ufunc, a reduction and a two-argument ufunc.
    """
    a = np.arange(4.0)
    b = np.ones(4)
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(250):
            a + b
            np.sin(a)
            np.sum(a)
            np.maximum(a, b)
        runs.append(time.perf_counter() - t0)
    return statistics.median(runs)


def _median_time(fn, n: int) -> float:
    """Median seconds of ``n`` calls of ``fn`` (after one warm-up call)."""
    fn()
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main() -> dict:
    unit = overhead_unit_s()
    print(f"overhead unit (1,000 numpy calls on 4 elements): {unit * 1e3:.3f} ms")
    out = {"unit_s": unit}
    for car, g in POINTS:
        v = fourdof.load_vehicle(EXAMPLES / car / "vehicle.toml")
        t = _median_time(lambda v=v, g=g: fourdof.solve(v, ay=g * G0, radius=50.0), 30)
        it = fourdof.solve(v, ay=g * G0, radius=50.0).convergence.iterations
        out[f"point_{car}"] = t / unit
        print(f"one point {car:15s} {g:.1f} g: {t / unit:6.2f} units ({t * 1e3:.2f} ms, "
              f"{it} Newton iterations)")
    v = fourdof.load_vehicle(EXAMPLES / "formula_ford_a" / "vehicle.toml")
    t0 = time.perf_counter()
    sw = sweep(v, radius_m=50.0)
    t = time.perf_counter() - t0
    out["sweep_formula_ford_a"] = t / unit
    print(f"sweep to the limit, formula_ford_a R 50 m ({sw.solves} solves): {t / unit:6.1f} "
          f"units ({t:.3f} s)")
    n = 1000
    rng = np.random.default_rng(1)
    ov = {"front.spring.rate_N_per_m": rng.uniform(25e3, 50e3, n),
          "front.bar.bench_rate_N_per_m": rng.uniform(5e3, 25e3, n),
          "front.tire_pressure_kPa": rng.uniform(130, 170, n)}
    t0 = time.perf_counter()
    res = fourdof.solve_setups(v, ov, ay=1.0 * G0, radius=50.0)
    t = time.perf_counter() - t0
    out["setups_per_unit"] = n / (t / unit)
    print(f"batched setups, {n} x 1 point of formula_ford_a: {n / (t / unit):6.2f} setup-points "
          f"per unit ({t:.2f} s, {int(res.converged.sum())} converged)")
    return out


if __name__ == "__main__":
    main()
