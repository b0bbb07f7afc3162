"""Kinematic dwell angles over a grid of designs, from the core's vectorised
:func:`islider_rs.dwell_map` (analytic: no integration), with the rule code
of every infeasible design."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .._api import dwell_map as _core_dwell_map
from .._params import Params


def dwell_grid(base: Params, names: Sequence[str], grids: Sequence[Any]) -> dict[str, Any]:
    """Kinematic dwell angles over a grid.

    names: Params fields; grids: arrays (broadcast to one shape) of their
    values, the other fields from ``base``. Returns a dict of arrays of that
    shape: ``right``, ``left`` [rad] (NaN where infeasible), ``rule`` (int,
    0 = feasible, else the code of the rule broken: see
    :data:`islider_rs._vocab.RULES`) and ``values`` {field: array} for every
    field (the grid's, or base's broadcast).
    """
    arrays = np.broadcast_arrays(*[np.asarray(g, dtype=np.float64) for g in grids])
    shape = arrays[0].shape if arrays else ()
    flat = [np.ascontiguousarray(a.ravel()) for a in arrays]
    m = _core_dwell_map(base, dict(zip(names, flat, strict=True)))
    values = {f: np.full(shape, v) for f, v in base.to_dict().items()}
    for n, a in zip(names, arrays, strict=True):
        values[n] = np.array(a)
    return {
        "right": m["right"].reshape(shape),
        "left": m["left"].reshape(shape),
        "rule": m["status"].astype(np.int32).reshape(shape),
        "values": values,
    }
