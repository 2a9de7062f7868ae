"""``fourdof kinematics VEHICLE --axle front [--anti] [--json [FILE] | --csv FILE] [--plot FILE.png]``.

Prints an axle's kinematics: the static alignment of each corner (kingpin
inclination, caster, scrub radius, mechanical trail, camber, toe; where the
corner type has them), the travel sweep of each corner (camber, toe-in,
scrub, spring and bar installation ratios, jacking angle) and the roll
centre's height and lateral position vs body roll and vs body heave. With ``--anti``, the
axle's anti-geometry too (anti-dive / anti-lift / anti-squat and the side-view instant centre,
at static and across travel; ``fourdof.kinematics.anti``; the solve uses the same geometry
at a_x != 0, with the car's own ``[brakes]`` balance rather than this command's default).
"""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError

if TYPE_CHECKING:
    from ..kinematics.base import AxleKinematics


def register(subparsers: Any) -> None:
    from ._common import add_outputs, add_vehicle

    p = subparsers.add_parser("kinematics", help="alignment, travel sweeps and roll-centre "
                              "migration of one axle", description=__doc__.split("\n")[0])
    add_vehicle(p)
    p.add_argument("--axle", choices=("front", "rear"), default="front")
    p.add_argument("--travel-mm", type=float, default=40.0,
                   help="sweep +- this wheel travel (default 40 mm, clipped to the valid range)")
    p.add_argument("--roll-deg", type=float, default=3.0, help="sweep body roll +- this (deg)")
    p.add_argument("--anti", action="store_true",
                   help="add the anti-geometry (anti-dive, anti-lift, anti-squat vs travel)")
    p.add_argument("--brake-front-share", type=float, default=None, metavar="F",
                   help="front share of the braking force for --anti (0..1; default: the ideal "
                   "balance at 1 g, static front weight fraction + h/L)")
    add_outputs(p)
    p.set_defaults(func=run, check=check)


def _f(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _f(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_f(x) for x in v]
    if isinstance(v, np.ndarray):
        return _f(v.tolist())
    if isinstance(v, float | np.floating):
        return float(v) if math.isfinite(v) else None
    return v


def kinematics_report(kin: AxleKinematics, track_m: float, *, axle: str = "front",
                      travel_mm: float = 40.0, roll_deg: float = 3.0, n: int = 21) -> dict:
    """Everything ``fourdof kinematics`` shows, as a JSON-ready dict (SI, degrees where named)."""
    from ..kinematics.analysis import axle_sweep, corner_sweep, roll_centre_migration
    from ..kinematics.base import IndependentAxle

    lo, hi = kin.travel_range_m
    lim = min(travel_mm * 1e-3, 0.999 * -lo, 0.999 * hi)
    s = np.linspace(-lim, lim, n)
    out: dict[str, Any] = {"axle": axle, "type": kin.describe().get("type"),
                           "roll_centre_method": kin.roll_centre_method, "corners": {}}
    if isinstance(kin, IndependentAxle):
        for name, c in (("left", kin.left), ("right", kin.right)):
            d: dict[str, Any] = {"type": c.describe().get("type")}
            if hasattr(c, "alignment"):
                d["static_alignment"] = {k: v for k, v in c.alignment.items()
                                         if not isinstance(v, list)}
            d["sweep"] = corner_sweep(c, s)
            out["corners"][name] = d
    else:
        sw = axle_sweep(kin, s)
        for name in ("left", "right"):
            out["corners"][name] = {"type": out["type"], "sweep": sw[name]}
        out["describe"] = kin.describe()
    m = roll_centre_migration(kin, track_m, roll_deg=np.linspace(-roll_deg, roll_deg, 13),
                              heave_m=np.linspace(-lim, lim, 13))
    out["roll_centre"] = m
    st0 = kin.evaluate(0.0, 0.0)
    out["static_roll_centre_height_m"] = float(st0.roll_centre_height_m)
    out["static_roll_centre_lateral_m"] = float(st0.roll_centre_lateral_m)
    return _f(out)


def report_frame(rep: dict):
    """Tidy table: one row per corner and travel."""
    import pandas as pd

    rows = []
    for name, d in rep["corners"].items():
        sw = d["sweep"]
        for i in range(len(sw["travel_m"])):
            rows.append({"axle": rep["axle"], "corner": name,
                         **{k: v[i] for k, v in sw.items()}})
    return pd.DataFrame(rows)


def format_report(rep: dict) -> str:
    lines = [f"{rep['axle']} axle kinematics ({rep['type']}, roll centre: "
             f"{rep['roll_centre_method']})",
             f"static roll centre: height {1e3 * rep['static_roll_centre_height_m']:.1f} mm, "
             f"lateral {1e3 * rep['static_roll_centre_lateral_m']:.1f} mm"]
    for name, d in rep["corners"].items():
        al = d.get("static_alignment")
        if al:
            lines.append(f"{name}: KPI {al['kingpin_inclination_deg']:.2f} deg, caster "
                         f"{al['caster_deg']:.2f} deg, scrub radius "
                         f"{1e3 * al['scrub_radius_m']:.1f} mm, mechanical trail "
                         f"{1e3 * al['mechanical_trail_m']:.1f} mm, camber "
                         f"{al['camber_deg']:.2f} deg, toe-in {al['toe_deg']:.3f} deg")
    for name, d in rep["corners"].items():
        sw = d["sweep"]
        lines.append(f"\n{name} corner sweep")
        lines.append(f"{'travel mm':>10} {'camber deg':>11} {'toe-in deg':>11} {'scrub mm':>9} "
                     f"{'spring IR':>10} {'bar IR':>8} {'jacking deg':>12}")
        for i in range(0, len(sw["travel_m"]), 2):
            lines.append(f"{1e3 * sw['travel_m'][i]:10.1f} {sw['camber_deg'][i]:11.3f} "
                         f"{sw['toe_deg'][i]:11.4f} {1e3 * _scrub_m(sw, i):9.2f} "
                         f"{sw['spring_ir'][i]:10.4f} {sw['bar_ir'][i]:8.4f} "
                         f"{sw['jacking_angle_deg'][i]:12.3f}")
    m = rep["roll_centre"]
    lines.append("\nroll centre vs body roll (left rises in positive roll)")
    lines.append(f"{'roll deg':>9} {'height mm':>10} {'lateral mm':>11}")
    for r, h, y in zip(m["roll_deg"], m["rc_height_vs_roll_m"], m["rc_lateral_vs_roll_m"]):
        lines.append(f"{r:9.2f} {_mm(h):>10} {_mm(y):>11}")
    lines.append("\nroll centre vs body heave (body up positive = wheels in droop)")
    lines.append(f"{'heave mm':>9} {'height mm':>10} {'lateral mm':>11}")
    for z, h, y in zip(m["heave_m"], m["rc_height_vs_heave_m"], m["rc_lateral_vs_heave_m"]):
        lines.append(f"{1e3 * z:9.1f} {_mm(h):>10} {_mm(y):>11}")
    return "\n".join(lines)


def _scrub_m(sw: dict, i: int) -> float:
    """The contact patch's shift from static, outboard + [m]; a solid axle's sweep gives the
    contact-patch y instead (``axle_sweep``), whose shift is taken from the middle row."""
    if "scrub_m" in sw:
        return sw["scrub_m"][i]
    y = sw["cp_y_m"]
    return math.copysign(1.0, y[i]) * (y[i] - y[len(y) // 2])


def _mm(v: float | None) -> str:
    return "parallel" if v is None else f"{1e3 * v:.1f}"


def report_figure(rep: dict):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(2, 3, figsize=(13, 7))
    for name, d in rep["corners"].items():
        sw = d["sweep"]
        t = 1e3 * np.asarray(sw["travel_m"], float)
        for ax, key, lab in ((axs[0, 0], "camber_deg", "camber [deg]"),
                             (axs[0, 1], "toe_deg", "toe-in [deg]"),
                             (axs[0, 2], "spring_ir", "spring IR [-]"),
                             (axs[1, 0], "jacking_angle_deg", "jacking angle [deg]")):
            ax.plot(t, np.asarray(sw[key], float), label=name)
            ax.set_xlabel("wheel travel [mm] (bump +)")
            ax.set_ylabel(lab)
    m = rep["roll_centre"]
    axs[1, 1].plot(m["roll_deg"], 1e3 * np.asarray(m["rc_height_vs_roll_m"], float), label="height")
    axs[1, 1].plot(m["roll_deg"], 1e3 * np.asarray(m["rc_lateral_vs_roll_m"], float),
                   label="lateral")
    axs[1, 1].set_xlabel("body roll [deg]")
    axs[1, 1].set_ylabel("roll centre [mm]")
    axs[1, 2].plot(1e3 * np.asarray(m["heave_m"], float),
                   1e3 * np.asarray(m["rc_height_vs_heave_m"], float), label="height")
    axs[1, 2].set_xlabel("body heave [mm] (up +)")
    axs[1, 2].set_ylabel("roll-centre height [mm]")
    for ax in axs.flat:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"{rep['axle']} axle kinematics ({rep['type']})")
    fig.tight_layout()
    return fig


def check(args: argparse.Namespace) -> None:
    """The sweep's half-ranges, without the engine (``fourdof.cli.main`` calls it before
    :func:`run`): finite and positive (the travel is clipped to the axle's valid range)."""
    for flag, v, unit in (("--travel-mm", args.travel_mm, "mm"), ("--roll-deg", args.roll_deg,
                                                                   "deg")):
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"{flag}: found {v:g}, expected a positive number of {unit} (the "
                             "sweep runs from minus to plus this)")
    f = args.brake_front_share
    if f is not None and not 0.0 <= f <= 1.0:
        raise InputError(f"--brake-front-share: found {f:g}, expected a share in [0, 1]")


def anti_report(v, axle: str, *, travel_mm: float = 40.0, brake_front_share=None,
                n: int = 9) -> dict:
    """The axle's anti-geometry (``fourdof.kinematics.anti.anti_geometry``) as a JSON-ready
    dict: percentages and reaction-line slopes vs wheel travel (both wheels), the SVIC of the
    left corner (hardpoint axles) relative to its contact patch, and the shares used."""
    from ..kinematics.anti import anti_geometry

    L, h = v.wheelbase_m, v.mass.cg_height_m
    if brake_front_share is None:  # the ideal balance at 1 g deceleration
        brake_front_share = min(1.0, (L + v.mass.cg_x_m) / L + h / L)
    driven = (v.front.driven, v.rear.driven)
    drive_front = 0.0 if not any(driven) else (1.0 if not driven[1] else
                                              0.5 if driven[0] else 0.0)
    kin = (v.front if axle == "front" else v.rear).kinematics
    lo, hi = kin.travel_range_m
    lim = min(travel_mm * 1e-3, 0.999 * -lo, 0.999 * hi)
    s = np.linspace(-lim, lim, n)
    a = anti_geometry(kin, axle, s, wheelbase_m=L, cg_height_m=h,
                      brake_front_share=brake_front_share, drive_front_share=drive_front)
    out: dict[str, Any] = {"source": a.source, "brakes_inboard": a.brakes_inboard,
                           "wheelbase_m": L, "cg_height_m": h, "brake_share": a.brake_share,
                           "drive_share": a.drive_share, "travel_m": s,
                           # no force on the axle in that case: no percentage
                           f"{a.case_names[0]}_percent_braking":
                               a.braking_percent if a.brake_share > 0 else [None] * n,
                           f"{a.case_names[1]}_percent_drive":
                               a.drive_percent if a.drive_share > 0 else [None] * n,
                           "braking_tan": a.braking_tan, "drive_tan": a.drive_tan}
    if a.corners is not None:
        c = a.corners[0]
        out["svic_ahead_of_contact_patch_m"] = c.svic_x_m - c.contact_patch_x_m
        out["svic_height_m"] = c.svic_z_m
    return _f(out)


def format_anti(rep: dict, axle: str) -> str:
    an = rep["anti"]
    names = [k for k in an if k.endswith(("_percent_braking", "_percent_drive"))]
    source = {"hardpoints": "from the hardpoints' side-view instant centres",
              "percent": "from the vehicle file's percentages",
              "none": "no side-view linkage and no percentage keys: 0 %"}[an["source"]]
    lines = [f"\n{axle} anti-geometry ({source}; brakes "
             f"{'inboard' if an['brakes_inboard'] else 'outboard'}; brake share "
             f"{an['brake_share']:.3f}, drive share {an['drive_share']:.3f}, L "
             f"{an['wheelbase_m']:.3f} m, h {an['cg_height_m']:.3f} m; the solve at a_x ≠ 0 uses this "
             "geometry with the car's own [brakes] balance)",
             f"{'travel mm':>10} " + " ".join(f"{k.replace('_percent', ' %'):>20}" for k in names)
             + (f" {'SVIC ahead mm':>14} {'SVIC height mm':>15}" if "svic_height_m" in an else "")]
    for i, t in enumerate(an["travel_m"]):
        row = f"{1e3 * t:10.1f} " + " ".join(f"{_pct(an[k][i]):>20}" for k in names)
        if "svic_height_m" in an:
            far = _far(an["svic_ahead_of_contact_patch_m"][i])
            row += f" {far or _mm(an['svic_ahead_of_contact_patch_m'][i]):>14} " \
                   f"{'-' if far else _mm(an['svic_height_m'][i]):>15}"
        lines.append(row)
    return "\n".join(lines)


def _far(x: float | None) -> str | None:
    """A side-view instant centre more than 1 km away (near-parallel pivot axes), in words."""
    if x is None or abs(x) <= 1000.0:
        return None
    return "> 1 km ahead" if x > 0 else "> 1 km behind"


def _pct(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.2f}"


def run(args: argparse.Namespace) -> int:
    from ._common import emit_set, load

    v = load(args)
    axle = v.front if args.axle == "front" else v.rear
    rep = kinematics_report(axle.kinematics, axle.track_m, axle=args.axle,
                            travel_mm=args.travel_mm, roll_deg=args.roll_deg)
    if args.anti:
        rep["anti"] = anti_report(v, args.axle, travel_mm=args.travel_mm,
                                  brake_front_share=args.brake_front_share)
    if args.json is None and not args.csv:
        print(format_report(rep) + (format_anti(rep, args.axle) if args.anti else ""))
    emit_set(json_target=args.json, obj=rep, csv_target=args.csv, frame=lambda: report_frame(rep),
             plot_target=args.plot, figure=lambda: report_figure(rep))
    return 0
