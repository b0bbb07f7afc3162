"""The mechanism drawing: the points it draws are the core's kinematics
(loop closure, the stops, closed forms at θ = 0 and at the critical
angles), the artists sit at those points in the display units, and the
figures open as images of the size asked for."""

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

import islider_rs as isl
from islider_rs import charts
from islider_rs.charts.mechanism import LinkageDrawing

P = isl.Params()
THETA = np.radians(np.arange(0.0, 360.0, 7.5))


def test_points_are_the_kinematics_of_the_core():
    pts = charts.mechanism_points(P, THETA)
    k = isl.kinematics(P, THETA)
    np.testing.assert_array_equal(pts.D[:, 0], k["xd"])
    np.testing.assert_array_equal(pts.D[:, 1], 0.0)
    np.testing.assert_array_equal(pts.stage, k["stage"])
    np.testing.assert_allclose(pts.A, P.l1 * np.c_[np.cos(THETA), np.sin(THETA)], atol=1e-15)
    # link lengths: AB = l2, BC = x (the cylinder's current length), CD = l3
    np.testing.assert_allclose(np.linalg.norm(pts.B - pts.A, axis=1), P.l2, rtol=1e-13)
    np.testing.assert_allclose(np.linalg.norm(pts.C - pts.B, axis=1), k["x"], rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(pts.D - pts.C, axis=1), P.l3, rtol=1e-11)
    # the rod's angle: l1 sin θ = (l2 + l3 + x) sin φ (docs/model.md §1), φ > 0 above
    np.testing.assert_allclose(
        P.l1 * np.sin(THETA), (P.l2 + P.l3 + k["x"]) * np.sin(k["phi"]), atol=1e-15
    )
    assert np.all(np.sign(pts.phi[pts.A[:, 1] > 1e-9]) > 0)
    # held at a stop: D exactly there; the stops and E where the conventions put them
    held1, held2 = pts.stage == 1, pts.stage == 2
    assert held1.any() and held2.any()
    np.testing.assert_array_equal(pts.D[held1, 0], P.l1 + P.d)
    np.testing.assert_array_equal(pts.D[held2, 0], P.l1 + P.e)
    np.testing.assert_array_equal(pts.right_stop, [P.l1 + P.d, 0.0])
    np.testing.assert_array_equal(pts.left_stop, [P.l1 + P.e, 0.0])
    np.testing.assert_array_equal(pts.E, [P.l1, 0.0])


def test_closed_forms_at_zero_and_at_the_critical_angles():
    # θ = 0: A on the axis, the slider at the right stop, x = d − l2 − l3
    p0 = charts.mechanism_points(P, 0.0)
    np.testing.assert_allclose(p0.A, [P.l1, 0.0])
    assert p0.xd == P.l1 + P.d
    assert p0.x == pytest.approx(P.d - P.l2 - P.l3, abs=1e-15)
    # θ1…θ4: the cylinder at its free length ls and the slider at a stop
    crit = isl.critical_angles(P)
    pc = charts.mechanism_points(P, crit)
    np.testing.assert_allclose(pc.x, P.ls, atol=1e-12)
    np.testing.assert_allclose(pc.D[:, 0], [P.l1 + P.d, P.l1 + P.e, P.l1 + P.e, P.l1 + P.d])


@pytest.mark.parametrize(("units", "scale"), [(None, 1e3), ("si", 1.0)])
def test_the_drawing_sits_on_the_points(units, scale):
    theta = np.radians(65.0)
    fig = Figure()
    ax = fig.add_subplot()
    d = LinkageDrawing(ax, P, units=units)
    pts = charts.mechanism_points(P, theta)
    d.update(pts)
    np.testing.assert_allclose(d.crank.get_xydata(), np.array([pts.O, pts.A]) * scale)
    np.testing.assert_allclose(d.rod_ab.get_xydata(), np.array([pts.A, pts.B]) * scale)
    np.testing.assert_allclose(d.rod_cd.get_xydata(), np.array([pts.C, pts.D]) * scale)
    np.testing.assert_allclose(
        d.joints.get_xydata(), np.array([pts.O, pts.A, pts.B, pts.C, pts.D]) * scale
    )
    # the slider block centred on D, the stops' faces at the block's sides there
    assert d.slider.get_x() + d.slider.get_width() / 2 == pytest.approx(pts.xd * scale)
    right, left = d.stops["right"], d.stops["left"]
    assert right.get_x() == pytest.approx((P.l1 + P.d) * scale + d.sw / 2)
    assert left.get_x() + left.get_width() == pytest.approx((P.l1 + P.e) * scale - d.sw / 2)
    # the stage written on it
    assert d.stage_text.get_text().startswith("stage 3")


def test_mechanism_figure_draws_that_pose(tmp_path):
    theta = np.radians(25.0)
    fig = charts.mechanism(P, theta=theta)
    pts = charts.mechanism_points(P, theta)
    ax = fig.axes[0]
    want = np.array([[0, 0], pts.A * 1e3])
    crank = [
        ln
        for ln in ax.lines
        if ln.get_xydata().shape == (2, 2) and np.allclose(ln.get_xydata(), want)
    ]
    assert len(crank) == 1
    assert any(t.get_text().startswith("stage 1") for t in ax.texts)
    png = tmp_path / "m.png"
    fig.savefig(png, dpi=100)
    with Image.open(png) as im:
        assert im.size == (860, 500)
    # drawn on an axes given
    fig2 = Figure()
    ax2 = fig2.add_subplot()
    assert charts.mechanism(P, theta=1.0, ax=ax2) is fig2


def test_conventions_and_poses_figures(tmp_path):
    for func, size in ((charts.conventions, (1800, 1410)), (charts.poses, (1800, 1140))):
        png, svg = func(out=tmp_path / func.__name__)
        with Image.open(png) as im:
            assert im.size == size
        assert svg.endswith(".svg")


def test_bad_input():
    with pytest.raises(TypeError, match="theta"):
        charts.mechanism(P, theta="0")
    with pytest.raises(TypeError, match="Params"):
        charts.mechanism({"d": 0.16})
    with pytest.raises(isl.DesignError) as exc:
        charts.mechanism(isl.Params(d=0.3))
    assert exc.value.param == "d"


@pytest.mark.parametrize(
    "p",
    [
        isl.Params(),
        isl.Params(d=0.17, e=0.06),
        isl.Params(l1=0.075, d=0.17, e=0.07),
        isl.Params(ls=0.04, d=0.12, e=0.08),
    ],
)
def test_the_piston_stays_in_the_barrel_over_the_whole_stroke(p):
    """The drawn cylinder covers the stroke (issue 29: beyond x ≈ 80 mm the
    piston and rod were drawn detached from the barrel): at every crank
    angle the piston, at x − rod from B, lies inside the barrel."""
    from islider_rs.charts.linkage import barrel

    x = isl.kinematics(p, np.linspace(0.0, 2 * np.pi, 3601))["x"]
    body, rod = barrel(float(x.min()), float(x.max()))
    piston = x - rod
    assert np.all(piston >= 0.05 * body * (1 - 1e-9))
    assert np.all(piston <= 0.95 * body * (1 + 1e-9))
    assert x.max() - x.min() > 0.0
