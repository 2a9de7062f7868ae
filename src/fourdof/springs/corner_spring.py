"""The corner springs of an axle as an elastic element: through the kinematics' linkage.

Each corner's coil (or torsion-bar) spring is compressed by the linkage: the kinematics
block gives its travel ``x_s`` and installation ratio (``CH.spring_travel``,
``CH.spring_ir``), or, where the axle's sides are coupled (a solid axle's spring base), the
2x2 Jacobian ``J_ij = dx_i/ds_j``. Per spring and per wheel (SI; Milliken & Milliken, *Race
Car Vehicle Dynamics*, 1995, ch. 16 on wheel rates):

* spring force        ``F_s = F_0 + k_s x_s``  (``spring_force_N``; ``F_0`` the preload that
  carries the static sprung corner load, not an input)
* wheel force         ``Q_j = Σ_i F_s,i J_ij`` by virtual work (``F_s IR`` on an
  independent corner), reported as the change from static ``Q - Q_static``
* static rates        wheel rate ``k_s IR^2``; heave ``Σ_i k_i (J 1)_i^2``; roll
  ``Σ_i k_i (J y)_i^2`` with y the contact patches' lateral positions

The compiled row loop ``fourdof.springs.kernels.elastic_rows`` (the solver's fast path)
inlines ``spring_force_N`` from here; ``CornerSprings.wheel_forces`` is the same equation
on arrays, checked against the loop on every example car.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numba import njit

from ..kinematics.base import CH
from ..per_setup import number_or_per_setup as _number
from ..per_setup import side_by_side
from ..vehicle.model import Spring
from ..vehicle.tables import installation_ratio, side_tables
from .elements import LinkageElement, LinkageTable, matvec, register, square_jacobian, virtual_work


@njit(cache=True, nogil=True, inline="always")
def spring_force_N(preload_N, rate_N_per_m, spring_travel_m):  # pragma: no cover - compiled
    """Coil-spring force [N]: ``F_s = F_0 + k_s x_s`` (preload at static plus rate times the
    spring's compression from static)."""
    return preload_N + rate_N_per_m * spring_travel_m


@register
@dataclass(frozen=True)
class CornerSprings(LinkageElement):
    """An axle's two corner springs (left, right), acting through the linkage.

    rate_N_per_m : (left, right) spring rates at the springs [N/m] (or one pair per setup)
    preload_N : (left, right) spring forces at static [N]
    static_generalised_N : (left, right) generalised wheel forces at static [N]
    """

    rate_N_per_m: Any
    preload_N: Any
    static_generalised_N: Any

    key = "spring"
    label = "corner springs"
    bounds: ClassVar[dict[str, tuple[float, float, str]]] = {
        "rate_N_per_m": (1e3, 1e7, "a spring rate (1 to 10 000 N/mm)"),
        "installation_ratio": (0.05, 5.0, "installation ratio, element travel per wheel travel"),
        "motion_ratio_wheel_per_spring": (0.2, 20.0,
                                          "motion ratio, wheel travel per element travel"),
    }

    @classmethod
    def read_table(cls, axle_section, *, ir_required: bool) -> LinkageTable:
        """``[<axle>.spring]`` (both sides) or ``.left`` + ``.right`` (required): each side's
        rate and installation ratio (or motion ratio, wheel per spring: IR = 1/MR; required
        where the kinematics type does not give it). No preload: it is whatever carries the
        static corner load."""
        sides = side_tables(axle_section, "spring", required=True)
        assert sides is not None
        springs, ratios = [], []
        for sec in sides:
            if sec.has("preload_N"):
                raise sec.error("preload_N", "the spring preload is not an input: wheel travel "
                                "is measured from static ride and the preload is whatever "
                                "carries the static corner load")
            rate = sec.number("rate_N_per_m", positive=True)
            ratios.append(installation_ratio(sec, "motion_ratio_wheel_per_spring",
                                             required=ir_required))
            sec.finish()
            springs.append(Spring(rate_N_per_m=rate))
        return LinkageTable(
            axle={"springs": (springs[0], springs[1])},
            context={"spring_installation_ratio": (ratios[0], ratios[1])},
            ratio_from_kinematics=("spring installation ratio"
                                   if any(r is None for r in ratios) else None))

    @classmethod
    def from_axle(cls, axle, preload_N=None, static_generalised_N=None) -> CornerSprings:
        """The axle's springs with their static preloads and generalised forces [N] (None:
        not known; the static rates do not need them)."""
        return cls(rate_N_per_m=side_by_side(axle.springs[0].rate_N_per_m,
                                             axle.springs[1].rate_N_per_m),
                   preload_N=None if preload_N is None else np.asarray(preload_N, float),
                   static_generalised_N=(None if static_generalised_N is None
                                         else np.asarray(static_generalised_N, float)))

    def wheel_forces(self, travel_left_m, travel_right_m, channels=None):
        v = np.asarray(channels.values, float)
        f = spring_force_N(self.preload_N, self.rate_N_per_m, v[..., CH.spring_travel])
        q = virtual_work(f, v[..., CH.spring_ir], channels.spring_jacobian)
        q = q - self.static_generalised_N
        return q[..., 0], q[..., 1]

    def heave_rate_N_per_m(self, static=None):
        # 1^T J^T diag(k) J 1 = sum_i k_i (J 1)_i^2 (both wheels up together)
        return _number(np.sum(self.rate_N_per_m * _jacobian(static).sum(axis=-1) ** 2,
                              axis=-1))

    def roll_stiffness_N_m_per_rad(self, track_m, static=None):
        # y^T J^T diag(k) J y = sum_i k_i (J y)_i^2
        v = np.asarray(static.values, float)
        y = v[..., CH.cp_y]
        u = (v[..., CH.spring_ir] * y if static.spring_jacobian is None
             else matvec(static.spring_jacobian, y))
        return _number(np.sum(self.rate_N_per_m * u**2, axis=-1))

    def summary(self) -> dict:
        return {"rate_N_per_m": np.asarray(self.rate_N_per_m, float).tolist()}

    summary_order = 10
    check_rows = (("spring preload [N]", "spring_preload_N", 1.0, ".0f"),
                  ("spring rate [N/mm]", "spring_rate_N_per_m", 1e-3, ".2f"),
                  ("spring installation ratio [-]", "spring_installation_ratio", 1.0, ".3f"),
                  ("wheel rate [N/mm]", "wheel_rate_N_per_m", 1e-3, ".2f"))
    report_rows = (("spring rate [N/mm]", "spring_rate_N_per_m", 1e-3, ".1f"),
                   ("installation ratio", "spring_installation_ratio", 1.0, ".3f"),
                   ("wheel rate [N/mm]", "wheel_rate_N_per_m", 1e-3, ".2f"))

    @classmethod
    def corner_record(cls, axle, side, rates, preload_N):
        return {"spring_rate_N_per_m": axle.springs[side].rate_N_per_m,
                "spring_installation_ratio": rates["spring_installation_ratio"][side],
                "spring_preload_N": float(preload_N[side]),
                "wheel_rate_N_per_m": rates["wheel_rate_N_per_m"][side]}


def _jacobian(static) -> np.ndarray:
    """The static spring Jacobian (2, 2) of the channels ``static`` (diagonal IRs if none);
    (..., 2, 2) where the installation ratios are one per setup."""
    if static.spring_jacobian is not None:
        return square_jacobian(static.spring_jacobian)
    ir = np.asarray(static.values, float)[..., CH.spring_ir]
    return np.diag(ir.reshape(2)) if ir.size == 2 else ir[..., None] * np.eye(2)
