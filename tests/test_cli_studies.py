"""islider tolerance|sensitivity|optimize: the example configs run as they
are and write what they say, the results equal the API's on the same
config, and a mistake in a config is one line naming the key and its line."""

import re

import numpy as np
import pytest

import islider_rs as isl
from islider_rs.cli import main
from islider_rs.cli import study_config as config
from islider_rs.cli import study_examples as examples

KINDS = ("tolerance", "sensitivity", "optimize")


def _error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("islider: error: ")
    assert "Traceback" not in err
    return lines[0]


def _fast(text: str) -> str:
    """The example, smaller: constant speed and few designs."""
    text = re.sub(r'kind = "dc".*\n', 'kind = "constant_speed"\nomega = 4.0\n', text)
    text = re.sub(r"vt = 60.0.*\n", "", text)
    text = re.sub(r"t_end = 4.0.*\n", "t_end = 3.15\n", text)
    text = re.sub(r'until = "settled".*\n', "", text)
    text = re.sub(r"n = \d+", "n = 32", text)
    return re.sub(r"metrics = \[.*\]", 'metrics = ["dwell_right"]', text)  # one chart


@pytest.mark.parametrize("kind", KINDS)
def test_example_prints_and_parses(kind, capsys, tmp_path):
    assert main([kind, "--example"]) == 0
    text = capsys.readouterr().out
    path = tmp_path / f"{kind}.toml"
    assert main([kind, "--example", str(path)]) == 0
    assert path.read_text() == text
    getattr(config, f"load_{kind}")(path)  # every key of the example is understood
    assert main([kind, "--example", str(path)]) == 2  # never overwrites
    assert "exists" in _error_line(capsys)


def test_tolerance_example_runs_and_equals_the_api(tmp_path, capsys):
    path = tmp_path / "tol.toml"
    path.write_text(_fast(examples.example("tolerance")))
    assert main(["tolerance", str(path), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "yield" in out
    for f in ("tol.zarr", "tol_summary.csv", "tol_histograms.png", "tol_variance_share.png"):
        assert (tmp_path / f).exists(), f
    kw = config.load_tolerance(path)
    kw.pop("cfg"), kw.pop("charts")
    res = isl.tolerance(**kw, progress=False)
    stored = isl.open_store(tmp_path / "tol.zarr")
    assert np.array_equal(stored["dwell_right"].values, res.samples["dwell_right"].values)
    assert f"yield {res.yield_fraction:.4%}" in out


def test_sensitivity_and_optimize_examples_run(tmp_path, capsys):
    for kind in ("sensitivity", "optimize"):
        path = tmp_path / f"{kind}.toml"
        path.write_text(_fast(examples.example(kind)))
        assert main([kind, str(path), "--no-progress", "--out", str(tmp_path / kind)]) == 0
    out = capsys.readouterr().out
    assert "not differentiable" in out and "on the front" in out
    assert (tmp_path / "sensitivity_tornado_dwell_right.png").exists()
    assert (tmp_path / "optimize_front.png").exists()
    front = isl.open_store(tmp_path / "optimize.zarr", group="front")
    assert (front["current_peak"].values <= 60.0).all()
    # both stores verify: the sensitivity's written whole, the optimisation's
    # groups added under its lock, inside the checksums
    from islider_rs.store import StoreDamagedError, verify_store

    sen = isl.open_store(tmp_path / "sensitivity.zarr")
    assert set(sen.data_vars) == {"derivative", "error", "elasticity", "note", "value"}
    found = verify_store(tmp_path / "optimize.zarr")
    assert found.ok and found.groups == ["evaluations", "front"], found
    assert not (tmp_path / "optimize.zarr.lock").exists()
    for store, var in (("optimize.zarr", "front/current_peak"), ("sensitivity.zarr", "value")):
        chunk = next(p for p in (tmp_path / store / var).iterdir() if not p.name.startswith("."))
        chunk.write_bytes(chunk.read_bytes()[:-1] + bytes([chunk.read_bytes()[-1] ^ 1]))
        with pytest.raises(StoreDamagedError, match=re.escape(str(chunk))):
            isl.open_store(tmp_path / store)


@pytest.mark.parametrize(
    "kind, table, line, text",
    [
        ("tolerance", "[tolerances]\ndd = 0.1e-3\n", "[tolerances] dd (line 2)", "dd"),
        ("tolerance", '[tolerances]\nk = "5 kg"\n', "[tolerances] k (line 2)", "5%"),
        ("tolerance", "[tolerances]\nd = 1e-4\n[spec]\ndwell_right = [0.3, 0.2]\n",
         "[spec] dwell_right (line 4)", "lo <= hi"),
        ("tolerance", '[tolerances]\nd = 1e-4\n[study]\ndist = "gauss"\n',
         "[study] dist (line 4)", "gauss"),
        ("sensitivity", '[study]\nnames = ["d"]\nrel_stp = 1e-4\n', "[study] rel_stp (line 3)",
         "rel_step"),
        ("optimize", '[objectives]\ndwell_right = "maximise"\n[bounds]\nd = [0.15, 0.17]\n',
         "[objectives] dwell_right (line 2)", "maximise"),
        ("optimize", '[objectives]\ndwell_right = "max"\n[bounds]\nd = [0.17, 0.15]\n',
         "[bounds] d (line 4)", "lo < hi"),
        ("optimize", '[objectives]\ndwell_right = "max"\n[bounds]\nd = [0.15, 0.17]\n'
         '[motor]\ntorque_peek = 1.0\n', "[motor] torque_peek (line 6)", "torque_peak"),
        ("optimize", '[objectives]\ndwell_right = "max"\n[bounds]\nd = [0.15, 0.17]\n'
         "[base]\nk = -1.0\n", "[base] k (line 6)", "k=-1"),
    ],
)  # fmt: skip
def test_config_errors_name_the_key_and_line(kind, table, line, text, tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(table)
    assert main([kind, str(path), "--no-progress"]) == 2
    msg = _error_line(capsys)
    assert line in msg and text in msg, msg


def test_missing_config_is_one_line(tmp_path, capsys):
    assert main(["optimize", str(tmp_path / "none.toml")]) == 2
    assert "no such file" in _error_line(capsys)
    assert main(["sensitivity"]) == 2
    assert "--example" in _error_line(capsys)
