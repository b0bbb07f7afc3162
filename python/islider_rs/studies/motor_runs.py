"""The candidates of a motor selection through the batch engine: cut into
chunks (sized by work, a progress bar over them), each chunk one
:func:`~islider_rs.simulate_batch` call per motor it holds (a motor is
one drive; its gear ratios are the designs), optionally into a resumable
store (the flat layout of :mod:`islider_rs.store`): the finished chunks
are read back, the others run and written as they finish; Ctrl-C keeps
what finished."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from .._options import RunOptions
from ..store.chunks import Block, block_size
from ..store.zarr_store import Store
from ..sweeps import chunk
from .batch import Runner, pending
from .motors import Motor


def motor_options(motor: Motor, options: RunOptions, crank_speed: float | None) -> RunOptions:
    """The run options of a motor's rows: a pm row starts at the crank
    speed (omega0 = crank_speed: a servo drive ramps its reference rather
    than stepping it, so the peaks are the cycle's, impacts included, not
    a start from rest at the current limit); a dc row as ``options`` say
    (from rest at its rated voltage by default: the paper's start-up)."""
    if motor.kind == "pm" and crank_speed is not None:
        return options.replace(omega0=crank_speed)
    return options


def run_candidates(
    runner: Runner,
    gr: np.ndarray,
    drives: list[Any],
    starts: list[RunOptions],
    nr: int,
    store: Store | None,
) -> dict[str, np.ndarray]:
    """Every candidate's metrics and status, (n,) each: chunk by chunk,
    each chunk one simulate_batch call per motor it holds; with a store,
    each finished chunk written there and the finished ones read back."""
    from tqdm.auto import tqdm

    n = gr.size
    out = {m: np.full(n, np.nan) for m in METRIC_NAMES}
    out["status"] = np.full(n, -1, dtype=np.int32)
    try:
        todo = pending(out, store, n, runner.chunk_for(n))
        bar = tqdm(
            total=n,
            initial=n - sum(block_size(b) for b in todo),
            unit="candidate",
            desc="select_motor",
            disable=not runner.progress,
            smoothing=0.1,
            dynamic_ncols=True,
        )
        try:
            for block in todo:
                res = _run_block(runner, gr, drives, starts, nr, block)
                for k, arr in out.items():
                    arr[block] = res[k]
                if store is not None:
                    store.write(block, res)
                bar.update(block_size(block))
        finally:
            bar.close()
    finally:
        if store is not None:
            store.close()
    return out


def _run_block(
    runner: Runner,
    gr: np.ndarray,
    drives: list[Any],
    starts: list[RunOptions],
    nr: int,
    block: Block,
) -> dict[str, np.ndarray]:
    """One chunk: the candidates of ``block``, one call per motor."""
    a, b = block[0].start, block[0].stop
    base = runner.base.to_dict()
    pieces = []
    for i in range(a // nr, (b - 1) // nr + 1):
        lo, hi = max(a, i * nr), min(b, (i + 1) * nr)
        col = np.ascontiguousarray(gr[lo:hi])
        pieces.append(
            chunk.run_chunk(base, ("gr",), [col], drives[i], starts[i], runner.threads, "nan")
        )
    return {k: np.concatenate([pc[k] for pc in pieces]) for k in (*METRIC_NAMES, "status")}
