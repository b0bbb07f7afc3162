"""A sweep described in TOML (``islider sweep CONFIG``): read through the one
config reader (:mod:`islider_rs._config`) and run by :func:`run_config` into
a Zarr store or a NetCDF file; and the commented example config."""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path
from string import Template
from typing import Any

import numpy as np

from .._config import (
    DRIVES,
    Config,
    drive_fields,
    read_config,
    read_design,
    read_options,
)
from .._vocab import CHOICES, PARAMS, RUN_OPTIONS
from ..store.errors import io_errors
from ..store.spec import SPEC_ATTR, check_spec
from .dataset import sweep_spec
from .grid import MAX_DESIGNS, normalise_grid
from .outputs import out_format, sidecar
from .run import run_options, sweep

_TABLES = ("grid", "base", "drive", "options")
_TOP_KEYS = ("scheduler",)
_SWEEP_OPTIONS = {
    "threads": "integer",
    "chunk_size": "integer",
    "invalid": "string",
    "scheduler": "string",
}
_LINSPACE_KEYS = ("start", "stop", "num")
# where the parameter an error names is looked for, in this order
_ERROR_TABLES = ("grid", "options", "base", "drive")


def _grid_values(cfg: Config, name: str, spec: Any) -> np.ndarray:
    """A [grid] entry: a number, a list of numbers or {start, stop, num}."""
    if isinstance(spec, dict):
        for k in spec:
            cfg.check_name("grid", name, _LINSPACE_KEYS, "key", "{start, stop, num}", name=k)
        missing = [k for k in _LINSPACE_KEYS if k not in spec]
        if missing:
            raise cfg.error(
                "grid", name, f"the table needs start, stop and num (missing {missing[0]})"
            )
        num = spec["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise cfg.error("grid", name, f"num must be an integer >= 1, not {num!r}")
        if num > MAX_DESIGNS:  # before linspace allocates it
            raise cfg.error(
                "grid", name, f"num={num} is more designs than one sweep takes ({MAX_DESIGNS:.0e})"
            )
        unit = PARAMS[name].unit  # values may carry units: "150 mm"
        start = cfg.quantity("grid", name, spec["start"], unit)
        stop = cfg.quantity("grid", name, spec["stop"], unit)
        return np.linspace(start, stop, num)
    unit = PARAMS[name].unit
    if isinstance(spec, list):
        return np.array([cfg.quantity("grid", name, v, unit) for v in spec], dtype=np.float64)
    return np.array([cfg.quantity("grid", name, spec, unit)])


def _read_grid(cfg: Config) -> dict[str, np.ndarray]:
    table = cfg.table("grid")
    if not table:
        raise cfg.error("grid", None, "must sweep at least one parameter, e.g. d = [0.15, 0.16]")
    grid = {}
    for name, spec in table.items():
        cfg.check_name("grid", name, PARAMS, "parameter")
        values = _grid_values(cfg, name, spec)  # its errors are at the key already
        try:  # sweep's own checks of a grid (not empty, finite), here at the key
            grid.update(normalise_grid({name: values}))
        except (TypeError, ValueError) as exc:
            raise cfg.error("grid", name, exc) from None
    return grid


def _load(config_path: str | os.PathLike) -> tuple[Config, dict[str, Any]]:
    cfg = read_config(config_path)
    cfg.check_top(_TABLES, _TOP_KEYS)
    grid = _read_grid(cfg)
    base, drive = read_design(cfg)
    run, more = read_options(cfg, "options", _SWEEP_OPTIONS)
    if "scheduler" in cfg.doc:
        more.setdefault("scheduler", cfg.string(None, "scheduler", cfg.doc["scheduler"]))
    try:
        options = run_options(None, **run)
    except (TypeError, ValueError) as exc:
        raise cfg.error_at(exc, ("options",)) from None
    return cfg, {"grid": grid, "base": base, "drive": drive, "options": options, **more}


def load_config(config_path: str | os.PathLike) -> dict[str, Any]:
    """Parse and check a TOML sweep description (see :func:`example_config`).

    Returns the keyword arguments of :func:`sweep` (the run options as one
    ``options`` :class:`RunOptions`), plus ``scheduler`` if the file names
    one; or raises a one-line ValueError naming the file, the key and its
    line.
    """
    return _load(config_path)[1]


def run_config(
    config_path: str | os.PathLike, out: str | os.PathLike | None = None, progress: bool = True
) -> str:
    """Run the sweep a TOML file describes and return the path written.

    out: a Zarr store (default: the config's path with suffix ``.zarr``),
    or by its suffix a NetCDF file (``.nc``) or a CSV table (``.csv``: one
    row a design, the swept parameters then the metrics and ``status``, SI
    units), each computed in a sidecar ``<stem>.partial.zarr`` that is
    removed when done; another suffix is refused. Rerunning after an
    interrupt resumes; rerunning a finished sweep returns at once (a CSV,
    which keeps no spec, is computed and written again); an existing
    output of a different sweep raises ValueError.

    Config errors (syntax, unknown key or parameter, bad value, an
    infeasible grid point with ``invalid = "raise"``) raise a one-line
    ValueError naming the key and its line. See :func:`example_config`.
    """
    cfg, kw = _load(config_path)
    scheduler = kw.pop("scheduler", None)
    if out is None:
        out = str(Path(config_path).with_suffix(".zarr"))
    out = os.fspath(out)
    fmt = out_format(out)
    store = out if fmt == "zarr" else sidecar(out)

    if fmt == "netcdf" and os.path.exists(out):
        import xarray as xr

        try:
            with xr.open_dataset(out) as old:
                stored = old.attrs.get(SPEC_ATTR)
        except Exception as exc:  # not NetCDF, truncated, ...: say which file
            raise ValueError(
                f"{out} exists but cannot be read as NetCDF ({type(exc).__name__}: {exc}); "
                "delete it or give another --out"
            ) from None
        check_spec(out, stored, sweep_spec(kw["grid"], kw["base"], kw["drive"], kw["options"]))
        return out

    client = None
    if scheduler is not None:
        try:
            from distributed import Client

            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            table = "options" if "scheduler" in cfg.table("options") else None
            raise cfg.error(table, "scheduler", f"cannot connect to {scheduler!r}: {exc}") from None
    try:
        ds = sweep(**kw, store=store, client=client, progress=progress)
    except (TypeError, ValueError) as exc:
        if getattr(exc, "param", None) is None:
            raise
        raise cfg.error_at(exc, _ERROR_TABLES) from None
    finally:
        if client is not None:
            client.close()
    if fmt != "zarr":
        tmp = f"{out}.tmp-{os.getpid()}"
        try:
            with io_errors(out, "write", tmp):
                if fmt == "netcdf":
                    ds.to_netcdf(tmp)  # read from the store variable by variable
                else:
                    _write_csv(ds, tmp)
                os.replace(tmp, out)
        finally:
            ds.close()
            if os.path.exists(tmp):
                os.unlink(tmp)
        shutil.rmtree(store)
    return out


# designs a CSV is written from at a time (the table's memory, not the sweep's)
_CSV_DESIGNS = 1 << 16


def _write_csv(ds, path: str) -> None:
    """One row a design: the swept parameters, the metrics and status,
    written in slices of the first dimension (at most about _CSV_DESIGNS
    designs in memory at once)."""
    first = next(iter(ds.dims))
    row = max(1, math.prod(ds.sizes.values()) // ds.sizes[first])
    step = max(1, _CSV_DESIGNS // row)
    with open(path, "w", encoding="utf-8", newline="") as f:
        for i in range(0, ds.sizes[first], step):
            part = ds.isel({first: slice(i, i + step)}).to_dataframe()
            part.to_csv(f, header=i == 0)


def _or(items) -> str:
    """'a, b or c'."""
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]


def _quoted(choices) -> str:
    """'"a", "b" or "c"'."""
    return _or(f'"{c}"' for c in choices)


def _unit(unit: str) -> str:
    """A unit as the help and the examples write it, as it is typed (the
    display vocabulary's input_text)."""
    from ..display import input_text

    return input_text(unit)


def _param(name: str) -> str:
    return f"{PARAMS[name].long_name} [{_unit(PARAMS[name].unit)}]"


def _option(name: str) -> str:
    o = RUN_OPTIONS[name]
    if o.kind == "number":
        return f"{o.text} [{o.unit}]"
    return _quoted(o.choices) if o.kind == "choice" else o.text


def example_config() -> str:
    """A commented TOML sweep description that runs as is (3 x 3 designs,
    each until its motion has settled, within 4 s): write it to a file and
    pass it to :func:`run_config` or ``islider sweep``. Names, units and
    choices come from the vocabulary."""
    return Template(_EXAMPLE).substitute(
        fields=" ".join(PARAMS),
        d=_param("d"),
        e=_param("e"),
        k=_param("k"),
        mu=_param("mu"),
        kinds=_or(f'"{k}" ({c.__name__})' for k, c in DRIVES.items()),
        dc_others=", ".join(f for f in drive_fields("dc") if f != "vt"),
        **{name: _option(name) for name in RUN_OPTIONS},
        invalid=_quoted(CHOICES["invalid"]),
    )


_EXAMPLE = """\
# An islider_rs sweep: `islider sweep sweep.toml` or islider_rs.sweeps.run_config("sweep.toml").
# Values in SI units, angles in radians, or with a unit: "150 mm", "600 rpm", "0.2 ms".
# Every key is optional except [grid].

[grid]
# The outer product of these grids, one dimension per name, in this order.
# Any Params field: ${fields}.
d = [0.15, 0.16, 0.17]                      # ${d}: a list of values ...
e = { start = 0.06, stop = 0.08, num = 3 }  # ${e}: ... or linspace(start, stop, num)

[base]
# The other Params fields (default: the paper's section 5 values).
k = 100.0          # ${k}
mu = 0.1           # ${mu}

[drive]
kind = "dc"        # ${kinds}
vt = 60.0          # armature voltage [V]; also ${dc_others}
# kind = "constant_speed" takes omega [rad/s] (and kt, bm for the current);
# kind = "pm" takes kt, bm, jm and iq, or speed_ref, kp, ki, iq_max.

[options]
t_end = 4.0                  # ${t_end} (with until = "settled": the time limit)
dt = 2e-4                    # ${dt}
cylinder = "pneumatic"       # ${cylinder}
impact = "plastic"           # ${impact}
mechanism = "intermittent"   # ${mechanism}
theta0 = 0.0                 # ${theta0}
omega0 = 0.0                 # ${omega0}
until = "settled"            # ${until}
# settle_tol = 1e-9          # ${settle_tol}
invalid = "nan"              # infeasible designs: ${invalid} ("nan": status > 0, NaN metrics)
# locate_events = false      # ${locate_events}
# threads = 4                # threads per chunk (default: all cores; 1 per Dask task)
# chunk_size = 64            # designs per chunk; each finished chunk is saved at once
# scheduler = "tcp://127.0.0.1:8786"   # run the chunks on this Dask cluster
"""
