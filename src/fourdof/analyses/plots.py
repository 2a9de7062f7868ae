"""Figures of the analyses (matplotlib, Agg backend; the caller closes or saves them)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from ..conventions import CORNERS

PART_STYLE = {"geometric": ":", "elastic": "-", "unsprung": "-."}


def _finish(ax, ylabel: str, title: str) -> None:
    ax.set_xlabel("lateral acceleration [g]")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)


def sweep_figure(sweeps: list, labels: list[str] | None = None):
    """2 x 2: steer and understeer angle, roll, wheel loads, load-transfer split vs ay."""
    labels = labels or [s.vehicle for s in sweeps]
    fig, axs = plt.subplots(2, 2, figsize=(11, 8))
    single = len(sweeps) == 1
    for k, (sw, lab) in enumerate(zip(sweeps, labels)):
        ay = sw.ay_g
        col = f"C{k}"
        pfx = "" if single else f"{lab}: "
        ax = axs[0, 0]
        ax.plot(ay, [p.body["steer_deg"] for p in sw.points], "-", color=col, label=f"{pfx}steer δ")
        ax.plot(ay, sw.local["understeer_angle_deg"], "--", color=col,
                label=f"{pfx}understeer angle δ − L/R")
        ax = axs[0, 1]
        ax.plot(ay, [p.body["roll_front_deg"] for p in sw.points], "-", color=col,
                label=f"{pfx}front")
        ax.plot(ay, [p.body["roll_rear_deg"] for p in sw.points], "--", color=col,
                label=f"{pfx}rear")
        ax = axs[1, 0]
        for j, c in enumerate(CORNERS):
            ax.plot(ay, [p.corners[c]["normal_load_N"] for p in sw.points],
                    ["-", "--", "-.", ":"][j], color=col if not single else f"C{j}",
                    label=f"{pfx}{c}")
        ax = axs[1, 1]
        if single:
            for i, axle in enumerate(("front", "rear")):
                for part, ls in PART_STYLE.items():
                    ax.plot(ay, [p.axles[axle]["load_transfer_N"][part] for p in sw.points], ls,
                            color=f"C{i}", label=f"{axle} {part}")
                ax.plot(ay, [p.axles[axle]["load_transfer_N"]["total"] for p in sw.points], "-",
                        lw=2.2, color=f"C{i}", label=f"{axle} total")
            tw = ax.twinx()
            tw.plot(ay, 100 * sw.local["lateral_load_transfer_front_share"], color="k", lw=1,
                    label="front share")
            tw.set_ylabel("front share of lateral load transfer [%]")
            lo, hi = tw.get_ylim()
            if hi - lo < 4:
                mid = 0.5 * (lo + hi)
                tw.set_ylim(mid - 2, mid + 2)
            tw.legend(loc="lower right", fontsize=7)
        else:
            ax.plot(ay, 100 * sw.local["lateral_load_transfer_front_share"], color=col, label=lab)
        lim = sw.limit["lateral_acceleration_g"]
        for a in axs.flat:
            a.axvline(lim, color=col, lw=0.7, ls=":")
    _finish(axs[0, 0], "angle [deg] (road wheel)", "steer vs lateral acceleration")
    _finish(axs[0, 1], "roll angle [deg]", "roll (left turn: +)")
    _finish(axs[1, 0], "wheel load [N]", "wheel loads")
    if single:
        _finish(axs[1, 1], "load transfer per axle [N]",
                "lateral load transfer: geometric / elastic / unsprung")
    else:
        _finish(axs[1, 1], "front share [%]", "front share of lateral load transfer")
    for a in axs.flat:
        a.legend(fontsize=7, loc="best")
    title = sweeps[0].spec.describe()
    fig.suptitle(f"{' vs '.join(labels)}: {title} (dotted: limit)", fontsize=11)
    fig.tight_layout()
    return fig


def line_panels(x: np.ndarray, panels: list[tuple[str, np.ndarray]], xlabel: str, title: str):
    """A row of small line plots of several metrics against one parameter."""
    fig, axs = plt.subplots(1, len(panels), figsize=(4.0 * len(panels), 3.6))
    axs = np.atleast_1d(axs)
    for ax, (name, y) in zip(axs, panels):
        ax.plot(x, y, "o-")
        ax.set_xlabel(xlabel)
        ax.set_title(name, fontsize=10)
        ax.grid(alpha=0.3)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig


def map_panels(x: np.ndarray, y: np.ndarray, panels: list[tuple[str, np.ndarray]], xlabel: str,
               ylabel: str, title: str):
    """Colour maps of several metrics over a 2-D parameter grid (values annotated)."""
    fig, axs = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.0))
    axs = np.atleast_1d(axs)
    for ax, (name, z) in zip(axs, panels):
        m = np.ma.masked_invalid(z)
        pc = ax.pcolormesh(x, y, m.T, shading="nearest", cmap="viridis")
        fig.colorbar(pc, ax=ax)
        if z.size <= 100:
            for i, xv in enumerate(x):
                for j, yv in enumerate(y):
                    if np.isfinite(z[i, j]):
                        ax.text(xv, yv, f"{z[i, j]:.3g}", ha="center", va="center", fontsize=6,
                                color="w")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(name, fontsize=10)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig
