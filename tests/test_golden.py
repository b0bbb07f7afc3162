"""Every metric, series, event, kinematic value and dwell-map entry equals
what the code gave before the restructure (tests/data, written by
tests/data/make_golden.py at commit e817d99): status codes, stages, counts and
the analytic dwell map bit for bit; the real numbers to 1e-12 relative.

The performance issue moved their last bits on purpose (the RK4 stages'
sin/cos by angle addition, 1/r and 1/M̂ off the critical path, the terms that
are exactly zero in a stage left out of its sums): measured, the largest
change is 1.8e-13 relative (torque_rms), the metrics of a quantity that is
exactly zero (the impact loss of the continuous law at constant speed,
~1e-14 J of rounding) moved by 5e-15 J. So each real is checked as
|new − old| ≤ 1e-12 (|old| + scale), scale being the largest |value| of that
quantity anywhere in the golden file: a change of the model, the drive or a
metric's definition moves values by far more than that.

The stage changes' landing (docs/accuracy.md, "The landing of a stage
change") moved them again: the crossing located on the step's quintic
Hermite interpolant, RK4 over that fraction and a first-order shift onto the
bound instead of Newton iterations of RK4 sub-steps. For every smooth drive
the largest change is 0.024 of the bound above. The PI speed loop with a
current limit (``pm_pi``) clamps iq inside steps without locating it, so RK4
is first order there and its kink falls differently into the sub-steps: its
cases moved by up to 5.5e-12 (|old| + scale) (current_peak 3.4e-10 A,
dwell_left 9.8e-13 s), a millionth of their own discretisation error at
dt = 1e-4 (1e-4 to 1e-3 relative). Those cases are checked to RTOL_CLAMPED."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import islider_rs as isl

GOLDEN = np.load(pathlib.Path(__file__).parent / "data" / "golden_metrics.npz")
RTOL = 1e-12
# the drive whose right-hand side has a kink inside steps (see the module doc)
RTOL_CLAMPED = 3e-11


def _scale(suffix: str) -> float:
    """Largest |value| of one quantity (keys ending in ``suffix``) in the file."""
    vals = [np.abs(GOLDEN[k]) for k in GOLDEN.files if k.endswith(suffix)]
    finite = [v[np.isfinite(v)] for v in vals]
    return max((float(v.max()) for v in finite if v.size), default=0.0)


def assert_close(new, old, suffix: str, what: str, rtol: float = RTOL) -> None:
    """Integers and non-finite entries exactly; reals to rtol (see module doc)."""
    new, old = np.asarray(new), np.asarray(old)
    assert new.shape == old.shape, what
    if old.dtype.kind in "iub" or suffix.endswith(("status", "stage", "from_stage", "to_stage")):
        np.testing.assert_array_equal(new, old, err_msg=what)
        return
    fin = np.isfinite(old)
    np.testing.assert_array_equal(np.isfinite(new), fin, err_msg=what)
    np.testing.assert_array_equal(new[~fin], old[~fin], err_msg=what)
    tol = rtol * (np.abs(old[fin]) + _scale(suffix))
    err = np.abs(new[fin] - old[fin])
    assert (err <= tol).all(), (what, float(err.max()), float(tol[np.argmax(err - tol)]))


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
    rtol = RTOL_CLAMPED if dname == "pm_pi" else RTOL
    for name in names:
        assert_close(m[name], GOLDEN[f"{case}.{name}"], f".{name}", f"{case} {name}", rtol)


@pytest.mark.parametrize(
    "rname, kw",
    [
        ("dc_start", dict(drive=isl.DcMotor(), t_end=0.6, cylinder="spring")),
        ("pm_theta0", dict(drive=isl.PmServo(iq=25.0), t_end=0.4, theta0=1.0, omega0=5.0)),
        ("cs_stepped", dict(drive=isl.ConstantSpeed(10.0), t_end=0.7, locate_events=False)),
    ],
)
@pytest.mark.filterwarnings("ignore::islider_rs.NoRevolutionWarning")  # series: start-ups
def test_series_and_events_unchanged(rname, kw):
    r = isl.simulate(DESIGNS[3], **kw)
    chans = [k.split(".")[2] for k in GOLDEN.files if k.startswith(f"series.{rname}.")]
    assert len(chans) == 16
    for ch in chans:
        key = f"series.{rname}.{ch}"
        assert_close(getattr(r, ch), GOLDEN[key], key, key)
    ev = r.events.to_dict()
    for k in [k.split(".")[2] for k in GOLDEN.files if k.startswith(f"events.{rname}.")]:
        key = f"events.{rname}.{k}"
        assert_close(ev[k], GOLDEN[key], key, key)
    # the ledger's closure is rounding: it stays at rounding
    assert r.closure <= 10 * GOLDEN[f"closure.{rname}"] + 1e-12


def test_kinematics_and_dwell_map_unchanged():
    theta = np.linspace(-1.0, 7.5, 2001)
    for i in (0, 1, 2):
        for mech in ("intermittent", "conventional"):
            kin = isl.kinematics(DESIGNS[i], theta, mechanism=mech)
            for k in [k.split(".")[3] for k in GOLDEN.files if k.startswith(f"kin.{i}.{mech}.")]:
                key = f"kin.{i}.{mech}.{k}"
                assert_close(kin[k], GOLDEN[key], key, key)
    dm = isl.dwell_map(
        isl.Params(), {"d": np.linspace(0.1, 0.2, 301), "e": np.linspace(0.03, 0.12, 301)}
    )
    for k in ("right", "left", "status"):
        np.testing.assert_array_equal(dm[k], GOLDEN[f"dwell_map.{k}"], err_msg=k)
