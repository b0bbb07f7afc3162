"""The unit of work of a sweep: one chunk of designs through
:func:`islider_rs.simulate_batch` (module level, so that Dask can ship it)."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _api
from .._options import RunOptions
from .._params import Params


@dataclass(frozen=True)
class Job:
    """What every chunk of one sweep shares: the base parameters (as a
    dict, cheap to ship), the swept names, the drive, the run options, the
    threads per chunk and what to do with infeasible designs."""

    params: dict[str, float]
    names: tuple[str, ...]
    drive: Any
    options: RunOptions
    threads: int | None
    invalid: str

    def args(self, columns: Sequence[np.ndarray]) -> tuple:
        """The arguments of :func:`run_chunk` for these design columns."""
        return (
            self.params,
            self.names,
            columns,
            self.drive,
            self.options,
            self.threads,
            self.invalid,
        )


def run_chunk(
    params: dict[str, float],
    names: Sequence[str],
    columns: Sequence[np.ndarray],
    drive: Any,
    options: RunOptions,
    threads: int | None,
    invalid: str,
) -> dict[str, np.ndarray]:
    """simulate_batch on one chunk: the designs ``dict(zip(names, columns))``
    over the base ``Params(**params)`` (the sweep says at its end how many
    designs had not settled or completed no revolution, and a study what
    went wrong across its designs, so the chunks do not)."""
    with warnings.catch_warnings():
        for category in (_api.NotSettledWarning, _api.NoRevolutionWarning, _api.NoResultWarning):
            warnings.simplefilter("ignore", category)
        return _api.simulate_batch(
            Params(**params),
            dict(zip(names, columns, strict=True)),
            drive,
            options=options,
            threads=threads,
            invalid=invalid,
        )
