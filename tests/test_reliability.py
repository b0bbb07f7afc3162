"""Regression tests of issue 13, one per case found by the hostile-user run
(docs/reliability.md): no wrong answer without an error, errors of the
documented types that name their parameter, bounded threads, stores and
outputs that name their file. The expected numbers are independent of the
batch path: simulate() of the same design, or a closed form."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

import islider_rs as isl

P = isl.Params()
D = isl.DcMotor()


def rule(name: str) -> int:
    return next(code for code, r in isl.RULES.items() if r.name == name)


# 1. a batch with record=[] computed nothing and reported status 0
def test_a_batch_recording_no_channel_computes_every_design():
    want = isl.simulate(P, D, 1.0).metrics
    out = isl.simulate_batch(P, {"k": [100.0]}, D, 1.0, record=[])
    assert out["status"].tolist() == [0]
    assert out["omega_mean"][0] == want["omega_mean"]
    assert out["revolutions"][0] == want["revolutions"] == 8
    assert 65 < out["omega_mean"][0] < 67  # the paper's design: 65.8 rad/s
    assert out["record"] == {}
    bad = isl.simulate_batch(P, {"d": [math.nan]}, D, 1.0, record=[], invalid="nan")
    assert bad["status"].tolist() == [rule("not_finite")]


# 2. steps the integrator cannot survive, and magnitudes beyond f64's reach
@pytest.mark.parametrize(
    "call, param",
    [
        (lambda: isl.simulate(P, D, 0.5, dt=0.7), "dt"),
        (lambda: isl.simulate(P, D, 5.0, dt=1.0, mechanism="conventional"), "dt"),
        (lambda: isl.simulate(P, D, 1.0, dt=0.05), "dt"),
        (lambda: isl.simulate(P, isl.DcMotor(ra=1e6), 0.1), "dt"),
        (lambda: isl.simulate(P, isl.ConstantSpeed(omega=1e12), 0.2), "dt"),
        (lambda: isl.Params(m2=1e300), "m2"),
        (lambda: isl.simulate(P, D, 0.2, theta0=1e300), "theta0"),
        (lambda: isl.simulate(P, D, 1.0, theta0=2 * math.pi * 1e15), "theta0"),
        (lambda: isl.ConstantSpeed(kt=5e-324), "kt"),
    ],
)
def test_a_run_that_cannot_be_trusted_raises_naming_its_cause(call, param):
    with pytest.raises(isl.DesignError) as info:
        call()
    assert info.value.param == param, str(info.value)
    assert len(str(info.value)) < 300


@pytest.mark.filterwarnings("ignore::islider_rs.NoRevolutionWarning")  # 50 ms: the step only
def test_the_step_limit_is_the_drives_top_speed():
    # the paper's DC motor: no-load crank speed vt / (kb + ra bm / kt) = 60 / 0.8113 rad/s
    w = D.vt / (D.kb + D.ra * D.bm / D.kt)
    limit = 0.5 / w
    isl.simulate(P, D, 0.05, dt=limit * 0.999)  # just inside: runs
    with pytest.raises(isl.DesignError, match="step") as info:
        isl.simulate(P, D, 0.05, dt=limit * 1.001)
    assert info.value.rule == rule("step_too_long")


def test_a_batch_gives_each_untrustworthy_design_its_status():
    out = isl.simulate_batch(P, {"l1": [0.065, 1e300], "d": [0.16, 0.16]}, D, 0.5, invalid="nan")
    assert out["status"].tolist() == [0, rule("out_of_range")]
    # a step too long for every design is refused as a call
    with pytest.raises(isl.DesignError, match="dt"):
        isl.simulate_batch(P, {"k": [100.0, 100.0]}, D, 1.0, dt=0.05)
    with pytest.raises(isl.DesignError, match="dt"):
        isl.simulate_batch(P, {"k": [100.0, 100.0]}, D, 0.5, dt=0.7)


def test_the_cli_refuses_a_step_longer_than_the_run():
    out = subprocess.run(
        [sys.executable, "-m", "islider_rs.cli", "simulate", "--t-end", "0.5", "--dt", "0.7"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 2
    assert out.stderr.startswith("islider: error:") and "dt" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


# 8. exceptions of the documented types only
@pytest.mark.parametrize(
    "call, exc, param",
    [
        (lambda: isl.Params(l1=10**400), isl.DesignError, "l1"),
        (lambda: isl.DcMotor(vt=10**400), isl.DesignError, "vt"),
        (lambda: isl.simulate(P, D, 10**400), isl.DesignError, "t_end"),
        (lambda: isl.simulate(P, D, 0.1, omega0=10**400), isl.DesignError, "omega0"),
        (lambda: isl.Params(l1=np.True_), TypeError, "l1"),
        (lambda: isl.Params(l1=True), TypeError, "l1"),
        (lambda: isl.PmServo(iq=1, kp="x"), TypeError, "kp"),
        (lambda: isl.PmServo(iq=1, kp=2.0), isl.DesignError, "kp"),
    ],
)
def test_bad_values_raise_documented_exceptions(call, exc, param):
    with pytest.raises(exc) as info:
        call()
    assert type(info.value) is not OverflowError
    assert param in str(info.value)


def test_an_unknown_kernel_is_refused_at_import():
    out = subprocess.run(
        [sys.executable, "-c", "import islider_rs"],
        capture_output=True,
        text=True,
        timeout=60,
        env={**__import__("os").environ, "ISLIDER_KERNEL": "bogus"},
    )
    assert out.returncode != 0
    assert "ISLIDER_KERNEL" in out.stderr and "bogus" in out.stderr


# 9. short messages
def test_messages_print_floats_short():
    with pytest.raises(isl.DesignError) as info:
        isl.simulate(P, D, 0.2, dt=5e-324)
    assert "5e-324" in str(info.value) and len(str(info.value)) < 200


def test_a_sweep_store_named_like_netcdf_is_refused(tmp_path):
    with pytest.raises(ValueError, match="NetCDF"):
        isl.sweep({"k": [100.0]}, store=str(tmp_path / "x.nc"), t_end=0.01, progress=False)
    assert not (tmp_path / "x.nc").exists()


def test_an_existing_non_netcdf_output_is_named(tmp_path):
    from islider_rs.sweeps import run_config

    cfg = tmp_path / "c.toml"
    cfg.write_text("[grid]\nk = [100.0]\n[options]\nt_end = 0.01\n")
    bad = tmp_path / "out.nc"
    bad.write_text("not netcdf")
    with pytest.raises(ValueError, match=str(bad)):
        run_config(cfg, bad, progress=False)


def test_a_config_error_on_a_default_names_no_wrong_table(tmp_path):
    from islider_rs.sweeps import run_config

    cfg = tmp_path / "c.toml"
    # the default dt is too long for this armature's time constant la/ra:
    # the error is not blamed on "[grid] dt" (no table sets dt)
    cfg.write_text('[grid]\nk = [100.0]\n[drive]\nkind = "dc"\nla = 1e-6\n')
    with pytest.raises(ValueError) as info:
        run_config(cfg, tmp_path / "o.zarr", progress=False)
    assert "[grid]" not in str(info.value) and "dt" in str(info.value)


# 10. the CLI checks the design count before allocating, and chart outputs
def test_a_huge_grid_is_refused_before_allocating(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[grid]\nk = { start = 1.0, stop = 2.0, num = 100000000000 }\n")
    out = subprocess.run(
        [sys.executable, "-m", "islider_rs.cli", "sweep", str(cfg)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 2
    assert out.stderr.startswith("islider: error:") and "num" in out.stderr
    assert "Traceback" not in out.stderr


def test_chart_outputs_into_a_directory_and_refuses_other_suffixes(tmp_path):
    from islider_rs.charts.figure import output_stem

    assert output_stem(tmp_path, "s_dwell_right_d") == tmp_path / "s_dwell_right_d"
    assert output_stem(tmp_path / "c.png", "x") == tmp_path / "c"
    with pytest.raises(ValueError, match="png"):
        output_stem(tmp_path / "c.xyz", "x")


# 11. invalid rows: every metric NaN, revolutions included
def test_invalid_rows_have_no_metrics_at_all():
    out = isl.simulate_batch(P, {"d": [0.16, 1.0]}, D, 0.5, invalid="nan")
    assert out["status"][0] == 0 and out["status"][1] > 0
    assert out["revolutions"][0] == isl.simulate(P, D, 0.5).metrics["revolutions"]
    assert all(math.isnan(out[m][1]) for m in isl.METRIC_NAMES)


# 6. threads bounded, no OverflowError, pools reused
@pytest.mark.parametrize("threads", [0, -1, 10**6, 2**64, 10**400])
def test_thread_counts_out_of_range_are_refused(threads):
    with pytest.raises(isl.DesignError, match="threads"):
        isl.simulate_batch(P, {"k": [100.0, 110.0]}, D, 0.001, threads=threads)


def test_thread_pools_are_reused():
    # a second round over every thread count starts no thread that outlives
    # its call: every thread alive after it was alive after the first round
    # (threads of earlier tests may end meanwhile; that is not counted)
    import threading

    cols = {"k": [100.0, 110.0]}
    for t in range(1, isl.MAX_THREADS + 1):
        isl.simulate_batch(P, cols, D, 0.001, threads=t)
    first = {t.ident for t in threading.enumerate()}, _os_threads()
    for t in range(1, isl.MAX_THREADS + 1):
        isl.simulate_batch(P, cols, D, 0.001, threads=t)
    second = {t.ident for t in threading.enumerate()}, _os_threads()
    assert second[0] <= first[0]
    assert second[1] <= first[1]
    assert len(first[1]) <= 64 + isl.MAX_THREADS * (isl.MAX_THREADS + 1) // 2


def _os_threads() -> set[int]:
    """The process's OS thread ids (empty where /proc is not there)."""
    try:
        return {int(tid) for tid in os.listdir("/proc/self/task")}
    except OSError:
        return set()
