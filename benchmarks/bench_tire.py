"""Tyre benchmark: MF 6.1 lateral force over 10^6 points, a scalar call, four corners.

The array figures are ratios to the array unit (``np.sin(np.arctan(x))`` over 10^6 doubles),
the scalar call a ratio to the overhead unit (1,000 small numpy calls), both timed in this
process by ``calibration.py``, with the absolute time beside them.
Run: ``.venv/bin/python benchmarks/bench_tire.py``; ``main()`` returns the figures.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from calibration import best_time, calibrate

from fourdof.tire import MagicFormula

TIR = Path(__file__).resolve().parents[1] / "examples" / "tires" / "gt_slick.tir"


def main() -> dict:
    cal = calibrate(refresh=True)
    print(cal.describe())
    tire = MagicFormula.from_tir(TIR)
    n = 1_000_000
    rng = np.random.default_rng(0)
    a = rng.uniform(-0.25, 0.25, n)
    g = rng.uniform(-0.08, 0.08, n)
    fz = rng.uniform(0.25, 2.0, n) * tire.nominal_load_N
    k = rng.uniform(-0.1, 0.1, n)
    t_arr = best_time(lambda: tire.lateral_force(a, g, fz), 5)
    t_comb = best_time(lambda: tire.lateral_force(a, g, fz, longitudinal_slip=k), 5)
    m = 2000
    t_sc = best_time(lambda: tire.lateral_force(0.05, 0.01, 3500.0), 5, m)
    t_sck = best_time(lambda: tire.lateral_force(0.05, 0.01, 3500.0, longitudinal_slip=0.05),
                      5, m)
    corners = tire.lateral_force_corners([None] * 4)
    c4 = [np.array([[0.05, 0.04, 0.03, 0.02]]), np.full((1, 4), 0.01), np.full((1, 4), 3500.0)]
    idx, sign, out = np.arange(4), np.array([1.0, -1.0, 1.0, -1.0]), np.empty((1, 4))
    t_c4 = best_time(lambda: corners(idx, sign, *c4, out), 5, m)
    res = {"fy_array_s": t_arr, "fy_array_units": cal.ratio(t_arr, "array"),
           "fy_combined_array_s": t_comb, "fy_combined_array_units": cal.ratio(t_comb, "array"),
           "fy_scalar_s": t_sc, "fy_scalar_units": cal.ratio(t_sc),
           "fy_combined_scalar_s": t_sck, "fy_combined_scalar_units": cal.ratio(t_sck),
           "fy_four_corners_s": t_c4, "fy_four_corners_units": cal.ratio(t_c4)}
    print(f"tyre: MF 6.1 Fy over a 1e6-element array: {cal.figure(t_arr, 'array')}; "
          f"with kappa: {cal.figure(t_comb, 'array')}")
    print(f"tyre: MF 6.1 Fy scalar call: {cal.figure(t_sc)}; with kappa: {cal.figure(t_sck)}")
    print(f"tyre: MF 6.1 Fy of four corners in one compiled call (the solver's): "
          f"{cal.figure(t_c4)}")
    return res


if __name__ == "__main__":
    main()
