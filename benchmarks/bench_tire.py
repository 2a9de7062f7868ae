"""Tyre benchmark: MF 6.1 lateral force over 10^6 points and a scalar call.

Targets: >= 5 million evaluations/s on one core (array) and < 20 us per scalar call.
Run: ``PYTHONPATH=src python benchmarks/bench_tire.py``; ``main()`` returns the figures.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from fourdof.tire import MagicFormula

TIR = Path(__file__).resolve().parents[1] / "examples" / "tires" / "gt_slick.tir"


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> dict:
    tire = MagicFormula.from_tir(TIR)
    n = 1_000_000
    rng = np.random.default_rng(0)
    a = rng.uniform(-0.25, 0.25, n)
    g = rng.uniform(-0.08, 0.08, n)
    fz = rng.uniform(0.25, 2.0, n) * tire.nominal_load_N
    k = rng.uniform(-0.1, 0.1, n)
    t_arr = _best(lambda: tire.lateral_force(a, g, fz), 5)
    t_comb = _best(lambda: tire.lateral_force(a, g, fz, longitudinal_slip=k), 5)
    m = 20000
    t_sc = _best(lambda: [tire.lateral_force(0.05, 0.01, 3500.0) for _ in range(m)], 5) / m
    t_sck = _best(lambda: [tire.lateral_force(0.05, 0.01, 3500.0, longitudinal_slip=0.05)
                           for _ in range(m)], 5) / m
    res = {
        "mf61_fy_array_evals_per_s": n / t_arr,
        "mf61_fy_combined_array_evals_per_s": n / t_comb,
        "mf61_fy_scalar_us": t_sc * 1e6,
        "mf61_fy_combined_scalar_us": t_sck * 1e6,
    }
    print(f"tyre: MF 6.1 Fy, 1e6-element array: {res['mf61_fy_array_evals_per_s'] / 1e6:.1f} M "
          f"evals/s (target >= 5); with kappa: "
          f"{res['mf61_fy_combined_array_evals_per_s'] / 1e6:.1f} M evals/s")
    print(f"tyre: MF 6.1 Fy scalar call: {res['mf61_fy_scalar_us']:.2f} us (target < 20); "
          f"with kappa: {res['mf61_fy_combined_scalar_us']:.2f} us")
    return res


if __name__ == "__main__":
    main()
