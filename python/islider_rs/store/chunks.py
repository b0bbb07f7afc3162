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


def regions(
    shape: tuple[int, ...], cshape: tuple[int, ...], max_designs: int
) -> list[tuple[Block, list[Block]]]:
    """The blocks of :func:`blocks` gathered into regions of at most about
    ``max_designs`` designs (a region: a hyper-rectangle read in one call,
    and the blocks inside it, in key order). Blocks cut by
    :func:`chunk_shape` (leading dims 1, one dim split, trailing dims
    whole) gather into runs along the split dim, and whole runs into runs
    along the dim before it; other cuts give one region a block."""
    every = blocks(shape, cshape)
    whole = [c >= n for c, n in zip(cshape, shape, strict=True)]
    if all(whole):
        return [(every[0], every)] if every else []
    k = max(i for i, w in enumerate(whole) if not w)  # the split dim
    if any(c != 1 for c in cshape[:k]):
        return [(b, [b]) for b in every]
    inner = math.prod(shape[k + 1 :]) * cshape[k]
    per = max(1, max_designs // max(1, inner))  # blocks a region, along dim k
    n_k = len(range(0, shape[k], cshape[k]))
    runs = [every[i : i + n_k] for i in range(0, len(every), n_k)]  # one a leading index
    out: list[tuple[Block, list[Block]]] = []
    if per >= n_k and k > 0:  # whole runs, several along dim k - 1
        step = per // n_k
        n_j = shape[k - 1]
        for start in range(0, len(runs), n_j):  # the runs of one index before dim k - 1
            for j in range(0, n_j, step):
                group = [b for run in runs[start + j : start + min(j + step, n_j)] for b in run]
                first, last = group[0], group[-1]
                along = slice(first[k - 1].start, last[k - 1].stop)
                region = (*first[: k - 1], along, slice(0, shape[k]), *first[k + 1 :])
                out.append((region, group))
        return out
    for run in runs:
        for j in range(0, n_k, per):
            group = run[j : j + per]
            first, last = group[0], group[-1]
            region = (*first[:k], slice(first[k].start, last[k].stop), *first[k + 1 :])
            out.append((region, group))
    return out
