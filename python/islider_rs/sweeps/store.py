"""A sweep's Zarr store: created empty, written block by block as blocks
finish (each with its ``done`` flags), and resumed by a rerun of the same
sweep; a store of a different sweep is refused, naming the differences."""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from .dataset import SPEC_ATTR, sweep_dataset
from .grid import Block, block_shape, chunk_shape, grid_shape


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


def check_spec(path: str, stored_json: str | None, spec: dict[str, Any]) -> None:
    """ValueError unless the stored spec is the wanted one."""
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
    finished block writes its metrics, status and then its ``done`` flags.

    In memory: the ``done`` flags (1 byte a design) and the open arrays;
    nothing of the results."""

    def __init__(self, path: str, grid, attrs, spec, chunk_size: int) -> None:
        import zarr

        self.path = path
        if os.path.exists(path):
            try:
                group = zarr.open_group(path, mode="r+")
            except Exception as exc:  # not a zarr group at all
                raise ValueError(f"{path} exists but is not a Zarr store ({exc})") from None
            check_spec(path, group.attrs.get(SPEC_ATTR), spec)
            self.group = group
        else:
            self._create(path, grid, attrs, chunk_shape(grid_shape(grid), chunk_size))
            self.group = zarr.open_group(path, mode="r+")
        # opened once (a lookup in the group costs about as much as a write)
        self.arrays: dict[str, Any] = {n: self.group[n] for n in (*METRIC_NAMES, "status", "done")}
        self.cshape = tuple(self.arrays["done"].chunks)
        self.done = np.asarray(self.arrays["done"][...]).astype(bool)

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

    def write(self, block: Block, res: Mapping[str, np.ndarray]) -> None:
        shape = block_shape(block)
        for m in METRIC_NAMES:
            self.arrays[m][block] = res[m].reshape(shape)
        self.arrays["status"][block] = res["status"].reshape(shape)
        self.arrays["done"][block] = np.ones(shape, dtype=np.int8)  # last: the commit
        self.done[block] = True

    def read(self, name: str) -> np.ndarray:
        """One whole variable, as stored (no fill-value masking)."""
        return np.asarray(self.arrays[name][...])

    def dataset(self):
        """The sweep as an xarray Dataset opened lazily from the store: a
        variable is read when first used (and then kept, xarray's cache);
        ``.load()`` reads them all."""
        import xarray as xr

        ds = xr.open_zarr(self.path, chunks=None)
        return ds[[*METRIC_NAMES, "status"]]  # the order of an in-memory sweep
