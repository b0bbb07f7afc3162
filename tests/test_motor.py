"""Motor sizing: the load inertia against reduced_dynamics, the utilisations
against the metrics they divide, the limits' checks, the whole-run peaks
against the time series, and the sizing chart."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import islider_rs as isl

P = isl.Params()
LIM = isl.MotorLimits(
    torque_cont=15.0,
    torque_peak=45.0,
    current_cont=45.0,
    current_peak=80.0,
    speed_max=100.0,
    inertia_ratio_max=10.0,
    envelope=((0.0, 45.0), (60.0, 45.0), (110.0, 15.0)),
)


@pytest.fixture(scope="module")
def run():
    return isl.simulate(P, isl.DcMotor(), 4.0, until="settled")


@pytest.mark.parametrize("gr", [1.0, 2.5])
def test_load_inertia_is_the_reduced_mass_without_the_rotor(gr):
    p = P.replace(gr=gr)
    drive = isl.DcMotor()
    theta = np.linspace(-1.0, 7.5, 3001)
    j = isl.load_inertia(p, theta, drive)
    m = isl.reduced_dynamics(p, theta, jm=drive.jm)["m"]
    np.testing.assert_allclose(j, m / gr**2 - drive.jm, rtol=1e-13, atol=1e-16)


def _j_load_grid(p, jm):
    """J_load(θ) = M̂(θ) − jm (gr = 1) on a dense grid of each stage."""
    t = isl.critical_angles(p)
    bounds = [t[3] - 2 * np.pi, t[0], t[1], t[2], t[3]]
    grid = []
    for (a, b), stage in zip(zip(bounds[:-1], bounds[1:], strict=True), (1, 3, 2, 3), strict=True):
        th = np.linspace(a, b, 20001)
        grid.append(isl.reduced_dynamics(p, th, jm=jm, stage=stage)["m"] - jm)
    return np.concatenate(grid)


def test_load_inertia_range_against_a_dense_grid(run):
    """j_load_min/max bound a dense grid from reduced_dynamics (both sides of
    every stage change included) and are within 1e-9 of its extremes."""
    drive = isl.DcMotor()
    grid = _j_load_grid(P, drive.jm)
    m = run.metrics
    assert m["j_load_min"] <= grid.min() * (1 + 1e-12)
    assert m["j_load_max"] >= grid.max() * (1 - 1e-12)
    assert m["j_load_min"] == pytest.approx(grid.min(), rel=1e-9)
    assert m["j_load_max"] == pytest.approx(grid.max(), rel=1e-9)
    assert m["inertia_ratio"] == pytest.approx(m["j_load_max"] / drive.jm, rel=1e-15)


@pytest.mark.filterwarnings("ignore::islider_rs.NoRevolutionWarning")  # 0.2 s: run metrics only
@pytest.mark.parametrize("drive", [isl.DcMotor(jm=0.0), isl.ConstantSpeed(4.0)])
def test_without_a_rotor_the_inertia_ratio_is_nan_and_the_load_inertia_is_given(drive):
    """jm = 0 (and constant speed, which has no rotor): inertia_ratio =
    j_load_max / jm has no value, NaN (docs/metrics.md), and so has its
    utilisation, which check_motor does not count as met; j_load_max does not
    need the rotor and is the dense grid's largest M̂(θ) at jm = 0."""
    m = isl.simulate(P, drive, 0.2).metrics
    assert np.isnan(m["inertia_ratio"])
    assert m["j_load_max"] == pytest.approx(_j_load_grid(P, 0.0).max(), rel=1e-9)
    got = isl.check_motor(m, isl.MotorLimits(inertia_ratio_max=10.0))
    assert np.isnan(got["utilisation_inertia_ratio_max"]) and got["ok"] is False


def test_whole_run_peaks_are_the_series_peaks(run):
    """torque_peak_run / current_peak_run and their times: the largest |τa|,
    |i| over the run (the grid samples; stage-change sides are no larger
    here), start-up included — larger than the settled revolution's."""
    m = run.metrics
    k = int(np.argmax(np.abs(run.torque)))
    assert m["torque_peak_run"] >= abs(run.torque[k])
    assert m["torque_peak_run"] == pytest.approx(abs(run.torque[k]), rel=1e-9)
    assert m["t_torque_peak_run"] == pytest.approx(run.t[k], abs=1e-12)
    k = int(np.argmax(np.abs(run.current)))
    assert m["current_peak_run"] == pytest.approx(abs(run.current[k]), rel=1e-9)
    assert m["t_current_peak_run"] == pytest.approx(run.t[k], abs=1e-12)
    assert m["torque_peak_run"] > 2 * m["torque_peak"]  # start-up sizes the peak


def test_utilisations_are_the_metrics_over_the_limits(run):
    m = run.metrics
    got = isl.check_motor(run, LIM)
    assert got["utilisation_torque_cont"] == pytest.approx(m["torque_rms"] / 15.0, rel=1e-15)
    assert got["utilisation_torque_peak"] == pytest.approx(m["torque_peak_run"] / 45.0, rel=1e-15)
    assert got["utilisation_current_cont"] == pytest.approx(m["current_rms"] / 45.0, rel=1e-15)
    assert got["utilisation_current_peak"] == pytest.approx(m["current_peak_run"] / 80.0, rel=1e-15)
    assert got["utilisation_speed_max"] == pytest.approx(m["speed_peak"] / 100.0, rel=1e-15)
    assert got["utilisation_inertia_ratio_max"] == pytest.approx(m["inertia_ratio"] / 10.0)
    # the envelope over every sample of the run, computed here with numpy
    es, et = np.array(LIM.envelope).T
    cap = np.interp(np.abs(run.omega), es, et, right=0.0)
    want = np.max(np.abs(run.torque) / cap)
    assert got["utilisation_envelope"] == pytest.approx(want, rel=1e-12)
    assert got["ok"] == all(v <= 1.0 for k, v in got.items() if k != "ok")


def test_utilisations_carry_the_gear_ratio_and_work_on_a_batch():
    p = P.replace(gr=2.0)
    drive = isl.DcMotor()
    d = np.array([0.15, 0.16, 0.17])
    m = isl.simulate_batch(p, {"d": d}, drive, 12.0, until="settled")
    lim = isl.MotorLimits(torque_cont=5.0, speed_max=150.0, envelope=[(0, 30), (200, 30)])
    got = isl.check_motor(m, lim, gr=2.0)
    np.testing.assert_allclose(
        got["utilisation_torque_cont"], m["torque_rms"] / 2.0 / 5.0, rtol=1e-15
    )
    np.testing.assert_allclose(
        got["utilisation_speed_max"], m["speed_peak"] * 2.0 / 150.0, rtol=1e-15
    )
    np.testing.assert_allclose(got["utilisation_envelope"], m["torque_peak_run"] / 2.0 / 30.0)
    assert got["ok"].dtype == bool and got["ok"].shape == (3,)
    one = isl.check_motor(isl.simulate(p.replace(d=0.16), drive, 12.0, until="settled"), lim)
    assert one["utilisation_torque_cont"] == got["utilisation_torque_cont"][1]  # gr from the Result


def test_limits_are_checked_by_the_core():
    with pytest.raises(isl.DesignError, match="torque_cont") as e:
        isl.MotorLimits(torque_cont=0.0)
    assert e.value.param == "torque_cont"
    with pytest.raises(isl.DesignError, match="speeds must increase"):
        isl.MotorLimits(envelope=[(10.0, 1.0), (5.0, 1.0)])
    with pytest.raises(TypeError):
        isl.MotorLimits(current_peak="80")
    with pytest.raises(TypeError, match="MotorLimits"):
        isl.check_motor({"torque_rms": 1.0}, {"torque_cont": 1.0})


def test_motor_limits_fields_are_the_core_table():
    fields = [f.name for f in dataclasses.fields(isl.MotorLimits)]
    assert fields == [*isl.MOTOR_LIMITS, "envelope"]
    for lim in isl.MOTOR_LIMITS.values():
        assert lim.metric in isl.METRICS


def test_motor_sizing_chart(run, tmp_path):
    from islider_rs import charts

    paths = charts.motor_sizing(run, LIM, out=tmp_path / "motor")
    assert [p[-4:] for p in paths] == [".png", ".svg"]
    svg = (tmp_path / "motor.svg").read_text()
    used = isl.check_motor(run, LIM)["utilisation_envelope"]
    assert f"peak envelope (uses {100 * used:.0f} % of it" in svg
    assert "settled revolution" in svg
