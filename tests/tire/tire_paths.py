"""Shared fixtures for the tyre tests: where the shared .tir files and the examples are."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SHARED_TIRES = REPO.parent / "shared" / "tires"
EXAMPLE_TIRES = REPO / "examples" / "tires"
SHARED_NAMES = ("MagicFormula61_Parameters.tir", "MagicFormula62_Parameters.tir",
                "MagicFormula52_Parameters.tir", "reference_tire_tvd3.tir",
                "FSAE_Defaults.tir", "Generic_Pac02Tire.tir")
EXAMPLE_NAMES = ("ff_front_treaded.tir", "ff_rear_treaded.tir", "indy_front_slick.tir",
                 "indy_rear_slick.tir", "gt_slick.tir", "cup_radial.tir")


def shared(name: str) -> Path:
    p = SHARED_TIRES / name
    if not p.exists():
        pytest.skip(f"shared tyre file {p} not present")
    return p
