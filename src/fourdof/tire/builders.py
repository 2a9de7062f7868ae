"""Registry builders for the vehicle file's ``[front.tire]`` / ``[rear.tire]`` tables.

Each builder has the signature ``(section, *, side) -> TireModel`` with
``side`` "left" or "right". Builders never mirror: the vehicle loader mirrors
right-side tyres with ``TireModel.mirrored()``.

``type = "linear"``
    ``cornering_stiffness_N_per_deg`` or ``cornering_stiffness_N_per_rad``
    (exactly one; per tyre, positive magnitude), ``camber_stiffness_N_per_deg``
    (or ``_N_per_rad``; optional, default 0), optional ``unloaded_radius_m``,
    ``vertical_rate_N_per_m``, ``nominal_load_N``, ``longitudinal_stiffness_N``
    (dFx/dkappa [N per unit slip ratio], default 20 x nominal load; Fx = C_kappa kappa).

``type = "load_sensitive"`` (see ``fourdof.tire.load_sensitive``)
    ``nominal_load_N``, ``cornering_stiffness_N_per_deg`` (or ``_N_per_rad``, at the
    nominal load), ``friction_coefficient``; optional ``friction_load_sensitivity``
    (default -0.1), ``stiffness_peak_load_N`` (default 2 x nominal),
    ``camber_stiffness_N_per_deg`` (or ``_N_per_rad``, at the nominal load, default 0),
    ``shape_factor`` (default 1.3), ``unloaded_radius_m``, ``vertical_rate_N_per_m``,
    ``longitudinal_stiffness_N`` (dFx/dkappa at the nominal load [N per unit slip ratio],
    default 20 x nominal load), ``longitudinal_friction_ratio`` (mu_x/mu_y, default 1).

``type = "tir"``
    ``file`` (path to the .tir, relative to the vehicle file), optional
    ``limits = "none" | "clip"`` (default "none"), ``pressure_Pa`` (a number in Pa
    or a string such as "1.8 bar"; default the file's INFLPRES), ``alpha_star``
    (default false). The vertical rate defaults to VERTICAL_STIFFNESS unless
    ``vertical_rate_N_per_m`` is given.
"""

from __future__ import annotations

from ..config import Section
from ..registry import TIRE_TYPES
from .base import TireModel
from .linear import LinearTire
from .load_sensitive import LoadSensitiveTire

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
    kw["longitudinal_stiffness_N"] = section.number("longitudinal_stiffness_N", None,
                                                    positive=True)
    section.finish()
    return LinearTire(ca, cg, **kw)


@TIRE_TYPES.register("load_sensitive",
                     "saturating tyre with load-sensitive cornering stiffness and friction")
def build_load_sensitive(section: Section, *, side: str) -> TireModel:
    """Load-sensitive saturating tyre (ladder pass 2)."""
    _check_side(section, side)
    section.string("type", None)
    fz0 = section.number("nominal_load_N", positive=True)
    ca = _one_of(section, ("cornering_stiffness_N_per_deg", "cornering_stiffness_N_per_rad"),
                 required=True, positive=True)
    cg = _one_of(section, ("camber_stiffness_N_per_deg", "camber_stiffness_N_per_rad"),
                 required=False, min=0.0)
    mu0 = section.number("friction_coefficient", positive=True, unit="1")
    mu1 = section.number("friction_load_sensitivity", -0.1, max=0.0, unit="1")
    fzc = section.number("stiffness_peak_load_N", None, positive=True)
    cs = section.number("shape_factor", 1.3, min=1.0, max=1.999, unit="1")
    ck = section.number("longitudinal_stiffness_N", None, positive=True)
    rx = section.number("longitudinal_friction_ratio", 1.0, positive=True, unit="1")
    kw = _common(section)
    section.finish()
    try:
        return LoadSensitiveTire(fz0, ca, mu0, friction_load_sensitivity=mu1,
                                 stiffness_peak_load_N=fzc, camber_stiffness_N_per_rad=cg,
                                 shape_factor=cs, longitudinal_stiffness_N=ck,
                                 longitudinal_friction_ratio=rx, **kw)
    except ValueError as exc:
        raise section.error(None, str(exc)) from None


@TIRE_TYPES.register("tir", "Magic Formula 6.1/6.2/5.2 tyre from a .tir property file")
def build_tir(section: Section, *, side: str) -> TireModel:
    """Magic Formula tyre read from ``file``."""
    from .magic_formula import MagicFormula

    _check_side(section, side)
    section.string("type", None)
    path = section.path_value("file")
    limits = section.string("limits", "none", choices=("none", "clip"))
    pressure = section.number("pressure_Pa", None, positive=True)
    alpha_star = section.boolean("alpha_star", False)
    kw = _common(section)
    section.finish()
    tire = MagicFormula.from_tir(path, limits=limits, alpha_star=alpha_star)
    if pressure is not None:
        tire = tire.with_pressure(pressure)
    if "unloaded_radius_m" in kw:
        tire.unloaded_radius_m = kw["unloaded_radius_m"]
    if "vertical_stiffness_N_per_m" in kw:
        tire.vertical_stiffness_N_per_m = kw["vertical_stiffness_N_per_m"]
    return tire
