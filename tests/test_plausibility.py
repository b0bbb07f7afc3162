"""A bare number far outside this mechanism's conventions warns and names
the unit probably meant (issue 29: ``Params(l1=65)`` ran with all-NaN
metrics without a word; ``--omega 600`` meant rpm ran at 600 rad/s;
``MotorLimits(speed_max=3000)`` meant rpm passed; ``design_for(30, 40)``
ended with "1661.8 rad must lie in (0, 2π)"). The value is used as given:
a warning, not a refusal (the core's rules refuse what cannot be run)."""

import math
import warnings

import pint
import pytest

import islider_rs as isl
from islider_rs.cli import main

Q = pint.UnitRegistry().Quantity


@pytest.mark.parametrize(
    "make, said",
    [
        (lambda: isl.Params(l1=65), r'l1=65 \(a bare number: m\) is 65 m: not a plaus.*"65 mm"'),
        (lambda: isl.ConstantSpeed(omega=600), 'omega=600 .*"600 rpm"'),
        (lambda: isl.PmServo(speed_ref=600), 'speed_ref=600 .*"600 rpm"'),
        (lambda: isl.MotorLimits(speed_max=3000), 'speed_max=3000 .*motor speed.*"3000 rpm"'),
        (lambda: isl.design_for(30, 40, isl.ConstantSpeed(4.0)), 'dwell_time_right=30 .*"30 ms"'),
    ],
)  # fmt: skip
def test_a_bare_number_far_off_warns_naming_the_unit_meant(make, said):
    with pytest.warns(isl.PlausibilityWarning, match=said):
        try:
            make()
        except isl.DesignError:
            pass  # design_for(30 s, 40 s) then has no design: the warning came first


def test_the_value_is_used_as_given_and_plausible_values_say_nothing():
    with pytest.warns(isl.PlausibilityWarning):
        assert isl.Params(l1=65).l1 == 65.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        isl.Params(l1=0.065, d=0.16, m4=3.0)
        isl.ConstantSpeed(omega=60.0)
        isl.MotorLimits(speed_max=300.0, torque_cont=15.0)
        isl.Params(l1=Q(65, "mm"))  # a unit says what is meant
        lim = isl.MotorLimits(speed_max=Q(3000, "rpm"))
    assert lim.speed_max == pytest.approx(3000 * 2 * math.pi / 60, rel=1e-15)
    assert isl.design_for(Q(30, "ms"), Q(40, "ms"), isl.ConstantSpeed(4.0)) == isl.design_for(
        0.03, 0.04, isl.ConstantSpeed(4.0)
    )


def test_the_cli_refuses_omega_600_and_suggests_rpm(capsys):
    assert main(["simulate", "--drive", "constant", "--omega", "600", "--t-end", "0.1"]) == 2
    err = capsys.readouterr().err
    assert 'did you mean "600 rpm"' in err and "Traceback" not in err


def test_the_ranges_are_the_cores_table():
    """The plausible magnitudes come from the core (vocab::PLAUSIBLE), and
    every key of a kind gets its range."""
    from islider_rs._vocab import PLAUSIBLE
    from islider_rs.units import plausible_range

    assert set(PLAUSIBLE) == {"length", "mass", "dwell", "speed", "motor speed"}
    for name, f in isl.PARAMS.items():
        if f.unit == "m":
            assert plausible_range(name, "m") == PLAUSIBLE["length"][2]
    assert plausible_range("dwell_time_right", "s") == PLAUSIBLE["dwell"][2]
    assert plausible_range("omega", "rad/s") == PLAUSIBLE["speed"][2] == (0.0, 200.0)
    assert plausible_range("speed_max", "rad/s") == PLAUSIBLE["motor speed"][2]
    assert plausible_range("k", "N/m") is None and plausible_range("t_end", "s") is None
