"""The one store of results that sweeps and studies write through: a Zarr
directory in one of two layouts, ``grid`` (a sweep's outer product) and
``flat`` (a study's list of designs), with the same guarantees for both
(docs/reliability.md): atomic creation, a lock against a second writer,
per-chunk done flags and checksums (the commit), a verified resume that
recomputes damaged chunks, and the refusal of a store of another run.

    chunks.py      blocks aligned with the store's chunks
    layouts.py     the grid and flat layouts: shape, chunks, labelled Dataset
    spec.py        the spec a store holds, compared on resume
    lock.py        the writer's lock (a second writer is refused)
    checksums.py   the per-chunk checksum files (the commit)
    zarr_store.py  Store: create, lock, check, verify and repair, write, read

Below the sweeps and the studies, above the core's wrappers: no physics,
no rule; every number it stores comes from the Rust core.
"""

from .layouts import STATUS_DOC, FlatLayout, GridLayout
from .lock import StoreInUseError
from .zarr_store import Store, StoreRepairWarning

__all__ = [
    "STATUS_DOC",
    "FlatLayout",
    "GridLayout",
    "Store",
    "StoreInUseError",
    "StoreRepairWarning",
]
