"""The loads of simulate() against an independent full-coordinate solve.

tests/reference_model.py's ``loads_full_coordinates`` builds the 17 body
coordinates, their 16 constraint rows and the equations of motion, takes the
accelerations from its own loop closure (complex step, Richardson), and
solves for the constraint multipliers and the crank torque; it never sees the
core's closed form (docs/model.md §10). Every load channel agrees to 1e-9 of
the largest force at the sample, in every stage, for every drive, cylinder
model and impact law; the torque the multipliers need is the drive's.
"""

import numpy as np
import pytest
import reference_model as ref

import islider_rs as isl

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
    ("constant speed", isl.ConstantSpeed(25.0), "hooke", "plastic", {"k": 300.0}),
    ("pm pi", isl.PmServo(speed_ref=40.0, kp=2.0, ki=20.0, iq_max=40.0), "pneumatic", "continuous", {}),
    ("dc, other design", isl.DcMotor(), "hooke", "plastic", {"m4": 1.5, "ms": 0.8, "mu": 0.3, "k": 200.0, "gr": 2.0}),
]


def _samples(r, per_stage=8):
    """Sample indices spread over the run, `per_stage` in each stage."""
    idx = []
    for s in (1, 2, 3):
        where = np.flatnonzero(r.stage == s)
        assert where.size > per_stage, f"stage {s} visited {where.size} times"
        idx.extend(where[np.linspace(0, where.size - 1, per_stage).astype(int)])
    return idx


@pytest.mark.parametrize(("name", "drive", "cylinder", "impact", "over"), CASES, ids=[c[0] + "-" + c[2] + "-" + c[3] for c in CASES])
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
    r = isl.simulate(p, isl.ConstantSpeed(om), 0.4, dt=1e-3, mechanism="conventional")
    assert np.all(r.stage == 3)
    q = {k: getattr(p, k) for k in ref.PAPER}
    tau = ref.conventional_torque_newton_euler(q, om, r.theta)
    np.testing.assert_allclose(r.torque, tau, rtol=0, atol=1e-9 * np.abs(tau).max())
    for i in range(0, r.t.size, 37):
        want = ref.loads_full_coordinates(q, 3, r.theta[i], r.omega[i], r.alpha[i], "pneumatic", 0.0)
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
            isl.Params(), {"m4": m4, "d": d}, isl.DcMotor(), 0.3, dt=2e-4, cylinder="hooke",
            record=list(LOADS), threads=threads,
        )
        for j, r in enumerate(runs):
            for k in LOADS:
                assert np.array_equal(out["record"][k][j], getattr(r, k)), (threads, j, k)
