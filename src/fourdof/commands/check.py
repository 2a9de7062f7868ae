"""``fourdof check VEHICLE [--json] [--set key=value ...]``: validate a car, print a summary.

The summary is static (design ride height, rigid tyres unless stated):
masses and CGs, corner loads, wheel rates, roll stiffness per axle (springs,
bar, total) and its front share, roll-centre heights, tyre models, chassis
stiffness against the suspension's roll stiffness, and the loader's notes.
``--json`` prints the same as JSON (SI units, per-degree where the key says so).
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from ..conventions import CORNERS
from ..io import dumps_json
from ..springs import ELEMENTS
from ..springs.elements import in_summary_order
from ._common import print_warnings

LIMITS = ("steady-state model: no dampers, transients, driver model, braking/traction events, "
          "bushing compliance or attitude-sensitive aero")


def register(subparsers: Any) -> None:
    p = subparsers.add_parser("check", help="validate a vehicle file and print a static summary",
                              description=__doc__.split("\n")[0])
    p.add_argument("vehicle", metavar="VEHICLE", help="vehicle TOML file")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a key, e.g. --set front.bar.bench_rate_N_per_m=12000 "
                        "(repeatable; values may carry units: '450 lbf/in')")
    p.set_defaults(func=run)


def _clean(o: Any) -> Any:
    """JSON-safe: infinities and NaN become None, tuples lists."""
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [_clean(v) for v in o]
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def run(args: argparse.Namespace) -> int:
    from ..vehicle.loader import load_vehicle, parse_set_options
    from ..vehicle.summary import vehicle_summary

    overrides = parse_set_options(args.set)
    v = load_vehicle(args.vehicle, overrides=overrides or None)
    print_warnings(v)
    s = vehicle_summary(v)
    if args.json:
        s["overrides"] = overrides
        print(dumps_json(_clean(s)))
    else:
        print(format_summary(s, overrides))
    return 0


def _mm(v: float | None) -> str:
    return "-" if v is None else f"{v * 1000:.0f}"


def _tire_text(d: dict[str, Any]) -> str:
    parts = [str(d.get("model", "?"))]
    for k, v in d.items():
        if k in ("model", "mirrored"):
            continue
        if isinstance(v, float):
            parts.append(f"{k}={v:.4g}")
        elif isinstance(v, str | int):
            parts.append(f"{k}={v}")
    if d.get("mirrored"):
        parts.append("(mirrored)")
    return " ".join(parts)


def _longitudinal_lines(lo: dict[str, Any]) -> list[str]:
    """The ``[brakes]``, ``[drive]`` and ``[aero.map]`` lines (the brakes and the drive are
    used by the solve at a_x != 0 and with drive = "combined"; the aero map with aero = "map",
    the constant coefficients otherwise)."""
    out = []
    br = lo.get("brakes")
    if br:
        lim = br["torque_limit_N_m"]
        fl, rl = ("-" if x is None else f"{x:.0f}" for x in (lim["front"], lim["rear"]))
        out.append(f"brakes: balance {br['front_share']:.1%} front (ideal at 1 g "
                   f"{br['ideal_front_share_at_1g']:.1%}), torque limits front {fl} / rear "
                   f"{rl} N·m")
    dr = lo.get("drive")
    if dr:
        diff = dr["differential"]
        if diff == "limited_slip":
            diff += (f" (preload {dr['preload_N_m']:.0f} N·m, locking ratio "
                     f"{dr['locking_ratio']:.2f})")
        forces = ", ".join(
            f"{t['speed_m_s']:.0f} m/s " + (f"{t['force_N'] / 1e3:.2f} kN" if not t["flag"]
                                           else f"{t['force_N'] / 1e3:.2f} kN ({t['flag']})")
            for t in dr["tractive_force_N"])
        out.append(f"drive: {' + '.join(dr['driven_axles'])} axle, {diff} differential, peak "
                   f"{dr['peak_power_W'] / 1e3:.0f} kW ({dr['limited_by'].replace('_', ' ')}), "
                   f"efficiency {dr['efficiency']:.2f}")
        out.append(f"  largest tractive force: {forces}")
    am = lo.get("aero_map")
    if am:
        f, r = am["front_ride_height_m"], am["rear_ride_height_m"]
        line = (f"aero map ({am['source']}): front {f[0] * 1e3:g}-{f[1] * 1e3:g} mm x rear "
                f"{r[0] * 1e3:g}-{r[1] * 1e3:g} mm, {am['points']} points, "
                f"{am['extrapolation']} outside")
        st = am.get("at_static_ride_height")
        if st and "drag_area_m2" in st:
            line += (f"; at static ride CL·A front {st['downforce_area_front_m2']:.3f} rear "
                     f"{st['downforce_area_rear_m2']:.3f}, CD·A {st['drag_area_m2']:.3f} m²"
                     + (" (outside the map: clamped)" if st["outside_map"] else ""))
        elif st:
            line += "; the static ride height is outside the map"
        out.append(line)
    if br or dr:
        out.append("  (brakes and drive: used by the solve at a_x ≠ 0 (solve --ax); the drive "
                   "also with --drive combined)")
    if am:
        out.append("  (aero map: used by the solve with --aero map; by default it takes the "
                   "constant [aero] coefficients)")
    return out


def format_summary(s: dict[str, Any], overrides: dict[str, Any] | None = None) -> str:
    """The text summary a race engineer reads (units in every heading)."""
    m = s["mass"]
    c = s["corners"]
    ax = s["axles"]
    out: list[str] = []
    w = out.append
    w(f"vehicle '{s['name']}'  ({s['source_file']})  OK")
    if overrides:
        w("overrides: " + ", ".join(f"{k}={v!r}" for k, v in overrides.items()))
    w("")
    w("masses")
    drv = f" (driver {m['driver_kg']:.1f} kg included)" if m["driver_kg"] else ""
    w(f"  total {m['total_kg']:.1f} kg{drv}, sprung {m['sprung_kg']:.1f} kg, unsprung front "
      f"{m['unsprung_kg']['front']:.1f} kg / rear {m['unsprung_kg']['rear']:.1f} kg")
    cg, sc = m["cg_m"], m["sprung_cg_m"]
    w(f"  CG      x {cg['x']:+.3f} m, y {cg['y'] * 1000:+.1f} mm, height {cg['z'] * 1000:.0f} mm")
    w(f"  sprung  x {sc['x']:+.3f} m, y {sc['y'] * 1000:+.1f} mm, height {sc['z'] * 1000:.0f} mm;"
      f" unsprung CG heights {_mm(m['unsprung_cg_height_m']['front'])} / "
      f"{_mm(m['unsprung_cg_height_m']['rear'])} mm")
    w(f"  front {m['front_weight_fraction'] * 100:.1f} %, "
      f"left {m['left_weight_fraction'] * 100:.1f} %, "
      f"cross (FR+RL) {m['cross_weight_fraction'] * 100:.1f} %;"
      f" wheelbase {s['wheelbase_m']:.3f} m")
    w("")
    hdr = f"  {'':34s}" + "".join(f"{k:>10s}" for k in CORNERS)
    w("corners (static ride)")
    w(hdr)

    def row(label: str, key: str, scale: float = 1.0, fmt: str = ".1f") -> None:
        vals = []
        for k in CORNERS:
            v = c[k][key]
            vals.append(f"{'-':>10s}" if v is None else f"{v * scale:>10{fmt}}")
        w(f"  {label:34s}" + "".join(vals))

    row("static load [N]", "static_load_N", 1.0, ".0f")
    row("static load [kg]", "static_load_kg", 1.0, ".1f")
    for cls in in_summary_order():  # springs, bar, stops: each element's own rows
        for label, key, scale, spec in cls.check_rows:
            row(label, key, scale, spec)
    row("tyre vertical rate [N/mm]", "tire_vertical_rate_N_per_m", 1e-3, ".1f")
    row("ride rate with tyre [N/mm]", "ride_rate_N_per_m", 1e-3, ".2f")
    row("ride frequency [Hz]", "ride_frequency_Hz", 1.0, ".2f")
    row("loaded radius [mm]", "loaded_radius_m", 1e3, ".0f")
    row("static camber [deg]", "static_camber_deg", 1.0, ".2f")
    row("static toe-in [deg]", "static_toe_in_deg", 1.0, ".2f")
    if any(c[k]["ride_height_m"] is not None for k in CORNERS):
        row("ride height [mm]", "ride_height_m", 1e3, ".0f")
    for cls in in_summary_order():
        for k in CORNERS:
            for line in cls.check_corner_lines(k, c[k]):
                w(line)
    w("")
    w("roll stiffness [N·m/deg] (rigid tyres) and roll centres")
    w(f"  {'':10s}{'springs':>10s}{'bar':>10s}{'total':>10s}{'share':>8s}"
      f"{'w/ tyres':>10s}{'RC h [mm]':>11s}{'RC y [mm]':>11s}{'track [m]':>11s}")
    for name in ("front", "rear"):
        a = ax[name]
        share = "-" if a["roll_stiffness_share"] is None else f"{a['roll_stiffness_share']:.1%}"
        w(f"  {name:10s}{a['spring_roll_stiffness_N_m_per_deg']:>10.0f}"
          f"{a['bar_roll_stiffness_N_m_per_deg']:>10.0f}{a['roll_stiffness_N_m_per_deg']:>10.0f}"
          f"{share:>8s}{a['roll_stiffness_with_tires_N_m_per_deg']:>10.0f}"
          f"{a['roll_centre_height_m'] * 1000:>11.1f}{a['roll_centre_lateral_m'] * 1000:>11.1f}"
          f"{a['track_m']:>11.3f}")
    fs = s["roll_stiffness_front_share"]
    w(f"  front share of roll stiffness: {'-' if fs is None else f'{fs:.1%}'}")
    w("  heave rate, both wheels, rigid tyres [N/mm]: "
      + ", ".join(f"{n} {ax[n]['heave_rate_N_per_m'] / 1000:.1f}" for n in ("front", "rear")))
    w(f"  {s['roll_stability']['line']}")
    for cls in in_summary_order():
        for name in ("front", "rear"):
            for line in cls.check_axle_lines(name, ax[name]):
                w(line)
    for name in ("front", "rear"):
        for key, es in ax[name]["elements"].items():
            w(f"  {name} {ELEMENTS[key].label}: {ELEMENTS[key].check_line(es)}")
    w("")
    w("kinematics and tyres")
    for name in ("front", "rear"):
        a = ax[name]
        flags = [f for f in ("steered", "driven", "solid") if a[f]]
        w(f"  {name}: {a['kinematics_type']} kinematics" + (f" ({', '.join(flags)})"
                                                            if flags else ""))
    for k in CORNERS:
        w(f"  tyre {k}: {_tire_text(c[k]['tire'])}")
    w("")
    ch = s["chassis"]
    if ch["rigid"]:
        w("chassis: torsionally rigid (infinite stiffness)")
    else:
        r = ch["ratio_to_total_roll_stiffness"]
        w(f"chassis: torsional stiffness {ch['torsional_stiffness_N_m_per_deg']:.0f} N·m/deg, "
          f"K_ch / (K_f + K_r) = {'-' if r is None else f'{r:.2f}'}")
    ae = s["aero"]
    if ae["downforce_area_m2"] or ae["drag_area_m2"]:
        w(f"aero: CL·A {ae['downforce_area_m2']:.3f} m², front share {ae['front_share']:.1%}, "
          f"CD·A {ae['drag_area_m2']:.3f} m², air {ae['air_density_kg_per_m3']:.3f} kg/m³")
    for line in _longitudinal_lines(s.get("longitudinal") or {}):
        w(line)
    stg = s["steering"]
    ratio = "-" if stg["steering_ratio"] is None else f"{stg['steering_ratio']:.1f}"
    if stg.get("front_steer") == "linkage":
        w(f"steering: front wheels through the tie rods (rack travel), ratio {ratio}")
    else:
        w(f"steering: Ackermann {stg['ackermann']:.2f}, ratio {ratio}")
    if s["notes"]:
        w("")
        w("notes")
        for n in s["notes"]:
            w(f"  - {n}")
    w("")
    w(LIMITS)
    return "\n".join(out)
