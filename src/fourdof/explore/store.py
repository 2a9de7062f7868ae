"""Results that survive: a Parquet dataset written chunk by chunk, and the manifest of its run.

Layout of an output directory::

    manifest.json             the plan, the design and vehicle hashes, the chunking
    chunks/chunk-000000.parquet  one file per finished chunk (rows: setup x point)

Each chunk file is written to a temporary name in ``chunks/`` and renamed into place
(``os.replace``, atomic on one filesystem), so a reader, or a run killed at any moment,
sees a chunk whole or not at all. A leftover temporary file (a kill during a write) is
removed when the store is opened again. The manifest is written once, atomically, at
the start; a resumed run whose plan, design or car differ from it is refused.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import InputError
from ..io import write_json

MANIFEST = "manifest.json"
CHUNKS = "chunks"
_CHUNK = re.compile(r"^chunk-(\d{6,})\.parquet$")
#: manifest fields that must agree for a run to resume
_SAME = ("plan_digest", "design_digest", "vehicle_digest", "chunk_size", "n_setups")


class ResultStore:
    """One output directory of an exploration run."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.chunk_dir = self.root / CHUNKS

    # -- manifest ----------------------------------------------------------------------------
    @property
    def manifest_path(self) -> Path:
        return self.root / MANIFEST

    def read_manifest(self) -> dict[str, Any] | None:
        if not self.manifest_path.exists():
            return None
        try:
            return json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise InputError(f"cannot read the run's manifest: {exc}",
                             file=str(self.manifest_path)) from None

    def open(self, manifest: dict[str, Any], *, plan_source: str) -> set[int]:
        """Start or resume a run; returns the chunk numbers already done.

        A new directory gets the manifest. An existing one must hold the same run
        (plan, design, car and chunking), else one sentence refuses it.
        """
        old = self.read_manifest()
        if old is None:
            if self.chunk_dir.exists() and any(self.chunk_dir.iterdir()):
                raise InputError("holds chunk files but no manifest.json, so it cannot be "
                                 "resumed; use an empty output directory", file=str(self.root))
            self.root.mkdir(parents=True, exist_ok=True)
            write_json(self.manifest_path, manifest)
        else:
            diff = [k for k in _SAME if old.get(k) != manifest.get(k)]
            if diff:
                what = {"plan_digest": "plan", "design_digest": "design",
                        "vehicle_digest": "car (vehicle file or --set)", "chunk_size": "chunk size",
                        "n_setups": "number of setups"}
                raise InputError(
                    f"holds a run of a different {', '.join(what[k] for k in diff)} than "
                    f"{plan_source} gives now, so it cannot be resumed; use another output "
                    "directory or remove this one", file=str(self.root))
        self.chunk_dir.mkdir(parents=True, exist_ok=True)
        for tmp in self.chunk_dir.glob(".*.tmp"):
            tmp.unlink(missing_ok=True)
        return self.done_chunks()

    def done_chunks(self) -> set[int]:
        if not self.chunk_dir.exists():
            return set()
        return {int(m.group(1)) for f in self.chunk_dir.iterdir() if (m := _CHUNK.match(f.name))}

    # -- chunks ------------------------------------------------------------------------------
    def chunk_path(self, number: int) -> Path:
        return self.chunk_dir / f"chunk-{number:06d}.parquet"

    def write_chunk(self, number: int, frame: pd.DataFrame) -> Path:
        """Write one finished chunk atomically (temporary file, then rename)."""
        return self.write_chunk_bytes(number, encode_chunk(frame))

    def write_chunk_bytes(self, number: int, data: bytes) -> Path:
        """Write one finished chunk's Parquet file (``encode_chunk``'s bytes) atomically:
        a temporary file in ``chunks/``, then ``os.replace`` onto its name."""
        target = self.chunk_path(number)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=self.chunk_dir)
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return target

    def chunk_counts(self, numbers: Iterable[int]) -> tuple[int, int, int]:
        """(rows, setups, setups whose every point converged) of the chunk files ``numbers``,
        read from their ``setup_id`` and ``converged`` columns only."""
        import pyarrow.parquet as pq

        total = (0, 0, 0)
        for i in numbers:
            t = pq.read_table(self.chunk_path(i), columns=["setup_id", "converged"])
            c = chunk_counts(t.column("setup_id").to_numpy(), t.column("converged").to_numpy())
            total = (total[0] + c[0], total[1] + c[1], total[2] + c[2])
        return total

    def read(self) -> pd.DataFrame:
        """Every row written so far, in chunk order (then the chunk's own order)."""
        files = sorted(self.chunk_dir.glob("chunk-*.parquet")) if self.chunk_dir.exists() else []
        if not files:
            return pd.DataFrame()
        return pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)


def encode_chunk(frame: pd.DataFrame) -> bytes:
    """The Parquet file of one chunk's rows, as bytes (what ``write_chunk`` writes): made
    where the chunk was evaluated, so the coordinator only writes bytes to disk."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    sink = pa.BufferOutputStream()
    pq.write_table(pa.Table.from_pandas(frame, preserve_index=False), sink)
    return sink.getvalue().to_pybytes()


def chunk_counts(setup_id: np.ndarray, converged: np.ndarray) -> tuple[int, int, int]:
    """(rows, setups, setups whose every point converged) of one chunk's ``setup_id`` and
    ``converged`` columns (a chunk holds every point of its setups)."""
    if not len(setup_id):
        return 0, 0, 0
    ids, inverse = np.unique(setup_id, return_inverse=True)
    failed = np.zeros(len(ids), bool)
    np.logical_or.at(failed, inverse, ~np.asarray(converged, bool))
    return len(setup_id), len(ids), int(len(ids) - failed.sum())


def open_results(root: str | Path) -> tuple[ResultStore, dict[str, Any]]:
    """An existing results directory and its manifest (InputError when it is not one)."""
    store = ResultStore(root)
    if not store.root.is_dir():
        raise InputError("results directory not found", file=str(root))
    manifest = store.read_manifest()
    if manifest is None:
        raise InputError("is not a results directory of 'fourdof explore' (no manifest.json)",
                         file=str(root))
    return store, manifest
