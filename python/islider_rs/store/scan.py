"""One pass over a store's chunks, shared by the writer's resume and the
reader: each committed chunk (one with a checksum file) is read back and
its data compared with its checksum; each uncommitted one is compared with
the empty store (NaN metrics, status -1, done 0), so that the values of a
chunk a stopped writer had begun are told apart from a chunk not run yet.

The chunks are read a region at a time (:func:`~.chunks.regions`: one
call per variable and region, not per chunk), and a region that cannot be
read is read again chunk by chunk to name the chunk that cannot."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import checksums
from .chunks import Block, regions

#: designs a region: 8 MiB of float64 read at once
REGION_DESIGNS = 1 << 20
#: the empty store's value of each chunked variable that is not a metric (NaN)
EMPTY = {"status": -1, "done": 0}


def chunk_key(block: Block, cshape: Sequence[int]) -> str:
    """The zarr chunk key of a block ("2.0"; "2" in the flat layout)."""
    return ".".join(str(s.start // c) for s, c in zip(block, cshape, strict=True))


def _empty(name: str, values: np.ndarray) -> bool:
    if name in EMPTY:
        return bool((values == EMPTY[name]).all())
    return bool(np.isnan(values).all())


@dataclass
class ChunkScan:
    """What the pass found, by chunk key: ``good`` (committed, data equal
    to the checksum), ``bad`` (committed; what is wrong, naming the files),
    ``written`` (uncommitted but not empty: a stopped writer's, or a
    checksum lost), ``marked`` (uncommitted with done flags set), and the
    block of every key."""

    good: list[str] = field(default_factory=list)
    bad: dict[str, str] = field(default_factory=dict)
    written: list[str] = field(default_factory=list)
    marked: list[str] = field(default_factory=list)
    blocks: dict[str, Block] = field(default_factory=dict)


def scan_chunks(
    shown: str,
    real: str,
    arrays: Mapping[str, Any],
    names: Sequence[str],
    shape: tuple[int, ...],
    cshape: tuple[int, ...],
) -> ChunkScan:
    """Check every chunk of the zarr ``arrays`` ``names`` (all of ``shape``
    in chunks of ``cshape``) against its checksum file in ``real``'s
    checksums folder; files are named under ``shown``."""
    out = ChunkScan()
    check_dir = os.path.join(real, checksums.CHECKS_DIR)
    for region, group in regions(shape, cshape, REGION_DESIGNS):
        keys = [chunk_key(b, cshape) for b in group]
        wants = {k: checksums.read(os.path.join(check_dir, k)) for k in keys}
        digests: dict[str, dict[str, str]] = {k: {} for k in keys}
        unreadable: dict[str, str] = {}
        empty = dict.fromkeys(keys, True)
        for name in names:
            arr = arrays[name]
            try:
                values = np.asarray(arr[region])
            except Exception:  # one chunk spoils the region: find which
                values = None
            for key, block in zip(keys, group, strict=True):
                if key in unreadable:
                    continue
                if values is not None:
                    local = tuple(
                        slice(b.start - r.start, b.stop - r.start)
                        for b, r in zip(block, region, strict=True)
                    )
                    part = values[local]
                else:
                    try:
                        part = np.asarray(arr[block])
                    except Exception as exc:  # blosc, truncation, ...
                        file = f"{shown}/{name}/{key}"
                        unreadable[key] = f"{file} unreadable ({type(exc).__name__}: {exc})"
                        continue
                if wants[key] is None:
                    if not _empty(name, part):
                        empty[key] = False
                        if name == "done":
                            out.marked.append(key)
                else:
                    digests[key][name] = checksums.values_digest(part)
            del values
        for key, block in zip(keys, group, strict=True):
            out.blocks[key] = block
            want = wants[key]
            if want is None:
                if key in unreadable or not empty[key]:
                    out.written.append(key)
                continue
            if key in unreadable:
                out.bad[key] = unreadable[key]
                continue
            got = checksums.digest_text(digests[key], names)
            if got == want:
                out.good.append(key)
            else:
                changed = [f"{shown}/{n}/{key}" for n in checksums.changed(got, want)]
                more = f" and {len(changed) - 2} more" if len(changed) > 2 else ""
                out.bad[key] = (
                    f"data differ from their checksum (changed or missing: "
                    f"{', '.join(changed[:2])}{more})"
                )
    return out
