"""The bump stops of an axle as an elastic element: on each wheel's own travel.

A bump stop of rate ``k`` at the wheel touches after a wheel-travel gap ``g`` (bump +):

* force at the wheel  ``F = k softplus(s - g) - F_static`` (``bump_stop_force_N``), the
  hinge ``max(0, s - g)`` smoothed over ``eps`` = 0.5 mm so Newton's Jacobian stays
  continuous (``softplus(u) = eps log(1 + exp(u / eps))``), its tiny value at static
  ``F_static = k softplus(-g)`` removed so that static stays static
* static rates: none counted (a stop touches beyond static, ``g >= 0``)

The compiled row loop ``fourdof.springs.kernels.elastic_rows`` inlines ``bump_stop_force_N``
from here; ``BumpStops.wheel_forces`` is the same equation on arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numba import njit, types

from ..per_setup import side_by_side
from ..vehicle.model import BumpStop
from ..vehicle.reuse import section_once
from ..vehicle.tables import side_tables
from .elements import LinkageElement, LinkageTable, register

SMOOTHING_M = 5e-4
"""The hinge's smoothing ``eps`` [m] (``fourdof.springs.BUMP_STOP_SMOOTHING_M``)."""

_LOG2 = math.log(2.0)


@njit(cache=True, nogil=True, inline="always")
def softplus(x, eps):  # pragma: no cover - compiled
    """``eps * log(1 + exp(x / eps))`` [m]: a hinge at 0 smoothed over ``eps`` (numpy's
    ``logaddexp(0, x / eps)``, its branches as numpy takes them)."""
    y = x / eps
    if y == 0.0:
        lae = y + _LOG2
    else:
        tmp = 0.0 - y
        if tmp > 0.0:
            lae = 0.0 + math.log1p(math.exp(-tmp))
        elif tmp <= 0.0:
            lae = y + math.log1p(math.exp(tmp))
        else:
            lae = tmp  # nan
    return eps * lae


@njit(cache=True, nogil=True, inline="always")
def bump_stop_force_N(rate_N_per_m, wheel_travel_m, gap_m, static_force_N,
                      eps_m):  # pragma: no cover - compiled
    """Bump-stop force change from static at the wheel [N]: ``k softplus(s - g) - F_static``
    (the hinge at the gap ``g`` smoothed over ``eps``; its value at static removed)."""
    return rate_N_per_m * softplus(wheel_travel_m - gap_m, eps_m) - static_force_N


_force = np.vectorize(bump_stop_force_N, otypes=[float])


@register
@dataclass(frozen=True)
class BumpStops(LinkageElement):
    """An axle's bump stops (left, right), in wheel travel (rate 0 where a side has none).

    rate_N_per_m : (left, right) rates at the wheel once touched [N/m]
    gap_m : (left, right) wheel travel from static before touching [m]
    static_force_N : (left, right) the smoothed hinge's force at static [N]
    """

    rate_N_per_m: Any
    gap_m: Any
    static_force_N: Any

    key = "bump_stop"
    label = "bump stops"
    bounds: ClassVar[dict[str, tuple[float, float, str]]] = {
        "gap_m": (0.0, 0.5, "a bump-stop gap in wheel travel"),
        "rate_N_per_m": (0.0, 1e8, "a bump-stop rate at the wheel"),
    }

    @classmethod
    def read_table(cls, axle_section, *, ir_required: bool) -> LinkageTable:
        """``[<axle>.bump_stop]`` (both sides) or ``.left`` + ``.right`` (optional): each
        side's gap and rate at the wheel (no ratio: a stop acts on the wheel's own travel)."""
        sec = axle_section

        def bump_stops() -> tuple[BumpStop | None, BumpStop | None]:
            stops = side_tables(sec, "bump_stop", required=False)
            return (None, None) if stops is None else (_read_stop(stops[0]),
                                                      _read_stop(stops[1]))

        return LinkageTable(axle={"bump_stops": section_once(
            sec.data.get("bump_stop"), ("bump_stop", sec.file, sec.path), bump_stops)})

    @classmethod
    def from_axle(cls, axle, preload_N=None, static_generalised_N=None):
        """The axle's stops, or None where no corner has one."""
        stops = axle.bump_stops
        if not any(st is not None and np.any(st.rate_N_per_m > 0) for st in stops):
            return None
        k = side_by_side(*(st.rate_N_per_m if st is not None else 0.0 for st in stops))
        g = side_by_side(*(st.gap_m if st is not None else 0.0 for st in stops))
        return cls(rate_N_per_m=k, gap_m=g,
                   static_force_N=k * softplus_array(-g, SMOOTHING_M))

    def wheel_forces(self, travel_left_m, travel_right_m, channels=None):
        s = np.stack(np.broadcast_arrays(np.asarray(travel_left_m, float),
                                         np.asarray(travel_right_m, float)), -1)
        k, g, f0 = np.broadcast_arrays(self.rate_N_per_m, self.gap_m, self.static_force_N)
        q = np.where(k != 0.0, _force(k, s, g, f0, SMOOTHING_M), 0.0)
        return q[..., 0], q[..., 1]

    def heave_rate_N_per_m(self, static=None):
        return 0.0

    def roll_stiffness_N_m_per_rad(self, track_m, static=None):
        return 0.0

    def summary(self) -> dict:
        return {"rate_N_per_m": np.asarray(self.rate_N_per_m, float).tolist(),
                "gap_m": np.asarray(self.gap_m, float).tolist()}

    summary_order = 30
    corner_record_last = True

    @classmethod
    def corner_record(cls, axle, side, rates, preload_N):
        stop = axle.bump_stops[side]
        return {"bump_stop": None if stop is None else {"gap_m": stop.gap_m,
                                                        "rate_N_per_m": stop.rate_N_per_m}}

    @staticmethod
    def check_corner_lines(corner, record):
        st = record["bump_stop"]
        if st is None:
            return []
        return [f"  bump stop {corner}: gap {st['gap_m'] * 1000:.1f} mm, "
                f"rate {st['rate_N_per_m'] / 1000:.1f} N/mm (at the wheel)"]


def _read_stop(sec) -> BumpStop:
    """One side's stop from its table: gap [m] and rate at the wheel [N/m]."""
    gap = sec.number("gap_m", min=0.0)
    rate = sec.number("rate_N_per_m", min=0.0)
    sec.finish()
    return BumpStop(gap_m=gap, rate_N_per_m=rate)


@njit(types.void(types.float64[::1], types.float64, types.float64[::1]), cache=True,
      nogil=True, error_model="numpy")
def softplus_rows(x, eps, out):  # pragma: no cover - compiled
    """out[i] = ``softplus(x[i], eps)``."""
    for i in range(x.shape[0]):
        out[i] = softplus(x[i], eps)


def softplus_array(x, eps):
    """``softplus`` on an array of any shape (a number stays a number), through
    ``softplus_rows``."""
    x = np.asarray(x, float)
    out = np.empty(x.shape)
    softplus_rows(np.ascontiguousarray(x).reshape(-1), float(eps), out.reshape(-1))
    return out if out.ndim else float(out)
