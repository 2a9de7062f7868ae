"""The anti-roll bar of an axle as an elastic element: through the kinematics' linkage.

A bar of bench rate ``k_b`` (force per displacement at one arm end, the other held) twists
with the difference of its two arm ends' travel ``x_L - x_R`` (``CH.bar_travel``), which
the linkage gives with its ratio (``CH.bar_ir``) or, on a coupled axle, the 2x2 Jacobian
``Jb_ij = dx_i/ds_j`` (SI; Milliken & Milliken, *Race Car Vehicle Dynamics*, 1995, ch. 16):

* arm force     ``F_b = k_b (x_L - x_R)`` at the left arm end, ``-F_b`` at the right
  (``bar_arm_force_N``)
* wheel force   ``Q_j = F_b (Jb_Lj - Jb_Rj)`` by virtual work (``±F_b IR`` on independent
  corners); nothing in heave, and no force at static (the bar is untwisted at static ride)
* static roll   ``k_b ((Jb y)_L - (Jb y)_R)^2`` (``k_b r^2 t^2`` for equal ratios r on
  track t)

The compiled row loop ``fourdof.springs.kernels.elastic_rows`` inlines ``bar_arm_force_N``
from here; ``AntiRollBarElement.wheel_forces`` is the same equation on arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numba import njit

from ..kinematics.base import CH
from ..per_setup import number_or_per_setup as _number
from ..units import unit_of_key
from ..vehicle.model import AntiRollBar
from ..vehicle.tables import installation_ratio
from .elements import LinkageElement, LinkageTable, matvec, register

_LR = np.array([1.0, -1.0])
_DEG = math.pi / 180.0
STEEL_SHEAR_MODULUS_PA = 79.3e9
"""Default anti-roll bar shear modulus G [Pa] (steel)."""


@njit(cache=True, nogil=True, inline="always")
def bar_arm_force_N(bench_rate_N_per_m, arm_travel_left_m,
                    arm_travel_right_m):  # pragma: no cover - compiled
    """Anti-roll-bar force at the left arm end [N]: ``F_b = k_b (x_L - x_R)`` (the right arm
    end carries ``-F_b``); nothing in heave."""
    return bench_rate_N_per_m * (arm_travel_left_m - arm_travel_right_m)


@register
@dataclass(frozen=True)
class AntiRollBarElement(LinkageElement):
    """An axle's anti-roll bar, acting through the linkage.

    bench_rate_N_per_m : bench rate at the arm end [N/m] (a number, or (N, 1) per setup)
    """

    bench_rate_N_per_m: Any

    key = "bar"
    label = "anti-roll bar"
    setup_group = "bars"
    bounds: ClassVar[dict[str, tuple[float, float, str]]] = {
        "bench_rate_N_per_m": (0.0, 1e7, "a bar's rate at its arm end"),
        "torsional_rate_N_m_per_deg": (0.0, 1e5 / _DEG, "a bar's torsional rate"),
        "torsional_rate_N_m_per_rad": (0.0, 1e5 / _DEG, "a bar's torsional rate"),
        "arm_length_m": (0.02, 2.0, "a bar's lever arm"),
        "diameter_m": (0.003, 0.2, "a bar's diameter"),
        "inner_diameter_m": (0.0, 0.2, "a tube bar's bore"),
        "active_length_m": (0.05, 3.0, "a bar's twisting length"),
        "shear_modulus_GPa": (1e9, 500e9, "a shear modulus (steel 79 GPa)"),
        "installation_ratio": (0.05, 5.0, "installation ratio, element travel per wheel travel"),
        "motion_ratio_wheel_per_arm": (0.2, 20.0, "motion ratio, wheel travel per element travel"),
    }

    @classmethod
    def read_table(cls, axle_section, *, ir_required: bool) -> LinkageTable:
        """``[<axle>.bar]`` (optional): its rate (``_read_bar``) and installation ratio (or
        motion ratio, wheel per arm; required where the kinematics type does not give it)."""
        sec = axle_section.section("bar", None)
        if sec is None:
            return LinkageTable(axle={"bar": None},
                                context={"bar_installation_ratio": None, "has_bar": False})
        bar, ratio = _read_bar(sec, ir_required=ir_required)
        return LinkageTable(axle={"bar": bar},
                            context={"bar_installation_ratio": ratio, "has_bar": True},
                            ratio_from_kinematics=("bar installation ratio" if ratio is None
                                                   else None))

    @classmethod
    def from_axle(cls, axle, preload_N=None, static_generalised_N=None):
        """The axle's bar, or None where it has none."""
        return None if axle.bar is None else cls(axle.bar.bench_rate_N_per_m)

    def wheel_forces(self, travel_left_m, travel_right_m, channels=None):
        v = np.asarray(channels.values, float)
        fb = bar_arm_force_N(np.asarray(self.bench_rate_N_per_m, float)[..., None],
                             v[..., 0:1, CH.bar_travel], v[..., 1:2, CH.bar_travel])
        # the arm ends carry (+F_b, -F_b): Q_j = F_b (Jb_Lj - Jb_Rj)
        if channels.bar_jacobian is None:
            q = fb * (v[..., CH.bar_ir] * _LR)
        else:
            jb = np.asarray(channels.bar_jacobian, float)
            jb = jb.reshape(jb.shape[:-1] + (2, 2)) if jb.shape[-1] == 4 else jb
            q = fb * (jb[..., 0, :] - jb[..., 1, :])
        return q[..., 0], q[..., 1]

    def heave_rate_N_per_m(self, static=None):
        return 0.0  # the arm ends move together in heave

    def roll_stiffness_N_m_per_rad(self, track_m, static=None):
        v = np.asarray(static.values, float)
        y = v[..., CH.cp_y]
        ub = (v[..., CH.bar_ir] * y if static.bar_jacobian is None
              else matvec(static.bar_jacobian, y))
        return _number(self.bench_rate_N_per_m * (ub[..., 0] - ub[..., 1]) ** 2)

    def summary(self) -> dict:
        return {"bench_rate_N_per_m": float(np.asarray(self.bench_rate_N_per_m).reshape(-1)[0])}

    summary_order = 20
    check_rows = (("bar installation ratio [-]", "bar_installation_ratio", 1.0, ".3f"),
                  ("bar wheel rate, roll only [N/mm]", "bar_wheel_rate_N_per_m", 1e-3, ".2f"))
    report_rows = (("bar wheel rate, roll only [N/mm]", "bar_wheel_rate_N_per_m", 1e-3, ".2f"),)

    @classmethod
    def corner_record(cls, axle, side, rates, preload_N):
        bar = axle.bar is not None
        return {"bar_installation_ratio": rates["bar_installation_ratio"][side] if bar else None,
                "bar_wheel_rate_N_per_m": rates["bar_wheel_rate_N_per_m"][side] if bar else None}

    @classmethod
    def axle_record(cls, axle, rates):
        b = axle.bar
        if b is None:
            return {"bar": None}
        return {"bar": {
            "bench_rate_N_per_m": b.bench_rate_N_per_m,
            "installation_ratio": rates["bar_installation_ratio"][0],
            "torsional_rate_N_m_per_deg": (None if b.torsional_rate_N_m_per_rad is None
                                           else b.torsional_rate_N_m_per_rad * _DEG),
            "arm_length_m": b.arm_length_m, "diameter_m": b.diameter_m,
            "inner_diameter_m": b.inner_diameter_m, "active_length_m": b.active_length_m,
            "shear_modulus_Pa": b.shear_modulus_Pa}}

    @staticmethod
    def check_axle_lines(axle_name, record):
        b = record["bar"]
        if b is None:
            return [f"  {axle_name} bar: none"]
        txt = (f"  {axle_name} bar: bench rate {b['bench_rate_N_per_m'] / 1000:.2f} N/mm at the "
               f"arm, installation ratio {b['installation_ratio']:.3f}")
        if b["torsional_rate_N_m_per_deg"] is not None:
            txt += (f"; from torsional rate {b['torsional_rate_N_m_per_deg']:.1f} N·m/deg and arm "
                    f"{b['arm_length_m'] * 1000:.0f} mm")
        if b["diameter_m"] is not None:
            txt += (f" (d {b['diameter_m'] * 1000:.1f} mm, active length "
                    f"{b['active_length_m'] * 1000:.0f} mm, "
                    f"G {b['shear_modulus_Pa'] / 1e9:.1f} GPa)")
        return [txt]


def _read_bar(sec, *, ir_required: bool) -> tuple[AntiRollBar, float | None]:
    """Anti-roll bar from a bench rate, a torsional rate + arm, or its dimensions.

    ``bench = K_t / arm^2``; ``K_t = G * pi * (d^4 - d_i^4) / (32 * L)``.
    """
    forms = ("bench_rate_N_per_m", "torsional_rate_N_m_per_deg", "torsional_rate_N_m_per_rad",
             "diameter_m")
    present = [f for f in forms if sec.has(f)]
    for k in (*forms, "arm_length_m", "active_length_m", "inner_diameter_m", "shear_modulus_GPa"):
        sec.raw(k, None)
    if len(present) > 1:
        raise sec.error(present[1], "give only one of bench_rate_N_per_m, "
                        "torsional_rate_N_m_per_deg (with arm_length_m) or diameter_m (with "
                        "active_length_m and arm_length_m)")
    if not present:
        raise sec.error("bench_rate_N_per_m", "missing; give bench_rate_N_per_m, or "
                        "torsional_rate_N_m_per_deg with arm_length_m, or diameter_m with "
                        "active_length_m and arm_length_m")
    form = present[0]
    kt = arm = None
    dims: dict[str, float] = {}
    if form == "bench_rate_N_per_m":
        for k in ("arm_length_m", "active_length_m", "inner_diameter_m", "shear_modulus_GPa"):
            if sec.has(k):
                raise sec.error(k, "not used with bench_rate_N_per_m (the bench rate is already "
                                "at the arm end); remove it")
        bench = sec.number(form, min=0.0)
    else:
        arm = sec.number("arm_length_m", positive=True)
        if form == "diameter_m":
            d = sec.number("diameter_m", positive=True)
            di = sec.number("inner_diameter_m", 0.0, min=0.0)
            if di >= d:
                raise sec.error("inner_diameter_m", f"found {sec.data['inner_diameter_m']!r}, "
                                "expected less than diameter_m")
            length = sec.number("active_length_m", positive=True)
            g = sec.number("shear_modulus_GPa", STEEL_SHEAR_MODULUS_PA / 1e9, positive=True)
            kt = g * math.pi * (d**4 - di**4) / (32.0 * length)
            dims = {"diameter_m": d, "inner_diameter_m": di, "active_length_m": length,
                    "shear_modulus_Pa": g}
        else:
            for k in ("active_length_m", "inner_diameter_m", "shear_modulus_GPa"):
                if sec.has(k):
                    raise sec.error(k, f"only used with diameter_m, not with {form}; remove it")
            kt = sec.number(form, min=0.0)
        bench = kt / arm**2
        _check_derived(sec, form, "bench_rate_N_per_m", bench,
                       f"the bar's rate at its arm end, K_t / arm^2, works out at {bench:.4g} N/m")
    ir = installation_ratio(sec, "motion_ratio_wheel_per_arm", required=ir_required)
    sec.finish()
    return AntiRollBar(bench_rate_N_per_m=bench, torsional_rate_N_m_per_rad=kt,
                       arm_length_m=arm, **dims), ir


def _check_derived(sec, given: str, as_key: str, value: float, what: str) -> None:
    """Refuse a value worked out from ``given`` that is outside the range of key ``as_key``."""
    if sec.bounds is None:
        return
    b, _ = sec.bounds.lookup(sec.key(as_key), unit_of_key(as_key) or "1")
    if not b.lo <= value <= b.hi:
        inputs = ("diameter_m, active_length_m and arm_length_m" if given == "diameter_m"
                  else f"{given} and arm_length_m")
        raise sec.error(given, f"{what}, expected a value from {b.lo:g} to {b.hi:g} N/m "
                        f"({b.what}); check {inputs}")
