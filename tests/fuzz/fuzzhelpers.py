"""Helpers of the property-based suites: settings, a small TOML writer, leaf paths of a dict."""

from __future__ import annotations

import json
import math
from typing import Any

from hypothesis import HealthCheck, settings

#: make test: a fixed, small sample (derandomized: the same examples on every run)
FAST = settings(derandomize=True, database=None, deadline=None, max_examples=60,
                suppress_health_check=[HealthCheck.too_slow])
#: make fuzz: the same properties with many more examples (still a fixed seed)
LARGE = settings(derandomize=True, database=None, deadline=None, max_examples=1500,
                 suppress_health_check=[HealthCheck.too_slow])


def toml_value(v: Any) -> str:
    """``v`` as a TOML value (numbers, NaN/inf, strings, booleans, arrays, inline tables)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a TOML basic string
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def dump_toml(data: dict[str, Any]) -> str:
    """A TOML document of ``data``: scalars first, then one [table] per nested dict."""
    lines: list[str] = []

    def table(d: dict[str, Any], path: list[str]) -> None:
        subs = {k: v for k, v in d.items() if isinstance(v, dict)}
        if path:
            lines.append("[" + ".".join(json.dumps(p) for p in path) + "]")
        for k, v in d.items():
            if k not in subs:
                lines.append(f"{json.dumps(k)} = {toml_value(v)}")
        for k, v in subs.items():
            table(v, [*path, k])

    table(data, [])
    return "\n".join(lines) + "\n"


def leaf_paths(d: dict[str, Any], prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    """Every path to a non-table value in ``d``."""
    out: list[tuple[str, ...]] = []
    for k, v in d.items():
        if isinstance(v, dict):
            out.extend(leaf_paths(v, (*prefix, k)))
        else:
            out.append((*prefix, k))
    return out


def table_paths(d: dict[str, Any], prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    """Every path to a table in ``d`` (the root is ``()``)."""
    out = [prefix]
    for k, v in d.items():
        if isinstance(v, dict):
            out.extend(table_paths(v, (*prefix, k)))
    return out


def get_parent(d: dict[str, Any], path: tuple[str, ...]) -> dict[str, Any]:
    for p in path[:-1]:
        d = d[p]
    return d


def all_floats(obj: Any, where: str = ""):
    """Yield (path, value) for every float inside a JSON-like object."""
    if isinstance(obj, float):
        yield where, obj
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from all_floats(v, f"{where}.{k}" if where else str(k))
    elif isinstance(obj, list | tuple):
        for i, v in enumerate(obj):
            yield from all_floats(v, f"{where}[{i}]")
