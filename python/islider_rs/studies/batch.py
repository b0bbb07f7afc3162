"""The studies' batch path: a flat list of designs through the sweeps'
machinery — cut into chunks sized by work (``sweeps.grid``), each chunk one
:func:`islider_rs.simulate_batch` call (``sweeps.chunk``), run one after
the other with each result stored on a second thread while the next runs
(``sweeps.local``: Ctrl-C stops the running chunk, the finished ones are
kept), a tqdm progress bar with the rate and ETA, and optionally a
resumable Zarr store (:mod:`.store`)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from .._options import RunOptions
from .._params import Params
from ..sweeps.chunk import Job, run_chunk
from ..sweeps.grid import MAX_CHUNK, default_chunk_size
from ..sweeps.local import run_local
from .store import SampleStore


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

    def run(
        self,
        columns: Mapping[str, np.ndarray],
        *,
        desc: str,
        store: SampleStore | None = None,
    ) -> dict[str, np.ndarray]:
        """Every design of ``columns`` (name -> (n,) arrays): the metrics
        and status, (n,) each, in memory; with a store, each finished chunk
        is also written there and the chunks a previous run finished are
        read back instead of run."""
        names = tuple(columns)
        cols = [np.ascontiguousarray(c, dtype=np.float64) for c in columns.values()]
        n = len(cols[0])
        chunk = store.chunk if store is not None else self.chunk_for(n)
        out = {m: np.full(n, np.nan) for m in METRIC_NAMES}
        out["status"] = np.full(n, -1, dtype=np.int32)
        todo = []
        for a in range(0, n, chunk):
            block = slice(a, min(a + chunk, n))
            if store is not None and store.done[block].all():
                for k, v in store.read(block).items():
                    out[k][block] = v
            else:
                todo.append(block)

        from tqdm.auto import tqdm

        remaining = sum(b.stop - b.start for b in todo)
        bar = tqdm(
            total=n,
            initial=n - remaining,
            unit="design",
            desc=desc,
            disable=not self.progress,
            smoothing=0.1,
            dynamic_ncols=True,
        )

        def on_result(block: slice, res: dict[str, np.ndarray]) -> None:
            for k, arr in out.items():
                arr[block] = res[k]
            if store is not None:
                store.write(block, res)
            bar.update(block.stop - block.start)

        job = Job(self.base.to_dict(), names, self.drive, self.options, self.threads, "nan")
        try:
            run_local(todo, [], job, on_result, columns=lambda b: [c[b] for c in cols])
        finally:
            bar.close()
        return out
