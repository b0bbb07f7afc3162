"""sweep(): labelled outer products equal simulate_batch; Zarr stores written
chunk by chunk and resumed; Dask equals local; run_config and its errors."""

import importlib
import json
import math
import re
import time
import tracemalloc

import numpy as np
import pytest
import xarray as xr
import zarr

import islider_rs as isl
from islider_rs.store import StoreRepairWarning

# these sweeps are short start-ups on purpose (fast); the warning that their
# designs are still settling is tested in test_settled.py
pytestmark = pytest.mark.filterwarnings("ignore::islider_rs.NotSettledWarning")

sweep_mod = importlib.import_module("islider_rs.sweeps")
# the unit of work every runner calls (wrapped below to count and interrupt)
chunk_mod = importlib.import_module("islider_rs.sweeps.chunk")
store_mod = importlib.import_module("islider_rs.store.zarr_store")
grid_mod = importlib.import_module("islider_rs.sweeps.grid")
run_mod = importlib.import_module("islider_rs.sweeps.run")

RUN = dict(t_end=0.3, dt=2e-4)
# 0.19 > l2 + l3 + ls = 0.18: the slider never reaches the right stop
GRID = {"d": [0.14, 0.16, 0.19], "e": [0.06, 0.07], "ms": [0.3, 0.5]}


def _flat_batch(grid, drive=None, **kw):
    mesh = np.meshgrid(*[np.asarray(v, float) for v in grid.values()], indexing="ij")
    cols = {k: m.ravel() for k, m in zip(grid, mesh, strict=True)}
    out = isl.simulate_batch(isl.Params(), cols, drive or isl.DcMotor(), invalid="nan", **RUN, **kw)
    return {k: v.reshape(mesh[0].shape) for k, v in out.items()}


@pytest.fixture(scope="module")
def reference():
    return isl.sweep(GRID, progress=False, **RUN)


class Counter:
    """Wraps sweep's chunk runner, counting chunks and designs, optionally
    raising KeyboardInterrupt at the n-th chunk."""

    def __init__(self, interrupt_at=None):
        self.calls, self.designs, self.interrupt_at = 0, 0, interrupt_at
        self.real = chunk_mod.run_chunk

    def __call__(self, params, names, columns, *args):
        self.calls += 1
        if self.interrupt_at is not None and self.calls == self.interrupt_at:
            raise KeyboardInterrupt
        self.designs += len(columns[0])
        return self.real(params, names, columns, *args)


def test_sweep_labels_and_values_equal_simulate_batch(reference):
    ds = reference
    assert list(ds.dims) == ["d", "e", "ms"]
    assert ds.sizes == {"d": 3, "e": 2, "ms": 2}
    for k, v in GRID.items():
        np.testing.assert_array_equal(ds[k].values, v)
        assert ds[k].attrs["units"] == isl.UNITS[k]
    assert set(isl.METRIC_NAMES) | {"status"} == set(ds.data_vars)
    flat = _flat_batch(GRID)
    for m in isl.METRIC_NAMES:
        assert ds[m].dims == ("d", "e", "ms")
        assert ds[m].attrs["units"] == isl.METRIC_UNITS[m]
        np.testing.assert_array_equal(ds[m].values, flat[m], err_msg=m)
    np.testing.assert_array_equal(ds["status"].values, flat["status"])
    # the infeasible row: status non-zero, metrics NaN
    assert (ds["status"].sel(d=0.19) > 0).all()
    assert np.isnan(ds["dwell_right"].sel(d=0.19)).all()
    assert (ds["status"].sel(d=[0.14, 0.16]) == 0).all()


def test_sweep_attrs_are_netcdf_safe_and_complete(reference):
    a = reference.attrs
    for k, v in a.items():
        assert isinstance(v, (str, float, int)) and not isinstance(v, bool), k
    assert a["drive"] == "DcMotor" and a["drive_vt"] == 60.0
    assert (a["cylinder"], a["impact"], a["mechanism"]) == ("pneumatic", "plastic", "intermittent")
    assert a["t_end"] == 0.3 and a["dt"] == 2e-4
    assert a["islider_rs_version"] == isl.__version__
    assert a["base_l1"] == isl.Params().l1
    spec = json.loads(a["islider_rs_spec"])
    assert spec["dims"] == ["d", "e", "ms"]


def test_chunking_and_threads_do_not_change_numbers(reference):
    for chunk_size, threads in ((1, 1), (3, 2), (5, None)):
        ds = isl.sweep(GRID, progress=False, chunk_size=chunk_size, threads=threads, **RUN)
        xr.testing.assert_identical(ds, reference)


def test_sweep_other_drive_and_options():
    grid = {"e": [0.06, 0.08]}
    drive = isl.ConstantSpeed(omega=30.0)
    ds = isl.sweep(
        grid,
        drive=drive,
        cylinder="spring",
        impact="continuous",
        progress=False,
        t_end=0.6,
        dt=2e-4,
    )
    mesh = isl.simulate_batch(
        isl.Params(),
        {"e": [0.06, 0.08]},
        drive,
        t_end=0.6,
        dt=2e-4,
        cylinder="spring",
        impact="continuous",
    )
    np.testing.assert_array_equal(ds["dwell_left"].values, mesh["dwell_left"])
    assert ds.attrs["drive"] == "ConstantSpeed" and ds.attrs["drive_omega"] == 30.0
    assert ds.attrs["cylinder"] == "spring"


def test_invalid_raise_names_the_grid_point(monkeypatch):
    # the d=0.19 row: 1 x 2 x 2 of the 12 points
    pattern = r"grid point d=0\.19, e=0\.06, ms=0\.3 is infeasible \(4 of 12 are\)"
    with pytest.raises(isl.DesignError, match=pattern) as ei:
        isl.sweep(GRID, progress=False, invalid="raise", **RUN)
    assert ei.value.param == "d" and ei.value.rule > 0
    assert "never reaches the right stop" in str(ei.value)
    # checked a few designs at a time (bounded memory): the same point, the same count
    monkeypatch.setattr(run_mod, "MAX_CHUNK", 5)
    with pytest.raises(isl.DesignError, match=pattern):
        isl.sweep(GRID, progress=False, invalid="raise", **RUN)


def test_preflight_statuses_are_the_runs_without_integrating(monkeypatch):
    """The feasibility a sweep counts before it runs comes from the core's
    design check (nothing integrated): per design the status simulate_batch
    gives it, for a feasible design, geometry rules, a step too long for the
    design (rule 19: a fast gear) and, with tol, a design the step choice
    refuses (the conventional mechanism with friction)."""
    from islider_rs._api import design_status

    designs = {
        "d": np.array([0.16, 0.19, 0.1, 0.16, 0.16, 0.165]),
        "e": np.array([0.06, 0.06, 0.06, 0.2, 0.06, 0.165]),
        "gr": np.array([1.0, 1.0, 1.0, 1.0, 1e-3, 1.0]),
    }
    expected = [
        None,
        "right_stop_unreached",
        "cylinder_collapses",
        "left_stop_always_held",
        "step_too_long",
        "stops_not_ordered",
    ]
    tol = isl.RunOptions(t_end=0.3, tol=1e-6, mechanism="conventional")
    for opts, cols, names in [
        (isl.RunOptions(**RUN), designs, expected),
        (tol, {"mu": np.array([0.0, 0.1])}, [None, "accuracy_not_reached"]),
    ]:
        ran = isl.simulate_batch(isl.Params(), cols, isl.DcMotor(), options=opts, invalid="nan")
        checked = design_status(isl.Params(), cols, isl.DcMotor(), opts)
        assert checked.dtype == np.int32
        np.testing.assert_array_equal(checked, ran["status"])
        assert [isl.RULES[c].name if c else None for c in checked.tolist()] == names
    # a bad call is one error naming its parameter
    with pytest.raises(ValueError, match="threads=0") as ei:
        design_status(isl.Params(), designs, isl.DcMotor(), isl.RunOptions(**RUN), threads=0)
    assert ei.value.param == "threads"
    # the sweep counts these statuses and integrates no design before it runs:
    # simulate_batch sees the one-design probe of the call, then the chunks
    calls = []
    real = isl._core.simulate_batch

    def counting(params, names, columns, *a, **k):
        calls.append(len(columns[0]))
        return real(params, names, columns, *a, **k)

    monkeypatch.setattr(isl._core, "simulate_batch", counting)
    isl.sweep(GRID, progress=False, chunk_size=12, **RUN)
    assert calls == [1, 12]


def test_run_options_as_one_object(reference):
    opts = isl.RunOptions(**RUN)
    xr.testing.assert_identical(isl.sweep(GRID, progress=False, options=opts), reference)
    # a keyword given wins over options
    ds = isl.sweep({"e": [0.06]}, progress=False, options=opts, cylinder="spring")
    assert ds.attrs["cylinder"] == "spring" and ds.attrs["t_end"] == 0.3
    assert isl.sweep({"e": [0.06]}, progress=False, dt=1e-3).attrs["t_end"] == 1.0
    with pytest.raises(TypeError, match="options must be RunOptions"):
        isl.sweep({"e": [0.06]}, progress=False, options=dict(RUN))


def test_bad_arguments_raise_before_anything_is_stored(tmp_path):
    store = tmp_path / "s.zarr"
    for kw, pattern in [
        ({"threads": 0}, "threads=0 must be >= 1"),
        ({"invalid": "rase"}, "unknown choice 'rase'"),
        ({"chunk_size": 0}, "chunk_size=0 must be >= 1"),
        ({"mechanism": "intermitent"}, "did you mean 'intermittent'|unknown choice"),
    ]:
        with pytest.raises(ValueError, match=pattern) as ei:
            isl.sweep({"d": [0.16]}, store=str(store), progress=False, **RUN, **kw)
        assert ei.value.param == next(iter(kw))
        assert not store.exists()


def test_bad_grids():
    with pytest.raises(ValueError, match=r"unknown parameter 'dd'.*did you mean 'd'"):
        isl.sweep({"dd": [0.15]}, progress=False, **RUN)
    with pytest.raises(TypeError, match=r"grid\['d'\] must be real numbers"):
        isl.sweep({"d": ["a"]}, progress=False, **RUN)
    with pytest.raises(ValueError, match="empty"):
        isl.sweep({"d": []}, progress=False, **RUN)
    with pytest.raises(ValueError, match="at least one"):
        isl.sweep({}, progress=False, **RUN)
    with pytest.raises(ValueError, match="cylinder"):
        isl.sweep({"d": [0.15]}, cylinder="air", progress=False, **RUN)


def test_store_written_and_resumed(tmp_path, monkeypatch, reference):
    store = str(tmp_path / "run.zarr")
    count = Counter()
    monkeypatch.setattr(chunk_mod, "run_chunk", count)
    ds = isl.sweep(GRID, store=store, chunk_size=2, progress=False, **RUN)
    assert count.calls == 6 and count.designs == 12  # blocks of (1, 1, 2)
    xr.testing.assert_identical(ds, reference)
    on_disk = xr.open_zarr(store)
    assert on_disk["done"].values.all()
    assert on_disk["dwell_right"].attrs["units"] == "s"

    # a finished store: nothing to run
    count.calls = count.designs = 0
    xr.testing.assert_identical(isl.sweep(GRID, store=store, progress=False, **RUN), reference)
    assert count.calls == 0

    # forget two chunks: only they run again (and the chunk_size asked for is
    # the store's); their data no longer match their checksums, which is said
    g = zarr.open_group(store, mode="r+")
    done = g["done"][...]
    done[1, 1, :] = 0
    done[2, 0, :] = 0
    g["done"][...] = done
    g["dwell_right"][1, 1, :] = np.nan
    with pytest.warns(StoreRepairWarning, match="2 finished chunk"):
        ds = isl.sweep(GRID, store=store, chunk_size=100, progress=False, **RUN)
    assert count.calls == 2 and count.designs == 4
    xr.testing.assert_identical(ds, reference)


def test_keyboard_interrupt_keeps_finished_chunks(tmp_path, monkeypatch, reference):
    store = str(tmp_path / "run.zarr")
    monkeypatch.setattr(chunk_mod, "run_chunk", Counter(interrupt_at=4))
    with pytest.raises(KeyboardInterrupt):
        isl.sweep(GRID, store=store, chunk_size=2, progress=False, **RUN)
    part = xr.open_zarr(store)  # readable while half done
    assert int(part["done"].sum()) == 6  # three blocks of two designs
    done = part["done"].values.astype(bool)
    np.testing.assert_array_equal(
        part["dwell_right"].values[done], reference["dwell_right"].values[done]
    )
    assert np.isnan(part["dwell_right"].values[~done]).all()
    assert (part["status"].values[~done] == -1).all()

    count = Counter()
    monkeypatch.setattr(chunk_mod, "run_chunk", count)
    ds = isl.sweep(GRID, store=store, chunk_size=2, progress=True, **RUN)
    assert count.calls == 3 and count.designs == 6
    xr.testing.assert_identical(ds, reference)


def test_interrupt_waits_for_the_chunk_being_stored(tmp_path, monkeypatch, reference):
    # a chunk is stored while the next one runs; a Ctrl-C in that next one
    # still lets the finished chunk's (slow) write complete
    store = str(tmp_path / "run.zarr")
    real_write = store_mod.Store.write

    def slow_write(self, block, res):
        time.sleep(0.3)
        real_write(self, block, res)

    monkeypatch.setattr(store_mod.Store, "write", slow_write)
    monkeypatch.setattr(chunk_mod, "run_chunk", Counter(interrupt_at=3))
    with pytest.raises(KeyboardInterrupt):
        isl.sweep(GRID, store=store, chunk_size=2, progress=False, **RUN)
    part = xr.open_zarr(store)
    assert int(part["done"].sum()) == 4  # both chunks that finished
    done = part["done"].values.astype(bool)
    np.testing.assert_array_equal(
        part["dwell_right"].values[done], reference["dwell_right"].values[done]
    )


def test_a_failing_write_stops_the_sweep(tmp_path, monkeypatch, reference):
    store = str(tmp_path / "run.zarr")
    real_write = store_mod.Store.write
    writes = []

    def failing_write(self, block, res):
        writes.append(block)
        if len(writes) == 2:
            raise OSError("disk full")
        real_write(self, block, res)

    count = Counter()
    monkeypatch.setattr(store_mod.Store, "write", failing_write)
    monkeypatch.setattr(chunk_mod, "run_chunk", count)
    with pytest.raises(OSError, match="disk full"):
        isl.sweep(GRID, store=store, chunk_size=2, progress=False, **RUN)
    assert count.calls <= 3  # the chunk after the failed write, at most, had started
    assert int(xr.open_zarr(store)["done"].sum()) == 2  # only the first chunk
    monkeypatch.setattr(store_mod.Store, "write", real_write)
    xr.testing.assert_identical(
        isl.sweep(GRID, store=store, chunk_size=2, progress=False, **RUN), reference
    )


def test_store_sweep_does_not_hold_its_results_in_memory(tmp_path):
    grid = {"d": np.linspace(0.15, 0.17, 8), "e": np.linspace(0.06, 0.08, 32)}
    grid["ms"] = np.linspace(0.3, 0.7, 32)
    n = 8 * 32 * 32
    results_bytes = n * (len(isl.METRIC_NAMES) * 8 + 4)
    one_step = dict(t_end=2e-4, dt=2e-4)
    isl.sweep({"d": [0.16]}, store=str(tmp_path / "w.zarr"), progress=False, **one_step)
    tracemalloc.start()
    try:
        ds = isl.sweep(
            grid, store=str(tmp_path / "s.zarr"), chunk_size=1024, progress=False, **one_step
        )
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # two chunks of 1024 designs and a few bytes a design, not all 8192 designs
    assert peak < results_bytes / 2, (peak, results_bytes)
    # ... and the Dataset still has them all, read from the store when used
    mesh = np.meshgrid(*grid.values(), indexing="ij")
    cols = {k: m.ravel() for k, m in zip(grid, mesh, strict=True)}
    want = isl.simulate_batch(isl.Params(), cols, isl.DcMotor(), invalid="nan", **one_step)
    assert ds.sizes == {"d": 8, "e": 32, "ms": 32}
    for m in [*isl.METRIC_NAMES, "status"]:
        np.testing.assert_array_equal(ds[m].values.ravel(), want[m], err_msg=m)


def test_progress_bar_counts_designs_and_can_be_turned_off(tmp_path, monkeypatch, capsys):
    isl.sweep(GRID, chunk_size=4, progress=True, **RUN)
    err = capsys.readouterr().err
    assert "sweep" in err and "12/12" in err and "design/s" in err
    assert re.search(r"\d\d:\d\d<\d\d:\d\d", err)  # elapsed<remaining (the ETA)
    isl.sweep(GRID, chunk_size=4, progress=False, **RUN)
    assert capsys.readouterr().err == ""
    # a resumed store: the bar starts at the designs already done
    store = str(tmp_path / "run.zarr")
    monkeypatch.setattr(chunk_mod, "run_chunk", Counter(interrupt_at=3))
    with pytest.raises(KeyboardInterrupt):
        isl.sweep(GRID, store=store, chunk_size=4, progress=False, **RUN)
    monkeypatch.setattr(chunk_mod, "run_chunk", Counter())
    isl.sweep(GRID, store=store, chunk_size=4, progress=True, **RUN)
    err = capsys.readouterr().err
    assert "8/12" in err and "12/12" in err and "0/12" not in err


def test_default_chunks_are_an_amount_of_work_not_of_designs():
    size = grid_mod.default_chunk_size
    for workers in (1, 2, 8):
        # a run twice as long: chunks of half as many designs, the same work
        a, b = size(10**8, workers, False, 20000), size(10**8, workers, False, 40000)
        assert abs(a - 2 * b) <= 2
        # more threads: bigger chunks (each thread gets as much work)
        assert workers == 1 or a > size(10**8, 1, False, 20000)
        # bounded: never more than the sweep, or than MAX_CHUNK designs (memory)
        assert size(10**8, workers, False, 1) == grid_mod.MAX_CHUNK
        assert size(100, workers, False, 1) == 100
        assert 1 <= size(10**8, workers, False, 10**9) <= grid_mod.MAX_CHUNK
        assert 1 <= size(10**8, workers, True, 2000) <= grid_mod.MAX_CHUNK


def test_store_of_another_sweep_is_refused(tmp_path):
    store = str(tmp_path / "run.zarr")
    isl.sweep({"d": [0.15, 0.16]}, store=store, progress=False, **RUN)
    with pytest.raises(
        ValueError, match=r"different sweep.*options\.t_end: 0\.3 in the store, 0\.4 now"
    ):
        isl.sweep({"d": [0.15, 0.16]}, store=store, progress=False, t_end=0.4, dt=2e-4)
    with pytest.raises(ValueError, match=r"grid\.d"):
        isl.sweep({"d": [0.15, 0.17]}, store=store, progress=False, **RUN)
    with pytest.raises(ValueError, match=r"drive\.vt: 60\.0 in the store, 50\.0 now"):
        isl.sweep(
            {"d": [0.15, 0.16]}, store=store, drive=isl.DcMotor(vt=50.0), progress=False, **RUN
        )
    (tmp_path / "junk").mkdir()
    with pytest.raises(ValueError, match="not"):
        isl.sweep({"d": [0.15]}, store=str(tmp_path / "junk"), progress=False, **RUN)


def test_dask_cluster_equals_local(tmp_path, reference):
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            host="127.0.0.1",
        ) as cluster,
        Client(cluster) as client,
    ):
        ds = isl.sweep(GRID, client=client, chunk_size=2, progress=False, **RUN)
        xr.testing.assert_identical(ds, reference)
        store = str(tmp_path / "dask.zarr")
        ds2 = isl.sweep(GRID, client=client, store=store, progress=False, **RUN)
        xr.testing.assert_identical(ds2, reference)
        assert xr.open_zarr(store)["done"].values.all()
        # run_config with `scheduler = ...` runs there too
        cfg = tmp_path / "c.toml"
        cfg.write_text(
            "[grid]\nd = [0.14, 0.16, 0.19]\ne = [0.06, 0.07]\nms = [0.3, 0.5]\n"
            f"[options]\nt_end = 0.3\ndt = 2e-4\nchunk_size = 3\n"
            f"scheduler = {cluster.scheduler_address!r}\n".replace("'", '"')
        )
        out = sweep_mod.run_config(str(cfg), progress=False)
        with xr.open_zarr(out) as got:
            xr.testing.assert_identical(got[[*isl.METRIC_NAMES, "status"]].load(), reference)


def test_sweep_stays_callable_after_importing_the_module():
    import islider_rs.sweeps  # noqa: F401

    assert callable(isl.sweep)
    ds = isl.sweep({"d": [0.16]}, progress=False, **RUN)
    assert ds.sizes == {"d": 1}


# --------------------------------------------------------------------------
# run_config


def _write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_example_config_runs(tmp_path):
    cfg = _write(tmp_path, sweep_mod.example_config())
    out = sweep_mod.run_config(cfg, progress=False)
    assert out == str(tmp_path / "s.zarr")
    ds = xr.open_zarr(out)
    assert ds.sizes == {"d": 3, "e": 3}
    np.testing.assert_allclose(ds["e"].values, [0.06, 0.07, 0.08])
    assert ds.attrs["t_end"] == 4.0 and ds.attrs["drive"] == "DcMotor"
    assert ds.attrs["until"] == "settled"
    assert (ds["status"].values == 0).all() and np.isfinite(ds["dwell_right"].values).all()
    assert (ds["settled"].values == 1.0).all()  # the periodic motion, every design
    # a rerun of a finished sweep returns at once, the same
    assert sweep_mod.run_config(cfg, progress=False) == out


def test_config_to_netcdf_equals_sweep(tmp_path):
    cfg = _write(
        tmp_path,
        """
[grid]
e = {start = 0.06, stop = 0.08, num = 2}
[base]
d = 0.15
[drive]
kind = "constant"
omega = 25.0
[options]
t_end = 0.6
dt = 2e-4
cylinder = "hooke"
chunk_size = 1
""",
    )
    out = sweep_mod.run_config(cfg, out=str(tmp_path / "r.nc"), progress=False)
    assert out.endswith("r.nc") and not (tmp_path / "r.partial.zarr").exists()
    got = xr.open_dataset(out)
    want = isl.sweep(
        {"e": [0.06, 0.08]},
        base=isl.Params(d=0.15),
        drive=isl.ConstantSpeed(omega=25.0),
        t_end=0.6,
        dt=2e-4,
        cylinder="hooke",
        progress=False,
    )
    xr.testing.assert_identical(got.drop_vars("done", errors="ignore").load(), want)
    assert sweep_mod.run_config(cfg, out=out, progress=False) == out  # already there


def test_config_out_suffix_names_its_format(tmp_path, capsys):
    from islider_rs.cli import main

    cfg = _write(tmp_path, "[grid]\nd = [0.15, 0.16]\ne = [0.06, 0.07, 0.08]\n[options]\n"
                 "t_end = 0.3\ndt = 2e-4\nchunk_size = 2\n")  # fmt: skip
    # .csv: a CSV table, one row a design, not a Zarr directory named x.csv
    csv = tmp_path / "x.csv"
    assert main(["sweep", cfg, "--out", str(csv), "--no-progress"]) == 0
    assert csv.is_file() and not (tmp_path / "x.partial.zarr").exists()
    import pandas as pd

    table = pd.read_csv(csv)
    want = isl.sweep({"d": [0.15, 0.16], "e": [0.06, 0.07, 0.08]}, progress=False, **RUN)
    assert list(table.columns[:2]) == ["d", "e"] and len(table) == 6
    flat = want.to_dataframe().reset_index()
    for col in ["d", "e", "status", *isl.METRIC_NAMES]:
        np.testing.assert_allclose(table[col], flat[col], rtol=1e-15, err_msg=col)
    # another suffix is refused in one line, naming the three formats, before running
    capsys.readouterr()
    assert main(["sweep", cfg, "--out", str(tmp_path / "x.json"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ".zarr" in err[0] and ".nc" in err[0] and ".csv" in err[0], err
    assert not (tmp_path / "x.json").exists()


def test_config_to_netcdf_without_an_engine_is_refused(tmp_path, monkeypatch):
    import importlib.util

    cfg = _write(tmp_path, "[grid]\nd = [0.15]\n")
    real = importlib.util.find_spec
    missing = {"netCDF4", "h5netcdf", "scipy"}
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name in missing else real(name, *a)
    )
    with pytest.raises(ValueError, match=r"NetCDF needs netCDF4, h5netcdf or scipy"):
        sweep_mod.run_config(cfg, out=str(tmp_path / "r.nc"), progress=False)
    assert list(tmp_path.iterdir()) == [tmp_path / "s.toml"]  # nothing run, nothing written


BAD = [
    (
        "[grid]\nd = [0.15]\n[options]\nt_ned = 0.5\n",
        r"\[options\] t_ned \(line 4\): unknown option 't_ned' \(did you mean 't_end'\?\)",
    ),
    (
        "[grid]\nd = [0.15]\n[optoins]\nt_end = 0.5\n",
        r"\[optoins\] \(line 3\): unknown table 'optoins' \(did you mean 'options'\?\)",
    ),
    ("[grid]\nd = [0.15]\ndd = [0.1]\n", r"\[grid\] dd \(line 3\): unknown parameter 'dd'"),
    (
        "[grid]\nd = [0.15]\n[base]\nkk = 1.0\n",
        r"\[base\] kk \(line 4\): unknown parameter 'kk'.*did you mean 'k'",
    ),
    (
        '[grid]\nd = [0.15]\n[options]\nt_end = "long"\n',
        r"\[options\] t_end \(line 4\): must be a real number",
    ),
    (
        '[grid]\nd = [0.15]\n[options]\ncylinder = "air"\n',
        r"\[options\] cylinder \(line 4\): cylinder: unknown choice 'air'; the choices are",
    ),
    ("[grid]\nd = [0.15]\n[options]\ndt = -1.0\n", r"\[options\] dt \(line 4\): dt=-1 must be > 0"),
    ("[grid]\nd = [0.15]\n[base]\nm1 = -1.0\n", r"\[base\] m1 \(line 4\): m1=-1 must be >= 0"),
    ("[grid]\nd = {start = 0.1, stop = 0.2}\n", r"\[grid\] d \(line 2\): .*missing num"),
    (
        "[grid]\nd = {start = 0.1, stop = 0.2, num = 2.5}\n",
        r"\[grid\] d \(line 2\): num must be an integer",
    ),
    ('[grid]\nd = [0.15, "x"]\n', r"\[grid\] d \(line 2\): must be a real number"),
    (
        '[grid]\nd = [0.15]\n[drive]\nkind = "ac"\n',
        r"\[drive\] kind \(line 4\): unknown drive kind 'ac'; "
        r"the drive kinds are constant_speed, dc, pm, constant",
    ),
    (
        '[grid]\nd = [0.15]\n[drive]\nkind = "dc"\nomega = 3.0\n',
        r"\[drive\] omega \(line 5\): kind = 'dc': unknown drive option 'omega'",
    ),
    ("[grid]\nd = [0.15]\n[drive]\nra = -1.0\n", r"\[drive\] ra \(line 4\): .*ra"),
    ("[grid]\nd = = 0.15\n", r"invalid TOML: .*\(at line 2, column 5\)"),
    ("[base]\nd = 0.15\n", r"\[grid\]: must sweep at least one parameter"),
]


@pytest.mark.parametrize("text, pattern", BAD)
def test_config_errors_are_one_line_and_name_the_key(tmp_path, text, pattern):
    cfg = _write(tmp_path, text)
    with pytest.raises(ValueError, match=pattern) as ei:
        sweep_mod.run_config(cfg, progress=False)
    assert "\n" not in str(ei.value)
    assert str(ei.value).startswith(cfg)
    assert not (tmp_path / "s.zarr").exists()


@pytest.mark.parametrize(
    "line, pattern",
    [
        ("threads = 0", r"\[options\] threads \(line 6\): threads=0 must be >= 1"),
        ("chunk_size = 0", r"\[options\] chunk_size \(line 6\): chunk_size=0 must be >= 1"),
        ('invalid = "rase"', r"\[options\] invalid \(line 6\): .*unknown choice 'rase'"),
        ("locate_events = 1", r"\[options\] locate_events \(line 6\): must be true or false"),
    ],
)
def test_config_errors_of_the_run_name_their_key(tmp_path, line, pattern):
    text = f"[grid]\nd = [0.16]\n[options]\nt_end = 0.3\ndt = 2e-4\n{line}\n"
    with pytest.raises(ValueError, match=pattern):
        sweep_mod.run_config(_write(tmp_path, text), progress=False)
    assert not (tmp_path / "s.zarr").exists()


def test_config_locate_events_reaches_the_core(tmp_path):
    text = "[grid]\nd = [0.16]\n[options]\nt_end = 0.3\ndt = 2e-4\nlocate_events = false\n"
    ds = xr.open_zarr(sweep_mod.run_config(_write(tmp_path, text), progress=False))
    want = isl.simulate(isl.Params(d=0.16), isl.DcMotor(), 0.3, dt=2e-4, locate_events=False)
    assert float(ds["dwell_right"][0]) == want.metrics["dwell_right"]
    assert ds.attrs["locate_events"] == 0


def test_config_infeasible_grid_point(tmp_path):
    text = '[grid]\nd = [0.16, 0.19]\n[options]\nt_end = 0.3\ndt = 2e-4\ninvalid = "{}"\n'
    out = sweep_mod.run_config(_write(tmp_path, text.format("nan")), progress=False)
    ds = xr.open_zarr(out)
    assert ds["status"].values[0] == 0 and ds["status"].values[1] > 0
    assert math.isnan(float(ds["dwell_right"][1])) and np.isfinite(float(ds["dwell_right"][0]))

    cfg = _write(tmp_path, text.format("raise"), "r.toml")
    with pytest.raises(
        ValueError, match=r"\[grid\] d \(line 2\): grid point d=0\.19 is infeasible"
    ) as ei:
        sweep_mod.run_config(cfg, progress=False)
    assert "\n" not in str(ei.value)
    assert not (tmp_path / "r.zarr").exists()
