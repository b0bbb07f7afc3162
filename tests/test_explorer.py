"""The design explorer: its state logic without a browser (units, one
design's evaluation against simulate, the kinematic map against
dwell_angles, the sweep against simulate_batch, the newest-request-wins
worker, the files), the command line, and the app served on a free local
port and driven in a real headless Chromium (Playwright)."""

from __future__ import annotations

import asyncio
import contextlib
import io
import logging
import math
import shutil
import threading
import warnings

import numpy as np
import pytest

import islider_rs as isl

pn = pytest.importorskip("panel")
pytest.importorskip("pint")

from islider_rs import display as units  # noqa: E402
from islider_rs.explorer import state, views  # noqa: E402
from islider_rs.explorer.tasks import Latest  # noqa: E402

RUN = dict(t_end=4.0, dt=1e-4, cylinder="pneumatic", impact="plastic", until="settled")


# --- units ------------------------------------------------------------------------


def test_typed_values_are_read_in_the_shown_unit_or_their_own():
    assert units.parse_typed("150", "d", "m") == pytest.approx(0.150, rel=1e-15)
    assert units.parse_typed("0.15 m", "d", "m") == pytest.approx(0.150, rel=1e-15)
    assert units.parse_typed("15 cm", "d", "m") == pytest.approx(0.150, rel=1e-15)
    assert units.parse_typed("2 kg", "ms", "kg") == 2.0
    assert units.parse_typed("0.05 N/mm", "k", "N/m") == pytest.approx(50.0, rel=1e-12)
    assert units.parse_typed("28", "t", "s") == pytest.approx(0.028, rel=1e-15)
    assert units.to_shown(0.15, "m") == pytest.approx(150.0, rel=1e-15)
    assert units.show(0.0347915, "s", 6) == "34.7915 ms"


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("abc", "d='abc' is not a number"),
        ("5 kg", "wrong unit"),
        ("", "no value"),
        ("nan", "finite"),
        ("1 +", "not a number"),
    ],
)
def test_a_value_that_cannot_be_read_names_the_field(text, words):
    with pytest.raises(ValueError, match="d") as exc:
        units.parse_typed(text, "d", "m")
    assert words in str(exc.value)


# --- one design ---------------------------------------------------------------------


def _setting(p=None, **drive):
    kind = drive.pop("kind", "dc")
    return state.make_setting(
        (p or isl.Params()).to_dict(),
        kind,
        drive,
        "pneumatic",
        "plastic",
        limits={"torque_cont": 15.0, "speed_max": 100.0},
    )


def test_evaluation_is_simulate_of_the_same_design_and_its_settled_revolution():
    p = isl.Params(d=0.152, k=80.0)
    ev = state.evaluate(_setting(p))
    assert ev.ok and ev.settled
    r = isl.simulate(p, isl.DcMotor(), **RUN)
    for name in ("dwell_right", "dwell_left", "current_rms", "hit_speed_right"):
        assert ev.metrics[name] == r.metrics[name]  # bit for bit: the same core call
    lim = isl.MotorLimits(torque_cont=15.0, speed_max=100.0)
    assert ev.utilisation == isl.check_motor(r, lim)
    # the series are one revolution: the crank turns 2π and it lasts one period, to the
    # samples (on the grid t = k dt) nearest inside the revolution's ends: a step at each end
    s = ev.series
    dt = RUN["dt"]
    assert s["theta"][-1] - s["theta"][0] == pytest.approx(
        2 * math.pi, abs=2 * s["omega"].max() * dt
    )
    assert s["theta"][-1] - s["theta"][0] <= 2 * math.pi
    assert s["t"][-1] - s["t"][0] == pytest.approx(r.metrics["period"], abs=2 * dt)
    assert set(np.unique(s["stage"])) == {1, 2, 3}


def test_the_loads_panel_shows_simulates_loads_of_the_settled_revolution():
    """The explorer runs with loads=True: its load metrics and the loads
    panel's channels are simulate's, bit for bit, over the reported
    revolution; the app's loads panel draws them."""
    p = isl.Params(d=0.152, k=80.0)
    ev = state.evaluate(_setting(p))
    r = isl.simulate(p, isl.DcMotor(), loads=True, **RUN)
    for name in ("load_peak_O", "cyl_force_free_max", "stop_force_min_left", "stage_model_holds"):
        assert ev.metrics[name] == r.metrics[name]
    a, b = state.reported_window(r)
    keep = (r.t >= a) & (r.t <= b)
    for k in state.LOAD_CHANNELS_SHOWN:
        np.testing.assert_array_equal(ev.series[k], getattr(r, k)[keep])
    assert 'id="m-stage_model_holds"' in views.metrics_html(ev)
    panel = views.SeriesView(state.LOAD_CHANNELS_SHOWN)
    panel.update(ev)
    assert len(panel.figures) == 3
    np.testing.assert_array_equal(panel.source.data["f_cyl"], ev.series["f_cyl"])


def test_an_infeasible_design_gives_the_rule_the_batch_reports():
    p = isl.Params(d=0.3)  # beyond l2 + l3 + ls: the slider never reaches the right stop
    ev = state.evaluate(_setting(p))
    code = isl.simulate_batch(p, {"d": [0.3]}, isl.DcMotor(), invalid="nan", **RUN)["status"][0]
    assert not ev.ok and code != 0
    assert ev.rule == isl.RULES[int(code)]
    # the core's message, its values in the page's units: d=0.3 m is "d=300 mm",
    # l2 + l3 + ls = 0.18 m "180 mm", to 6 digits (no float noise)
    assert "d=300 mm must be < l2+l3+ls = 180 mm" in ev.problem


def test_the_cores_messages_read_in_the_units_typed():
    assert (
        state.in_shown_units("e=0.1500000018 must be < d=0.05999999552")
        == "e=150 mm must be < d=60 mm"
    )
    assert state.in_shown_units("k=-5 must be >= 0") == "k=-5 N/m must be >= 0"
    assert state.in_shown_units("m4=3 kg") == "m4=3 kg"  # a value with its unit stays


def test_make_setting_refuses_bad_values_with_the_core_message():
    with pytest.raises(isl.DesignError, match="l1"):
        state.make_setting({"l1": -0.01}, "dc", {}, "pneumatic", "plastic")
    with pytest.raises(ValueError, match="drive"):
        state.make_setting({}, "steam", {}, "pneumatic", "plastic")
    with pytest.raises(isl.DesignError, match="vt"):
        state.make_setting({}, "dc", {"vt": float("nan")}, "pneumatic", "plastic")


def test_the_kinematic_map_is_dwell_angles_point_by_point():
    p = isl.Params()
    xv, yv = np.linspace(0.13, 0.18, 7), np.linspace(0.05, 0.09, 5)
    g = state.kinematic_grid(p, "d", "e", xv, yv)
    assert g.right.shape == (5, 7)
    for j, e in enumerate(yv):
        for i, d in enumerate(xv):
            q = p.replace(d=float(d), e=float(e))
            try:
                q.check()
            except isl.DesignError as exc:
                assert g.status[j, i] == exc.rule
                continue
            right, left = isl.dwell_angles(q)
            assert (g.status[j, i], g.right[j, i], g.left[j, i]) == (0, right, left)
    assert (g.status != 0).any() and (g.status == 0).any()  # the range shows both


def test_around_spans_the_design():
    v = state.around(0.15, 0.1, 5)
    assert v[0] == pytest.approx(0.135) and v[-1] == pytest.approx(0.165) and v[2] == 0.15
    with pytest.raises(ValueError, match="span"):
        state.around(0.15, 0.0, 5)
    with pytest.raises(ValueError, match="n="):
        state.around(0.15, 0.1, 1)


def test_the_sweep_in_parts_is_the_batch_of_its_points_and_reports_progress():
    s = _setting()
    xv, yv = np.linspace(0.145, 0.16, 4), np.linspace(0.06, 0.075, 5)
    seen = []
    ds, unsettled = state.sweep_around(
        s, "d", "e", xv, yv, lambda a, b: seen.append((a, b)), parts=3
    )
    assert seen[0] == (0, 20) and seen[-1] == (20, 20)
    assert [a for a, _ in seen] == sorted(a for a, _ in seen) and len(seen) == 4
    np.testing.assert_array_equal(ds["e"].values, yv)
    dd, ee = np.meshgrid(xv, yv, indexing="ij")
    m = isl.simulate_batch(
        s.params, {"d": dd.ravel(), "e": ee.ravel()}, s.drive, options=s.options, invalid="nan"
    )
    got = ds.transpose("d", "e")
    np.testing.assert_array_equal(got["dwell_right"].values.ravel(), m["dwell_right"])
    np.testing.assert_array_equal(got["status"].values.ravel(), m["status"])
    assert unsettled == int(((m["status"] == 0) & (m["settled"] != 1.0)).sum())
    # the files: NetCDF reads back the same numbers; CSV has a row per design
    import xarray as xr

    back = xr.open_dataset(io.BytesIO(state.sweep_netcdf(ds)), engine="scipy")
    np.testing.assert_array_equal(back["dwell_left"].values, ds["dwell_left"].values)
    lines = state.sweep_csv(ds).decode().splitlines()
    assert len(lines) == 1 + 20 and lines[0].startswith("e,d,") or lines[0].startswith("d,e,")


def test_find_stops_gives_stops_whose_settled_dwells_are_the_wanted_ones():
    s = _setting()
    d, e = state.find_stops(s, 0.021, 0.0285)
    r = isl.simulate(s.params.replace(d=d, e=e), s.drive, **RUN)
    assert r.metrics["dwell_right"] == pytest.approx(0.021, abs=2e-6)
    assert r.metrics["dwell_left"] == pytest.approx(0.0285, abs=2e-6)


# --- work off the loop ------------------------------------------------------------


def test_latest_runs_the_first_and_the_newest_request_only():
    release = threading.Event()
    started = threading.Event()
    shown, ran = [], []

    def work(x):
        ran.append(x)
        started.set()
        release.wait(timeout=10)
        return x * 10

    async def main():
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(1) as pool:
            task = Latest(pool, work, shown.append, lambda m: shown.append(m))
            first = asyncio.ensure_future(task.request(1))
            await asyncio.get_running_loop().run_in_executor(None, started.wait, 10)
            for x in (2, 3, 4):  # while 1 runs: only 4 is kept
                await task.request(x)
            assert task.busy
            release.set()
            await first
            assert not task.busy

    asyncio.run(main())
    assert ran == [1, 4] and shown == [10, 40]


def test_latest_reports_a_failure_and_keeps_going():
    msgs = []

    def work(x):
        if x == 1:
            raise RuntimeError("boom")
        return x

    async def main():
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(1) as pool:
            task = Latest(pool, work, msgs.append, msgs.append)
            await task.request(1)
            await task.request(2)

    logging.getLogger("islider_rs.explorer").disabled = True
    try:
        asyncio.run(main())
    finally:
        logging.getLogger("islider_rs.explorer").disabled = False
    assert msgs[0].startswith("internal error (RuntimeError: boom") and msgs[1] == 2


def test_latest_submit_starts_the_work_before_the_loop_turns():
    started = threading.Event()
    shown = []

    def work(x):
        started.set()
        return x

    async def main():
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(1) as pool:
            task = Latest(pool, work, shown.append, shown.append)
            idle = task.submit(7)
            # the loop is held here: the work runs all the same (it went to the pool at once)
            assert started.wait(timeout=10)
            await idle
            assert not task.busy

    asyncio.run(main())
    assert shown == [7]


# --- the app without a browser --------------------------------------------------------


def test_the_app_reads_its_controls_and_a_tap_moves_the_design():
    from bokeh.events import Tap

    from islider_rs.explorer import Explorer

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        app = Explorer(isl.Params(k=80.0))
    s = app.read()
    assert s.params == isl.Params(k=80.0) and isinstance(s.drive, isl.DcMotor)
    app.design.fields["d"].text.value = "abc"
    with pytest.raises(ValueError, match="d='abc'"):
        app.read()
    app.design.fields["d"].text.value = "15.5 cm"
    assert app.read().params.d == pytest.approx(0.155, rel=1e-15)
    assert app.design.fields["d"].slider.value == pytest.approx(155.0)
    app._tapped(Tap(app.map.figure, x=150.0, y=70.0))
    assert (app.read().params.d, app.read().params.e) == pytest.approx((0.150, 0.070))
    app.drive.kind.value = "constant_speed"
    assert isinstance(app.read().drive, isl.ConstantSpeed)
    app.pool.shutdown()


def test_the_dwell_map_is_computed_again_only_when_its_inputs_change():
    from islider_rs.explorer import Explorer
    from islider_rs.explorer.app import MAP_POINTS

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        app = Explorer()

    def fresh(p, x, y):
        r = (state.default_range(x, p, MAP_POINTS), state.default_range(y, p, MAP_POINTS))
        return state.kinematic_grid(p, x, y, *r)

    def same(a, b):
        for name in ("xv", "yv", "right", "left", "status"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)

    # a change of d moves the star only; one of l1 draws a new map
    p = app.read().params
    z = app.map.source.data["z"][0]
    app.design.fields["d"].set(0.156)
    assert app.setting.params.d == 0.156
    assert app.map.source.data["z"][0] is z
    assert (app.map.marker.x, app.map.marker.y) == pytest.approx((156.0, 1e3 * p.e))
    app.design.fields["l1"].set(0.060)
    g3 = fresh(app.setting.params, "d", "e")
    z = app.map.source.data["z"][0]
    np.testing.assert_array_equal(z, np.where(g3.status == 0, np.degrees(g3.right), np.nan))
    app.map_which.value = "dwell_left"  # the same grid, the other angle shown
    np.testing.assert_array_equal(
        app.map.source.data["z"][0], np.where(g3.status == 0, np.degrees(g3.left), np.nan)
    )
    # the map's grid: the one computed last while its inputs are the same
    p = isl.Params()
    g = app._kinematic_grid(p, "d", "e")
    same(g, fresh(p, "d", "e"))
    # the map sets d and e itself, over ranges from l1, l2, l3 and ls: the same map
    q = p.replace(d=0.155, e=0.072)
    assert app._kinematic_grid(q, "d", "e") is g
    same(g, fresh(q, "d", "e"))
    q = p.replace(l1=0.060)  # a new range for both stops
    g2 = app._kinematic_grid(q, "d", "e")
    assert g2 is not g
    same(g2, fresh(q, "d", "e"))
    # another field's range follows its value: a new k is a new k × e map
    gk = app._kinematic_grid(p, "k", "e")
    gk2 = app._kinematic_grid(p.replace(k=80.0), "k", "e")
    assert gk2 is not gk
    same(gk2, fresh(p.replace(k=80.0), "k", "e"))

    # a typed value or a slider's step is handled as it arrives (no 50 ms hold)
    assert app.design.fields["d"].text._debounce == 0 == app.design.fields["d"].slider._debounce
    app.pool.shutdown()


def test_the_drawing_sends_only_the_sources_that_changed():
    from islider_rs.explorer import Explorer, drawing

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        app = Explorer()
    src = app.drawing.sources
    before = {n: s.data for n, s in src.items()}
    app.design.fields["d"].set(0.156)  # a new right stop: l1's circle and the pivot stay
    pic = drawing.picture(app.setting.params, app._theta())
    want = {**pic.frame.static, **pic.moving}
    for n, s in src.items():
        assert dict(s.data) == want[n], n
    for n in ("circle", "pivot", "ground"):
        assert src[n].data is before[n], n  # not sent again
    for n in ("stops", "dims", "slide"):
        assert src[n].data is not before[n], n
    app.pool.shutdown()


def _points_of_the_model(p, theta):
    """O, A, B, C, D [mm] from isl.kinematics and the closed form of
    docs/model.md §1 (A = l1 (cos θ, sin θ), u = (cos φ, −sin φ),
    B = A + l2 u, C = A + (l2 + x) u, D = (x_D, 0)), and the state."""
    k = isl.kinematics(p, theta)
    x, phi, xd, stage = float(k["x"]), float(k["phi"]), float(k["xd"]), int(k["stage"])
    a = p.l1 * np.array([math.cos(theta), math.sin(theta)])
    u = np.array([math.cos(phi), -math.sin(phi)])
    pts = {"O": np.zeros(2), "A": a, "B": a + p.l2 * u, "C": a + (p.l2 + x) * u}
    pts["D"] = np.array([xd, 0.0])
    return {n: 1e3 * v for n, v in pts.items()}, x, xd, stage


def test_the_drawing_glyphs_sit_on_the_cores_points_for_the_design_and_angle_shown():
    from islider_rs.charts.mechanism import STAGE_COLOURS
    from islider_rs.explorer import Explorer, drawing

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        app = Explorer()
    src = app.drawing.sources
    app.theta.value = 40  # first the angle, then a new design: drawn at that angle
    app.design.fields["d"].set(0.155)
    app.design.fields["l1"].set(0.060)
    p = isl.Params(d=0.155, l1=0.060)
    assert app.read().params == p and app.setting.params == p
    for deg in (40, 0, 95, 180, 200, 300, 355):
        app.theta.value = deg  # a scrub: only the drawing moves
        th = math.radians(deg)
        want, x, xd, stage = _points_of_the_model(p, th)
        j = src["joints"].data
        got = {n: np.array([a, b]) for n, a, b in zip(j["name"], j["x"], j["y"], strict=True)}
        for n in "OABCD":
            np.testing.assert_allclose(got[n], want[n], rtol=0, atol=1e-9, err_msg=n)
        np.testing.assert_allclose(got["E"], [1e3 * p.l1, 0.0], rtol=0, atol=1e-12)
        # the links join those points (crank OA, rods AB and CD, the cylinder's rod ends at C)
        links = {
            n: np.array([xs, ys]).T
            for n, xs, ys in zip(*(src["links"].data[c] for c in ("name", "xs", "ys")), strict=True)
        }
        for name, (m, n) in {"OA": ("O", "A"), "AB": ("A", "B"), "CD": ("C", "D")}.items():
            np.testing.assert_allclose(links[name], [want[m], want[n]], rtol=0, atol=1e-9)
        np.testing.assert_allclose(links["piston rod"][1], want["C"], rtol=0, atol=1e-9)
        # the drawn lengths are the design's (the drawing is in mm, not scaled per axis)
        for (m, n), length in {("O", "A"): p.l1, ("A", "B"): p.l2, ("C", "D"): p.l3}.items():
            assert math.dist(got[m], got[n]) == pytest.approx(1e3 * length, rel=1e-9)
        assert math.dist(got["B"], got["C"]) == pytest.approx(1e3 * x, rel=1e-9)
        # the slider box is centred on D; the stops' faces touch it at l1 + d and l1 + e
        sl, st = src["slider"].data, src["stops"].data
        assert (sl["x"][0], sl["y"][0]) == pytest.approx((1e3 * xd, 0.0), abs=1e-9)
        w = sl["w"][0]
        faces = {"right": st["left"][0] - w / 2, "left": st["right"][1] + w / 2}
        assert faces == pytest.approx({"right": 1e3 * (p.l1 + p.d), "left": 1e3 * (p.l1 + p.e)})
        if stage in (1, 2):  # held at a stop: the box touches it
            assert sl["x"][0] == pytest.approx(faces["right" if stage == 1 else "left"], abs=1e-9)
        # the stage written and coloured as charts.mechanism colours it; x written
        info = app.drawing.info
        assert info.text.startswith(f"stage {stage},") and f"θ = {deg:.4g}°" in info.text
        assert info.background_fill_color == STAGE_COLOURS[stage]
        assert f"x = {1e3 * x:.4g} mm" in src["x_text"].data["text"][0] or (
            abs(x - p.ls) < 1e-12
            and src["x_text"].data["text"][0] == f"x = ls = {1e3 * p.ls:.4g} mm"
        )
    # to scale: a mm is as many pixels across as up
    xr, yr, fig = app.drawing.figure.x_range, app.drawing.figure.y_range, app.drawing.figure
    assert (xr.end - xr.start) / fig.frame_width == pytest.approx(
        (yr.end - yr.start) / fig.frame_height
    )
    assert xr.start < -1e3 * p.l1 and xr.end > 1e3 * (p.l1 + p.d) + w
    # a refused design leaves the last drawing; the next good one replaces it
    app.design.fields["d"].set(0.3)
    assert not app.evaluation.ok
    np.testing.assert_allclose(src["joints"].data["x"][4], want["D"][0], atol=1e-9)
    app.design.fields["d"].set(0.16)
    p2 = isl.Params(l1=0.060)
    want2 = _points_of_the_model(p2, math.radians(355))[0]
    np.testing.assert_allclose(
        src["joints"].data["x"][1:5], [want2[n][0] for n in "ABCD"], atol=1e-9
    )
    assert isinstance(app.drawing, drawing.MechanismView)
    app.pool.shutdown()


def test_the_drawing_download_is_the_matplotlib_drawing_of_the_design_shown():
    from islider_rs.explorer import Explorer

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        app = Explorer()
    png = app._drawing_png().getvalue()
    assert png.startswith(b"\x89PNG") and len(png) > 20_000
    app.pool.shutdown()


def test_explore_is_in_the_package():
    layout = isl.explore(isl.Params())
    assert isinstance(layout, pn.layout.Panel)


# --- the command line -------------------------------------------------------------------


def test_cli_explore_rejects_a_bad_port_in_one_line(capsys):
    from islider_rs.cli import main

    assert main(["explore", "--port", "70000", "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("islider: error: argument --port") and err.count("\n") == 1
    assert main(["explore", "--port", "abc"]) == 2
    assert "invalid int value" in capsys.readouterr().err


# --- in a real browser --------------------------------------------------------------------

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


class _Records(logging.Handler):
    def __init__(self):
        super().__init__(logging.WARNING)
        self.records = []

    def emit(self, record):
        self.records.append(record)


@pytest.fixture
def served():
    """The explorer on a free local port in a background thread (listening
    when serve returns); stopped after."""
    from islider_rs.explorer import serve

    records = _Records()
    root = logging.getLogger()
    root.addHandler(records)
    server = serve(show=False, threaded=True)
    try:
        yield server.url, records
    finally:
        server.stop()
        server.join(timeout=10)
        root.removeHandler(records)


@contextlib.contextmanager
def _browser_page(url):
    """A page of a headless Chromium at ``url``, and the list its console
    errors and uncaught exceptions are added to as they come."""
    from playwright.sync_api import sync_playwright

    errors: list[str] = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        try:
            page = browser.new_page(viewport={"width": 1500, "height": 1300})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(url)
            yield page, errors
        finally:
            browser.close()


@pytest.mark.skipif(CHROMIUM is None, reason="needs chromium (apt-get install chromium)")
def test_in_a_browser_the_d_slider_the_rule_and_bad_input(served, tmp_path):
    from playwright.sync_api import expect

    url, records = served
    with _browser_page(url) as (page, errors):
        right = page.locator("#m-dwell_right")
        p0 = isl.Params()
        r0 = isl.simulate(p0, isl.DcMotor(), **RUN)
        expect(right).to_have_text(units.show(r0.metrics["dwell_right"], "s", 6), timeout=30_000)

        # move the d slider by the keyboard: one step to the right (one change
        # reaches the server, so the box shows the value the page computed for)
        handle = page.locator(".isl-slider-d .noUi-handle")
        handle.focus()
        handle.press("ArrowRight")
        d_box = page.locator(".isl-text-d input")
        expect(d_box).not_to_have_value(f"{p0.d * 1e3:.6g}", timeout=10_000)
        d = units.parse_typed(d_box.input_value(), "d", "m")
        assert d > p0.d
        r = isl.simulate(p0.replace(d=d), isl.DcMotor(), **RUN)
        expect(right).to_have_text(units.show(r.metrics["dwell_right"], "s", 6), timeout=10_000)
        assert r.metrics["dwell_right"] != r0.metrics["dwell_right"]
        # ... and the page's drawing moved with it: its right stop's face at l1 + d and
        # the slider's D where isl.kinematics puts it at the angle shown (θ = 60°)
        want = _points_of_the_model(p0.replace(d=d), math.radians(60))[0]
        page.wait_for_function(
            """([face, xd]) => {
              const get = (n) => Bokeh.documents[0].get_model_by_name('isl-mech-' + n).data;
              const w = get('slider').w[0];
              return Math.abs(get('stops').left[0] - w / 2 - face) < 1e-9
                && Math.abs(get('joints').x[4] - xd) < 1e-9;
            }""",
            arg=[1e3 * (p0.l1 + d), float(want["D"][0])],
            timeout=10_000,
        )

        # an infeasible stop: the rule's text, from the core's table
        code = int(
            isl.simulate_batch(p0, {"d": [0.3]}, isl.DcMotor(), invalid="nan", **RUN)["status"][0]
        )
        d_box.fill("300")
        d_box.press("Enter")
        problem = page.locator(".isl-problem")
        expect(problem).to_contain_text(isl.RULES[code].text, timeout=10_000)
        expect(page.locator("#m-dwell_right")).to_have_count(0, timeout=10_000)

        # typed nonsense: a message in the page, nothing in the server's log
        d_box.fill("abc")
        d_box.press("Enter")
        expect(problem).to_contain_text("d='abc' is not a number", timeout=10_000)
        d_box.fill("151")
        d_box.press("Enter")
        # a negative cylinder mass: the core's message for it (k, the spring, is
        # disabled for the pneumatic cylinder)
        with pytest.raises(isl.DesignError) as refused:
            isl.Params(ms=-5.0)
        ms_box = page.locator(".isl-text-ms input")
        ms_box.fill("-5")
        ms_box.press("Enter")
        core_text = " ".join(str(refused.value).split())
        expect(problem).to_contain_text(state.in_shown_units(core_text), timeout=10_000)
        expect(page.locator(".isl-text-k input")).to_be_disabled()

        # back to a good design: the metrics return
        ms_box.fill(f"{p0.ms:g}")
        ms_box.press("Enter")
        r = isl.simulate(p0.replace(d=0.151), isl.DcMotor(), **RUN)
        expect(right).to_have_text(units.show(r.metrics["dwell_right"], "s", 6), timeout=10_000)
        shot = tmp_path / "explorer.png"
        page.screenshot(path=str(shot), full_page=True)
        assert shot.stat().st_size > 20_000
    assert errors == []
    bad = [r for r in records.records if r.levelno >= logging.ERROR or r.exc_info]
    assert bad == [], [r.getMessage() for r in bad]


# --- choose a motor ------------------------------------------------------------------


MOTORS = (
    "name,kind,kt,kb,ra,la,jm,bm,vt,torque_cont,torque_peak,current_cont,current_peak,"
    "speed_max [rpm],price\n"
    "DC-paper,dc,0.678,0.678,0.4,0.05,0.0565,0.226,60,15,45,45,80,955,650\n"
    "PM-1,pm,0.75,,,,6e-4,2e-4,,3.18,9.5,4.3,13,5000,690\n"
)


def test_choose_motor_is_select_motor_of_the_design_being_explored(tmp_path):
    from islider_rs.explorer import motor_choice

    path = tmp_path / "motors.csv"
    path.write_text(MOTORS, encoding="utf-8")
    cat = motor_choice.read_catalogue(str(path))
    assert cat == isl.MotorCatalogue.from_csv(path)
    setting = state.make_setting(isl.Params(k=80.0).to_dict(), "dc", {}, "spring", "plastic")
    sel = motor_choice.choose_motor(setting, cat, [1.0, 5.0], "600 rpm", "price")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", isl.NotSettledWarning)
        direct = isl.select_motor(
            isl.Params(k=80.0), cat, [1.0, 5.0], crank_speed=20 * math.pi, criterion="price",
            options=isl.RunOptions(t_end=10.0, cylinder="spring", until="settled"),
            progress=False,
        )  # fmt: skip
    import pandas as pd

    pd.testing.assert_frame_equal(sel.table, direct.table)
    assert motor_choice.parse_ratios("1, 2 3.5") == [1.0, 2.0, 3.5]
    with pytest.raises(ValueError, match="gear ratios"):
        motor_choice.parse_ratios("1, two")


def test_the_choose_a_motor_action_comes_with_a_catalogue_and_shows_the_ranked_table():
    from islider_rs.explorer import Explorer

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        app = Explorer()
    m = app.motor
    assert m.button.disabled  # no catalogue yet
    m.path.value = "no-such-motors.csv"
    assert m.button.disabled and "no-such-motors.csv: no such file" in m.loaded.object
    m.upload.filename = "motors.csv"
    m.upload.value = MOTORS.encode("utf-8")  # an uploaded file loads the same
    assert not m.button.disabled and "2 motors (1 dc, 1 pm)" in m.loaded.object
    m.ratios.value = "1, 5"
    m.clicked()  # no server loop: runs now
    sel = m.selection
    assert sel is not None and sel.catalogue == m.catalogue
    shown = m.table.object
    order = list(sel.ranked.index) + [i for i in sel.table.index if i not in sel.ranked.index]
    assert set(shown.index) == set(sel.table.index)
    assert list(shown.index)[: len(sel.ranked)] == order[: len(sel.ranked)]
    best = sel.best
    assert f"best by torque_cont: {best['motor']} at gear ratio {best['gr']:g}" in m.status.object
    assert not m.download.disabled
    assert m._csv().getvalue().decode("utf-8") == sel.table.to_csv()
    m.period_max.value = "105 ms"  # a cycle rate the dc motor at 5:1 does not reach
    m.clicked()
    t = m.selection.table
    assert t.loc[(t["motor"] == "DC-paper") & (t["gr"] == 5.0), "failure"].item() == "period above"
    m.ratios.value = "one"
    m.clicked()
    assert "gear ratios" in m.status.object
    app.pool.shutdown()


def test_speeds_are_shown_in_rpm_like_the_charts_and_the_cli():
    from islider_rs import display as eu
    from islider_rs.display import shown
    from islider_rs.explorer import views

    assert eu.show(2 * math.pi, "rad/s") == "60 rpm"
    assert eu.factor("rad/s") == pytest.approx(shown("rad/s", "design")[0], rel=1e-15)
    assert views.metric_text("omega_mean").endswith("[rpm]")
    assert eu.parse_typed("600", "omega", "rad/s") == pytest.approx(20 * math.pi, rel=1e-15)


@pytest.mark.skipif(CHROMIUM is None, reason="needs chromium (apt-get install chromium)")
def test_in_a_browser_a_served_explorer_object_stays_live():
    """``pn.serve(isl.explore())``: the object is made before any session
    (issue 29: the box showed the new value, the metrics never updated, the
    log said "RuntimeError: _pending_writes should be non-None"). After a
    change the metrics are simulate's for the new design, and nothing is
    logged."""
    import time

    import panel as pn
    from playwright.sync_api import Error as PlaywrightError
    from playwright.sync_api import expect, sync_playwright

    from islider_rs.explorer import free_port

    records = _Records()
    root = logging.getLogger()
    root.addHandler(records)
    obj = isl.explore()
    port = free_port()
    server = pn.serve(obj, port=port, address="127.0.0.1", show=False, threaded=True)
    url = f"http://127.0.0.1:{port}/"
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
            try:
                page = browser.new_page(viewport={"width": 1500, "height": 1300})
                deadline = time.monotonic() + 30
                while True:  # until the server thread listens
                    try:
                        page.goto(url)
                        break
                    except PlaywrightError:
                        if time.monotonic() > deadline:
                            raise
                        page.wait_for_timeout(100)
                right = page.locator("#m-dwell_right")
                p0 = isl.Params()
                r0 = isl.simulate(p0, isl.DcMotor(), **RUN)
                expect(right).to_have_text(
                    units.show(r0.metrics["dwell_right"], "s", 6), timeout=30_000
                )
                d_box = page.locator(".isl-text-d input")
                d_box.fill("151")
                d_box.press("Enter")
                r = isl.simulate(p0.replace(d=0.151), isl.DcMotor(), **RUN)
                assert r.metrics["dwell_right"] != r0.metrics["dwell_right"]
                expect(right).to_have_text(
                    units.show(r.metrics["dwell_right"], "s", 6), timeout=15_000
                )
                d_box.fill("152")  # and again: still live
                d_box.press("Enter")
                r2 = isl.simulate(p0.replace(d=0.152), isl.DcMotor(), **RUN)
                expect(right).to_have_text(
                    units.show(r2.metrics["dwell_right"], "s", 6), timeout=15_000
                )
            finally:
                browser.close()
    finally:
        server.stop()
        server.join(timeout=10)
        root.removeHandler(records)
    bad = [r.getMessage() for r in records.records if "pending_writes" in r.getMessage()]
    assert not bad and not [r for r in records.records if r.levelno >= logging.ERROR]


def test_without_panel_explore_names_the_extra():
    """isl.explore() without Panel: the message says how to install it
    (issue 29: a bare "No module named 'panel'"; the CLI named the extra)."""
    import subprocess
    import sys

    code = (
        "import sys; sys.modules['panel'] = None\n"
        "import islider_rs as isl\n"
        "try:\n    isl.explore()\nexcept ModuleNotFoundError as e:\n    print(e.name, '|', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == (
        "panel | the design explorer needs panel (not installed): pip install 'islider_rs[explore]'"
    )


def test_a_map_click_uses_the_axes_the_map_shows_and_refused_values_keep_the_slider():
    """Issue 29: a click on the sweep map before any sweep set d and e from
    the placeholder; after a d × e sweep with "sweep x" switched to k, a
    click at d ≈ 158 set k = 158 N/m; typing 1e9 then 160 left the d slider
    spanning -5 … 1e9 mm."""
    from bokeh.events import Tap

    from islider_rs.explorer import Explorer

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        app = Explorer()
    p0 = app.read().params
    # the sweep map shows nothing yet (no fake 0..1 map): a click there does nothing
    assert np.isnan(app.sweep_map.source.data["z"][0]).all()
    app._tapped(Tap(app.sweep_map.figure, x=0.5, y=0.5))
    assert app.read().params == p0
    # a d x e sweep shown, then the dropdown switched to k: a click is on d x e still
    app.sweep_ds = state.sweep_around(app.read(), "d", "e", [0.155, 0.16], [0.07, 0.072])[0]
    app._sweep_setting = app.read()
    app.sweep_x.value = "k"
    app._tapped(Tap(app.sweep_map.figure, x=158.0, y=71.0))
    got = app.read().params
    assert (got.d, got.e, got.k) == pytest.approx((0.158, 0.071, p0.k))
    # the dwell map likewise: the axes of the grid it shows
    if app._map_shown is not None:
        assert app._shown_axes(app.map.figure) == (app._map_shown[0].x, app._map_shown[0].y)
    # a refused value does not widen the slider; an accepted one does once evaluated
    d = app.design.fields["d"]
    start, end = d.slider.start, d.slider.end
    d.text.value = "1e9"
    assert (d.slider.start, d.slider.end) == (start, end) and d.slider.value == end
    d.text.value = "160"
    assert (d.slider.start, d.slider.end) == (start, end) and d.slider.value == 160.0
    app.pool.shutdown()


def test_a_find_the_stops_error_goes_once_the_wanted_times_change():
    """Issue 29: a "find the stops" error stayed after the input was corrected."""
    from islider_rs.explorer import Explorer

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        app = Explorer()
    app.target_right.text.value = ""
    app._find_clicked(None)
    assert app.message.visible and "give both wanted dwell times" in app.message.object
    app.target_right.text.value = "30"
    assert not app.message.visible and app.message.object == ""
    # a refusal of the design itself is not cleared by the targets
    app._refused_text("d=300 mm must be < l2+l3+ls = 180 mm", None)
    app.target_left.text.value = "40"
    assert app.message.visible
    app.pool.shutdown()


def test_k_is_disabled_and_says_why_for_the_pneumatic_cylinder():
    """k is a main control but the pneumatic cylinder has no spring (issue 29)."""
    from islider_rs.explorer import Explorer

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        app = Explorer()
    k = app.design.fields["k"]
    assert app.run.cylinder.value == "pneumatic"
    assert k.slider.disabled and k.text.disabled
    label = k.slider.label if "label" in k.slider.param else k.slider.name
    assert "not used by the pneumatic cylinder" in label
    # and it does nothing there: the core's metrics do not depend on k
    a = isl.simulate(isl.Params(k=50.0), isl.DcMotor(), **RUN).metrics["dwell_right"]
    b = isl.simulate(isl.Params(k=150.0), isl.DcMotor(), **RUN).metrics["dwell_right"]
    assert a == b
    app.run.cylinder.value = "spring"
    assert not k.slider.disabled and not k.text.disabled
    label = k.slider.label if "label" in k.slider.param else k.slider.name
    assert "not used" not in label
    app.pool.shutdown()


@pytest.mark.skipif(CHROMIUM is None, reason="needs chromium (apt-get install chromium)")
def test_in_a_browser_a_saved_explorer_says_it_is_static(tmp_path):
    """``isl.explore().save("x.html")``: the page shows one design and does
    nothing on input (no Python behind it); it says so (issue 29: it did
    not). The live page does not show the note."""
    from playwright.sync_api import expect

    layout = isl.explore()
    path = tmp_path / "explorer.html"
    layout.save(str(path), resources="inline")  # (no CDN on this machine)
    with _browser_page(path.as_uri()) as (page, errors):
        note = page.locator(".isl-static-note")
        expect(note).to_be_visible(timeout=30_000)
        expect(note).to_contain_text("does nothing when its controls change")
    assert layout.objects[1].objects[1].visible is False  # the live layout: no note


# where a figure (found by its css class, through the shadow roots Bokeh draws in) and
# its canvas lie in the page, and how wide the page scrolls [px]
_PLACED = """(cls) => {
  const deep = (root, sel) => {
    const el = root.querySelector(sel);
    if (el) return el;
    for (const n of root.querySelectorAll('*')) {
      if (n.shadowRoot) { const f = deep(n.shadowRoot, sel); if (f) return f; }
    }
    return null;
  };
  const fig = deep(document, '.' + cls);
  if (!fig) return null;
  const canvas = deep(fig.shadowRoot || fig, 'canvas');
  const b = fig.getBoundingClientRect();
  return {left: b.left, right: b.right, width: b.width,
          canvas: canvas ? canvas.getBoundingClientRect().width : 0,
          scroll: document.documentElement.scrollWidth};
}"""


def _wait_placed(page, cls, condition):
    """The figure's placement once ``condition`` (JS, of ``p``) holds."""
    page.wait_for_function(
        f"(cls) => {{ const p = ({_PLACED})(cls); return p !== null && ({condition}); }}",
        arg=cls,
        timeout=10_000,
    )
    return page.evaluate(_PLACED, cls)


@pytest.mark.skipif(CHROMIUM is None, reason="needs chromium (apt-get install chromium)")
def test_in_a_browser_map_clicks_and_refused_values(served):
    """Issue 29 in a real page: a click on the sweep map before any sweep does
    nothing (it set d = e = 0.5 mm); after a d × e sweep with "sweep x"
    switched to k, a click moves d and e, not k (it set k = 158 N/m); a
    refused typed value (1e9 mm) does not widen the d slider. The layout: no
    sideways scrolling at 1280 px; at 1920 px the revolution's plots take the
    640 px more (issue 29: a third of the window stayed empty), drawn (their
    canvas as wide as they are) before and after the design changes."""
    import re

    from playwright.sync_api import expect

    url, records = served
    with _browser_page(url) as (page, errors):
        expect(page.locator("#m-dwell_right")).not_to_have_text("", timeout=30_000)
        # a 1280 px wide window: no sideways scrolling (issue 29: ~1390 px fixed)
        page.set_viewport_size({"width": 1280, "height": 1000})
        page.wait_for_function("document.documentElement.scrollWidth <= 1280", timeout=10_000)
        narrow = _wait_placed(
            page,
            "isl-series-omega",
            "p.right <= 1280 && p.width >= 380 && p.canvas === p.width",
        )
        d_box = page.locator(".isl-text-d input")
        e_box = page.locator(".isl-text-e input")
        k_box = page.locator(".isl-text-k input")
        d0, e0, k0 = d_box.input_value(), e_box.input_value(), k_box.input_value()

        # a refused value: the message, and the slider's range as it was
        handle = page.locator(".isl-slider-d .noUi-handle")
        top = handle.get_attribute("aria-valuemax")
        d_box.fill("1e9")
        d_box.press("Enter")
        expect(page.locator(".isl-problem")).to_contain_text("d=", timeout=10_000)
        d_box.fill(d0)
        d_box.press("Enter")
        expect(page.locator(".isl-problem")).to_be_hidden(timeout=15_000)
        assert handle.get_attribute("aria-valuemax") == top

        # 1920 px wide: the sidebar and the drawing column keep their width, the
        # revolution's plots (a fixed height) take the rest, drawn at that width
        page.set_viewport_size({"width": 1920, "height": 1000})
        wide_enough = (
            f"p.scroll <= 1920 && p.right <= 1920 && p.left === {narrow['left']}"
            f" && p.width >= {narrow['width'] + 600} && p.canvas === p.width"
        )
        wide = _wait_placed(page, "isl-series-omega", wide_enough)
        assert wide["width"] > 2.5 * narrow["width"]  # (385 -> 1025 px)

        page.get_by_text("sweep around this design").click()
        sweep_map = page.locator(".isl-sweep-map")
        expect(sweep_map).to_be_visible(timeout=10_000)
        sweep_map.click()  # before any sweep: nothing moves (checked below)

        n_box = page.locator(".isl-sweep-n input")
        n_box.fill("3")
        n_box.press("Enter")
        page.locator(".isl-sweep-run button").click()
        done = re.compile(r"9 designs in [\d.]+ s")  # (not "running 9 designs ...")
        expect(page.locator(".isl-sweep-status")).to_contain_text(done, timeout=60_000)
        # the server handled the click before the sweep (one connection, in order):
        # d and e are as they were
        assert (d_box.input_value(), e_box.input_value()) == (d0, e0)
        page.locator(".isl-sweep-x select").select_option("k")
        box = sweep_map.bounding_box()
        assert box is not None
        # the map shows d x e: d and e move, k stays (a point left of the centre)
        right_before = page.locator("#m-dwell_right").text_content()
        sweep_map.click(position={"x": 0.35 * box["width"], "y": 0.5 * box["height"]})
        expect(d_box).not_to_have_value(d0, timeout=10_000)
        d = units.parse_typed(d_box.input_value(), "d", "m")
        assert abs(d - float(d0) * 1e-3) <= 0.05 * float(d0) * 1e-3 * 1.01  # in the span
        assert k_box.input_value() == k0
        # the new design's revolution drawn at the full width again
        design = page.locator(".bk-tab").filter(has_text="design").first
        design.click()
        expect(page.locator("#m-dwell_right")).not_to_have_text(right_before, timeout=10_000)
        _wait_placed(page, "isl-series-omega", wide_enough)


def test_motor_not_big_enough_is_red():
    """'motor big enough: no' in red like the limits it exceeds (issue 29)."""
    from islider_rs.explorer import views

    r = isl.simulate(isl.Params(), isl.DcMotor(), **RUN)
    small = isl.MotorLimits(torque_cont=5.0)
    ev = state.Evaluation(metrics=dict(r.metrics), utilisation=isl.check_motor(r, small))
    text = views.metrics_html(ev)
    assert ev.utilisation["ok"] is False
    assert '<td id="m-motor_ok" style="color:#b00020;font-weight:bold">no</td>' in text
    ev.utilisation = isl.check_motor(r, isl.MotorLimits(torque_cont=50.0))
    assert '<td id="m-motor_ok">yes</td>' in views.metrics_html(ev)


_LOADS_SHOWN = tuple(n for n in views.METRIC_GROUPS["loads"] if n != "stage_model_holds")


def _loads_run(p):
    """simulate(..., loads=True) of ``p`` as the explorer runs it. (Call it
    before the page opens: warnings.catch_warnings is not thread-safe, and
    the server's thread uses it for each evaluation.)"""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", isl.StageModelWarning)
        return isl.simulate(p, isl.DcMotor(), loads=True, **RUN)


def _expect_loads(page, r, verdict: str) -> None:
    """The page's load metrics are those of ``r`` = simulate(...,
    loads=True) (as the page rounds them), its staged-model verdict is
    ``verdict``, and the loads panel's data are r's channels over the
    reported revolution (bit for bit: Bokeh sends float64 arrays as they are)."""
    from playwright.sync_api import expect

    for n in _LOADS_SHOWN:
        want = units.show(r.metrics[n], isl.METRICS[n].unit, 6)
        expect(page.locator(f"#m-{n}")).to_have_text(want, timeout=30_000)
    expect(page.locator("#m-stage_model_holds")).to_have_text(verdict, timeout=10_000)
    a, b = state.reported_window(r)
    keep = (r.t >= a) & (r.t <= b)
    want = {k: getattr(r, k)[keep] for k in state.LOAD_CHANNELS_SHOWN}
    page.wait_for_function(
        """(want) => {
          const m = Bokeh.documents[0].get_model_by_name('isl-loads-series');
          if (!m) return false;
          for (const [k, [n, first, last, lo, hi]] of Object.entries(want)) {
            const v = m.data[k];
            if (!v || v.length !== n || v[0] !== first || v[n - 1] !== last) return false;
            let a = Infinity, b = -Infinity;
            for (const x of v) { a = Math.min(a, x); b = Math.max(b, x); }
            if (a !== lo || b !== hi) return false;
          }
          return true;
        }""",
        arg={
            k: [len(v), float(v[0]), float(v[-1]), float(v.min()), float(v.max())]
            for k, v in want.items()
        },
        timeout=10_000,
    )


@pytest.mark.skipif(CHROMIUM is None, reason="needs chromium (apt-get install chromium)")
def test_in_a_browser_the_loads_panel_shows_simulates_loads_and_the_verdict(served):
    """The paper's design holds (the stops push throughout); a heavy rod CD
    (m3 = 2 kg, typed) makes the right stop pull in mid-dwell: the panel's
    metrics, its verdict and its channels follow, each simulate's."""
    url, _ = served
    p0 = isl.Params()
    light, heavy = _loads_run(p0), _loads_run(p0.replace(m3=2.0))
    assert (light.metrics["stage_model_holds"], heavy.metrics["stage_model_holds"]) == (1.0, 0.0)
    with _browser_page(url) as (page, errors):
        _expect_loads(page, light, "yes")
        page.get_by_text("more parameters").click()  # the card that holds the masses
        m3 = page.locator(".isl-text-m3 input")
        m3.fill("2 kg")
        m3.press("Enter")
        _expect_loads(page, heavy, "NO: a stop would have to pull, or the cylinder give way")
        assert not errors, errors


def test_an_evaluation_leaves_the_process_warnings_alone(monkeypatch):
    """The explorer evaluates on the server's worker thread, so it must not
    swap the process's warning filters (warnings.catch_warnings is not
    thread-safe: another thread's warnings would be lost or filtered): it
    gets simulate's warnings as values. While the core runs, the filters
    and the warning display are the caller's; a design that completes no
    revolution within the time limit comes back with simulate's own
    NoRevolutionWarning text, and nothing is warned."""
    from islider_rs import _core

    setting = state.make_setting(
        isl.Params().to_dict(), "dc", {}, "pneumatic", "plastic", t_limit=0.05
    )
    with pytest.warns(isl.NoRevolutionWarning) as said:
        isl.simulate(setting.params, setting.drive, options=setting.options.replace(loads=True))
    seen = []
    real = _core.simulate

    def spy(*args):
        seen.append((list(warnings.filters), warnings.showwarning))
        return real(*args)

    monkeypatch.setattr(_core, "simulate", spy)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mine = (list(warnings.filters), warnings.showwarning)
        ev = state.evaluate(setting)
    assert seen == [mine]  # the core ran under the caller's filters and display
    assert not caught
    assert ev.warning == str(said[0].message)
