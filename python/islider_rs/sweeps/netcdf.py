"""A sweep's NetCDF output (``islider sweep --out x.nc``): which paths name
a NetCDF file rather than a store, and the stem of such a path."""

from __future__ import annotations

import os

SUFFIXES = (".nc", ".nc4", ".netcdf")


def is_netcdf(path: str | os.PathLike) -> bool:
    return str(path).endswith(SUFFIXES)


def netcdf_stem(path: str) -> str:
    """The path without its NetCDF suffix."""
    for suffix in SUFFIXES:
        if path.endswith(suffix):
            return path[: -len(suffix)]
    return path
