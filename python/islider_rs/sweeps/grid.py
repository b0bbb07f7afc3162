"""The grid of a sweep: named 1-D coordinates whose outer product is the set
of designs, and its division into chunks (hyper-rectangles aligned with the
store's chunks) that are run one call at a time."""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._vocab import PARAMS, check_name

Block = tuple[slice, ...]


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
    return out


def grid_shape(grid: Mapping[str, np.ndarray]) -> tuple[int, ...]:
    return tuple(len(v) for v in grid.values())


def chunk_shape(shape: tuple[int, ...], chunk_size: int) -> tuple[int, ...]:
    """A block shape of at most ``chunk_size`` designs (at least 1): the
    trailing dims whole, one dim split, the leading ones 1."""
    out = [1] * len(shape)
    inner = 1
    for k in reversed(range(len(shape))):
        if inner * shape[k] <= chunk_size:
            out[k] = shape[k]
            inner *= shape[k]
        else:
            out[k] = max(1, chunk_size // inner)
            break
    return tuple(out)


def blocks(shape: tuple[int, ...], cshape: tuple[int, ...]) -> list[Block]:
    """The grid cut into blocks of ``cshape`` (smaller at the far edges)."""
    ranges = [range(0, n, c) for n, c in zip(shape, cshape, strict=True)]
    return [
        tuple(slice(i, min(i + c, n)) for i, c, n in zip(start, cshape, shape, strict=True))
        for start in itertools.product(*ranges)
    ]


def block_columns(coords: list[np.ndarray], block: Block) -> list[np.ndarray]:
    """One flat column per grid name: the designs of ``block``, C order."""
    mesh = np.meshgrid(*[c[s] for c, s in zip(coords, block, strict=True)], indexing="ij")
    return [np.ascontiguousarray(m.ravel()) for m in mesh]


def block_shape(block: Block) -> tuple[int, ...]:
    return tuple(s.stop - s.start for s in block)


def block_size(block: Block) -> int:
    return math.prod(block_shape(block))


def default_chunk_size(n: int, workers: int, distributed: bool) -> int:
    """Designs per chunk. The core runs designs in lock-step lane groups, so
    a call costs about the same for 1 design as for a full group (tens of
    designs): chunks are hundreds of designs, and a sweep has up to about
    100 of them for the progress bar (and several per Dask worker thread)."""
    if distributed:
        return int(min(n, max(96, min(2048, math.ceil(n / (4 * workers))))))
    return int(min(n, max(256 * workers, min(8192, math.ceil(n / 100)))))
