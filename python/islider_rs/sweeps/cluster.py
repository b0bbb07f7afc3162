"""Running a sweep's chunks on a Dask cluster: one task per chunk, results
taken as they finish; an interrupt cancels the tasks not yet done."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..store.chunks import Block
from . import chunk
from .grid import block_columns


def run_dask(
    client: Any,
    todo: Sequence[Block],
    coords: list[np.ndarray],
    job: chunk.Job,
    on_result: Callable[[Block, dict], None],
) -> None:
    from distributed import as_completed

    futures = {}
    try:
        for block in todo:
            args = job.args(block_columns(coords, block))
            futures[client.submit(chunk.run_chunk, *args, pure=False)] = block
        for fut in as_completed(list(futures)):
            on_result(futures.pop(fut), fut.result())
    except BaseException:
        if futures:
            client.cancel(list(futures))
        raise
