"""The two layouts of a result, in memory or in a store: ``grid``, a
sweep's outer product (one dimension per swept name, its values the
coordinates), and ``flat``, a study's list of designs along one dimension
("sample" or "design", the design columns as variables beside the
metrics). Each knows its shape, cuts it into a store's chunks and labels
its data as an :class:`xarray.Dataset` with units and long names from the
vocabulary."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from .._vocab import METRICS, PARAMS
from .chunks import chunk_shape

STATUS_DOC = (
    "0 = ok; > 0 = the design breaks the rule with that code (DesignError.rule); -1 = not run yet"
)
#: The variables a store writes for each finished chunk (and checksums).
RESULTS = (*METRIC_NAMES, "status", "done")


def result_variables(dims: tuple[str, ...], data: Mapping[str, Any]) -> dict[str, tuple]:
    """The Dataset variables of the metrics in ``data`` (in the order of
    METRIC_NAMES), ``status`` and, when given, ``done``."""
    variables: dict[str, tuple] = {}
    for m in METRIC_NAMES:
        if m in data:
            meta = {"units": METRICS[m].unit, "long_name": METRICS[m].long_name}
            variables[m] = (dims, data[m], meta)
    variables["status"] = (
        dims,
        data["status"],
        {"long_name": "design status", "description": STATUS_DOC},
    )
    if "done" in data:
        variables["done"] = (dims, data["done"], {"long_name": "1 = this design has been run"})
    return variables


class GridLayout:
    """A sweep's outer product: ``grid`` is {Params field: 1-D values}, one
    dimension each, in order; a store's chunks are blocks of the trailing
    dimensions (:func:`~islider_rs.store.chunks.chunk_shape`)."""

    kind = "sweep"  # what the store's messages call its run

    def __init__(self, grid: Mapping[str, np.ndarray]) -> None:
        self.grid = grid
        self.shape: tuple[int, ...] = tuple(len(v) for v in grid.values())

    def chunks(self, chunk_size: int) -> tuple[int, ...]:
        return chunk_shape(self.shape, chunk_size)

    def dataset(self, data: Mapping[str, Any], attrs: Mapping[str, Any]):
        """One dim per grid name (coordinates with units and long names),
        one variable per metric, ``status`` (and ``done`` when given)."""
        import xarray as xr

        coords = {
            k: (k, v, {"units": PARAMS[k].unit, "long_name": PARAMS[k].long_name})
            for k, v in self.grid.items()
        }
        variables = result_variables(tuple(self.grid), data)
        return xr.Dataset(variables, coords=coords, attrs=dict(attrs))


class FlatLayout:
    """A study's list of designs along ``dim``: ``columns`` is {Params
    field: (n,) values}, stored as variables; a store's chunks are runs of
    ``chunk_size`` designs."""

    kind = "study"

    def __init__(self, dim: str, columns: Mapping[str, np.ndarray]) -> None:
        self.dim = dim
        self.columns = columns
        self.shape: tuple[int, ...] = (len(next(iter(columns.values()))),)

    def chunks(self, chunk_size: int) -> tuple[int, ...]:
        return (chunk_size,)

    def dataset(self, data: Mapping[str, Any], attrs: Mapping[str, Any] | None = None):
        """One variable per design column (units and long names from the
        parameter table), per metric given and ``status`` (and ``done``)."""
        import xarray as xr

        variables: dict[str, tuple] = {}
        for k, v in self.columns.items():
            variables[k] = (
                self.dim,
                v,
                {"units": PARAMS[k].unit, "long_name": PARAMS[k].long_name},
            )
        variables.update(result_variables((self.dim,), data))
        return xr.Dataset(variables, attrs=dict(attrs or {}))
