"""Analyses built on the solver: ISO 4138 sweeps, setup comparison, sensitivity, yaw moment diagram.

Each analysis returns a result dataclass with ``to_dict()``, ``to_pandas()``
(tidy, one row per point, unit-suffixed columns) and ``plot()`` (a matplotlib
figure). See ``docs/analyses.md``.
"""

from __future__ import annotations

__all__ = ["SweepResult", "SweepSpec", "sweep"]

from .sweep import SweepResult, SweepSpec, sweep
