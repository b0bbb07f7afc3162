"""Design sweeps: the outer product of parameter grids, run in chunks through
:func:`islider_rs.simulate_batch`, labelled as an :class:`xarray.Dataset`,
optionally written chunk by chunk to a Zarr store (a rerun resumes) and
optionally spread over a Dask cluster; and the TOML front end
:func:`run_config` used by ``islider sweep``.

    grid.py     the grid, the design columns of a block, the chunk size
    dataset.py  the spec and attributes of a sweep
    outputs.py  the formats of --out: a Zarr store, a NetCDF file, a CSV table
    chunk.py    one chunk of designs through the core (the unit of work)
    local.py    running the chunks here (one stored while the next runs)
    cluster.py  running the chunks on a Dask cluster
    feasibility.py  how much of a grid is feasible (an error if none, a warning if most not)
    run.py      sweep(): the above put together
    config.py   a TOML config -> sweep -> a store, a NetCDF file or a CSV table

The store (lock, checksums, verified resume, the verifying reader) and the
labelled Dataset are the grid layout of :mod:`islider_rs.store`, shared
with the studies. No physics here: every number comes from the Rust core.
"""

from ..store import StoreInUseError, StoreRepairWarning
from .config import example_config, load_config, run_config
from .dataset import STATUS_DOC, metric_long_name
from .feasibility import MostlyInfeasibleWarning
from .run import sweep

__all__ = [
    "STATUS_DOC",
    "MostlyInfeasibleWarning",
    "StoreInUseError",
    "StoreRepairWarning",
    "example_config",
    "load_config",
    "metric_long_name",
    "run_config",
    "sweep",
]
