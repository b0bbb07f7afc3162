"""The studies' batch path: a flat list of designs through the sweeps'
machinery — cut into chunks sized by work (``sweeps.grid``), each chunk one
:func:`islider_rs.simulate_batch` call (``sweeps.chunk``), run one after
the other with each result stored on a second thread while the next runs
(``sweeps.local``: Ctrl-C stops the running chunk, the finished ones are
kept), a tqdm progress bar with the rate and ETA, and optionally a
resumable Zarr store (the flat layout of :mod:`islider_rs.store`)."""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from .._diagnosis import diagnose
from .._options import RunOptions
from .._params import Params
from ..store.chunks import Block, block_size, blocks
from ..store.layouts import FlatLayout
from ..store.zarr_store import Store
from ..sweeps.chunk import Job, run_chunk
from ..sweeps.grid import MAX_CHUNK, default_chunk_size
from ..sweeps.local import run_local


def pending(out: dict[str, np.ndarray], store: Store | None, n: int, chunk: int) -> list[Block]:
    """The blocks of ``n`` designs still to run: all of them in chunks of
    ``chunk`` without a store; with one, those it has not finished, the
    finished ones' metrics and status read back into ``out`` (verified by
    the store as they are read)."""
    if store is None:
        return blocks((n,), (chunk,))
    todo = []
    for block in store.blocks():
        if store.done[block].all():
            for k, v in store.read_block(block).items():
                out[k][block] = v
        else:
            todo.append(block)
    return todo


@dataclass(frozen=True)
class Runner:
    """How a study runs its designs: the base design, the drive, the run
    options, the threads of each call, the chunk size (None: by work),
    the progress bar's switch."""

    base: Params
    drive: Any
    options: RunOptions
    threads: int | None = None
    chunk_size: int | None = None
    progress: bool = True

    def chunk_for(self, n: int) -> int:
        if self.chunk_size is not None:
            return int(min(max(1, self.chunk_size), MAX_CHUNK))
        steps = math.ceil(self.options.t_end / self.options.dt)
        workers = self.threads or os.cpu_count() or 1
        return default_chunk_size(n, workers, False, steps)

    def call(self, columns: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """One simulate_batch call (invalid="nan", the chunks' call): for
        small batches, e.g. an optimiser's generation."""
        names = tuple(columns)
        job = Job(self.base.to_dict(), names, self.drive, self.options, self.threads, "nan")
        return run_chunk(
            *job.args([np.ascontiguousarray(c, dtype=np.float64) for c in columns.values()])
        )

    def open_store(
        self,
        path: str | os.PathLike,
        dim: str,
        columns: Mapping[str, np.ndarray],
        attrs: Mapping[str, Any],
        spec: Mapping[str, Any],
    ) -> Store:
        """The study's store at ``path``: the flat layout of ``columns``
        along ``dim``, in chunks of :meth:`chunk_for` designs when it is
        created (a resumed store keeps its own); locked until :meth:`run`
        ends, damaged chunks named in a StoreRepairWarning at the study's
        caller."""
        layout = FlatLayout(dim, columns)
        return Store(
            os.fspath(path), layout, attrs, spec, self.chunk_for(layout.shape[0]), stacklevel=3
        )

    def run(
        self,
        columns: Mapping[str, np.ndarray],
        *,
        desc: str,
        store: Store | None = None,
    ) -> dict[str, np.ndarray]:
        """Every design of ``columns`` (name -> (n,) arrays): the metrics
        and status, (n,) each, in memory; with a store (from
        :meth:`open_store`; closed when the run ends), each finished chunk
        is also written there and the chunks a previous run finished are
        read back instead of run."""
        names = tuple(columns)
        cols = [np.ascontiguousarray(c, dtype=np.float64) for c in columns.values()]
        n = len(cols[0])
        out = {m: np.full(n, np.nan) for m in METRIC_NAMES}
        out["status"] = np.full(n, -1, dtype=np.int32)
        try:
            todo = pending(out, store, n, self.chunk_for(n))
            self._run_chunks(names, cols, todo, out, desc, store)
        finally:
            if store is not None:
                store.close()  # the writer's lock
        return out

    def _run_chunks(self, names, cols, todo: list[Block], out, desc, store) -> None:
        """Run the chunks of ``todo`` into ``out`` (and the store), with a
        progress bar over all of ``out``'s designs."""
        from tqdm.auto import tqdm

        n = len(cols[0])
        bar = tqdm(
            total=n,
            initial=n - sum(block_size(b) for b in todo),
            unit="design",
            desc=desc,
            disable=not self.progress,
            smoothing=0.1,
            dynamic_ncols=True,
        )

        def on_result(block: Block, res: dict[str, np.ndarray]) -> None:
            for k, arr in out.items():
                arr[block] = res[k]
            if store is not None:
                store.write(block, res)
            bar.update(block_size(block))

        job = Job(self.base.to_dict(), names, self.drive, self.options, self.threads, "nan")
        try:
            run_local(todo, [], job, on_result, columns=lambda b: [c[b] for c in cols])
        finally:
            bar.close()


def warn_diagnosis(study: str, res: Mapping[str, np.ndarray], opts: RunOptions, what: str) -> None:
    """If no design of a study's results gave a usable one (all refused,
    none completing a revolution, none settled), say why and the fix (a
    warning at the study's caller: the result is still returned)."""
    d = diagnose(res["status"], res["settled"], t_end=opts.t_end, until=opts.until, what=what)
    if d is not None:
        warnings.warn(f"{study}: {d.message}", d.category, stacklevel=3)
