"""Names that say what they are (issue 29): a motor check reports
``utilisation_<limit>`` (demand ÷ limit, ≤ 1 passes; it was called
``margin_<limit>``, which a designer reads the other way round) and the
±2 % speed criterion is ``t_speed_2pct`` (it was ``t_settle``, which read
like ``settled``, the periodic-orbit test). For one release the old names
still read the new values, with a DeprecationWarning; a misspelt key is a
KeyError that suggests the right one."""

import numpy as np
import pytest

import islider_rs as isl

P = isl.Params()
LIM = isl.MotorLimits(torque_cont=15.0, speed_max=100.0)


@pytest.fixture(scope="module")
def run():
    return isl.simulate(P, isl.DcMotor(), 4.0, until="settled")


def test_the_renamed_names_are_the_cores_list():
    assert isl.RENAMED["t_settle"] == "t_speed_2pct"
    for lim in (*isl.MOTOR_LIMITS, "envelope"):
        assert isl.RENAMED[f"margin_{lim}"] == f"utilisation_{lim}"
    assert "t_settle" not in isl.METRICS and "t_speed_2pct" in isl.METRICS
    assert "±2 %" in isl.METRICS["t_speed_2pct"].long_name


def test_utilisation_is_demand_over_limit_and_the_old_name_warns(run):
    got = isl.check_motor(run, LIM)
    assert set(got) == {"utilisation_torque_cont", "utilisation_speed_max", "ok"}
    u = got["utilisation_torque_cont"]
    assert u == pytest.approx(run.metrics["torque_rms"] / 15.0, rel=1e-15)
    assert got["ok"] == (u <= 1.0 and got["utilisation_speed_max"] <= 1.0)
    with pytest.warns(DeprecationWarning, match="'margin_torque_cont' is now called 'utilisa"):
        assert got["margin_torque_cont"] == u
    # a batch's arrays too
    m = isl.simulate_batch(P, {"d": [0.15, 0.16]}, isl.DcMotor(), 4.0, until="settled")
    b = isl.check_motor(m, LIM)
    with pytest.warns(DeprecationWarning):
        np.testing.assert_array_equal(b["margin_speed_max"], b["utilisation_speed_max"])


def test_t_speed_2pct_and_the_old_name(run):
    t = run.metrics["t_speed_2pct"]
    assert 0.3 < t < 0.8
    with pytest.warns(DeprecationWarning, match="'t_settle' is now called 't_speed_2pct'"):
        assert run.metrics["t_settle"] == t
    with pytest.warns(DeprecationWarning):
        assert run.metrics.get("t_settle") == t
    assert "t_settle" not in run.metrics and "t_settle" not in list(run.metrics)
    # a metric name given to a study, a chart, a constraint: the new one, with a warning
    with pytest.warns(DeprecationWarning, match="t_speed_2pct"):
        r = isl.tolerance(
            P, {"d": 1e-4}, n=2, t_end=4.0, until="settled", progress=False,
            spec={"t_settle": (0.0, 1.0)},
        )  # fmt: skip
    assert r.spec == {"t_speed_2pct": (0.0, 1.0)}


def test_a_misspelt_metric_is_a_key_error_that_suggests_the_right_one(run):
    with pytest.raises(KeyError, match="did you mean 'dwell_right'"):
        run.metrics["dwell_rigth"]
    m = isl.simulate_batch(P, {"d": [0.16]}, isl.DcMotor(), 0.5)
    with pytest.raises(KeyError, match="did you mean 'torque_rms'"):
        m["torque_rsm"]
    assert m.get("torque_rsm") is None  # get keeps dict's default
