"""``fourdof report``: one self-contained HTML file a race engineer can send to a colleague.

Contents: the car's data summary (``fourdof.vehicle.summary``), the force path
at one chosen point (the ``SolveResult.summary()`` content as tables), the
sweep plots and headline figures, optionally the balance audit of a change
(``report.comparison``), the convergence evidence of every solved point, and
the model's limits. Plots are embedded as base64 PNG, the CSS is
inline, there is no JavaScript and no external resource; every text that
comes from data is HTML-escaped. The HTML builders it shares with the other
pages (the comparison section, the explore summary) are ``report.elements``.
"""

from __future__ import annotations

import datetime as _dt
import math
from dataclasses import dataclass
from typing import Any

from ..analyses.sweep import num
from ..conventions import AXLES, CORNERS, G0
from ..errors import InputError
from ..solver.result import SolveResult
from ..springs import ELEMENTS
from ..springs.elements import in_summary_order
from . import templates as tpl
from .comparison import comparison_section
from .elements import cards, esc, figure_html, fmt, para, section, table
from .envelope_section import envelope_section

RAD2DEG = 180.0 / math.pi


# -- sections ---------------------------------------------------------------------------------
def car_section(vehicle) -> str:
    from ..vehicle.summary import vehicle_summary

    s = vehicle_summary(vehicle)
    m = s["mass"]
    parts = ["<h3>Masses</h3>", table(["quantity", "value"], [
        ["total mass [kg]", fmt(m["total_kg"], ".1f")],
        ["driver [kg]", fmt(m["driver_kg"], ".1f")],
        ["sprung mass [kg]", fmt(m["sprung_kg"], ".1f")],
        ["unsprung front / rear [kg]", f"{fmt(m['unsprung_kg']['front'], '.1f')} / "
                                        f"{fmt(m['unsprung_kg']['rear'], '.1f')}"],
        ["weight [N]", fmt(m["weight_N"], ".0f")],
        ["front weight fraction", f"{100 * m['front_weight_fraction']:.1f} %"],
        ["left weight fraction", f"{100 * m['left_weight_fraction']:.1f} %"],
        ["cross weight (FR + RL)", f"{100 * m['cross_weight_fraction']:.1f} %"],
        ["CG x / y / height [mm]", f"{m['cg_m']['x'] * 1e3:.0f} / {m['cg_m']['y'] * 1e3:.0f} / "
                                   f"{m['cg_m']['z'] * 1e3:.0f}"],
        ["sprung CG height [mm]", f"{m['sprung_cg_m']['z'] * 1e3:.0f}"],
        ["wheelbase [m]", fmt(s["wheelbase_m"], ".3f")],
    ])]
    c = s["corners"]
    rows = []

    def crow(label, key, scale=1.0, spec=".1f"):
        vals = []
        for k in CORNERS:
            v = c[k][key]
            vals.append(fmt(None if v is None else v * scale, spec))
        rows.append([label] + vals)

    crow("static load [N]", "static_load_N", 1.0, ".0f")
    crow("static load [kg]", "static_load_kg", 1.0, ".1f")
    crow("unsprung [kg]", "unsprung_kg", 1.0, ".1f")
    for cls in in_summary_order():  # springs, bar, stops: each element's own rows
        for label, key, scale, spec in cls.report_rows:
            crow(label, key, scale, spec)
    crow("tyre vertical rate [N/mm]", "tire_vertical_rate_N_per_m", 1e-3, ".1f")
    crow("ride rate with tyre [N/mm]", "ride_rate_N_per_m", 1e-3, ".2f")
    crow("static camber [deg]", "static_camber_deg", 1.0, ".2f")
    crow("static toe-in [deg]", "static_toe_in_deg", 1.0, ".2f")
    parts += ["<h3>Corners (static ride)</h3>", table([""] + list(CORNERS), rows)]
    # the axles' registered elastic elements (a third spring...), one line each
    for name in AXLES:
        for key, es in s["axles"][name]["elements"].items():
            parts.append(para(f"{name} {ELEMENTS[key].label}: {ELEMENTS[key].check_line(es)}",
                              "note"))
    ax = s["axles"]
    arows = []
    for name in AXLES:
        a = ax[name]
        share = a["roll_stiffness_share"]
        arows.append([name, fmt(a["track_m"], ".3f"), fmt(a["spring_roll_stiffness_N_m_per_deg"], ".0f"),
                      fmt(a["bar_roll_stiffness_N_m_per_deg"], ".0f"),
                      fmt(a["roll_stiffness_N_m_per_deg"], ".0f"),
                      "–" if share is None else f"{100 * share:.1f} %",
                      fmt(a["roll_stiffness_with_tires_N_m_per_deg"], ".0f"),
                      fmt(a["roll_centre_height_m"] * 1e3, ".1f"),
                      fmt(a["roll_centre_lateral_m"] * 1e3, ".1f"), a["kinematics_type"]])
    parts += ["<h3>Roll stiffness and roll centres (static)</h3>",
              table(["axle", "track [m]", "springs [N·m/deg]", "bar [N·m/deg]", "total [N·m/deg]",
                     "share", "with tyres [N·m/deg]", "RC height [mm]", "RC lateral [mm]",
                     "kinematics"], arows)]
    trows = []
    for k in CORNERS:
        t = c[k]["tire"]
        desc = ", ".join(f"{kk}={fmt(vv) if not isinstance(vv, dict | list) else '…'}"
                         for kk, vv in (t.items() if isinstance(t, dict) else [("model", t)]))
        trows.append([k, desc])
    parts += ["<h3>Tyres</h3>", table(["corner", "model"], trows, numeric_from=99)]
    ch = s["chassis"]
    if ch["rigid"]:
        chs = "torsionally rigid (infinite stiffness)"
    else:
        r = ch["ratio_to_total_roll_stiffness"]
        chs = (f"torsional stiffness {ch['torsional_stiffness_N_m_per_deg']:.0f} N·m/deg; "
               f"K_ch / (K_f + K_r) = {'–' if r is None else f'{r:.2f}'}")
    ae = s["aero"]
    st = s["steering"]
    parts.append(table(["item", "value"], [
        ["chassis", chs],
        ["aero", f"CL·A {fmt(ae['downforce_area_m2'], '.3f')} m², front share "
                 f"{100 * ae['front_share']:.1f} %, CD·A {fmt(ae['drag_area_m2'], '.3f')} m²"],
        ["steering", ("front wheels through the tie rods (rack travel)"
                      if st.get("front_steer") == "linkage"
                      else f"Ackermann {fmt(st['ackermann'], '.2f')}")
                     + f", ratio {fmt(st['steering_ratio'], '.1f')}"],
        ["front share of roll stiffness", "–" if s["roll_stiffness_front_share"] is None
         else f"{100 * s['roll_stiffness_front_share']:.1f} %"],
    ], numeric_from=99))
    if s["notes"]:
        parts.append("<h3>Notes from the vehicle file</h3><ul>"
                     + "".join(f"<li>{esc(n)}</li>" for n in s["notes"]) + "</ul>")
    return section("car", "The car", "\n".join(parts))


def force_path_section(res: SolveResult, note: str = "") -> str:
    op = res.operating_point
    c = res.convergence
    head = (f"{op['lateral_acceleration_g']:.3f} g at {op['speed_m_s']:.2f} m/s on a "
            f"{op['radius_m']:.1f} m radius: {'converged' if res.converged else 'NOT CONVERGED'} "
            f"({c.method}, {c.iterations} iterations, max scaled residual "
            f"{c.max_scaled_residual:.1e}, tolerance {c.tolerance:.0e})")
    parts = [para(head)]
    if note:
        parts.append(para(note, "warn"))
    rows = []
    spec = [("slip angle [deg] (ISO-W)", "slip_angle_deg", 1, ".2f"),
            ("camber to road [deg]", "camber_deg", 1, ".2f"),
            ("inclination [deg] (ISO-W)", "inclination_deg", 1, ".2f"),
            ("steer [deg]", "steer_deg", 1, ".3f"),
            ("vertical load [N]", "normal_load_N", 1, ".0f"),
            ("load change [N]", "load_change_N", 1, "+.0f"),
            ("lateral force [N] (tyre frame)", "lateral_force_N", 1, ".0f"),
            ("lateral force [N] (vehicle frame)", "lateral_force_vehicle_N", 1, ".0f"),
            ("wheel travel [mm] (bump +)", "wheel_travel_m", 1e3, "+.1f"),
            ("installation ratio", "installation_ratio", 1, ".3f"),
            ("wheel rate [N/mm]", "wheel_rate_N_per_m", 1e-3, ".1f"),
            ("jacking force [N]", "jacking_force_N", 1, "+.0f"),
            ("elastic force [N]", "elastic_force_N", 1, "+.0f"),
            ("bump-stop force [N]", "bump_stop_force_N", 1, ".0f")]
    spec += [(f"{cls.label} force [N]", f"{key}_force_N", 1, "+.0f")
             for key, cls in ELEMENTS.items() if f"{key}_force_N" in res.corners[CORNERS[0]]]
    for label, key, scale, f in spec:
        rows.append([label] + [fmt(res.corners[k][key] * scale, f) for k in CORNERS])
    parts += ["<h3>What each tyre saw and made</h3>", table([""] + list(CORNERS), rows)]
    b = res.balance
    ax = res.axles
    parts += ["<h3>How the forces satisfy ay and yaw</h3>", table(["balance", "value"], [
        ["ΣFy (vehicle frame) [N]", fmt(b["sum_lateral_force_N"], ".1f")],
        ["required m·a·cos β [N]", fmt(b["required_lateral_force_N"], ".1f")],
        ["ΣMz about the CG [N·m]", fmt(b["sum_yaw_moment_N_m"], ".2e")],
        ["front / rear axle lateral force [N]", f"{ax['front']['lateral_force_N']:.0f} / "
                                                f"{ax['rear']['lateral_force_N']:.0f}"],
        ["road-wheel steer [deg]", fmt(res.body["steer_deg"], ".3f")],
        ["body slip [deg]", fmt(res.body["body_slip_deg"], ".3f")],
        ["yaw rate [deg/s]", fmt(res.body["yaw_rate_deg_s"], ".2f")],
        ["ΣFz [N] = weight + downforce [N]", f"{b['sum_normal_load_N']:.1f} = "
                                             f"{b['weight_plus_downforce_N']:.1f}"],
        ["drive force to hold speed [N] (drag)", f"{b['drive_force_N']:.0f} ({b['drag_N']:.0f})"],
    ])]
    lrows = []
    for name in AXLES:
        a = ax[name]
        lt = a["load_transfer_N"]
        lrows.append([name, fmt(lt["total"], ".1f"), fmt(lt["geometric"], ".1f"),
                      fmt(lt["elastic"], ".1f"), fmt(lt["unsprung"], ".1f"),
                      fmt(a["roll_centre_height_m"] * 1e3, ".1f"),
                      fmt(a["roll_centre_lateral_m"] * 1e3, "+.1f"),
                      fmt(a["roll_stiffness_N_m_per_deg"], ".0f"),
                      fmt(a["bar_roll_stiffness_N_m_per_deg"], ".0f")])
    bd = res.body
    parts += ["<h3>Where the load transfer came from</h3>",
              para("Half the right-minus-left load change per axle [N] = geometric (roll-centre "
                   "force path, jacking) + elastic (springs, bars, bump stops) + unsprung.", "note"),
              table(["axle", "total [N]", "geometric [N]", "elastic [N]", "unsprung [N]",
                     "RC height [mm]", "RC lateral [mm]", "roll stiffness [N·m/deg]",
                     "of which bar [N·m/deg]"], lrows),
              para(f"Front share of lateral load transfer "
                   f"{100 * b['lateral_load_transfer_front_share']:.1f} %; roll front "
                   f"{bd['roll_front_deg']:.3f} deg, rear {bd['roll_rear_deg']:.3f} deg; chassis "
                   f"torque {bd['chassis_torque_N_m']:.1f} N·m; heave front "
                   f"{bd['heave_front_m'] * 1e3:.2f} mm, rear {bd['heave_rear_m'] * 1e3:.2f} mm; "
                   f"pitch {bd['pitch_deg']:.3f} deg.")]
    if res.notes:
        parts.append("<h3>Notes</h3><ul>" + "".join(f"<li>{esc(n)}</li>" for n in res.notes)
                     + "</ul>")
    return section("force-path", "Force path at the chosen point", "\n".join(parts))


def sweep_section(sw) -> str:
    g = sw.gradients
    lim = sw.limit
    items = [("limit lateral acceleration", f"{lim['lateral_acceleration_g']:.3f} g"),
             ("limit cause", lim["cause"]),
             ("understeer gradient (road wheel)",
              f"{num(g['understeer_deg_per_g'], '+.3f')} deg/g"),
             ("roll gradient front / rear", f"{num(g['roll_front_deg_per_g'], '.2f')} / "
                                            f"{num(g['roll_rear_deg_per_g'], '.2f')} deg/g"),
             ("body-slip gradient", f"{num(g['body_slip_deg_per_g'], '+.2f')} deg/g"),
             ("front share of lateral LT",
              f"{num(100 * g['lateral_load_transfer_front_share'], '.1f')} %")]
    if g.get("understeer_steering_wheel_deg_per_g") is not None:
        items.insert(3, ("understeer gradient (steering wheel)",
                         f"{num(g['understeer_steering_wheel_deg_per_g'], '+.2f')} deg/g"))
    if g.get("characteristic_speed_m_s") is not None:
        items.append(("characteristic speed", f"{num(g['characteristic_speed_m_s'], '.1f')} m/s"))
    if g.get("critical_speed_m_s") is not None:
        items.append(("critical speed (oversteer)", f"{num(g['critical_speed_m_s'], '.1f')} m/s"))
    parts = [para(f"{sw.spec.describe()}: lateral acceleration stepped by "
                  f"{sw.settings['step_m_s2']:g} m/s² from {sw.settings['start_m_s2']:g} m/s², "
                  f"the steps solved together as one array problem; the limit narrowed to "
                  f"{sw.settings['limit_tolerance_g']:g} g between the last converged and the "
                  f"first failing point (bracket {lim['bracket_g'][0]:.4f}–{lim['bracket_g'][1]:.4f}"
                  " g). Gradients: least squares over the points below "
                  f"{sw.settings['linear_fraction']:g} × the limit "
                  f"({g['linear_points']} points, up to {g['linear_range_g']:.3f} g)."),
             cards(items)]
    if lim.get("detail"):
        parts.append(para(f"Limit: {lim['detail']}", "note"))
    if sw.events:
        parts.append("<ul>" + "".join(
            f"<li>{esc(e['event'])} from {e['lateral_acceleration_g']:.3f} g</li>"
            for e in sw.events) + "</ul>")
    parts.append(figure_html(sw.plot(), "Steer and understeer angle, roll, wheel loads and the "
                             "load-transfer split against lateral acceleration (dotted: limit).",
                             "sweep plots"))
    rows = []
    u = sw.local["understeer_angle_deg"]
    for i, p in enumerate(sw.points):
        op = p.operating_point
        rows.append([f"{op['lateral_acceleration_g']:.3f}", f"{op['speed_m_s']:.2f}",
                     f"{op['radius_m']:.1f}" if abs(op["radius_m"]) < 1e5 else "> 1e5",
                     f"{p.body['steer_deg']:.3f}", f"{u[i]:.3f}", f"{p.body['body_slip_deg']:.2f}",
                     f"{p.body['roll_front_deg']:.3f}", f"{p.body['roll_rear_deg']:.3f}"]
                    + [f"{p.corners[c]['normal_load_N']:.0f}" for c in CORNERS]
                    + [f"{100 * p.balance['lateral_load_transfer_front_share']:.1f}"])
    parts += ["<h3>Sweep points</h3>",
              table(["ay [g]", "V [m/s]", "R [m]", "steer [deg]", "δ − L/R [deg]", "slip [deg]",
                     "roll f [deg]", "roll r [deg]"] + [f"{c} [N]" for c in CORNERS]
                    + ["front LT share [%]"], rows, numeric_from=0,
                    row_classes=["limit" if k == "limit" else "" for k in sw.kinds])]
    return section("sweep", "Sweep to the limit", "\n".join(parts))


def convergence_section(sw, point: SolveResult) -> str:
    pts = [("chosen point", point)] + [(f"sweep {i}" + (" (limit)" if sw.kinds[i] == "limit"
                                                         else ""), p)
                                        for i, p in enumerate(sw.points)]
    rows = []
    classes = []
    for label, p in pts:
        c = p.convergence
        worst = max(c.residuals.items(), key=lambda kv: abs(kv[1])) if c.residuals else ("–", 0.0)
        rows.append([label, f"{p.operating_point['lateral_acceleration_g']:.4f}", c.method,
                     "yes" if p.converged else "NO", str(c.iterations), str(c.function_evaluations),
                     f"{c.max_scaled_residual:.1e}", f"{c.tolerance:.0e}",
                     f"{worst[0]} {worst[1]:.1e}", f"{c.wall_time_s * 1e3:.1f}"])
        classes.append("" if p.converged else "bad")
    txt = (f"Every point of this report: {len(pts)} solves, all converged to the tolerance on the "
           "scaled residuals (forces / weight, moments / (weight × wheelbase)). Residual families: "
           "lateral force, yaw moment, vertical force, pitch moment, front and rear roll moment, "
           "the four wheel loads.")
    if not all(p.converged for _, p in pts):
        txt = "Some points did NOT converge: they are marked in red."
    return section("convergence", "Convergence evidence", para(txt) + table(
        ["point", "ay [g]", "method", "converged", "iterations", "function evaluations",
         "max scaled residual", "tolerance", "largest residual [N or N·m]", "time [ms]"],
        rows, numeric_from=1, row_classes=classes))


def limits_section(point: SolveResult, sw) -> str:
    items = list(point.limits)
    items.append("linear-range gradients are least-squares fits; the sweep's limit is where the "
                 "steady state stops existing in this model, not a measured grip limit")
    items.append("vehicle data in shipped examples are representative, not measured")
    html = "<ul class=\"limits\">" + "".join(f"<li>{esc(t)}</li>" for t in items) + "</ul>"
    html += para("A question that needs any of the above (damper tuning, transient turn-in, "
                 "compliance steer) needs a larger model; this report does not answer it. "
                 "Quasi-steady braking and drive (a_x, with pitch and anti-geometry) and the "
                 "ride-height aero map are solved by fourdof solve --ax and --aero map, not in "
                 "this report's points.", "note")
    return section("limits", "What this model does not claim", html)


# -- the report -------------------------------------------------------------------------------
@dataclass
class Report:
    """The built report: its HTML and the results it was made from."""

    html: str
    sweep: Any
    point: SolveResult
    note: str
    comparison: Any = None
    envelope: Any = None  # the g-g section's Envelope or EnvelopeComparison, where asked

    def write(self, path) -> None:
        from ..io import write_atomic

        write_atomic(path, self.html)


def build_report(vehicle, *, ay_g: float | None = None, spec=None, options=None,
                 progress=False, changed=None, changes: dict | None = None,
                 gg_speed_m_s: float | None = None, gg_directions: int = 24,
                 **sweep_kw) -> Report:
    """Run the sweep and the chosen point and build the HTML (see the module docstring).

    ``ay_g`` the chosen point's lateral acceleration [g] (default 1.0, or 80 % of
    the limit when that is lower); ``spec`` the ISO 4138 test (default constant
    radius 50 m). ``changed`` a changed car (``changes`` the overrides that made it, for
    the text): the report then carries the balance audit of the change
    (``fourdof.analyses.compare.compare`` of ``vehicle`` against ``changed`` on the same test,
    reference point ``ay_g``), and its base sweep is the report's sweep. ``gg_speed_m_s``
    [m/s]: add the g-g envelope at that speed (0: at the chosen point's speed, the test speed),
    with ``gg_directions`` directions, for the car and, with ``changed``, for both cars.
    """
    from ..analyses.compare import _options
    from ..analyses.sweep import SweepSpec, solve_point, sweep

    if ay_g is not None and (not math.isfinite(ay_g) or ay_g <= 0):
        raise InputError(f"--ay: found {ay_g:g}, expected a positive lateral acceleration in g")
    spec = spec or SweepSpec("constant_radius", 50.0)
    cmp = None
    if changed is not None:
        from ..analyses.compare import compare

        cmp = compare(vehicle, changed, spec, ay_ref_g=ay_g, changes=changes, options=options,
                      progress=progress, **sweep_kw)
        sw = cmp.base
    else:
        sw = sweep(vehicle, spec, options=options, progress=progress, **sweep_kw)
    lim = abs(sw.limit["lateral_acceleration_g"])
    want = 1.0 if ay_g is None else ay_g
    note = ""
    if want > lim:
        new = max(math.floor(0.8 * lim * 100) / 100, 0.01)
        note = (f"The requested {want:g} g is beyond this car's limit on this test "
                f"({lim:.3f} g, {sw.limit['cause']}): the force path is shown at {new:g} g.")
        want = new
    ay = spec.sign * want * G0
    below = [p for p in sw.points if abs(p.lateral_acceleration_m_s2) <= abs(ay) + 1e-12]
    point = solve_point(vehicle, spec, ay, below[-1] if below else sw.points[0],
                        options=_options(sw, options))
    title = f"fourdof report: {vehicle.name}"
    sub = (f"Steady-state four-DOF handling model; {spec.describe()}; force path at "
           f"{want:.3f} g. Source: {vehicle.source_file or 'API'}.")
    body = [
        section("summary", "Summary", cards([
            ("test", spec.describe()),
            ("limit", f"{sw.limit['lateral_acceleration_g']:.3f} g ({sw.limit['cause']})"),
            ("understeer gradient", f"{num(sw.gradients['understeer_deg_per_g'], '+.3f')} deg/g"),
            ("front share of lateral LT",
             f"{num(100 * sw.gradients['lateral_load_transfer_front_share'], '.1f')} %"),
            ("chosen point", f"{want:.3f} g at {point.operating_point['speed_m_s']:.1f} m/s"),
        ] + ([("change", cmp.direction)] if cmp is not None else []))),
        car_section(vehicle),
        force_path_section(point, note),
        sweep_section(sw),
    ]
    if cmp is not None:
        body.append(comparison_section(cmp))
    envelope = None
    if gg_speed_m_s is not None:
        from ..analyses.envelope import gg_envelope
        from ..analyses.envelope_compare import compare_envelopes

        v_gg = gg_speed_m_s or float(point.operating_point["speed_m_s"])
        if changed is not None:
            envelope = compare_envelopes(vehicle, changed, v_gg, gg_directions, options=options,
                                         changes=changes, progress=progress)
            body.append(envelope_section(envelope.base, envelope))
        else:
            envelope = gg_envelope(vehicle, v_gg, gg_directions, options=options,
                                   progress=progress)
            body.append(envelope_section(envelope))
    body += [
        convergence_section(sw, point),
        limits_section(point, sw),
    ]
    from .. import __version__

    footer = (f"fourdof {esc(__version__)} — generated "
              f"{esc(_dt.datetime.now().strftime('%Y-%m-%d %H:%M'))}. ISO 8855 axes: left turn "
              "positive; SI inside, degrees and millimetres in this report.")
    html = tpl.PAGE.format(title=esc(title), subtitle=esc(sub), body="\n".join(body), footer=footer)
    return Report(html=html, sweep=sw, point=point, note=note, comparison=cmp, envelope=envelope)
