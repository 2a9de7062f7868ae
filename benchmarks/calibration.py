"""Calibration work timed in the benchmark's own process, so figures travel between machines.

Every benchmark figure is reported as a ratio to one of two units measured here, with the
absolute time beside it:

* the **overhead unit**: the time of 1,000 small numpy calls on 4-element arrays, best of
  several repeats. The mix is fixed and stands for a solver's hot loop: 100 each of
  ``np.add``, ``np.multiply``, ``np.sin``, ``np.sqrt``, ``np.abs`` (ufuncs), ``np.where``,
  ``np.concatenate``, ``np.matmul`` (4 x 4 by 4), ``np.searchsorted`` and ``np.sum`` (a
  reduction). It measures what code that works on a handful of numbers per call pays: the
  interpreter's and numpy's per-call overhead.
* the **array unit**: one pass of ``np.sin(np.arctan(x))`` over 10^6 doubles, best of several
  repeats. It measures arithmetic throughput on large arrays (tyre work on big batches).

The ratio removes most of the machine's speed (and much of the effect of a busy machine,
because the units are re-measured in the same process just before the figure); the absolute
time says what the user waits.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

OVERHEAD_CALLS = 1000
ARRAY_SIZE = 1_000_000


def best_time(fn: Callable[[], object], repeat: int = 5, number: int = 1) -> float:
    """Best wall time [s] of ``number`` calls of ``fn`` over ``repeat`` repeats, per call."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def _overhead_work() -> None:
    a = np.array([0.1, 0.2, 0.3, 0.4])
    b = np.array([1.5, 2.5, 3.5, 4.5])
    m = a > 0.25
    M = np.eye(4) + 0.1
    add, mul, sin, sqrt, absolute = np.add, np.multiply, np.sin, np.sqrt, np.abs
    where, concatenate, matmul, searchsorted, total = (np.where, np.concatenate, np.matmul,
                                                       np.searchsorted, np.sum)
    for _ in range(OVERHEAD_CALLS // 10):  # 10 calls per pass: 1,000 calls in all
        add(a, b)
        mul(a, b)
        sin(a)
        sqrt(b)
        absolute(a)
        where(m, a, b)
        concatenate((a, b))
        matmul(M, a)
        searchsorted(b, a)
        total(a)


def overhead_unit_s(repeat: int = 9) -> float:
    """The overhead unit [s]: 1,000 small numpy calls on 4-element arrays (best of ``repeat``)."""
    _overhead_work()  # warm-up
    return best_time(_overhead_work, repeat)


def array_unit_s(repeat: int = 5) -> float:
    """The array unit [s]: ``np.sin(np.arctan(x))`` over 10^6 doubles (best of ``repeat``)."""
    x = np.linspace(-10.0, 10.0, ARRAY_SIZE)
    np.sin(np.arctan(x))  # warm-up (allocation)
    return best_time(lambda: np.sin(np.arctan(x)), repeat)


def _fmt_time(seconds: float) -> str:
    if seconds >= 1.0:
        return f"{seconds:.2f} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds * 1e6:.2f} us"


@dataclass
class Calibration:
    """Both units [s], measured once per benchmark run (:func:`calibrate`)."""

    overhead_s: float
    array_s: float

    def ratio(self, seconds: float, unit: str = "overhead") -> float:
        """``seconds`` in units of the overhead (default) or the array unit."""
        return seconds / (self.overhead_s if unit == "overhead" else self.array_s)

    def figure(self, seconds: float, unit: str = "overhead") -> str:
        """``'12.3 overhead units (15.60 ms)'``: the ratio with the absolute time beside it."""
        r = self.ratio(seconds, unit)
        digits = 3 if r < 1 else 2 if r < 10 else 1 if r < 1000 else 0
        return f"{r:.{digits}f} {unit} units ({_fmt_time(seconds)})"

    def describe(self) -> str:
        return (f"calibration: overhead unit (1,000 numpy calls on 4-element arrays) = "
                f"{_fmt_time(self.overhead_s)}; array unit (sin(arctan(x)) over 1e6 doubles) = "
                f"{_fmt_time(self.array_s)}")


_CAL: Calibration | None = None


def calibrate(refresh: bool = False) -> Calibration:
    """The process's calibration (measured on first use, or again with ``refresh``)."""
    global _CAL
    if _CAL is None or refresh:
        _CAL = Calibration(overhead_unit_s(), array_unit_s())
    return _CAL


if __name__ == "__main__":
    print(calibrate().describe())
