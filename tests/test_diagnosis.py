"""Failures that name their fix (issue 29): a run completing no revolution
warns (simulate) or has a status of its own (batch: rule no_revolution,
not status 0 with NaN metrics); the studies, optimize, the sweep and the
explorer say what went wrong across their designs (none settled, none
completed a revolution, all refused by one rule) and what to change."""

import math

import numpy as np
import pytest

import islider_rs as isl
from islider_rs._diagnosis import diagnose

P = isl.Params()
NO_REV = next(c for c, r in isl.RULES.items() if r.name == "no_revolution")
# the paper's DC motor turns its first revolution after about 0.2 s and
# settles (periodic to settle_tol) after about 2.5 s
SHORT = 0.05


def test_no_revolution_is_a_rule_of_the_core_with_its_fix():
    rule = isl.RULES[NO_REV]
    assert rule.condition == "revolutions >= 1"
    assert "t_end" in rule.fix
    # every rule says what to change
    assert all(r.fix for r in isl.RULES.values())


def test_a_run_without_a_revolution_warns_naming_t_end_and_the_fix():
    with pytest.warns(isl.NoRevolutionWarning, match=r"no revolution by t_end=0\.05 s") as rec:
        r = isl.simulate(P, isl.DcMotor(), SHORT)
    assert "raise t_end" in str(rec[0].message)
    assert r.status == NO_REV and r.metrics["revolutions"] == 0
    # the revolution's metrics have no value; the run's own do
    assert math.isnan(r.metrics["dwell_right"]) and math.isnan(r.metrics["period"])
    assert r.metrics["torque_peak_run"] == pytest.approx(np.abs(r.torque).max(), rel=1e-12)
    # a run with revolutions: status 0, no warning
    assert isl.simulate(P, isl.DcMotor(), 0.5).status == 0


def test_a_crank_turning_backwards_is_told_so_not_to_wait_longer():
    with pytest.warns(isl.NoRevolutionWarning, match="turned backwards") as rec:
        r = isl.simulate(P, isl.ConstantSpeed(-4.0), 3.0, dt=1e-3)
    assert r.theta[-1] < r.theta[0]
    assert "raise t_end" not in str(rec[0].message)


def test_a_batch_gives_a_run_without_a_revolution_its_own_status():
    d = [0.15, 0.16, 0.3]  # the last breaks right_stop_unreached
    m = isl.simulate_batch(P, {"d": d}, isl.DcMotor(), SHORT, invalid="nan")
    assert m["status"].tolist()[:2] == [NO_REV, NO_REV]
    assert isl.RULES[int(m["status"][2])].name == "right_stop_unreached"
    # not NaN everywhere: the run-level metrics, as simulate gives them
    with pytest.warns(isl.NoRevolutionWarning):
        r = isl.simulate(P.replace(d=0.16), isl.DcMotor(), SHORT)
    for k in isl.METRIC_NAMES:
        a, b = m[k][1], r.metrics[k]
        assert a == b or (math.isnan(a) and math.isnan(b)), k
    assert m["revolutions"][1] == 0 and m["torque_peak_run"][1] > 0
    assert all(math.isnan(m[k][2]) for k in isl.METRIC_NAMES)  # refused: no metric
    # with tol too
    m = isl.simulate_batch(P, {"d": [0.15, 0.16]}, isl.DcMotor(), SHORT, tol=1e-6)
    assert m["status"].tolist() == [NO_REV, NO_REV]


def test_a_dc_motor_needs_a_positive_voltage():
    for vt in (-60.0, 0.0):
        with pytest.raises(isl.DesignError, match="forwards") as exc:
            isl.DcMotor(vt=vt)
        assert exc.value.param == "vt" and isl.RULES[exc.value.rule].name == "not_positive"


# -- the studies: a too-short t_end said, with the fix ---------------------------


def test_tolerance_with_none_settled_says_raise_t_end():
    with pytest.warns(isl.NotSettledWarning, match="none of the 16 samples settled by t_end=2 s"):
        r = isl.tolerance(
            P,
            {"d": 1e-4},
            n=16,
            t_end=2.0,
            until="settled",
            progress=False,
            spec={"dwell_right": (0, 1)},
        )
    assert r.yield_fraction == 0.0 and r.failures == {"not_settled": 16}
    # long enough: no warning (filterwarnings = error), every sample inside the spec
    r = isl.tolerance(
        P,
        {"d": 1e-4},
        n=4,
        t_end=4.0,
        until="settled",
        progress=False,
        spec={"dwell_right": (0, 1)},
    )
    assert r.yield_fraction == 1.0


def test_tolerance_with_no_revolution_says_raise_t_end():
    with pytest.warns(
        isl.NoRevolutionWarning, match="none of the 8 samples completed a revolution"
    ):
        r = isl.tolerance(P, {"d": 1e-4}, n=8, t_end=SHORT, progress=False)
    assert r.failures == {"no_revolution": 8}


def test_tolerance_all_refused_names_the_rule_most_break_and_its_fix():
    # e = 0.07 m ± 5 m: every draw (of these 8) breaks a stop rule
    with pytest.warns(isl.NoResultWarning) as rec:
        r = isl.tolerance(P, {"e": 5.0}, n=8, t_end=0.5, progress=False)
    status = r.samples["status"].values
    assert (status != 0).all()
    codes, counts = np.unique(status, return_counts=True)
    rule = isl.RULES[int(codes[np.argmax(counts)])]
    text = str(rec[0].message)
    assert text.startswith("tolerance: none of the 8 samples gave a result")
    assert f"break rule {rule.name} ({rule.condition}" in text and text.endswith(rule.fix)


def test_sensitivity_with_none_settled_says_raise_t_end():
    with pytest.warns(isl.NotSettledWarning, match=r"settled by t_end=2 s: raise t_end"):
        s = isl.sensitivity(P, ["d"], t_end=2.0, until="settled", progress=False)
    assert np.isnan(s.derivative.values).all()


def test_optimize_with_none_settled_says_raise_t_end_not_widen_the_bounds():
    with pytest.raises(ValueError, match="raise t_end") as exc:
        isl.optimize(
            {"torque_rms": "min"}, {"d": (0.15, 0.16)}, n=8, t_end=2.0, until="settled",
            progress=False,
        )  # fmt: skip
    assert "widen the bounds" not in str(exc.value) and "8 not_settled" in str(exc.value)
    with pytest.raises(ValueError, match="8 no_revolution.*raise t_end"):
        isl.optimize({"torque_rms": "min"}, {"d": (0.15, 0.16)}, n=8, t_end=SHORT, progress=False)


def test_a_sweep_without_a_revolution_says_so_once():
    with pytest.warns(isl.NoRevolutionWarning, match="none of the 2 designs") as rec:
        ds = isl.sweep({"d": [0.15, 0.16]}, t_end=SHORT, progress=False)
    assert len(rec) == 1
    assert (ds["status"] == NO_REV).all()


def test_the_diagnosis_of_designs_all_refused_by_one_rule():
    """What diagnose says is the core's table: the rule's name, condition
    and fix (for codes as a batch gives them)."""
    code = next(c for c, r in isl.RULES.items() if r.name == "right_stop_unreached")
    rule = isl.RULES[code]
    d = diagnose(np.full(5, code), np.zeros(5), t_end=1.0, until="t_end")
    assert d is not None and d.category is isl.NoResultWarning
    assert rule.name in d.message and rule.condition in d.message and d.fix == rule.fix
    # some designs with a result: nothing to diagnose
    assert diagnose(np.array([code, 0]), np.array([0.0, 1.0]), t_end=1.0, until="settled") is None
    assert diagnose(np.array([], dtype=np.int32), None, t_end=1.0, until="t_end") is None


# -- the explorer's state: the run's warning and the sweep's diagnosis -----------


def test_the_explorer_shows_the_no_revolution_fix():
    pytest.importorskip("panel")
    from islider_rs.explorer import state, views

    setting = state.make_setting(P.to_dict(), "dc", {}, "pneumatic", "plastic", t_limit=SHORT)
    ev = state.evaluate(setting)
    assert ev.ok and ev.warning is not None and "raise t_end" in ev.warning
    html = views.metrics_html(ev)
    assert "raise t_end" in html and "give a longer time limit" not in html
    ds, _ = state.sweep_around(setting, "d", "e", [0.15, 0.16], [0.06, 0.07])
    why = state.sweep_diagnosis(ds, setting)
    assert why is not None and "completed a revolution" in why


def test_the_command_line_says_the_warning_in_one_line(capsys):
    import warnings

    from islider_rs.cli import main

    with warnings.catch_warnings():
        warnings.simplefilter("always")  # shown, as outside the test suite
        assert main(["simulate", "--t-end", "50 ms"]) == 0
    out, err = capsys.readouterr()
    lines = [ln for ln in err.splitlines() if ln]
    assert len(lines) == 1 and lines[0].startswith("islider: warning: the crank completed no")
    assert "raise t_end" in lines[0]
    assert "NO complete revolution by t_end = 0.05 s" in out
