"""Charts of a sweep store on disk (Zarr directory or NetCDF file): open it
and draw a map or a line chart, named after the store by default."""

from __future__ import annotations

import os
from typing import Any

from .sweep_charts import line_chart, sweep_map

_STORE_SUFFIXES = (".zarr", ".nc", ".nc4", ".netcdf")


def open_store(path: str | os.PathLike):
    """A sweep store as a loaded Dataset: a Zarr directory read through the
    verifying reader (:func:`islider_rs.open_store`: a damaged store raises,
    naming the damage), or a NetCDF file (which has no checksums)."""
    import xarray as xr

    from ..store.reader import open_store as open_verified

    p = os.fspath(path)
    if not os.path.exists(p):
        raise ValueError(f"{p}: no such sweep store")
    if os.path.isfile(p):
        with xr.open_dataset(p) as ds:
            return ds.load()
    with open_verified(p) as ds:
        return ds.load()


def _stem(path: str | os.PathLike) -> str:
    stem = os.fspath(path).rstrip("/\\")
    for suffix in _STORE_SUFFIXES:
        if stem.endswith(suffix):
            return stem[: -len(suffix)]
    return stem


def chart_store(
    path: str | os.PathLike,
    x: str = "d",
    y: str | None = "e",
    metric: str = "dwell_right",
    out: str | os.PathLike | None = None,
    reduce: str | None = None,
    **sel: Any,
) -> list[str]:
    """Open a sweep store (Zarr or NetCDF) and chart it: :func:`sweep_map`
    of ``metric`` over (x, y), or with ``y=None`` a :func:`line_chart`
    against x (one line per value of the one other swept parameter left
    after ``**sel``). Default output beside the store,
    ``<store>_<metric>_<x>[_<y>]``; returns the files written."""
    ds = open_store(path)
    stem = _stem(path)
    if y is None:
        left = [d for d in ds[metric].dims if d != x and d not in sel] if metric in ds else []
        hue = left[0] if len(left) == 1 else None
        default = f"{stem}_{metric}_{x}"
        return line_chart(ds, x, metric, hue=hue, out=out if out else default, **sel)
    default = f"{stem}_{metric}_{x}_{y}"
    return sweep_map(ds, x, y, metric, reduce=reduce, out=out if out else default, **sel)
