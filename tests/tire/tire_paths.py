"""Where the tyre tests' .tir files are: the repository's own test data and the examples.

``tests/data/`` holds the public reference files whose licence allows a copy (origin, commit,
sha256 and licence in ``tests/data/SOURCES.md``) and the book's reference tyre written out by
the project. They are part of the repository, so no test skips for a missing file.
"""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
DATA_TIRES = REPO / "tests" / "data"
EXAMPLE_TIRES = REPO / "examples" / "tires"
DATA_NAMES = ("MagicFormula61_Parameters.tir", "MagicFormula62_Parameters.tir",
              "MagicFormula52_Parameters.tir", "tvd3_appendix3.tir", "Generic_Pac02Tire.tir")
EXAMPLE_NAMES = ("ff_front_treaded.tir", "ff_rear_treaded.tir", "indy_front_slick.tir",
                 "indy_rear_slick.tir", "gt_slick.tir", "cup_radial.tir")


def data(name: str) -> Path:
    """The test-data file ``name`` (it is in the repository: a missing one is an error)."""
    p = DATA_TIRES / name
    if not p.is_file():
        raise FileNotFoundError(f"test data file {p} is missing from the repository")
    return p
