"""Finished Datasets written whole, with the same guarantees as the
chunked stores where they apply: under the writer's lock, checksummed
(every array static, :mod:`.static`) and verified by the reader — as a
group of an existing store (an optimisation's front beside its sample) or
as a store of its own (a sensitivity study's result), created beside its
path and renamed into place."""

from __future__ import annotations

import os
import shutil
import warnings
from typing import Any

from . import checksums
from .errors import StoreDamagedError, io_errors, store_paths
from .lock import StoreLock
from .static import check_static, static_path, write_static
from .zarr_store import damaged, remove_leftovers


def add_group(path: str | os.PathLike, name: str, ds: Any) -> None:
    """Write ``ds`` as group ``name`` of the store at ``path`` (replacing
    a group of that name), under the store's lock, and checksum it
    (``.islider_checks/group-<name>``, written last: the commit). The store
    must be intact (StoreDamagedError otherwise); the consolidated metadata
    are rewritten, and checked again after. The checksums' directory is no
    part of the Zarr hierarchy, so zarr's warning that it is not a
    component of one is expected there (and only that warning is
    silenced)."""
    shown, real = store_paths(path)
    lock = StoreLock(real, shown)
    try:
        with io_errors(shown):
            before = check_static(real, shown)
            if before is None:
                raise StoreDamagedError(
                    f"{shown} has no checksum of its coordinates and metadata; rerun its "
                    "study with the same store first"
                )
            if before.problems:
                raise StoreDamagedError(damaged(shown, before.problems))
            commit = static_path(real, name)
            if os.path.exists(commit):
                os.unlink(commit)  # the old group is no longer the store's
            with warnings.catch_warnings():
                warnings.filterwarnings(
                    "ignore",
                    message=f"Object at {checksums.CHECKS_DIR} is not recognized",
                    category=UserWarning,
                )
                ds.to_zarr(real, group=name, mode="w", zarr_format=2, consolidated=True)
            after = check_static(real, shown)
            if after is None or after.problems:  # the store's own entries, consolidated again
                raise StoreDamagedError(damaged(shown, after.problems if after else ["?"]))
            write_static(real, group=name)
    finally:
        lock.release()


def write_finished(path: str | os.PathLike, ds: Any) -> None:
    """Write ``ds`` as the store at ``path``, whole and checksummed: built
    beside it (``<path>.creating-<pid>``) and renamed into place, replacing
    a store there (moved aside first, then removed), under the lock."""
    shown, real = store_paths(path)
    lock = StoreLock(real, shown)
    try:
        with io_errors(shown):
            remove_leftovers(real)
            tmp = f"{real}.creating-{os.getpid()}"
            ds.to_zarr(tmp, mode="w-", zarr_format=2, consolidated=True)
            write_static(tmp)
            if os.path.lexists(real):
                stale = f"{real}.stale-{os.getpid()}"
                os.rename(real, stale)
                os.rename(tmp, real)
                shutil.rmtree(stale)
            else:
                os.rename(tmp, real)
    finally:
        lock.release()
