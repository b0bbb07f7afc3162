"""design_for: the stops for wanted dwell times round-trip through the
simulation (exactly at constant speed, to tol under a motor), and say why
when no design has them."""

import math

import pytest

import islider_rs as isl

# design_for's default: the settled motion, t_end the time limit
DC = dict(t_end=5.0, dt=2e-4)


def _dwells(d, e, drive, base=None, **kw):
    p = (base or isl.Params()).replace(d=d, e=e)
    m = isl.simulate(p, drive, **{"until": "settled", **kw}).metrics
    return m["dwell_right"], m["dwell_left"]


def test_exported_from_the_package():
    from islider_rs.design import design_for

    assert isl.design_for is design_for


@pytest.mark.parametrize("want", [(0.05, 0.09), (0.02, 0.12), (0.11, 0.03)])
def test_constant_speed_closed_form_round_trips(want):
    drive = isl.ConstantSpeed(omega=20.0)
    d, e = isl.design_for(*want, drive=drive)
    got = _dwells(d, e, drive, t_end=1.5, dt=2e-4)
    assert abs(got[0] - want[0]) < 1e-9 and abs(got[1] - want[1]) < 1e-9
    # the same as the closed form by hand
    assert (d, e) == isl.design_stops(20.0 * want[0], 20.0 * want[1])


def test_constant_speed_other_base():
    base = isl.Params(l1=0.07, ls=0.08)
    drive = isl.ConstantSpeed(omega=15.0)
    d, e = isl.design_for(0.06, 0.1, drive=drive, base=base)
    got = _dwells(d, e, drive, base=base, t_end=2.0, dt=2e-4)
    assert max(abs(got[0] - 0.06), abs(got[1] - 0.1)) < 1e-9


def test_constant_speed_impossible():
    with pytest.raises(
        ValueError,
        match=r"no design dwells dwell_time_right=0\.5 s and dwell_time_left=0\.1 s at constant "
        r"speed 20 rad/s"
        r".*dwell_angle_right=10 rad",
    ):
        isl.design_for(0.5, 0.1, drive=isl.ConstantSpeed(omega=20.0))


@pytest.mark.parametrize("want", [(0.025, 0.035), (0.04, 0.02)])
def test_dc_motor_round_trips_to_tol(want):
    tol = 1e-7
    d, e = isl.design_for(*want, tol=tol, **DC)
    got = _dwells(d, e, isl.DcMotor(), **DC)
    assert abs(got[0] - want[0]) <= tol and abs(got[1] - want[1]) <= tol


def test_dc_motor_recovers_a_design():
    d0, e0 = 0.15, 0.075
    want = _dwells(d0, e0, isl.DcMotor(), **DC)
    d, e = isl.design_for(*want, tol=1e-10, **DC)
    assert math.isclose(d, d0, abs_tol=1e-7) and math.isclose(e, e0, abs_tol=1e-7)


def test_pm_servo_speed_loop_round_trips():
    drive = isl.PmServo(speed_ref=40.0, kp=2.0, ki=20.0, iq_max=40.0)
    d, e = isl.design_for(0.03, 0.05, drive=drive, tol=1e-6, **DC)
    got = _dwells(d, e, drive, **DC)
    assert abs(got[0] - 0.03) <= 1e-6 and abs(got[1] - 0.05) <= 1e-6


def test_dc_motor_transient_design_for_the_last_revolution_before_t_end():
    """until="t_end" designs for the last complete revolution of a start-up."""
    run = dict(t_end=1.5, dt=2e-4, until="t_end")
    d, e = isl.design_for(0.025, 0.035, tol=1e-7, **run)
    got = _dwells(d, e, isl.DcMotor(), **run)
    assert abs(got[0] - 0.025) <= 1e-7 and abs(got[1] - 0.035) <= 1e-7
    settled = isl.design_for(0.025, 0.035, tol=1e-7)
    assert abs(settled[0] - d) > 1e-7  # 1.5 s is still in the transient at 1e-9


def test_dc_motor_no_design_says_why():
    # the right dwell needs d below l2 + l3: the cylinder would vanish
    with pytest.raises(ValueError, match=r"nearest feasible design, d=0\.105.*l2\+l3 = 0\.105"):
        isl.design_for(0.06, 0.03, **DC)
    # the two dwells together leave no time to slide
    with pytest.raises(ValueError, match=r"no design gives .*the slider must also slide"):
        isl.design_for(0.02, 0.08, **DC)


def test_bad_arguments():
    with pytest.raises(ValueError, match=r"dwell_time_right=-0\.1 must be a finite dwell time > 0"):
        isl.design_for(-0.1, 0.03)
    with pytest.raises(TypeError, match="dwell_time_left must be a real number"):
        isl.design_for(0.03, "0.1")
    with pytest.raises(ValueError, match="only the intermittent mechanism"):
        isl.design_for(0.03, 0.03, mechanism="conventional")
    with pytest.raises(ValueError, match="tol"):
        isl.design_for(0.03, 0.03, tol=0.0)
    with pytest.raises(ValueError, match="completes no revolution within t_end=0.05 s"):
        isl.design_for(0.03, 0.03, t_end=0.05, dt=2e-4)
    # the old argument names say the new ones; a misspelt option suggests one
    with pytest.raises(TypeError, match="takes 'dwell_time_left' now"):
        isl.design_for(0.03, dwell_left=0.03)
    with pytest.raises(isl.UnknownNameError, match="did you mean 'impact'"):
        isl.design_for(0.03, 0.03, impakt="plastic")
