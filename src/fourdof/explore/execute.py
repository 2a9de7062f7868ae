"""Running a plan: chunks of setups in-process, on local worker processes, or on a Dask cluster.

* ``workers=1`` (and no scheduler): every chunk in this process, one after another.
* ``workers=N`` > 1: a Dask ``LocalCluster`` of N worker processes, one thread each.
* ``scheduler="tcp://HOST:8786"``: the same plan on an existing Dask distributed cluster.

The coordinator (this process) submits chunks as Dask futures, keeps a few per worker
in flight (``as_completed``), and writes each finished chunk to the result store as it
arrives, so an interrupted run keeps every chunk it had received and a re-run submits
only the chunks that are missing. Progress (tqdm, on stderr when it is a terminal) counts
setups.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from ..errors import InputError
from .design import build_design, design_digest
from .evaluate import evaluate_chunk
from .plan import Plan, validate_levels
from .store import ResultStore


@dataclass
class RunSummary:
    """The end-of-run figures."""

    setups: int
    rows: int
    converged: int
    failed: int
    resumed_setups: int
    evaluated_setups: int
    wall_time_s: float
    workers: int
    where: str

    @property
    def setups_per_s(self) -> float:
        return self.evaluated_setups / self.wall_time_s if self.wall_time_s > 0 else math.nan

    def line(self) -> str:
        resumed = f", {self.resumed_setups} from an earlier run" if self.resumed_setups else ""
        return (f"explore: {self.setups} setups ({self.rows} rows{resumed}): {self.converged} "
                f"converged, {self.failed} failed; {self.evaluated_setups} evaluated in "
                f"{self.wall_time_s:.2f} s ({self.setups_per_s:.1f} setups/s) on {self.where}")

    def to_dict(self) -> dict[str, Any]:
        return {**self.__dict__, "setups_per_s": self.setups_per_s}


@dataclass
class ExploreRun:
    """A finished (or resumed-to-completion) run: its rows and its summary."""

    frame: pd.DataFrame
    summary: RunSummary
    output: Path | None


def default_chunk_size(plan: Plan, n_setups: int) -> int:
    """Setups per chunk: from the plan, else enough work per message (depends on N only,
    so a resumed run on another machine or worker count chunks the same way)."""
    if "chunk_size" in plan.analysis:
        return int(plan.analysis["chunk_size"])
    if plan.analysis["type"] == "points":
        # a batched point-setup costs 0.4-0.8 ms, a Dask message and its Parquet write
        # 15-30 ms: at least 250 setups a chunk keep a worker working between messages
        return max(250, min(2000, math.ceil(n_setups / 100)))
    return max(2, min(20, math.ceil(n_setups / 200)))


def vehicle_digest(vehicle_path: str | Path, base_overrides: Mapping[str, Any]) -> str:
    h = hashlib.sha256(Path(vehicle_path).read_bytes())
    h.update(json.dumps(dict(base_overrides), sort_keys=True, default=str).encode())
    return h.hexdigest()


def _chunks(design: pd.DataFrame, size: int) -> Iterator[tuple[int, pd.DataFrame]]:
    for i, start in enumerate(range(0, len(design), size)):
        yield i, design.iloc[start:start + size].reset_index(drop=True)


def _task(plan: Plan, vehicle_path: Path, base: Mapping[str, Any], setups: pd.DataFrame
          ) -> dict[str, Any]:
    return {"vehicle_path": str(vehicle_path), "base_overrides": dict(base), "setups": setups,
            "analysis": dict(plan.analysis), "points": list(plan.points),
            "solver": dict(plan.solver), "metrics": list(plan.metrics)}


def _workers(workers: int | None) -> int:
    if workers is None:
        return os.cpu_count() or 1
    if workers < 1:
        raise InputError(f"--workers: found {workers}, expected at least 1")
    return int(workers)


def run_plan(plan: Plan, vehicle_path: str | Path, output: str | Path | None = None, *,
             base_overrides: Mapping[str, Any] | None = None, workers: int | None = None,
             scheduler: str | None = None, client=None, progress: bool = False,
             validate: bool = True) -> ExploreRun:
    """Run (or resume) a plan on a car; returns every row (one per setup x point).

    ``output``: the results directory (Parquet chunks + manifest); None keeps the rows in
    memory only. ``workers``: local processes (default: all cores); ``scheduler``: the
    address of a Dask scheduler to run on instead; ``client``: an already connected
    ``dask.distributed.Client`` to use (the caller keeps it). Every level is checked against the car
    before any work (``validate``).
    """
    vehicle_path = Path(vehicle_path).resolve()
    if not vehicle_path.is_file():
        raise InputError("vehicle file not found", file=str(vehicle_path))
    base = dict(base_overrides or {})
    if validate:
        validate_levels(plan, vehicle_path, base)
    design = build_design(plan)
    size = default_chunk_size(plan, len(design))
    n_chunks = math.ceil(len(design) / size)
    store = ResultStore(output) if output is not None else None
    done: set[int] = set()
    if store is not None:
        manifest = {"format": "fourdof-explore-1", "plan": plan.to_dict(),
                    "plan_digest": plan.digest(), "design_digest": design_digest(design),
                    "vehicle_file": str(vehicle_path), "base_overrides": base,
                    "vehicle_digest": vehicle_digest(vehicle_path, base), "chunk_size": size,
                    "n_setups": len(design), "n_chunks": n_chunks,
                    "points": [p.name for p in plan.points]}
        done = store.open(manifest, plan_source=plan.source)
    todo = [(i, c) for i, c in _chunks(design, size) if i not in done]
    resumed = len(design) - sum(len(c) for _, c in todo)
    memory: dict[int, pd.DataFrame] = {}
    n = _workers(workers)
    where = ("the given Dask client" if client is not None else
             scheduler or ("this process" if n == 1 or (workers is None and len(todo) == 1)
                           else f"{n} local worker processes"))

    def finished(i: int, frame: pd.DataFrame) -> None:
        if store is not None:
            store.write_chunk(i, frame)
        else:
            memory[i] = frame

    from tqdm.auto import tqdm

    t0 = time.perf_counter()
    try:
        tty = sys.stderr.isatty()
    except (AttributeError, ValueError):
        tty = False
    with tqdm(total=len(design), initial=resumed, unit="setup", desc="explore", file=sys.stderr,
              disable=not (progress and tty), smoothing=0.1, dynamic_ncols=True) as bar:
        # one chunk left and no cluster asked for: not worth starting one
        local = client is None and scheduler is None and (n == 1 or (workers is None
                                                                   and len(todo) == 1))
        if todo and local:
            for i, c in todo:
                finished(i, evaluate_chunk(_task(plan, vehicle_path, base, c)))
                bar.update(len(c))
        elif todo:
            _run_dask(todo, lambda c: _task(plan, vehicle_path, base, c), finished, bar,
                      workers=n, scheduler=scheduler, client=client)
    wall = time.perf_counter() - t0
    if store is not None:
        frame = store.read()
    else:
        frame = (pd.concat([memory[i] for i in sorted(memory)], ignore_index=True) if memory
                 else pd.DataFrame())
    per_setup = frame.groupby("setup_id")["converged"].all() if len(frame) else pd.Series([])
    summary = RunSummary(setups=len(design), rows=len(frame), converged=int(per_setup.sum()),
                         failed=int((~per_setup).sum()), resumed_setups=resumed,
                         evaluated_setups=len(design) - resumed, wall_time_s=wall, workers=n,
                         where=where)
    return ExploreRun(frame=frame, summary=summary,
                      output=store.root if store is not None else None)


def _run_dask(todo, make_task, finished, bar, *, workers: int, scheduler: str | None,
              client=None) -> None:
    """Submit the chunks as futures, a few per worker in flight; write each as it completes."""
    if client is not None:
        _drive(client, todo, make_task, finished, bar, workers)
        return
    import logging

    from dask.distributed import Client, LocalCluster

    cluster = None
    try:
        if scheduler is None:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=":0", silence_logs=logging.ERROR)
            client = Client(cluster)
        else:
            try:
                client = Client(scheduler, timeout="20s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise InputError(f"--scheduler '{scheduler}': cannot connect ({exc}); expected "
                                 "the address of a running Dask scheduler, e.g. "
                                 "tcp://HOST:8786") from None
        with client:
            _drive(client, todo, make_task, finished, bar, workers)
    finally:
        if cluster is not None:
            cluster.close()


def _drive(client, todo, make_task, finished, bar, workers: int) -> None:
    from dask.distributed import as_completed

    n_workers = max(1, len(client.scheduler_info().get("workers", {})) or workers)
    window = 3 * n_workers
    pending = list(todo)
    owner = {}
    tag = f"{os.getpid()}-{time.time_ns()}"

    def submit(item):
        i, chunk = item
        fut = client.submit(evaluate_chunk, make_task(chunk), pure=False,
                            key=f"fourdof-explore-chunk-{i}-{tag}")
        owner[fut.key] = (i, len(chunk))
        return fut

    ac = as_completed([submit(pending.pop(0)) for _ in range(min(window, len(pending)))])
    for fut in ac:
        i, size = owner.pop(fut.key)
        finished(i, fut.result())
        fut.release()
        bar.update(size)
        if pending:
            ac.add(submit(pending.pop(0)))
