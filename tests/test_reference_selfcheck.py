"""Self-checks of the independent reference model (tests/reference_model.py) alone."""

import math

import numpy as np
import pytest
import reference_model as ref

P = ref.PAPER
TH = np.linspace(0.0, 2.0 * np.pi, 37)
MOTOR_OFF = {"kt": 0.0, "bm": 0.0, "vt": 0.0}


def _closed_forms(p, stage, th):
    """docs/model.md §2 formulas, written out independently of the reference."""
    l1, l2, l3, ls, d, e = (p[k] for k in ("l1", "l2", "l3", "ls", "d", "e"))
    L = l2 + l3 + ls
    if stage in (1, 2):
        c = l1 + (d if stage == 1 else e)
        r = np.sqrt(l1**2 + c**2 - 2 * l1 * c * np.cos(th))
        phi = np.arctan2(l1 * np.sin(th) / r, (c - l1 * np.cos(th)) / r)
        x_p = l1 * np.sin(th + phi)
        phi_p = l1 * np.cos(th + phi) / r
        return {
            "x": r - (l2 + l3),
            "x_p": x_p,
            "x_pp": l1 * np.cos(th + phi) * (1 + phi_p),
            "phi": phi,
            "phi_p": phi_p,
            "phi_pp": -x_p * (1 + 2 * phi_p) / r,
            "xd": np.full_like(th, c),
            "xd_p": np.zeros_like(th),
            "xd_pp": np.zeros_like(th),
        }
    phi = np.arcsin(l1 * np.sin(th) / L)
    phi_p = l1 * np.cos(th) / (L * np.cos(phi))
    phi_pp = (L * np.sin(phi) * phi_p**2 - l1 * np.sin(th)) / (L * np.cos(phi))
    return {
        "x": np.full_like(th, ls),
        "x_p": np.zeros_like(th),
        "x_pp": np.zeros_like(th),
        "phi": phi,
        "phi_p": phi_p,
        "phi_pp": phi_pp,
        "xd": l1 * np.cos(th) + L * np.cos(phi),
        "xd_p": -l1 * np.sin(th) - L * np.sin(phi) * phi_p,
        "xd_pp": -l1 * np.cos(th) - L * np.cos(phi) * phi_p**2 - L * np.sin(phi) * phi_pp,
    }


def _mhat_table(p, stage, th, jm):
    """M̂ from docs/model.md §4's table with the closed-form rates."""
    k = _closed_forms(p, stage, th)
    l1, l2, l3 = p["l1"], p["l2"], p["l3"]
    phi, php, x, xp = k["phi"], k["phi_p"], k["x"], k["x_p"]
    a_p = l1 * np.stack([-np.sin(th), np.cos(th)], -1)
    n = np.stack([-np.sin(phi), -np.cos(phi)], -1)
    u = np.stack([np.cos(phi), -np.sin(phi)], -1)
    g_ab = a_p + (l2 / 2) * php[:, None] * n
    g_bc = a_p + (l2 + x / 2)[:, None] * php[:, None] * n + (xp / 2)[:, None] * u
    g_cd = np.stack([k["xd_p"], 0 * th], -1) - (l3 / 2) * php[:, None] * n
    sq = lambda v: np.sum(v * v, -1)  # noqa: E731
    return (
        p["m1"] * l1**2 / 3
        + jm * p["gr"] ** 2
        + p["m2"] * sq(g_ab)
        + p["m2"] * l2**2 / 12 * php**2
        + p["ms"] * sq(g_bc)
        + p["ms"] * x**2 / 12 * php**2
        + p["m3"] * sq(g_cd)
        + p["m3"] * l3**2 / 12 * php**2
        + p["m4"] * k["xd_p"] ** 2
    )


def test_critical_angles_paper():
    deg = np.degrees(ref.critical_angles(P))
    np.testing.assert_allclose(deg, [39.9, 124.5, 235.5, 320.1], atol=0.05)


def test_dwell_at_constant_speed():
    t1, t2, t3, _ = ref.critical_angles(P)
    assert 2 * t1 / 4.0 == pytest.approx(0.347915, abs=1e-6)
    assert (t3 - t2) / 4.0 == pytest.approx(0.483998, abs=1e-6)


def test_cylinder_length_range():
    th = np.linspace(0, 2 * np.pi, 3601)
    x1 = ref.positions(P, 1, th)["x"]
    x2 = ref.positions(P, 2, th)["x"]
    assert x1.min() == pytest.approx(0.055, abs=1e-12)
    assert x2.max() == pytest.approx(0.095, abs=1e-12)
    np.testing.assert_allclose(ref.positions(P, 3, th)["x"], P["ls"], atol=1e-15)


def test_stage_boundaries_are_continuous():
    t1, t2, t3, t4 = ref.critical_angles(P)
    for sa, sb, tb in ((1, 3, t1), (3, 2, t2), (2, 3, t3), (3, 1, t4)):
        pa, pb = ref.positions(P, sa, tb), ref.positions(P, sb, tb)
        for key in ("crank", "ab", "bc", "cd", "slider"):
            np.testing.assert_allclose(pa[key], pb[key], atol=1e-14)


@pytest.mark.parametrize("stage", [1, 2, 3])
def test_kinematics_match_model_closed_forms(stage):
    got = ref.kinematics(P, stage, TH)
    want = _closed_forms(P, stage, TH)
    for key, w in want.items():
        tol = 1e-15 if not key.endswith("_pp") else 1e-12
        np.testing.assert_allclose(got[key], w, rtol=0, atol=tol, err_msg=key)


@pytest.mark.parametrize("stage", [1, 2, 3])
def test_reduced_mass_matches_model_table(stage):
    p = dict(P, m2=0.41, m3=0.27, ms=0.63, gr=2.0)
    np.testing.assert_allclose(
        ref.reduced_mass(p, stage, TH, jm=0.03), _mhat_table(p, stage, TH, 0.03), rtol=1e-13
    )


@pytest.mark.parametrize("stage", [1, 2, 3])
def test_derivatives_against_fine_grid(stage):
    th = np.linspace(0.0, 2.0 * np.pi, 20001)
    h = th[1] - th[0]
    M = ref.reduced_mass(P, stage, th)
    Mp = ref.reduced_mass_prime(P, stage, th)
    np.testing.assert_allclose(np.gradient(M, h)[1:-1], Mp[1:-1], atol=1e-7)
    for cyl in ref.CYLINDERS:
        V = ref.potential(P, stage, th, cyl)
        Vp = ref.potential_prime(P, stage, th, cyl)
        np.testing.assert_allclose(np.gradient(V, h)[1:-1], Vp[1:-1], atol=1e-6)


def test_potential_matches_model_heights():
    for stage in (1, 2, 3):
        k = _closed_forms(P, stage, TH)
        x, s = k["x"], np.sin(k["phi"])
        l1, l2, l3 = P["l1"], P["l2"], P["l3"]
        vg = P["g"] * (
            P["m1"] * l1 / 2 * np.sin(TH)
            + P["m2"] * (l2 / 2 + l3 + x) * s
            + P["ms"] * (l3 + x / 2) * s
            + P["m3"] * (l3 / 2) * s
        )
        ls, kk = P["ls"], P["k"]
        vk_spring = {1: 0.5 * kk * (ls**2 - x**2), 2: 0.5 * kk * (x**2 - ls**2), 3: 0 * x}
        vk_hooke = 0.5 * kk * (x - ls) ** 2 if stage < 3 else 0 * x
        np.testing.assert_allclose(ref.potential(P, stage, TH, "pneumatic"), vg, atol=1e-14)
        np.testing.assert_allclose(
            ref.potential(P, stage, TH, "spring"), vg + vk_spring[stage], atol=1e-14
        )
        np.testing.assert_allclose(ref.potential(P, stage, TH, "hooke"), vg + vk_hooke, atol=1e-14)


@pytest.mark.parametrize("omega", [4.0, 70.0, -10.0, 0.3])
@pytest.mark.parametrize(
    "over", [{}, {"m1": 0.7, "m2": 0.5, "m3": 0.1, "ms": 0.9, "m4": 1.3, "mu": 0.3, "l1": 0.05}]
)
def test_newton_euler_equals_energy_method(omega, over):
    p = dict(P, **over)
    th = np.linspace(0.0, 2.0 * np.pi, 73)
    ne = ref.conventional_torque_newton_euler(p, omega, th)
    en = ref.inverse_dynamics_torque(p, 3, omega, th, "pneumatic", jm=0.0)
    scale = 1.0 + np.max(np.abs(ne))
    np.testing.assert_allclose(ne, en, rtol=0, atol=1e-11 * scale)


def test_plastic_impact_loss_is_carnot_and_nonnegative():
    t1, t2, t3, t4 = ref.critical_angles(P)
    for sa, sb, tb in ((1, 3, t1), (3, 2, t2), (2, 3, t3), (3, 1, t4), (3, 1, t1), (2, 3, t2)):
        ratio = float(ref.plastic_ratio(P, sa, sb, tb))
        ma, mb = ref.reduced_mass(P, sa, tb), ref.reduced_mass(P, sb, tb)
        lost = 0.5 * ma - 0.5 * mb * ratio**2
        assert lost >= 0
        assert lost == pytest.approx(float(ref.carnot_loss(P, sa, sb, tb, 1.0, ratio)), rel=1e-12)


@pytest.mark.parametrize("impact", ["plastic", "continuous"])
@pytest.mark.parametrize("cylinder", ["pneumatic", "spring", "hooke"])
def test_free_coast_ledger(impact, cylinder):
    p = dict(P, mu=0.0)
    r = ref.simulate_dc(p, 0.4, cylinder=cylinder, impact=impact, omega0=30.0, motor=MOTOR_OFF)
    assert r["closure"] < 1e-8
    assert len(r["events"]) >= 4
    E = r["kinetic"] + r["potential"]
    np.testing.assert_allclose(E - E[0], -r["impact_loss"], atol=1e-8)
    if impact == "plastic":
        assert all(ev["energy_lost"] >= 0 for ev in r["events"])
    else:
        for ev in r["events"]:
            assert ev["omega_after"] == ev["omega_before"]


def test_conventional_coast_conserves_energy():
    p = dict(P, mu=0.0)
    r = ref.simulate_dc(p, 0.5, omega0=30.0, motor=MOTOR_OFF, mechanism="conventional")
    E = r["kinetic"] + r["potential"]
    assert np.ptp(E) < 1e-8
    assert r["events"] == []
    assert r["metrics"]["revolutions"] >= 1


def test_backward_and_oscillating_motion():
    r = ref.simulate_dc(P, 1.0, theta0=0.5, omega0=3.0, motor=MOTOR_OFF, cylinder="pneumatic")
    dirs = [ev["direction"] for ev in r["events"]]
    assert 1 in dirs and -1 in dirs
    assert r["closure"] < 1e-8


def test_short_run_has_nan_metrics():
    r = ref.simulate_dc(P, 0.05)
    m = r["metrics"]
    assert m["revolutions"] == 0
    for key in ref._METRIC_KEYS:
        assert math.isnan(m[key]) and math.isnan(m[key + "_avg"])


def test_dc_startup():
    r = ref.simulate_dc(P, 1.0, cylinder="spring")
    np.testing.assert_allclose(r["t"], np.arange(10001) * 1e-4, atol=1e-15)
    assert np.all(np.diff(r["t"]) > 0)
    assert r["closure"] < 1e-6
    m = r["metrics"]
    assert m["revolutions"] >= 5
    # the paper: mean crank speed about 70 rad/s after 0.8 s (Fig. 6)
    assert 60.0 < m["omega_mean"] < 80.0
    assert m["x_min"] >= 0.055 - 1e-12 and m["x_max"] <= 0.095 + 1e-12
    for key in ref._METRIC_KEYS:
        assert np.isfinite(m[key]) and np.isfinite(m[key + "_avg"])
    assert m["period"] == pytest.approx(2 * np.pi / m["omega_mean"])
    assert m["dwell_right"] + m["dwell_left"] < m["period"]
    # stage sequence: forward run, stages cycle 1 -> 3 -> 2 -> 3 -> 1
    seq = [(ev["from_stage"], ev["to_stage"]) for ev in r["events"]]
    cycle = [(1, 3), (3, 2), (2, 3), (3, 1)]
    assert seq == [cycle[i % 4] for i in range(len(seq))]
    # tolerance convergence
    r2 = ref.simulate_dc(P, 1.0, cylinder="spring", rtol=1e-10, atol=1e-10)
    for key in ("period", "omega_mean", "torque_rms", "impact_loss", "accel_peak"):
        assert r2["metrics"][key] == pytest.approx(m[key], rel=1e-7)
