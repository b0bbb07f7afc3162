"""The verifying reader of the package's stores: :func:`verify_store`
checks every checksum of a store (its static part — metadata, coordinates,
design columns — each group's, and every committed chunk's data) and says
what is damaged, one line each naming the file; :func:`open_store` returns
the store's Dataset only once all of it is verified, and raises a
:class:`~.errors.StoreDamagedError` naming the damage otherwise — never
silently changed values.

A chunk without a checksum has not been committed: a chunk not run yet, or
one a stopped writer had begun. The reader shows it as not run (NaN
metrics, status -1, done 0) whatever its files hold. Verification is done
once, at open, by reading every chunk (the Dataset is then read lazily,
from the files just verified; a file changed after the open is not
verified again)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import checksums
from .chunks import Block
from .errors import StoreDamagedError, io_errors, store_paths
from .scan import EMPTY, scan_chunks
from .static import ZMETADATA, check_static, group_dirs, groups_with_checksums, static_path
from .zarr_store import damaged

#: the fix named when a store has no checksums at all
NO_CHECKSUMS_FIX = (
    "rerun its sweep or study with the same store once (that verifies it against the run "
    "and checksums it), or read it unverified with xarray.open_zarr"
)


@dataclass
class Verification:
    """What :func:`verify_store` found in the store ``path`` (as given):
    ``problems``, one line each naming the damaged file or chunk (none: the
    store is intact); the number of ``chunks``, those ``verified``, and the
    keys of those not committed, ``unfinished`` (of them ``written``: their
    files hold values, shown as not run); the ``groups`` verified."""

    path: str
    problems: list[str] = field(default_factory=list)
    chunks: int = 0
    verified: int = 0
    unfinished: list[str] = field(default_factory=list)
    written: list[str] = field(default_factory=list)
    groups: list[str] = field(default_factory=list)
    chunked: tuple[str, ...] = ()
    unverifiable: bool = False  # no checksums at all
    _blocks: dict[str, Block] = field(default_factory=dict, repr=False)

    @property
    def ok(self) -> bool:
        return not self.problems

    def error(self) -> StoreDamagedError:
        if self.unverifiable:
            return StoreDamagedError(
                f"{self.path} cannot be verified: {self.problems[0]}; {NO_CHECKSUMS_FIX}"
            )
        if all(p.startswith("chunk ") for p in self.problems):
            fix = "rerun its sweep or study with this store (that recomputes damaged chunks)"
        else:
            fix = "delete it and rerun its sweep or study"
        return StoreDamagedError(damaged(self.path, self.problems, fix))

    def summary(self) -> str:
        """One line: the store intact (how much was verified) or damaged."""
        if self.problems:
            return f"{self.path}: damaged: {len(self.problems)} problem(s)"
        part = f"{self.verified} of {self.chunks} chunks verified" if self.chunks else "verified"
        if self.unfinished:
            part += f", {len(self.unfinished)} not finished"
            if self.written:
                part += f" ({len(self.written)} begun but not committed, read as not run)"
        groups = f", groups {', '.join(self.groups)}" if self.groups else ""
        return f"{self.path}: ok: coordinates and metadata verified{groups}, {part}"


def verify_store(path: str | os.PathLike) -> Verification:
    """Check every checksum of the store at ``path``: the static part (its
    metadata files, their consolidated copies, the coordinates and design
    columns), each group's, and every committed chunk's data. ValueError if
    ``path`` is not a store; a StoreIOError if it cannot be read."""
    shown, real = store_paths(path)
    out = Verification(shown)
    with io_errors(shown, "read"):
        if not os.path.exists(real):
            raise ValueError(f"{shown}: no such store")
        if not os.path.isdir(real):
            raise ValueError(f"{shown}: not a store (a store is a Zarr directory)")
        static = check_static(real, shown)
        if static is None:
            check = f"{shown}/{checksums.CHECKS_DIR}/{os.path.basename(static_path(real))}"
            out.problems.append(
                f"no checksums ({check} missing: written by an older islider_rs or another "
                "program, or its checksums were deleted)"
            )
            out.unverifiable = True
            return out
        out.problems += static.problems
        out.chunked = static.chunked
        for group in sorted(set(group_dirs(real)) | set(groups_with_checksums(real))):
            found = check_static(real, shown, group)
            if found is None:
                out.problems.append(
                    f"{shown}/{group}: a group without a checksum (its writing was stopped, "
                    "or an older islider_rs wrote it)"
                )
            else:
                out.problems += found.problems
                if not found.problems:
                    out.groups.append(group)
        if static.chunked:
            if static.bad_keys & {".zgroup", ZMETADATA, *(f"{n}/.zarray" for n in static.chunked)}:
                out.problems.append(
                    f"{shown}: its chunks were not read (the metadata they are read with are "
                    "damaged)"
                )
            else:
                _scan(shown, real, static.chunked, out)
    return out


def _scan(shown: str, real: str, chunked: tuple[str, ...], out: Verification) -> None:
    import zarr

    group = zarr.open_group(real, mode="r")
    arrays: dict[str, Any] = {n: group[n] for n in chunked}
    first = arrays[chunked[-1]]
    shape, cshape = tuple(first.shape), tuple(first.chunks)
    found = scan_chunks(shown, real, arrays, chunked, shape, cshape)
    out.chunks = len(found.blocks)
    out.verified = len(found.good)
    out._blocks = found.blocks
    for key in found.blocks:
        if key in found.bad:
            out.problems.append(f"chunk {key}: {found.bad[key]}")
        elif key not in found.good:
            out.unfinished.append(key)
            if key in found.written:
                out.written.append(key)


def open_store(path: str | os.PathLike, group: str | None = None):
    """The Dataset of a store written by islider_rs (a sweep's, a study's;
    ``group``: one of its groups, e.g. an optimisation's ``"front"``),
    returned once every checksum of the store is verified (data,
    coordinates, metadata): a :class:`~islider_rs.store.StoreDamagedError`
    naming the damaged chunk or file otherwise, never changed values.
    Chunks not committed (not run yet, or begun by a stopped writer) read
    as not run: NaN metrics, ``status`` -1, ``done`` 0.

    The check reads every chunk once, at open; the Dataset is then opened
    lazily from the verified files (a variable is read when first used).
    ``islider verify STORE`` runs the same check and lists every problem."""
    import xarray as xr

    found = verify_store(path)
    if not found.ok:
        raise found.error()
    shown, real = store_paths(path)
    with io_errors(shown, "read"):
        if found.written and group is None:
            ds = xr.open_zarr(real, chunks={})  # dask: the masking stays lazy
            return _as_not_run(ds, found)
        return xr.open_zarr(real, group=group, chunks=None)


def _as_not_run(ds: Any, found: Verification):
    """``ds`` with the chunks begun but not committed shown as not run."""
    done = ds["done"]
    keep = np.ones(done.shape, dtype=bool)
    for key in found.written:
        keep[found._blocks[key]] = False
    mask = done.copy(data=keep)
    out = ds.copy()
    for name in found.chunked:
        out[name] = ds[name].where(mask, EMPTY.get(name, np.nan))
    return out
