"""simulate_batch: bit-identical to simulate, independent of thread count
and position, invalid designs, bad input, Ctrl-C."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import islider_rs as isl

SWEPT = isl.FIELDS  # every field swept at once


NO_REVOLUTION = next(c for c, r in isl.RULES.items() if r.name == "no_revolution")


def _columns(designs):
    return {f: np.array([getattr(p, f) for p in designs]) for f in SWEPT}


@pytest.mark.parametrize(
    "drive",
    [
        isl.DcMotor(),
        isl.ConstantSpeed(30.0),
        isl.PmServo(speed_ref=40.0, kp=2.0, ki=20.0, iq_max=40.0),
    ],
)
@pytest.mark.filterwarnings("ignore::islider_rs.NoRevolutionWarning")  # said by status
def test_batch_bit_identical_to_simulate(designs, drive):  # fmt: skip
    base = isl.Params()
    sub = designs[:12]
    cols = _columns(sub)
    kw = dict(t_end=0.4, dt=2e-4, cylinder="spring", impact="plastic")
    m = isl.simulate_batch(base, cols, drive, threads=2, **kw)
    # 0, or no_revolution for a design whose crank has not turned a revolution yet
    assert set(m["status"]) <= {0, NO_REVOLUTION}
    for i, p in enumerate(sub):
        r = isl.simulate(base.replace(**{f: getattr(p, f) for f in SWEPT}), drive, **kw)
        assert m["status"][i] == r.status == (0 if r.metrics["revolutions"] >= 1 else 21)
        for k, v in r.metrics.items():
            np.testing.assert_array_equal(m[k][i], v, err_msg=k)
    # reversed order, other thread counts: the same bits
    rev = {f: c[::-1].copy() for f, c in cols.items()}
    m1 = isl.simulate_batch(base, rev, drive, threads=1, **kw)
    for k in isl.METRIC_NAMES:
        np.testing.assert_array_equal(m1[k][::-1], m[k], err_msg=k)


def test_threads_none_and_broadcast():
    base = isl.Params()
    d = np.linspace(0.15, 0.17, 5)
    a = isl.simulate_batch(base, {"d": d, "k": [80.0]}, isl.DcMotor(), 0.3, threads=None)
    b = isl.simulate_batch(base, {"d": d, "k": np.full(5, 80.0)}, isl.DcMotor(), 0.3, threads=1)
    for k in isl.METRIC_NAMES:
        np.testing.assert_array_equal(a[k], b[k])
    assert a["dwell_right"].shape == (5,)


def test_invalid_designs():
    base = isl.Params()
    d = np.array([0.16, 0.3, 0.15, 0.01])
    with pytest.raises(ValueError, match=r"design 1 is invalid \(2 of 4 are\): d=0.3"):
        isl.simulate_batch(base, {"d": d}, isl.DcMotor(), 0.2)
    m = isl.simulate_batch(base, {"d": d}, isl.DcMotor(), 0.45, invalid="nan")
    assert list(m["status"]) == [0, 4, 0, 5]  # right stop never reached, never left
    assert np.isnan(m["period"][[1, 3]]).all() and np.isfinite(m["x_min"][[0, 2]]).all()


def test_bad_batch_input():
    base, dr = isl.Params(), isl.DcMotor()
    with pytest.raises(ValueError, match="unknown parameter 'dd'"):
        isl.simulate_batch(base, {"dd": [0.1]}, dr, 0.1)
    with pytest.raises(ValueError, match="does not broadcast"):
        isl.simulate_batch(base, {"d": [0.15, 0.16], "e": [0.07, 0.06, 0.05]}, dr, 0.1)
    with pytest.raises(TypeError, match="designs"):
        isl.simulate_batch(base, [("d", [0.1])], dr, 0.1)
    with pytest.raises(TypeError, match=r"designs\['d'\]"):
        isl.simulate_batch(base, {"d": ["a"]}, dr, 0.1)
    with pytest.raises(ValueError, match="threads"):
        isl.simulate_batch(base, {"d": [0.16]}, dr, 0.1, threads=0)
    with pytest.raises(ValueError, match="invalid"):
        isl.simulate_batch(base, {"d": [0.16]}, dr, 0.1, invalid="skip")
    # an empty column: an empty batch (tests/test_docs_calls.py)


def test_ctrl_c_interrupts_a_long_batch(sigint_raises):
    # 40,000 designs take ~8 s on 2 cores (far longer on one): the SIGINT is
    # sent only once the batch is known to be running — the process has
    # burnt 0.3 s of CPU since the call began (the caller's thread is
    # parked in the core) — and the batch must stop within 1.5 s of it.
    base = isl.Params()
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
            isl.simulate_batch(base, {"d": d}, isl.DcMotor(), 1.0, threads=2)
        returned = time.perf_counter()
    finally:
        watcher.join()
    assert returned - sent["t"] < 1.5


def test_record_equals_simulate_series():
    base = isl.Params()
    d = np.array([0.15, 0.16, 0.3, 0.17])
    chans = ["theta", "omega", "alpha", "stage", "x", "xd_ddot", "xd_dddot", "torque", "current",
             "phi"]  # fmt: skip
    m = isl.simulate_batch(base, {"d": d}, isl.DcMotor(), 0.3, dt=2e-4, record=chans,
                           record_every=7, invalid="nan", cylinder="spring")  # fmt: skip
    t = m["record_t"]
    assert t[0] == 0.0 and t[-1] == 0.3 and len(t) == m["record"]["omega"].shape[1]
    for i in (0, 1, 3):
        r = isl.simulate(base.replace(d=d[i]), isl.DcMotor(), 0.3, dt=2e-4, cylinder="spring")
        idx = np.searchsorted(r.t, t)
        np.testing.assert_array_equal(r.t[idx], t)
        for ch in chans:
            np.testing.assert_array_equal(m["record"][ch][i], getattr(r, ch)[idx], err_msg=ch)
    assert np.isnan(m["record"]["omega"][2]).all()
    with pytest.raises(ValueError, match="unknown channel 'omgea'"):
        isl.simulate_batch(base, {"d": d[:1]}, isl.DcMotor(), 0.1, record=["omgea"])
    with pytest.raises(ValueError, match="record_every"):
        isl.simulate_batch(base, {"d": d[:1]}, isl.DcMotor(), 0.1, record=["x"], record_every=0)
