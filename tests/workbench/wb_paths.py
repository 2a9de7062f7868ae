"""Shared helpers of the workbench tests: a private copy of an example car folder."""

from __future__ import annotations

import shutil
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def copy_car(tmp_path: Path, car: str = "formula_ford_a") -> Path:
    """Copy examples/<car> and the tyre/hardpoint folders it refers to; return its vehicle.toml.

    The copy keeps the layout (``examples/<car>/vehicle.toml`` next to ``examples/tires`` and
    ``examples/hardpoints``), so the file's relative references stay valid and a test that
    saves a setup writes into its own temporary folder, never into the repository.
    """
    root = tmp_path / "examples"
    for sub in (car, "tires", "hardpoints"):
        shutil.copytree(EXAMPLES / sub, root / sub)
    return root / car / "vehicle.toml"
