"""The chunks of a result: blocks (hyper-rectangles, one slice a
dimension) aligned with a store's Zarr chunks, each run as one call of the
core and committed to a store as one unit."""

from __future__ import annotations

import itertools
import math

Block = tuple[slice, ...]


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
    """The shape cut into blocks of ``cshape`` (smaller at the far edges),
    in the order of the chunk keys."""
    ranges = [range(0, n, c) for n, c in zip(shape, cshape, strict=True)]
    return [
        tuple(slice(i, min(i + c, n)) for i, c, n in zip(start, cshape, shape, strict=True))
        for start in itertools.product(*ranges)
    ]


def block_shape(block: Block) -> tuple[int, ...]:
    return tuple(s.stop - s.start for s in block)


def block_size(block: Block) -> int:
    return math.prod(block_shape(block))
