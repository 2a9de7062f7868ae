"""Overrides: ``--set key=value`` on the command line and ``overrides={...}`` in the API.

An override sets one dotted key (``front.bar.bench_rate_N_per_m``) in the raw
TOML dict of a vehicle before it is built, so a bad key or value fails the
ordinary validation with the ordinary message. Missing tables are created.

Per-side expansion: a key path that steps into ``left`` or ``right`` of a
value given for both sides splits it first, so
``front.spring.left.rate_N_per_m=90000`` on a car with one ``[front.spring]``
table gives ``[front.spring.left]`` (changed) and ``[front.spring.right]``
(as before), and ``front.static_camber_deg.right=-2.5`` on
``static_camber_deg = -2`` gives ``{left = -2, right = -2.5}``.

Alternative forms: setting a key of one form of a quantity removes the other forms of
it from the same table (a bar's bench rate replaces its diameter/length description; a
spring's installation ratio replaces its inverse motion ratio), so a setup sweep works
whichever form the file used.
"""

from __future__ import annotations

import copy
import re
import tomllib
from collections.abc import Iterable, Mapping
from typing import Any

from ..errors import InputError

_SIDES = ("left", "right")
_KEY = re.compile(r"^[A-Za-z0-9_-]+(\.[A-Za-z0-9_-]+)*$")


def parse_value(text: str) -> Any:
    """Parse one ``--set`` value as a TOML value.

    Numbers, booleans, ``inf``, quoted strings, arrays and inline tables are
    read as TOML; anything that is not valid TOML (``450 lbf/in``) is kept as
    the string itself, so unit strings need no quotes.
    """
    t = text.strip()
    try:
        return tomllib.loads(f"v = {t}")["v"]
    except ValueError:  # TOMLDecodeError, or an integer too long for Python to read
        pass
    if len(t) >= 2 and t[0] == t[-1] and t[0] in "'\"":
        t = t[1:-1]
    return t


def parse_set_options(options: Iterable[str] | None) -> dict[str, Any]:
    """``["front.bar.bench_rate_N_per_m=12000", "front.spring.rate_N_per_m=450 lbf/in"]`` -> dict.

    Each item is ``key=value`` split at the first ``=``; the key is dotted,
    the value is parsed by :func:`parse_value`. Raises ``InputError`` on an
    item that is not ``key=value``. A later item for the same key wins.
    """
    out: dict[str, Any] = {}
    for item in options or ():
        if "=" not in item:
            raise InputError(f"--set '{item}': expected key=value, e.g. "
                             "front.spring.rate_N_per_m=450 lbf/in")
        key, value = item.split("=", 1)
        key = key.strip()
        if not _KEY.match(key):
            raise InputError(f"--set '{item}': '{key}' is not a dotted key such as "
                             "front.bar.bench_rate_N_per_m")
        if not value.strip():
            raise InputError(f"--set '{item}': no value after '='")
        out[key] = parse_value(value)
    return out


def _split_sides(value: Any) -> dict[str, Any]:
    """A value given for both sides as ``{left: ..., right: ...}`` (copies)."""
    return {"left": copy.deepcopy(value), "right": copy.deepcopy(value)}


def apply_overrides(data: Mapping[str, Any], overrides: Mapping[str, Any] | None,
                    *, source: str | None = None) -> dict[str, Any]:
    """A copy of ``data`` with every dotted key in ``overrides`` set (tables created).

    Only the tables on an override's path are copied (and the value set is a copy); every
    other table is shared with ``data``, which is never modified. Parsed TOML is treated
    as read-only from here on: nothing in the loader writes to it, and a batch of setups
    (``fourdof.setups``) rebuilds only the sections whose tables an override replaced.
    """
    out = dict(data)
    own = {id(out): out}  # the tables of ``out`` that are its own (safe to write to)
    for dotted, value in (overrides or {}).items():
        if not isinstance(dotted, str) or not _KEY.match(dotted):
            raise InputError(f"override key {dotted!r} is not a dotted key such as "
                             "front.bar.bench_rate_N_per_m", file=source)
        parts = dotted.split(".")
        node: dict[str, Any] = out
        for i, part in enumerate(parts[:-1]):
            nxt = parts[i + 1]
            child = node.get(part)
            if child is None:
                child = node[part] = {}
            elif nxt in _SIDES and not (isinstance(child, dict)
                                        and any(s in child for s in _SIDES)):
                # a both-sides value or table, stepped into one side: split it first
                child = node[part] = _split_sides(child)
            elif not isinstance(child, dict):
                raise InputError(
                    f"override '{dotted}': '{'.'.join(parts[: i + 1])}' is a value "
                    f"({child!r}), not a table", file=source, key=dotted)
            elif id(child) not in own:
                child = node[part] = dict(child)  # copied on the way to the key it edits
            own[id(child)] = child
            node = child
        _drop_alternatives(node, parts, parts[-1])
        node[parts[-1]] = copy.deepcopy(value)
    return out


# Keys that say the same thing in another form: an override in one form replaces the others
# in its table, so ``front.bar.bench_rate_N_per_m=12000`` works on a bar given by its diameter.
_ALTERNATIVES: dict[str, tuple[tuple[str, ...], ...]] = {
    "bar": (("bench_rate_N_per_m",),
            ("torsional_rate_N_m_per_deg", "arm_length_m"),
            ("diameter_m", "inner_diameter_m", "active_length_m", "arm_length_m",
             "shear_modulus_GPa")),
    "spring": (("installation_ratio",), ("motion_ratio_wheel_per_spring",)),
}


def _drop_alternatives(node: dict[str, Any], parts: list[str], key: str) -> None:
    table = next((p for p in reversed(parts[:-1]) if p not in _SIDES), None)
    forms = _ALTERNATIVES.get(table or "")
    if not forms:
        return
    mine = [f for f in forms if key in f]
    if not mine:
        return
    keep = set().union(*mine)
    for form in forms:
        for k in form:
            if k not in keep:
                node.pop(k, None)
