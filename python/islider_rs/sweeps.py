"""Design sweeps: the outer product of parameter grids, run in chunks through
:func:`islider_rs.simulate_batch`, labelled as an :class:`xarray.Dataset`,
optionally written chunk by chunk to a Zarr store (a rerun resumes) and
optionally spread over a Dask cluster. Also the TOML front end
:func:`run_config` used by ``islider sweep``.

No physics here: every number comes from the Rust core.
"""

from __future__ import annotations

import dataclasses
import difflib
import itertools
import json
import math
import os
import re
import shutil
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import tomllib

from . import _api, _core
from ._api import METRIC_NAMES, METRIC_UNITS
from ._core import DesignError, __version__
from ._drives import ConstantSpeed, DcMotor, PmServo, drive_spec
from ._labels import METRIC_LONG_NAMES, PARAM_LONG_NAMES
from ._params import FIELDS, UNITS, Params

if TYPE_CHECKING:
    import xarray

__all__ = ["example_config", "load_config", "run_config", "sweep"]


def metric_long_name(name: str) -> str:
    """A readable description of a metric of :data:`islider_rs.METRIC_NAMES`."""
    if name.endswith("_avg") and name[:-4] in METRIC_LONG_NAMES:
        return METRIC_LONG_NAMES[name[:-4]] + " (average over complete revolutions)"
    return METRIC_LONG_NAMES.get(name, name)


STATUS_DOC = (
    "0 = ok; > 0 = the design breaks the rule with that code (DesignError.rule); -1 = not run yet"
)
_SPEC_ATTR = "islider_rs_spec"
_OPTION_DEFAULTS = {
    "t_end": 1.0,
    "dt": 1e-4,
    "cylinder": "pneumatic",
    "impact": "plastic",
    "mechanism": "intermittent",
    "theta0": 0.0,
    "omega0": 0.0,
}
_OPTION_NAMES = tuple(_OPTION_DEFAULTS)


# --------------------------------------------------------------------------
# the unit of work: one chunk of designs (module level, so Dask can ship it)


def _run_chunk(
    params: dict[str, float],
    names: Sequence[str],
    columns: Sequence[np.ndarray],
    drive: Any,
    opts: dict[str, Any],
    threads: int | None,
    invalid: str,
) -> dict[str, np.ndarray]:
    """simulate_batch on one chunk: the designs ``dict(zip(names, columns))``
    over the base ``Params(**params)``."""
    return _api.simulate_batch(
        Params(**params),
        dict(zip(names, columns, strict=True)),
        drive,
        threads=threads,
        invalid=invalid,
        **opts,
    )


# --------------------------------------------------------------------------
# grid, spec and attrs


def _suggest(name: str, choices: Iterable[str]) -> str:
    close = difflib.get_close_matches(name, list(choices), n=1)
    return f"; did you mean {close[0]!r}?" if close else ""


def _normalise_grid(grid: Any) -> dict[str, np.ndarray]:
    if not isinstance(grid, Mapping):
        raise TypeError(f"grid must be a mapping of name -> values, not {type(grid).__name__}")
    if not grid:
        raise ValueError("grid must sweep at least one parameter")
    out: dict[str, np.ndarray] = {}
    for name, values in grid.items():
        if not isinstance(name, str):
            raise TypeError(f"grid keys must be parameter names (str), not {name!r}")
        if name not in FIELDS:
            raise ValueError(
                f"grid has unknown parameter {name!r}{_suggest(name, FIELDS)} "
                f"(the fields are {', '.join(FIELDS)})"
            )
        arr = np.atleast_1d(np.asarray(values))
        if (
            arr.dtype == object
            or arr.dtype == bool
            or not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer))
        ):
            raise TypeError(f"grid[{name!r}] must be real numbers (got dtype {arr.dtype})")
        if arr.ndim != 1:
            raise ValueError(f"grid[{name!r}] must be 1-D (got shape {arr.shape})")
        if arr.size == 0:
            raise ValueError(f"grid[{name!r}] is empty")
        arr = arr.astype(np.float64)
        if not np.isfinite(arr).all():
            raise ValueError(f"grid[{name!r}] must be finite (got {arr[~np.isfinite(arr)][0]})")
        out[name] = arr
    return out


def _drive_fields(drive: Any) -> dict[str, Any]:
    return {f.name: getattr(drive, f.name) for f in dataclasses.fields(drive)}


def _spec(
    grid: dict[str, np.ndarray], base: Params, drive: Any, opts: dict[str, Any]
) -> dict[str, Any]:
    """What determines the numbers of a sweep (compared on resume)."""
    return {
        "islider_rs_version": __version__,
        "dims": list(grid),
        "grid": {k: [float(x) for x in v] for k, v in grid.items()},
        # the base values of swept names do not enter the results
        "base": {k: v for k, v in base.to_dict().items() if k not in grid},
        "drive": {"class": type(drive).__name__, **_drive_fields(drive)},
        "options": {k: opts[k] for k in _OPTION_NAMES},
    }


def _attrs(spec: dict[str, Any], base: Params, drive: Any, invalid: str) -> dict[str, Any]:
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
    attrs.update({k: spec["options"][k] for k in _OPTION_NAMES})
    attrs["invalid"] = invalid
    for k, v in base.to_dict().items():
        attrs[f"base_{k}"] = float(v)
    attrs["status_codes"] = STATUS_DOC
    attrs[_SPEC_ATTR] = json.dumps(spec, sort_keys=True)
    return attrs


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, Mapping):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _short(v: Any) -> str:
    if isinstance(v, list):
        if len(v) <= 4:
            return repr(v)
        return f"{len(v)} values [{v[0]!r} .. {v[-1]!r}]"
    return repr(v)


def _spec_differences(stored: dict[str, Any], wanted: dict[str, Any]) -> list[str]:
    a, b = _flatten(stored), _flatten(wanted)
    diffs = []
    for key in sorted(set(a) | set(b)):
        if key not in a:
            diffs.append(f"{key}: not in the store, {_short(b[key])} now")
        elif key not in b:
            diffs.append(f"{key}: {_short(a[key])} in the store, not swept now")
        elif a[key] != b[key]:
            diffs.append(f"{key}: {_short(a[key])} in the store, {_short(b[key])} now")
    return diffs


def _check_spec(path: str, stored_json: str | None, spec: dict[str, Any]) -> None:
    if stored_json is None:
        raise ValueError(f"{path} exists but is not an islider_rs sweep store (no {_SPEC_ATTR})")
    stored = json.loads(stored_json)
    diffs = _spec_differences(stored, json.loads(json.dumps(spec)))
    if diffs:
        raise ValueError(
            f"{path} holds a different sweep; use another store or delete it. Differences: "
            + "; ".join(diffs[:6])
            + (f"; and {len(diffs) - 6} more" if len(diffs) > 6 else "")
        )


# --------------------------------------------------------------------------
# chunks: hyper-rectangles of the grid, aligned with the store's chunks


def _chunk_shape(shape: tuple[int, ...], chunk_size: int) -> tuple[int, ...]:
    """A block shape of at most ``chunk_size`` designs (at least 1): the
    trailing dims whole, one dim split, the leading ones 1."""
    out = [1] * len(shape)
    inner = 1
    for k in reversed(range(len(shape))):
        if inner * shape[k] <= chunk_size:
            out[k] = shape[k]
            inner *= shape[k]
        else:
            out[k] = max(1, chunk_size // inner)
            break
    return tuple(out)


def _blocks(shape: tuple[int, ...], cshape: tuple[int, ...]) -> list[tuple[slice, ...]]:
    ranges = [range(0, n, c) for n, c in zip(shape, cshape, strict=True)]
    return [
        tuple(slice(i, min(i + c, n)) for i, c, n in zip(start, cshape, shape, strict=True))
        for start in itertools.product(*ranges)
    ]


def _block_columns(coords: list[np.ndarray], block: tuple[slice, ...]) -> list[np.ndarray]:
    mesh = np.meshgrid(*[c[s] for c, s in zip(coords, block, strict=True)], indexing="ij")
    return [np.ascontiguousarray(m.ravel()) for m in mesh]


def _block_shape(block: tuple[slice, ...]) -> tuple[int, ...]:
    return tuple(s.stop - s.start for s in block)


def _default_chunk_size(n: int, workers: int, distributed: bool) -> int:
    """Designs per chunk. The core runs designs in lock-step lane groups, so
    a call costs about the same for 1 design as for a full group (tens of
    designs): chunks are hundreds of designs, and a sweep has up to about
    100 of them for the progress bar (and several per Dask worker thread)."""
    if distributed:
        return int(min(n, max(96, min(2048, math.ceil(n / (4 * workers))))))
    return int(min(n, max(256 * workers, min(8192, math.ceil(n / 100)))))


# --------------------------------------------------------------------------
# the dataset and the store


def _empty_results(shape: tuple[int, ...]) -> dict[str, np.ndarray]:
    out = {m: np.full(shape, np.nan) for m in METRIC_NAMES}
    out["status"] = np.full(shape, -1, dtype=np.int32)
    return out


def _dataset(grid: dict[str, np.ndarray], data: Mapping[str, Any], attrs: dict[str, Any]):
    import xarray as xr

    dims = tuple(grid)
    coords = {
        k: (k, v, {"units": UNITS[k], "long_name": PARAM_LONG_NAMES.get(k, k)})
        for k, v in grid.items()
    }
    variables = {}
    for m in METRIC_NAMES:
        variables[m] = (dims, data[m], {"units": METRIC_UNITS[m], "long_name": metric_long_name(m)})
    variables["status"] = (
        dims,
        data["status"],
        {"long_name": "design status", "description": STATUS_DOC},
    )
    if "done" in data:
        variables["done"] = (dims, data["done"], {"long_name": "1 = this design has been run"})
    return xr.Dataset(variables, coords=coords, attrs=attrs)


def _is_netcdf(path: str | os.PathLike) -> bool:
    return str(path).endswith((".nc", ".nc4", ".netcdf"))


class _Store:
    """A sweep's Zarr store (format 2, consolidated metadata, so that plain
    ``xarray.open_zarr(path)`` reads it at any time). Metrics are created
    empty (NaN fill, nothing written), ``status`` = -1 and ``done`` = 0; each
    finished block writes its metrics, status and then its ``done`` flags."""

    def __init__(self, path: str, grid, attrs, spec, chunk_size: int) -> None:
        import zarr

        self.path = path
        shape = tuple(len(v) for v in grid.values())
        if os.path.exists(path):
            try:
                group = zarr.open_group(path, mode="r+")
            except Exception as exc:  # not a zarr group at all
                raise ValueError(f"{path} exists but is not a Zarr store ({exc})") from None
            _check_spec(path, group.attrs.get(_SPEC_ATTR), spec)
            self.group = group
        else:
            self._create(path, grid, attrs, _chunk_shape(shape, chunk_size))
            self.group = zarr.open_group(path, mode="r+")
        self.cshape = tuple(self.group["done"].chunks)
        self.done = np.asarray(self.group["done"][...]).astype(bool)

    @staticmethod
    def _create(path, grid, attrs, cshape) -> None:
        import dask.array as da

        shape = tuple(len(v) for v in grid.values())
        data: dict[str, Any] = {m: da.full(shape, np.nan, chunks=cshape) for m in METRIC_NAMES}
        data["status"] = np.full(shape, -1, dtype=np.int32)
        data["done"] = np.zeros(shape, dtype=np.int8)
        ds = _dataset(grid, data, attrs)
        encoding = {v: {"chunks": cshape} for v in ds.data_vars}
        # compute=False: metadata and the small numpy arrays only; the NaN
        # metrics are the arrays' fill value, never written
        ds.to_zarr(
            path, mode="w-", compute=False, encoding=encoding, zarr_format=2, consolidated=True
        )

    def write(self, block: tuple[slice, ...], res: Mapping[str, np.ndarray]) -> None:
        shape = _block_shape(block)
        for m in METRIC_NAMES:
            self.group[m][block] = res[m].reshape(shape)
        self.group["status"][block] = res["status"].reshape(shape)
        self.group["done"][block] = np.ones(shape, dtype=np.int8)  # last: the commit
        self.done[block] = True

    def dataset(self):
        import xarray as xr

        with xr.open_zarr(self.path, chunks=None) as ds:
            return ds[[*METRIC_NAMES, "status"]].load()  # the order of an in-memory sweep


# --------------------------------------------------------------------------
# running the chunks


def _check_grid(base: Params, grid, drive, opts) -> None:
    """invalid="raise": find the first infeasible grid point before running
    anything, and raise a DesignError naming it (a one-step validation pass
    through the core)."""
    names = list(grid)
    coords = list(grid.values())
    shape = tuple(len(v) for v in coords)
    cols = _block_columns(coords, tuple(slice(0, n) for n in shape))
    quick = {**opts, "t_end": opts["dt"]}
    status = _api.simulate_batch(
        base, dict(zip(names, cols, strict=True)), drive, threads=None, invalid="nan", **quick
    )["status"]
    bad = np.flatnonzero(status)
    if bad.size == 0:
        return
    i = int(bad[0])
    point = {n: float(c[i]) for n, c in zip(names, cols, strict=True)}
    where = ", ".join(f"{n}={v:g}" for n, v in point.items())
    try:
        _core.validate_params({**base.to_dict(), **point}, opts["mechanism"])
        reason, param = f"status {int(status[i])}", names[0]
    except DesignError as exc:
        reason, param = str(exc), getattr(exc, "param", names[0])
    err = DesignError(
        f"grid point {where} is infeasible ({bad.size} of {status.size} are): {reason}"
    )
    err.param, err.rule = param, int(status[i])
    raise err


def _run_local(todo, coords, names, run_args, threads, on_result) -> None:
    params, drive, opts, invalid = run_args
    for block in todo:
        res = _run_chunk(
            params, names, _block_columns(coords, block), drive, opts, threads, invalid
        )
        on_result(block, res)


def _run_dask(client, todo, coords, names, run_args, threads, on_result) -> None:
    from distributed import as_completed

    params, drive, opts, invalid = run_args
    futures = {}
    try:
        for block in todo:
            fut = client.submit(
                _run_chunk,
                params,
                names,
                _block_columns(coords, block),
                drive,
                opts,
                threads,
                invalid,
                pure=False,
            )
            futures[fut] = block
        for fut in as_completed(list(futures)):
            on_result(futures.pop(fut), fut.result())
    except BaseException:
        if futures:
            client.cancel(list(futures))
        raise


def sweep(
    grid: Mapping[str, Any],
    base: Params | None = None,
    drive: Any = None,
    t_end: float = 1.0,
    dt: float = 1e-4,
    cylinder: str = "pneumatic",
    impact: str = "plastic",
    mechanism: str = "intermittent",
    theta0: float = 0.0,
    omega0: float = 0.0,
    threads: int | None = None,
    store: str | os.PathLike | None = None,
    client: Any = None,
    progress: bool = True,
    chunk_size: int | None = None,
    invalid: str = "nan",
) -> xarray.Dataset:
    """Simulate the outer product of ``grid`` and label it.

    grid: Params field name -> 1-D values (one dimension per name, in this
    order); the other fields come from ``base`` (default: the paper's).
    drive (default :class:`DcMotor`), t_end, dt, cylinder, impact,
    mechanism, theta0, omega0, threads: as :func:`simulate_batch`.

    Returns an :class:`xarray.Dataset` with those dims and coords (attrs
    ``units``), one variable per metric of :data:`METRIC_NAMES` (attrs
    ``units``) and ``status`` (0 ok, else the rule code; with
    ``invalid="nan"`` infeasible designs have NaN metrics, with
    ``invalid="raise"`` the first infeasible grid point raises a
    :class:`DesignError` before anything runs). ``ds.attrs``: drive class
    and fields, model options, base params and the version.

    store: a Zarr directory; every finished chunk is written as it completes
    (with its ``done`` flags), and a rerun with the same store and the same
    sweep skips the finished chunks (a different sweep raises ValueError
    naming the differences; the store's chunk layout wins over
    ``chunk_size``). ``xarray.open_zarr(store)`` reads it at any time;
    Ctrl-C leaves every finished chunk in it.

    client: a ``dask.distributed.Client``: chunks run as tasks on its workers
    (``threads=1`` per task unless given) and are gathered as they finish.
    chunk_size: designs per chunk (default: from the grid size and the
    number of threads or workers). progress: a tqdm bar with ETA.
    """
    if base is None:
        base = Params()
    elif not isinstance(base, Params):
        raise TypeError(f"base must be islider_rs.Params, not {type(base).__name__}")
    if drive is None:
        drive = DcMotor()
    drive_spec(drive)  # TypeError for a non-drive
    opts = _api._run_options(t_end, dt, cylinder, impact, mechanism, theta0, omega0)
    _api._choice("invalid", invalid)
    for name, v in (("threads", threads), ("chunk_size", chunk_size)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, int)):
            raise TypeError(f"{name} must be an int or None, not {type(v).__name__}")
        if v is not None and v < 1:
            raise ValueError(f"{name}={v} must be >= 1")
    grid = _normalise_grid(grid)
    names = list(grid)
    coords = list(grid.values())
    shape = tuple(len(v) for v in coords)
    n = math.prod(shape)

    if client is not None:
        workers = max(1, sum(client.nthreads().values()))
        task_threads = 1 if threads is None else threads
    else:
        workers = threads or os.cpu_count() or 1
        task_threads = threads
    if chunk_size is None:
        chunk_size = _default_chunk_size(n, workers, client is not None)

    spec = _spec(grid, base, drive, opts)
    attrs = _attrs(spec, base, drive, invalid)
    if invalid == "raise":
        _check_grid(base, grid, drive, opts)

    if store is not None:
        st = _Store(os.fspath(store), grid, attrs, spec, chunk_size)
        blocks = _blocks(shape, st.cshape)
        todo = [b for b in blocks if not st.done[b].all()]
        write: Callable = st.write
        results = None
    else:
        st = None
        blocks = _blocks(shape, _chunk_shape(shape, chunk_size))
        todo = blocks
        results = _empty_results(shape)

        def write(block, res):
            bshape = _block_shape(block)
            for k, arr in results.items():
                arr[block] = res[k].reshape(bshape)

    from tqdm.auto import tqdm

    remaining = sum(math.prod(_block_shape(b)) for b in todo)
    bar = tqdm(
        total=n,
        initial=n - remaining,
        unit="design",
        desc="sweep",
        disable=not progress,
        smoothing=0.1,
        dynamic_ncols=True,
    )

    def on_result(block, res):
        write(block, res)
        bar.update(math.prod(_block_shape(block)))

    run_args = (base.to_dict(), drive, opts, invalid)
    try:
        if client is None:
            _run_local(todo, coords, names, run_args, task_threads, on_result)
        else:
            _run_dask(client, todo, coords, names, run_args, task_threads, on_result)
    finally:
        bar.close()
    if st is not None:
        return st.dataset()
    return _dataset(grid, results, attrs)


# --------------------------------------------------------------------------
# TOML front end

_DRIVE_KINDS = {"dc": DcMotor, "pm": PmServo, "constant": ConstantSpeed}
_TOP_KEYS = ("grid", "base", "drive", "options", "scheduler")
_RUN_OPTIONS = _OPTION_NAMES + ("threads", "chunk_size", "invalid", "scheduler")
_LINSPACE_KEYS = ("start", "stop", "num")


class _Config:
    """Error reporting for one TOML file: one-line ValueErrors naming the
    key and, where it can be found, its line."""

    def __init__(self, path: str, text: str) -> None:
        self.path, self.lines = path, text.splitlines()

    def line(self, table: str | None, key: str) -> int | None:
        current = None
        pat = re.compile(rf"^\s*(?:{re.escape(key)}|\"{re.escape(key)}\"|'{re.escape(key)}')\s*=")
        for i, raw in enumerate(self.lines, 1):
            head = re.match(r"^\s*\[\[?\s*([^\[\]]+?)\s*\]", raw)
            if head:
                current = head.group(1)
                if table is None and current == key:
                    return i
                continue
            if current == table and pat.match(raw):
                return i
        return None

    def error(self, table: str | None, key: str | None, message: str) -> ValueError:
        where = f"[{table}] " if table else ""
        ln = self.line(table, key) if key is not None else None
        loc = f"{where}{key}" if key is not None else where.strip()
        if ln is not None:
            loc += f" (line {ln})"
        message = " ".join(str(message).split())
        return ValueError(f"{self.path}: {loc}: {message}")


def _number(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"must be a number, not {type(value).__name__} {value!r}")
    return float(value)


def _table(cfg: _Config, doc: dict, name: str) -> dict:
    t = doc.get(name, {})
    if not isinstance(t, dict):
        raise cfg.error(None, name, f"must be a table [{name}], not {type(t).__name__}")
    return t


def _parse_grid(cfg: _Config, table: dict) -> dict[str, np.ndarray]:
    if not table:
        raise cfg.error("grid", None, "must sweep at least one parameter, e.g. d = [0.15, 0.16]")
    grid = {}
    for name, spec in table.items():
        if name not in FIELDS:
            raise cfg.error(
                "grid",
                name,
                f"unknown parameter {name!r}{_suggest(name, FIELDS)} "
                f"(the fields are {', '.join(FIELDS)})",
            )
        try:
            if isinstance(spec, dict):
                for k in spec:
                    if k not in _LINSPACE_KEYS:
                        raise ValueError(
                            f"unknown key {k!r}{_suggest(k, _LINSPACE_KEYS)} in "
                            "{start, stop, num}"
                        )
                missing = [k for k in _LINSPACE_KEYS if k not in spec]
                if missing:
                    raise ValueError(f"the table needs start, stop and num (missing {missing[0]})")
                num = spec["num"]
                if isinstance(num, bool) or not isinstance(num, int) or num < 1:
                    raise ValueError(f"num must be an integer >= 1, not {num!r}")
                values = np.linspace(_number(spec["start"]), _number(spec["stop"]), num)
            elif isinstance(spec, list):
                if not spec:
                    raise ValueError("the list of values is empty")
                values = np.array([_number(v) for v in spec])
            else:
                values = np.array([_number(spec)])
            if not np.isfinite(values).all():
                raise ValueError("values must be finite")
        except ValueError as exc:
            raise cfg.error("grid", name, str(exc)) from None
        grid[name] = values
    return grid


def _parse_base(cfg: _Config, table: dict) -> Params:
    values = {}
    for name, v in table.items():
        if name not in FIELDS:
            raise cfg.error(
                "base",
                name,
                f"unknown parameter {name!r}{_suggest(name, FIELDS)} "
                f"(the fields are {', '.join(FIELDS)})",
            )
        try:
            values[name] = _number(v)
        except ValueError as exc:
            raise cfg.error("base", name, str(exc)) from None
    try:
        return Params(**values)
    except (TypeError, ValueError) as exc:
        raise cfg.error("base", getattr(exc, "param", None), str(exc)) from None


def _parse_drive(cfg: _Config, table: dict):
    table = dict(table)
    kind = table.pop("kind", "dc")
    if kind not in _DRIVE_KINDS:
        raise cfg.error(
            "drive", "kind", f"{kind!r} must be one of " + ", ".join(repr(k) for k in _DRIVE_KINDS)
        )
    cls = _DRIVE_KINDS[kind]
    fields = [f.name for f in dataclasses.fields(cls)]
    kw = {}
    for name, v in table.items():
        if name not in fields:
            raise cfg.error(
                "drive",
                name,
                f"unknown field {name!r}{_suggest(name, fields)} for "
                f"kind = {kind!r} (its fields are {', '.join(fields)})",
            )
        try:
            kw[name] = _number(v)
        except ValueError as exc:
            raise cfg.error("drive", name, str(exc)) from None
    try:
        return cls(**kw)
    except (TypeError, ValueError) as exc:
        msg = str(exc)
        key = next((k for k in kw if re.match(rf"^{re.escape(k)}\b", msg)), None)
        raise cfg.error("drive", key, msg) from None


def _parse_options(cfg: _Config, table: dict, scheduler: Any) -> dict[str, Any]:
    opts: dict[str, Any] = {}
    for name, v in table.items():
        if name not in _RUN_OPTIONS:
            raise cfg.error(
                "options",
                name,
                f"unknown key {name!r}{_suggest(name, _RUN_OPTIONS)} "
                f"(the options are {', '.join(_RUN_OPTIONS)})",
            )
        try:
            if name in ("t_end", "dt", "theta0", "omega0"):
                opts[name] = _number(v)
                if name in ("t_end", "dt") and not opts[name] > 0:
                    raise ValueError(f"must be > 0, not {v!r}")
            elif name in ("threads", "chunk_size"):
                if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                    raise ValueError(f"must be an integer >= 1, not {v!r}")
                opts[name] = v
            elif name == "scheduler":
                if not isinstance(v, str):
                    raise ValueError(f"must be a Dask address string, not {v!r}")
                opts[name] = v
            else:
                if not isinstance(v, str):
                    raise ValueError(f"must be a string, not {v!r}")
                _api._choice(name, v)
                opts[name] = v
        except (TypeError, ValueError) as exc:
            msg = str(exc)
            if msg.startswith(f"{name}="):  # "cylinder='x' must be one of ..."
                msg = msg[len(name) + 1 :]
            raise cfg.error("options", name, msg) from None
    if scheduler is not None:
        if not isinstance(scheduler, str):
            raise cfg.error(None, "scheduler", f"must be a Dask address string, not {scheduler!r}")
        opts.setdefault("scheduler", scheduler)
    if "dt" in opts and "t_end" in opts and opts["dt"] > opts["t_end"]:
        raise cfg.error("options", "dt", f"dt={opts['dt']} must be <= t_end={opts['t_end']}")
    return opts


def load_config(config_path: str | os.PathLike) -> dict[str, Any]:
    """Parse and check a TOML sweep description (see :func:`example_config`).

    Returns the keyword arguments of :func:`sweep` (plus ``scheduler``), or
    raises a one-line ValueError naming the file, the key and its line.
    """
    path = os.fspath(config_path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the config: {exc.strerror or exc}") from None
    cfg = _Config(path, text)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: invalid TOML: {exc}") from None
    for key in doc:
        if key not in _TOP_KEYS:
            raise cfg.error(
                None,
                key,
                f"unknown key {key!r}{_suggest(key, _TOP_KEYS)} "
                f"(the tables are [grid], [base], [drive], [options])",
            )
    grid = _parse_grid(cfg, _table(cfg, doc, "grid"))
    base = _parse_base(cfg, _table(cfg, doc, "base"))
    drive = _parse_drive(cfg, _table(cfg, doc, "drive"))
    opts = _parse_options(cfg, _table(cfg, doc, "options"), doc.get("scheduler"))
    return {"grid": grid, "base": base, "drive": drive, **opts, "_cfg": cfg}


def run_config(
    config_path: str | os.PathLike, out: str | os.PathLike | None = None, progress: bool = True
) -> str:
    """Run the sweep a TOML file describes and return the path written.

    out: a Zarr store (default: the config's path with suffix ``.zarr``) or,
    if it ends with ``.nc``, a NetCDF file (computed in a sidecar
    ``<out>.partial.zarr`` that is removed when done). Rerunning after an
    interrupt resumes; rerunning a finished sweep returns at once; an
    existing output of a different sweep raises ValueError.

    Config errors (syntax, unknown key or parameter, bad value, an
    infeasible grid point with ``invalid = "raise"``) raise a one-line
    ValueError naming the key and its line. See :func:`example_config`.
    """
    kw = load_config(config_path)
    cfg: _Config = kw.pop("_cfg")
    scheduler = kw.pop("scheduler", None)
    if out is None:
        out = str(Path(config_path).with_suffix(".zarr"))
    out = os.fspath(out)
    netcdf = _is_netcdf(out)
    store = (re.sub(r"\.(nc|nc4|netcdf)$", "", out) + ".partial.zarr") if netcdf else out

    if netcdf and os.path.exists(out):
        import xarray as xr

        with xr.open_dataset(out) as old:
            stored = old.attrs.get(_SPEC_ATTR)
        opts = _api._run_options(**{k: kw.get(k, d) for k, d in _OPTION_DEFAULTS.items()})
        _check_spec(out, stored, _spec(kw["grid"], kw["base"], kw["drive"], opts))
        return out

    client = None
    if scheduler is not None:
        try:
            from distributed import Client

            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise cfg.error(
                "options", "scheduler", f"cannot connect to {scheduler!r}: {exc}"
            ) from None
    try:
        ds = sweep(**kw, store=store, client=client, progress=progress)
    except DesignError as exc:
        raise cfg.error("grid", getattr(exc, "param", None), str(exc)) from None
    finally:
        if client is not None:
            client.close()
    if netcdf:
        tmp = out + ".tmp"
        ds.to_netcdf(tmp)
        os.replace(tmp, out)
        shutil.rmtree(store)
    return out


def example_config() -> str:
    """A commented TOML sweep description that runs as is (3 x 3 designs,
    0.5 s each): write it to a file and pass it to :func:`run_config` or
    ``islider sweep``."""
    return _EXAMPLE


_EXAMPLE = """\
# An islider_rs sweep: `islider sweep sweep.toml` or islider_rs.sweeps.run_config("sweep.toml").
# Values in SI units, angles in radians. Every key is optional except [grid].

[grid]
# The outer product of these grids, one dimension per name, in this order.
# Any Params field: l1 l2 l3 ls d e m1 m2 m3 m4 ms g mu k gr.
d = [0.15, 0.16, 0.17]                      # right stop [m]: a list of values ...
e = { start = 0.06, stop = 0.08, num = 3 }  # left stop [m]: ... or linspace(start, stop, num)

[base]
# The other Params fields (default: the paper's section 5 values).
k = 100.0          # cylinder spring stiffness [N/m]
mu = 0.1           # slider friction coefficient [-]

[drive]
kind = "dc"        # "dc" (DcMotor), "pm" (PmServo) or "constant" (ConstantSpeed)
vt = 60.0          # armature voltage [V]; also kt, kb, ra, la, jm, bm
# kind = "constant" takes omega [rad/s] (and kt, bm for the current);
# kind = "pm" takes kt, bm, jm and iq, or speed_ref, kp, ki, iq_max.

[options]
t_end = 0.5                  # simulated time per design [s]
dt = 2e-4                    # RK4 step [s]
cylinder = "pneumatic"       # "pneumatic", "spring" (the paper's eq. 39) or "hooke"
impact = "plastic"           # "plastic" or "continuous"
mechanism = "intermittent"   # "intermittent" or "conventional"
theta0 = 0.0                 # initial crank angle [rad]
omega0 = 0.0                 # initial crank speed [rad/s]
invalid = "nan"              # infeasible designs: "nan" (status > 0, NaN metrics) or "raise"
# threads = 4                # threads per chunk (default: all cores; 1 per Dask task)
# chunk_size = 64            # designs per chunk; each finished chunk is saved at once
# scheduler = "tcp://127.0.0.1:8786"   # run the chunks on this Dask cluster
"""
