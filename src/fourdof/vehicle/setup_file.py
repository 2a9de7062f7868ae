"""A vehicle file that is a base car with overrides applied: the one writer of setup files.

The vehicle format has no include/base mechanism, so a setup file is a whole copy of the
base file with the changed keys set. The overrides are applied by the loader's own
``apply_overrides`` (per-side splits and alternative forms included, exactly the dict
``load_vehicle(base, overrides=...)`` builds), relative file references (``file``,
``file_left``, ``file_right``, ``hardpoints``) are rewritten for the new file's folder,
and a style-preserving copy of the base document (tomlkit) is brought into line with
that dict key by key, so the comments and layout of everything not changed survive. The
text is checked to parse back to exactly that dict; where the style-preserving copy
cannot hold it, the plain dict is written instead. Used by ``fourdof serve`` (save) and
``fourdof optimise`` (the chosen setup).
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import tomlkit

from ..errors import InputError
from .overrides import apply_overrides

#: keys whose string value is a path relative to the vehicle file
PATH_KEYS = frozenset({"file", "file_left", "file_right", "hardpoints"})


def _rebase(node: Any, src_dir: Path, out_dir: Path) -> Any:
    """``node`` with every relative file reference made relative to ``out_dir``."""
    if isinstance(node, Mapping):
        out = {}
        for k, v in node.items():
            if k in PATH_KEYS and isinstance(v, str) and not Path(v).is_absolute():
                out[k] = Path(os.path.relpath((src_dir / v).resolve(),
                                              out_dir.resolve())).as_posix()
            else:
                out[k] = _rebase(v, src_dir, out_dir)
        return out
    if isinstance(node, list):
        return [_rebase(v, src_dir, out_dir) for v in node]
    return node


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


def setup_text(base_file: str | Path, overrides: Mapping[str, Any], out_file: str | Path, *,
               header: str) -> tuple[str, dict[str, Any]]:
    """(TOML text of the base car with ``overrides`` applied for ``out_file``, its dict).

    ``header`` is the comment line(s) put first (each line starting with ``#``).
    """
    base = Path(base_file)
    base_text = base.read_text(encoding="utf-8")
    target = apply_overrides(tomllib.loads(base_text), dict(overrides), source=str(base))
    target = _rebase(target, base.resolve().parent, Path(out_file).resolve().parent)
    doc = tomlkit.parse(base_text)
    _sync(doc, target)
    head = header.rstrip("\n") + "\n"
    text = head + tomlkit.dumps(doc)
    if tomllib.loads(text) != target:  # pragma: no cover - a layout tomlkit cannot keep
        text = head + tomlkit.dumps(target)
    if tomllib.loads(text) != target:  # pragma: no cover
        raise InputError("the setup could not be written as TOML that reads back the same",
                         file=str(base))
    return text, target


def describe_edits(overrides: Mapping[str, Any]) -> str:
    """``key = value, ...`` in TOML notation, for a header line."""
    return ", ".join(f"{k} = {tomlkit.item(v).as_string()}" for k, v in overrides.items())
