"""Target maps: the designs that meet two dwell targets at constant speed
are where the closed-form inverse (design_stops) puts them; on a sweep,
constructed linear fields cross where the algebra says; the figure opens
as an image of its size; bad targets are clear errors."""

import numpy as np
import pytest
import xarray as xr
from PIL import Image

import islider_rs as isl
from islider_rs import charts

P = isl.Params()


def test_kinematic_crossing_is_the_closed_form_inverse():
    # the paper's dwell times at 4 rad/s: the crossing is the paper's (d, e)
    right, left = isl.dwell_angles(P)
    omega = 4.0
    g = charts.target_grid(P, {"dwell_right": right / omega, "dwell_left": left / omega})
    (cross,) = charts.target_intersections(g)
    assert cross == pytest.approx((P.d, P.e), abs=5e-5)  # grid step 1.4 mm, linear between


def test_targets_with_units_at_600_rpm():
    omega = 600 * 2 * np.pi / 60
    drive = isl.ConstantSpeed(omega=omega)
    g = charts.target_grid(
        P, {"dwell_right": "25 ms", "dwell_left": "35 ms"}, drive=drive, resolution=241
    )
    assert g["targets"] == {"dwell_right": 0.025, "dwell_left": 0.035}
    want = isl.design_stops(omega * 0.025, omega * 0.035, l1=P.l1, l2=P.l2, l3=P.l3, ls=P.ls)
    crossings = charts.target_intersections(g)
    assert len(crossings) == 1
    assert crossings[0] == pytest.approx(want, abs=5e-5)


def _linear_sweep(n: int) -> xr.Dataset:
    """A constructed 'sweep': dwell_right = 0.1 + d − 2e, dwell_left = 0.2 − d + e."""
    d = np.linspace(0.14, 0.18, n)
    e = np.linspace(0.05, 0.09, n)
    dd, ee = np.meshgrid(d, e, indexing="ij")
    return xr.Dataset(
        {
            "dwell_right": (("d", "e"), 0.1 + dd - 2 * ee),
            "dwell_left": (("d", "e"), 0.2 - dd + ee),
            "status": (("d", "e"), np.zeros(dd.shape, dtype=np.int32)),
        },
        coords={"d": d, "e": e},
        attrs={"drive": "DcMotor", "drive_vt": 60.0, "cylinder": "pneumatic", "impact": "plastic"},
    )


def test_sweep_crossing_of_constructed_fields(tmp_path):
    ds = _linear_sweep(5)
    # 0.1 + d − 2e = 0.12 and 0.2 − d + e = 0.11: two lines crossing at (0.16, 0.07)
    a = np.array([[1.0, -2.0], [-1.0, 1.0]])
    want = np.linalg.solve(a, [0.12 - 0.1, 0.11 - 0.2])
    g = charts.target_grid(ds, {"dwell_right": 0.12, "dwell_left": 0.11})
    assert g["kind"] == "sweep" and g["n"] == 25
    (cross,) = charts.target_intersections(g)
    np.testing.assert_allclose(cross, want, atol=1e-12)  # linear fields: exact
    png, _ = charts.target_map(
        ds, {"dwell_right": 0.12, "dwell_left": 0.11}, design=tuple(want), out=tmp_path / "t"
    )
    with Image.open(png) as im:
        assert im.size == (1170, 990)


def test_target_map_image(tmp_path):
    png, svg = charts.target_map(P, out=tmp_path / "k", drive=isl.ConstantSpeed(omega=62.83))
    with Image.open(png) as im:
        assert im.size == (1170, 990)
    assert svg.endswith(".svg")


def test_bad_targets():
    with pytest.raises(isl.UnknownNameError, match="dwell_right"):
        charts.target_grid(P, {"dwell_rigth": 0.1})
    with pytest.raises(ValueError, match="dwell_right.*kg"):
        charts.target_grid(P, {"dwell_right": "25 kg"})
    with pytest.raises(ValueError, match='did you mean "25 ms"'):
        charts.target_grid(P, {"dwell_right": "25 s"})
    with pytest.raises(TypeError, match="ConstantSpeed"):
        charts.target_grid(P, {"dwell_right": 0.3}, drive=isl.DcMotor())
    with pytest.raises(ValueError, match="not kinematic"):
        charts.target_grid(P, {"current_rms": 3.0})
    with pytest.raises(TypeError, match="mapping"):
        charts.target_grid(P, [0.1, 0.2])
