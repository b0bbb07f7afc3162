"""The grid of a sweep: named 1-D coordinates whose outer product is the set
of designs, the design columns of one of its blocks (the blocks:
:mod:`islider_rs.store.chunks`) and the chunk size from the work."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._api import real_array
from .._vocab import PARAMS, check_name
from ..store.chunks import Block

# Most designs in one sweep: its status and done flags (5 bytes a design)
# and each axis's coordinates are held in memory; checked before anything
# is allocated.
MAX_DESIGNS = 10**9


def normalise_grid(grid: Any) -> dict[str, np.ndarray]:
    """The grid as {Params field: 1-D float64 array}, in the order given.

    Converts types and shapes only; the values are checked by the core when
    the designs run.
    """
    if not isinstance(grid, Mapping):
        raise TypeError(f"grid must be a mapping of name -> values, not {type(grid).__name__}")
    if not grid:
        raise ValueError("grid must sweep at least one parameter")
    out: dict[str, np.ndarray] = {}
    for name, values in grid.items():
        if not isinstance(name, str):
            raise TypeError(f"grid keys must be parameter names (str), not {name!r}")
        check_name("parameter", name, PARAMS)
        arr = np.atleast_1d(np.asarray(values))
        if arr.dtype == object:  # ints beyond a float are out_of_range, by name
            arr = np.atleast_1d(real_array(f"grid[{name!r}]", values))
        if (
            arr.dtype == object
            or arr.dtype == bool
            or not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer))
        ):
            raise TypeError(f"grid[{name!r}] must be real numbers (got dtype {arr.dtype})")
        if arr.ndim != 1:
            raise ValueError(f"grid[{name!r}] must be 1-D (got shape {arr.shape})")
        if arr.size == 0:
            raise ValueError(f"grid[{name!r}] is empty")
        arr = arr.astype(np.float64)
        if not np.isfinite(arr).all():
            # a coordinate, not only a design: NaN cannot label a dataset axis
            raise ValueError(f"grid[{name!r}] must be finite (got {arr[~np.isfinite(arr)][0]})")
        out[name] = arr
    n = math.prod(a.size for a in out.values())
    if n > MAX_DESIGNS:
        raise ValueError(
            f"the grid has {n:.3g} designs ({' x '.join(str(a.size) for a in out.values())}): "
            f"at most {MAX_DESIGNS:.0e} in one sweep; split it into several sweeps"
        )
    return out


def block_columns(coords: list[np.ndarray], block: Block) -> list[np.ndarray]:
    """One flat column per grid name: the designs of ``block``, C order."""
    mesh = np.meshgrid(*[c[s] for c, s in zip(coords, block, strict=True)], indexing="ij")
    return [np.ascontiguousarray(m.ravel()) for m in mesh]


# A chunk's size, from its work: the core does about CORE_STEPS_PER_S RK4
# steps a second on each thread (benches/sweep.py measures 2.5e7), and every
# chunk costs a fixed ~50 ms besides (the call's return, about 1 ms for each
# array written to a store, building its columns). A chunk of CHUNK_SECONDS
# of the core's work keeps that to a few per cent and updates the progress
# bar every few seconds; MAX_CHUNK bounds the memory of a chunk's results
# (65536 designs x 452 B = 30 MB).
CORE_STEPS_PER_S = 2e7
CHUNK_SECONDS = 2.0
MAX_CHUNK = 65536


def default_chunk_size(n: int, workers: int, distributed: bool, steps: int = 1) -> int:
    """Designs per chunk, for ``n`` designs of at most ``steps`` RK4 steps
    each on ``workers`` threads (or Dask worker threads).

    Here: about CHUNK_SECONDS of the core's time on all threads, at least
    256 designs a thread (the core runs lock-step groups of up to 16
    designs, spread over its threads), at most MAX_CHUNK. On a cluster:
    several chunks per worker thread (96 to 2048 designs), for balance."""
    if distributed:
        return int(min(n, MAX_CHUNK, max(96, min(2048, math.ceil(n / (4 * workers))))))
    by_work = math.ceil(workers * CORE_STEPS_PER_S * CHUNK_SECONDS / max(1, steps))
    return int(min(n, max(256 * workers, min(MAX_CHUNK, by_work))))
