"""The resumable Zarr store of a sweep (grid layout) or a study (flat
layout): created empty beside its path and renamed into place (a crash
never leaves half a store) with a checksum of its static part (metadata,
coordinates, design columns: :mod:`.static`), written chunk by chunk as
chunks finish (each with its ``done`` flags and then a checksum of its
data, the commit), locked against a second writer, and resumed by a rerun
of the same sweep or study, which verifies the static part and re-reads
every finished chunk, recomputing those whose data no longer match their
checksum (docs/reliability.md); a store of a different run is refused,
naming the differences, and a damaged static part is refused, naming the
files."""

from __future__ import annotations

import glob
import json
import os
import shutil
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from . import checksums
from .chunks import Block, block_shape, blocks
from .errors import StoreDamagedError, io_errors, store_paths
from .layouts import RESULTS, FlatLayout, GridLayout
from .lock import StoreLock
from .scan import chunk_key, scan_chunks
from .spec import SPEC_ATTR, check_spec
from .static import check_static, template_differences, write_static

# leftovers of a writer that was killed (removed by the next, under the lock)
_LEFTOVERS = (".creating-", ".template-", ".stale-")


def remove_leftovers(real: str) -> None:
    """Remove what a killed writer left beside the store (we hold the lock)."""
    for kind in _LEFTOVERS:
        for tmp in glob.glob(glob.escape(real) + kind + "*"):
            shutil.rmtree(tmp, ignore_errors=True)


def damaged(shown: str, problems: list[str], fix: str = "delete it and rerun") -> str:
    """The one line of a damaged store: how many problems, the first, the fix."""
    more = f" ({len(problems)} problems; islider verify {shown} lists them)"
    return f"{shown} is damaged{more if len(problems) > 1 else ''}: {problems[0]}; {fix}"


class StoreRepairWarning(UserWarning):
    """A resumed store had finished chunks whose data were damaged or
    missing: they are recomputed (the message names them and their files);
    or its checksums were missing and are made again, from a part verified
    against the run itself."""


class Store:
    """A store of either layout (Zarr format 2, consolidated metadata; read
    it verified with :func:`~.reader.open_store`). Metrics are created
    empty (NaN fill, nothing written), ``status`` = -1 and ``done`` = 0
    (the flat layout's design columns are written whole), with the checksum
    of the static part (``.islider_checks/static``); each finished chunk
    writes its metrics, status, its ``done`` flags and then its checksum
    file (``.islider_checks/<chunk key>``), the commit.

    The store is its real path (``path``, ``path/`` and a symlink to it are
    one store); messages name ``path`` as given. Opening takes the writer's
    lock (``<real path>.lock``; StoreInUseError if another process holds
    it); :meth:`close` releases it. A new store is built at
    ``<path>.creating-<pid>`` and renamed to ``path`` when whole. An
    existing one must have an intact static part (StoreDamagedError naming
    the files) and hold ``spec`` (ValueError naming the differences); its
    finished chunks are verified against their checksums, the damaged ones
    marked not done and named in a :class:`StoreRepairWarning`
    (``stacklevel`` as :func:`warnings.warn`'s, counted from the code that
    opens the store). Without a static checksum (an older store, or the
    checksums' folder deleted) the static part must equal that of a store
    this run creates afresh (else StoreDamagedError) and is checksummed;
    without the checksums' folder no chunk can be verified and every one
    is recomputed. An operating-system error (a read-only directory, a
    full disk) is a :class:`~.errors.StoreIOError` naming the file.

    In memory: the ``done`` flags (1 byte a design) and the open arrays;
    nothing of the results."""

    def __init__(
        self,
        path: str,
        layout: GridLayout | FlatLayout,
        attrs: Mapping[str, Any],
        spec: Mapping[str, Any],
        chunk_size: int,
        *,
        stacklevel: int = 2,
    ) -> None:
        self.path, self.real = store_paths(path)
        self.kind = layout.kind
        self.lock = StoreLock(self.real, self.path)
        try:
            with io_errors(self.path):
                notes = self._open(layout, attrs, spec, chunk_size)
                self.repaired: list[str] = self._verify()
        except BaseException:
            self.lock.release()
            raise
        if notes or self.repaired:
            warnings.warn(
                self._repair_message(notes, self.repaired),
                StoreRepairWarning,
                stacklevel=stacklevel + 1,
            )

    def _open(self, layout, attrs: Mapping[str, Any], spec: Mapping[str, Any], chunk_size: int):
        """Create the store if need be, check it holds ``spec`` and that its
        static part is intact; return what was noted on the way."""
        import zarr

        path, real = self.path, self.real
        remove_leftovers(real)
        attrs = {**attrs, SPEC_ATTR: json.dumps(spec, sort_keys=True)}
        if not os.path.exists(real):
            tmp = f"{real}.creating-{os.getpid()}"
            self._create(tmp, layout, attrs, layout.chunks(chunk_size))
            os.rename(tmp, real)  # atomic: the store appears whole or not at all
        static = check_static(real, path)
        if static is not None and static.problems:
            raise StoreDamagedError(damaged(path, static.problems))
        try:
            group = zarr.open_group(real, mode="r+")
            stored_spec = group.attrs.get(SPEC_ATTR)
        except Exception as exc:  # not a zarr group at all
            raise ValueError(f"{path} exists but is not a Zarr store ({exc})") from None
        check_spec(path, stored_spec, spec, self.kind)
        self.group = group
        # opened once (a lookup in the group costs about as much as a write)
        try:
            self.arrays: dict[str, Any] = {n: self.group[n] for n in RESULTS}
        except KeyError as exc:
            raise ValueError(
                f"{path} is an incomplete {self.kind} store (no variable {exc}); delete it"
            ) from None
        self.cshape = tuple(self.arrays["done"].chunks)
        self.done = np.zeros(self.arrays["done"].shape, dtype=bool)
        notes = []
        checks = os.path.join(real, checksums.CHECKS_DIR)
        self.lost_checks = not os.path.isdir(checks)
        if self.lost_checks:
            os.makedirs(checks)
            notes.append(
                f"its checksums' folder {path}/{checksums.CHECKS_DIR} was missing: its "
                f"coordinates and metadata equal this {self.kind}'s and are checksummed again, "
                "but none of its chunks can be verified: every chunk is recomputed"
            )
        if static is None:
            self._match_template(layout, attrs)
            if not notes:
                notes.append(
                    "it had no checksum of its coordinates and metadata (written by an older "
                    f"islider_rs): they equal this {self.kind}'s and are checksummed now"
                )
        checksums.remove_unfinished(real)
        return notes

    def _match_template(self, layout, attrs: Mapping[str, Any]) -> None:
        """With no static checksum to verify against, compare the static part
        with that of a store this run creates afresh (its template, beside
        it; the store's own chunks); the same: checksum it, else refuse."""
        tmp = f"{self.real}.template-{os.getpid()}"
        try:
            self._create(tmp, layout, attrs, self.cshape, static=False)
            diffs = template_differences(self.real, self.path, tmp, RESULTS)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        if diffs:
            raise StoreDamagedError(
                f"{self.path} has no checksum of its coordinates and metadata, and "
                f"{diffs[0]}{f' (and {len(diffs) - 1} more)' if len(diffs) > 1 else ''}: "
                "it cannot be verified; delete it and rerun"
            )
        write_static(self.real, chunked=RESULTS)

    def _repair_message(self, notes: list[str], problems: list[str]) -> str:
        parts = list(notes)
        if problems and self.lost_checks:
            parts.append(f"{len(problems)} finished chunk(s) recomputed")
        elif problems:
            parts.append(
                f"{len(problems)} finished chunk(s) were damaged or missing and are "
                "recomputed: " + "; ".join(problems[:5]) + ("; ..." if len(problems) > 5 else "")
            )
        return f"{self.path}: " + "; ".join(parts)

    def close(self) -> None:
        """Release the writer's lock (the store stays readable)."""
        self.lock.release()

    @staticmethod
    def _create(
        path: str, layout, attrs: Mapping[str, Any], cshape: tuple[int, ...], static: bool = True
    ) -> None:
        """The empty store at ``path`` (and, with ``static``, its static
        checksum: the store is whole once that is written)."""
        import dask.array as da

        shape = layout.shape
        # one dask chunk each: never computed, only the template of the arrays
        data: dict[str, Any] = {m: da.full(shape, np.nan, chunks=shape) for m in METRIC_NAMES}
        data["status"] = np.full(shape, -1, dtype=np.int32)
        data["done"] = np.zeros(shape, dtype=np.int8)
        ds = layout.dataset(data, attrs)
        encoding = {v: {"chunks": cshape} for v in ds.data_vars}
        # compute=False: metadata and the numpy arrays only; the NaN metrics
        # are the arrays' fill value, never written
        ds.to_zarr(
            path, mode="w-", compute=False, encoding=encoding, zarr_format=2, consolidated=True
        )
        os.makedirs(os.path.join(path, checksums.CHECKS_DIR))
        if static:
            write_static(path, chunked=RESULTS)

    # -- integrity ----------------------------------------------------------

    def blocks(self) -> list[Block]:
        """Every chunk of the store, in the order of their keys."""
        return blocks(self.arrays["done"].shape, self.cshape)

    def _key(self, block: Block) -> str:
        """The zarr chunk key of a block ("2.0"; "2" in the flat layout)."""
        return chunk_key(block, self.cshape)

    def _check_path(self, block: Block) -> str:
        return os.path.join(self.real, checksums.CHECKS_DIR, self._key(block))

    def _verify(self) -> list[str]:
        """Mark the chunks whose checksum file matches their data as done;
        return what was wrong with the others that were finished (their
        checksums are removed: they are recomputed)."""
        shape = tuple(self.arrays["done"].shape)
        found = scan_chunks(self.path, self.real, self.arrays, RESULTS, shape, self.cshape)
        for key in found.good:
            self.done[found.blocks[key]] = True
        problems = []
        for key, block in found.blocks.items():
            if key in found.bad:
                problems.append(f"chunk {key}: {found.bad[key]}")
                os.unlink(self._check_path(block))
            elif key in found.marked:
                check = f"{self.path}/{checksums.CHECKS_DIR}/{key}"
                problems.append(f"chunk {key}: no checksum ({check} missing)")
        return problems

    def _file(self, name: str, block: Block) -> str:
        return f"{self.path}/{name}/{self._key(block)}"

    def _read_or_fail(self, name: str, where: Any) -> np.ndarray:
        try:
            return self.arrays[name][where]
        except Exception as exc:
            raise ValueError(
                f"{self.path}: cannot read {name!r} ({type(exc).__name__}: {exc}); the store is "
                "damaged: delete it and rerun"
            ) from None

    # -- writing and reading ------------------------------------------------

    def write(self, block: Block, res: Mapping[str, np.ndarray]) -> None:
        """Store a finished chunk's metrics and status (flat, C order),
        then its done flags, then its checksum (the commit)."""
        shape = block_shape(block)
        stored: dict[str, np.ndarray] = {}
        for m in METRIC_NAMES:
            stored[m] = np.asarray(res[m], dtype=np.float64).reshape(shape)
        stored["status"] = np.asarray(res["status"], dtype=np.int32).reshape(shape)
        stored["done"] = np.ones(shape, dtype=np.int8)
        for name in RESULTS:  # the done flags after the data
            with io_errors(self.path, "write", self._file(name, block)):
                self.arrays[name][block] = stored[name]
        # last, the commit: the checksum of what was written (atomically)
        check = self._check_path(block)
        with io_errors(
            self.path, "write", f"{self.path}/{checksums.CHECKS_DIR}/{self._key(block)}"
        ):
            checksums.write(check, checksums.digest(stored))
        self.done[block] = True

    def read(self, name: str) -> np.ndarray:
        """One whole variable, as stored (no fill-value masking)."""
        return np.asarray(self._read_or_fail(name, ...))

    def read_block(self, block: Block) -> dict[str, np.ndarray]:
        """The metrics and status of a finished chunk, from the store."""
        return {n: np.asarray(self._read_or_fail(n, block)) for n in (*METRIC_NAMES, "status")}
