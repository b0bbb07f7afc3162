"""The one store of results that sweeps and studies write through: a Zarr
directory in one of two layouts, ``grid`` (a sweep's outer product) and
``flat`` (a study's list of designs), with the same guarantees for both
(docs/reliability.md): atomic creation, a lock against a second writer,
a checksum of the static part (metadata, coordinates, design columns),
per-chunk done flags and checksums (the commit), a verified resume that
recomputes damaged chunks, the refusal of a store of another run, and a
reader that verifies every checksum before it returns a value.

    errors.py      a store's identity (its real path), I/O and damage errors
    chunks.py      blocks aligned with the store's chunks, read in regions
    layouts.py     the grid and flat layouts: shape, chunks, labelled Dataset
    spec.py        the spec a store holds, compared on resume
    lock.py        the writer's lock (a second writer is refused)
    checksums.py   the per-chunk checksum files (the commit)
    static.py      the checksum of the static part (and of each group)
    scan.py        one pass over the chunks against their checksums
    zarr_store.py  Store: create, lock, check, verify and repair, write, read
    finished.py    add_group(), write_finished(): Datasets written whole
    reader.py      open_store(), verify_store(): the verifying reader

Below the sweeps and the studies, above the core's wrappers: no physics,
no rule; every number it stores comes from the Rust core.
"""

from .errors import StoreDamagedError, StoreIOError
from .layouts import STATUS_DOC, FlatLayout, GridLayout
from .lock import StoreInUseError
from .reader import Verification, open_store, verify_store
from .zarr_store import Store, StoreRepairWarning

__all__ = [
    "STATUS_DOC",
    "FlatLayout",
    "GridLayout",
    "Store",
    "StoreDamagedError",
    "StoreIOError",
    "StoreInUseError",
    "StoreRepairWarning",
    "Verification",
    "open_store",
    "verify_store",
]
