"""sweep(): the outer product of a grid, cut into chunks, run here or on a
Dask cluster (optionally into a resumable Zarr store) and labelled as an
:class:`xarray.Dataset`."""

from __future__ import annotations

import math
import os
import warnings
from collections import Counter
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _api
from .._core import DesignError
from .._diagnosis import NO_REVOLUTION, NotSettledWarning, diagnose
from .._drives import drive_or_default
from .._errors import design_error, shown
from .._options import RunOptions
from .._params import Params, params_or_default
from .._vocab import RULES
from ..store.chunks import block_shape, block_size, blocks, chunk_shape
from ..store.layouts import GridLayout
from ..store.reader import open_store
from ..store.zarr_store import Store
from .chunk import Job
from .cluster import run_dask
from .dataset import empty_results, sweep_attrs, sweep_spec
from .feasibility import check_counts, count_status
from .grid import MAX_CHUNK, block_columns, default_chunk_size, normalise_grid
from .local import run_local
from .outputs import is_netcdf

if TYPE_CHECKING:  # typing.Unpack is Python >= 3.11; the annotations are never evaluated
    import xarray
    from typing_extensions import Unpack

    from .._drives import Drive
    from .._options import RunOptionsKw, SimulateKw

SWEEP_T_END = 1.0  # s, when neither t_end nor options is given


def run_options(options: RunOptions | None = None, **given: Unpack[RunOptionsKw]) -> RunOptions:
    """One :class:`RunOptions` from ``options`` and/or the run keywords
    (those not None win over ``options``); a sweep runs 1 s unless told
    otherwise."""
    if options is None and given.get("t_end") is None:
        given["t_end"] = SWEEP_T_END
    return RunOptions.resolve(options, **given)


def preflight(
    base: Params,
    grid: Mapping[str, np.ndarray],
    drive: Any,
    options: RunOptions,
    threads: int | None,
    invalid: str,
) -> None:
    """The designs' design-level rules through the core before anything is
    stored or run (nothing is integrated: a check costs a few microseconds a
    design), so that a bad argument (threads, invalid, an option the core
    refuses) raises at once. With invalid="raise" the first infeasible grid
    point raises a DesignError naming it; otherwise a grid with no feasible
    design is an error and a mostly infeasible one a warning."""
    names = list(grid)
    coords = list(grid.values())
    # the whole call once on one design (one step): what only simulate_batch
    # checks (invalid, the run's own options) raises here
    one = {n: c[:1] for n, c in zip(names, coords, strict=True)}
    one_step = options.replace(t_end=options.dt, until="t_end")
    with warnings.catch_warnings():  # one step completes no revolution: only the call counts
        warnings.simplefilter("ignore", UserWarning)
        _api.simulate_batch(
            base,
            one,
            drive,
            options=one_step,
            threads=threads,
            invalid="nan" if isinstance(invalid, str) and invalid == "raise" else invalid,
        )
    counts: Counter = Counter()
    first: tuple[int, dict[str, float]] | None = None
    # MAX_CHUNK designs at a time (the columns' memory)
    shape = GridLayout(grid).shape
    for block in blocks(shape, chunk_shape(shape, MAX_CHUNK)):
        cols = block_columns(coords, block)
        status = _api.design_status(
            base, dict(zip(names, cols, strict=True)), drive, options, threads
        )
        count_status(status, counts)
        if first is None and invalid == "raise":
            bad_at = np.flatnonzero(status)
            if bad_at.size:
                i = int(bad_at[0])
                first = int(status[i]), {n: float(c[i]) for n, c in zip(names, cols, strict=True)}
    total = sum(counts.values())
    if invalid != "raise":
        check_counts(counts, total, names)
        return
    if first is None:
        return
    code, point = first
    where = ", ".join(f"{n}={v:g}" for n, v in point.items())
    # the core says why (its message names the value and the rule)
    reason, param = (RULES[code].text if code in RULES else f"status {code}"), names[0]
    try:
        _api.simulate(base.replace(**point), drive, options=one_step)
    except DesignError as exc:
        reason, param = str(exc), exc.param
    bad = total - counts.get(0, 0)
    err = DesignError(f"grid point {where} is infeasible ({bad} of {total} are): {reason}")
    err.param, err.rule = param, code
    raise err


def sweep(
    grid: Mapping[str, Any],
    base: Params | None = None,
    drive: Drive | None = None,
    t_end: float | None = None,
    dt: float | None = None,
    *,
    options: RunOptions | None = None,
    threads: int | None = None,
    store: str | os.PathLike | None = None,
    client: Any = None,
    progress: bool = True,
    chunk_size: int | None = None,
    invalid: str = "nan",
    **run: Unpack[SimulateKw],
) -> xarray.Dataset:
    """Simulate the outer product of ``grid`` and label it.

    grid: Params field name -> 1-D values (one dimension per name, in this
    order); the other fields come from ``base`` (default: the paper's).
    drive (default :class:`DcMotor`), threads: as :func:`simulate_batch`.
    The run options: ``options`` (a :class:`RunOptions`) and/or the
    keywords t_end [s] (default 1 s), dt [s], cylinder, impact, mechanism,
    theta0 [rad], omega0 [rad/s], locate_events, until, settle_tol, tol
    (steps from an accuracy target, docs/accuracy.md) (defaults those of
    :class:`RunOptions`; a keyword given wins over ``options``; a misspelt
    one raises UnknownNameError with a did-you-mean).

    Returns an :class:`xarray.Dataset` with those dims and coords (attrs
    ``units``), one variable per metric of :data:`METRIC_NAMES` (attrs
    ``units``) and ``status`` (0 ok, else the rule code; with
    ``invalid="nan"`` infeasible designs have NaN metrics, with
    ``invalid="raise"`` the first infeasible grid point raises a
    :class:`DesignError` before anything runs). ``ds.attrs``: drive class
    and fields, run options, base params and the version.

    store: a Zarr directory; every finished chunk is written as it completes
    (with its ``done`` flags; while the core computes the next chunk), and a
    rerun with the same store and the same sweep skips the finished chunks
    (a different sweep raises ValueError naming the differences; the
    store's chunk layout wins over ``chunk_size``). :func:`islider_rs.open_store`
    reads it, verified, at any time; Ctrl-C leaves every finished chunk in
    it. With a store the returned Dataset is verified (every chunk read
    back against its checksum) and opened lazily from it (a variable is
    read from disk when first used, then kept; ``ds.load()`` reads all), so that
    the results need not fit in memory: the sweep holds at most two chunks'
    results at once, plus about 14 bytes a design (status and done flags).
    Without a store the Dataset is in memory (452 bytes a design).

    client: a ``dask.distributed.Client``: chunks run as tasks on its workers
    (``threads=1`` per task unless given) and are gathered as they finish.
    chunk_size: designs per chunk (default: about 2 s of the core's work on
    all threads, from t_end / dt, between 256 a thread and 65536; on a
    cluster, several chunks per worker thread). progress: a tqdm bar on
    stderr (designs done / total, rate and ETA); ``progress=False`` turns it
    off.
    """
    base = params_or_default(base)
    drive = drive_or_default(drive)
    opts = run_options(options, t_end=t_end, dt=dt, **run)
    if chunk_size is not None:  # the sweep's own argument (the core has no chunks)
        if isinstance(chunk_size, bool) or not isinstance(chunk_size, int):
            raise TypeError(f"chunk_size must be an int or None, not {type(chunk_size).__name__}")
        if chunk_size < 1:
            raise design_error(
                "chunk_size", "not_positive", f"chunk_size={shown(chunk_size)} must be >= 1"
            )
    grid = normalise_grid(grid)
    names = list(grid)
    coords = list(grid.values())
    layout = GridLayout(grid)
    shape = layout.shape
    n = math.prod(shape)
    # threads, invalid, the options and the drive: checked by the core here
    preflight(base, grid, drive, opts, threads, invalid)

    task_threads: int | None
    if client is not None:
        workers = max(1, sum(client.nthreads().values()))
        task_threads = 1 if threads is None else threads
    else:
        workers = threads or os.cpu_count() or 1
        task_threads = threads
    if chunk_size is None:
        steps = math.ceil(opts.t_end / opts.dt)  # at most, a design (the chunks' work)
        chunk_size = default_chunk_size(n, workers, client is not None, steps)

    spec = sweep_spec(grid, base, drive, opts)
    attrs = sweep_attrs(spec, base, drive, invalid)

    if store is not None:
        if is_netcdf(os.fspath(store)):
            raise ValueError(
                f"store={os.fspath(store)!r} names a NetCDF file, but a sweep's store is a Zarr "
                "directory: give a path such as 'sweep.zarr' (then ds.to_netcdf(...), or "
                "islider sweep --out FILE.nc, which does both)"
            )
        st = Store(os.fspath(store), layout, attrs, spec, chunk_size)
        todo = [b for b in st.blocks() if not st.done[b].all()]
        write: Callable = st.write
        results = None
    else:
        st = None
        todo = blocks(shape, layout.chunks(chunk_size))
        results = empty_results(shape)

        def write(block, res):
            bshape = block_shape(block)
            for k, arr in results.items():
                arr[block] = res[k].reshape(bshape)

    from tqdm.auto import tqdm

    remaining = sum(block_size(b) for b in todo)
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
        bar.update(block_size(block))

    job = Job(base.to_dict(), tuple(names), drive, opts, task_threads, invalid)
    try:
        if client is None:
            run_local(todo, coords, job, on_result)
        else:
            run_dask(client, todo, coords, job, on_result)
    finally:
        bar.close()
        if st is not None:
            st.close()  # the writer's lock
    if st is not None:
        # verified, then lazily from the store: the results need not fit in memory
        ds = open_store(st.path)[[*_api.METRIC_NAMES, "status"]]
        warn_unsettled(st.read("status"), st.read("settled"), st.done, opts)
        return ds
    assert results is not None  # no store: the results are here
    ds = layout.dataset(results, attrs)
    warn_unsettled(results["status"], results["settled"], None, opts)
    return ds


def warn_unsettled(
    status: np.ndarray, settled: np.ndarray, done: np.ndarray | None, opts: RunOptions
) -> None:
    """Say what went wrong across the designs that ran to the end (``done``
    if given): if none completed a revolution, or (until="settled") none
    settled, that and the fix (:func:`diagnose`); else how many had not
    settled (NotSettledWarning): with until="t_end", their metrics are of a
    revolution still in the start-up transient; with until="settled", they
    hit the time limit. (Those without a revolution have status
    no_revolution in the sweep.)"""
    status = np.asarray(status)
    settled = np.asarray(settled)
    if done is not None:
        keep = done.astype(bool)
        status, settled = status[keep], settled[keep]
    # the designs that ran to the end (the infeasible ones the preflight counted)
    ran_out = (status == 0) | (status == NO_REVOLUTION)
    d = diagnose(status[ran_out], settled[ran_out], t_end=opts.t_end, until=opts.until)
    if d is not None:
        warnings.warn(f"sweep: {d.message}", d.category, stacklevel=3)
        return
    ran = status == 0
    unsettled = int(np.count_nonzero(ran & (settled != 1.0)))
    if not unsettled:
        return
    total = int(np.count_nonzero(ran))
    if opts.until == "settled":
        what = f"did not settle by the time limit t_end={opts.t_end:g} s"
        fix = "give a longer t_end"
    else:
        what = f"were still settling at t_end={opts.t_end:g} s (metrics of a transient revolution)"
        fix = 'use until="settled" for the periodic motion'
    warnings.warn(
        f"{unsettled} of {total} designs {what}; {fix} (ds['settled'] says which)",
        NotSettledWarning,
        stacklevel=3,
    )
