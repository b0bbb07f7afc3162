"""Settled (periodic) motion, until="settled": the metrics of the periodic
orbit, against long transient runs; the status of a run that cannot settle;
independence of the time limit; the settling time by its definition."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import islider_rs as isl

P = isl.Params()

# each drive with a steady state, and a time limit it settles well within
DRIVES = {
    "dc": isl.DcMotor(),
    "pm_current": isl.PmServo(iq=20.0),
    "pm_speed_loop": isl.PmServo(speed_ref=60.0, kp=2.0, ki=20.0, iq_max=60.0),
    "constant_speed": isl.ConstantSpeed(omega=60.0),
}

# metrics sampled at grid nodes (extremes) or integrating a kinked
# integrand: their value depends on where the grid falls in the revolution,
# by O((ω dt)²), settled or not (docs/metrics.md)
SAMPLED = {
    "omega_fluctuation",
    "torque_peak",
    "current_peak",
    "accel_peak",
    "x_min",
    "x_max",
    "speed_peak",
    "regen_energy",
}
# run-level figures that are not of the periodic orbit
RUN_ONLY = {
    "revolutions",
    "settled",
    "t_speed_2pct",
    "torque_peak_run",
    "t_torque_peak_run",
    "current_peak_run",
    "t_current_peak_run",
}
PER_REV = [k for k in isl.METRIC_NAMES if not k.endswith("_avg") and k not in RUN_ONLY]


def _one(drive, **run):
    m = isl.simulate_batch(P, {"d": [P.d]}, drive, **run)
    return {k: float(v[0]) for k, v in m.items() if k != "status"}


def _rel(a: float, b: float) -> float:
    if math.isnan(a) and math.isnan(b):
        return 0.0
    return abs(a - b) / max(abs(b), 1e-300)


@pytest.mark.parametrize("name", list(DRIVES))
def test_settled_metrics_equal_a_long_transient_run(name):
    """The settled revolution is the periodic orbit: every event-exact and
    integrated metric agrees with the last revolution of an 8 s run to 1e-8
    at the default step."""
    drive = DRIVES[name]
    s = _one(drive, t_end=8.0, until="settled")
    long = _one(drive, t_end=8.0)
    assert s["settled"] == 1.0 and long["settled"] == 1.0
    assert s["revolutions"] < long["revolutions"]
    for k in PER_REV:
        if k in SAMPLED:
            continue
        assert _rel(s[k], long[k]) <= 1e-8, (k, s[k], long[k])


@pytest.mark.parametrize("name", ["dc", "pm_speed_loop"])
def test_sampled_metrics_converge_to_the_orbit_with_the_step(name):
    """The grid-sampled extremes differ from run to run by the grid phase
    only: at dt = 2.5e-6 they too agree with the long run to 1e-8."""
    drive = DRIVES[name]
    s = _one(drive, t_end=5.0, dt=2.5e-6, until="settled")
    long = _one(drive, t_end=5.0, dt=2.5e-6)
    for k in PER_REV:
        assert _rel(s[k], long[k]) <= 1e-8, (k, s[k], long[k])


def test_settled_metrics_do_not_depend_on_the_time_limit():
    """Two limits that both settle give the same metrics (bit for bit: the
    run stops at the same revolution)."""
    for drive in DRIVES.values():
        a = _one(drive, t_end=4.0, until="settled")
        b = _one(drive, t_end=9.0, until="settled")
        for k in isl.METRIC_NAMES:
            assert _rel(a[k], b[k]) <= 1e-9, k


def test_a_drive_without_steady_state_is_flagged_not_raised():
    """A PM servo at constant current without damping accelerates for ever:
    settled is 0, simulate warns, a batch flags the design (status 0)."""
    drive = isl.PmServo(iq=20.0, bm=0.0)
    with pytest.warns(isl.NotSettledWarning, match="not settled"):
        r = isl.simulate(P, drive, 2.0, until="settled")
    assert not r.settled and r.metrics["settled"] == 0.0
    assert r.t[-1] == pytest.approx(2.0)  # ran to the limit
    with pytest.warns(isl.NotSettledWarning, match="2 of 2 designs"):
        m = isl.simulate_batch(P, {"d": [0.15, 0.16]}, drive, 2.0, until="settled")
    assert list(m["status"]) == [0, 0]
    assert list(m["settled"]) == [0.0, 0.0]
    assert np.isfinite(m["dwell_right"]).all()  # the last revolution's metrics


def test_settled_batch_is_bit_identical_to_simulate():
    """until="settled" in a batch: each design stops at its own revolution
    and gives the bits simulate() gives, at any position and thread count."""
    d = np.linspace(0.15, 0.17, 7)
    e = np.linspace(0.06, 0.08, 7)
    for threads in (1, 2):
        m = isl.simulate_batch(
            P, {"d": d, "e": e[::-1]}, DRIVES["dc"], 4.0, until="settled", threads=threads
        )
        for i in (0, 3, 6):
            r = isl.simulate(P.replace(d=d[i], e=e[::-1][i]), DRIVES["dc"], 4.0, until="settled")
            for k in isl.METRIC_NAMES:
                a, b = m[k][i], r.metrics[k]
                assert (a == b) or (math.isnan(a) and math.isnan(b)), (k, a, b)


def test_settling_time_by_its_definition():
    """t_speed_2pct is the middle of the first revolution from which every
    one-revolution mean speed stays within ±2 % of the last one: rebuilt
    here from the revolution starts in r.events."""
    r = isl.simulate(P, DRIVES["dc"], 4.0, until="settled")
    starts = r.events.t[r.events.revolution_start]
    means = 2 * np.pi / np.diff(starts)
    mids = starts[:-1] + 0.5 * np.diff(starts)
    assert means[-1] == pytest.approx(r.metrics["omega_mean"], rel=1e-12)
    outside = np.nonzero(np.abs(means - means[-1]) > 0.02 * abs(means[-1]))[0]
    first = outside[-1] + 1 if outside.size else 0
    assert r.metrics["t_speed_2pct"] == pytest.approx(mids[first], rel=1e-12)
    assert len(means) == r.metrics["revolutions"]
    # the paper's start-up (VT = 60 V) settles in about half a second
    assert 0.3 < r.metrics["t_speed_2pct"] < 0.8


def test_transient_sweep_says_designs_were_still_settling():
    with pytest.warns(isl.NotSettledWarning, match="still settling at t_end=0.5 s"):
        ds = isl.sweep({"d": [0.15, 0.16]}, drive=DRIVES["dc"], t_end=0.5, progress=False)
    assert (ds["settled"] == 0).all()
    with warnings.catch_warnings():
        warnings.simplefilter("error", isl.NotSettledWarning)
        ds = isl.sweep(
            {"d": [0.15, 0.16]}, drive=DRIVES["dc"], t_end=4.0, until="settled", progress=False
        )
    assert (ds["settled"] == 1).all()


@pytest.mark.parametrize("bad", [0.0, -1e-9, 1.0, math.nan])
def test_settle_tol_is_checked(bad):
    with pytest.raises(isl.DesignError, match="settle_tol") as exc:
        isl.simulate(P, DRIVES["dc"], 1.0, until="settled", settle_tol=bad)
    assert exc.value.param == "settle_tol"
    with pytest.raises(isl.UnknownNameError, match="did you mean 'settled'"):
        isl.simulate(P, DRIVES["dc"], 1.0, until="setled")
