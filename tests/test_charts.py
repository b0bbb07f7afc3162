"""Charts: kinematic dwell maps, sweep maps and line charts are written as
valid PNG and SVG files; the kinematic grid helper agrees with the core and
infeasible regions are labelled from the rule table; coarse sweeps are
drawn as cells and dense ones as contours, many lines get a colour bar,
no label leaves the figure, the old names warn, display units convert."""

import importlib
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import xarray as xr

import islider_rs as isl
from islider_rs import charts
from islider_rs._api import design_status
from islider_rs.charts import kinematic_grid, labels, sweep_charts

sweep_mod = importlib.import_module("islider_rs.sweeps")

# these sweeps are short start-ups on purpose (fast); the warning that their
# designs are still settling is tested in test_settled.py
pytestmark = pytest.mark.filterwarnings("ignore::islider_rs.NotSettledWarning")


def _valid(paths, stem=None):
    assert len(paths) == 2
    png, svg = paths
    assert png.endswith(".png") and svg.endswith(".svg")
    if stem is not None:
        assert png == f"{stem}.png"
    with open(png, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    root = ET.parse(svg).getroot()
    assert root.tag.endswith("svg")
    with open(svg, encoding="utf-8") as f:
        return f.read()


@pytest.fixture(scope="module")
def ds():
    grid = {"d": np.linspace(0.10, 0.185, 7), "e": np.linspace(0.045, 0.11, 6), "ms": [0.3, 0.6]}
    return isl.sweep(grid, t_end=0.3, dt=2e-4, progress=False)


def test_dwell_grid_matches_core_and_rules():
    base = isl.Params()
    d = np.array([[0.16, 0.19], [0.12, 0.15]])
    e = np.array([[0.07, 0.07], [0.13, 0.06]])
    g = kinematic_grid.dwell_grid(base, ("d", "e"), (d, e))
    assert g["right"][0, 0] == isl.dwell_angles(base)[0]
    assert g["left"][1, 1] == isl.dwell_angles(base.replace(d=0.15, e=0.06))[1]
    # the rules each design starts a batch with (a run of one step completes
    # no revolution: status no_revolution, a run's status, not a design's)
    status = design_status(
        base,
        {"d": d.ravel(), "e": e.ravel()},
        isl.ConstantSpeed(),
        isl.RunOptions(t_end=1e-3, dt=1e-3),
    )
    np.testing.assert_array_equal(g["rule"].ravel(), status)
    assert np.isnan(g["right"][0, 1]) and np.isnan(g["left"][1, 0])
    # the labels of a region: the rule's condition negated, and its text
    assert labels.rule_labels(int(g["rule"][0, 1])) == (
        "d ≥ l2 + l3 + ls",
        "the slider never reaches the right stop",
    )
    assert labels.rule_labels(int(g["rule"][1, 0])) == (
        "e ≥ d",
        "the left stop must lie left of the right stop",
    )
    # a rule not on one parameter: its name
    assert labels.rule_labels(13) == ("integration failed", isl.RULES[13].text)


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"metric": "dwell_left", "angle": "fraction"},
        {"metric": "stroke"},
        {"x": "l1", "y": "d"},
        {"x_values": np.linspace(0.11, 0.17, 20), "y_values": np.linspace(0.06, 0.1, 15)},
    ],
)
def test_kinematic_map_files(tmp_path, kw):
    stem = str(tmp_path / "map")
    text = _valid(charts.kinematic_map(out=stem + ".png", **kw), stem)
    assert "kinematic" in text  # the title, kept in the SVG's metadata


def test_kinematic_map_marks_design_and_rules(tmp_path):
    base = isl.Params(l1=0.07, k=50.0)
    out = charts.kinematic_map(base=base, out=tmp_path / "m", resolution=41)
    _valid(out)
    with pytest.raises(ValueError, match="metric"):
        charts.kinematic_map(metric="dwell", out=tmp_path / "x")
    with pytest.raises(ValueError, match="x='dd' must be a Params field"):
        charts.kinematic_map(x="dd", out=tmp_path / "x")


def test_sweep_map_and_line_chart(tmp_path, ds):
    text = _valid(charts.sweep_map(ds, "d", "e", "dwell_right", out=tmp_path / "a", ms=0.3))
    assert "DC motor, VT = 60 V, pneumatic cylinder, plastic impacts" in text
    assert "ms = 0.3 kg" in text
    _valid(charts.sweep_map(ds, "d", "e", "dwell_left_avg", reduce="max", out=tmp_path / "b"))
    _valid(charts.sweep_map(ds, "d", "e", "current_peak", reduce="mean", out=tmp_path / "c"))
    _valid(charts.sweep_map(ds, "e", "ms", "omega_fluctuation", out=tmp_path / "d", d=0.16))
    _valid(charts.line_chart(ds, "d", "dwell_right", hue="e", ms=0.6, out=tmp_path / "e"))
    _valid(charts.line_chart(ds, "e", "impact_loss", d=0.14, ms=0.3, out=tmp_path / "f"))
    with pytest.raises(
        ValueError, match=r"also varies over ms: fix them \(ms=\.\.\.\) or pass reduce"
    ):
        charts.sweep_map(ds, "d", "e", "dwell_right", out=tmp_path / "g")
    with pytest.raises(isl.UnknownNameError, match="this sweep: unknown metric 'dwell'"):
        charts.sweep_map(ds, "d", "e", "dwell", ms=0.3, out=tmp_path / "g")
    with pytest.raises(isl.UnknownNameError, match="unknown swept parameter 'k'"):
        charts.sweep_map(ds, "d", "k", "dwell_right", out=tmp_path / "g")
    with pytest.raises(ValueError, match="also varies over"):
        charts.line_chart(ds, "d", "dwell_right", out=tmp_path / "g")


def test_kinematic_prediction_is_dwell_angle_over_mean_speed(ds):
    sub = ds.sel(ms=0.3)
    pred = sweep_charts._kinematic_prediction(sub, "dwell_right")
    i, j = 4, 1
    p = isl.Params(d=float(sub.d[i]), e=float(sub.e[j]), ms=0.3)
    want = isl.dwell_angles(p)[0] / float(sub["omega_mean"][i, j])
    assert math.isclose(float(pred[i, j]), want, rel_tol=1e-15)
    # close to the simulated dwell (the speed varies a little within a revolution)
    sim = float(sub["dwell_right"][i, j])
    assert abs(float(pred[i, j]) - sim) < 0.15 * sim


def test_chart_store_zarr_netcdf_and_partial(tmp_path, ds, monkeypatch):
    store = str(tmp_path / "run.zarr")
    grid = {"d": [0.14, 0.16, 0.19], "e": [0.06, 0.07, 0.08]}
    isl.sweep(grid, store=store, t_end=0.3, dt=2e-4, progress=False)
    files = charts.chart_store(store)
    assert files == [
        str(tmp_path / "run_dwell_right_d_e.png"),
        str(tmp_path / "run_dwell_right_d_e.svg"),
    ]
    _valid(files)
    _valid(charts.chart_store(store, y=None, metric="dwell_left", e=0.07, out=tmp_path / "line"))
    _valid(charts.chart_store(store, y=None, metric="torque_rms", out=tmp_path / "hue"))  # hue = e

    nc = str(tmp_path / "run.nc")
    ds.to_netcdf(nc)
    _valid(charts.chart_store(nc, metric="period", ms=0.6))

    # a half-finished store still charts (the rest hatched "not run yet"):
    # the sweep stopped by Ctrl-C after its first chunk of three designs
    from islider_rs.sweeps import chunk

    real_chunk = chunk.run_chunk

    def first_only(*a):
        if first_only.calls:
            raise KeyboardInterrupt
        first_only.calls += 1
        return real_chunk(*a)

    first_only.calls = 0
    monkeypatch.setattr(chunk, "run_chunk", first_only)
    part = str(tmp_path / "part.zarr")
    with pytest.raises(KeyboardInterrupt):
        isl.sweep(grid, store=part, t_end=0.3, dt=2e-4, chunk_size=3, progress=False)
    _valid(charts.chart_store(part, out=tmp_path / "partial"))
    assert isl.open_store(part)["done"].sum() == 3


def test_chart_store_missing(tmp_path):
    with pytest.raises(ValueError, match="no such sweep store"):
        charts.chart_store(tmp_path / "nothing.zarr")


def test_cam_comparison_reports_the_peak_ratios(tmp_path):
    p, omega = isl.Params().replace(d=0.15, e=0.06), 7.0
    paths = charts.cam_comparison(p, omega=omega, out=tmp_path / "cam")
    text = _valid(paths, str(tmp_path / "cam"))
    peaks = charts.cam_peaks(p, omega)
    # independently: the mechanism's finite peaks from the kinematics of the
    # free slide, the laws' from their textbook coefficients C_a, C_j
    t1, t2, t3, t4 = isl.critical_angles(p)
    th = np.concatenate([np.linspace(t1, t2, 20001)[1:-1], np.linspace(t3, t4, 20001)[1:-1]])
    k = isl.kinematics(p, th)
    assert (k["stage"] == 3).all()
    accel, jerk = np.abs(k["xd_pp"]).max() * omega**2, np.abs(k["xd_ppp"]).max() * omega**3
    np.testing.assert_allclose(peaks["mechanism"]["accel"], accel, rtol=1e-6)
    np.testing.assert_allclose(peaks["mechanism"]["jerk"], jerk, rtol=1e-6)
    h, beta = p.d - p.e, t2 - t1
    ms = 4 * math.pi**2 / (math.pi + 4)
    coef = {"cycloidal": (2 * math.pi, 4 * math.pi**2), "modified_sine": (ms, 4 * math.pi * ms),
            "poly345": (10 / math.sqrt(3), 60.0)}  # fmt: skip
    assert set(peaks) == {"mechanism", *coef}
    for law, (ca, cj) in coef.items():
        a_law, j_law = h * ca * omega**2 / beta**2, h * cj * omega**3 / beta**3
        np.testing.assert_allclose(peaks[law]["accel"], a_law, rtol=1e-4, err_msg=law)
        np.testing.assert_allclose(peaks[law]["jerk"], j_law, rtol=1e-4, err_msg=law)
        np.testing.assert_allclose(peaks[law]["accel_ratio"], accel / a_law, rtol=1e-4)
        np.testing.assert_allclose(peaks[law]["jerk_ratio"], jerk / j_law, rtol=1e-4)
        # the table shows them
        assert (
            f"{peaks[law]['accel_ratio']:.3f}" in text and f"{peaks[law]['jerk_ratio']:.3f}" in text
        )
    assert "impact" in text and "impulse" in text
    # the ratios leave out the speed jumps at the stops, and the table says so
    assert "speed jumps at θ1 … θ4" in text and "left out of it" in text
    # the crank speed in the display unit (rpm: 7 rad/s · 60/2π) and in SI
    assert "constant speed ω = 66.85 rpm (7 rad/s)" in text
    with pytest.raises(isl.UnknownNameError, match="did you mean 'cycloidal'"):
        charts.cam_comparison(p, laws=("cycloid",), out=tmp_path / "bad")


def _capture(monkeypatch, module):
    """The figures a chart function saves (its save() intercepted)."""
    figs = []
    real = module.save

    def keep(fig, stem):
        figs.append(fig)
        return real(fig, stem)

    monkeypatch.setattr(module, "save", keep)
    return figs


def _dense_sweep(n: int):
    """A constructed sweep (no simulation): dwell_right = 0.01 + 0.1 d + 0.05 e [s]."""
    d, e = np.linspace(0.14, 0.18, n), np.linspace(0.05, 0.09, n)
    dd, ee = np.meshgrid(d, e, indexing="ij")
    return xr.Dataset(
        {
            "dwell_right": (("d", "e"), 0.01 + 0.1 * dd + 0.05 * ee),
            "omega_mean": (("d", "e"), np.full(dd.shape, 60.0)),
            "status": (("d", "e"), np.zeros(dd.shape, dtype=np.int32)),
        },
        coords={"d": d, "e": e},
        attrs={"drive": "DcMotor", "drive_vt": 60.0, "cylinder": "pneumatic", "impact": "plastic"},
    )


def _inside(fig) -> None:
    """Every visible text of the figure lies inside the figure, and every
    label on a contour inside its axes."""
    from matplotlib.contour import ContourSet
    from matplotlib.text import Text

    fig.draw_without_rendering()
    box = fig.bbox
    ticks = set()  # tick labels: placed by matplotlib, those outside the view not drawn
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                ticks |= {id(tick.label1), id(tick.label2)}
    for t in fig.findobj(lambda a: isinstance(a, Text) and a.get_visible()):
        if id(t) in ticks:
            continue
        if not t.get_text().strip():
            continue
        b = t.get_window_extent()
        assert box.x0 - 1 <= b.x0 and b.x1 <= box.x1 + 1, t.get_text()
        assert box.y0 - 1 <= b.y0 and b.y1 <= box.y1 + 1, t.get_text()
    for ax in fig.axes:
        for cs in (c for c in ax.get_children() if isinstance(c, ContourSet)):
            for t in getattr(cs, "labelTexts", []):
                b, a = t.get_window_extent(), ax.get_window_extent()
                assert a.x0 <= b.x0 and b.x1 <= a.x1 and a.y0 <= b.y0 and b.y1 <= a.y1


def test_coarse_sweep_is_cells_dense_one_contours(tmp_path, monkeypatch):
    from matplotlib.collections import QuadMesh
    from matplotlib.contour import ContourSet

    figs = _capture(monkeypatch, sweep_charts)
    charts.sweep_map(_dense_sweep(3), "d", "e", "dwell_right", out=tmp_path / "coarse")
    charts.sweep_map(_dense_sweep(12), "d", "e", "dwell_right", out=tmp_path / "dense")
    coarse, dense = (f.axes[0] for f in figs)
    assert any(isinstance(c, QuadMesh) for c in coarse.get_children())
    assert not any(isinstance(c, ContourSet) for c in coarse.get_children())
    assert any(isinstance(c, ContourSet) for c in dense.get_children())
    assert "rests on 9 simulated designs (3 × 3)" in coarse.get_title()
    assert "rests on 144 simulated designs (12 × 12)" in dense.get_title()
    # each cell has its value written in it [ms], the axes in mm
    want = f"{(0.01 + 0.1 * 0.16 + 0.05 * 0.07) * 1e3:.4g}"
    assert any(t.get_text().split("\n")[0] == want for t in coarse.texts)
    assert coarse.get_xlabel() == "right stop d [mm]"
    lo, hi = coarse.get_xlim()
    assert (lo, hi) == pytest.approx((130.0, 190.0))  # cells of 20 mm centred on 140 … 180
    for f in figs:
        _inside(f)


def test_kinematic_map_labels_inside(tmp_path, monkeypatch):
    km = importlib.import_module("islider_rs.charts.kinematic_map")
    figs = _capture(monkeypatch, km)
    charts.kinematic_map(out=tmp_path / "k")
    _inside(figs[0])
    legend = figs[0].legends[0]
    assert any(t.get_text().startswith("base design (d = 160 mm") for t in legend.get_texts())


def test_many_hues_get_a_colour_bar(tmp_path, monkeypatch):
    n = 21
    d, e = np.linspace(0.14, 0.18, 5), np.linspace(0.05, 0.09, n)
    dd, ee = np.meshgrid(d, e, indexing="ij")
    ds = xr.Dataset(
        {"omega_mean": (("d", "e"), 60 + 10 * dd + ee)},
        coords={"d": d, "e": e},
        attrs={"drive": "DcMotor", "drive_vt": 60.0, "cylinder": "pneumatic", "impact": "plastic"},
    )
    figs = _capture(monkeypatch, sweep_charts)
    charts.line_chart(ds, "d", "omega_mean", hue="e", out=tmp_path / "many")
    charts.line_chart(ds.isel(e=slice(0, 3)), "d", "omega_mean", hue="e", out=tmp_path / "few")
    many, few = figs
    assert many.axes[0].get_legend() is None and len(many.axes) == 2  # the axes and a colour bar
    assert "21 lines" in many.axes[1].get_ylabel()
    assert len(few.axes[0].get_legend().get_texts()) == 3 and len(few.axes) == 1
    # speeds in rpm: the first line's values converted by 60 / 2π
    y = many.axes[0].lines[0].get_ydata()
    np.testing.assert_allclose(y, (60 + 10 * d + e[0]) * 60 / (2 * np.pi), rtol=1e-14)
    assert many.axes[0].get_ylabel().endswith("[rpm]")
    # SI on request
    charts.line_chart(ds, "d", "omega_mean", hue="e", out=tmp_path / "si", units="si")
    assert figs[-1].axes[0].get_ylabel().endswith("[rad/s]")


def test_old_names_warn_and_still_work(tmp_path, ds):
    with pytest.warns(DeprecationWarning, match="charts.kinematic_map"):
        _valid(charts.dwell_map(out=tmp_path / "old", units="fraction", resolution=31))
    with pytest.warns(DeprecationWarning, match="charts.sweep_map"):
        _valid(charts.dynamic_map(ds, "d", "e", "dwell_right", out=tmp_path / "old2", ms=0.3))


def test_study_titles_say_settled_for_a_settled_run():
    """A study run until settled says so in its charts' titles, t_end only
    as its time limit (issue 29: "t_end = 4 s", never "settled")."""
    from islider_rs.charts.labels import run_text

    base = {"drive": "dc", "cylinder": "pneumatic", "impact": "plastic", "t_end": 4.0}
    assert "settled motion (time limit 4 s)" in run_text({**base, "until": "settled"})
    assert run_text({**base, "until": "t_end"}).endswith("t_end = 4 s")
    res = isl.tolerance(isl.Params(), {"d": 1e-4}, n=2, t_end=4.0, until="settled", progress=False)
    assert "settled motion" in run_text(res.samples.attrs)


def _hatched_designs(ax) -> set[tuple[float, float]]:
    """The (x, y) centres of the cells hatched as 'staged model does not hold'."""
    (coll,) = [c for c in ax.collections if c.get_gid() == sweep_charts.MODEL_FAILS_GID] or [None]
    if coll is None:
        return set()
    out = set()
    for path in coll.get_paths():
        v = path.vertices[:4]
        out.add((round(float(v[:, 0].mean()), 6), round(float(v[:, 1].mean()), 6)))
    return out


@pytest.mark.parametrize("n", [3, 12])
def test_sweep_map_hatches_exactly_the_designs_whose_staged_model_fails(tmp_path, monkeypatch, n):
    """With a stage_model_holds column, the cells hatched are the designs
    where it is 0 — not the NaN ones (no verdict) nor the 1s — on cells and
    on contour maps, with a legend entry saying what the hatching means."""
    ds = _dense_sweep(n)
    rng = np.random.default_rng(n)
    holds = (rng.random((n, n)) > 0.3).astype(float)
    holds[0, 0], holds[-1, -1] = 0.0, np.nan
    ds["stage_model_holds"] = (("d", "e"), holds)
    figs = _capture(monkeypatch, sweep_charts)
    charts.sweep_map(ds, "d", "e", "dwell_right", out=tmp_path / f"m{n}")
    ax = figs[0].axes[0]
    dd, ee = np.meshgrid(ds["d"].values * 1e3, ds["e"].values * 1e3, indexing="ij")
    want = {
        (round(x, 6), round(y, 6)) for x, y in zip(dd[holds == 0.0], ee[holds == 0.0], strict=True)
    }
    assert _hatched_designs(ax) == want and len(want) >= 2
    texts = [t.get_text() for t in figs[0].legends[0].get_texts()]
    assert any(t.startswith("staged model does not hold (stage_model_holds = 0)") for t in texts)
    _inside(figs[0])


def test_sweep_map_hatches_a_reduced_point_if_any_of_its_designs_fails(tmp_path, monkeypatch):
    """reduce over a third parameter: a point is hatched where any of the
    designs reduced into it fails (the legend says so); all holding: none."""
    base = _dense_sweep(3)
    ds = xr.concat([base, base], dim=xr.DataArray([0.3, 0.6], dims="ms", name="ms"))
    holds = np.ones((2, 3, 3))
    holds[1, 2, 0] = 0.0  # ms = 0.6, d = 180 mm, e = 50 mm only
    ds["stage_model_holds"] = (("ms", "d", "e"), holds)
    figs = _capture(monkeypatch, sweep_charts)
    charts.sweep_map(ds, "d", "e", "dwell_right", reduce="max", out=tmp_path / "r")
    assert _hatched_designs(figs[0].axes[0]) == {(180.0, 50.0)}
    texts = [t.get_text() for t in figs[0].legends[0].get_texts()]
    assert any("reduced into the point" in t for t in texts)
    ds["stage_model_holds"] = (("ms", "d", "e"), np.ones((2, 3, 3)))
    charts.sweep_map(ds, "d", "e", "dwell_right", reduce="max", out=tmp_path / "r1")
    assert _hatched_designs(figs[1].axes[0]) == set()
    assert not any("staged model" in t.get_text() for lg in figs[1].legends for t in lg.get_texts())


def test_line_chart_crosses_exactly_the_designs_whose_staged_model_fails(tmp_path, monkeypatch):
    """A red cross on each point whose stage_model_holds is 0 (not on NaN
    or 1), at that design's value, with its legend entry."""
    ds = _dense_sweep(4)
    holds = np.ones((4, 4))
    holds[1, 0], holds[3, 2], holds[2, 2] = 0.0, 0.0, np.nan
    ds["stage_model_holds"] = (("d", "e"), holds)
    figs = _capture(monkeypatch, sweep_charts)
    charts.line_chart(ds, "d", "dwell_right", hue="e", out=tmp_path / "l")
    ax = figs[0].axes[0]
    (crosses,) = [ln for ln in ax.lines if ln.get_gid() == sweep_charts.MODEL_FAILS_GID]
    got = {(round(float(a), 6), round(float(b), 6)) for a, b in crosses.get_xydata()}
    d, e = ds["d"].values, ds["e"].values
    want = {
        (round(d[i] * 1e3, 6), round((0.01 + 0.1 * d[i] + 0.05 * e[j]) * 1e3, 6))
        for i, j in zip(*np.nonzero(holds == 0.0), strict=True)
    }
    assert got == want and len(want) == 2
    texts = [t.get_text() for lg in figs[0].legends for t in lg.get_texts()]
    assert any(t.startswith("staged model does not hold") for t in texts)
    _inside(figs[0])
