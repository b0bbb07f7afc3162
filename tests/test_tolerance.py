"""isl.tolerance: the summary equals a plain numpy Monte Carlo through
simulate_batch with the same seed, the yield is counted right on cases
with known answers, infeasible draws count under their rule, and the
variance shares find the one parameter a metric depends on."""

import math

import numpy as np
import pytest

import islider_rs as isl

OMEGA = 4.0
CONST = dict(drive=isl.ConstantSpeed(omega=OMEGA), t_end=3.15, dt=1e-3)  # one complete revolution
DC = dict(drive=isl.DcMotor(), t_end=4.0, dt=2e-4, cylinder="spring", until="settled")


def _stop_for_dwell(dwell_angle_right: float, p: isl.Params) -> float:
    """d giving a right dwell angle 2θ1: MODEL.md's closed form
    c = l1 cos θ1 + sqrt(L² − l1² sin² θ1), d = c − l1 (plain numpy)."""
    big_l = p.l2 + p.l3 + p.ls
    t1 = dwell_angle_right / 2
    c = p.l1 * math.cos(t1) + math.sqrt(big_l**2 - (p.l1 * math.sin(t1)) ** 2)
    return c - p.l1


def test_summary_equals_a_plain_numpy_monte_carlo():
    p = isl.Params()
    res = isl.tolerance(
        p, {"d": 0.1e-3, "k": "5%"}, n=48, dist="normal", seed=7, progress=False, **DC
    )
    rng = np.random.default_rng(7)
    d = rng.normal(0.16, 0.1e-3 / 3, 48)
    k = rng.normal(100.0, 5.0 / 3, 48)
    m = isl.simulate_batch(p, {"d": d, "k": k}, invalid="nan", **DC)
    assert np.array_equal(res.samples["d"].values, d)
    assert np.array_equal(res.samples["k"].values, k)
    ok = m["status"] == 0
    assert ok.all()
    for name in ("dwell_right", "current_rms", "hit_speed_right", "omega_mean"):
        v = m[name][ok]
        row = res.summary.loc[name]
        assert row["n"] == v.size
        assert row["mean"] == np.mean(v) and row["std"] == np.std(v, ddof=1)
        assert [row["p1"], row["p50"], row["p99"]] == list(np.percentile(v, [1, 50, 99]))
        assert np.array_equal(res.samples[name].values, m[name])
    assert set(res.summary.columns) >= {"mean", "std", "p1", "p50", "p99"}


def test_yield_of_a_constructed_case():
    # constant speed: dwell_right = 2θ1(d)/ω exactly, decreasing in d; the
    # spec on it is an interval of d, computed here in closed form
    p = isl.Params()
    lo_t, hi_t = 0.340, 0.355  # s
    d_hi = _stop_for_dwell(lo_t * OMEGA, p)
    d_lo = _stop_for_dwell(hi_t * OMEGA, p)
    res = isl.tolerance(
        p,
        {"d": 1.0e-3},
        n=400,
        dist="uniform",
        seed=3,
        spec={"dwell_right": (lo_t, hi_t)},
        progress=False,
        **CONST,
    )
    d = np.random.default_rng(3).uniform(0.16 - 1e-3, 0.16 + 1e-3, 400)
    assert np.min(np.abs(np.r_[d - d_lo, d - d_hi])) > 1e-9  # no draw on a limit
    inside = (d > d_lo) & (d < d_hi)
    assert 0 < inside.sum() < 400
    assert res.yield_fraction == inside.sum() / 400
    assert np.array_equal(res.samples["in_spec"].values, inside)
    below = int(np.count_nonzero(d > d_hi))  # large d: short dwell
    above = int(np.count_nonzero(d < d_lo))
    assert res.failures == {"dwell_right below": below, "dwell_right above": above}


def test_infeasible_draws_count_with_their_rule():
    # e within 1 mm of d: draws with e >= d break stops_not_ordered
    p = isl.Params(e=0.1595)
    res = isl.tolerance(
        p,
        {"e": 1.0e-3},
        n=300,
        dist="uniform",
        seed=11,
        spec={"dwell_left": (0.0, None)},
        progress=False,
        **CONST,
    )
    e = np.random.default_rng(11).uniform(0.1595 - 1e-3, 0.1595 + 1e-3, 300)
    bad = e >= 0.16
    assert 0 < bad.sum() < 300
    code = next(c for c, r in isl.RULES.items() if r.name == "stops_not_ordered")
    assert np.array_equal(res.samples["status"].values == code, bad)
    assert res.failures == {"stops_not_ordered": int(bad.sum())}
    assert res.yield_fraction == 1 - bad.sum() / 300
    # the summary is over the feasible draws only
    assert res.summary.loc["dwell_left", "n"] == 300 - bad.sum()


def test_seed_gives_the_same_bits_and_sobol_fills_the_interval():
    p = isl.Params()
    a = isl.tolerance(p, {"d": 1e-3, "e": "1%"}, n=64, seed=5, progress=False, **CONST)
    b = isl.tolerance(p, {"d": 1e-3, "e": "1%"}, n=64, seed=5, progress=False, **CONST)
    assert a.samples.identical(b.samples)
    s = isl.tolerance(
        p, {"d": 1e-3}, n=64, dist="uniform", method="sobol", seed=5, progress=False, **CONST
    )
    d = np.sort(s.samples["d"].values)
    # a scrambled Sobol sample of 2^6 points: one in each 1/64 of the interval
    cells = np.floor((d - (0.16 - 1e-3)) / 2e-3 * 64).astype(int)
    assert np.array_equal(cells, np.arange(64))


def test_variance_shares_find_the_parameter_a_metric_depends_on():
    # at constant speed dwell_right depends on d only, dwell_left on e only
    res = isl.tolerance(
        isl.Params(), {"d": 1e-3, "e": 1e-3}, n=200, seed=2, progress=False, **CONST
    )
    vs = res.variance_share
    assert vs.loc["dwell_right", "d"] > 0.999 and vs.loc["dwell_right", "e"] < 1e-3
    assert vs.loc["dwell_left", "e"] > 0.999 and vs.loc["dwell_left", "d"] < 1e-3
    assert vs.loc["dwell_right", "r2"] > 0.999


def test_store_resumes_and_refuses_another_study(tmp_path):
    import xarray as xr

    store = tmp_path / "tol.zarr"
    kw = dict(n=40, seed=1, progress=False, chunk_size=16, **CONST)
    a = isl.tolerance(isl.Params(), {"d": 1e-3}, store=store, **kw)
    on_disk = xr.open_zarr(store)
    assert np.array_equal(on_disk["dwell_right"].values, a.samples["dwell_right"].values)
    assert on_disk["done"].values.all()
    b = isl.tolerance(isl.Params(), {"d": 1e-3}, store=store, **kw)  # read back, not rerun
    assert a.samples.identical(b.samples)
    with pytest.raises(ValueError, match="different"):
        isl.tolerance(isl.Params(), {"d": 1e-3}, store=store, **{**kw, "seed": 2})


@pytest.mark.parametrize(
    "kw, exc, text",
    [
        ({"tolerances": {"dd": 1e-3}}, isl.UnknownNameError, "dd"),
        ({"tolerances": {"k": "5 kg"}}, ValueError, "tolerances['k']"),
        ({"tolerances": {"k": -1.0}}, ValueError, "tolerances['k']"),
        ({"tolerances": {}}, ValueError, "at least one"),
        ({"spec": {"dwell_right": (0.3, 0.2)}}, ValueError, "spec['dwell_right']"),
        ({"spec": {"dwel_right": (0.2, 0.3)}}, isl.UnknownNameError, "dwel_right"),
        ({"dist": "gauss"}, isl.UnknownNameError, "gauss"),
        ({"n": 0}, ValueError, "n=0"),
        ({"p": isl.Params(d=0.3)}, isl.DesignError, "d=0.3"),
    ],
)
def test_bad_input_names_the_argument(kw, exc, text):
    args = {"p": isl.Params(), "tolerances": {"d": 1e-3}, "n": 4, "progress": False, **CONST}
    with pytest.raises(exc) as info:
        isl.tolerance(**{**args, **kw})
    assert text in str(info.value)


def test_variance_shares_add_up_to_r2_only_with_the_cross_terms():
    """docs/exploration.md: r2 = Σ shares + Σ_{j≠k} b_j b_k cov(x_j, x_k)/var(y);
    for independent draws the sample covariances are not 0, so Σ shares is
    r2 on average, not exactly (issue 29: documented as adding to r2)."""
    from islider_rs.studies.tolerance import variance_shares

    rng = np.random.default_rng(7)
    n = 40
    cols = {"d": rng.normal(size=n), "e": rng.normal(size=n)}
    y = 2.0 * cols["d"] + 1.5 * cols["e"] + 0.3 * rng.normal(size=n)
    metrics = {m: y for m in isl.METRICS}
    vs = variance_shares(cols, metrics, np.ones(n, dtype=bool)).loc["dwell_right"]
    x = np.column_stack([cols["d"], cols["e"]])
    xc, yc = x - x.mean(0), y - y.mean()
    b = np.linalg.lstsq(xc, yc, rcond=None)[0]
    cross = 2 * b[0] * b[1] * (xc[:, 0] @ xc[:, 1]) / (yc @ yc)
    assert vs["d"] + vs["e"] + cross == pytest.approx(vs["r2"], rel=1e-12)
    assert abs(vs["d"] + vs["e"] - vs["r2"]) > 1e-3  # not equal without the cross term
