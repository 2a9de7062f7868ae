"""Registry builders for the vehicle file's ``[front.tire]`` / ``[rear.tire]`` tables.

Each builder has the signature ``(section, *, side) -> TireModel`` with
``side`` "left" or "right". Builders never mirror: the vehicle loader mirrors
right-side tyres with ``TireModel.mirrored()``.

``type = "linear"``
    ``cornering_stiffness_N_per_deg`` or ``cornering_stiffness_N_per_rad``
    (exactly one; per tyre, positive magnitude), ``camber_stiffness_N_per_deg``
    (or ``_N_per_rad``; optional, default 0), optional ``unloaded_radius_m``,
    ``vertical_rate_N_per_m``, ``nominal_load_N``.
"""

from __future__ import annotations

from ..config import Section
from ..registry import TIRE_TYPES
from .base import TireModel
from .linear import LinearTire

_SIDES = ("left", "right")


def _check_side(section: Section, side: str) -> None:
    if side not in _SIDES:
        raise ValueError(f"side must be 'left' or 'right', got {side!r}")


def _one_of(section: Section, names: tuple[str, ...], *, required: bool,
            default: float = 0.0, **kw) -> float:
    present = [n for n in names if section.has(n)]
    if len(present) > 1:
        raise section.error(present[1], f"give only one of {', '.join(names)}")
    if not present:
        for n in names:
            section.raw(n, None)  # mark as known so finish() can suggest them
        if required:
            raise section.error(names[0], f"missing; give one of {', '.join(names)}")
        return default
    return section.number(present[0], **kw)


def _common(section: Section) -> dict:
    out = {}
    r = section.number("unloaded_radius_m", None, positive=True)
    if r is not None:
        out["unloaded_radius_m"] = r
    k = section.number("vertical_rate_N_per_m", None, positive=True, allow_inf=True)
    if k is not None:
        out["vertical_stiffness_N_per_m"] = None if k == float("inf") else k
    return out


@TIRE_TYPES.register("linear", "linear, load-insensitive tyre: Fy = -C_alpha*alpha - C_gamma*gamma")
def build_linear(section: Section, *, side: str) -> TireModel:
    """Linear tyre from ``cornering_stiffness_N_per_deg`` (per tyre, positive magnitude)."""
    _check_side(section, side)
    section.string("type", None)
    ca = _one_of(section, ("cornering_stiffness_N_per_deg", "cornering_stiffness_N_per_rad"),
                 required=True, positive=True)
    cg = _one_of(section, ("camber_stiffness_N_per_deg", "camber_stiffness_N_per_rad"),
                 required=False, min=0.0)
    kw = _common(section)
    fz0 = section.number("nominal_load_N", None, positive=True)
    if fz0 is not None:
        kw["nominal_load_N"] = fz0
    section.finish()
    return LinearTire(ca, cg, **kw)
