"""The formats of a sweep's output (``islider sweep --out P``): a Zarr
store (``.zarr``, or a path without a suffix), a NetCDF file (``.nc``,
``.nc4``, ``.netcdf``) or a CSV table (``.csv``), told by the suffix; any
other suffix is refused, naming the three. A file output is computed in a
sidecar store beside it (``<stem>.partial.zarr``, the resumable part),
written from there and the sidecar removed."""

from __future__ import annotations

import importlib.util
import os

NETCDF = (".nc", ".nc4", ".netcdf")
CSV = (".csv",)
ZARR = (".zarr",)
# the engines xarray writes NetCDF with, in its order of preference
_NETCDF_ENGINES = ("netCDF4", "h5netcdf", "scipy")


def is_netcdf(path: str | os.PathLike) -> bool:
    return str(path).endswith(NETCDF)


def out_format(path: str | os.PathLike) -> str:
    """ "zarr", "netcdf" or "csv" for ``path`` (ValueError for another
    suffix, naming the three; for NetCDF without a library to write it)."""
    p = os.fspath(path).rstrip("/" + os.sep)
    suffix = os.path.splitext(p)[1].lower()
    if suffix in NETCDF:
        if not any(importlib.util.find_spec(e) for e in _NETCDF_ENGINES):
            raise ValueError(
                f"--out {p}: writing NetCDF needs netCDF4, h5netcdf or scipy, and none is "
                "installed (pip install netCDF4); or give a .zarr or .csv output"
            )
        return "netcdf"
    if suffix in CSV:
        return "csv"
    if suffix in ZARR or suffix == "":
        return "zarr"
    raise ValueError(
        f"--out {p}: unknown output suffix {suffix!r}; give a Zarr store (.zarr), a NetCDF "
        "file (.nc) or a CSV table (.csv)"
    )


def sidecar(path: str) -> str:
    """The store a file output is computed in: ``<stem>.partial.zarr``."""
    return os.path.splitext(path)[0] + ".partial.zarr"
