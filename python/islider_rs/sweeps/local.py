"""Running a sweep's chunks here, one after the other (each one call of the
core, which spreads its designs over the threads)."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from . import chunk
from .grid import Block, block_columns


def run_local(
    todo: Sequence[Block],
    coords: list[np.ndarray],
    job: chunk.Job,
    on_result: Callable[[Block, dict], None],
) -> None:
    for block in todo:
        # chunk.run_chunk looked up at call time: tests wrap it
        on_result(block, chunk.run_chunk(*job.args(block_columns(coords, block))))
