"""Params: defaults, overrides, round trip, and every feasibility rule of
docs/model.md §3 with a message that names the parameter."""

import math

import numpy as np
import pytest

import islider_rs as isl

PAPER = dict(
    m1=1.311, m2=0.32, m3=0.32, m4=3.0, ms=0.5, l1=0.065, l2=0.052, l3=0.053,
    ls=0.075, d=0.16, e=0.07, g=9.81, mu=0.1, k=100.0, gr=1.0,
)  # fmt: skip


def test_defaults_are_the_papers():
    d = isl.Params().to_dict()
    # beyond the paper: the pressure cylinder's supply pressure and bore (6 bar, 32 mm)
    assert (d.pop("pc"), d.pop("bore")) == (6e5, 0.032)
    assert d == PAPER


def test_override_replace_round_trip():
    p = isl.Params(l1=0.07, d=0.15, k=50.0)
    assert (p.l1, p.d, p.k) == (0.07, 0.15, 50.0)
    q = p.replace(ms=0.4)
    assert q.ms == 0.4 and p.ms == 0.5
    assert isl.Params(**q.to_dict()) == q
    with pytest.raises(AttributeError):
        p.l1 = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    "kw, param, words",
    [
        (dict(d=0.3), "d", "never reaches the right stop"),
        (dict(d=0.04), "d", "never leaves the right stop"),
        (dict(e=0.19), "e", "never leaves the left stop"),
        (dict(e=0.04, d=0.1), "e", "never reaches the left stop"),
        (dict(e=0.15, d=0.12), "e", "left of the right stop"),
        (dict(d=0.1, e=0.09, l1=0.08), "d", "zero length"),
        (dict(l1=-0.01), "l1", "> 0"),
        (dict(ls=0.0), "ls", "> 0"),
        (dict(gr=0.0), "gr", "> 0"),
        (dict(m4=-1.0), "m4", ">= 0"),
        (dict(k=-5.0), "k", ">= 0"),
        (dict(mu=-0.1), "mu", ">= 0"),
        (dict(l2=math.nan), "l2", "finite"),
        (dict(g=math.inf), "g", "finite"),
    ],
)
def test_each_rule_names_the_parameter(kw, param, words):
    # the common rules raise on construction, the stop rules in check()
    with pytest.raises(ValueError) as exc:
        isl.Params(**kw).check()
    msg = str(exc.value)
    assert msg.startswith(f"{param}=")
    assert words in msg
    assert exc.value.param == param
    assert exc.value.rule > 0


def test_issue_example_message():
    with pytest.raises(ValueError, match=r"d=0.3 must be < l2\+l3\+ls = 0.18: the slider never"):
        isl.Params(d=0.3).check()
    # a derived bound prints rounded (0.18 - 2*0.055 is 0.06999999999999999 in floats)
    with pytest.raises(ValueError) as exc:
        isl.Params(l1=0.055, e=0.0699).check()
    assert str(exc.value) == (
        "e=0.0699 must be > l2+l3+ls-2*l1 = 0.07: the slider never reaches the left stop"
    )


def test_stop_rules_belong_to_the_intermittent_mechanism():
    # l1 = 0.055 with the default stops: the slider never reaches the left
    # stop, but it is a valid conventional slider-crank
    p = isl.Params(l1=0.055)
    r = isl.simulate(p, isl.ConstantSpeed(20.0), 2.0, mechanism="conventional")
    # θ4 is first crossed at 5.59 rad: 40 rad hold 5 complete revolutions
    assert r.metrics["revolutions"] == 5
    assert abs(r.metrics["omega_mean"] - 20.0) < 1e-9
    for call in (
        lambda: isl.simulate(p, isl.ConstantSpeed(4.0), 2.0),
        lambda: isl.critical_angles(p),
        lambda: isl.kinematics(p, 0.0),
        lambda: p.check("intermittent"),
    ):
        with pytest.raises(isl.DesignError) as exc:
            call()
        assert exc.value.param == "e" and isl.RULES[exc.value.rule].name == "left_stop_unreached"
    m = isl.simulate_batch(
        isl.Params(), {"l1": [0.055, 0.065]}, isl.ConstantSpeed(8.0), 2.0, mechanism="conventional"
    )
    assert (m["status"] == 0).all()
    # the conventional mechanism has its own rule: the crank must turn
    with pytest.raises(isl.DesignError, match="crank cannot turn") as exc:
        isl.Params(l1=0.2).check("conventional")
    assert exc.value.param == "l1"


def test_reduced_mass_rule():
    # no crank mass and no rotor: M̂ can vanish
    with pytest.raises(ValueError, match="reduced mass"):
        isl.simulate(isl.Params(m1=0.0), isl.PmServo(jm=0.0, iq=1.0), 0.01)


@pytest.mark.parametrize("bad", ["0.1", None, True, 1j, [0.1]])
def test_type_errors_name_the_parameter(bad):
    with pytest.raises(TypeError, match="l1"):
        isl.Params(l1=bad)


def test_unknown_field():
    with pytest.raises(TypeError, match="unknown parameter 'l4'"):
        isl.Params(l4=0.1)


def test_numpy_scalars_accepted():
    p = isl.Params(l1=np.float32(0.065), k=np.int64(80))
    assert p.k == 80.0


def test_drive_validation():
    with pytest.raises(ValueError, match="la"):
        isl.DcMotor(la=0.0)
    with pytest.raises(ValueError, match="ra"):
        isl.DcMotor(ra=-1.0)
    with pytest.raises(ValueError, match="bm"):
        isl.ConstantSpeed(bm=-1.0)
    with pytest.raises(ValueError, match="iq"):
        isl.PmServo()
    with pytest.raises(ValueError, match="kp"):
        isl.PmServo(speed_ref=10.0)
    with pytest.raises(ValueError, match="iq_max"):
        isl.PmServo(speed_ref=10.0, kp=1.0, ki=1.0, iq_max=-2.0)
    with pytest.raises(TypeError, match="vt"):
        isl.DcMotor(vt="60")
    with pytest.raises(TypeError, match="drive"):
        isl.simulate(isl.Params(), "dc", 0.1)


def test_simulate_option_errors():
    p, dr = isl.Params(), isl.DcMotor()
    with pytest.raises(ValueError, match="dt"):
        isl.simulate(p, dr, 0.1, dt=0.0)
    with pytest.raises(ValueError, match="t_end"):
        isl.simulate(p, dr, -1.0)
    with pytest.raises(ValueError, match="cylinder"):
        isl.simulate(p, dr, 0.1, cylinder="air")
    with pytest.raises(ValueError, match="impact"):
        isl.simulate(p, dr, 0.1, impact="elastic")
    with pytest.raises(ValueError, match="mechanism"):
        isl.simulate(p, dr, 0.1, mechanism="cam")
    with pytest.raises(ValueError, match="theta0"):
        isl.simulate(p, dr, 0.1, theta0=math.nan)
    with pytest.raises(TypeError, match="p must be"):
        isl.simulate({"l1": 0.1}, dr, 0.1)
    with pytest.raises(ValueError, match="dt"):
        isl.simulate(p, dr, 1e6, dt=1e-12)  # absurd step count, refused up front
    with pytest.raises(ValueError, match="record_every"):
        isl.simulate(p, dr, 1e4, dt=1e-4)  # 1e8 samples of time series: refused, not OOM


def test_reduced_dynamics_stage_errors():
    p = isl.Params()
    for bad in (-1, 0, 4):
        with pytest.raises(ValueError, match="stage"):
            isl.reduced_dynamics(p, [0.1], stage=bad)
    with pytest.raises(TypeError, match="stage"):
        isl.reduced_dynamics(p, [0.1], stage=1.5)
