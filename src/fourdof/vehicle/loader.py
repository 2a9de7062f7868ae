"""Reading a vehicle file (TOML) into a validated, immutable :class:`~fourdof.vehicle.Vehicle`.

``load_vehicle(path, overrides=None)`` reads one car. Every table is read
through a :class:`fourdof.config.Section`, so every number carries its unit
in its key's name (or is a string with units, ``"450 lbf/in"``), every
missing or out-of-range key is one error naming the file and the key, and
every unknown key is an error with a "did you mean". The file format is in
``docs/vehicle_file.md``.

Nothing is silently mirrored: per-side scalars are a number (both sides) or
``{left = ..., right = ...}``; per-side tables (``spring``, ``tire``,
``bump_stop``) are one table for both sides or ``.left`` + ``.right``. The
right tyre is the built tyre ``.mirrored()`` when ``mirror_right_tire`` is
true (the default).
"""

from __future__ import annotations

import functools
import math
import re
import tomllib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..config import Section, show_value
from ..errors import FourDofError, InputError, KinematicsError, did_you_mean
from ..io import check_path_names
from ..kinematics import builders as _kinematics_builders  # noqa: F401  (registers them)
from ..kinematics.base import AxleContext, AxleKinematics, alignment_offsets, static_state
from ..registry import KINEMATICS_TYPES, TIRE_TYPES, Registry
from ..springs import ELEMENTS, in_read_order
from ..springs.anti_roll_bar import STEEL_SHEAR_MODULUS_PA
from ..tire import builders as _tire_builders  # noqa: F401  (registers them)
from ..tire.base import TireModel
from ..units import unit_of_key
from .bounds import VEHICLE_BOUNDS
from .longitudinal import read_aero_map, read_brakes, read_drive
from .mass import read_mass
from .model import Aero, Axle, Steering, Vehicle
from .overrides import apply_overrides, parse_set_options
from .reuse import recording_sections, reusing_builds, section_once
from .stability import roll_stability
from .tables import SIDES, one_of, side_tables

__all__ = ["DEFAULT_LOADED_RADIUS_M", "STEEL_SHEAR_MODULUS_PA", "load_vehicle",
           "load_vehicle_data", "parse_set_options", "reusing_builds", "with_overrides"]

DEFAULT_LOADED_RADIUS_M = 0.30
"""Loaded radius [m] used when neither the file nor the tyre gives one (noted)."""
MAX_FILE_BYTES = 10_000_000
"""Largest vehicle file read [bytes]; a larger one is refused before it is parsed."""

_TOP_KEYS = ("name", "description", "mass", "geometry", "chassis", "front", "rear", "aero",
             "steering", "brakes", "drive")
_AXLE_KEYS = ("track_m", "loaded_radius_m", "static_camber_deg", "static_toe_in_deg",
              "tire_vertical_rate_N_per_m", "tire_pressure_kPa", "ride_height_m", "steered",
              "driven", "mirror_right_tire", "tire", "kinematics")
"""An axle table's own keys; its elements' tables (``_axle_keys``) follow them."""


def _axle_keys() -> tuple[str, ...]:
    """Every key of an axle table: its own, then the registered elements' tables (the linkage
    elements': spring, bar, bump_stop, in their reading order; then the others')."""
    return (*_AXLE_KEYS, *(cls.key for cls in in_read_order()), *ELEMENTS)


# -- entry points -------------------------------------------------------------------------------
def load_vehicle(path: str | Path, overrides: Mapping[str, Any] | None = None) -> Vehicle:
    """Read, validate and build the car in the TOML file ``path``.

    ``overrides`` maps dotted keys to values (``{"front.bar.bench_rate_N_per_m": 12000}``),
    set in the raw file before it is built (tables created as needed).
    Raises ``InputError`` (naming the file and key) or ``KinematicsError``.
    """
    p = Path(path)
    check_path_names(p, what="vehicle file")
    if not p.is_file():
        what = ("vehicle file not found" if not p.exists() else
                "found a directory, expected a vehicle file (TOML)" if p.is_dir() else
                "not a file: found a special file (a FIFO or a device), expected a regular "
                "vehicle file (TOML)")
        raise InputError(what, file=str(p))
    text = _read_text(p)
    data = _parse_toml(text, str(p))
    return load_vehicle_data(data, source=str(p), base_dir=p.parent, overrides=overrides)


def load_vehicle_data(data: Mapping[str, Any], *, source: str, base_dir: str | Path,
                      overrides: Mapping[str, Any] | None = None) -> Vehicle:
    """Build a car from an already-parsed vehicle dict (e.g. ``vehicle.source_data``).

    ``source`` names the file in messages; files the car refers to are looked
    up relative to ``base_dir``. The dict is not modified: overrides are
    applied to a copy, which becomes ``Vehicle.source_data``.
    """
    base = Path(base_dir)
    src = Path(source)
    try:  # the same folder spelled the same way needs no look at the file system
        same_dir = src.parent == base or src.parent.resolve() == base.resolve()
    except OSError:  # pragma: no cover
        same_dir = False
    file = str(src) if same_dir else str(base / src.name)
    raw = apply_overrides(data, overrides, source=file)
    return _build(raw, file)


def with_overrides(vehicle: Vehicle, overrides: Mapping[str, Any]) -> Vehicle:
    """Rebuild ``vehicle`` from its ``source_data`` with more dotted-key overrides applied."""
    if vehicle.source_data is None:
        raise InputError(f"vehicle '{vehicle.name}' was not built from a vehicle file, "
                         "so it has no source data to override")
    src = vehicle.source_file or f"{vehicle.name}.toml"
    # load_vehicle_data(source_data, source=src, base_dir=Path(src).parent, overrides=...),
    # without its look at the folder (the file's own folder is the base)
    return _build(apply_overrides(vehicle.source_data, overrides, source=_file_name(src)),
                  _file_name(src))


@functools.lru_cache(maxsize=256)
def _file_name(src: str) -> str:
    """``src`` as ``load_vehicle_data`` names a file in its own folder."""
    return str(Path(src))


def _read_text(p: Path) -> str:
    """The text of a regular file of at most ``MAX_FILE_BYTES``, UTF-8 (a leading BOM is dropped)."""
    try:
        with p.open("rb") as fh:
            blob = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror or exc}", file=str(p)) from None
    if len(blob) > MAX_FILE_BYTES:
        raise InputError(f"the file is larger than {MAX_FILE_BYTES // 1_000_000} MB, expected a "
                         "vehicle file of a few kB", file=str(p))
    try:
        return blob.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start}), expected a TOML vehicle file",
                         file=str(p)) from None


def _parse_toml(text: str, file: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
        line = int(m.group(1)) if m else getattr(exc, "lineno", None)
        msg = re.sub(r"\s*\(at line \d+, column \d+\)", "", msg)
        col = f" at column {m.group(2)}" if m else ""
        raise InputError(f"TOML syntax error{col}: {msg}", file=file, line=line) from None
    except ValueError as exc:  # a value tomllib cannot convert (an integer of 5000 digits)
        raise InputError(f"a value cannot be read: {str(exc).split(';')[0]}", file=file) from None


# -- small readers ------------------------------------------------------------------------------
def _known(sec: Section, keys: tuple[str, ...]) -> None:
    """Reject unknown keys of ``sec`` now (before anything else is read)."""
    for k in keys:
        sec.raw(k, None)
    sec.finish()


def per_side(sec: Section, name: str, default: Any = None, **kw: Any
             ) -> tuple[Any, Any]:
    """A per-side number: ``name = x`` (both sides) or ``name = {left = a, right = b}``.

    Returns ``(left, right)`` in SI, or ``(default, default)`` when absent.
    """
    raw = sec.raw(name, None)
    if raw is None:
        return default, default
    if isinstance(raw, dict):
        s = sec.child(raw, sec.key(name))
        unit = unit_of_key(name)
        left = s.number("left", unit=unit, **kw)
        right = s.number("right", unit=unit, **kw)
        s.finish()
        return left, right
    v = sec.number(name, **kw)
    return v, v


def _builder(registry: Registry, sec: Section) -> tuple[str, Callable[..., Any]]:
    if not sec.has("type"):
        raise sec.error("type", f"missing; expected one of {', '.join(registry.names())}")
    name = sec.data["type"]
    if not isinstance(name, str):
        raise sec.error("type", f"found {name!r}, expected one of {', '.join(registry.names())}")
    if name not in registry.names():
        raise sec.error("type", f"found {show_value(name)}, expected one of "
                        f"{', '.join(registry.names())}" + did_you_mean(name, registry.names()))
    return name, registry.get(name)


def _call(fn: Callable[..., Any], sec: Section, **kw: Any) -> Any:
    """Call a registry builder; name the file and table in whatever it raises for the user."""
    try:
        return fn(sec, **kw)
    except InputError:
        raise
    except KinematicsError as exc:
        if sec.file and sec.file in str(exc):
            raise
        raise KinematicsError(f"{sec.file}: key '{sec.path}': {exc}") from exc
    except FourDofError:
        raise
    except (ValueError, OSError) as exc:
        raise InputError(str(exc), file=sec.file, key=sec.path) from exc


# -- the axle -----------------------------------------------------------------------------------
def _tires(sec: Section, *, mirror: bool) -> tuple[TireModel, TireModel]:
    tl_sec, tr_sec = side_tables(sec, "tire", required=True)  # type: ignore[misc]
    _, fl = _builder(TIRE_TYPES, tl_sec)
    _, fr = _builder(TIRE_TYPES, tr_sec)
    left = _call(fl, tl_sec, side="left")
    if tl_sec.data == tr_sec.data:
        # one tyre specification for both sides: one model, mounted mirrored on the right
        _call(fr, tr_sec, side="right")  # still validates the right-side table
        right = left
    else:
        right = _call(fr, tr_sec, side="right")
    if mirror:
        right = right.mirrored()
    return left, right


def _check_from_tire(sec: Section, key: str, value: float, tire: TireModel, side: str) -> None:
    """Refuse a value taken from the tyre model (a .tir file) for the axle's ``key`` unless
    it lies in the bounds the vehicle file's own ``key`` has (``VEHICLE_BOUNDS``)."""
    unit = unit_of_key(key) or "1"
    b, _ = VEHICLE_BOUNDS.lookup(sec.key(key), unit)
    if b.lo <= value <= b.hi:
        return
    radius = key == "loaded_radius_m"
    what, tir_key, u = (("unloaded radius", "UNLOADED_RADIUS", "m") if radius else
                        ("vertical stiffness", "VERTICAL_STIFFNESS", "N/m"))
    source = getattr(tire, "source", None)
    where = f" in {source} ({tir_key})" if source else ""
    raise sec.error(key, f"{'not given' if radius else 'found from_tire'}, and the {side} "
                    f"tyre's {what}{where} is {value:.6g} {u}, expected {b.lo:g} to "
                    f"{b.hi:g} {u} ({b.what}) as for {key} itself: give {key} as a number")


def _axle(root: Section, name: str, *, wheelbase_m: float, notes: list[str]) -> Axle:
    sec = root.section(name)
    assert sec is not None
    _known(sec, _axle_keys())
    front = name == "front"
    track = sec.number("track_m", min=0.5, max=3.0)
    steered = sec.boolean("steered", front)
    driven = sec.boolean("driven", not front)
    mirror = sec.boolean("mirror_right_tire", True)

    tires = section_once(sec.data.get("tire"), ("tires", sec.file, sec.path, mirror),
                         lambda: _tires(sec, mirror=mirror))

    r_file = per_side(sec, "loaded_radius_m", None, positive=True, max=2.0)
    radius, why = [], []
    for i in range(2):
        r, w = r_file[i], ""
        if r is None:
            r, w = tires[i].unloaded_radius_m, "taken as the tyre's unloaded radius"
            if r is not None:
                _check_from_tire(sec, "loaded_radius_m", float(r), tires[i], SIDES[i])
        if r is None:
            r, w = DEFAULT_LOADED_RADIUS_M, "the tyre has none either, so assumed"
        radius.append(float(r))
        why.append(w)
    for i, side in enumerate(("", "left ", "right ")):
        if i == 0 and why[0] and why[0] == why[1] and radius[0] == radius[1]:
            notes.append(f"{name} loaded radius not given; {why[0]} {radius[0] * 1000:.0f} mm")
            break
        if i > 0 and why[i - 1]:
            notes.append(f"{name} {side}loaded radius not given; {why[i - 1]} "
                         f"{radius[i - 1] * 1000:.0f} mm")

    # absent = rigid tyre; "from_tire" takes the tyre model's own rate (a .tir VERTICAL_STIFFNESS)
    from_tire = sec.data.get("tire_vertical_rate_N_per_m") == "from_tire"
    if from_tire:
        sec.raw("tire_vertical_rate_N_per_m")
        kz_file = (None, None)
    else:
        kz_file = per_side(sec, "tire_vertical_rate_N_per_m", None, positive=True, allow_inf=True)
    kz = []
    for i, side in enumerate(SIDES):
        k = kz_file[i]
        if k is None and from_tire:
            k = tires[i].vertical_stiffness_N_per_m
            if k is None:
                raise sec.error("tire_vertical_rate_N_per_m",
                                f"found 'from_tire', but the {side} tyre model has no vertical "
                                "stiffness; give a rate in N/m")
            _check_from_tire(sec, "tire_vertical_rate_N_per_m", float(k), tires[i], side)
            notes.append(f"{name} {side} tyre vertical rate from the tyre model: "
                         f"{k / 1000:.0f} N/mm")
        kz.append(math.inf if k is None else float(k))

    camber = per_side(sec, "static_camber_deg", None, min=math.radians(-15), max=math.radians(15))
    toe = per_side(sec, "static_toe_in_deg", None, min=math.radians(-10), max=math.radians(10))
    pressure = per_side(sec, "tire_pressure_kPa", None, positive=True)
    ride = per_side(sec, "ride_height_m", None, min=0.0, max=1.0)

    ksec = sec.section("kinematics")
    assert ksec is not None
    ktype, kbuild = _builder(KINEMATICS_TYPES, ksec)
    # the type's registry entry says whether the file must give the installation ratios
    ir_required = bool(KINEMATICS_TYPES.trait(ktype, "ir_from_file", False))

    # the linkage elements (corner springs, bar, bump stops), each reading its own table(s):
    # their installation ratios feed the kinematics build below, their data the axle
    linkage = [cls.read_table(sec, ir_required=ir_required) for cls in in_read_order()]
    linkage_axle = {k: v for t in linkage for k, v in t.axle.items()}
    linkage_context = {k: v for t in linkage for k, v in t.context.items()}

    # a side's alignment given one value per setup (``fourdof.setups``): the kinematics are
    # built without it and the setups' values become offsets on their channels
    def shared(pair):
        return tuple(None if isinstance(v, np.ndarray) else v for v in pair)
    # the axle's registered elastic elements (a third spring...), each from its own table
    elements = tuple(cls.from_section(esec) for key, cls in ELEMENTS.items()
                     if (esec := sec.section(key, None)) is not None)

    ctx = AxleContext(
        axle=name, track_m=track, x_m=0.0 if front else -wheelbase_m,
        loaded_radius_m=(radius[0], radius[1]), static_camber_rad=shared(camber),
        static_toe_in_rad=shared(toe), steered=steered, **linkage_context)
    def kinematics() -> AxleKinematics:
        k = _call(kbuild, ksec, context=ctx)
        _check_static_kinematics(k, ksec)
        return k

    kin: AxleKinematics = section_once(ksec.data, ("kinematics", ksec.file, ksec.path, ctx),
                                       kinematics)
    if not ir_required:
        notes.extend(f"{name} {t.ratio_from_kinematics} from the {ktype} kinematics"
                     for t in linkage if t.ratio_from_kinematics)
    return Axle(
        name=name, track_m=track, x_m=ctx.x_m, kinematics=kin, tires=tires,
        **linkage_axle,
        tire_vertical_rate_N_per_m=(kz[0], kz[1]), loaded_radius_m=(radius[0], radius[1]),
        steered=steered, driven=driven,
        solid=bool(KINEMATICS_TYPES.trait(ktype, "solid", False)) or kin.solid,
        pressure_Pa=pressure, ride_height_m=ride, kinematics_type=ktype,
        alignment_offset=alignment_offsets(static_state(kin), camber, toe), elements=elements)


def _check_static_kinematics(kin: AxleKinematics, ksec: Section) -> None:
    """Evaluate the kinematics at static ride: it must assemble and give finite ratios."""
    try:
        st = static_state(kin)
    except FourDofError:
        raise
    except (ValueError, ArithmeticError) as exc:
        raise KinematicsError(f"{ksec.file}: key '{ksec.path}': cannot evaluate the "
                              f"kinematics at static ride: {exc}") from exc
    for side, c in (("left", st.left), ("right", st.right)):
        # every value (one per setup where the kinematics take per-setup coefficients)
        for attr in ("spring_ir", "bar_ir", "camber_rad", "steer_rad", "cp_y_m"):
            if not np.all(np.isfinite(np.asarray(getattr(c, attr), float))):
                raise KinematicsError(f"{ksec.file}: key '{ksec.path}': the {side} {attr} at "
                                      "static ride is not finite")
        if not np.all(np.asarray(c.spring_ir, float) > 0.0):
            raise KinematicsError(f"{ksec.file}: key '{ksec.path}': the {side} spring "
                                  "installation ratio at static ride is not positive")


# -- the car ------------------------------------------------------------------------------------
def _default_name(file: str) -> str:
    p = Path(file)
    return p.parent.name if p.stem == "vehicle" and p.parent.name else p.stem


def _build(data: dict[str, Any], file: str) -> Vehicle:
    built: dict[Any, Any] = {}
    with recording_sections(built):
        car = _build_car(data, file)
    car.section_builds.update(built)
    return car


def _build_car(data: dict[str, Any], file: str) -> Vehicle:
    root = Section(data, file=file, bounds=VEHICLE_BOUNDS)
    _known(root, _TOP_KEYS)
    notes: list[str] = []
    name = root.string("name", None) or _default_name(file)
    root.string("description", None)

    def geometry() -> float:
        geo = root.section("geometry")
        assert geo is not None
        wb = geo.number("wheelbase_m", min=1.0, max=5.0)
        geo.finish()
        return wb

    wheelbase = section_once(data.get("geometry"), ("geometry", file), geometry)

    def chassis() -> float:
        ch = root.section("chassis")
        assert ch is not None
        k = one_of(ch, ("torsional_stiffness_N_m_per_deg", "torsional_stiffness_N_m_per_rad"),
                    required=True, positive=True, allow_inf=True)
        ch.finish()
        return k

    k_ch = section_once(data.get("chassis"), ("chassis", file), chassis)

    front, rear = (section_once(
        data.get(name), ("axle", file, name, wheelbase),
        lambda name=name: _axle(root, name, wheelbase_m=wheelbase, notes=notes), notes)
        for name in ("front", "rear"))

    def mass_section() -> tuple:
        msec = root.section("mass")
        assert msec is not None
        return read_mass(msec, wheelbase_m=wheelbase, track_m=(front.track_m, rear.track_m),
                         loaded_radius_m=radii, notes=notes)

    radii = (sum(front.loaded_radius_m) / 2, sum(rear.loaded_radius_m) / 2)
    mass, extras = section_once(data.get("mass"),
                                ("mass", file, wheelbase, front.track_m, rear.track_m, radii),
                                mass_section, notes)

    def aero_section() -> tuple:
        asec = root.section("aero", None)
        if asec is None:
            return Aero(), None
        a = Aero(
            downforce_area_m2=asec.number("downforce_area_m2", 0.0),
            front_share=asec.number("front_share", 0.5, min=0.0, max=1.0),
            drag_area_m2=asec.number("drag_area_m2", 0.0, min=0.0),
            air_density_kg_per_m3=asec.number("air_density_kg_per_m3", 1.225, min=0.5, max=2.0),
        )
        aero_map = read_aero_map(asec, a.air_density_kg_per_m3)
        asec.finish()
        return a, aero_map

    aero, aero_map = section_once(data.get("aero"), ("aero", file), aero_section)
    brakes = section_once(data.get("brakes"), ("brakes", file), lambda: read_brakes(root))
    drive = section_once(data.get("drive"), ("drive", file, front.driven, rear.driven),
                         lambda: read_drive(root, (front.driven, rear.driven)))

    def steering_section() -> Steering:
        ssec = root.section("steering", None)
        if ssec is None:
            return Steering()
        st = Steering(ackermann=ssec.number("ackermann", 0.0, min=0.0, max=1.0),
                      steering_ratio=ssec.number("steering_ratio", None, positive=True))
        ssec.finish()
        return st

    steering = section_once(data.get("steering"), ("steering", file), steering_section)

    if bool(np.all(np.isinf(k_ch))):  # (one value per setup: every setup's)
        notes.append("chassis torsional stiffness is infinite: front and rear roll together")
    car = Vehicle(
        name=name, mass=mass, wheelbase_m=wheelbase, front=front, rear=rear,
        chassis_torsional_stiffness_N_m_per_rad=k_ch, aero=aero, steering=steering,
        aero_map=aero_map, brakes=brakes, drive=drive,
        source_file=file, source_data=data, notes="\n".join(notes),
        driver_kg=extras.driver_kg, from_corner_weights=extras.from_corner_weights,
    )
    return _roll_stability_checked(car, root)


def _roll_stability_checked(car: Vehicle, root: Section) -> Vehicle:
    """Refuse a car whose roll stiffness does not exceed its sprung weight's overturning
    stiffness; warn where the margin is small (``fourdof.vehicle.stability``). Per setup of a
    batch: the first refused setup raises (its own build then gives the sentence); a batch
    carries no warnings."""
    st = roll_stability(car)
    if np.ndim(st.margin):
        root.require(~np.asarray(st.refused), "roll stability", st.refusal)
        return car
    if st.refused:
        raise InputError(st.refusal(), file=root.file)
    if st.small:
        return car.replace(warnings=(*car.warnings, st.warning()))
    return car
