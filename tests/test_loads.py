"""The loads of simulate() against an independent full-coordinate solve.

tests/reference_model.py's ``loads_full_coordinates`` builds the 17 body
coordinates, their 16 constraint rows and the equations of motion, takes the
accelerations from its own loop closure (complex step, Richardson), and
solves for the constraint multipliers and the crank torque; it never sees the
core's closed form (docs/model.md §10). Every load channel agrees to 1e-9 of
the largest force at the sample, in every stage, for every drive, cylinder
model and impact law; the torque the multipliers need is the drive's.
"""

from pathlib import Path

import numpy as np
import pytest
import reference_model as ref

import islider_rs as isl
from islider_rs import _core

LOADS = (
    "f_O_x",
    "f_O_y",
    "f_A_x",
    "f_A_y",
    "f_D_x",
    "f_D_y",
    "f_cyl",
    "f_cyl_side",
    "m_cyl",
    "f_guide",
    "f_friction",
    "f_stop",
)

CASES = [
    ("dc", isl.DcMotor(), "pneumatic", "plastic", {}),
    ("dc", isl.DcMotor(), "hooke", "continuous", {"k": 400.0}),
    ("dc", isl.DcMotor(), "spring", "plastic", {}),
    ("dc", isl.DcMotor(), "pressure", "continuous", {"pc": 3e5, "bore": 0.025}),
    ("constant speed", isl.ConstantSpeed(25.0), "hooke", "plastic", {"k": 300.0}),
    (
        "pm pi",
        isl.PmServo(speed_ref=40.0, kp=2.0, ki=20.0, iq_max=40.0),
        "pneumatic",
        "continuous",
        {},
    ),
    (
        "dc, other design",
        isl.DcMotor(),
        "hooke",
        "plastic",
        {"m4": 1.5, "ms": 0.8, "mu": 0.3, "k": 200.0, "gr": 2.0},
    ),
]


def _samples(r, per_stage=8):
    """Sample indices spread over the run, `per_stage` in each stage."""
    idx = []
    for s in (1, 2, 3):
        where = np.flatnonzero(r.stage == s)
        assert where.size > per_stage, f"stage {s} visited {where.size} times"
        idx.extend(where[np.linspace(0, where.size - 1, per_stage).astype(int)])
    return idx


@pytest.mark.parametrize(
    ("name", "drive", "cylinder", "impact", "over"),
    CASES,
    ids=[c[0] + "-" + c[2] + "-" + c[3] for c in CASES],
)
def test_loads_match_the_full_coordinate_multipliers(name, drive, cylinder, impact, over):
    p = isl.Params(**over)
    r = isl.simulate(p, drive, 0.5, dt=2e-4, cylinder=cylinder, impact=impact)
    jm = 0.0 if isinstance(drive, isl.ConstantSpeed) else drive.jm
    q = {k: getattr(p, k) for k in ref.PAPER}
    length = p.l1 + p.l2 + p.l3 + p.ls
    worst = 0.0
    for i in _samples(r):
        want = ref.loads_full_coordinates(
            q, int(r.stage[i]), r.theta[i], r.omega[i], r.alpha[i], cylinder, jm
        )
        scale = max(abs(want[k]) for k in LOADS)
        for k in LOADS:
            # the moment over the mechanism's length, as a force
            s = scale * length if k == "m_cyl" else scale
            err = abs(getattr(r, k)[i] - want[k]) / s
            assert err <= 1e-9, f"{name}: {k} at t = {r.t[i]}: {getattr(r, k)[i]} vs {want[k]}"
            worst = max(worst, err)
        # the crank's moment balance: the torque the multipliers need is τa
        err = abs(r.torque[i] - want["torque"]) / (scale * length)
        assert err <= 1e-9, f"{name}: torque at t = {r.t[i]}: {r.torque[i]} vs {want['torque']}"
    assert worst > 0.0  # the comparison compared numbers


def test_conventional_mechanism_loads_match_the_newton_euler_reference():
    """The plain slider-crank: the torque of the reference's separate
    Newton–Euler free-body solve, and the full-coordinate multipliers."""
    p = isl.Params()
    om = 20.0
    r = isl.simulate(p, isl.ConstantSpeed(om), 0.7, dt=1e-3, mechanism="conventional")
    assert np.all(r.stage == 3)
    q = {k: getattr(p, k) for k in ref.PAPER}
    tau = ref.conventional_torque_newton_euler(q, om, r.theta)
    np.testing.assert_allclose(r.torque, tau, rtol=0, atol=1e-9 * np.abs(tau).max())
    for i in range(0, r.t.size, 37):
        want = ref.loads_full_coordinates(
            q, 3, r.theta[i], r.omega[i], r.alpha[i], "pneumatic", 0.0
        )
        scale = max(abs(want[k]) for k in LOADS)
        for k in LOADS:
            s = scale * (p.l1 + p.l2 + p.l3 + p.ls) if k == "m_cyl" else scale
            assert abs(getattr(r, k)[i] - want[k]) <= 1e-9 * s, k


def test_load_channels_are_bit_identical_in_a_batch_record():
    """simulate_batch(record=...) gives simulate's loads to the bit, at any
    batch position, with 1 or 2 threads."""
    m4 = [3.0, 2.0, 3.0, 1.2, 2.5]
    d = [0.16, 0.16, 0.15, 0.16, 0.155]
    runs = [
        isl.simulate(isl.Params(m4=a, d=b), isl.DcMotor(), 0.3, dt=2e-4, cylinder="hooke")
        for a, b in zip(m4, d, strict=True)
    ]
    for threads in (1, 2):
        out = isl.simulate_batch(
            isl.Params(),
            {"m4": m4, "d": d},
            isl.DcMotor(),
            0.3,
            dt=2e-4,
            cylinder="hooke",
            record=list(LOADS),
            threads=threads,
        )
        for j, r in enumerate(runs):
            for k in LOADS:
                assert np.array_equal(out["record"][k][j], getattr(r, k)), (threads, j, k)


#: The load metrics: NaN unless loads=True, as the core's table defines them.
LOAD_METRICS = tuple(
    k
    for k, m in isl.METRICS.items()
    if "unless loads=True" in m.definition and not k.endswith("_avg")
)
assert len(LOAD_METRICS) == 17


def _last_revolution(r):
    """Grid indices of the reported (last complete) revolution: between the
    last two revolution starts (forward crossings of θ4)."""
    starts = r.events.t[r.events.revolution_start]
    t0, t1 = starts[-2], starts[-1]
    return np.flatnonzero((r.t >= t0) & (r.t <= t1)), t0, t1


@pytest.mark.filterwarnings("ignore::islider_rs.StageModelWarning")
@pytest.mark.parametrize("cylinder", ["pneumatic", "hooke"])
def test_load_metrics_are_the_revolutions_loads(cylinder):
    """Peaks, extremes and RMS of the reported revolution against the same
    quantities over its grid samples: the metrics also take in both sides of
    every stage change, so a peak is at least the grid's and within a step's
    change of it, and the trapezoid RMS agrees to O(dt)."""
    p = isl.Params(k=600.0)
    r = isl.simulate(p, isl.DcMotor(), 1.2, dt=1e-4, cylinder=cylinder, loads=True)
    m = r.metrics
    idx, t0, t1 = _last_revolution(r)
    assert abs((t1 - t0) - m["period"]) < 1e-12
    mag = {b: np.hypot(getattr(r, f"f_{b}_x")[idx], getattr(r, f"f_{b}_y")[idx]) for b in "OAD"}

    def within(v, metric, grid):
        # a metric node beyond the grid (a stage change's one-sided value) is
        # within a step of a grid node: at most the largest change per step
        step = np.abs(np.diff(grid)).max()
        assert grid.max() <= metric <= grid.max() + step, (v, metric, grid.max(), step)

    for b in "OAD":
        within(b, m[f"load_peak_{b}"], mag[b])
        rms = np.sqrt(np.trapezoid(mag[b] ** 2, r.t[idx]) / (r.t[idx[-1]] - r.t[idx[0]]))
        # the grid's trapezoids cut across the loads' jumps at the four stage
        # changes (θ̈ jumps there), which the metric's one-sided nodes keep:
        # an O(dt) difference, ~jump² dt / period
        assert abs(m[f"load_rms_{b}"] - rms) <= 5e-3 * rms, b
    fc = r.f_cyl[idx]
    within("cyl max", m["cyl_force_max"], fc)
    within("cyl min", -m["cyl_force_min"], -fc)
    free = idx[r.stage[idx] == 3]
    within("cyl free", m["cyl_force_free_max"], np.abs(r.f_cyl[free]))
    for side, s in (("right", 1), ("left", 2)):
        held = idx[r.stage[idx] == s]
        fs = r.f_stop[held]
        within(side, m[f"stop_force_peak_{side}"], fs)
        within(side, -m[f"stop_force_min_{side}"], -fs)
    for k, ch in (
        ("cyl_side_peak", "f_cyl_side"),
        ("cyl_moment_peak", "m_cyl"),
        ("guide_force_peak", "f_guide"),
    ):
        within(k, m[k], np.abs(getattr(r, ch)[idx]))
    holds = m["stop_force_min_right"] >= 0 and m["stop_force_min_left"] >= 0
    assert m["stage_model_holds"] == (1.0 if holds else 0.0)


def test_stage_model_holds_flips_with_the_cylinder_force():
    """A heavy rod CD (m3 = 2 kg) at 40 rad/s pulls the slider off the right
    stop in mid-dwell when the cylinder exerts no force
    (pneumatic: only the rods' inertia and weight press on the stops): the
    stop would have to pull, the staged model fails, simulate warns. A Hooke
    cylinder, compressed while the slider is at the right stop, pushes it
    back on: the model holds."""
    p = isl.Params(m3=2.0, k=2000.0)
    drive, t_end = isl.ConstantSpeed(40.0), 4 * np.pi / 40.0 * 1.2
    with pytest.warns(
        isl.StageModelWarning, match=r"right stop would have to pull .* near t=.* theta="
    ) as w:
        r = isl.simulate(p, drive, t_end, loads=True)
    m = r.metrics
    assert m["stop_force_min_right"] < 0.0 < m["stop_force_min_left"]
    assert m["stage_model_holds"] == 0.0
    assert f"{-m['stop_force_min_right']:.4g} N" in str(w[0].message)
    # the series say the same: the dwell's lowest stop force is below 0
    idx, _, _ = _last_revolution(r)
    held = idx[r.stage[idx] == 1]
    assert r.f_stop[held].min() < 0.0
    stiff = isl.simulate(p, drive, t_end, cylinder="hooke", loads=True).metrics
    assert stiff["stage_model_holds"] == 1.0
    assert min(stiff["stop_force_min_right"], stiff["stop_force_min_left"]) > 0.0
    # without loads there is no verdict and no warning (the filter makes one an error)
    assert np.isnan(isl.simulate(p, drive, t_end).metrics["stage_model_holds"])


@pytest.mark.filterwarnings("ignore::islider_rs.StageModelWarning")
def test_load_metrics_on_request_change_nothing_else_and_match_the_batch():
    off = isl.simulate(isl.Params(), isl.DcMotor(), 1.0).metrics
    on = isl.simulate(isl.Params(), isl.DcMotor(), 1.0, loads=True).metrics
    for k in LOAD_METRICS:
        assert np.isnan(off[k]) and np.isfinite(on[k]), k
    for k, v in off.items():
        if k not in LOAD_METRICS and k.removesuffix("_avg") not in LOAD_METRICS:
            assert np.array_equal(v, on[k], equal_nan=True), k
    m4 = [3.0, 2.0, 2.5, 1.5, 3.5]
    runs = [
        isl.simulate(isl.Params(m4=a), isl.DcMotor(), 1.0, cylinder="hooke", loads=True) for a in m4
    ]
    for threads in (1, 2):
        out = isl.simulate_batch(
            isl.Params(),
            {"m4": m4},
            isl.DcMotor(),
            1.0,
            cylinder="hooke",
            loads=True,
            threads=threads,
        )
        for j, r in enumerate(runs):
            for k, v in r.metrics.items():
                assert np.array_equal(out[k][j], v, equal_nan=True), (threads, j, k)


@pytest.mark.filterwarnings("ignore::islider_rs.StageModelWarning")
def test_loads_chart_shows_the_revolution_and_the_verdict(tmp_path):
    """The chart draws the reported revolution's loads (its bearing-load
    curve is the channels' |F_O| over that revolution) and says whether the
    staged model holds, or that it was not computed."""
    p = isl.Params(m3=2.0)
    drive, t_end = isl.ConstantSpeed(40.0), 4 * np.pi / 40.0 * 1.2
    fail = isl.simulate(p, drive, t_end, loads=True)
    fig = isl.charts.loads_chart.loads_figure(fail)
    titles = [ax.get_title() for ax in fig.axes]
    assert any("FAILS" in t for t in titles)
    idx, _, _ = _last_revolution(fail)
    drawn = fig.axes[0].get_lines()[0].get_ydata()
    np.testing.assert_array_equal(drawn, np.hypot(fail.f_O_x[idx], fail.f_O_y[idx]))
    plain = isl.simulate(p, drive, t_end)
    titles = [ax.get_title() for ax in isl.charts.loads_chart.loads_figure(plain).axes]
    assert any("not computed" in t for t in titles)
    paths = isl.charts.loads(fail, out=tmp_path / "loads")
    assert [Path(q).suffix for q in paths] == [".png", ".svg"]
    assert all(Path(q).stat().st_size > 10_000 for q in paths)


def test_check_loads_utilisation_and_verdict():
    """utilisation = demand / rating (no margin column: the word means one
    thing across the limit checks, and check_motor's is gone), ok iff
    every utilisation ≤ 1: a rating just above the demand passes, just below
    fails; the cylinder's demand is its force either way; the result has
    check_motor's shape (floats for one design, arrays for a batch)."""
    r = isl.simulate(isl.Params(k=600.0), isl.DcMotor(), 1.0, cylinder="hooke", loads=True)
    m = r.metrics
    cyl = max(abs(m["cyl_force_max"]), abs(m["cyl_force_min"]))
    stop = max(m["stop_force_peak_right"], m["stop_force_peak_left"])
    lim = isl.LoadLimits(bearing_O=2000.0, cylinder=cyl * 1.001, stop=stop * 1.25)
    c = isl.check_loads(r, lim)
    assert set(c) == {
        "utilisation_bearing_O",
        "utilisation_cylinder",
        "utilisation_stop",
        "ok",
    }
    assert c["utilisation_bearing_O"] == m["load_peak_O"] / 2000.0
    assert c["utilisation_stop"] == pytest.approx(0.8, rel=1e-15)
    assert c["ok"] is True
    tight = isl.check_loads(r, isl.LoadLimits(cylinder=cyl * 0.999))
    assert tight["utilisation_cylinder"] > 1.0
    assert tight["ok"] is False
    # without loads=True there are no load metrics: no verdict
    off = isl.simulate(isl.Params(), isl.DcMotor(), 1.0)
    assert isl.check_loads(off, isl.LoadLimits(bearing_A=1e6))["ok"] is False
    # a batch: arrays, one per design
    out = isl.simulate_batch(isl.Params(), {"m4": [2.0, 3.0, 4.0]}, isl.DcMotor(), 1.0, loads=True)
    cb = isl.check_loads(out, isl.LoadLimits(bearing_D=float(out["load_peak_D"][1])))
    np.testing.assert_array_equal(
        cb["utilisation_bearing_D"], out["load_peak_D"] / out["load_peak_D"][1]
    )
    assert cb["ok"].tolist() == (out["load_peak_D"] <= out["load_peak_D"][1]).tolist()
    with pytest.raises(isl.DesignError, match="stop"):
        isl.LoadLimits(stop=-1.0)


def test_sweep_has_the_load_columns_on_request():
    """A sweep with loads=True carries the load metrics as columns, so the
    studies can constrain them: heavier rods CD make the stop pull."""
    ds = isl.sweep(
        {"m3": [0.32, 2.0]}, drive=isl.ConstantSpeed(40.0), t_end=0.4, loads=True, progress=False
    )
    assert ds["stage_model_holds"].values.tolist() == [1.0, 0.0]
    assert np.all(np.isfinite(ds["load_peak_O"].values))
    plain = isl.sweep({"m3": [0.32, 2.0]}, drive=isl.ConstantSpeed(40.0), t_end=0.4, progress=False)
    assert np.all(np.isnan(plain["load_peak_O"].values))


# --- the pressure cylinder ----------------------------------------------------------


@pytest.mark.filterwarnings("ignore::islider_rs.StageModelWarning")
@pytest.mark.parametrize("impact", ["plastic", "continuous"])
def test_pressure_cylinder_energy_ledger_closes(impact):
    """V_k = p·A |x − ls| in stages 1 and 2: the motor does the work of
    compressing and extending the cylinder, and the ledger closes as for the
    other cylinders (the run checks it itself, and r.closure is rounding);
    the stored energy is p·A |x − ls| exactly."""
    p = isl.Params(pc=6e5, bore=0.032)
    r = isl.simulate(p, isl.DcMotor(), 1.0, cylinder="pressure", impact=impact)
    ref = isl.simulate(p, isl.DcMotor(), 1.0, cylinder="hooke", impact=impact)
    assert r.closure <= 1e-9 * np.abs(r.energy["w_motor"]).max()
    assert r.closure <= 10 * max(ref.closure, 1e-12 * np.abs(ref.energy["w_motor"]).max())
    pa = 6e5 * np.pi * 0.032**2 / 4
    rp = isl.simulate(p, isl.DcMotor(), 1.0, cylinder="pneumatic", impact=impact)
    assert not np.array_equal(r.xd, rp.xd)  # the force does work: the motion differs
    held = r.stage != 3
    # the axial force is the law: +pA at the right stop, −pA at the left
    np.testing.assert_array_equal(r.f_cyl[r.stage == 1], pa)
    np.testing.assert_array_equal(r.f_cyl[r.stage == 2], -pa)
    assert held.any()


def test_pressure_cylinder_without_pressure_cannot_hold_the_free_slide():
    p = isl.Params(pc=0.0, bore=0.032)
    with pytest.warns(isl.StageModelWarning, match=r"free slide the cylinder would have to take"):
        m = isl.simulate(p, isl.ConstantSpeed(25.0), 0.6, cylinder="pressure", loads=True).metrics
    assert m["cyl_force_free_max"] > 0.0 and m["stage_model_holds"] == 0.0


def test_min_cylinder_force_sits_at_the_flip_of_stage_model_holds():
    """At constant speed the free slide does not depend on p·A, so the
    smallest p·A that holds is the free slide's largest axial force; the
    helper's answer holds, and one rel_tol below it does not."""
    p = isl.Params(bore=0.032)
    drive, t_end = isl.ConstantSpeed(25.0), 0.6
    tol = 1e-9
    f = isl.min_cylinder_force(p, drive, t_end, rel_tol=tol)
    area = np.pi * 0.032**2 / 4

    def run(force):
        return isl.simulate(
            p.replace(pc=force / area), drive, t_end, cylinder="pressure", loads=True
        ).metrics

    at = run(f)
    assert at["stage_model_holds"] == 1.0
    with pytest.warns(isl.StageModelWarning):
        below = run(f * (1 - 2 * tol))
    assert below["stage_model_holds"] == 0.0
    assert f == pytest.approx(at["cyl_force_free_max"], rel=3 * tol)


def test_the_cylinder_force_and_the_pressure_for_a_force_are_the_closed_form():
    """p·A = pc π bore²/4 and pc = F / (π bore²/4), from the core (the
    Python side computes neither)."""
    p = isl.Params(pc=4.5e5, bore=0.04)
    a = np.pi * 0.04**2 / 4
    assert _core.cylinder_force(p.to_dict()) == pytest.approx(4.5e5 * a, rel=1e-15)
    f = np.array([0.0, 1.0, 250.0, 1e4])
    np.testing.assert_allclose(_core.pressure_for_force(p.to_dict(), f), f / a, rtol=1e-15)


@pytest.mark.parametrize(
    ("bore", "rule", "says"),
    [(0.0, "not_positive", r"bore=0 must be > 0.*area"), (-0.01, "negative", r"bore=-0.01")],
)
def test_min_cylinder_force_needs_a_bore_the_core_says_so(bore, rule, says):
    """A pressure for a force needs an area: the core's rule names bore (a
    negative bore is no design at all; 0 is one, without a pressure for a force)."""
    rule = next(code for code, r in isl.RULES.items() if r.name == rule)
    with pytest.raises(isl.DesignError, match=says) as exc:
        isl.min_cylinder_force(isl.Params(bore=bore), isl.ConstantSpeed(25.0), 0.6)
    assert exc.value.param == "bore" and exc.value.rule == rule


def test_stage_model_warning_names_the_cylinders_force_and_the_excess():
    """The warning's p·A is pc π bore²/4 and its excess is
    cyl_force_free_max − p·A (here 1 bar on a 32 mm bore: 80.4 N, too little)."""
    pc, bore = 1e5, 0.032
    pa = pc * np.pi * bore**2 / 4
    with pytest.warns(isl.StageModelWarning) as rec:
        r = isl.simulate(
            isl.Params(pc=pc, bore=bore), isl.ConstantSpeed(25.0), 0.6, cylinder="pressure",
            loads=True,
        )  # fmt: skip
    need = r.metrics["cyl_force_free_max"]
    assert need > pa and r.metrics["stage_model_holds"] == 0.0
    msg = str(rec[0].message)
    assert f"p·A = {pa:.4g} N" in msg and f"{need - pa:.4g} N more" in msg, msg


@pytest.mark.filterwarnings("ignore::islider_rs.StageModelWarning")
@pytest.mark.parametrize("loads", [False, True])
def test_pressure_cylinder_batch_is_simulate_bit_for_bit(loads):
    """The lockstep kernel (loads off: 20 designs, more than half a SIMD
    group) and the scalar path (loads on) give simulate's bits for the
    pressure cylinder, 1 or 2 threads, any batch position."""
    pc = np.linspace(1e5, 8e5, 20)
    runs = [
        isl.simulate(isl.Params(pc=v), isl.DcMotor(), 0.5, cylinder="pressure", loads=loads)
        for v in pc
    ]
    for threads in (1, 2):
        out = isl.simulate_batch(
            isl.Params(), {"pc": pc}, isl.DcMotor(), 0.5, cylinder="pressure", loads=loads,
            threads=threads,
        )  # fmt: skip
        for j, r in enumerate(runs):
            for k, v in r.metrics.items():
                assert np.array_equal(out[k][j], v, equal_nan=True), (threads, j, k)
