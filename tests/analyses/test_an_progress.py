"""The progress bar draws on a terminal only, after its delay."""

from __future__ import annotations

import io

from fourdof.analyses.progress import Progress, make_progress


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_draws_on_a_terminal():
    s = _Tty()
    with Progress(10, "work", stream=s, delay_s=0.0) as bar:
        for _ in range(10):
            bar._last_draw = 0.0
            bar.update(1, note="x")
    out = s.getvalue()
    assert "work [" in out and "10/10" in out and out.endswith("\n")


def test_silent_off_a_terminal():
    s = io.StringIO()
    with Progress(None, "work", stream=s, delay_s=0.0) as bar:
        bar.update(3)
    assert s.getvalue() == ""
    assert not make_progress(False, 3, "x").enabled
