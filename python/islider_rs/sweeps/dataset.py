"""What labels a sweep's result: its spec (what determines the numbers,
compared when a store is resumed), its attributes and its empty results
(the Dataset itself: the grid layout, :mod:`islider_rs.store.layouts`)."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from .._core import __version__
from .._vocab import METRICS
from ..store.layouts import STATUS_DOC
from ..store.spec import SPEC_ATTR


def metric_long_name(name: str) -> str:
    """A readable description of a metric of :data:`islider_rs.METRIC_NAMES`."""
    return METRICS[name].long_name if name in METRICS else name


def _drive_fields(drive: Any) -> dict[str, Any]:
    return {f.name: getattr(drive, f.name) for f in dataclasses.fields(drive)}


def sweep_spec(grid: Mapping[str, np.ndarray], base, drive, options) -> dict[str, Any]:
    """What determines the numbers of a sweep (compared on resume)."""
    return {
        "islider_rs_version": __version__,
        "dims": list(grid),
        "grid": {k: [float(x) for x in v] for k, v in grid.items()},
        # the base values of swept names do not enter the results
        "base": {k: v for k, v in base.to_dict().items() if k not in grid},
        "drive": {"class": type(drive).__name__, **_drive_fields(drive)},
        "options": options.to_dict(),
    }


def sweep_attrs(spec: dict[str, Any], base, drive, invalid: str) -> dict[str, Any]:
    """Flat, zarr- and netCDF-safe (str, float, int) dataset attributes."""
    attrs: dict[str, Any] = {
        "title": "islider_rs sweep over " + " x ".join(spec["grid"]),
        "islider_rs_version": __version__,
        "swept": " ".join(spec["grid"]),
        "drive": type(drive).__name__,
    }
    for k, v in _drive_fields(drive).items():
        if v is not None:
            attrs[f"drive_{k}"] = float(v)
    for k, v in spec["options"].items():  # netCDF has no bool, no None (tol off)
        if v is not None:
            attrs[k] = int(v) if isinstance(v, bool) else v
    attrs["invalid"] = invalid
    for k, v in base.to_dict().items():
        attrs[f"base_{k}"] = float(v)
    attrs["status_codes"] = STATUS_DOC
    attrs[SPEC_ATTR] = json.dumps(spec, sort_keys=True)
    return attrs


def empty_results(shape: tuple[int, ...]) -> dict[str, np.ndarray]:
    """NaN metrics and status -1 (not run yet) for every design."""
    out = {m: np.full(shape, np.nan) for m in METRIC_NAMES}
    out["status"] = np.full(shape, -1, dtype=np.int32)
    return out
