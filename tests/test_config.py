"""The one TOML reader (islider_rs._config): line numbers of tables and keys,
one-line errors naming the file, key and line, did-you-mean, the drive
table, the run options, non-UTF-8 files, tomllib or tomli; and that
``islider simulate --config`` and ``islider sweep CONFIG`` both use it."""

import sys
import types

import pytest

import islider_rs as isl
from islider_rs import _config
from islider_rs._config import ConfigError, read_config, read_drive, read_options, read_params
from islider_rs.cli import main
from islider_rs.sweeps import load_config, run_config


def _cfg(tmp_path, text, name="run.toml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return read_config(p)


def _error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("islider: error: ")
    return lines[0]


TEXT = """\
# a comment
scheduler = "tcp://x:1"

[grid]
d = [0.15, 0.16]
"e" = { start = 0.06, stop = 0.08, num = 3 }
ms = [
  0.3,
  0.5,
]
[ base ]   # spaces and a comment
k = 50.0
note = '''
mu = 1
'''
mu = 0.2
[drive.extra]
x = 1
"""


def test_every_table_and_key_has_its_line(tmp_path):
    cfg = _cfg(tmp_path, TEXT)
    assert cfg.line(None, "scheduler") == 2
    assert cfg.line("grid", None) == 4
    assert cfg.line("grid", "d") == 5
    assert cfg.line("grid", "e") == 6  # a quoted key
    assert cfg.line("grid", "ms") == 7  # a multi-line array
    assert cfg.line("base", None) == 11
    assert cfg.line("base", "k") == 12
    assert cfg.line("base", "mu") == 16  # not the line inside the multi-line string
    assert cfg.line("drive", "extra") == 17  # [drive.extra] sets key extra of [drive]
    assert cfg.line("drive.extra", "x") == 18
    assert cfg.line("grid", "nothing") is None
    path = str(tmp_path / "run.toml")
    assert cfg.where("grid", "d") == f"{path}: [grid] d (line 5)"
    assert cfg.where("grid") == f"{path}: [grid] (line 4)"
    assert cfg.where(None, "scheduler") == f"{path}: scheduler (line 2)"
    assert cfg.where(None, "base") == f"{path}: [base] (line 11)"
    err = cfg.error("grid", "d", "bad\n  value")
    assert isinstance(err, ValueError) and str(err) == f"{path}: [grid] d (line 5): bad value"


def test_unknown_tables_and_keys_suggest_the_closest(tmp_path):
    cfg = _cfg(tmp_path, "[grdi]\nd = 1\n")
    with pytest.raises(
        ConfigError, match=r"\[grdi\] \(line 1\): unknown table 'grdi' \(did you mean 'grid'\?\)"
    ):
        cfg.check_top(("grid", "base"))
    cfg = _cfg(tmp_path, "[base]\nkk = 1\n")
    with pytest.raises(
        ConfigError, match=r"\[base\] kk \(line 2\): unknown parameter 'kk' \(did you mean 'k'\?\)"
    ):
        read_params(cfg, "base")
    cfg = _cfg(tmp_path, "[options]\ncylindre = 'spring'\n")
    with pytest.raises(
        ConfigError, match=r"\[options\] cylindre \(line 2\): .*did you mean 'cylinder'"
    ):
        read_options(cfg)
    cfg = _cfg(tmp_path, "grid = 3\n")
    with pytest.raises(ConfigError, match=r"grid \(line 1\): must be a table \[grid\]"):
        cfg.check_top(("grid",))


def test_values_are_converted_not_judged(tmp_path):
    cfg = _cfg(
        tmp_path,
        "[base]\nk = 50\n[options]\nt_end = 2\ncylinder = 'spring'\nlocate_events = false\n"
        "threads = 3\n",
    )
    assert read_params(cfg, "base") == {"k": 50.0}
    run, more = read_options(cfg, extra={"threads": "integer"})
    assert run == {"t_end": 2.0, "cylinder": "spring", "locate_events": False}
    assert more == {"threads": 3}
    # the reader converts types; whether a value is allowed is the core's say
    cfg = _cfg(tmp_path, "[options]\ncylinder = 'air'\nt_end = -1.0\n")
    run, _ = read_options(cfg)
    assert run == {"cylinder": "air", "t_end": -1.0}
    for text, pattern in [
        ("[options]\nt_end = 'x'\n", r"\[options\] t_end \(line 2\): must be a real number"),
        ("[options]\nlocate_events = 1\n", r"locate_events \(line 2\): must be true or false"),
        ("[options]\ncylinder = 3\n", r"cylinder \(line 2\): must be a string"),
    ]:
        with pytest.raises(ConfigError, match=pattern):
            read_options(_cfg(tmp_path, text))


def test_errors_of_the_core_land_on_their_key(tmp_path):
    cfg = _cfg(tmp_path, "[options]\ndt = 1e-3\n\nt_end = -1.0\n")
    run, _ = read_options(cfg)
    with pytest.raises(isl.DesignError) as ei:
        isl.RunOptions(**run)
    err = cfg.error_at(ei.value, ("options",))
    assert str(err).endswith("[options] t_end (line 4): t_end=-1 must be > 0")
    # a parameter no table sets (a default): blamed on the file, not on a
    # table that does not hold it (issue 13: "[grid] dt" for a default dt)
    cfg = _cfg(tmp_path, "[options]\ndt = 1e-3\n")
    exc = isl.DesignError("x")
    exc.param = "d"
    msg = str(cfg.error_at(exc, ("options",)))
    assert msg.endswith("run.toml: x") and "[options]" not in msg


def test_the_drive_table_is_read_once(tmp_path):
    kind, fields = read_drive(_cfg(tmp_path, "[drive]\nkind = 'constant'\nomega = 8\n"))
    assert (kind, fields) == ("constant", {"omega": 8.0})
    assert _config.make_drive(kind, fields) == isl.ConstantSpeed(omega=8.0)
    assert _config.make_drive(None, {}) == isl.DcMotor()
    assert read_drive(_cfg(tmp_path, "vt = 1\n")) == (None, {})  # no [drive] table
    # without a kind: any drive's field (which drive takes it is decided later)
    assert read_drive(_cfg(tmp_path, "[drive]\nomega = 8\n")) == (None, {"omega": 8.0})
    for text, pattern in [
        ("[drive]\nkind = 'ac'\n", r"\[drive\] kind \(line 2\): unknown drive kind 'ac'"),
        ("[drive]\nkind = 'dc'\nomega = 3\n", r"omega \(line 3\): kind = 'dc': unknown drive"),
        ("[drive]\nomgea = 3\n", r"omgea \(line 2\): .*did you mean 'omega'"),
    ]:
        with pytest.raises(ConfigError, match=pattern):
            read_drive(_cfg(tmp_path, text))


def test_missing_and_non_utf8_files_are_named(tmp_path):
    with pytest.raises(ConfigError, match=r"nothing\.toml: no such file"):
        read_config(tmp_path / "nothing.toml")
    bad = tmp_path / "latin1.toml"
    bad.write_bytes("[base]\nk = 1.0  # Federkonstante in N/m, für später\n".encode("latin-1"))
    with pytest.raises(ConfigError, match=r"latin1\.toml: not a UTF-8 text file") as ei:
        read_config(bad)
    assert "\n" not in str(ei.value)
    with pytest.raises(ValueError, match=r"latin1\.toml: not a UTF-8"):
        run_config(bad, progress=False)


def test_non_utf8_config_is_a_one_line_cli_error(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.toml").write_bytes(b"[params]\nd = 0.15 # \xff\n")
    assert main(["simulate", "--config", "bad.toml", "--no-plot", "--no-series"]) == 2
    assert "bad.toml: not a UTF-8 text file" in _error_line(capsys)
    assert main(["sweep", "bad.toml", "--no-progress"]) == 2
    assert "bad.toml: not a UTF-8 text file" in _error_line(capsys)


def test_tomllib_or_tomli_by_python_version(monkeypatch):
    import tomllib

    assert _config._toml() is tomllib
    fake = types.ModuleType("tomli")
    monkeypatch.setattr(sys, "version_info", (3, 10, 12, "final", 0))
    monkeypatch.setitem(sys.modules, "tomli", fake)
    assert _config._toml() is fake
    monkeypatch.setitem(sys.modules, "tomli", None)  # not installed
    with pytest.raises(ConfigError, match="needs tomli"):
        _config._toml()


def test_simulate_and_sweep_read_the_same_tables_the_same_way(tmp_path, monkeypatch, capsys):
    """The same mistakes in a simulate config and a sweep config give the
    same message at the same key and line."""
    monkeypatch.chdir(tmp_path)
    for body, words in [
        ("[base]\nkk = 3\n", ["[base] kk (line 4)", "did you mean 'k'"]),
        ("[drive]\nkind = 'dc'\nomega = 3\n", ["[drive] omega (line 5)", "kind = 'dc'"]),
        ("[drive]\nra = -1.0\n", ["[drive] ra (line 4)", "ra=-1 must be > 0"]),
        ("[options]\nimpact = 'soft'\n", ["[options] impact (line 4)", "unknown choice 'soft'"]),
        ("[options]\nt_ned = 1.0\n", ["[options] t_ned (line 4)", "did you mean 't_end'"]),
    ]:
        text = "[grid]\nd = [0.15]\n" + body
        (tmp_path / "one.toml").write_text(text.replace("[grid]\nd = [0.15]\n", "\n\n"))
        assert main(["simulate", "--config", "one.toml", "--no-plot", "--no-series"]) == 2
        one = _error_line(capsys)
        (tmp_path / "many.toml").write_text(text)
        assert main(["sweep", "many.toml", "--no-progress"]) == 2
        many = _error_line(capsys)
        for w in words:
            assert w in one, one
            assert w in many, many
        # the same words (a sweep allows more [options] keys: threads, chunk_size, ...)
        assert (
            one.split("one.toml: ")[1].split("; the")[0]
            == many.split("many.toml: ")[1].split("; the")[0]
        )


def test_load_config_gives_one_options_object(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(
        "[grid]\nd = [0.15, 0.16]\n[options]\nt_end = 0.2\ncylinder = 'hooke'\nthreads = 2\n"
    )
    kw = load_config(p)
    assert kw["options"] == isl.RunOptions(t_end=0.2, cylinder="hooke")
    assert kw["threads"] == 2 and "t_end" not in kw
    p.write_text("[grid]\nd = [0.15]\n")
    assert load_config(p)["options"] == isl.RunOptions(t_end=1.0)  # a sweep's default t_end


def test_drive_kind_is_the_cores_name(tmp_path):
    # the config takes the core's drive kinds (isl.CHOICES["drive"]) and the old "constant"
    import islider_rs as isl
    from islider_rs import _config

    assert set(isl.CHOICES["drive"]) <= set(_config.DRIVES)
    assert _config.DRIVES["constant_speed"] is _config.DRIVES["constant"] is isl.ConstantSpeed
