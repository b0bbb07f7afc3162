"""A study's Zarr store: a flat list of designs along one dimension
("sample" or "design"), the design columns written when it is created, the
metrics written chunk by chunk as they finish (each with its ``done``
flags), and resumed by a rerun of the same study; a store of a different
study is refused, naming the differences (the sweeps' check)."""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from .._vocab import METRICS, PARAMS
from ..sweeps.dataset import SPEC_ATTR, STATUS_DOC, sweep_attrs, sweep_spec
from ..sweeps.store import check_spec


def study_spec(study: str, base, drive, options, columns: Mapping[str, np.ndarray]) -> dict:
    """What determines a study's numbers (compared when its store is
    resumed): the version, base design, drive, run options and a digest
    of the design columns."""
    spec = sweep_spec({}, base, drive, options)
    spec.update(
        study=study,
        base=base.to_dict(),
        samples=columns_digest(columns),
        n=len(next(iter(columns.values()))),
    )
    return spec


def study_attrs(title: str, base, drive, options, **extra: Any) -> dict[str, Any]:
    """Flat, zarr-safe attributes: the sweeps' (drive, run options, base
    design, status codes; what the charts' titles read) and ``extra``."""
    attrs = sweep_attrs(sweep_spec({}, base, drive, options), base, drive, "nan")
    attrs.pop(SPEC_ATTR)
    attrs.pop("swept")
    attrs.pop("invalid")
    return {**attrs, "title": title, **extra}


def columns_digest(columns: Mapping[str, np.ndarray]) -> str:
    """A SHA-256 of the design columns (names and bits): what a resumed
    store must hold, without writing 10⁵ numbers into its attributes."""
    h = hashlib.sha256()
    for name, col in columns.items():
        h.update(name.encode())
        h.update(np.ascontiguousarray(col, dtype=np.float64).tobytes())
    return h.hexdigest()


def design_dataset(dim: str, columns: Mapping[str, Any], results: Mapping[str, Any], attrs=None):
    """An xarray Dataset along ``dim``: one variable per design column
    (units and long names from the parameter table), per metric and
    ``status`` (and ``done`` when given)."""
    import xarray as xr

    variables: dict[str, Any] = {}
    for k, v in columns.items():
        variables[k] = (dim, v, {"units": PARAMS[k].unit, "long_name": PARAMS[k].long_name})
    for m in METRIC_NAMES:
        if m in results:
            variables[m] = (
                dim,
                results[m],
                {"units": METRICS[m].unit, "long_name": METRICS[m].long_name},
            )
    variables["status"] = (
        dim,
        results["status"],
        {"long_name": "design status", "description": STATUS_DOC},
    )
    if "done" in results:
        variables["done"] = (dim, results["done"], {"long_name": "1 = this design has been run"})
    return xr.Dataset(variables, attrs=dict(attrs or {}))


class SampleStore:
    """The store of a flat list of designs (format 2, consolidated, so that
    ``xarray.open_zarr(path)`` reads it at any time). In memory: the
    ``done`` flags and the open arrays."""

    def __init__(
        self,
        path: str,
        dim: str,
        columns: Mapping[str, np.ndarray],
        attrs: Mapping[str, Any],
        spec: Mapping[str, Any],
        chunk: int,
    ) -> None:
        import zarr

        self.path = path
        if os.path.exists(path):
            try:
                group = zarr.open_group(path, mode="r+")
            except Exception as exc:  # not a zarr group at all
                raise ValueError(f"{path} exists but is not a Zarr store ({exc})") from None
            check_spec(path, group.attrs.get(SPEC_ATTR), dict(spec))
        else:
            self._create(path, dim, columns, attrs, spec, chunk)
            group = zarr.open_group(path, mode="r+")
        self.group = group
        self.arrays: dict[str, Any] = {n: group[n] for n in (*METRIC_NAMES, "status", "done")}
        self.chunk = int(self.arrays["done"].chunks[0])
        self.done = np.asarray(self.arrays["done"][...]).astype(bool)

    @staticmethod
    def _create(path, dim, columns, attrs, spec, chunk) -> None:
        import dask.array as da

        n = len(next(iter(columns.values())))
        results: dict[str, Any] = {m: da.full((n,), np.nan, chunks=(n,)) for m in METRIC_NAMES}
        results["status"] = np.full(n, -1, dtype=np.int32)
        results["done"] = np.zeros(n, dtype=np.int8)
        ds = design_dataset(
            dim, columns, results, {**attrs, SPEC_ATTR: json.dumps(spec, sort_keys=True)}
        )
        encoding = {v: {"chunks": (chunk,)} for v in ds.data_vars}
        # compute=False: metadata and the numpy arrays; the NaN metrics are
        # the arrays' fill value, never written
        ds.to_zarr(
            path, mode="w-", compute=False, encoding=encoding, zarr_format=2, consolidated=True
        )

    def write(self, block: slice, res: Mapping[str, np.ndarray]) -> None:
        for m in METRIC_NAMES:
            self.arrays[m][block] = res[m]
        self.arrays["status"][block] = res["status"]
        self.arrays["done"][block] = np.ones(block.stop - block.start, dtype=np.int8)  # the commit
        self.done[block] = True

    def read(self, block: slice) -> dict[str, np.ndarray]:
        """The metrics and status of a finished block, from the store."""
        out = {m: np.asarray(self.arrays[m][block]) for m in METRIC_NAMES}
        out["status"] = np.asarray(self.arrays["status"][block])
        return out
