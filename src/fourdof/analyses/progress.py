"""The progress bar of sweeps, grids and sensitivity runs: tqdm, on stderr.

A thin adapter that keeps the analyses' small interface (``Progress(total, label)``,
``update(n, note)``, ``close()``, ``make_progress``) on top of tqdm, the ecosystem's
standard bar (rate, elapsed and remaining time). It draws only when the stream is a
terminal (``isatty()``) and only after the work has taken longer than ``delay_s``
(0.5 s by default), so fast runs and pipes/CI logs stay clean. ``total=None`` gives a
counter without a bar.

Usage::

    with Progress(81, "sensitivity") as bar:
        for ...:
            bar.update(1, note="0.82 g")
"""

from __future__ import annotations

import sys
from typing import TextIO

from tqdm.auto import tqdm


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
        self.count = 0
        self.note = ""
        bar = "{bar:" + str(width) + "}"
        fmt = ("{desc} [" + bar + "] {n_fmt}/{total_fmt} {elapsed} (eta {remaining}){postfix}"
               if total else "{desc} {n_fmt} {elapsed}{postfix}")
        self._bar = tqdm(total=total, desc=label, file=self.stream, disable=not enabled,
                         delay=delay_s, mininterval=0.1, ascii=" #", bar_format=fmt, leave=True,
                         dynamic_ncols=False)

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
            self._bar.set_postfix_str(note, refresh=False)
        self._bar.update(n)

    def close(self) -> None:
        """Finish the line (only if something was drawn)."""
        self._bar.close()


def make_progress(progress: bool | Progress | None, total: int | None, label: str) -> Progress:
    """A Progress from a flag (True: draw when stderr is a terminal; False/None: silent)."""
    if isinstance(progress, Progress):
        return progress
    return Progress(total, label, enabled=None if progress else False)
