"""The run's own check (docs/reliability.md, "When a run counts as valid"):
a run whose energy ledger does not close within what RK4 achieves at its
step, or whose crank turned more than 0.5 rad in a step at the speeds it
actually reached, is refused (rule 20 ``ledger_open``, rule 19
``step_too_long``) in ``simulate`` and gets that status in a batch,
whatever its numbers look like; and the designs the step resolves are not
refused.

The ledger is recomputed here from the run's own series (``r.energy``),
independently of the core's check: E − E0 against W_motor − W_damping −
W_friction − ΣΔE_impact at the end of the run, relative to the energy that
flowed, against the documented bound max(1e-8, 0.1 (ω dt)⁴), ω the faster
of the drive's top speed and the fastest speed reached.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from ledger_bound import bound, relative_closure

import islider_rs as isl

P = isl.Params()
SERVO = isl.PmServo(speed_ref=60.0, kp=0.5, ki=5.0, iq_max=20.0)


def rule(name: str) -> int:
    return next(code for code, r in isl.RULES.items() if r.name == name)


# The fuzz campaign's runs that came back as valid with their ledger open
# by 2 % to 94 % (or their crank turning 1 rad a step): each is refused,
# naming dt, the rule and the likely cause.
CAMPAIGN = [
    (isl.Params(mu=100), isl.DcMotor(), "ledger_open", "stiff friction"),
    (P, isl.DcMotor(kt=678000), "ledger_open", "far outside its range"),
    (P, isl.PmServo(speed_ref=9.6, kp=1e12, iq_max=4e7), "step_too_long", "crank reached"),
    (isl.Params(l1=1e12), isl.ConstantSpeed(), "ledger_open", "lengths span"),
    (isl.Params(g=9.81e6), isl.DcMotor(), "ledger_open", "far outside its range"),
]


@pytest.mark.parametrize("p, drive, name, cause", CAMPAIGN)
def test_a_run_whose_ledger_is_open_is_refused_naming_the_cause(p, drive, name, cause):
    with pytest.raises(isl.DesignError) as info:
        isl.simulate(p, drive, 1.0)
    err = info.value
    assert err.rule == rule(name), str(err)
    assert err.param == "dt"
    msg = str(err)
    assert cause in msg and "\n" not in msg and len(msg) <= 300, msg


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("p, drive, name, cause", CAMPAIGN)
def test_a_batch_gives_the_refused_design_its_status(p, drive, name, cause, threads):
    # the campaign's design beside the base design, at two batch positions
    cols = {f: [getattr(P, f), getattr(p, f)] for f in isl.PARAMS if getattr(p, f) != getattr(P, f)}
    if not cols:
        cols = {"k": [P.k, P.k]}
    out = isl.simulate_batch(P, cols, drive, 1.0, invalid="nan", threads=threads)
    want = [rule(name)] * 2 if p == P else [None, rule(name)]
    got = out["status"].tolist()
    assert got[1] == want[1], got
    if p != P:  # the base design beside it is unaffected (at 4 rad/s: no revolution in 1 s)
        assert got[0] in (0, rule("no_revolution"), want[1])
    assert np.isnan(out["dwell_right"][1])


def test_the_refusal_follows_the_step_not_the_design():
    """The stiff-friction design is refused at dt = 1e-4 and accepted once
    the step resolves it: at dt = 2e-6 its ledger, recomputed from the
    series, closes within the bound, and a batch agrees with simulate."""
    p = isl.Params(mu=100)
    with pytest.raises(isl.DesignError, match="ledger"):
        isl.simulate(p, isl.DcMotor(), 0.3, dt=1e-4)
    # accepted (the stiff friction lets the crank turn no revolution in 0.3 s:
    # a warning and status no_revolution, not a refusal)
    with pytest.warns(isl.NoRevolutionWarning):
        r = isl.simulate(p, isl.DcMotor(), 0.3, dt=2e-6)
    assert relative_closure(r) <= bound(r, isl.DcMotor(), p.gr)
    out = isl.simulate_batch(P, {"mu": [100.0]}, isl.DcMotor(), 0.3, dt=2e-6)
    assert out["status"].tolist() == [r.status] == [rule("no_revolution")]
    # with tol the step choice refines past the refused pilot steps
    with pytest.warns(isl.NoRevolutionWarning):
        t = isl.simulate(p, isl.DcMotor(), 0.3, tol=1e-4)
    assert t.metrics["dt"] < 1e-5
    assert relative_closure(t) <= bound(t, isl.DcMotor(), p.gr)


def test_the_realised_speed_bounds_the_step_not_the_drives_assumed_top_speed():
    """The speed loop's step rule assumes at most 2 speed_ref; a loop with
    a huge gain overshoots to ~1e4 rad/s. The rule the run actually met is
    checked: refused at dt = 1e-4 (1 rad a step) with the dt that passes."""
    servo = isl.PmServo(speed_ref=9.6, kp=1e12, iq_max=4e7)
    with pytest.raises(isl.DesignError) as info:
        isl.simulate(P, servo, 1.0, dt=1e-4)
    msg = str(info.value)
    assert "the step rule assumed at most 19.2" in msg, msg
    dt_ok = float(msg.rsplit("use dt <= ", 1)[1].split()[0])
    assert 0.5 / 2e4 < dt_ok < 0.5 / 5e3  # 0.5 rad over the speed reached


CANONICAL = pd.read_csv(Path(__file__).parents[1] / "benches" / "canonical_designs.csv")


@pytest.mark.parametrize(
    "drive, dts",
    [
        (isl.DcMotor(), [1e-3, 5e-3]),
        (isl.ConstantSpeed(), [1e-3, 5e-3]),
        (SERVO, [1e-3, 4e-3]),  # 4.17e-3 is its rule-19 limit
    ],
)
def test_no_design_the_step_resolves_is_refused(drive, dts):
    """The 2,000 canonical designs at steps up to the rule-19 limit (at
    dt = 1e-4 the bound is its floor, 1e4 times their closure: see below),
    both cylinders: none refused by the check (the check is not a new way
    of failing good designs)."""
    cols = {c: CANONICAL[c].to_numpy() for c in CANONICAL.columns}
    for dt in dts:
        for cylinder in ("spring", "pneumatic"):
            out = isl.simulate_batch(P, cols, drive, 1.0, dt=dt, cylinder=cylinder, invalid="nan")
            # (no_revolution: a run, not refused; the slow ones turn none in 1 s)
            ran = (out["status"] == 0) | (out["status"] == rule("no_revolution"))
            bad = np.flatnonzero(~ran)
            assert bad.size == 0, (dt, cylinder, bad[:5], out["status"][bad[:5]])


@pytest.mark.filterwarnings("ignore::islider_rs.NoRevolutionWarning")  # the ledger, 1 s runs
@pytest.mark.parametrize("dt", [1e-4, 1e-3, 3e-3])
def test_canonical_runs_close_far_inside_the_bound(dt):
    """The margin the bound leaves, on a sample of the canonical designs
    recomputed from their series: at least 50x (measured ~130x at worst),
    even taking for ω the speed reached alone (below the drive's top speed)."""
    rows = CANONICAL.sample(12, random_state=3)
    for drive in (isl.DcMotor(), isl.ConstantSpeed(), SERVO):
        for _, row in rows.iterrows():
            p = isl.Params(**{k: float(v) for k, v in row.items()})
            r = isl.simulate(p, drive, 1.0, dt=dt, cylinder="spring")
            assert relative_closure(r) <= bound(r) / 50, (drive, dict(row))
