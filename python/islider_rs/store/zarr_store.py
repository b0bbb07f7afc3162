"""The resumable Zarr store of a sweep (grid layout) or a study (flat
layout): created empty beside its path and renamed into place (a crash
never leaves half a store), written chunk by chunk as chunks finish (each
with its ``done`` flags and then a checksum of its data, the commit),
locked against a second writer, and resumed by a rerun of the same sweep
or study, which re-reads every finished chunk and recomputes those whose
data no longer match their checksum (docs/reliability.md); a store of a
different run is refused, naming the differences."""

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
from .layouts import RESULTS, FlatLayout, GridLayout
from .lock import StoreLock
from .spec import SPEC_ATTR, check_spec


class StoreRepairWarning(UserWarning):
    """A resumed store had finished chunks whose data were damaged or
    missing: they are recomputed (the message names them and their files)."""


class Store:
    """A store of either layout (Zarr format 2, consolidated metadata, so
    that plain ``xarray.open_zarr(path)`` reads it at any time). Metrics
    are created empty (NaN fill, nothing written), ``status`` = -1 and
    ``done`` = 0 (the flat layout's design columns are written whole);
    each finished chunk writes its metrics, status, its ``done`` flags and
    then its checksum file (``.islider_checks/<chunk key>``), the commit.

    Opening takes the writer's lock (``<path>.lock``; StoreInUseError if
    another process holds it); :meth:`close` releases it. A new store is
    built at ``<path>.creating-<pid>`` and renamed to ``path`` when whole.
    An existing one must hold ``spec`` (ValueError naming the differences);
    its finished chunks are verified against their checksums, the damaged
    ones marked not done and named in a :class:`StoreRepairWarning`
    (``stacklevel`` as :func:`warnings.warn`'s, counted from the code that
    opens the store).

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
        import zarr

        self.path = path
        self.kind = layout.kind
        self.lock = StoreLock(path)
        try:
            # leftovers of a creation that was killed (we hold the lock: ours alone)
            for tmp in glob.glob(glob.escape(path) + ".creating-*"):
                shutil.rmtree(tmp, ignore_errors=True)
            if not os.path.exists(path):
                tmp = f"{path}.creating-{os.getpid()}"
                attrs = {**attrs, SPEC_ATTR: json.dumps(spec, sort_keys=True)}
                self._create(tmp, layout, attrs, layout.chunks(chunk_size))
                os.rename(tmp, path)  # atomic: the store appears whole or not at all
            try:
                group = zarr.open_group(path, mode="r+")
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
            checksums.remove_unfinished(path)
            self.repaired: list[str] = self._verify(stacklevel + 2)
        except BaseException:
            self.lock.release()
            raise

    def close(self) -> None:
        """Release the writer's lock (the store stays readable)."""
        self.lock.release()

    @staticmethod
    def _create(path: str, layout, attrs: Mapping[str, Any], cshape: tuple[int, ...]) -> None:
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

    # -- integrity ----------------------------------------------------------

    def blocks(self) -> list[Block]:
        """Every chunk of the store, in the order of their keys."""
        return blocks(self.arrays["done"].shape, self.cshape)

    def _key(self, block: Block) -> str:
        """The zarr chunk key of a block ("2.0"; "2" in the flat layout)."""
        return ".".join(str(s.start // c) for s, c in zip(block, self.cshape, strict=True))

    def _check_path(self, block: Block) -> str:
        return os.path.join(self.path, checksums.CHECKS_DIR, self._key(block))

    def _verify(self, stacklevel: int) -> list[str]:
        """Mark the chunks whose checksum file matches their data as done;
        return what was wrong with the chunks marked done that do not."""
        problems = []
        for block in self.blocks():
            check = self._check_path(block)
            want = checksums.read(check)
            if want is None:
                try:
                    marked = bool(np.asarray(self.arrays["done"][block]).any())
                except Exception:  # a damaged done chunk: the chunk is redone
                    marked = True
                if marked:
                    problems.append(f"chunk {self._key(block)}: no checksum ({check} missing)")
                continue
            stored, bad = {}, None
            for name in RESULTS:
                try:
                    stored[name] = np.asarray(self.arrays[name][block])
                except Exception as exc:  # a damaged chunk: blosc, truncation, ...
                    bad = f"{self._file(name, block)} unreadable ({type(exc).__name__}: {exc})"
                    break
            got = checksums.digest(stored) if bad is None else None
            if got is not None and got != want:
                changed = [self._file(n, block) for n in checksums.changed(got, want)]
                bad = "data differ from their checksum (changed or missing: "
                bad += ", ".join(changed) + ")"
            if bad is None:
                self.done[block] = True
            else:
                problems.append(f"chunk {self._key(block)}: {bad}")
                os.unlink(check)
        if problems:
            warnings.warn(
                f"{self.path}: {len(problems)} finished chunk(s) were damaged or missing and are "
                "recomputed: " + "; ".join(problems[:5]) + ("; ..." if len(problems) > 5 else ""),
                StoreRepairWarning,
                stacklevel=stacklevel,
            )
        return problems

    def _file(self, name: str, block: Block) -> str:
        return os.path.join(self.path, name, self._key(block))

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
            self.arrays[m][block] = stored[m]
        stored["status"] = np.asarray(res["status"], dtype=np.int32).reshape(shape)
        self.arrays["status"][block] = stored["status"]
        stored["done"] = np.ones(shape, dtype=np.int8)
        self.arrays["done"][block] = stored["done"]
        # last, the commit: the checksum of what was written (atomically)
        checksums.write(self._check_path(block), checksums.digest(stored))
        self.done[block] = True

    def read(self, name: str) -> np.ndarray:
        """One whole variable, as stored (no fill-value masking)."""
        return np.asarray(self._read_or_fail(name, ...))

    def read_block(self, block: Block) -> dict[str, np.ndarray]:
        """The metrics and status of a finished chunk, from the store."""
        return {n: np.asarray(self._read_or_fail(n, block)) for n in (*METRIC_NAMES, "status")}

    def dataset(self):
        """The results as an xarray Dataset opened lazily from the store: a
        variable is read when first used (and then kept, xarray's cache);
        ``.load()`` reads them all."""
        import xarray as xr

        ds = xr.open_zarr(self.path, chunks=None)
        return ds[[*METRIC_NAMES, "status"]]  # the order of an in-memory result


def add_group(path: str, name: str, ds) -> None:
    """Write a finished Dataset as group ``name`` of the store at ``path``
    (e.g. an optimisation's front beside its sample) and consolidate the
    store's metadata again. The checksums' directory is no part of the Zarr
    hierarchy, so zarr's warning that it is not a component of one is
    expected there (and only that warning is silenced)."""
    with warnings.catch_warnings():
        warnings.filterwarnings(
            "ignore",
            message=f"Object at {checksums.CHECKS_DIR} is not recognized",
            category=UserWarning,
        )
        ds.to_zarr(path, group=name, mode="w", zarr_format=2, consolidated=True)
