"""Stop impacts (docs/model.md §6, §7): the per-event constraint impulses and
slider speeds against an independent full-coordinate impact solve
(tests/reference_model.py, ``impact_full_coordinates``), and the per-stop
metrics against the events they summarise."""

import math

import numpy as np
import pytest
import reference_model as ref

import islider_rs as isl

DESIGNS = {
    "paper": isl.Params(),
    "short_crank": isl.Params(l1=0.05, d=0.15, e=0.09, m4=2.0, ms=0.8, k=250.0, mu=0.15),
    "geared": isl.Params(
        l1=0.08, l2=0.04, l3=0.06, ls=0.09, d=0.17, e=0.06, m1=0.9, m4=3.5, gr=2.0
    ),
}
STOP_KEYS = ("hit_loss_right", "hit_loss_left", "leave_loss_right", "leave_loss_left")
NAME = {1: "right_stop", 2: "left_stop", 3: "cylinder_free_length"}


def _close(a, b, rel, scale):
    """|a − b| within rel of max(|b|, scale) (scale: the size of the quantity)."""
    return abs(a - b) <= rel * max(abs(b), scale)


def _xd_p(p, stage, theta):
    """x_D' of a given stage at θ: isl.kinematics if it picks that stage there
    (at a critical angle it picks the held one), else the reference's."""
    k = isl.kinematics(p, np.array([theta]))
    if int(k["stage"][0]) == stage:
        return float(k["xd_p"][0])
    return float(ref.kinematics(p.to_dict(), stage, np.array([theta]))["xd_p"][0])


def _check_events(p, r, jm, hold_crank, plastic=True, drive=False):
    """Every event of r against the full-coordinate impact; returns the worst
    relative differences (impulse, omega_after, slider speeds; with drive the
    constant-speed drive's impulse; with plastic the energy lost)."""
    q = p.to_dict()
    ev = r.events
    assert len(ev) >= 4
    worst = dict.fromkeys(("impulse", "omega_after", "speed", "drive", "loss"), 0.0)
    for e in ev:
        th = float(np.mod(e.theta, 2 * np.pi))
        f = ref.impact_full_coordinates(q, e.from_stage, e.to_stage, th, e.omega_before, jm=jm,
                                        hold_crank=hold_crank)  # fmt: skip
        assert e.constraint == f["constraint"] == NAME[e.to_stage]
        scale_v = abs(f["slider_speed_before"]) + abs(f["slider_speed_after"])
        d = {
            "impulse": abs(e.constraint_impulse - f["impulse_abs"]) / f["impulse_abs"],
            "omega_after": abs(e.omega_after - f["omega_after"]) / abs(f["omega_after"]),
            "speed": max(abs(e.slider_speed_before - f["slider_speed_before"]),
                         abs(e.slider_speed_after - f["slider_speed_after"])) / scale_v,
        }  # fmt: skip
        if drive:
            d["drive"] = abs(e.impulse - f["drive_impulse"]) / abs(f["drive_impulse"])
        if plastic:
            d["loss"] = abs(e.energy_lost - f["energy_lost"]) / f["energy_lost"]
        for k, v in d.items():
            worst[k] = max(worst[k], v)
        # the core's speeds are the kinematic maps times θ̇ on each side
        xa, xb = _xd_p(p, e.from_stage, e.theta), _xd_p(p, e.to_stage, e.theta)
        assert e.slider_speed_before == pytest.approx(xa * e.omega_before, rel=1e-12, abs=1e-15)
        assert e.slider_speed_after == pytest.approx(xb * e.omega_after, rel=1e-12, abs=1e-15)
        if e.from_stage in (1, 2):
            assert e.slider_speed_before == 0.0  # the slider was held
        if e.to_stage in (1, 2):
            assert e.slider_speed_after == 0.0  # and now is
    for k, v in worst.items():
        assert v < 1e-9, (k, v)
    return worst


# ---------------------------------------------------------------------------
# the reference's full-coordinate impact, on its own
# ---------------------------------------------------------------------------


def test_full_coordinates_reduce_to_the_plastic_map():
    """v⁻ from the constraint rows is the complex-step velocity map, and the
    full solve's θ̇⁺ and loss are the reduced plastic map's (model.md §6)."""
    for p in DESIGNS.values():
        q = p.to_dict()
        t = ref.critical_angles(q)
        for sa, sb, tb in ((1, 3, t[0]), (3, 2, t[1]), (2, 3, t[2]), (3, 1, t[3]),
                           (3, 1, t[0]), (2, 3, t[1])):  # fmt: skip
            v = ref.full_velocity(q, sa, tb, 1.0)
            m = ref.velocity_maps(q, sa, tb)
            for b in ref.BODIES:
                np.testing.assert_allclose(v[ref._IX[b] : ref._IX[b] + 2], m[b], atol=1e-14)
            assert v[ref._IX["ab"] + 2] == pytest.approx(-m["omega_rod"], abs=1e-14)
            assert v[ref._I_LEN] == pytest.approx(m["x_p"], abs=1e-14)
            f = ref.impact_full_coordinates(q, sa, sb, tb, 10.0)
            ratio = float(ref.plastic_ratio(q, sa, sb, tb))
            assert f["omega_after"] == pytest.approx(10.0 * ratio, rel=1e-13)
            carnot = float(ref.carnot_loss(q, sa, sb, tb, 10.0, f["omega_after"]))
            assert f["energy_lost"] == pytest.approx(carnot, rel=1e-11)
            assert f["kinetic_lost"] == pytest.approx(f["energy_lost"], rel=1e-11)


# ---------------------------------------------------------------------------
# (a) event impulses and slider speeds
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("design", list(DESIGNS))
@pytest.mark.parametrize("cylinder", ["spring", "pneumatic"])
def test_dc_plastic_events_against_full_coordinates(design, cylinder):
    p = DESIGNS[design]
    r = isl.simulate(p, isl.DcMotor(), 0.6, cylinder=cylinder, impact="plastic")
    _check_events(p, r, jm=0.0565, hold_crank=False)


def test_dc_continuous_events_against_full_coordinates():
    """The continuous law keeps θ̇: the impact with the crank rate held (the
    impulse that would take is not the DC motor's; events.impulse is 0)."""
    p = DESIGNS["paper"]
    r = isl.simulate(p, isl.DcMotor(), 0.6, cylinder="spring", impact="continuous")
    _check_events(p, r, jm=0.0565, hold_crank=True, plastic=False)
    assert (r.events.impulse == 0).all()


@pytest.mark.filterwarnings("ignore::islider_rs.NoRevolutionWarning")  # the events, not metrics
@pytest.mark.parametrize("design", ["paper", "geared"])
@pytest.mark.parametrize("omega", [4.0, -3.0])
def test_constant_speed_events_against_full_coordinates(design, omega):
    """θ̇ held: the crank rate is one more constraint, its λ the drive's impulse."""
    p = DESIGNS[design]
    r = isl.simulate(p, isl.ConstantSpeed(omega=omega), 2 * np.pi / abs(omega) + 0.2, dt=1e-3,
                     cylinder="spring")  # fmt: skip
    assert (r.events.omega_after == omega).all()
    _check_events(p, r, jm=0.0, hold_crank=True, drive=True)


# ---------------------------------------------------------------------------
# (b) the per-stop losses split impact_loss; (c) the ledger still closes
# ---------------------------------------------------------------------------


def _check_split(m, size):
    for suffix in ("", "_avg"):
        parts = [m[k + suffix] for k in STOP_KEYS]
        scale = max(abs(m["impact_loss" + suffix]), sum(abs(x) for x in parts), size)
        assert abs(sum(parts) - m["impact_loss" + suffix]) <= 1e-12 * scale


RUNS = [
    ("paper", "spring", "plastic"),
    ("paper", "pneumatic", "continuous"),
    ("short_crank", "hooke", "plastic"),
    ("geared", "pneumatic", "plastic"),
]


@pytest.mark.parametrize(("design", "cylinder", "impact"), RUNS)
def test_stop_losses_sum_to_impact_loss_and_ledger_closes(design, cylinder, impact):
    p = DESIGNS[design]
    r = isl.simulate(p, isl.DcMotor(), 1.0, cylinder=cylinder, impact=impact)
    m = r.metrics
    assert m["revolutions"] >= 3
    _check_split(m, 0.0)
    if impact == "plastic":
        for k in STOP_KEYS:
            assert m[k] > 0
    flow = r.energy["w_motor"][-1]
    assert flow > 100.0
    assert r.closure < 1e-8 * flow


def test_stop_losses_sum_in_batch():
    p = DESIGNS["paper"]
    designs = {"m4": [2.0, 3.0, 4.0], "k": [50.0, 100.0, 250.0], "ms": [0.3, 0.5, 0.8]}
    for impact in ("plastic", "continuous"):
        out = isl.simulate_batch(p, designs, isl.DcMotor(), 0.8, cylinder="spring",
                                 impact=impact, threads=2)  # fmt: skip
        assert (out["status"] == 0).all()
        for i in range(3):
            row = {k: float(np.asarray(v)[i]) for k, v in out.items() if np.ndim(v) == 1}
            assert row["revolutions"] >= 2
            _check_split(row, 0.0)
        # a batch row is the single run's metrics
        one = isl.simulate(p.replace(m4=4.0, k=250.0, ms=0.8), isl.DcMotor(), 0.8,
                           cylinder="spring", impact=impact)  # fmt: skip
        for k in (*STOP_KEYS, "hit_speed_right", "hit_impulse_left", "impact_loss"):
            assert out[k][2] == one.metrics[k], k


# ---------------------------------------------------------------------------
# (d) the per-stop metrics are what they say, read off the events
# ---------------------------------------------------------------------------


def _last_revolution(ev):
    """(t_a, t_b) of the last complete revolution: consecutive forward entries
    into stage 1 (θ4 crossings) 2π apart in the unwrapped angle."""
    fwd = (ev.from_stage == 3) & (ev.to_stage == 1) & (ev.omega_before > 0)
    starts = list(np.flatnonzero(fwd))
    pairs = [(a, b) for a, b in zip(starts[:-1], starts[1:], strict=True)
             if abs(ev.theta[b] - ev.theta[a] - 2 * np.pi) < 1e-9]  # fmt: skip
    a, b = pairs[-1]
    return ev.t[a], ev.t[b], len(pairs)


@pytest.mark.parametrize(("design", "cylinder", "impact"), RUNS)
def test_stop_metrics_from_events(design, cylinder, impact):
    p = DESIGNS[design]
    r = isl.simulate(p, isl.DcMotor(), 1.0, cylinder=cylinder, impact=impact)
    ev, m = r.events, r.metrics
    ta, tb, n = _last_revolution(ev)
    assert m["revolutions"] == n
    assert m["period"] == pytest.approx(tb - ta, rel=1e-12)
    inside = (ev.t >= ta) & (ev.t < tb)
    assert ev.revolution_start[inside].sum() == 1 and ev.revolution_start[inside][0]
    for side, stage in (("right", 1), ("left", 2)):
        hit = inside & (ev.to_stage == stage)
        leave = inside & (ev.from_stage == stage) & (ev.to_stage == 3)
        assert hit.any() and leave.any()
        assert (ev.constraint[hit] == NAME[stage]).all()
        assert m["hit_speed_" + side] == pytest.approx(
            np.abs(ev.slider_speed_before[hit]).max(), rel=1e-14
        )
        assert m["hit_impulse_" + side] == pytest.approx(
            ev.constraint_impulse[hit].max(), rel=1e-14
        )
        assert m["hit_loss_" + side] == pytest.approx(ev.energy_lost[hit].sum(), rel=1e-12)
        assert m["leave_loss_" + side] == pytest.approx(ev.energy_lost[leave].sum(), rel=1e-12)
    assert m["impact_loss"] == pytest.approx(ev.energy_lost[inside].sum(), rel=1e-12)
    # the right stop is met by a slider moving right, the left one moving left
    assert (ev.slider_speed_before[inside & (ev.to_stage == 1)] > 0).all()
    assert (ev.slider_speed_before[inside & (ev.to_stage == 2)] < 0).all()
    assert math.isfinite(m["hit_speed_right_avg"]) and math.isfinite(m["hit_speed_left_avg"])
