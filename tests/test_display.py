"""The one display vocabulary (issue 29: three units.py modules and five
unit-text helpers; the explorer showed rad/s where the charts and the CLI
showed rpm): every reader's shown unit and factor are pint's, the same
for the charts, the CLI and the explorer."""

import math

import pytest

import islider_rs as isl
from islider_rs import display
from islider_rs.explorer import views


def test_every_quantity_of_the_tables_has_one_display_entry():
    for table in (isl.PARAMS, isl.METRICS, isl.CHANNELS, isl.RUN_OPTIONS, isl.MOTOR_LIMITS):
        for name, entry in table.items():
            s = display.describe(name)
            assert s.si == entry.unit and s.long_name
            assert s.unit == display.TYPED.get(entry.unit, entry.unit)
            display.factor(s.si, s.unit)  # pint converts it
    assert display.describe("d").unit == "mm"
    assert display.describe("omega_mean").unit == "rpm"
    assert display.describe("torque_rms").text == "N·m"
    with pytest.raises(KeyError):
        display.describe("nonsense")


def test_charts_cli_and_explorer_show_a_speed_alike():
    f_chart, u_chart = display.shown("rad/s", "design")  # charts and the CLI's tables
    assert (f_chart, u_chart) == (pytest.approx(60 / (2 * math.pi), rel=1e-15), "rpm")
    assert display.factor("rad/s") == f_chart  # the explorer's
    assert views.metric_text("omega_mean").endswith("[rpm]")


def test_shown_values_carry_no_float_noise():
    assert display.show(0.15000000018, "m", digits=6) == "150 mm"
    assert display.show(math.radians(2.27e-15), "rad/s") == "0 rpm"
    assert display.denoise(2.27e-15) == 0.0 and display.denoise(1e-6) == 1e-6
    assert display.show(float("nan"), "m") == "—"


def test_unit_texts_for_reading_and_for_typing():
    assert display.unit_text("kg m^2") == "kg·m²" and display.unit_text("1") == "-"
    assert display.input_text("kg m^2") == "kg m^2" and display.input_text("1") == "-"
    # what the help says to type is read back by the one parser
    assert isl.units.to_si("1 kg m^2", "kg m^2", "jm") == 1.0
