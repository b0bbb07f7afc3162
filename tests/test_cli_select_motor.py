"""islider select-motor: the example config runs as it is and writes the
table, the store and the charts; the written table is the API's on the
same config; a mistake in a config or its catalogue is one line naming the
key and its line, or the catalogue's row and column."""

import math
import warnings

import numpy as np
import pandas as pd
import pytest

import islider_rs as isl
from islider_rs.cli import main
from islider_rs.cli import select_motor as cli

CATALOGUE = (
    "name,kind,kt,kb,ra,la,jm,bm,vt,torque_cont,torque_peak,current_cont,current_peak,"
    "speed_max [rpm],price\n"
    "DC-paper,dc,0.678,0.678,0.4,0.05,0.0565,0.226,60,15,45,45,80,955,650\n"
    "PM-1,pm,0.75,,,,6e-4,2e-4,,3.18,9.5,4.3,13,5000,690\n"
)
CONFIG = """\
[study]
catalogue = "motors.csv"
gear_ratios = [1, 5]
crank_speed = "600 rpm"
criterion = "price"

[targets]
dwell_right = ["19 ms", inf]

[options]
t_end = 10.0
"""


def _error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("islider: error: ") and "Traceback" not in err
    return lines[0]


def _write(tmp_path, config=CONFIG, catalogue=CATALOGUE):
    (tmp_path / "motors.csv").write_text(catalogue, encoding="utf-8")
    path = tmp_path / "sel.toml"
    path.write_text(config, encoding="utf-8")
    return path


def test_a_config_runs_and_writes_the_apis_table(tmp_path, capsys):
    path = _write(tmp_path)
    assert main(["select-motor", str(path), "--no-progress"]) == 0
    out = capsys.readouterr().out
    for f in ("sel.zarr", "sel_table.csv", "sel_torque_speed.png", "sel_utilisation.png"):
        assert (tmp_path / f).exists(), f
        assert f"wrote {tmp_path / f}" in out
    written = pd.read_csv(tmp_path / "sel_table.csv", index_col="candidate", keep_default_na=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", isl.NotSettledWarning)
        sel = isl.select_motor(
            isl.Params(),
            isl.MotorCatalogue.from_csv(tmp_path / "motors.csv"),
            [1, 5],
            crank_speed=2 * math.pi * 10,
            criterion="price",
            targets={"dwell_right": (0.019, None)},
            t_end=10.0,
            progress=False,
        )
    assert list(written["motor"]) == list(sel.table["motor"])
    assert list(written["passes"]) == list(sel.table["passes"])
    assert list(written["failure"]) == list(sel.table["failure"])
    for col in ("utilisation", "motor_torque_rms", "dwell_right"):  # CSV keeps 17 digits
        np.testing.assert_array_equal(written[col].to_numpy(), sel.table[col].to_numpy())
    best = sel.best
    assert f"best by price: {best['motor']} at gear ratio {best['gr']:g}" in out
    # the printed table: a line per candidate, the passing ones first in their rank
    lines = [ln for ln in out.splitlines() if ln.startswith(("DC-paper ", "PM-1 "))]
    assert len(lines) == len(sel.table)
    ranked = [f"{r['motor']} {r['gr']:g}:1" for _, r in sel.ranked.iterrows()]
    assert [" ".join(ln.split()[:2]) for ln in lines[: len(ranked)]] == ranked


def test_example_prints_parses_and_is_never_written_over_a_file(tmp_path, capsys):
    assert main(["select-motor", "--example"]) == 0
    text = capsys.readouterr().out
    path = tmp_path / "select_motor.toml"
    assert main(["select-motor", "--example", str(path)]) == 0
    assert path.read_text() == text
    kw = cli.load_selection(path)  # every key of the example is understood
    assert kw["catalogue"] == isl.MotorCatalogue.example()
    assert kw["targets"] == {"dwell_right": (0.019, None), "period": (None, 0.105)}
    assert main(["select-motor", "--example", str(path)]) == 2
    assert "exists" in _error_line(capsys)


@pytest.mark.parametrize(
    "old, new, where",
    [
        ('criterion = "price"', 'criterion = "prize"', "[study] criterion (line 5)"),
        ('crank_speed = "600 rpm"', 'crank_speed = "600 mm"', "[study] crank_speed (line 4)"),
        ("gear_ratios = [1, 5]", "gear_ratios = [1, -5]", "[study] gear_ratios (line 3)"),
        ('catalogue = "motors.csv"', 'catalogue = "nope.csv"', "[study] catalogue (line 2)"),
        ("dwell_right =", "dwell_rite =", "[targets] dwell_rite (line 8)"),
        ("t_end = 10.0", "t_ende = 10.0", "[options] t_ende (line 11)"),
    ],
)
def test_a_config_mistake_is_one_line_at_its_key(tmp_path, capsys, old, new, where):
    path = _write(tmp_path, CONFIG.replace(old, new))
    assert main(["select-motor", str(path), "--no-progress"]) == 2
    line = _error_line(capsys)
    assert f"{path}: {where}" in line


def test_a_bad_catalogue_row_is_one_line_naming_its_row_and_column(tmp_path, capsys):
    path = _write(tmp_path, catalogue=CATALOGUE.replace(",0.4,0.05,", ",0.4,-0.05,"))
    assert main(["select-motor", str(path), "--no-progress"]) == 2
    line = _error_line(capsys)
    assert "motors.csv: line 2 (motor 'DC-paper'), column 'la': la=-0.05 must be > 0" in line


def test_the_example_runs_as_it_is(tmp_path, capsys):
    path = tmp_path / "ex.toml"
    path.write_text(cli.example(), encoding="utf-8")
    assert main(["select-motor", str(path), "--no-progress"]) == 0
    out = capsys.readouterr().out
    table = pd.read_csv(tmp_path / "ex_table.csv", keep_default_na=False)
    assert len(table) == len(isl.MotorCatalogue.example()) * 6
    assert table["passes"].any() and "best by torque_cont" in out
