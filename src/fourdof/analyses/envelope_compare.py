"""Two cars' g-g envelopes at one speed, compared direction by direction with the cause of
each limit: the audit of how a change moves the envelope and why.

For each direction θ [deg] (``fourdof.analyses.envelope``: a_y = ρ cos θ, a_x = ρ sin θ) the
comparison gives both limits ρ [g], their change, and both causes; a direction whose cause
changed is where the change moved *which* limit the car meets there, not only how far it is.
The figures of merit (``fourdof.analyses.envelope_metrics``) are compared as base, changed and
change. The verdict sentence names the change of area, of the braking, lateral and drive
limits, and the directions whose cause changed; a change smaller than ``DEAD_BAND_G`` [g]
(the limit search's own tolerance, four times over) is "no change".
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..sweep_ranges import TOLERANCE_G
from .envelope import Envelope, _draw, gg_envelope
from .envelope_metrics import envelope_metrics

#: a limit change below this [g] is reported as none (four limit-search tolerances)
DEAD_BAND_G = 4.0 * TOLERANCE_G
#: an area change below this [g^2] is reported as none
DEAD_BAND_AREA_G2 = 1e-3


@dataclass
class EnvelopeComparison:
    """base and changed :class:`Envelope` at the same speed and directions; ``braking_g`` the
    braking [g] of ``lateral_at_braking_g``; ``changes`` the changed keys (for the text)."""

    base: Envelope
    changed: Envelope
    braking_g: float = 0.5
    changes: dict[str, Any] = field(default_factory=dict)

    def rows(self) -> list[dict[str, Any]]:
        """One row per direction: θ, both limits and causes, the change."""
        out = []
        for b, c in zip(self.base.limits, self.changed.limits, strict=True):
            out.append({"theta_deg": b.theta_deg, "base_rho_g": b.rho_g,
                        "changed_rho_g": c.rho_g, "change_g": c.rho_g - b.rho_g,
                        "base_cause": b.cause.kind, "changed_cause": c.cause.kind,
                        "cause_changed": b.cause.kind != c.cause.kind})
        return out

    def metrics(self) -> dict[str, dict[str, float]]:
        """Each figure of merit: {base, changed, change}."""
        mb = envelope_metrics(self.base, self.braking_g)
        mc = envelope_metrics(self.changed, self.braking_g)
        return {k: {"base": mb[k], "changed": mc[k], "change": mc[k] - mb[k]} for k in mb}

    def verdict(self) -> str:
        """One sentence: what the change does to the envelope at this speed, and where the
        cause of the limit moved."""
        m = self.metrics()
        parts = []
        da = m["gg_area_g2"]["change"]
        parts.append("no change of the g-g area" if abs(da) < DEAD_BAND_AREA_G2 else
                     f"{'grows' if da > 0 else 'shrinks'} the g-g area by {abs(da):.3f} g^2 "
                     f"({100 * da / m['gg_area_g2']['base']:+.1f} %)")
        for key, what in (("max_braking_g", "braking"), ("max_lateral_g", "lateral"),
                          ("max_drive_g", "drive")):
            d = m[key]["change"]
            parts.append(f"{what} {'unchanged' if abs(d) < DEAD_BAND_G else f'{d:+.3f} g'}")
        moved = [r for r in self.rows() if r["cause_changed"]]
        tail = ("; the cause of the limit changes at " + ", ".join(
            f"{r['theta_deg']:g} deg ({r['base_cause']} -> {r['changed_cause']})"
            for r in moved[:4]) + (f" and {len(moved) - 4} more" if len(moved) > 4 else "")
            if moved else "; every direction keeps its cause")
        return (f"At {self.base.speed_m_s:g} m/s the change " + parts[0] + ", "
                + ", ".join(parts[1:]) + tail + ".")

    def to_dict(self) -> dict[str, Any]:
        return {"speed_m_s": self.base.speed_m_s, "changes": dict(self.changes),
                "verdict": self.verdict(), "metrics": self.metrics(), "directions": self.rows(),
                "base": self.base.to_dict(), "changed": self.changed.to_dict()}

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame(self.rows())

    def table(self) -> str:
        changes = ", ".join(f"{k}={v}" for k, v in self.changes.items())
        lines = [f"g-g envelope at {self.base.speed_m_s:g} m/s: {self.base.vehicle} -> "
                 f"{self.changed.vehicle}" + (f" ({changes})" if changes else ""), "",
                 f"  {'θ [deg]':>8s} {'base [g]':>9s} {'changed':>9s} {'change':>8s}  cause"]
        for r in self.rows():
            cause = (r["base_cause"] if not r["cause_changed"] else
                     f"{r['base_cause']} -> {r['changed_cause']}")
            lines.append(f"  {r['theta_deg']:8.1f} {r['base_rho_g']:9.3f} {r['changed_rho_g']:9.3f}"
                         f" {r['change_g']:+8.3f}  {cause}")
        lines.append("")
        for k, v in self.metrics().items():
            lines.append(f"  {k:22s} {v['base']:9.3f} -> {v['changed']:9.3f} ({v['change']:+.3f})")
        lines += ["", self.verdict()]
        return "\n".join(lines)

    def summary(self) -> str:
        return self.table()

    def plot(self):
        """Both envelopes (base grey, changed black), the changed car's points by cause."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7.5, 7))
        _draw(ax, self.base, "0.6", label="base", points=False)
        _draw(ax, self.changed, "k", label="changed")
        ax.set_title(f"g-g at {self.base.speed_m_s:g} m/s: base (grey) and changed (black)",
                     fontsize=10)
        ax.legend(fontsize=8, loc="best")
        fig.tight_layout()
        return fig


def compare_envelopes(base, changed, speed_m_s: float, directions: int = 24, *, options=None,
                      braking_g: float = 0.5, changes: dict | None = None,
                      progress=None) -> EnvelopeComparison:
    """The two cars' envelopes at ``speed_m_s`` [m/s] over the same ``directions``, compared
    (module docstring)."""
    eb = gg_envelope(base, speed_m_s, directions, options=options, progress=progress)
    ec = gg_envelope(changed, speed_m_s, directions, options=options, progress=progress)
    return EnvelopeComparison(eb, ec, braking_g=braking_g, changes=dict(changes or {}))
