"""The slider's jerk channel xd_dddot (docs/model.md §7): at constant speed
it is x_D''' ω³; under the motor drives it is the time derivative of the
xd_ddot series (central differences away from stage changes); a batch
record gives the same values as simulate."""

import numpy as np
import pytest

import islider_rs as isl

# the jerk of short start-up runs (no complete revolution: its warning is not the point)
pytestmark = pytest.mark.filterwarnings("ignore::islider_rs.NoRevolutionWarning")


@pytest.mark.parametrize("mechanism", ["intermittent", "conventional"])
def test_constant_speed_jerk_is_xd_ppp_omega_cubed(designs, mechanism):
    omega = 12.5
    for p in [isl.Params(), *designs[:20]]:
        if mechanism == "conventional" and p.l1 >= p.l2 + p.l3 + p.ls:
            continue
        r = isl.simulate(p, isl.ConstantSpeed(omega), 0.6, dt=1e-3, mechanism=mechanism)
        assert (r.alpha == 0).all()
        k = isl.kinematics(p, r.theta, mechanism=mechanism)
        same = k["stage"] == r.stage  # (a node exactly on θb may be either stage)
        want = k["xd_ppp"] * omega**3
        scale = np.abs(want).max()
        np.testing.assert_allclose(r.xd_dddot[same], want[same], rtol=1e-12, atol=1e-12 * scale)
        assert (r.xd_dddot[r.stage != 3] == 0).all()


def _away_from_changes(r, dt, n=3):
    """Interior nodes whose neighbours share their stage, n steps from any event."""
    t, st = r.t, r.stage
    ok = (st[2:] == st[1:-1]) & (st[:-2] == st[1:-1])
    for te in r.events.to_dict()["t"]:
        ok &= np.abs(t[1:-1] - te) > n * dt
    return ok


@pytest.mark.parametrize("drive", [isl.DcMotor(), isl.PmServo(iq=30.0)], ids=["dc", "pm_iq"])
def test_jerk_is_the_time_derivative_of_the_acceleration(drive):
    # The central difference (a(t+dt) − a(t−dt)) / 2dt of the series differs
    # from the derivative by dt²/6 · d³a/dt³ (+ the RK4 error of the series,
    # O(dt⁴), and the θ⃛ difference's ~1e-12): bound d³a/dt³ = d²j/dt² by
    # the second difference of the jerk itself, with a factor 2 of margin.
    dt = 1e-5
    r = isl.simulate(isl.Params(), drive, 0.25, dt=dt)
    assert len(r.events) >= 4  # the run crosses stage changes
    a, j = r.xd_ddot, r.xd_dddot
    fd = (a[2:] - a[:-2]) / (2 * dt)
    ok = _away_from_changes(r, dt)
    assert ok.sum() > 0.9 * len(ok)
    jpp = np.zeros_like(fd)
    jpp[1:-1] = (j[3:-1] - 2 * j[2:-2] + j[1:-3]) / dt**2
    ok[[0, -1]] = False
    ok[1:-1] &= ok[:-2] & ok[2:]
    bound = 2 * dt**2 / 6 * np.abs(jpp[ok]).max() + 1e-9 * np.abs(j).max()
    err = np.abs(j[1:-1] - fd)[ok]
    assert err.max() <= bound, (err.max(), bound)
    # and the check is not empty: the jerk is large where it is checked
    assert np.abs(j[1:-1][ok]).max() > 1e3
    # the slider is held at the stops: no jerk there
    assert (j[r.stage != 3] == 0).all()


def test_jerk_converges_with_dt():
    # halving dt quarters the difference to the central difference
    errs = []
    for dt in (2e-5, 1e-5):
        r = isl.simulate(isl.Params(), isl.DcMotor(), 0.2, dt=dt)
        fd = (r.xd_ddot[2:] - r.xd_ddot[:-2]) / (2 * dt)
        ok = _away_from_changes(r, dt)
        errs.append(np.abs(r.xd_dddot[1:-1] - fd)[ok].max())
    assert 3.0 < errs[0] / errs[1] < 5.0, errs
