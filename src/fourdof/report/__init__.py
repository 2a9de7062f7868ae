"""The HTML report (``fourdof report``): see ``fourdof.report.html``."""

from __future__ import annotations

__all__ = ["Report", "build_report"]

from .html import Report, build_report
