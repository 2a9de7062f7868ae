"""Shared test configuration: the solver tests' car factory is importable everywhere."""

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "solver"))

REPO = HERE.parent
