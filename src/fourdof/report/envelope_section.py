"""The HTML report's g-g section: the car's envelope at the test speed, and with a changed car
both envelopes, the per-direction change with its causes and the verdict
(``fourdof.analyses.envelope``, ``fourdof.analyses.envelope_compare``)."""

from __future__ import annotations

from ..analyses.envelope_metrics import envelope_metrics
from .elements import cards, esc, figure_html, para, section, table


def envelope_section(env, comparison=None) -> str:
    """The section for one envelope ``env`` (``Envelope``) or, with ``comparison``
    (``EnvelopeComparison``), for the base and the changed car."""
    m = envelope_metrics(env)
    v = env.speed_m_s
    n = len(env.limits)
    parts = [para(f"Each of {n} directions of combined acceleration (a_y = ρ cos θ, a_x = ρ sin θ; "
                  "θ = 0 cornering in a left turn, 90 drive, −90 braking) taken to its limit at "
                  f"{v:g} m/s, the same limit search as the sweep's (tolerance "
                  f"{env.settings.get('tolerance_g', 0):g} g), with the cause of each limit; "
                  f"{env.solves} solves.")]
    items = [("g-g area", f"{m['gg_area_g2']:.3f} g²"),
             ("braking limit (straight)", f"{m['max_braking_g']:.3f} g ({env.at(-90.0).cause.kind})"),
             ("drive limit (straight)", f"{m['max_drive_g']:.3f} g ({env.at(90.0).cause.kind})"),
             ("lateral limit (left)", f"{m['max_lateral_g']:.3f} g ({env.at(0.0).cause.kind})"),
             ("lateral at 0.5 g braking", f"{m['lateral_at_braking_g']:.3f} g")]
    parts.append(cards(items))
    if comparison is None:
        parts.append(figure_html(env.plot(), f"The g-g envelope at {v:g} m/s, each direction's "
                                 "limit coloured by its cause.", "g-g envelope"))
        rows = [[f"{d.theta_deg:.1f}", f"{d.ax_g:.3f}", f"{d.ay_g:.3f}", f"{d.rho_g:.3f}",
                 esc(d.cause.kind)] for d in env.limits]
        parts.append(table(["θ [deg]", "a_x [g]", "a_y [g]", "|a| [g]", "cause"], rows,
                           numeric_from=0))
    else:
        parts.append(para(comparison.verdict()))
        parts.append(figure_html(comparison.plot(), f"The g-g envelopes at {v:g} m/s: base "
                                 "(grey) and changed (black, its points coloured by cause).",
                                 "g-g envelopes, base and changed"))
        rows = []
        for r in comparison.rows():
            cause = (r["base_cause"] if not r["cause_changed"]
                     else f"{r['base_cause']} → {r['changed_cause']}")
            rows.append([f"{r['theta_deg']:.1f}", f"{r['base_rho_g']:.3f}",
                         f"{r['changed_rho_g']:.3f}", f"{r['change_g']:+.3f}", esc(cause)])
        parts.append(table(["θ [deg]", "base |a| [g]", "changed |a| [g]", "change [g]", "cause"],
                           rows, numeric_from=0))
    return section("gg", f"g-g envelope at {v:g} m/s", "\n".join(parts))
