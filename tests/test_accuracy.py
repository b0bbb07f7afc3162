"""Steps from an accuracy target, tol= (docs/accuracy.md): the accuracy
reached against fine fixed-step references, the error estimate against the
true error, simulate == simulate_batch bit for bit, and the rules."""

from __future__ import annotations

import math
import os
import re
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import random_designs

import islider_rs as isl

CSV = Path(__file__).parents[1] / "benches" / "canonical_designs.csv"
RUN = dict(cylinder="spring", impact="plastic")
REF_DT = 2.5e-5  # its covered metrics are within ~3e-14 of the exact ones (h⁴ from 1e-4)
COVERED = [n for n, m in isl.METRICS.items() if m.accuracy == "events"]


def _canonical(every: int) -> dict[str, np.ndarray]:
    data = np.genfromtxt(CSV, delimiter=",", names=True)
    return {n: data[n][::every] for n in data.dtype.names}


def _columns(designs: list[isl.Params]) -> dict[str, np.ndarray]:
    return {f: np.array([getattr(p, f) for p in designs]) for f in isl.FIELDS}


def _designs() -> dict[str, np.ndarray]:
    """32 canonical designs (every 62nd row) and 32 random feasible ones."""
    a = _canonical(62)
    b = _columns(random_designs(32, seed=3))
    full = {f: np.full(32, getattr(isl.Params(), f)) for f in isl.FIELDS}
    full.update(a)
    return {f: np.concatenate([full[f][:32], b[f]]) for f in isl.FIELDS}


def true_error(m: dict, ref: dict, names: list[str]) -> np.ndarray:
    """max over the covered metrics of |m − ref| / scale, the scale as
    docs/accuracy.md defines it (written out here from the docs): the
    metric's own size, but at least 1e-3 of the largest covered metric of
    its unit (the reference's values)."""
    err = np.zeros(len(ref["status"]))
    units: dict[str, list[str]] = {}
    for n in names:
        units.setdefault(isl.METRICS[n].unit, []).append(n)
    for group in units.values():
        size = np.nanmax(np.abs(np.vstack([ref[n] for n in group])), axis=0)
        for n in group:
            r, x = ref[n], m[n]
            assert np.array_equal(np.isnan(r), np.isnan(x)), n
            scale = np.fmax(np.abs(r), 1e-3 * np.nan_to_num(size))
            with np.errstate(invalid="ignore", divide="ignore"):
                e = np.where(x == r, 0.0, np.abs(x - r) / scale)
            err = np.fmax(err, np.nan_to_num(e))
    return err


@pytest.mark.parametrize("until, t_end", [("t_end", 1.0), ("settled", 4.0)])
def test_tol_reaches_the_accuracy_it_promises(until, t_end):
    designs = _designs()
    kw = dict(RUN, t_end=t_end, until=until, threads=2)
    # settled runs stop at their own revolution: their _avg are not covered
    names = [n for n in COVERED if until == "t_end" or not n.endswith("_avg")]
    ref = isl.simulate_batch(isl.Params(), designs, isl.DcMotor(), dt=REF_DT, **kw)
    assert (ref["status"] == 0).all() and (ref["revolutions"] >= 7).all()
    if until == "settled":
        assert (ref["settled"] == 1).all()
    for tol in (1e-6, 1e-8):
        m = isl.simulate_batch(isl.Params(), designs, isl.DcMotor(), tol=tol, **kw)
        assert (m["status"] == 0).all()
        if until == "settled":
            assert (m["settled"] == 1).all(), "tol refines runs kept from settling"
        err = true_error(m, ref, names)
        assert np.mean(err <= tol) >= 0.99, (tol, np.sort(err)[-3:])
        assert err.max() <= 10 * tol
        # the estimate against the true error, where that is above rounding
        est = m["error_estimate"]
        big = err > 1e-12
        assert big.sum() >= 50
        ratio = est[big] / err[big]
        assert ratio.min() >= 0.1 and ratio.max() <= 10, (ratio.min(), ratio.max())
        # the steps: on the grid; in a start-up, the pilots' for most designs
        # (settled runs need steps fine enough to settle to settle_tol = 1e-9)
        n = t_end / m["dt"]
        np.testing.assert_allclose(n, np.round(n), rtol=0, atol=1e-6)
        if until == "t_end":
            assert np.mean(m["dt"] == m["dt"].max()) >= 0.5


def test_simulate_equals_simulate_batch_bit_for_bit():
    designs = random_designs(10, seed=21) + [isl.Params()]
    cols = _columns(designs)
    kw = dict(RUN, t_end=0.5, tol=1e-8)
    runs = [isl.simulate(p, isl.DcMotor(), **kw) for p in designs]
    order = np.random.default_rng(5).permutation(len(designs))
    for threads in (1, 2):
        for idx in (np.arange(len(designs)), order):
            shuffled = {f: c[idx] for f, c in cols.items()}
            m = isl.simulate_batch(isl.Params(), shuffled, isl.DcMotor(), threads=threads, **kw)
            for j, i in enumerate(idx):
                for name in isl.METRIC_NAMES:
                    a, b = m[name][j], runs[i].metrics[name]
                    assert np.float64(a).tobytes() == np.float64(b).tobytes(), (i, name, a, b)
    steps = {r.metrics["dt"] for r in runs}
    assert len(steps) >= 2, "some designs needed a step finer than the pilot's"
    for p, r in zip(designs, runs, strict=True):
        dt = r.metrics["dt"]
        # the series are those of the final run: its grid, and its numbers
        assert len(r.t) == round(0.5 / dt) + 1 and r.t[-1] == 0.5
        fixed = isl.simulate(p, isl.DcMotor(), 0.5, dt=dt, **RUN)
        np.testing.assert_array_equal(r.omega, fixed.omega)
        np.testing.assert_array_equal(r.events.t, fixed.events.t)
        for name in isl.METRIC_NAMES:
            if name != "error_estimate":
                assert r.metrics[name] == fixed.metrics[name] or (
                    math.isnan(r.metrics[name]) and math.isnan(fixed.metrics[name])
                ), name
        assert 0 < r.metrics["error_estimate"] <= 1e-8
        assert math.isnan(fixed.metrics["error_estimate"])


@pytest.mark.filterwarnings("ignore::islider_rs.NoRevolutionWarning")  # 0.2 s: the step only
def test_without_tol_dt_is_the_runs_and_there_is_no_estimate():
    r = isl.simulate(isl.Params(), isl.DcMotor(), 0.2, dt=2e-4)
    assert r.metrics["dt"] == 2e-4 and math.isnan(r.metrics["error_estimate"])
    m = isl.simulate_batch(isl.Params(), {"d": [0.15, 0.16]}, isl.DcMotor(), 0.2, dt=2e-4)
    assert (m["dt"] == 2e-4).all() and np.isnan(m["error_estimate"]).all()
    assert isl.RunOptions(t_end=1.0).tol is None


@pytest.mark.parametrize(
    "tol, rule",
    [(0.0, 2), (-1e-7, 2), (math.nan, 1), (math.inf, 1), (1e-13, 12), (0.05, 12)],
)
def test_bad_tol_values_name_tol_and_the_rule(tol, rule):
    for call in (
        lambda: isl.RunOptions(t_end=1.0, tol=tol),
        lambda: isl.simulate(isl.Params(), isl.DcMotor(), 0.2, tol=tol),
        lambda: isl.simulate_batch(isl.Params(), {"d": [0.16]}, isl.DcMotor(), 0.2, tol=tol),
    ):
        with pytest.raises(isl.DesignError, match="tol=") as info:
            call()
        assert info.value.param == "tol" and info.value.rule == rule
        assert isl.RULES[rule].name in ("not_positive", "not_finite", "bad_option")
    for bad in ("1e-7", True):
        with pytest.raises(TypeError, match="tol"):
            isl.RunOptions(t_end=1.0, tol=bad)


@pytest.mark.filterwarnings("ignore::islider_rs.NoRevolutionWarning")  # 0.2 s: the step only
def test_tol_and_dt_together_and_the_other_rules():
    p, dc = isl.Params(), isl.DcMotor()
    # a dt other than the default, with tol: refused (one of them, not both)
    for call in (
        lambda: isl.simulate(p, dc, 0.2, dt=2e-4, tol=1e-7),
        lambda: isl.RunOptions(t_end=0.2, dt=5e-5, tol=1e-7),
        lambda: isl.simulate(p, dc, options=isl.RunOptions(t_end=0.2, dt=5e-5), tol=1e-7),
    ):
        with pytest.raises(isl.DesignError, match="not both") as info:
            call()
        assert (info.value.param, info.value.rule) == ("tol", 12)
    # dt given as its default cannot be told from the default: accepted, and unused
    a = isl.simulate(p, dc, 0.2, dt=1e-4, tol=1e-7)
    b = isl.simulate(p, dc, 0.2, tol=1e-7)
    assert a.metrics["dt"] == b.metrics["dt"] != 1e-4
    np.testing.assert_array_equal(a.omega, b.omega)
    # tol needs located events, and with until="settled" settle_tol <= tol
    with pytest.raises(isl.DesignError, match="locate_events") as info:
        isl.RunOptions(t_end=0.2, tol=1e-7, locate_events=False)
    assert info.value.param == "tol"
    with pytest.raises(isl.DesignError, match="settle_tol") as info:
        isl.RunOptions(t_end=4.0, tol=1e-10, until="settled")
    assert info.value.param == "tol"
    isl.RunOptions(t_end=4.0, tol=1e-10, until="settled", settle_tol=1e-11)
    # a record needs one grid for every design
    with pytest.raises(isl.DesignError, match="record") as info:
        isl.simulate_batch(p, {"d": [0.16]}, dc, 0.2, tol=1e-7, record=["omega"])
    assert info.value.param == "record"
    # the servo's current limit and the conventional mechanism's friction: refused
    servo = isl.PmServo(speed_ref=40.0, kp=2.0, ki=20.0, iq_max=40.0)
    with pytest.raises(isl.DesignError, match="iq_max") as info:
        isl.simulate(p, servo, 0.2, tol=1e-7)
    assert (info.value.param, info.value.rule) == ("tol", 12)
    isl.simulate(p, isl.PmServo(speed_ref=40.0, kp=2.0, ki=20.0), 0.2, tol=1e-7)
    with pytest.raises(isl.DesignError, match="friction") as info:
        isl.simulate(p, dc, 0.2, tol=1e-7, mechanism="conventional")
    assert (info.value.param, info.value.rule) == ("mu", 17)
    m = isl.simulate_batch(
        p, {"mu": [0.1, 0.0]}, dc, 0.2, tol=1e-7, mechanism="conventional", invalid="nan"
    )
    # (in 0.2 s the second design's crank completes no revolution yet: its own status)
    no_rev = next(c for c, r in isl.RULES.items() if r.name == "no_revolution")
    assert list(m["status"]) == [17, no_rev] and np.isnan(m["dwell_right"][0])
    assert np.isnan(m["torque_peak_run"][0]) and m["torque_peak_run"][1] > 0
    with pytest.raises(isl.DesignError, match="design 0 is invalid") as info:
        isl.simulate_batch(p, {"mu": [0.1, 0.0]}, dc, 0.2, tol=1e-7, mechanism="conventional")
    assert (info.value.param, info.value.rule) == ("mu", 17)
    # simulate keeps every sample: a tol needing more steps than it may keep is refused
    with pytest.raises(isl.DesignError, match="time series") as info:
        isl.simulate(p, dc, 1e4, tol=1e-12)
    assert (info.value.param, info.value.rule) == ("tol", 17)
    # switching tol off again
    import dataclasses

    o = isl.RunOptions(t_end=0.2, tol=1e-7)
    assert dataclasses.replace(o, tol=None).tol is None and o.replace(tol=None).tol == 1e-7


def test_the_metric_classes_converge_as_they_say():
    # the classification tol relies on, measured on the paper's DC start-up:
    # the "events" metrics fall 16x per halving of dt (h⁴) and are ~1e-12
    # off at dt = 1e-4 s; the grid-sampled extremes are ~1e-6 off there and
    # fall erratically (O(h²) at best), so they cannot be in an h⁴ estimate
    p, kw = isl.Params(), dict(RUN, t_end=1.0)
    m = {dt: isl.simulate(p, isl.DcMotor(), dt=dt, **kw).metrics for dt in (2e-4, 1e-4, 2.5e-5)}
    ref = m[2.5e-5]
    assert {m.accuracy for m in isl.METRICS.values()} == {"events", "grid", "discrete", "exact"}

    def rel(dt, name):
        return abs(m[dt][name] - ref[name]) / abs(ref[name])

    checked = 0
    for name in COVERED:
        if rel(1e-4, name) > 1e-13:
            assert 12 < rel(2e-4, name) / rel(1e-4, name) < 20, name
            checked += 1
        assert rel(1e-4, name) < 1e-11, name
    assert checked >= 25
    for name in ("torque_peak", "x_min", "x_max", "omega_fluctuation"):
        assert isl.METRICS[name].accuracy == "grid"
        assert rel(1e-4, name) > 1e-7, name


def test_the_docs_class_table_is_the_cores():
    from islider_rs._vocab import ACCURACY

    text = (CSV.parents[1] / "docs" / "accuracy.md").read_text()
    rows = re.findall(r"^\| `(\w+)` \| ((?:`\w+`(?:, )?)+) \|", text, re.M)
    documented = {cls: set(re.findall(r"`(\w+)`", names)) for cls, names in rows}
    core: dict[str, set[str]] = {}
    for name, metric in isl.METRICS.items():
        if name.endswith("_avg"):
            assert metric.accuracy == isl.METRICS[name[: -len("_avg")]].accuracy, name
        else:
            core.setdefault(metric.accuracy, set()).add(name)
    assert documented == core
    assert set(ACCURACY) == set(core) and all(ACCURACY.values())


@pytest.mark.filterwarnings("ignore::islider_rs.NotSettledWarning")
def test_sweep_passes_tol_through():
    grid = {"d": [0.15, 0.16], "k": [50.0, 150.0]}
    ds = isl.sweep(grid, t_end=0.3, tol=1e-7, progress=False, **RUN)
    assert ds.attrs["tol"] == 1e-7
    m = isl.simulate_batch(
        isl.Params(),
        {"d": np.repeat(grid["d"], 2), "k": np.tile(grid["k"], 2)},
        isl.DcMotor(),
        0.3,
        tol=1e-7,
        **RUN,
    )
    for name in ("dt", "error_estimate", "dwell_right"):
        np.testing.assert_array_equal(ds[name].values.ravel(), m[name])
    assert "tol" not in isl.sweep(grid, t_end=0.3, progress=False).attrs


def test_ctrl_c_interrupts_a_tol_batch(sigint_raises):
    # as tests/test_batch.py: SIGINT once the batch runs, which must stop
    # within 1.5 s of it
    d = np.full(40_000, 0.16)
    sent = {}

    def interrupt_when_running():
        cpu0 = time.process_time()
        deadline = time.monotonic() + 60.0
        while time.process_time() - cpu0 < 0.3 and time.monotonic() < deadline:
            time.sleep(0.01)
        sent["t"] = time.perf_counter()
        os.kill(os.getpid(), signal.SIGINT)

    watcher = threading.Thread(target=interrupt_when_running)
    watcher.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            isl.simulate_batch(isl.Params(), {"d": d}, isl.DcMotor(), 1.0, tol=1e-9, threads=2)
        returned = time.perf_counter()
    finally:
        watcher.join()
    assert returned - sent["t"] < 1.5
