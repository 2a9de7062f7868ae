"""Readers of the vehicle file's shared table forms, for the loader and the elements that read
their own tables (``fourdof.springs``' linkage elements, ``read_table``).

* ``side_tables``: a per-side table, ``[x.name]`` for both sides or ``[x.name.left]`` +
  ``[x.name.right]`` (nothing is mirrored);
* ``one_of``: exactly one of several keys;
* ``installation_ratio``: ``installation_ratio`` (element travel per wheel travel) or its
  inverse, a motion ratio.

Every error is one sentence naming the file and the key (``fourdof.config.Section``).
"""

from __future__ import annotations

from typing import Any

from ..config import Section
from ..errors import InputError

SIDES = ("left", "right")


def is_side_dict(v: Any) -> bool:
    """True for a per-side value ``{left = a, right = b}`` (or one of the two)."""
    return isinstance(v, dict) and bool(v) and set(v) <= set(SIDES)


def _resolve_side(data: dict[str, Any], side: str, sec: Section, name: str) -> dict[str, Any]:
    out = {}
    for k, v in data.items():
        if is_side_dict(v):
            if len(v) != 2:
                missing = "right" if "left" in v else "left"
                raise InputError(f"missing '{missing}': a per-side value needs both left and "
                                 "right", file=sec.file, key=f"{sec.key(name)}.{k}")
            v = v[side]
        out[k] = v
    return out


def side_tables(sec: Section, name: str, *, required: bool
                ) -> tuple[Section, Section] | None:
    """A per-side table: ``[x.name]`` for both sides, or ``[x.name.left]`` + ``[x.name.right]``.

    Inside a both-sides table, a value ``{left = a, right = b}`` is split per side.
    """
    raw = sec.raw(name, None)
    key = sec.key(name)
    if raw is None:
        if required:
            raise sec.error(name, f"missing; give [{key}] for both sides, or [{key}.left] "
                            f"and [{key}.right]")
        return None
    if not isinstance(raw, dict):
        raise sec.error(name, f"found {raw!r}, expected a table [{key}]")
    sided = [s for s in SIDES if s in raw]
    if sided and any(isinstance(raw[s], dict) for s in sided):
        others = [k for k in raw if k not in SIDES]
        if others:
            raise InputError(f"give either [{key}] for both sides or [{key}.left] and "
                             f"[{key}.right], not both (found '{others[0]}' beside "
                             f"[{key}.{sided[0]}])", file=sec.file, key=f"{key}.{others[0]}")
        if len(sided) < 2:
            missing = "right" if sided[0] == "left" else "left"
            raise InputError(f"missing; [{key}.{sided[0]}] is given, so [{key}.{missing}] is "
                             "required too (nothing is mirrored)", file=sec.file,
                             key=f"{key}.{missing}")
        return (sec.child(raw["left"], f"{key}.left"), sec.child(raw["right"], f"{key}.right"))
    return (sec.child(_resolve_side(raw, "left", sec, name), key),
            sec.child(_resolve_side(raw, "right", sec, name), key))


def one_of(sec: Section, names: tuple[str, ...], *, required: bool, **kw: Any) -> float | None:
    """The value of exactly one of ``names`` (error if several; if none and required)."""
    present = [n for n in names if sec.has(n)]
    for n in names:
        sec.raw(n, None)
    if len(present) > 1:
        raise sec.error(present[1], f"give only one of {', '.join(names)}")
    if not present:
        if required:
            raise sec.error(names[0], f"missing; give one of {', '.join(names)}")
        return None
    return sec.number(present[0], **kw)


def installation_ratio(sec: Section, inverse: str, *, required: bool) -> float | None:
    """``installation_ratio`` (element travel / wheel travel) or its inverse (IR = 1/MR)."""
    v = one_of(sec, ("installation_ratio", inverse), required=required, positive=True)
    if v is not None and sec.has(inverse):
        v = 1.0 / v
    return v
