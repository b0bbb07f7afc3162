"""The islider command line: reproduce, simulate, errors and help."""

import csv

import numpy as np
import pytest
from matplotlib.image import imread

import islider_rs as isl
from islider_rs.cli import main


def _error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("islider: error: ")
    assert "Traceback" not in err
    return lines[0]


def test_reproduce(tmp_path, capsys):
    out = tmp_path / "rep"
    assert main(["reproduce", "--out", str(out), "--quick"]) == 0
    assert (out / "fig5.png").stat().st_size > 0
    assert (out / "table.csv").stat().st_size > 0
    assert "critical angle" in capsys.readouterr().out


def test_simulate_writes_csv_and_png(tmp_path, capsys):
    series, plot = tmp_path / "run" / "s.csv", tmp_path / "run" / "s.png"
    rc = main(
        [
            "simulate",
            "--t-end",
            "0.3",
            "--dt",
            "1e-3",
            "--d",
            "0.15",
            "--series",
            str(series),
            "--plot",
            str(plot),
        ]
    )
    assert rc == 0
    out = capsys.readouterr().out
    assert "omega_mean" in out and "dwell_right" in out
    with open(series, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == list(isl.SERIES)
    assert len(rows) - 1 == 301  # t = 0, 1 ms, ..., 0.3 s
    ref = isl.simulate(isl.Params(d=0.15), isl.DcMotor(), 0.3, dt=1e-3)
    assert float(rows[-1][2]) == ref.omega[-1]
    img = imread(plot)
    assert img.ndim == 3 and img.shape[0] > 300


def test_simulate_config_and_overrides(tmp_path, capsys):
    cfg = tmp_path / "one.toml"
    cfg.write_text(
        '[params]\nd = 0.5\nk = 50\n\n[drive]\nkind = "constant"\nomega = 8.0\n\n'
        '[options]\ndt = 1e-3\ncylinder = "spring"\n'
    )
    series = tmp_path / "c.csv"
    # the command line wins over the config (d = 0.5 would be infeasible)
    rc = main(
        [
            "simulate",
            "--config",
            str(cfg),
            "--d",
            "0.15",
            "--series",
            str(series),
            "--no-plot",
            "--json",
        ]
    )
    assert rc == 0
    out = capsys.readouterr().out
    assert '"omega_mean": 8.0' in out
    with open(series, newline="") as f:
        n = sum(1 for _ in f) - 1
    assert n == 1572  # two revolutions at 8 rad/s, dt = 1 ms: t_end = pi/2


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["simulate", "--dd", "0.1"], ["--dd", "--d"]),
        (["simulate", "--d", "abc"], ["--d", "abc"]),
        (["simulate", "--d", "0.5", "--no-plot", "--no-series"], ["--d", "d=0.5"]),
        (["simulate", "--cylinder", "air"], ["--cylinder", "air"]),
        (["simulate", "--drive", "constant", "--vt", "30"], ["--vt", "constant"]),
        (["simulate", "--dt", "0", "--no-plot", "--no-series"], ["--dt", "dt=0"]),
        (["simulate", "--drive", "pm", "--no-plot", "--no-series"], ["PmServo", "iq"]),
        (["simulate", "--plot", "x.foo"], ["--plot"]),
        (["simulate", "--config", "missing.toml"], ["missing.toml"]),
        (["reproduce", "--qick"], ["--qick", "--quick"]),
        (["chart", "missing.zarr"], ["missing.zarr"]),
        (["frob"], ["frob"]),
    ],
)
def test_user_errors_give_one_line_and_exit_2(argv, words, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    line = _error_line(capsys)
    for w in words:
        assert w in line, line


def test_parquet_without_pyarrow_is_a_clear_error(tmp_path, monkeypatch, capsys):
    import islider_rs.cli.simulate as simulate_cmd

    monkeypatch.setattr(simulate_cmd.importlib.util, "find_spec", lambda name: None)
    assert main(["simulate", "--series", str(tmp_path / "s.parquet")]) == 2
    line = _error_line(capsys)
    assert "--series" in line and "pyarrow" in line
    assert not (tmp_path / "s.parquet").exists()


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("[params]\nd = 0.15\nkk = 3\n", ["[params] kk", "line 3", "'k'"]),
        ('[params]\nd = "x"\n', ["[params] d", "line 2", "real number"]),
        ("[params]\nd = 0.15\n[options\n", ["invalid TOML", "line 3"]),
        ("[param]\nd = 0.15\n", ["[param]", "line 1", "did you mean 'params'"]),
        ("[params]\n\nd = 0.5\n", ["[params] d", "line 3", "d=0.5"]),
        ('[drive]\nkind = "dc"\nomega = 3\n', ["[drive] omega", "line 3", "'dc'"]),
        ('[drive]\nkind = "ac"\n', ["[drive] kind", "line 2", "'ac'"]),
        ('[options]\nimpact = "soft"\n', ["[options] impact", "line 2", "'soft'", "plastic"]),
        ("[options]\nt_end = -1\n", ["[options] t_end", "line 2", "t_end=-1"]),
        ("[params]\nd = 1" + "0" * 5000 + "\n", ["integer of thousands of digits"]),
    ],
)
def test_config_errors_name_the_key_and_line(text, words, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.toml").write_text(text)
    assert main(["simulate", "--config", "bad.toml"]) == 2
    line = _error_line(capsys)
    assert "bad.toml" in line
    for w in words:
        assert w in line, line


# typed text the fuzz campaign found pint evaluating or misreading, and more
BAD_TYPED = [
    "1/0 m",
    "()",
    "(1 m",
    "10**400 mm",
    "1,5 mm",
    "1 m; 2",
    "1e400 mm",
    "1e-400 m",
    "nan",
    "1 mm**9**9",
    "x" * 100,
    "",
    "\x00",
]


@pytest.mark.parametrize("text", BAD_TYPED)
def test_bad_typed_values_are_one_line_and_exit_2(text, capsys):
    for option in ("--d", "--omega", "--t-end"):  # a parameter, a drive field, a run option
        assert main(["simulate", option, text]) == 2
        line = _error_line(capsys)
        assert f"argument {option}: {option[2:].replace('-', '_')}" in line, line
        assert len(line) <= 300 + len("islider: error: argument --t-end: "), line


@pytest.mark.parametrize("text", BAD_TYPED)
def test_bad_typed_values_in_a_config_are_one_line_at_their_key(text, tmp_path, capsys):
    for table, key in (("params", "d"), ("options", "dt")):
        cfg = tmp_path / "bad.toml"
        value = text.replace("\\", "\\\\").replace("\x00", "\\u0000")
        cfg.write_text(f'[{table}]\n{key} = "{value}"\n')
        assert main(["simulate", "--config", str(cfg)]) == 2
        assert f"[{table}] {key} (line 2)" in _error_line(capsys)


def test_a_tower_of_powers_is_refused_at_once():
    """pint computed 9**9**9 exactly: the command hung. A subprocess, so that
    a hang would end at the timeout, not hold the test run."""
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-m", "islider_rs.cli", "simulate", "--d", "9**9**9 mm"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    lines = out.stderr.strip().splitlines()
    assert out.returncode == 2 and len(lines) == 1, out.stderr
    assert "'**9**9 mm' is not a unit" in lines[0]


@pytest.mark.parametrize(
    "argv",
    [
        ["--help"],
        ["reproduce", "--help"],
        ["simulate", "--help"],
        ["sweep", "--help"],
        ["chart", "--help"],
        ["animate", "--help"],
    ],
)
def test_help(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "usage: islider" in out


def test_simulate_help_lists_units(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    for text in (
        "--l1 VALUE crank OA length [m]",
        "[kg]",
        "[N/m]",
        "[m/s^2]",
        "--vt VALUE",
        "[V]",
        "[rad/s]",
        "[N m/A]",
        "--t-end VALUE end time of the run [s]",
        "--mu VALUE slider friction coefficient [-]",
        "--cylinder {pneumatic,spring,hooke,pressure}",
        "--iq-max",
    ):
        assert text in out, text


def test_run_options_reach_the_core_as_one_object(tmp_path, capsys):
    import json

    args = ["simulate", "--t-end", "0.3", "--dt", "1e-3", "--no-plot", "--no-series", "--json"]
    assert main([*args, "--no-locate-events"]) == 0
    got = json.loads(capsys.readouterr().out)
    ref = isl.simulate(isl.Params(), isl.DcMotor(), 0.3, dt=1e-3, locate_events=False)
    assert got["dwell_right"] == ref.metrics["dwell_right"]


def test_module_entry_point():
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-m", "islider_rs.cli", "--help"], capture_output=True, text=True
    )
    assert out.returncode == 0 and "usage: islider" in out.stdout


def test_simulate_writes_nothing_unless_asked(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    argv = ["simulate", "--drive", "constant", "--omega", "20", "--t-end", "1", "--dt", "1e-3"]
    assert main(argv) == 0
    assert list(tmp_path.iterdir()) == []
    assert main([*argv, "--out", "res"]) == 0
    assert sorted(p.name for p in (tmp_path / "res").iterdir()) == ["series.csv", "simulate.png"]
    from PIL import Image

    with Image.open(tmp_path / "res" / "simulate.png") as im:
        assert im.size == (1140, 1080)  # 9.5 x 9 in at 120 dpi
    out = capsys.readouterr().out
    assert "res/series.csv" in out and "res/simulate.png" in out


def test_simulate_table_in_display_units(capsys):
    argv = ["simulate", "--drive", "constant", "--omega", "4", "--dt", "1e-3"]
    assert main(argv) == 0
    design = {ln.split()[0]: ln.split() for ln in capsys.readouterr().out.splitlines() if ln}
    assert main([*argv, "--units", "si"]) == 0
    si = {ln.split()[0]: ln.split() for ln in capsys.readouterr().out.splitlines() if ln}
    # dwell at 4 rad/s: 2θ1/ω exactly (docs/model.md §7), in ms and in s
    want = isl.dwell_angles(isl.Params())[0] / 4.0
    assert design["dwell_right"][-1] == "ms" and si["dwell_right"][-1] == "s"
    assert float(design["dwell_right"][1]) == pytest.approx(want * 1e3, rel=1e-5)
    assert float(si["dwell_right"][1]) == pytest.approx(want, rel=1e-5)
    assert design["omega_mean"][-1] == "rpm"
    assert float(design["omega_mean"][1]) == pytest.approx(4.0 * 60 / (2 * np.pi), rel=1e-5)


def test_the_figure_writes_the_dwell_times_of_the_metrics():
    from islider_rs.charts.run_chart import _reported_revolution, _stays

    r = isl.simulate(isl.Params(), isl.DcMotor(), 1.0, dt=1e-3)
    t0, t1 = _reported_revolution(r)
    right = sum(b - a for a, b in _stays(r, 1, t0, t1))
    left = sum(b - a for a, b in _stays(r, 2, t0, t1))
    assert right == pytest.approx(r.metrics["dwell_right"], abs=1e-12)
    assert left == pytest.approx(r.metrics["dwell_left"], abs=1e-12)
    assert t1 - t0 == pytest.approx(r.metrics["period"], abs=1e-12)


@pytest.mark.parametrize("command", ["simulate", "animate"])
def test_help_states_the_defaults_the_command_uses(command, capsys):
    """islider simulate/animate --help: the --t-end and --until defaults it
    states for a motor are those of the run the command makes without them
    (issue 29: the help said 1.4 s and t_end; simulate ran 4 s until settled)."""
    import re

    from islider_rs.cli.parser import build_parser
    from islider_rs.cli.simulate import run_design

    with pytest.raises(SystemExit):
        main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    t_end = float(
        re.search(r"--t-end VALUE end time of the run \[s\] \(default ([\d.]+) s for dc", text)[1]
    )
    until = re.search(r"--until \{t_end,settled\} stop at.*?\(default (\w+)", text)[1]
    args = build_parser().parse_args([command, "--dt", "1e-3", "--drive", "dc"])
    r, kind = run_design(args)
    assert kind == "dc"
    assert r.options["t_end"] == t_end
    assert r.options["until"] == until
