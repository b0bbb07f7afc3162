"""Units a designer types: every unit a config or option may use parses
(pint) to the key's SI unit; a wrong dimension, an unknown unit and an
implausible magnitude are one line naming the key (with the likely unit);
pint.Quantity in the API; display factors against closed forms; a sweep
with no feasible design is an error naming the rule, a mostly infeasible
one says so once."""

import math

import numpy as np
import pytest

import islider_rs as isl
from islider_rs import display, units
from islider_rs._drives import FIELD_HELP
from islider_rs.cli import main
from islider_rs.sweeps import MostlyInfeasibleWarning, load_config


def _every_unit():
    out = {(f.unit, name) for name, f in isl.PARAMS.items()}
    out |= {(u, name) for name, (u, _) in FIELD_HELP.items()}
    out |= {(o.unit, n) for n, o in isl.RUN_OPTIONS.items() if o.kind == "number"}
    return sorted(out)


@pytest.mark.parametrize(("unit", "name"), _every_unit())
def test_every_unit_of_the_tables_parses(unit, name):
    text = "0.5" if unit == "1" else f"0.5 {unit}"
    assert units.to_si(text, unit, name) == 0.5


@pytest.mark.parametrize(
    ("text", "unit", "name", "si"),
    [
        ("65 mm", "m", "l1", 0.065),
        ("6.5 cm", "m", "l1", 0.065),
        ("2.5 in", "m", "d", 2.5 * 0.0254),
        ("300 g", "kg", "m4", 0.3),
        ("600 rpm", "rad/s", "omega", 600 * 2 * math.pi / 60),
        ("180 deg", "rad", "theta0", math.pi),
        ("25 ms", "s", "dwell_right", 0.025),
        ("0.1 ms", "s", "dt", 1e-4),
        ("10 %", "1", "mu", 0.1),
        ("0.1 N/mm", "N/m", "k", 100.0),
        ("60 V", "V", "vt", 60.0),
        ("400 mohm", "ohm", "ra", 0.4),
        ("50 mH", "H", "la", 0.05),
        ("565 kg cm^2", "kg m^2", "jm", 0.0565),
    ],
)
def test_known_conversions(text, unit, name, si):
    assert units.to_si(text, unit, name) == pytest.approx(si, rel=1e-14)


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ("65 kg", ["l1='65 kg'", "kg", "not a unit of m", "[mass]", "[length]"]),
        ("65 furlongz", ["l1='65 furlongz'", "unknown unit", "furlongz"]),
        ("65 m", ["l1=65 m", "not a plausible length", 'did you mean "65 mm"']),
        (65, ["l1=65 (a bare number: m)", 'did you mean "65 mm"']),
        ("sixty", ["l1='sixty'"]),
    ],
)
def test_errors_name_the_key(value, words):
    with pytest.raises(units.UnitError) as exc:
        units.to_si(value, "m", "l1")
    for w in words:
        assert w in str(exc.value), str(exc.value)


def test_implausible_dwell_suggests_ms():
    with pytest.raises(ValueError, match='dwell_right=25 s .* did you mean "25 ms"'):
        units.to_si("25 s", "s", "dwell_right")
    assert units.to_si("25 s", "s", "t_end") == 25.0  # a run may last 25 s


def test_quantities_in_the_api():
    q = units.registry().Quantity
    p = isl.Params(l1=q(65, "mm"), m4=q(3000, "g"))
    assert p.l1 == pytest.approx(0.065) and p.m4 == pytest.approx(3.0)
    assert isl.ConstantSpeed(omega=q(600, "rpm")).omega == pytest.approx(20 * math.pi)
    o = isl.RunOptions(t_end=q(2, "s"), dt=q(0.1, "ms"))
    assert (o.t_end, o.dt) == (2.0, pytest.approx(1e-4))
    with pytest.raises(ValueError, match="l1"):
        isl.Params(l1=q(65, "kg"))
    assert isl.Params(l1=0.065).l1 == 0.065  # plain numbers stay SI


def test_display_factors_against_closed_forms():
    assert display.factor("rad/s", "rpm") == pytest.approx(60 / (2 * math.pi), rel=1e-15)
    assert display.factor("m", "mm") == 1000.0
    assert display.factor("s", "ms") == 1000.0
    assert display.factor("rad", "deg") == pytest.approx(180 / math.pi, rel=1e-15)
    assert display.shown("m", "si") == (1.0, "m")
    assert display.shown("rad/s", "design") == (pytest.approx(60 / (2 * math.pi)), "rpm")
    with pytest.raises(ValueError, match="display unit"):
        display.resolve({"m": "kg"})


def test_config_with_units(tmp_path):
    cfg = tmp_path / "u.toml"
    cfg.write_text(
        "[grid]\n"
        'd = ["150 mm", "160 mm"]\n'
        'e = { start = "60 mm", stop = "8 cm", num = 3 }\n'
        "[base]\n"
        'l1 = "65 mm"\nm4 = "3 kg"\nmu = "10 %"\n'
        "[drive]\n"
        'kind = "constant"\nomega = "600 rpm"\n'
        "[options]\n"
        't_end = "0.5 s"\ndt = "0.2 ms"\n'
    )
    kw = load_config(cfg)
    np.testing.assert_allclose(kw["grid"]["d"], [0.15, 0.16])
    np.testing.assert_allclose(kw["grid"]["e"], [0.06, 0.07, 0.08])
    assert kw["base"].l1 == pytest.approx(0.065) and kw["base"].mu == pytest.approx(0.1)
    assert kw["drive"].omega == pytest.approx(20 * math.pi)
    assert kw["options"].t_end == 0.5 and kw["options"].dt == pytest.approx(2e-4)


def _error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("islider: error: "), err
    return lines[0]


@pytest.mark.parametrize(
    ("line", "words"),
    [
        ('l1 = "65 kg"', ["[params] l1", "line 2", "kg", "not a unit of m"]),
        ('l1 = "65 furlongz"', ["[params] l1", "line 2", "unknown unit", "furlongz"]),
        ('l1 = "65 m"', ["[params] l1", "line 2", 'did you mean "65 mm"']),
        ("d = 160", ["[params] d", "line 2", 'did you mean "160 mm"']),
    ],
)
def test_config_unit_errors_are_one_line_at_the_key(line, words, tmp_path, capsys):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(f"[params]\n{line}\n")
    assert main(["simulate", "--config", str(cfg)]) == 2
    msg = _error_line(capsys)
    for w in words:
        assert w in msg, msg


def test_cli_options_take_units(tmp_path, capsys):
    argv = ["simulate", "--drive", "constant", "--omega", "600 rpm", "--t-end", "250 ms"]
    assert main([*argv, "--dt", "1 ms", "--json"]) == 0
    assert '"omega_mean"' in capsys.readouterr().out
    assert main(["simulate", "--l1", "65 kg"]) == 2
    msg = _error_line(capsys)
    assert "--l1" in msg and "kg" in msg


def test_sweep_with_no_feasible_design_names_the_rule():
    with pytest.raises(isl.DesignError, match="no design of the sweep's grid is feasible") as exc:
        isl.sweep({"d": [0.3, 0.4]}, t_end=0.01, dt=1e-3, progress=False)
    assert exc.value.param == "d"
    assert isl.RULES[exc.value.rule].lhs == "d"


@pytest.mark.filterwarnings("ignore::islider_rs.NotSettledWarning")
def test_mostly_infeasible_sweep_says_so_once():
    with pytest.warns(MostlyInfeasibleWarning, match="2 of the sweep's 3 designs") as rec:
        ds = isl.sweep(
            {"d": [0.16, 0.3, 0.4]},
            drive=isl.ConstantSpeed(40.0),
            t_end=0.4,
            dt=1e-3,
            progress=False,
        )
    assert sum(isinstance(w.message, MostlyInfeasibleWarning) for w in rec) == 1
    assert int((ds["status"] > 0).sum()) == 2


# -- the one strict parser: typed text that cannot mislead ------------------------


def _one_line(exc: BaseException, name: str) -> str:
    msg = str(exc)
    assert isinstance(exc, ValueError), repr(exc)
    assert "\n" not in msg and len(msg) <= 300, msg
    assert msg.startswith((f"{name}=", f"{name}:")), msg
    return msg


@pytest.mark.parametrize(
    ("text", "words"),
    [
        # the fuzz campaign's findings: pint evaluated these as arithmetic
        ("1/0 m", "'/0 m' is not a unit"),
        ("()", "is not a number with a unit [m]"),
        ("(1 m", "is not a number with a unit [m]"),
        ("10**400 mm", "'**400 mm' is not a unit"),
        ("9**9**9 mm", "'**9**9 mm' is not a unit"),
        ("1 m; 2", "'m; 2' is not a unit"),  # was read as 2 m
        # a unit is a unit alone: no number in it, no tower of powers
        ("1 mm**9**9", "'mm**9**9' is not a unit"),
        ("1 m/0", "'m/0' is not a unit"),
        ("1 m 2", "'m 2' is not a unit"),
        ("2 * 3 m", "'* 3 m' is not a unit"),
        ("0x10 m", "is not a number with a unit"),
        ("1_000 mm", "is not a number with a unit"),
        ("1 " + "m" * 40, "is not a number with a unit"),  # a unit of more than 32 characters
        ("1" * 65, "longer than 64 characters"),
        ("", "no value given [m]"),
    ],
)
def test_typed_text_is_one_number_and_a_unit_only(text, words):
    with pytest.raises(units.UnitError) as exc:
        units.to_si(text, "m", "d")
    assert words in _one_line(exc.value, "d")


@pytest.mark.parametrize(
    ("text", "unit", "si"),
    [
        ("65mm", "m", 0.065),
        ("+.5e-1 m", "m", 0.05),
        (" 1E2 cm ", "m", 1.0),
        ("565 kg cm**2", "kg m^2", 0.0565),
        ("2 s**-1", "1/s", 2.0),
        ("3 N·m", "N m", 3.0),
        ("0.0565 kg·m²", "kg m^2", 0.0565),
    ],
)
def test_numbers_and_units_in_their_ordinary_forms(text, unit, si):
    assert units.parse(text, unit, "x") == pytest.approx(si, rel=1e-14)


def test_a_decimal_comma_is_refused_everywhere_with_the_dot_form(tmp_path, capsys):
    """It was read as 15 mm (pint took the comma for a thousands separator)."""
    with pytest.raises(units.UnitError) as exc:
        units.to_si("1,5 mm", "m", "d")
    assert 'did you mean "1.5 mm"?' in _one_line(exc.value, "d")
    assert main(["simulate", "--d", "1,5 mm"]) == 2
    assert 'did you mean "1.5 mm"?' in _error_line(capsys)
    cfg = tmp_path / "comma.toml"
    cfg.write_text('[params]\nd = "1,5 mm"\n')
    assert main(["simulate", "--config", str(cfg)]) == 2
    line = _error_line(capsys)
    assert "[params] d (line 2)" in line and 'did you mean "1.5 mm"?' in line
    pytest.importorskip("panel")
    from islider_rs import display as typed

    with pytest.raises(ValueError, match=r'did you mean "1\.5"\?'):
        typed.parse_typed("1,5", "d", "m")


def test_the_explorer_reads_typed_values_with_the_same_parser():
    pytest.importorskip("panel")
    from islider_rs import display as typed

    for text in ("15 cm", "0.15 m", "150 mm", "6 in"):
        assert typed.parse_typed(text, "d", "m") == units.parse(text, "m", "d")
    for text in ("1 m; 2", "1/0 m", "9**9**9 mm", "1e400 mm"):
        with pytest.raises(ValueError) as exc:
            typed.parse_typed(text, "d", "m")
        with pytest.raises(ValueError) as same:
            units.parse(text, "m", "d", bare="mm")
        assert str(exc.value) == str(same.value)


def _rule(name: str) -> int:
    return next(code for code, r in isl.RULES.items() if r.name == name)


@pytest.mark.parametrize(
    "value",
    ["1e400 mm", "1e-400 m", "1e308 km", 10**400, -(10**400)],
)
def test_a_value_no_float_holds_is_the_out_of_range_rule(value):
    with pytest.raises(isl.DesignError) as exc:
        units.to_si(value, "m", "d")
    _one_line(exc.value, "d")
    assert exc.value.param == "d" and exc.value.rule == _rule("out_of_range")


def test_a_quantity_no_float_holds_is_the_out_of_range_rule():
    q = units.registry().Quantity
    with pytest.raises(isl.DesignError) as exc:
        isl.Params(d=q(2**2000, "mm"))
    msg = _one_line(exc.value, "d")
    assert exc.value.param == "d" and exc.value.rule == _rule("out_of_range")
    assert "an int of 603 digits" in msg


@pytest.mark.parametrize("text", ["nan", "-inf", "inf mm", "NaN m"])
def test_text_that_is_not_finite_is_the_not_finite_rule(text):
    with pytest.raises(isl.DesignError) as exc:
        units.to_si(text, "m", "d")
    _one_line(exc.value, "d")
    assert exc.value.rule == _rule("not_finite")
