"""Running a sweep's chunks here, one after the other (each one call of the
core, which spreads its designs over the threads), each result stored on a
second thread while the core computes the next chunk."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

import numpy as np

from . import chunk
from .grid import block_columns


def run_local(
    todo: Sequence[Any],
    coords: list[np.ndarray],
    job: chunk.Job,
    on_result: Callable[[Any, dict], None],
    columns: Callable[[Any], list[np.ndarray]] | None = None,
) -> None:
    """Run the blocks of ``todo`` in order, calling ``on_result(block,
    result)`` for each on one writer thread: storing chunk k overlaps
    computing chunk k + 1 (the core runs without the GIL), and at most two
    chunks' results are held at once (the next chunk waits for the write
    before it). The core's calls stay on this thread, so Ctrl-C stops the
    running chunk; the chunk finished before it is still stored, and then
    the KeyboardInterrupt propagates. An error of ``on_result`` is raised
    here, before the next chunk starts.

    ``columns(block)``: the design columns of a block (default: the grid's
    outer product, ``block_columns(coords, block)`` of a grid
    :data:`~.grid.Block`); the design studies pass their own for flat
    sample lists, their blocks slices."""

    def columns_of(block: Any) -> list[np.ndarray]:
        return block_columns(coords, block) if columns is None else columns(block)

    pending: Future | None = None
    # leaving the block waits for the write under way, whatever stopped the
    # run (a finished chunk is stored)
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="islider-sweep-store") as writer:
        for block in todo:
            # chunk.run_chunk looked up at call time: tests wrap it
            res = chunk.run_chunk(*job.args(columns_of(block)))
            if pending is not None:
                pending.result()  # its error, if any, raised here
            pending = writer.submit(on_result, block, res)
            del res
        if pending is not None:
            pending.result()
