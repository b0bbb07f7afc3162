"""Motor and gearbox selection (docs/motor_selection.md): every row of the
table is check_motor of a direct simulate of that motor and ratio, to the
bit; ``best`` is the optimum of the criterion among the passing rows of a
catalogue built so that the answer is known; a catalogue's bad row is named
with its column; units in headers, [units] tables and cells give the same
catalogue as SI numbers; the store resumes to the bits of a clean run."""

import math
import warnings

import numpy as np
import pandas as pd
import pytest

import islider_rs as isl
from islider_rs.studies.catalogue import example_path
from islider_rs.studies.motors import CatalogueError
from islider_rs.sweeps import chunk as chunk_mod

W = 2 * math.pi * 10  # 600 rpm at the crank [rad/s]
PAPER = dict(kt=0.678, kb=0.678, ra=0.4, la=0.05, jm=0.0565, bm=0.226, vt=60.0)
# ample ratings beside the one a test varies
AMPLE = dict(torque_peak=60, current_cont=60, current_peak=100, speed_max=150)

HEADER = (
    "name,kind,kt [N m/A],kb,ra,la [mH],jm [kg cm^2],bm,vt,torque_cont,torque_peak,"
    "current_cont,current_peak,speed_max [rpm],mass,price\n"
)
ROWS = [
    "DC-paper,dc,0.678,0.678,0.4,50,565,0.226,60,15,45,45,80,955,22,650\n",
    "PM-1,pm,0.75,,,,6,2e-4,,3.18,9.5,4.3,13,5000,5,690\n",
    "PM-2,pm,0.9,,,,15,4e-4,,6.37,19.1,7.1,21.3,4500,8.5,1050\n",
]


def write_csv(tmp_path, rows=ROWS, header=HEADER, name="motors.csv"):
    path = tmp_path / name
    path.write_text("# a test catalogue\n" + header + "".join(rows), encoding="utf-8")
    return path


def test_rows_are_read_in_si_from_units_in_headers_cells_and_toml(tmp_path):
    cat = isl.MotorCatalogue.from_csv(write_csv(tmp_path))
    paper = cat["DC-paper"]
    assert paper.drive() == isl.DcMotor(**PAPER)  # la 50 mH, jm 565 kg cm²
    assert paper.speed_max == pytest.approx(955 * 2 * math.pi / 60, rel=1e-15)
    assert cat["PM-1"].jm == pytest.approx(6e-4, rel=1e-15) and cat["PM-1"].kb is None
    # the same rows in SI, with units in cells, and as TOML with a [units] table
    si = isl.MotorCatalogue.from_rows(
        [
            dict(name="DC-paper", kind="dc", **PAPER, torque_cont=15, torque_peak=45,
                 current_cont=45, current_peak=80, speed_max="955 rpm", mass=22, price=650),
            dict(name="PM-1", kind="pm", kt=0.75, jm=6e-4, bm=2e-4, torque_cont=3.18,
                 torque_peak=9.5, current_cont=4.3, current_peak=13, speed_max="5000 rpm",
                 mass=5, price=690),
            dict(name="PM-2", kind="pm", kt=0.9, jm="15 kg*cm**2", bm=2e-4 * 2,
                 torque_cont=6.37, torque_peak=19.1, current_cont=7.1, current_peak=21.3,
                 speed_max=4500 * 2 * math.pi / 60, mass=8.5, price=1050),
        ]
    )  # fmt: skip
    assert [m.name for m in si] == list(cat.names)
    for a, b in zip(si, cat, strict=True):  # pint's conversions against ours: 1 ulp
        for k, v in a.to_dict().items():
            w = b.to_dict()[k]
            assert v == w if not isinstance(v, float) else v == pytest.approx(w, rel=2e-16)
    toml = tmp_path / "motors.toml"
    toml.write_text(
        '[units]\nla = "mH"\njm = "kg cm^2"\nspeed_max = "rpm"\n'
        '[[motor]]\nname = "DC-paper"\nkind = "dc"\nkt = 0.678\nkb = 0.678\nra = 0.4\n'
        "la = 50\njm = 565\nbm = 0.226\nvt = 60\ntorque_cont = 15\ntorque_peak = 45\n"
        "current_cont = 45\ncurrent_peak = 80\nspeed_max = 955\nmass = 22\nprice = 650\n"
        '[[motor]]\nname = "PM-1"\nkind = "pm"\nkt = "0.75 N m/A"\njm = 6\nbm = 2e-4\n'
        "torque_cont = 3.18\ntorque_peak = 9.5\ncurrent_cont = 4.3\ncurrent_peak = 13\n"
        'speed_max = "5000 rpm"\nmass = 5\nprice = 690\n'
        '[[motor]]\nname = "PM-2"\nkind = "pm"\nkt = 0.9\njm = 15\nbm = 4e-4\n'
        "torque_cont = 6.37\ntorque_peak = 19.1\ncurrent_cont = 7.1\ncurrent_peak = 21.3\n"
        "speed_max = 4500\nmass = 8.5\nprice = 1050\n",
        encoding="utf-8",
    )
    assert isl.MotorCatalogue.from_toml(toml) == cat


def test_the_example_catalogue_ships_as_csv_and_toml_alike_and_says_it_is_illustrative():
    csv_path = example_path()
    toml_path = csv_path.replace(".csv", ".toml")
    cat = isl.MotorCatalogue.example()
    assert isl.MotorCatalogue.from_toml(toml_path) == cat
    for path in (csv_path, toml_path):
        with open(path, encoding="utf-8") as f:
            assert "ILLUSTRATIVE" in f.read()
    assert {m.kind for m in cat} == {"dc", "pm"} and len(cat) >= 8
    # the paper's motor is its first row
    assert cat[0].drive() == isl.DcMotor()


# (row, what is wrong with it, the old cell text, the new one, its line, column, message)
BAD_ROWS = [
    (0, ",0.4,", ",-0.4,", 3, "ra", "ra=-0.4 must be > 0"),
    (1, ",0.75,", ",0.75 blorp,", 4, "kt", "unknown unit"),
    (1, ",5000,", ",,", 4, "speed_max", "missing"),
    (0, ",dc,", ",dcc,", 3, "kind", "did you mean 'dc'"),
    (1, "PM-1,", "DC-paper,", 4, "name", "also the name of line 3"),
    (1, ",9.5,", ",-9.5,", 4, "torque_peak", "torque_peak=-9.5 must be > 0"),
    (1, ",5000,", ",5000 m,", 4, "speed_max", "not a unit of rad/s"),
    (0, ",650\n", ",650,2.0\n", 3, "kp", "speed-loop setting"),
]


@pytest.mark.parametrize("row, old, new, line, column, text", BAD_ROWS)
def test_a_bad_row_names_the_file_the_row_and_the_column(
    tmp_path, row, old, new, line, column, text
):
    header = HEADER.replace(",price\n", ",price,kp\n")  # a pm loop gain column, blank
    rows = [r.replace("\n", ",\n") for r in ROWS]
    rows[row] = rows[row].replace(old.replace("\n", ",\n"), new.replace("\n", "\n"))
    assert rows[row] != ROWS[row].replace("\n", ",\n")  # the test changed the cell
    path = write_csv(tmp_path, rows, header)
    with pytest.raises(CatalogueError) as info:
        isl.MotorCatalogue.from_csv(path)
    err = info.value
    message = str(err)
    assert (err.row, err.column) == (line, column)
    assert f"line {line}" in message and f"column {column!r}" in message and text in message
    assert str(path) in message and "\n" not in message and len(message) <= 300 + len(str(path))
    assert isinstance(err, ValueError)


def test_a_bad_header_names_the_column(tmp_path):
    for header, text in (
        (HEADER.replace("kt [N m/A]", "kt [N m]"), "not a unit of N m/A"),
        (HEADER.replace("speed_max [rpm]", "spead_max"), "did you mean 'speed_max'"),
    ):
        with pytest.raises(CatalogueError, match=text) as info:
            isl.MotorCatalogue.from_csv(write_csv(tmp_path, header=header))
        assert info.value.column in ("kt", "spead_max")


def test_every_row_equals_check_motor_of_a_direct_simulate_to_the_bit(tmp_path):
    cat = isl.MotorCatalogue.from_csv(write_csv(tmp_path))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", isl.NotSettledWarning)
        sel = isl.select_motor(
            isl.Params(), cat, [1, 3, 7], crank_speed="600 rpm", progress=False,
            inertia_ratio_max=10, targets={"dwell_right": ("19 ms", None)},
        )  # fmt: skip
    table = sel.table
    assert len(table) == 9 and list(table["gr"]) == [1.0, 3.0, 7.0] * 3
    assert table["passes"].any() and not table["passes"].all()  # both verdicts occur
    for i, row in table.iterrows():
        c = sel.candidate(i)
        motor = cat[row["motor"]]
        assert c.params == isl.Params(gr=row["gr"])
        if motor.kind == "pm":  # the documented speed loop and start
            iq_max = min(motor.current_peak, motor.torque_peak / motor.kt)
            kp = iq_max / W
            assert c.drive == isl.PmServo(
                kt=motor.kt, bm=motor.bm, jm=motor.jm, speed_ref=W, kp=kp,
                ki=kp * 4 * W / (2 * math.pi), iq_max=iq_max,
            )  # fmt: skip
            assert c.options.omega0 == W
        else:
            assert c.options.omega0 == 0.0
        assert c.options.until == "settled" and c.options.t_end == 10.0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", isl.NotSettledWarning)
            r = isl.simulate(c.params, c.drive, options=c.options)
        check = isl.check_motor(r, c.limits)
        for name in ("torque_cont", "torque_peak", "current_cont", "current_peak", "speed_max",
                     "inertia_ratio_max"):  # fmt: skip
            assert row[f"utilisation_{name}"] == check[f"utilisation_{name}"], (i, name)
        for m in ("torque_rms", "torque_peak_run", "current_rms", "current_peak_run",
                  "speed_peak", "dwell_right", "dwell_left", "period", "omega_mean"):  # fmt: skip
            assert row[m] == r.metrics[m], (i, m)
        assert row["motor_torque_rms"] == r.metrics["torque_rms"] / row["gr"]
        assert row["motor_speed_peak"] == r.metrics["speed_peak"] * row["gr"]
        assert row["settled"] == r.settled
        speed_ok = motor.kind == "dc" or abs(r.metrics["omega_mean"] / W - 1) <= 1e-3
        verdict = check["ok"] and r.settled and speed_ok and r.metrics["dwell_right"] >= 0.019
        assert row["passes"] == verdict, i
        if not verdict:
            assert row["failure"] != ""
        worst = max(
            (check[k], k.removeprefix("utilisation_"))
            for k in check
            if k.startswith("utilisation_")
        )
        assert (row["utilisation"], row["binding"]) == worst


def test_best_is_the_optimum_of_the_criterion_among_the_passing_rows():
    # four copies of the paper's motor: the same demand (documented in
    # metrics.md: 11.39 N m RMS at gr = 1), different ratings and prices
    def motor(name, torque_cont, mass, price):
        return dict(name=name, kind="dc", **PAPER, torque_cont=torque_cont, mass=mass,
                    price=price, **AMPLE)  # fmt: skip

    cat = isl.MotorCatalogue.from_rows(
        [
            motor("A-too-small", 10.0, 5.0, 100.0),  # 11.39 N m RMS is over its 10
            motor("B-just", 12.0, 30.0, 400.0),
            motor("C-cheap", 20.0, 20.0, 300.0),
            motor("D-light", 40.0, 10.0, 900.0),
        ]
    )
    expected = {"torque_cont": "B-just", "price": "C-cheap", "mass": "D-light"}
    for criterion, name in expected.items():
        sel = isl.select_motor(isl.Params(), cat, [1.0], criterion=criterion, progress=False)
        t = sel.table.set_index("motor")
        assert list(t["passes"]) == [False, True, True, True]
        assert t.loc["A-too-small", "failure"] == "torque_cont over"
        assert sel.best["motor"] == name and sel.best["gr"] == 1.0
        assert list(sel.ranked[criterion]) == sorted(t.loc[t["passes"], criterion])
    # nothing passes: no best
    none = isl.select_motor(
        isl.Params(), cat, [1.0], targets={"dwell_right": (1.0, None)}, progress=False
    )
    assert none.best is None and none.ranked.empty
    assert set(none.table["failure"]) == {"torque_cont over", "dwell_right below"}


def test_ties_go_to_the_row_with_more_headroom():
    cat = isl.MotorCatalogue.from_rows(
        [dict(name="paper", kind="dc", **PAPER, torque_cont=15, **AMPLE)]
    )
    sel = isl.select_motor(isl.Params(), cat, [1.0, 2.0, 3.0], progress=False)
    ok = sel.table[sel.table["passes"]]
    assert len(ok) >= 2  # the same motor, so the same torque_cont: a tie
    assert sel.best["utilisation"] == ok["utilisation"].min()


def test_store_resumes_after_an_interrupt_to_the_bits_of_a_clean_run(tmp_path, monkeypatch, capsys):
    cat = isl.MotorCatalogue.from_csv(write_csv(tmp_path))
    kw = dict(crank_speed=W, progress=False, chunk_size=2, inertia_ratio_max=10)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", isl.NotSettledWarning)
        clean = isl.select_motor(isl.Params(), cat, [1, 3, 7], **kw)
    real = chunk_mod.run_chunk
    calls = []

    def interrupted(*args):
        calls.append(len(args[2][0]))
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args)

    store = tmp_path / "sel.zarr"
    monkeypatch.setattr(chunk_mod, "run_chunk", interrupted)
    with pytest.raises(KeyboardInterrupt):
        isl.select_motor(isl.Params(), cat, [1, 3, 7], store=store, **kw)
    import xarray as xr

    assert int(xr.open_zarr(store)["done"].sum()) == 2  # chunks of 2: (1, 3) of the dc motor
    again = []

    def counted(*args):
        again.append(len(args[2][0]))
        return real(*args)

    monkeypatch.setattr(chunk_mod, "run_chunk", counted)
    capsys.readouterr()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", isl.NotSettledWarning)
        resumed = isl.select_motor(
            isl.Params(), cat, [1, 3, 7], store=store, **{**kw, "progress": True}
        )
    assert sum(again) == 7  # the 7 candidates not stored
    pd.testing.assert_frame_equal(resumed.table, clean.table)
    # the progress bar counts candidates and starts at those the store holds
    err = capsys.readouterr().err
    assert "select_motor" in err and "2/9" in err and "9/9" in err and "0/9" not in err
    assert "candidate/s" in err
    # the store reads back verified (every checksum), its table group too
    from islider_rs.cli import main

    assert main(["verify", str(store)]) == 0
    ds = isl.open_store(store)
    np.testing.assert_array_equal(ds["gr"].values, [1.0, 3.0, 7.0] * 3)
    np.testing.assert_array_equal(ds["torque_rms"].values, clean.table["torque_rms"])
    verified = isl.open_store(store, group="table")
    np.testing.assert_array_equal(verified["utilisation"].values, clean.table["utilisation"])
    # the ratings may change on resume (nothing rerun); the designs may not
    tighter = isl.MotorCatalogue.from_csv(
        write_csv(tmp_path, [ROWS[0].replace(",15,45,", ",10,45,"), *ROWS[1:]], name="b.csv")
    )
    again.clear()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", isl.NotSettledWarning)
        judged = isl.select_motor(isl.Params(), tighter, [1, 3, 7], store=store, **kw)
    assert again == [] and judged.table.loc[0, "failure"] == "torque_cont over"
    with pytest.raises(ValueError, match="gear_ratios"):
        isl.select_motor(isl.Params(), cat, [1, 3], store=store, **kw)
    table = xr.open_zarr(store, group="table")
    np.testing.assert_array_equal(table["utilisation"].values, judged.table["utilisation"])


@pytest.mark.parametrize(
    "kw, exc, text",
    [
        ({"gear_ratios": [1, -2]}, isl.DesignError, "gr=-2"),
        ({"gear_ratios": [2, 2]}, ValueError, "more than once"),
        ({"gear_ratios": []}, ValueError, "at least one"),
        ({"crank_speed": None}, TypeError, "crank_speed"),
        ({"crank_speed": "600 mm"}, ValueError, "crank_speed"),
        ({"criterion": "torque_con"}, isl.UnknownNameError, "did you mean"),
        ({"targets": {"dwell_rite": (0.1, None)}}, isl.UnknownNameError, "dwell_rite"),
        ({"targets": {"dwell_right": (0.3, 0.2)}}, ValueError, "targets"),
        ({"catalogue": "motors.xlsx"}, ValueError, ".csv or a .toml"),
    ],
)
def test_bad_input_names_the_argument(tmp_path, kw, exc, text):
    args = dict(p=isl.Params(), catalogue=isl.MotorCatalogue.example(), progress=False,
                crank_speed=W, t_end=0.01)  # fmt: skip
    with pytest.raises(exc, match=text.replace("(", r"\(")):
        isl.select_motor(**{**args, **kw})


def test_a_criterion_a_motor_lacks_is_refused_before_anything_runs(tmp_path):
    rows = list(ROWS)
    rows[1] = rows[1].replace(",690\n", ",\n")
    cat = isl.MotorCatalogue.from_csv(write_csv(tmp_path, rows))
    with pytest.raises(ValueError, match=r"criterion='price'.*'PM-1'"):
        isl.select_motor(isl.Params(), cat, crank_speed=W, criterion="price", progress=False)


def test_the_charts_mark_the_chosen_row_and_cut_no_label(tmp_path, monkeypatch):
    from islider_rs import charts
    from islider_rs.charts import motor_select as chart_mod

    cat = isl.MotorCatalogue.from_csv(write_csv(tmp_path))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", isl.NotSettledWarning)
        sel = isl.select_motor(
            isl.Params(), cat, [1, 3, 7], crank_speed=W, progress=False, inertia_ratio_max=10
        )
    assert sel.best is not None
    figs = []
    real_save = chart_mod.save

    def keep(fig, stem):
        figs.append(fig)
        return real_save(fig, stem)

    monkeypatch.setattr(chart_mod, "save", keep)
    written = charts.motor_selection(sel, out=tmp_path / "ts")
    written += charts.utilisation_chart(sel, n=4, out=tmp_path / "ut")
    assert [p.rsplit(".", 1)[1] for p in written] == ["png", "svg"] * 2
    ts, ut = figs
    for fig in figs:  # every text inside the figure: nothing cut at its edge
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        canvas = FigureCanvasAgg(fig)
        canvas.draw()  # the constrained layout, as saved
        renderer = canvas.get_renderer()
        box = fig.bbox
        ticks = {  # the tick labels are laid out by matplotlib (those off the view not drawn)
            id(lab)
            for tick in fig.findobj(lambda a: a.__class__.__name__.endswith("Tick"))
            for lab in (tick.label1, tick.label2)
        }
        for t in fig.findobj(lambda a: hasattr(a, "get_text") and a.get_text()):
            if not t.get_visible() or id(t) in ticks:
                continue
            e = t.get_window_extent(renderer)
            assert box.x0 - 1 <= e.x0 and e.x1 <= box.x1 + 1, t.get_text()
            assert box.y0 - 1 <= e.y0 and e.y1 <= box.y1 + 1, t.get_text()
    for ax in ts.axes:  # each ratio's label inside its panel
        for t in ax.texts:
            e, a = t.get_window_extent(), ax.get_window_extent()
            assert a.x0 - 1 <= e.x0 and e.x1 <= a.x1 + 1, (ax.get_title(), t.get_text())
            assert a.y0 - 1 <= e.y0 and e.y1 <= a.y1 + 1, (ax.get_title(), t.get_text())
    # the chosen row starred once, at its RMS point, in its motor's panel, named in the title
    best = sel.best
    stars = [(ax, ln) for ax in ts.axes for ln in ax.lines if ln.get_marker() == "*"]
    assert len(stars) == 1
    ax, star = stars[0]
    assert ax.get_title().startswith(f"{best['motor']} (")
    rpm = 60 / (2 * math.pi)
    np.testing.assert_allclose(
        [star.get_xdata()[0], star.get_ydata()[0]],
        [best["motor_speed_mean"] * rpm, best["motor_torque_rms"]],
        rtol=1e-12,
    )
    assert ax.get_xlabel() == "motor speed [rpm]" and ax.get_ylabel() == "motor torque [N·m]"
    assert f"best by torque_cont: {best['motor']} at {best['gr']:g}:1" in ts._suptitle.get_text()
    # the utilisation chart: the best rows in their rank, the line at 1
    (uax,) = ut.axes
    labels = [t.get_text() for t in uax.get_yticklabels()]
    assert labels[0].startswith(f"{best['motor']} at {best['gr']:g}:1\ntorque_cont ")
    assert " N·m; period " in labels[0] and labels[0].endswith("; passes")
    assert any(list(ln.get_xdata()) == [1.0, 1.0] for ln in uax.lines)
