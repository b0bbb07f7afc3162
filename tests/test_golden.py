"""Every metric, series, event, kinematic value and dwell-map entry equals,
bit for bit, what the code gave before the restructure (tests/data, written
by tests/data/make_golden.py at commit e817d99)."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import islider_rs as isl

GOLDEN = np.load(pathlib.Path(__file__).parent / "data" / "golden_metrics.npz")
DRIVES = {
    "constant_speed": isl.ConstantSpeed(omega=25.0),
    "dc": isl.DcMotor(),
    "pm_iq": isl.PmServo(iq=30.0),
    "pm_pi": isl.PmServo(speed_ref=40.0, kp=2.0, ki=20.0, iq_max=40.0),
}
CASES = sorted({k.rsplit(".", 1)[0] for k in GOLDEN.files if k.count("/") == 3})
COLS = {k.split(".", 1)[1]: GOLDEN[k] for k in GOLDEN.files if k.startswith("design.")}
DESIGNS = [isl.Params(**{f: float(c[i]) for f, c in COLS.items()}) for i in range(len(COLS["d"]))]


def test_cases_cover_every_option():
    assert len(CASES) == 4 * 3 * 3


@pytest.mark.parametrize("case", CASES)
def test_batch_metrics_unchanged(case):
    dname, cyl, imp, mech = case.split("/")
    m = isl.simulate_batch(
        isl.Params(), COLS, DRIVES[dname], 0.5, dt=2e-4, cylinder=cyl, impact=imp,
        mechanism=mech, threads=2,
    )  # fmt: skip
    names = [k.rsplit(".", 1)[1] for k in GOLDEN.files if k.startswith(case + ".")]
    assert len(names) == 27
    for name in names:
        np.testing.assert_array_equal(m[name], GOLDEN[f"{case}.{name}"], err_msg=name)


@pytest.mark.parametrize(
    "rname, kw",
    [
        ("dc_start", dict(drive=isl.DcMotor(), t_end=0.6, cylinder="spring")),
        ("pm_theta0", dict(drive=isl.PmServo(iq=25.0), t_end=0.4, theta0=1.0, omega0=5.0)),
        ("cs_stepped", dict(drive=isl.ConstantSpeed(10.0), t_end=0.7, locate_events=False)),
    ],
)
def test_series_and_events_unchanged(rname, kw):
    r = isl.simulate(DESIGNS[3], **kw)
    chans = [k.split(".")[2] for k in GOLDEN.files if k.startswith(f"series.{rname}.")]
    assert len(chans) == 16
    for ch in chans:
        np.testing.assert_array_equal(getattr(r, ch), GOLDEN[f"series.{rname}.{ch}"], err_msg=ch)
    ev = r.events.to_dict()
    for k in [k.split(".")[2] for k in GOLDEN.files if k.startswith(f"events.{rname}.")]:
        np.testing.assert_array_equal(ev[k], GOLDEN[f"events.{rname}.{k}"], err_msg=k)
    assert r.closure == GOLDEN[f"closure.{rname}"]


def test_kinematics_and_dwell_map_unchanged():
    theta = np.linspace(-1.0, 7.5, 2001)
    for i in (0, 1, 2):
        for mech in ("intermittent", "conventional"):
            kin = isl.kinematics(DESIGNS[i], theta, mechanism=mech)
            for k in [k.split(".")[3] for k in GOLDEN.files if k.startswith(f"kin.{i}.{mech}.")]:
                np.testing.assert_array_equal(kin[k], GOLDEN[f"kin.{i}.{mech}.{k}"], err_msg=k)
    dm = isl.dwell_map(
        isl.Params(), {"d": np.linspace(0.1, 0.2, 301), "e": np.linspace(0.03, 0.12, 301)}
    )
    for k in ("right", "left", "status"):
        np.testing.assert_array_equal(dm[k], GOLDEN[f"dwell_map.{k}"], err_msg=k)
