"""Dynamics (docs/model.md §4–7) against the independent reference
model (tests/reference_model.py: loop-closure positions, complex-step
velocities, SciPy solve_ivp with event functions)."""

import numpy as np
import pytest
import reference_model as ref

import islider_rs as isl


@pytest.mark.parametrize("cylinder", ["pneumatic", "spring", "hooke"])
def test_reduced_mass_and_potential_vs_reference(designs, cylinder):
    for p in designs[:40]:
        t = isl.critical_angles(p)
        th = np.concatenate([np.linspace(-t[0] + 1e-3, t[0] - 1e-3, 9),
                             np.linspace(t[0] + 1e-3, t[1] - 1e-3, 9),
                             np.linspace(t[1] + 1e-3, t[2] - 1e-3, 9)])  # fmt: skip
        ours = isl.reduced_dynamics(p, th, jm=0.0565, cylinder=cylinder)
        stage = isl.kinematics(p, th)["stage"]
        for s in (1, 2, 3):
            m = stage == s
            q = p.to_dict()
            np.testing.assert_allclose(ours["m"][m], ref.reduced_mass(q, s, th[m]), rtol=1e-11)
            np.testing.assert_allclose(ours["m_p"][m], ref.reduced_mass_prime(q, s, th[m]),
                                       rtol=1e-7, atol=1e-10)  # fmt: skip
            np.testing.assert_allclose(ours["v"][m], ref.potential(q, s, th[m], cylinder),
                                       rtol=1e-11, atol=1e-13)  # fmt: skip
            np.testing.assert_allclose(ours["v_p"][m],
                                       ref.potential_prime(q, s, th[m], cylinder),
                                       rtol=1e-10, atol=1e-12)  # fmt: skip


@pytest.mark.parametrize("cylinder", ["spring", "pneumatic"])
@pytest.mark.parametrize("impact", ["plastic", "continuous"])
def test_dc_startup_against_scipy(cylinder, impact):
    """The DC startup metrics agree with solve_ivp (DOP853, rtol 1e-12) to 1e-7."""
    p = isl.Params()
    want = ref.simulate_dc(p.to_dict(), 1.0, cylinder=cylinder, impact=impact)
    got = isl.simulate(p, isl.DcMotor(), 1.0, dt=1e-4, cylinder=cylinder, impact=impact)
    assert len(got.events) == len(want["events"])
    np.testing.assert_allclose(got.events.t, [e["t"] for e in want["events"]], rtol=0,
                               atol=1e-9)  # fmt: skip
    # the step and its error estimate describe the run, not the motion; the
    # load metrics need loads=True (NaN here; tests/test_loads.py checks the loads
    # against the reference's full-coordinate solve)
    loads = {k for k, v in got.metrics.items() if k not in want["metrics"] and np.isnan(v)}
    loads -= {"error_estimate"}
    assert loads and all("load" in isl.METRICS[k].definition for k in loads)
    assert set(got.metrics) - set(want["metrics"]) - loads == {"settled", "dt", "error_estimate"}
    for k, v in got.metrics.items():
        if k in ("settled", "dt", "error_estimate") or k in loads:
            # settled: a judgment of the core (is the run settled by t_end?),
            # not a quantity the reference recomputes; t_speed_2pct, its basis,
            # is compared
            continue
        rel, ab = 1e-7, 1e-9
        if k.startswith("t_") and k.endswith("_peak_run"):
            # first node of the run-level peak: a grid (or event) time; a near
            # tie between two nodes may pick a neighbour, at most one dt away
            ab = 1e-4 * (1 + 1e-9)
        elif k.startswith("regen_energy"):
            # ∫max(0, −τθ̇)dt is summed by trapezoids over the run's nodes
            # (docs/metrics.md): second order, measured 1.0e-4, 2.6e-5,
            # 5.7e-6, 1.3e-6 rel at dt = 2e-4, 1e-4, 5e-5, 2.5e-5 against
            # the reference (converged to 3e-9 rel); the convergence order
            # itself is checked in test_regen_converges_at_second_order
            rel, ab = 5e-5, 1e-9
        assert v == pytest.approx(want["metrics"][k], rel=rel, abs=ab, nan_ok=True), k
    for g, w in zip(got.events, want["events"], strict=True):
        assert g.constraint == w["constraint"]
        assert g.constraint_impulse == pytest.approx(w["constraint_impulse"], rel=1e-7)
        assert g.slider_speed_before == pytest.approx(w["slider_speed_before"], rel=1e-7, abs=1e-9)
        assert g.slider_speed_after == pytest.approx(w["slider_speed_after"], rel=1e-7, abs=1e-9)
    np.testing.assert_allclose(got.omega, want["omega"], rtol=1e-8, atol=1e-7)
    np.testing.assert_allclose(got.current, want["current"], rtol=1e-8, atol=1e-7)


def test_paper_startup_speed():
    """Fig. 6a: the crank reaches about 70 rad/s after 0.8 s; our plastic and
    continuous impact laws bracket it."""
    p = isl.Params()
    means = {}
    for impact in ("plastic", "continuous"):
        r = isl.simulate(p, isl.DcMotor(), 1.4, cylinder="pneumatic", impact=impact)
        means[impact] = r.omega[r.t >= 0.8].mean()
    assert 60 < means["plastic"] < 70 < means["continuous"] < 80


@pytest.mark.filterwarnings("ignore::islider_rs.NoRevolutionWarning")  # series checks
def test_conventional_torque_newton_euler():
    for p in [isl.Params(), isl.Params(l1=0.06, m4=2.0, mu=0.2)]:
        for omega in (4.0, 70.0, -10.0):
            r = isl.simulate(p, isl.ConstantSpeed(omega), 0.5, dt=1e-3, mechanism="conventional")
            want = ref.conventional_torque_newton_euler(p.to_dict(), omega, r.theta)
            np.testing.assert_allclose(r.torque, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())
            assert (r.stage == 3).all() and len(r.events) == 0


@pytest.mark.parametrize("cylinder", ["pneumatic", "spring", "hooke"])
@pytest.mark.parametrize("impact", ["plastic", "continuous"])
def test_energy_ledger_closes(cylinder, impact):
    r = isl.simulate(isl.Params(), isl.DcMotor(), 1.0, cylinder=cylinder, impact=impact)
    flow = r.energy["w_motor"][-1]
    assert flow > 1000.0
    assert r.closure < 1e-8 * flow
    e = r.energy
    total = e["kinetic"] + e["potential"]
    bal = e["w_motor"] - e["w_damping"] - e["w_friction"] - e["impact_loss"]
    assert np.abs(total - total[0] - bal).max() == pytest.approx(r.closure, rel=1e-12, abs=0)
    if impact == "plastic":
        assert (r.events.energy_lost >= 0).all()
        # a lossy ledger: the impacts take a large share of the motor's work
        assert e["impact_loss"][-1] > 0.1 * flow


@pytest.mark.filterwarnings("ignore::islider_rs.NoRevolutionWarning")  # series checks
@pytest.mark.parametrize("cylinder", ["pneumatic", "spring"])
def test_free_coast_energy(cylinder):
    p = isl.Params(mu=0.0)
    drive = isl.PmServo(iq=0.0, bm=0.0)
    r = isl.simulate(p, drive, 0.5, dt=5e-5, cylinder=cylinder, omega0=30.0, impact="plastic")
    e = r.energy["kinetic"] + r.energy["potential"]
    lost = r.energy["impact_loss"]
    assert len(r.events) > 4
    assert np.abs(e - e[0] + lost).max() < 1e-9 * e[0]
    # between events E is constant: where no loss accrues, E does not change
    seg = np.concatenate([[0], np.flatnonzero(np.diff(lost) != 0) + 1, [len(e)]])
    for a, b in zip(seg[:-1], seg[1:], strict=True):
        if b - a > 1:
            assert np.ptp(e[a:b]) < 1e-9 * e[0]


def test_continuous_law_energy_change_per_event():
    p = isl.Params(mu=0.0)
    r = isl.simulate(p, isl.PmServo(iq=0.0, bm=0.0), 0.5, omega0=30.0, impact="continuous",
                     cylinder="spring")  # fmt: skip
    ev = r.events
    assert len(ev) > 4
    for i in range(len(ev)):
        th = np.array([ev.theta[i]])
        ma = isl.reduced_dynamics(p, th, stage=int(ev.from_stage[i]))["m"][0]
        mb = isl.reduced_dynamics(p, th, stage=int(ev.to_stage[i]))["m"][0]
        assert ev.omega_after[i] == ev.omega_before[i]
        change = 0.5 * (mb - ma) * ev.omega_before[i] ** 2
        assert -ev.energy_lost[i] == pytest.approx(change, rel=1e-12, abs=1e-15)
    # it creates energy each time the slider leaves a stop
    leave = np.isin(ev.from_stage, (1, 2))
    assert (ev.energy_lost[leave] < 0).all()


def test_plastic_law_matches_reference_ratio():
    p = isl.Params()
    r = isl.simulate(p, isl.DcMotor(), 0.4, cylinder="spring")
    for e in r.events:
        want = ref.plastic_ratio(p.to_dict(), e.from_stage, e.to_stage, e.theta, jm=0.0565)
        assert e.omega_after / e.omega_before == pytest.approx(want, rel=1e-12)
        assert e.energy_lost >= 0


def test_constant_speed_torque_and_impulse():
    p = isl.Params()
    om = 4.0
    r = isl.simulate(p, isl.ConstantSpeed(om), 4 * np.pi / om + 0.1, dt=1e-3, cylinder="spring")
    want = np.empty_like(r.torque)
    for s in (1, 2, 3):
        m = r.stage == s
        want[m] = ref.inverse_dynamics_torque(p.to_dict(), s, om, r.theta[m], "spring", jm=0.0)
    np.testing.assert_allclose(r.torque, want, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(r.current, (r.torque + 0.226 * om) / 0.678, rtol=1e-14)
    # event times are exact: (θb − θ0)/ω
    t = isl.critical_angles(p)
    np.testing.assert_allclose(r.events.t[:4], t / om, rtol=0, atol=1e-12)
    assert (r.events.energy_lost >= 0).all() and (r.events.omega_after == om).all()
    assert r.closure < 1e-9 * max(1.0, abs(r.energy["w_motor"][-1]))
    assert r.metrics["omega_fluctuation"] == 0.0
    assert r.metrics["omega_mean"] == pytest.approx(om, rel=1e-12)


def test_pm_speed_loop_settles():
    r = isl.simulate(isl.Params(), isl.PmServo(speed_ref=20.0, kp=5.0, ki=50.0, iq_max=30.0),
                     3.0, cylinder="pneumatic")  # fmt: skip
    assert r.metrics["omega_mean"] == pytest.approx(20.0, rel=0.02)
    assert np.abs(r.current).max() <= 30.0 + 1e-12
    assert r.closure < 1e-8 * r.energy["w_motor"][-1]


def test_regen_converges_at_second_order():
    """regen_energy (trapezoids over the nodes) against the SciPy reference:
    the error falls 4x per halving of dt (order 2, measured 2.0-2.2)."""
    p = isl.Params()
    want = ref.simulate_dc(p.to_dict(), 1.0, cylinder="spring", impact="continuous")
    w = want["metrics"]["regen_energy"]
    errs = []
    for dt in (2e-4, 1e-4, 5e-5):
        r = isl.simulate(p, isl.DcMotor(), 1.0, dt=dt, cylinder="spring", impact="continuous")
        errs.append(abs(r.metrics["regen_energy"] - w))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert (orders > 1.8).all() and (orders < 2.5).all(), orders
