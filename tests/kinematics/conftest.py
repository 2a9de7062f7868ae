"""Fixtures for the kinematics tests (helpers are in kinhelpers.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
from kinhelpers import EXAMPLES


@pytest.fixture
def example_dir() -> Path:
    return EXAMPLES
