"""A tiny progress bar on stderr for sweeps, grids and sensitivity runs.

It draws only when the stream is a terminal (``isatty()``) and only after the
work has taken longer than ``delay_s`` (0.5 s by default), so fast runs and
pipes/CI logs stay clean. ``total=None`` gives a counter without a bar.

Usage::

    with Progress(81, "sensitivity") as bar:
        for ...:
            bar.update(1, note="0.82 g")
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Progress of ``total`` units of work (or an open-ended count when ``total`` is None)."""

    def __init__(self, total: int | None, label: str = "", *, stream: TextIO | None = None,
                 enabled: bool | None = None, delay_s: float = 0.5, width: int = 30) -> None:
        self.total = total
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            try:
                enabled = bool(self.stream.isatty())
            except (AttributeError, ValueError):
                enabled = False
        self.enabled = enabled
        self.delay_s = delay_s
        self.width = width
        self.count = 0
        self.note = ""
        self._t0 = time.perf_counter()
        self._last_draw = 0.0
        self._drawn = False

    # -- context manager ------------------------------------------------------------
    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- updates --------------------------------------------------------------------
    def update(self, n: int = 1, note: str | None = None) -> None:
        """Advance by ``n`` units; ``note`` is a short text shown after the bar."""
        self.count += n
        if note is not None:
            self.note = note
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self._t0 < self.delay_s or now - self._last_draw < 0.1:
            return
        self._last_draw = now
        self._draw(now)

    def _draw(self, now: float) -> None:
        el = now - self._t0
        if self.total:
            frac = min(self.count / self.total, 1.0)
            fill = round(frac * self.width)
            bar = "#" * fill + "-" * (self.width - fill)
            eta = el / frac - el if frac > 0 else 0.0
            text = (f"\r{self.label} [{bar}] {self.count}/{self.total} "
                    f"{el:5.1f} s (eta {eta:4.1f} s) {self.note}")
        else:
            text = f"\r{self.label} {self.count} {el:5.1f} s {self.note}"
        self.stream.write(text[:200].ljust(80))
        self.stream.flush()
        self._drawn = True

    def close(self) -> None:
        """Finish the line (only if something was drawn)."""
        if self._drawn:
            self._draw(time.perf_counter())
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False


def make_progress(progress: bool | Progress | None, total: int | None, label: str) -> Progress:
    """A Progress from a flag (True: draw when stderr is a terminal; False/None: silent)."""
    if isinstance(progress, Progress):
        return progress
    return Progress(total, label, enabled=None if progress else False)
