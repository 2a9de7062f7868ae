"""Registries of the interchangeable models of each block.

A vehicle file names a model by ``type = "..."``; the block that owns the
model registers a builder for that name. The loader looks the name up here,
so choosing a model is never a guess from which keys happen to be present.
"""

from __future__ import annotations

import hashlib
import json
import operator
import threading
from collections.abc import Callable, Hashable, Iterator
from contextlib import contextmanager
from typing import Any, TypeVar

import numpy as np

from .errors import did_you_mean


class Registry:
    """Name -> builder for one role (tyre models, kinematics types...)."""

    def __init__(self, role: str) -> None:
        self.role = role
        self._builders: dict[str, Callable[..., Any]] = {}
        self._docs: dict[str, str] = {}
        self._traits: dict[str, dict[str, Any]] = {}
        self._local = threading.local()  # the reuse memo of ``reusing_builds``, per thread

    def register(self, name: str, doc: str = "", **traits: Any
                 ) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
        """Register a builder for ``type = name``; ``traits`` are the type's hooks for the
        loader (for kinematics: ``ir_from_file``, ``solid``, see ``KINEMATICS_TRAITS``)."""
        def deco(fn: Callable[..., Any]) -> Callable[..., Any]:
            if name in self._builders:
                raise RuntimeError(f"{self.role} type '{name}' registered twice")
            self._builders[name] = fn
            self._docs[name] = doc or (fn.__doc__ or "").strip().split("\n")[0]
            self._traits[name] = dict(traits)
            return fn

        return deco

    def trait(self, name: str, trait: str, default: Any = None) -> Any:
        """One hook of a registered type (``default`` where the entry does not set it)."""
        return self._traits.get(name, {}).get(trait, default)

    def names(self) -> list[str]:
        return sorted(self._builders)

    def get(self, name: str) -> Callable[..., Any]:
        try:
            fn = self._builders[name]
            memo = getattr(self._local, "reuse", None)
            return fn if memo is None else self._reusing(name, fn, memo)
        except KeyError:
            raise KeyError(
                f"unknown {self.role} type '{name}', expected one of {', '.join(self.names())}"
                + did_you_mean(name, self._builders)
            ) from None

    def describe(self) -> dict[str, str]:
        return dict(self._docs)

    @contextmanager
    def reusing_builds(self) -> Iterator[None]:
        """Within the block, a builder called again with the same table (same data, file and
        path) and the same keywords returns the model it built the first time.

        For rebuilding one car many times with other setup values (``fourdof.setups``):
        the built models are immutable, so the cars can share them. The memo belongs to the
        calling thread and lives only as long as the block, so threads (Dask workers in one
        process) never see each other's builds, and a later build reads its files afresh.
        """
        outer = getattr(self._local, "reuse", None)
        self._local.reuse = {} if outer is None else outer
        try:
            yield
        finally:
            self._local.reuse = outer

    def _reusing(self, name: str, fn: Callable[..., Any], memo: dict[str, Any]
                 ) -> Callable[..., Any]:
        def build(section: Any, **kw: Any) -> Any:
            key = json.dumps([name, str(section.file), section.path, section.data,
                              {k: repr(v) for k, v in kw.items()}], sort_keys=True,
                             default=_json_key)
            if key not in memo:
                memo[key] = fn(section, **kw)
            return memo[key]

        return build


def _json_key(value: Any) -> str:
    """A non-JSON value of a table in a build's memo key: a per-setup array
    (``fourdof.setups``) by its exact bytes (its repr abbreviates a long one), else its repr."""
    if isinstance(value, np.ndarray):
        digest = hashlib.sha256(value.tobytes()).hexdigest()
        return f"ndarray {value.dtype.str} {value.shape} {digest}"
    return repr(value)


TIRE_TYPES = Registry("tire")
"""Builders ``(section: fourdof.config.Section, *, side: str) -> TireModel``."""

KINEMATICS_TYPES = Registry("kinematics")
"""Builders ``(section, *, context: fourdof.kinematics.base.AxleContext) -> AxleKinematics``."""

KINEMATICS_TRAITS = {
    "ir_from_file": "the installation ratios come only from the [axle.spring]/[axle.bar] "
                    "tables (the geometry gives none), so the loader requires them there",
    "solid": "the two wheels are on one beam (Axle.solid)",
}
"""The hooks a kinematics registry entry may set (default False)."""


# -- values derived from built models, kept while one car is rebuilt many times --------------
_T = TypeVar("_T")
_DERIVED = threading.local()  # the memo of ``reusing_values``, per thread


@contextmanager
def reusing_values() -> Iterator[None]:
    """Within the block, ``reused(owners, key, compute)`` computes each value once.

    For rebuilding one car many times with other setup values (``fourdof.setups``): a
    value that depends only on objects the rebuilt cars share (the raw tables an override
    does not touch, the models built from them, which are immutable) is computed for the
    first car and handed to the others. The memo belongs to the calling thread and lives
    only as long as the block.
    """
    outer = getattr(_DERIVED, "memo", None)
    _DERIVED.memo = {} if outer is None else outer
    try:
        yield
    finally:
        _DERIVED.memo = outer


def reuse_memo() -> dict[Any, Any] | None:
    """The memo of the calling thread's ``reusing_values`` block, or None outside one (for a
    caller that keeps its own entries there, under keys of its own)."""
    return getattr(_DERIVED, "memo", None)


def reused(owners: tuple[Any, ...], key: Hashable, compute: Callable[[], _T]) -> _T:
    """``compute()``, or inside ``reusing_values`` the value it gave for the very same
    ``owners`` (by identity: raw tables, built models) and an equal ``key``.

    ``compute`` must depend on nothing but ``owners`` (read, never modified) and ``key``.
    An exception is never kept: the next call computes (and raises) again.
    """
    memo = getattr(_DERIVED, "memo", None)
    if memo is None:
        return compute()
    k = (*map(id, owners), key)
    hit = memo.get(k)
    if hit is not None:
        kept = hit[0]
        if len(kept) == len(owners) and all(map(operator.is_, kept, owners)):
            return hit[1]
    value = compute()
    memo[k] = (owners, value)  # the owners are kept alive, so their ids stay theirs
    return value
