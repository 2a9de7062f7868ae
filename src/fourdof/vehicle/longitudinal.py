"""Reading the longitudinal plane's sections of a vehicle file: ``[aero.map]``, ``[brakes]`` and
``[drive]`` (with ``[drive.torque_curve]``), into the pure blocks ``fourdof.aero``,
``fourdof.brakes`` and ``fourdof.powertrain``; and their summary for ``fourdof check``.

The solver's longitudinal plane uses the brakes and the drive at a_x != 0 and with
drive = "combined" (``fourdof.solver.assembly``); at a_x = 0 without drive = "combined" a car
with them solves exactly as without them. The aero map is used with aero = "map" only (single
points); by default the constant ``[aero]`` coefficients are. The format is in
``docs/vehicle_file.md``.
"""

from __future__ import annotations

import csv
import itertools
import math
from typing import Any

import numpy as np

from ..aero import AeroMap
from ..aero.models import EXTRAPOLATION, AeroMapRangeError
from ..brakes import Brakes, ideal_front_share
from ..config import Section, show_value
from ..errors import InputError
from ..powertrain import DIFFERENTIALS, Differential, Powertrain, max_tractive_force_N

MAP_COLUMNS = ("front_ride_height_mm", "rear_ride_height_mm", "downforce_area_front_m2",
               "downforce_area_rear_m2", "downforce_area_m2", "front_share", "drag_area_m2")
"""The columns of an aero map (inline lists of ``[aero.map]`` or a CSV's header): both ride
heights, then the downforce as front and rear areas or as a total area and its front share,
and the drag area."""
MAX_MAP_BYTES = 10_000_000
"""Largest aero-map CSV read [bytes] (the vehicle file's own limit)."""
SUMMARY_SPEEDS_M_S = (20.0, 40.0, 60.0, 80.0)
"""The speeds [m/s] at which ``fourdof check`` prints the largest tractive force."""


# -- [aero.map] ---------------------------------------------------------------------------------
def read_aero_map(asec: Section, air_density_kg_per_m3: float) -> AeroMap | None:
    """The ``map`` table of the ``[aero]`` section ``asec``, or None without one."""
    msec = asec.section("map", None)
    if msec is None:
        return None
    extrapolation = msec.string("extrapolation", "clamp", choices=EXTRAPOLATION)
    path = msec.path_value("file", None)
    if path is not None:
        for c in MAP_COLUMNS:
            if msec.has(c):
                raise msec.error(c, "found both a file and inline columns, expected one of "
                                 "the two")
        msec.finish()
        cols = _read_map_csv(path, msec)
        src = Section(cols, file=str(path), path=msec.path, bounds=msec.bounds)
    else:
        src = msec
    columns = {c: src.number_list(c, None, None) for c in MAP_COLUMNS}
    src.finish()
    where = src
    n = None
    for c in ("front_ride_height_mm", "rear_ride_height_mm", "drag_area_m2"):
        if columns[c] is None:
            raise where.error(c, "missing; an aero map needs both ride heights and the drag "
                              "area, one value per row")
    split = columns["downforce_area_front_m2"] is not None or \
        columns["downforce_area_rear_m2"] is not None
    total = columns["downforce_area_m2"] is not None or columns["front_share"] is not None
    if split == total or (split and None in (columns["downforce_area_front_m2"],
                                             columns["downforce_area_rear_m2"])) or (
            total and None in (columns["downforce_area_m2"], columns["front_share"])):
        raise where.error(None, "expected the downforce as downforce_area_front_m2 and "
                          "downforce_area_rear_m2, or as downforce_area_m2 and front_share")
    given = {c: v for c, v in columns.items() if v is not None}
    for c, v in given.items():
        if n is None:
            n = len(v)
        elif len(v) != n:
            raise where.error(c, f"found {len(v)} values, expected one per row ({n}, as "
                              "front_ride_height_mm has)")
    f_m, r_m = np.array(given["front_ride_height_mm"]), np.array(given["rear_ride_height_mm"])
    fk, rk = np.unique(f_m), np.unique(r_m)
    if fk.size < 2 or rk.size < 2:
        raise where.error("front_ride_height_mm", f"found {fk.size} front and {rk.size} rear "
                          "ride heights, expected at least two of each (a grid)")
    if n != fk.size * rk.size or len({(a, b) for a, b in zip(f_m, r_m)}) != n:
        raise where.error(None, f"found {n} rows, expected every pair of the {fk.size} front "
                          f"and {rk.size} rear ride heights exactly once ({fk.size * rk.size} "
                          "rows, a full grid)")
    i, j = np.searchsorted(fk, f_m), np.searchsorted(rk, r_m)

    def grid(values) -> np.ndarray:
        g = np.empty((fk.size, rk.size))
        g[i, j] = values
        return g

    if split:
        front = grid(given["downforce_area_front_m2"])
        rear = grid(given["downforce_area_rear_m2"])
    else:
        tot, share = np.array(given["downforce_area_m2"]), np.array(given["front_share"])
        front, rear = grid(tot * share), grid(tot * (1.0 - share))
    return AeroMap(fk, rk, front, rear, grid(given["drag_area_m2"]),
                   air_density_kg_per_m3=air_density_kg_per_m3, extrapolation=extrapolation,
                   source=str(path.name) if path is not None else "inline table")


def _read_map_csv(path, msec: Section) -> dict[str, list[float]]:
    """The columns of an aero-map CSV (a header of ``MAP_COLUMNS`` names, then numbers in the
    header's units), as lists of numbers in those units."""
    file = str(path)
    try:
        if path.stat().st_size > MAX_MAP_BYTES:
            raise InputError(f"the aero map is larger than {MAX_MAP_BYTES // 1_000_000} MB, "
                             "expected a table of a few kB", file=file, key=msec.key("file"))
        with open(path, encoding="utf-8-sig", newline="") as fh:
            rows = [r for r in csv.reader(fh) if r and any(x.strip() for x in r)]
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the aero map: {exc}", file=file) from None
    if len(rows) < 2:
        raise InputError("found no rows, expected a header of column names and one row per "
                         "pair of ride heights", file=file)
    header = [h.strip() for h in rows[0]]
    for h in header:
        if h not in MAP_COLUMNS:
            raise InputError(f"unknown column {show_value(h)}, expected the names of "
                             "docs/vehicle_file.md [aero.map]", file=file, key=msec.key("file"))
    out: dict[str, list[float]] = {h: [] for h in header}
    for k, r in enumerate(rows[1:], start=2):
        if len(r) != len(header):
            raise InputError(f"line {k} has {len(r)} values, expected {len(header)} (one per "
                             "column)", file=file)
        for h, x in zip(header, r):
            try:
                out[h].append(float(x))
            except ValueError:
                raise InputError(f"line {k}, column {h}: found {show_value(x)}, expected a "
                                 "number", file=file) from None
    return out


# -- [brakes] -----------------------------------------------------------------------------------
def read_brakes(root: Section) -> Brakes | None:
    """The ``[brakes]`` section, or None without one. (The ranges of its numbers, as of
    ``[drive]``'s, are those of ``vehicle.bounds``.)"""
    b = root.section("brakes", None)
    if b is None:
        return None
    share = b.number("front_share")
    limits = tuple(b.number(f"{a}_torque_limit_N_m", math.inf, positive=True, allow_inf=True)
                   for a in ("front", "rear"))
    discs = tuple(b.number(f"{a}_disc_effective_radius_m", None, positive=True)
                  for a in ("front", "rear"))
    b.finish()
    return Brakes(share, limits, discs)


# -- [drive] ------------------------------------------------------------------------------------
def read_drive(root: Section, driven: tuple[bool, bool]) -> Powertrain | None:
    """The ``[drive]`` section, or None without one; ``driven`` the axles' ``driven`` flags
    (front, rear), which name the driven axles."""
    d = root.section("drive", None)
    if d is None:
        return None
    axles = tuple(a for a, on in zip(("front", "rear"), driven) if on)
    if not axles:
        raise d.error(None, "found no driven axle (front.driven and rear.driven are both "
                      "false), expected at least one for a [drive] section")
    kind = d.string("differential", "open", choices=DIFFERENTIALS)
    if kind == "limited_slip":
        diff = Differential(kind, d.number("preload_N_m", 0.0),
                            d.number("locking_ratio"))
    else:
        for k in ("preload_N_m", "locking_ratio"):
            if d.has(k):
                raise d.error(k, f"found {k} with an {kind} differential, expected it only "
                              "with differential = \"limited_slip\"")
        diff = Differential(kind)
    eta = d.number("efficiency", 1.0)
    power = d.number("peak_power_kW", None, positive=True)
    curve = d.section("torque_curve", None)
    if (power is None) == (curve is None):
        raise d.error(None, "expected the tractive limit as peak_power_kW or as a "
                      "[drive.torque_curve], one of the two")
    speeds: tuple[float, ...] = ()
    torques: tuple[float, ...] = ()
    gears: tuple[float, ...] = ()
    final = 1.0
    if curve is not None:
        w = curve.number_list("engine_speed_rpm")
        t = curve.number_list("torque_N_m")
        curve.finish()
        if len(w) < 2 or len(w) != len(t):
            raise curve.error("torque_N_m", f"found {len(w)} engine speeds and {len(t)} "
                              "torques, expected two or more of each, one torque per speed")
        if not all(b > a for a, b in itertools.pairwise(w)):
            shown = show_value(curve.raw("engine_speed_rpm"))
            raise curve.error("engine_speed_rpm", f"found {shown}, expected strictly "
                              "increasing engine speeds")
        if min(t) < 0:
            raise curve.error("torque_N_m", "found a negative torque, expected the engine's "
                              "full-throttle torque (zero or more)")
        gears = tuple(d.number_list("gear_ratios"))
        if not gears or min(gears) <= 0:
            raise d.error("gear_ratios", f"found {show_value(d.raw('gear_ratios'))}, expected "
                          "one or more positive ratios, first gear first")
        final = d.number("final_drive_ratio", positive=True)
        speeds, torques = tuple(w), tuple(t)
    else:
        for k in ("gear_ratios", "final_drive_ratio"):
            if d.has(k):
                raise d.error(k, "found gear ratios with peak_power_kW, expected them only "
                              "with a [drive.torque_curve]")
    d.finish()
    return Powertrain(axles, diff, eta, power, speeds, torques, gears, final)


# -- the summary --------------------------------------------------------------------------------
def longitudinal_summary(v: Any) -> dict[str, Any]:
    """What ``fourdof check`` shows of ``v.brakes``, ``v.drive`` and ``v.aero_map`` (SI)."""
    m, L = v.mass, v.wheelbase_m
    b = L + m.cg_x_m  # CG to rear axle [m]
    out: dict[str, Any] = {"brakes": None, "drive": None, "aero_map": None}
    if v.brakes is not None:
        br = v.brakes
        out["brakes"] = {
            "front_share": br.front_share,
            "ideal_front_share_at_1g": float(ideal_front_share(1.0, b, m.cg_height_m, L)),
            "torque_limit_N_m": {"front": _fin(br.torque_limit_N_m[0]),
                                 "rear": _fin(br.torque_limit_N_m[1])},
            "disc_effective_radius_m": {"front": br.disc_effective_radius_m[0],
                                        "rear": br.disc_effective_radius_m[1]}}
    if v.drive is not None:
        pt = v.drive
        radii = [sum(ax.loaded_radius_m) / 2 for ax in v.axles if ax.name in pt.driven_axles]
        r = float(np.mean(radii))
        tr = max_tractive_force_N(pt, np.array(SUMMARY_SPEEDS_M_S), r)
        out["drive"] = {
            "driven_axles": list(pt.driven_axles), "differential": pt.differential.kind,
            "preload_N_m": pt.differential.preload_N_m,
            "locking_ratio": pt.differential.locking_ratio, "efficiency": pt.efficiency,
            "limited_by": pt.limited_by, "peak_power_W": pt.peak_engine_power_W,
            "tyre_radius_m": r,
            "tractive_force_N": [{"speed_m_s": s, "force_N": float(f), "gear": int(g),
                                  "flag": str(fl)}
                                 for s, f, g, fl in zip(SUMMARY_SPEEDS_M_S, tr.force_N,
                                                        tr.gear, tr.flag)]}
    if v.aero_map is not None:
        am = v.aero_map
        (f0, f1), (r0, r1) = am.range_m
        out["aero_map"] = {"source": am.source, "extrapolation": am.extrapolation,
                           "front_ride_height_m": [f0, f1], "rear_ride_height_m": [r0, r1],
                           "points": int(am.front_ride_height_m.size
                                         * am.rear_ride_height_m.size)}
        rh = [ax.ride_height_m[0] for ax in v.axles]
        if None not in rh:
            try:
                (cf, cr, cd), clamped = am.coefficients_m2(rh[0], rh[1])
            except AeroMapRangeError:
                out["aero_map"]["at_static_ride_height"] = {"outside_map": True}
            else:
                out["aero_map"]["at_static_ride_height"] = {
                    "downforce_area_front_m2": float(cf[0]),
                    "downforce_area_rear_m2": float(cr[0]), "drag_area_m2": float(cd[0]),
                    "outside_map": bool(clamped)}
    return out


def _fin(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)

