"""A sweep's Zarr store: created empty beside its path and renamed into
place (a crash never leaves half a store), written block by block as blocks
finish (each with its ``done`` flags and then a checksum of its data, the
commit), locked against a second writer, and resumed by a rerun of the same
sweep, which re-reads every finished block and recomputes those whose data
no longer match their checksum (docs/reliability.md); a store of a
different sweep is refused, naming the differences."""

from __future__ import annotations

import glob
import hashlib
import json
import os
import shutil
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from .dataset import SPEC_ATTR, sweep_dataset
from .grid import Block, block_shape, blocks, chunk_shape, grid_shape
from .lock import StoreLock

# the per-block checksums, one small file each, in the store's directory
# (zarr ignores a directory without .zarray/.zgroup)
CHECKS_DIR = ".islider_checks"


class StoreRepairWarning(UserWarning):
    """A resumed store had finished blocks whose data were damaged or
    missing: they are recomputed (the message names them and their files)."""


def is_netcdf(path: str | os.PathLike) -> bool:
    return str(path).endswith((".nc", ".nc4", ".netcdf"))


def netcdf_stem(path: str) -> str:
    """The path without its NetCDF suffix."""
    for suffix in (".nc", ".nc4", ".netcdf"):
        if path.endswith(suffix):
            return path[: -len(suffix)]
    return path


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, Mapping):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _short(v: Any) -> str:
    if isinstance(v, list):
        if len(v) <= 4:
            return repr(v)
        return f"{len(v)} values [{v[0]!r} .. {v[-1]!r}]"
    return repr(v)


def spec_differences(stored: dict[str, Any], wanted: dict[str, Any]) -> list[str]:
    a, b = _flatten(stored), _flatten(wanted)
    diffs = []
    for key in sorted(set(a) | set(b)):
        if key not in a:
            diffs.append(f"{key}: not in the store, {_short(b[key])} now")
        elif key not in b:
            diffs.append(f"{key}: {_short(a[key])} in the store, not swept now")
        elif a[key] != b[key]:
            diffs.append(f"{key}: {_short(a[key])} in the store, {_short(b[key])} now")
    return diffs


def check_spec(path: str, stored_json: Any, spec: dict[str, Any]) -> None:
    """ValueError unless the stored spec (the store's attribute as zarr
    reads it: a JSON string, or None) is the wanted one."""
    if stored_json is None:
        raise ValueError(f"{path} exists but is not an islider_rs sweep store (no {SPEC_ATTR})")
    stored = json.loads(stored_json)
    diffs = spec_differences(stored, json.loads(json.dumps(spec)))
    if diffs:
        raise ValueError(
            f"{path} holds a different sweep; use another store or delete it. Differences: "
            + "; ".join(diffs[:6])
            + (f"; and {len(diffs) - 6} more" if len(diffs) > 6 else "")
        )


class Store:
    """A sweep's Zarr store (format 2, consolidated metadata, so that plain
    ``xarray.open_zarr(path)`` reads it at any time). Metrics are created
    empty (NaN fill, nothing written), ``status`` = -1 and ``done`` = 0; each
    finished block writes its metrics, status, its ``done`` flags and then
    its checksum file (``.islider_checks/<chunk key>``), the commit.

    Opening takes the writer's lock (``<path>.lock``; StoreInUseError if
    another process holds it); :meth:`close` releases it. A new store is
    built at ``<path>.creating-<pid>`` and renamed to ``path`` when whole.

    In memory: the ``done`` flags (1 byte a design) and the open arrays;
    nothing of the results."""

    def __init__(self, path: str, grid, attrs, spec, chunk_size: int) -> None:
        import zarr

        self.path = path
        self.lock = StoreLock(path)
        try:
            # leftovers of a creation that was killed (we hold the lock: ours alone)
            for tmp in glob.glob(glob.escape(path) + ".creating-*"):
                shutil.rmtree(tmp, ignore_errors=True)
            if not os.path.exists(path):
                tmp = f"{path}.creating-{os.getpid()}"
                self._create(tmp, grid, attrs, chunk_shape(grid_shape(grid), chunk_size))
                os.rename(tmp, path)  # atomic: the store appears whole or not at all
            try:
                group = zarr.open_group(path, mode="r+")
                stored_spec = group.attrs.get(SPEC_ATTR)
            except Exception as exc:  # not a zarr group at all
                raise ValueError(f"{path} exists but is not a Zarr store ({exc})") from None
            check_spec(path, stored_spec, spec)
            self.group = group
            # opened once (a lookup in the group costs about as much as a write)
            try:
                self.arrays: dict[str, Any] = {
                    n: self.group[n] for n in (*METRIC_NAMES, "status", "done")
                }
            except KeyError as exc:
                raise ValueError(
                    f"{path} is an incomplete sweep store (no variable {exc}); delete it"
                ) from None
            self.cshape = tuple(self.arrays["done"].chunks)
            self.done = np.zeros(self.arrays["done"].shape, dtype=bool)
            # a checksum a killed writer had not yet renamed into place
            for tmp in glob.glob(os.path.join(glob.escape(path), CHECKS_DIR, "*.tmp-*")):
                os.unlink(tmp)
            self.repaired: list[str] = self._verify()
        except BaseException:
            self.lock.release()
            raise

    def close(self) -> None:
        """Release the writer's lock (the store stays readable)."""
        self.lock.release()

    @staticmethod
    def _create(path, grid, attrs, cshape) -> None:
        import dask.array as da

        shape = grid_shape(grid)
        # one dask chunk each: never computed, only the template of the arrays
        data: dict[str, Any] = {m: da.full(shape, np.nan, chunks=shape) for m in METRIC_NAMES}
        data["status"] = np.full(shape, -1, dtype=np.int32)
        data["done"] = np.zeros(shape, dtype=np.int8)
        ds = sweep_dataset(grid, data, attrs)
        encoding = {v: {"chunks": cshape} for v in ds.data_vars}
        # compute=False: metadata and the small numpy arrays only; the NaN
        # metrics are the arrays' fill value, never written
        ds.to_zarr(
            path, mode="w-", compute=False, encoding=encoding, zarr_format=2, consolidated=True
        )
        os.makedirs(os.path.join(path, CHECKS_DIR))

    # -- integrity ----------------------------------------------------------

    def _key(self, block: Block) -> str:
        """The zarr chunk key of a block ("2.0")."""
        return ".".join(str(s.start // c) for s, c in zip(block, self.cshape, strict=True))

    def _check_path(self, block: Block) -> str:
        return os.path.join(self.path, CHECKS_DIR, self._key(block))

    @staticmethod
    def _digest(res: Mapping[str, np.ndarray]) -> str:
        """The block's checksum file: a SHA-256 of each variable's stored
        values (metrics, status, done), one ``name digest`` line each, so
        that a mismatch names the variable whose chunk changed."""
        lines = []
        for name in (*METRIC_NAMES, "status", "done"):
            h = hashlib.sha256(np.ascontiguousarray(res[name]).tobytes()).hexdigest()
            lines.append(f"{name} {h}")
        return "\n".join(lines)

    def _verify(self) -> list[str]:
        """Mark the blocks whose checksum file matches their data as done;
        return what was wrong with the blocks marked done that do not."""
        problems = []
        for block in blocks(self.arrays["done"].shape, self.cshape):
            check = self._check_path(block)
            want = _read_text(check)
            if want is None:
                try:
                    marked = bool(np.asarray(self.arrays["done"][block]).any())
                except Exception:  # a damaged done chunk: the block is redone
                    marked = True
                if marked:
                    problems.append(f"chunk {self._key(block)}: no checksum ({check} missing)")
                continue
            stored, bad = {}, None
            for name in (*METRIC_NAMES, "status", "done"):
                try:
                    stored[name] = np.asarray(self.arrays[name][block])
                except Exception as exc:  # a damaged chunk: blosc, truncation, ...
                    bad = f"{self._file(name, block)} unreadable ({type(exc).__name__}: {exc})"
                    break
            got = self._digest(stored) if bad is None else None
            if got is not None and got != want:
                have = dict(line.split(" ", 1) for line in got.splitlines())
                old = dict(ln.split(" ", 1) for ln in want.splitlines() if " " in ln)
                changed = [self._file(n, block) for n in have if old.get(n) != have[n]]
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
                stacklevel=4,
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
        check = self._check_path(block)
        tmp = f"{check}.tmp-{os.getpid()}"
        with open(tmp, "w", encoding="ascii") as f:
            f.write(self._digest(stored))
        os.replace(tmp, check)
        self.done[block] = True

    def read(self, name: str) -> np.ndarray:
        """One whole variable, as stored (no fill-value masking)."""
        return np.asarray(self._read_or_fail(name, ...))

    def dataset(self):
        """The sweep as an xarray Dataset opened lazily from the store: a
        variable is read when first used (and then kept, xarray's cache);
        ``.load()`` reads them all."""
        import xarray as xr

        ds = xr.open_zarr(self.path, chunks=None)
        return ds[[*METRIC_NAMES, "status"]]  # the order of an in-memory sweep


def _read_text(path: str) -> str | None:
    try:
        with open(path, encoding="ascii") as f:
            return f.read().strip()
    except (FileNotFoundError, UnicodeDecodeError):
        return None
