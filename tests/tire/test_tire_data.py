"""The repository's own tyre test data: every file listed in tests/data/SOURCES.md is present
and has the sha256 written there."""

from __future__ import annotations

import hashlib
import re

from tire_paths import DATA_NAMES, DATA_TIRES


def _listed() -> dict[str, str]:
    text = (DATA_TIRES / "SOURCES.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| `([^`]+\.tir)` \|.*?\| `([0-9a-f]{64})` \|", text, flags=re.M)
    return dict(rows)


def test_every_data_file_is_listed_with_its_checksum():
    listed = _listed()
    assert set(listed) == set(DATA_NAMES)
    on_disk = {p.name for p in DATA_TIRES.glob("*.tir")}
    assert on_disk == set(DATA_NAMES)
    for name, digest in listed.items():
        assert hashlib.sha256((DATA_TIRES / name).read_bytes()).hexdigest() == digest, name
