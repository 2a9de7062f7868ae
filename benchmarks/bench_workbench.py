"""Benchmark of the workbench: one edit's round trip through the real server (HTTP on 127.0.0.1).

An edit of the front bar rate of examples/formula_ford_a (a new value each time, so nothing
is cached) is POSTed to ``/api/evaluate`` of a running workbench server, which validates it
with the loader and runs the balance audit of ``compare`` (two constant-radius sweeps to the
limit and the two reference points). The time is from sending the request to having the
whole JSON answer; the page then draws it (it prints its own edit-to-drawn time, and the
server's share of it, in its status line). Reported beside it: the same time as a ratio to calibration work
timed in the same process, the overhead unit (1,000 small numpy calls on 4-element arrays)
and the array unit (one pass of ``np.sin(np.arctan(x))`` over 1e6 doubles).

Run ``.venv/bin/python benchmarks/bench_workbench.py`` (or ``make bench``).
"""

from __future__ import annotations

import json
import statistics
import time
import urllib.request
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
CAR = REPO / "examples" / "formula_ford_a" / "vehicle.toml"


def _best(fn, repeat: int = 5) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def overhead_unit() -> float:
    a = np.arange(4.0)

    def work():
        for _ in range(1000):
            np.add(a, a)

    return _best(work)


def array_unit() -> float:
    x = np.linspace(-3.0, 3.0, 1_000_000)
    return _best(lambda: np.sin(np.arctan(x)))


def main() -> None:
    from fourdof.workbench.server import BackgroundServer

    test = {"mode": "constant_radius", "value": 50, "ay_g": 1.0}
    times = []
    with BackgroundServer(CAR) as url:
        def edit(rate: int) -> dict:
            body = json.dumps({"fields": {"front.bar.bench_rate_N_per_m": str(rate)},
                               "test": test}).encode()
            req = urllib.request.Request(url + "api/evaluate", data=body,
                                         headers={"Content-Type": "application/json"})
            with urllib.request.urlopen(req, timeout=120) as r:
                return json.loads(r.read())

        edit(15000)  # warm-up (assembly caches)
        for i in range(5):
            t = time.perf_counter()
            out = edit(16000 + 1000 * i)
            times.append(time.perf_counter() - t)
            assert out["ok"] and not out["cached"], out.get("message")
    ou, au = overhead_unit(), array_unit()
    best, med = min(times), statistics.median(times)
    print(f"workbench edit -> audit answer (formula_ford_a, R 50 m, 1.0 g): best {best:.2f} s, "
          f"median {med:.2f} s of {len(times)} = {best / ou:.0f} overhead units "
          f"({ou * 1e3:.2f} ms each) = {best / au:.0f} array units ({au * 1e3:.1f} ms each)")


if __name__ == "__main__":
    main()
