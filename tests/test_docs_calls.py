"""What the docs show a user typing works as they show it (issue 29: the
docs' ``charts.run_chart(r, out=...)`` raised "'module' object is not
callable"; ``MotorLimits(torque_rms=...)`` was a bare TypeError; an empty
batch raised where numpy returns empty arrays)."""

import re
from pathlib import Path

import numpy as np
import pytest

import islider_rs as isl
from islider_rs import charts

DOCS = Path(__file__).parents[1] / "docs"


def _documented_chart_calls() -> set[str]:
    text = "\n".join(p.read_text() for p in [*DOCS.glob("*.md"), DOCS.parent / "README.md"])
    return set(re.findall(r"\bcharts\.([a-z_]+)\(", text))


def test_every_chart_function_the_docs_call_is_a_function():
    names = _documented_chart_calls()
    assert {"run_chart", "run_figure", "mechanism", "animate"} <= names
    for name in names:
        obj = getattr(charts, name)
        assert callable(obj) and not isinstance(obj, type(charts)), name


def test_run_chart_as_the_docs_show_it(tmp_path):
    r = isl.simulate(isl.Params(), isl.ConstantSpeed(4.0), 4 * np.pi / 4.0, dt=1e-3)
    paths = charts.run_chart(r, out=tmp_path / "run")
    assert [Path(p).name for p in paths] == ["run.png", "run.svg"]
    assert all(Path(p).stat().st_size > 0 for p in paths)


def test_a_metric_given_as_a_motor_limit_names_the_limit():
    with pytest.raises(
        TypeError, match=r"'torque_cont' is checked against; give MotorLimits\(torque_cont"
    ):
        isl.MotorLimits(torque_rms=10.0)
    with pytest.raises(TypeError, match="did you mean 'speed_max'"):
        isl.MotorLimits(speed_mx=10.0)
    assert isl.MotorLimits(torque_cont=10.0).torque_cont == 10.0  # the fields still work


def test_an_empty_batch_is_empty_arrays():
    """numpy's convention: an empty design array broadcasts (with length-1
    columns too) to an empty batch, not an error."""
    out = isl.simulate_batch(isl.Params(), {"d": [], "e": [0.07]}, isl.ConstantSpeed(4.0), 0.5)
    for name in isl.METRICS:
        assert out[name].shape == (0,), name
    assert out["status"].shape == (0,)
    with pytest.raises(ValueError, match="does not broadcast"):
        isl.simulate_batch(isl.Params(), {"d": [], "e": [0.07, 0.06]}, isl.ConstantSpeed(4.0), 0.5)
    rec = isl.simulate_batch(
        isl.Params(), {"d": np.array([])}, isl.ConstantSpeed(4.0), 0.5, record=["omega"]
    )
    assert rec["record"]["omega"].shape[0] == 0
