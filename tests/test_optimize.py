"""isl.optimize: the front is non-dominated and feasible (checked by brute
force over every design evaluated), the non-dominated filter agrees with a
brute-force one, and on problems with a closed-form optimum (kinematic dwell
targets, answered by design_stops) the refined design is that optimum to
1e-6."""

import numpy as np
import pytest

import islider_rs as isl
from islider_rs.studies.pareto import non_dominated

OMEGA = 4.0
CONST = dict(drive=isl.ConstantSpeed(omega=OMEGA), t_end=3.15, dt=1e-3)


def _dominated_brute(f: np.ndarray) -> np.ndarray:
    """Row i is dominated by some row j (≤ everywhere, < somewhere)."""
    le = np.all(f[None, :, :] <= f[:, None, :], axis=2)  # [i, j]: f_j <= f_i
    lt = np.any(f[None, :, :] < f[:, None, :], axis=2)
    return np.any(le & lt, axis=1)


def test_non_dominated_agrees_with_brute_force():
    rng = np.random.default_rng(0)
    for k in (2, 3):
        f = np.round(rng.random((300, k)), 1)  # many ties
        mask = non_dominated(f)
        dom = _dominated_brute(f)
        assert not np.any(mask & dom)
        # every non-dominated row is kept, once per distinct value
        want = {tuple(r) for r in f[~dom]}
        assert {tuple(r) for r in f[mask]} == want and mask.sum() == len(want)
    f[5] = np.nan
    assert not non_dominated(f)[5]


def test_front_is_non_dominated_and_meets_the_constraints():
    lim = isl.MotorLimits(torque_peak=1.2)
    opt = isl.optimize(
        objectives={"dwell_right": "max", "torque_rms": "min"},
        bounds={"d": (0.15, 0.17), "e": (0.06, 0.08), "ms": (0.3, 0.7)},
        constraints={"dwell_left": (">=", 0.46), "current_peak": ("<=", 3.5)},
        motor=lim,
        n=128,
        seed=4,
        refine="none",
        progress=False,
        **CONST,
    )
    ev, front = opt.evaluations, opt.front
    assert front.sizes["design"] >= 2
    assert (front["dwell_left"].values >= 0.46).all()
    assert (front["current_peak"].values <= 3.5).all()
    assert (front["status"].values == 0).all()
    assert isl.check_motor({m: front[m].values for m in isl.METRIC_NAMES}, lim)["ok"].all()
    feas = ev["feasible"].values
    f = np.column_stack([-ev["dwell_right"].values, ev["torque_rms"].values])[feas]
    ff = np.column_stack([-front["dwell_right"].values, front["torque_rms"].values])
    # no feasible design dominates a front member ...
    for row in ff:
        assert not np.any(np.all(f <= row, axis=1) & np.any(f < row, axis=1))
    # ... and every feasible design off the front is dominated by one on it
    on = {tuple(r) for r in ff}
    for row in f:
        if tuple(row) not in on:
            assert np.any(np.all(ff <= row, axis=1) & np.any(ff < row, axis=1))
    # the infeasible ones say why
    reasons = set(ev["reason"].values[~feas])
    assert reasons and reasons <= {"dwell_left >= 0.46", "current_peak <= 3.5", "motor torque_peak"}
    assert opt.best["dwell_right"] in front["dwell_right"].values


def test_finds_the_design_stops_answer_for_two_dwell_targets():
    t_right, t_left = 0.30, 0.50  # s at 4 rad/s
    d_star, e_star = isl.design_stops(t_right * OMEGA, t_left * OMEGA)
    opt = isl.optimize(
        objectives={"dwell_right": ("target", t_right), "dwell_left": ("target", t_left)},
        bounds={"d": (0.15, 0.178), "e": (0.06, 0.09)},
        n=64,
        seed=1,
        progress=False,
        **CONST,
    )
    assert opt.best["stage"] == "local"
    for k, (lo, hi) in opt.bounds.items():  # the refinement's points too
        assert (opt.evaluations[k].values >= lo).all() and (opt.evaluations[k].values <= hi).all()
    assert abs(opt.best["d"] / d_star - 1) < 1e-6
    assert abs(opt.best["e"] / e_star - 1) < 1e-6
    assert opt.refine.success


def test_finds_an_active_constraint_in_closed_form():
    # the longest right dwell not above 0.30 s: d from the closed-form inverse
    d_star, _ = isl.design_stops(0.30 * OMEGA, 2.0)
    opt = isl.optimize(
        objectives={"dwell_right": "max"},
        bounds={"d": (0.15, 0.178)},
        constraints={"dwell_right": ("<=", 0.30)},
        n=32,
        seed=2,
        progress=False,
        **CONST,
    )
    assert abs(opt.best["d"] / d_star - 1) < 1e-6
    assert opt.best["dwell_right"] <= 0.30


def test_global_refinement_runs_generations_as_batches():
    opt = isl.optimize(
        objectives={"dwell_right": ("target", 0.30)},
        bounds={"d": (0.15, 0.178)},
        n=16,
        seed=3,
        refine="global",
        maxiter=5,
        popsize=8,
        progress=False,
        **CONST,
    )
    stages = opt.evaluations["stage"].values
    assert (stages == "de").sum() >= 8 * 2  # the first population and its trials
    d_star, _ = isl.design_stops(0.30 * OMEGA, 2.0)
    assert abs(opt.best["d"] / d_star - 1) < 1e-6


def test_seed_gives_the_same_front():
    kw = dict(
        objectives={"dwell_right": "max", "torque_rms": "min"},
        bounds={"d": (0.15, 0.17), "e": (0.06, 0.08)},
        n=32,
        seed=9,
        refine="none",
        progress=False,
        **CONST,
    )
    assert isl.optimize(**kw).front.identical(isl.optimize(**kw).front)


@pytest.mark.parametrize(
    "kw, exc, text",
    [
        ({"objectives": {"dwel_right": "max"}}, isl.UnknownNameError, "dwel_right"),
        ({"objectives": {"dwell_right": "maximise"}}, isl.UnknownNameError, "maximise"),
        ({"bounds": {"d": (0.17, 0.15)}}, ValueError, "bounds['d']"),
        ({"bounds": {"dd": (0.15, 0.17)}}, isl.UnknownNameError, "dd"),
        ({"constraints": {"current_peak": ("<", 1.0)}}, isl.UnknownNameError, "<"),
        ({"motor": {"torque_peak": 1.0}}, TypeError, "MotorLimits"),
        ({"bounds": {"d": (0.19, 0.2)}}, ValueError, "none of the"),
    ],
)
def test_bad_input_names_the_argument(kw, exc, text):
    args = dict(
        objectives={"dwell_right": "max"},
        bounds={"d": (0.15, 0.17)},
        n=4,
        refine="none",
        progress=False,
        **CONST,
    )
    with pytest.raises(exc) as info:
        isl.optimize(**{**args, **kw})
    assert text in str(info.value)
