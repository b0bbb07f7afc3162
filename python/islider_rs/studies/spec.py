"""What labels a study's results: its spec (what determines its numbers,
compared when its store is resumed) and its attributes. The store and the
Dataset are the flat layout of :mod:`islider_rs.store`."""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..store.spec import SPEC_ATTR
from ..sweeps.dataset import sweep_attrs, sweep_spec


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
