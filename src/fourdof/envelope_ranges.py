"""The g-g and g-g-V envelope's settings and argument checks, without the engine.

``fourdof.analyses.envelope`` checks its arguments with the functions here, and the
``fourdof gg`` / ``fourdof ggv`` commands check theirs with the same functions before they
import the engine (so a bad argument is refused as fast as ``--help``; ``fourdof.cli``).
Units: m/s, m/s^2, g and deg as the names say.
"""

from __future__ import annotations

import itertools
import math
import re

from .errors import InputError
from .sweep_ranges import HELD_RANGE

#: directions of a g-g envelope by default (5 deg apart)
DEFAULT_DIRECTIONS = 72
#: how many directions an envelope may have (4: the two axes' four ends; 360: 1 deg apart)
DIRECTIONS_RANGE = (4, 360)
#: the speed range of an envelope [m/s]: the constant-speed test's
SPEED_RANGE_M_S = HELD_RANGE["constant_speed"]
#: most speeds of one g-g-V envelope
MAX_SPEEDS = 100

_NUM = r"(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def check_directions(n, *, name: str = "--directions", quadrants: bool = False,
                     mirror: bool = False) -> None:
    """Refuse a count of directions that is not a whole number in :data:`DIRECTIONS_RANGE`;
    with ``quadrants`` (the g-g-V table needs θ = 0, 90, 180 and -90 deg) one that is not a
    multiple of 4; with ``mirror`` (the left half mirrors the right) one that is odd."""
    lo, hi = DIRECTIONS_RANGE
    if isinstance(n, bool) or not isinstance(n, int) or not lo <= n <= hi:
        raise InputError(f"{name}: found {n}, expected a whole number of directions from {lo} "
                         f"to {hi}")
    if quadrants and n % 4:
        raise InputError(f"{name}: found {n}, expected a multiple of 4 (the g-g-V table reads "
                         "the directions 0, 90, 180 and -90 deg)")
    if mirror and n % 2:
        raise InputError(f"{name}: found {n}, expected an even number of directions with "
                         "--mirror (each direction's mirror image must be one of them)")


def check_speed(v, name: str = "--speed") -> None:
    """Refuse a speed [m/s] that is not finite and within :data:`SPEED_RANGE_M_S`."""
    lo, hi = SPEED_RANGE_M_S
    if isinstance(v, bool) or not isinstance(v, int | float) or not (
            math.isfinite(v) and lo <= v <= hi):
        raise InputError(f"{name}: found {v}, expected a speed from {lo:g} to {hi:g} m/s")


def parse_speeds(text, name: str = "--speeds") -> list[float]:
    """The speeds [m/s] of a g-g-V envelope: ``"10:90:5"`` (first:last:step, the last one
    included when the steps reach it) or ``"20,40,60"``; ascending, distinct, each within
    :data:`SPEED_RANGE_M_S`, at most :data:`MAX_SPEEDS` of them."""
    if isinstance(text, list | tuple):
        speeds = [float(v) for v in text]
    else:
        t = str(text).replace(" ", "")
        m = re.fullmatch(rf"({_NUM}):({_NUM}):({_NUM})", t)
        if m:
            a, b, step = (float(g) for g in m.groups())
            if not (step > 0 and b >= a and math.isfinite(b)):
                raise InputError(f"{name} '{text}': expected FIRST:LAST:STEP with FIRST <= LAST "
                                 "and a positive STEP [m/s], e.g. 10:90:5")
            n = math.floor((b - a) / step + 1e-9) + 1
            if n > MAX_SPEEDS:
                raise InputError(f"{name} '{text}': {n} speeds, expected at most {MAX_SPEEDS}")
            speeds = [a + k * step for k in range(n)]
        elif re.fullmatch(rf"{_NUM}(?:,{_NUM})*", t):
            speeds = [float(p) for p in t.split(",")]
        else:
            raise InputError(f"{name} '{text}': expected FIRST:LAST:STEP (e.g. 10:90:5) or a "
                             "comma-separated list of speeds in m/s (e.g. 20,40,60)")
    if not speeds or len(speeds) > MAX_SPEEDS:
        raise InputError(f"{name}: {len(speeds)} speeds, expected 1 to {MAX_SPEEDS}")
    for v in speeds:
        check_speed(v, name)
    if any(b <= a for a, b in itertools.pairwise(speeds)):
        raise InputError(f"{name} '{text}': expected distinct speeds in ascending order")
    return speeds
