"""Writing a chosen setup as a vehicle file the other commands read.

The text comes from ``fourdof.vehicle.setup_file`` (the one writer of setup files: the
base car with the overrides applied by the loader's own ``apply_overrides``, comments
kept, file references rewritten for the new file's folder), with a header naming the
base file and the changed keys. The file is written atomically and then checked: it
must load back and solve to exactly the state of the base car with the overrides.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import FourDofError
from ..io import write_atomic
from ..vehicle.setup_file import describe_edits, setup_text


def write_setup(base_path: str | Path, overrides: Mapping[str, Any], out_path: str | Path, *,
                base_overrides: Mapping[str, Any] | None = None) -> Path:
    """Write the setup file atomically and check it solves exactly as base + overrides."""
    merged = {**dict(base_overrides or {}), **dict(overrides)}
    header = (f"# Written by 'fourdof optimise': {Path(base_path).name} with: "
              f"{describe_edits(merged)}")
    text, _ = setup_text(base_path, merged, out_path, header=header)
    out = write_atomic(out_path, text)
    check_round_trip(base_path, merged, out)
    return out


def check_round_trip(base_path: str | Path, overrides: Mapping[str, Any], written: str | Path,
                     *, ay_m_s2: float = 4.0, radius_m: float = 50.0) -> None:
    """Raise FourDofError unless ``written`` solves to the same state as base + overrides."""
    import numpy as np

    from ..solver import solve
    from ..vehicle.loader import load_vehicle

    a = load_vehicle(base_path, overrides=dict(overrides) or None)
    b = load_vehicle(written)
    ra = solve(a, ay=ay_m_s2, radius=radius_m, raise_on_failure=False)
    rb = solve(b, ay=ay_m_s2, radius=radius_m, raise_on_failure=False)
    if not np.array_equal(np.asarray(ra.state), np.asarray(rb.state)):
        raise FourDofError(f"the written setup {written} does not solve like {base_path} with its "
                           "overrides (a bug: please report it)")
