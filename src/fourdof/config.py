"""Reading validated sections of a vehicle file (or any TOML) with units and clear errors.

Every builder (tyre, kinematics, springs, ...) reads its own table through a
``Section``: it asks for each key it knows, then calls ``finish()``, which
rejects any key it did not ask for with a "did you mean". Numbers are
converted to SI by the unit in the key's name (see ``fourdof.units``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from .errors import InputError, did_you_mean
from .units import to_si, unit_of_key

_MISSING = object()


class Section:
    """One TOML table with the file it came from and its dotted path."""

    def __init__(self, data: dict[str, Any], *, file: str | Path | None, path: str = "") -> None:
        if not isinstance(data, dict):
            raise InputError(f"found {type(data).__name__}, expected a table", file=_s(file),
                             key=path or None)
        self.data = data
        self.file = _s(file)
        self.path = path
        self._used: set[str] = set()

    # -- helpers -----------------------------------------------------------------
    def key(self, name: str) -> str:
        """The dotted name of a key in this section (for messages)."""
        return f"{self.path}.{name}" if self.path else name

    def error(self, name: str | None, message: str) -> InputError:
        return InputError(message, file=self.file, key=self.key(name) if name else self.path or None)

    def has(self, name: str) -> bool:
        return name in self.data

    @property
    def base_dir(self) -> Path:
        return Path(self.file).parent if self.file else Path.cwd()

    def _get(self, name: str, default: Any) -> Any:
        self._used.add(name)
        if name in self.data:
            return self.data[name]
        if default is _MISSING:
            raise self.error(name, "missing; it is required here")
        return default

    # -- typed getters -------------------------------------------------------------
    def number(
        self,
        name: str,
        default: Any = _MISSING,
        *,
        unit: str | None = None,
        min: float | None = None,
        max: float | None = None,
        positive: bool = False,
        allow_inf: bool = False,
    ) -> float:
        """A number in SI, from the unit in its name (or ``unit``), range-checked."""
        raw = self._get(name, default)
        if raw is None:
            return None  # type: ignore[return-value]
        u = unit or unit_of_key(name) or "1"
        value = to_si(raw, u, file=self.file, key=self.key(name))
        if math.isnan(value):
            raise self.error(name, "found NaN, expected a number")
        if math.isinf(value) and not allow_inf:
            raise self.error(name, "found infinity, expected a finite number")
        if positive and not value > 0:
            raise self.error(name, f"found {raw!r}, expected a positive value")
        if min is not None and value < min:
            raise self.error(name, f"found {raw!r}, expected at least {_fmt(min, u)}")
        if max is not None and value > max:
            raise self.error(name, f"found {raw!r}, expected at most {_fmt(max, u)}")
        return value

    def string(self, name: str, default: Any = _MISSING, *, choices: Any = None) -> str:
        raw = self._get(name, default)
        if raw is None:
            return None  # type: ignore[return-value]
        if not isinstance(raw, str):
            raise self.error(name, f"found {raw!r}, expected a string")
        if choices is not None and raw not in choices:
            raise self.error(
                name,
                f"found '{raw}', expected one of {', '.join(sorted(choices))}"
                + did_you_mean(raw, choices),
            )
        return raw

    def boolean(self, name: str, default: Any = _MISSING) -> bool:
        raw = self._get(name, default)
        if not isinstance(raw, bool):
            raise self.error(name, f"found {raw!r}, expected true or false")
        return raw

    def number_list(self, name: str, length: int | None = None, default: Any = _MISSING,
                    *, unit: str | None = None) -> list[float]:
        raw = self._get(name, default)
        if raw is None:
            return None  # type: ignore[return-value]
        if not isinstance(raw, list) or (length is not None and len(raw) != length):
            want = f"a list of {length} numbers" if length else "a list of numbers"
            raise self.error(name, f"found {raw!r}, expected {want}")
        u = unit or unit_of_key(name) or "1"
        return [to_si(v, u, file=self.file, key=self.key(name)) for v in raw]

    def path_value(self, name: str, default: Any = _MISSING) -> Path | None:
        """A file path, relative to the directory of the file the section came from."""
        raw = self._get(name, default)
        if raw is None:
            return None
        if not isinstance(raw, str):
            raise self.error(name, f"found {raw!r}, expected a file path string")
        p = Path(raw)
        if not p.is_absolute():
            p = self.base_dir / p
        if not p.exists():
            raise self.error(name, f"file '{raw}' not found (looked for {p})")
        return p

    def section(self, name: str, default: Any = _MISSING) -> Section | None:
        raw = self._get(name, default)
        if raw is None:
            return None
        if not isinstance(raw, dict):
            raise self.error(name, f"found {raw!r}, expected a table [{self.key(name)}]")
        return Section(raw, file=self.file, path=self.key(name))

    def raw(self, name: str, default: Any = _MISSING) -> Any:
        return self._get(name, default)

    def finish(self) -> None:
        """Reject every key that no reader asked for."""
        for k in self.data:
            if k not in self._used:
                raise self.error(k, "unknown key" + did_you_mean(k, self._used))


def _s(file: str | Path | None) -> str | None:
    return None if file is None else str(file)


def _fmt(v: float, unit: str) -> str:
    from .units import from_si

    return f"{from_si(v, unit):g} {unit}"
