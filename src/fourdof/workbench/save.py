"""Saving an edited setup as a new vehicle TOML beside the base file.

The vehicle loader has no include/base mechanism, so the saved file is a
whole copy of the base file with the edited keys set. It is produced by
applying the same overrides the solver used (``apply_overrides``: per-side
splits and alternative forms included) to the raw dict, then bringing a
style-preserving copy of the base document (tomlkit) into line with that
dict key by key, so comments and layout of everything not edited survive.
The text is checked to parse back to exactly the overridden dict (and to
load) before it is written; if the style-preserving copy does not round-trip,
the plain dict is written instead. Because the file sits in the base's folder,
its relative references (tyre, hardpoint and table files) stay valid.

Where a file may go: a plain file name ending ``.toml`` in the base car's
folder (no separators, no ``..``, not hidden); an existing file, the base
included, is replaced only when the caller confirms.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import tomlkit

from ..errors import InputError
from ..io import write_atomic
from ..vehicle.loader import load_vehicle_data
from ..vehicle.overrides import apply_overrides

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,120}\.toml$")


def target_path(base_file: str | Path, name: str) -> Path:
    """The file ``name`` in the base car's folder; refuses anything that would leave it."""
    folder = Path(base_file).resolve().parent
    if not isinstance(name, str) or not _NAME.match(name) or ".." in name:
        raise InputError(f"save name {name!r}: expected a plain file name ending in .toml "
                         "(letters, digits, '_', '-', '.'), saved in the base car's folder",
                         key="save")
    target = (folder / name).resolve()
    if target.parent != folder:
        raise InputError(f"save name {name!r} would leave the car's folder", key="save")
    return target


def _item(value: Any, *, inline: bool = False) -> Any:
    """A tomlkit value for a new plain value: a table (``[a.b]``), or an inline table where it
    replaces a value (a both-sides number split into ``{left = .., right = ..}``)."""
    if isinstance(value, Mapping):
        t = tomlkit.inline_table() if inline else tomlkit.table()
        for k, v in value.items():
            t[k] = _item(v, inline=inline)
        return t
    return value


def _plain(item: Any) -> Any:
    return item.unwrap() if hasattr(item, "unwrap") else item


def _sync(node: Any, target: Mapping[str, Any]) -> None:
    """Make the tomlkit container ``node`` equal to ``target``, touching only what differs."""
    for k in [k for k in node if k not in target]:
        del node[k]
    for k, v in target.items():
        cur = node.get(k) if k in node else None
        if cur is not None and isinstance(v, Mapping) and isinstance(cur, Mapping):
            _sync(cur, v)
        elif cur is None or _plain(cur) != v or type(_plain(cur)) is not type(v):
            node[k] = _item(v, inline=cur is not None and not isinstance(cur, Mapping))


def edited_text(base_text: str, overrides: Mapping[str, Any], *, base_name: str,
                source: str) -> tuple[str, dict[str, Any]]:
    """(TOML text of the base with ``overrides`` applied, the dict it parses to)."""
    base = tomllib.loads(base_text)
    target = apply_overrides(base, overrides, source=source)
    doc = tomlkit.parse(base_text)
    _sync(doc, target)
    edits = ", ".join(f"{k} = {tomlkit.item(v).as_string()}" for k, v in overrides.items())
    header = (f"# Saved by 'fourdof serve' from {base_name}"
              + (f" with: {edits}" if edits else " (no edits)") + "\n")
    text = header + tomlkit.dumps(doc)
    if tomllib.loads(text) != target:  # pragma: no cover - a layout tomlkit cannot keep
        text = header + tomlkit.dumps(target)
    if tomllib.loads(text) != target:  # pragma: no cover
        raise InputError("the edited setup could not be written as TOML that reads back the same",
                         file=source)
    return text, target


def save_setup(base_file: str | Path, name: str, overrides: Mapping[str, Any], *,
               overwrite: bool = False) -> Path:
    """Write the base car with ``overrides`` as ``name`` in its folder; returns the path.

    The text is validated by the vehicle loader before anything is written
    (a bad value raises its ``InputError`` and writes nothing). An existing
    file is replaced only with ``overwrite=True``; the write is atomic.
    """
    base = Path(base_file).resolve()
    target = target_path(base, name)
    if target.exists() and not overwrite:
        what = "the base file" if target == base else "an existing file"
        raise InputError(f"'{name}' is {what}: confirm to overwrite it, or choose another name",
                         key="save")
    text, raw = edited_text(base.read_text(encoding="utf-8"), overrides, base_name=base.name,
                            source=str(base))
    load_vehicle_data(raw, source=str(target), base_dir=target.parent)
    return write_atomic(target, text)
