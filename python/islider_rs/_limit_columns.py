"""The limit checks' shared shaping (``check_motor``, ``check_loads``): the
metrics of one design, a batch or a sweep as flat columns for the core,
and the core's result back in the shape they came in."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Columns:
    """The metrics as (n,) float columns, the shape they had (``()``: one
    design), the design count and the Dataset they came from (or None)."""

    cols: dict[str, np.ndarray]
    shape: tuple[int, ...]
    n: int
    dataset: Any = None


def metric_columns(metrics: Any) -> Columns:
    """``metrics``: a ``Result``, a dict of metric values (``r.metrics``),
    a dict of (N,) arrays (``simulate_batch``) or an xarray.Dataset
    (``sweep``)."""
    dataset = None
    if hasattr(metrics, "events") and hasattr(metrics, "metrics"):
        values = metrics.metrics
    elif hasattr(metrics, "data_vars"):
        dataset = metrics
        values = {k: metrics[k].values for k in metrics.data_vars}
    elif isinstance(metrics, Mapping):
        values = metrics
    else:
        raise TypeError(
            "metrics must be a Result, a dict of metrics or an xarray.Dataset, "
            f"not {type(metrics).__name__}"
        )
    shape = np.shape(next(iter(values.values()))) if values else ()
    cols = {
        k: np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), shape).ravel())
        for k, v in values.items()
        if np.asarray(v).dtype.kind in "fiub"
    }
    n = int(np.prod(shape)) if shape else 1
    return Columns(cols, tuple(shape), n, dataset)


def shaped_result(
    out: Mapping[str, np.ndarray], c: Columns, wrap: Callable[[dict], Any] = dict
) -> Any:
    """The core's (n,) result columns in the input's shape: floats (``ok`` a
    bool) for one design, arrays for a batch, a Dataset for a sweep;
    ``wrap`` makes the dict (e.g. one that reads former names)."""
    if not c.shape:
        return wrap({k: (bool(v[0]) if k == "ok" else float(v[0])) for k, v in out.items()})
    shaped = wrap({k: v.reshape(c.shape) for k, v in out.items()})
    if c.dataset is not None:
        import xarray as xr

        dims = next(iter(c.dataset.data_vars.values())).dims
        coords = {d: c.dataset.coords[d] for d in dims if d in c.dataset.coords}
        return xr.Dataset({k: (dims, v) for k, v in shaped.items()}, coords=coords)
    return shaped
