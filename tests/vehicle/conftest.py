"""Fixtures of the vehicle-file tests: the minimal example car, written and edited in tmp_path."""

from __future__ import annotations

from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "minimal" / "vehicle.toml"


def edit(text: str, old: str, new: str) -> str:
    """Replace ``old`` (which must be present exactly once) by ``new``."""
    assert text.count(old) == 1, f"{old!r} is not in the minimal car exactly once"
    return text.replace(old, new)


@pytest.fixture
def minimal_text() -> str:
    return EXAMPLE.read_text(encoding="utf-8")


@pytest.fixture
def write_car(tmp_path):
    """``write_car(text, name="car.toml") -> Path`` of the written file."""

    def _write(text: str, name: str = "car.toml") -> Path:
        p = tmp_path / name
        p.write_text(text, encoding="utf-8")
        return p

    return _write


@pytest.fixture
def car_with(minimal_text, write_car):
    """``car_with((old, new), ...) -> Path``: the minimal car with text edits."""

    def _car(*edits: tuple[str, str]) -> Path:
        text = minimal_text
        for old, new in edits:
            text = edit(text, old, new)
        return write_car(text)

    return _car
