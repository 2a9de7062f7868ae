"""Writing a chosen setup as a vehicle file the other commands read.

The vehicle format has no include/base mechanism, so the file written is a full copy of
the base car's data with the overrides applied by the loader's own ``apply_overrides``
(the same dict ``load_vehicle(base, overrides=...)`` builds from), serialised with
``tomli_w``, with a header naming the base file and the changed keys. File references
(``file``, ``file_left``, ``file_right``, ``hardpoints``) are rewritten relative to the
new file's folder. The file is written atomically and then checked: it must load back
and solve to exactly the state of the base car with the overrides.
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import FourDofError
from ..io import write_atomic

_PATH_KEYS = frozenset({"file", "file_left", "file_right", "hardpoints"})


def _rebase(node: Any, src_dir: Path, out_dir: Path) -> Any:
    if isinstance(node, dict):
        out = {}
        for k, v in node.items():
            if k in _PATH_KEYS and isinstance(v, str) and not Path(v).is_absolute():
                out[k] = Path(os.path.relpath((src_dir / v).resolve(), out_dir.resolve())).as_posix()
            else:
                out[k] = _rebase(v, src_dir, out_dir)
        return out
    if isinstance(node, list):
        return [_rebase(v, src_dir, out_dir) for v in node]
    return node


def setup_toml(base_path: str | Path, overrides: Mapping[str, Any], out_path: str | Path) -> str:
    """The text of the base car with ``overrides`` applied, paths relative to ``out_path``."""
    import tomli_w

    from ..vehicle.overrides import apply_overrides

    base = Path(base_path)
    data = tomllib.loads(base.read_text(encoding="utf-8"))
    data = apply_overrides(data, dict(overrides), source=str(base))
    data = _rebase(data, base.parent, Path(out_path).parent)
    lines = [f"# Written by fourdof: {base.name} with these changes (a full copy of its data; "
             "the comments of the original are not kept)."]
    lines += [f"#   {k} = {v!r}" for k, v in overrides.items()]
    return "\n".join(lines) + "\n\n" + tomli_w.dumps(data)


def write_setup(base_path: str | Path, overrides: Mapping[str, Any], out_path: str | Path, *,
                base_overrides: Mapping[str, Any] | None = None) -> Path:
    """Write the setup file atomically and check it solves exactly as base + overrides."""
    merged = {**dict(base_overrides or {}), **dict(overrides)}
    out = write_atomic(out_path, setup_toml(base_path, merged, out_path))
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
