"""Registries of the interchangeable models of each block.

A vehicle file names a model by ``type = "..."``; the block that owns the
model registers a builder for that name. The loader looks the name up here,
so choosing a model is never a guess from which keys happen to be present.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .errors import did_you_mean


class Registry:
    """Name -> builder for one role (tyre models, kinematics types...)."""

    def __init__(self, role: str) -> None:
        self.role = role
        self._builders: dict[str, Callable[..., Any]] = {}
        self._docs: dict[str, str] = {}

    def register(self, name: str, doc: str = "") -> Callable[[Callable[..., Any]], Callable[..., Any]]:
        def deco(fn: Callable[..., Any]) -> Callable[..., Any]:
            if name in self._builders:
                raise RuntimeError(f"{self.role} type '{name}' registered twice")
            self._builders[name] = fn
            self._docs[name] = doc or (fn.__doc__ or "").strip().split("\n")[0]
            return fn

        return deco

    def names(self) -> list[str]:
        return sorted(self._builders)

    def get(self, name: str) -> Callable[..., Any]:
        try:
            return self._builders[name]
        except KeyError:
            raise KeyError(
                f"unknown {self.role} type '{name}', expected one of {', '.join(self.names())}"
                + did_you_mean(name, self._builders)
            ) from None

    def describe(self) -> dict[str, str]:
        return dict(self._docs)


TIRE_TYPES = Registry("tire")
"""Builders ``(section: fourdof.config.Section, *, side: str) -> TireModel``."""

KINEMATICS_TYPES = Registry("kinematics")
"""Builders ``(section, *, context: fourdof.kinematics.base.AxleContext) -> AxleKinematics``."""
