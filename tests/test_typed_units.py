"""Units wherever a value is typed (issue 29): the tolerance TOML's
tolerances and spec, ``islider chart --sel "e=86.65 mm"`` and a chart's
``sel``, the spec of ``tolerance``; each gives the SI value pint's
conversion gives."""

import numpy as np
import pytest
import xarray as xr

import islider_rs as isl
from islider_rs.charts.sweep_charts import select_nearest
from islider_rs.cli import study_config
from islider_rs.cli.commands import _sel_value
from islider_rs.cli.parser import CliError
from islider_rs.studies.sampling import tolerance_widths
from islider_rs.studies.tolerance import check_spec

TOML = """
[tolerances]
l1 = "0.05 mm"
d = 1e-4
e = "1%"

[spec]
dwell_right = ["29.95 ms", "0.3 s"]
current_rms = [0, 45]
"""


def test_tolerance_toml_takes_units_in_tolerances_and_spec(tmp_path):
    path = tmp_path / "tol.toml"
    path.write_text(TOML)
    kw = study_config.load_tolerance(path)
    widths = tolerance_widths(kw["p"], kw["tolerances"])
    assert widths["l1"] == pytest.approx(0.05e-3, rel=1e-15)
    assert widths["d"] == 1e-4
    assert widths["e"] == pytest.approx(0.01 * kw["p"].e, rel=1e-15)
    assert kw["spec"]["dwell_right"] == (pytest.approx(0.02995, rel=1e-15), 0.3)
    assert kw["spec"]["current_rms"] == (0.0, 45.0)


def test_a_wrong_unit_in_the_toml_names_the_key(tmp_path):
    path = tmp_path / "tol.toml"
    path.write_text(TOML.replace('"29.95 ms"', '"29.95 mm"'))
    with pytest.raises(ValueError, match=r"dwell_right.*wrong unit"):
        study_config.load_tolerance(path)


def test_the_api_spec_and_tolerances_take_quantities():
    import pint

    q = pint.UnitRegistry().Quantity
    assert check_spec({"dwell_right": (q(29.95, "ms"), "30.05 ms")}) == {
        "dwell_right": (pytest.approx(0.02995, rel=1e-15), pytest.approx(0.03005, rel=1e-15))
    }
    w = tolerance_widths(isl.Params(), {"l2": q(50, "um")})
    assert w["l2"] == pytest.approx(5e-5, rel=1e-15)
    with pytest.raises(ValueError, match="a share such as '5%'"):
        tolerance_widths(isl.Params(), {"l2": "0.05 kg"})


def test_chart_sel_takes_a_parameter_with_its_unit():
    ds = xr.Dataset(
        {"dwell_right": (("d", "e"), np.arange(6.0).reshape(2, 3))},
        coords={"d": [0.15, 0.16], "e": [0.0866, 0.0867, 0.09]},
    )
    a, _ = select_nearest(ds, {"e": "86.65 mm"})
    b, _ = select_nearest(ds, {"e": 0.08665})
    assert float(a["e"]) == float(b["e"])
    assert _sel_value("e", "86.65 mm") == pytest.approx(0.08665, rel=1e-15)
    assert _sel_value("e", "0.08665") == 0.08665
    with pytest.raises(CliError, match="--sel: e='86.65 kg' has the wrong unit"):
        _sel_value("e", "86.65 kg")
