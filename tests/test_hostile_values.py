"""Every keyword of the public API given what a hostile user would try
(None, text, ints beyond any float, numpy bools, nested lists, negative,
NaN, Quantities of the wrong dimension or of a huge int): the call returns,
or raises a ValueError or TypeError (DesignError and UnitError are
ValueErrors) whose message is one line of at most 300 characters naming
the parameter; never an OverflowError, an AttributeError or pyo3's own
conversion text. And the cases the fuzz campaign found, each by name."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import islider_rs as isl
from islider_rs import units

Q = units.registry().Quantity
MAX_MESSAGE = 300

HOSTILE = {
    "None": None,
    "text": "x",
    "comma": "1,5 mm",
    "semicolon": "1 m; 2",
    "power": "10**400 mm",
    "10**400": 10**400,
    "-10**5000": -(10**5000),  # no repr: more than 4300 digits
    "2**70": 2**70,
    "-2**70": -(2**70),
    "np.True_": np.True_,
    "np.False_": np.False_,
    "True": True,
    "nested": [[1.0]],
    "list": [1.0, 2.0],
    "-1": -1,
    "-1.0": -1.0,
    "-1e300": -1e300,  # printed in full, a message of 300 digits
    "nan": math.nan,
    "inf": math.inf,
    "dict": {},
    "object": object(),
    "complex": 1j,
    "bytes": b"1",
    "Q(2**2000 mm)": Q(2**2000, "mm"),
    "Q(1 kg)": Q(1, "kg"),
    "np.nan": np.float64("nan"),
    "array": np.array([1.0, 2.0]),
    "1e400 mm": "1e400 mm",
}

P = isl.Params()
DC = isl.DcMotor()
CS = isl.ConstantSpeed()
T = 0.002  # s: a run that accepts a value is short
RUN = isl.simulate(P, DC, 0.5)  # three revolutions: metrics to check
LIMITS = isl.MotorLimits(torque_peak=10.0)
PM_BASE = {"kt": {"iq": 20.0}, "bm": {"iq": 20.0}, "jm": {"iq": 20.0}, "kp": {"speed_ref": 30.0}}
PM_BASE.update({f: {"speed_ref": 30.0, "kp": 2.0} for f in ("ki", "iq_max")})


def _calls():
    """(function, keyword, call taking the value) for every keyword."""
    for f in isl.FIELDS:
        yield "Params", f, lambda v, f=f: isl.Params(**{f: v})
    drives = {
        isl.ConstantSpeed: ("omega", "kt", "bm"),
        isl.DcMotor: ("kt", "kb", "ra", "la", "jm", "bm", "vt"),
        isl.PmServo: ("kt", "bm", "jm", "iq", "speed_ref", "kp", "ki", "iq_max"),
    }
    for cls, fields in drives.items():
        for f in fields:
            base = PM_BASE.get(f, {}) if cls is isl.PmServo else {}
            yield cls.__name__, f, lambda v, f=f, cls=cls, base=base: cls(**{**base, f: v})
    for f in (*isl.MOTOR_LIMITS, "envelope"):
        yield "MotorLimits", f, lambda v, f=f: isl.MotorLimits(**{f: v})
    for o in isl.RUN_OPTIONS:
        if o == "t_end":
            yield "simulate", o, lambda v: isl.simulate(P, DC, v)
            continue
        yield "simulate", o, lambda v, o=o: isl.simulate(P, DC, T, **{o: v})
        yield (
            "simulate_batch",
            o,
            lambda v, o=o: isl.simulate_batch(P, {"k": [100.0]}, DC, T, **{o: v}),
        )
    yield "simulate", "p", lambda v: isl.simulate(v, DC, T)
    yield "simulate", "drive", lambda v: isl.simulate(P, v, T)
    yield "simulate", "options", lambda v: isl.simulate(P, DC, options=v)
    yield "simulate_batch", "designs", lambda v: isl.simulate_batch(P, v, DC, T)
    yield "simulate_batch", "designs", lambda v: isl.simulate_batch(P, {"k": v}, DC, T)
    for kw in ("threads", "invalid", "record", "record_every"):
        yield (
            "simulate_batch",
            kw,
            lambda v, kw=kw: isl.simulate_batch(P, {"k": [100.0, 110.0]}, DC, T, **{kw: v}),
        )
    for kw in ("threads", "invalid", "chunk_size", "t_end", "dt"):
        run = {} if kw == "t_end" else {"t_end": T}
        yield (
            "sweep",
            kw,
            lambda v, kw=kw, run=run: isl.sweep({"k": [100.0]}, progress=False, **run, **{kw: v}),
        )
    yield "sweep", "grid", lambda v: isl.sweep({"k": v}, progress=False, t_end=T)
    yield "sweep", "base", lambda v: isl.sweep({"k": [100.0]}, base=v, progress=False, t_end=T)
    yield "design_stops", "dwell_angle_right", lambda v: isl.design_stops(v, 1.9)
    yield "design_stops", "dwell_angle_left", lambda v: isl.design_stops(1.9, v)
    for f in ("l1", "l2", "l3", "ls"):
        yield "design_stops", f, lambda v, f=f: isl.design_stops(0.9, 1.9, **{f: v})
    yield "design_stops", "base", lambda v: isl.design_stops(0.9, 1.9, base=v)
    yield "design_for", "dwell_time_right", lambda v: isl.design_for(v, 0.4, CS)
    yield "design_for", "dwell_time_left", lambda v: isl.design_for(0.2, v, CS)
    yield "design_for", "base", lambda v: isl.design_for(0.2, 0.4, CS, v)
    for kw in ("tol", "threads", "t_end", "dt", "options"):
        yield "design_for", kw, lambda v, kw=kw: isl.design_for(0.2, 0.4, CS, **{kw: v})
    yield "kinematics", "theta", lambda v: isl.kinematics(P, v)
    yield "kinematics", "mechanism", lambda v: isl.kinematics(P, [1.0], v)
    yield "cam_law", "cam_law", lambda v: isl.cam_law(v, [0.5])  # the choice's name
    yield "cam_law", "u", lambda v: isl.cam_law("cycloidal", v)
    yield "load_inertia", "theta", lambda v: isl.load_inertia(P, v)
    yield "load_inertia", "mechanism", lambda v: isl.load_inertia(P, [1.0], mechanism=v)
    yield "reduced_dynamics", "theta", lambda v: isl.reduced_dynamics(P, v)
    yield "reduced_dynamics", "jm", lambda v: isl.reduced_dynamics(P, [1.0], jm=v)
    yield "reduced_dynamics", "cylinder", lambda v: isl.reduced_dynamics(P, [1.0], cylinder=v)
    yield "reduced_dynamics", "stage", lambda v: isl.reduced_dynamics(P, [1.0], stage=v)
    yield "dwell_map", "designs", lambda v: isl.dwell_map(P, {"k": v})
    yield "check_motor", "gr", lambda v: isl.check_motor(RUN.metrics, LIMITS, gr=v)
    yield "check_motor", "metrics", lambda v: isl.check_motor(v, LIMITS)
    yield "check_motor", "limits", lambda v: isl.check_motor(RUN.metrics, v)


CALLS = list(_calls())


def _fault(call, name: str, value) -> str | None:
    """What is wrong with the call's answer to ``value`` (None: nothing)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            call(value)
    except (ValueError, TypeError) as exc:
        msg = str(exc)
        param = getattr(exc, "param", None)
        if name not in msg and not (param and param in msg):
            return f"names no parameter: {msg}"
        if len(msg) > MAX_MESSAGE or "\n" in msg:
            return f"not one short line ({len(msg)} characters): {msg[:120]}"
        if msg.startswith("argument '") or "cannot be converted" in msg:
            return f"pyo3's text: {msg}"
    except Exception as exc:  # noqa: BLE001 - the test is that none reaches the user
        return f"{type(exc).__name__}: {str(exc)[:120]}"
    return None


@pytest.mark.parametrize(
    ("func", "name", "call"), CALLS, ids=[f"{f}-{n}-{i}" for i, (f, n, _) in enumerate(CALLS)]
)
def test_every_keyword_refuses_hostile_values_by_name(func, name, call):
    faults = {label: _fault(call, name, v) for label, v in HOSTILE.items()}
    assert not {k: f for k, f in faults.items() if f}, f"{func}({name}=...)"


# -- the fuzz campaign's findings, by name -----------------------------------------


def _rule(name: str) -> int:
    return next(code for code, r in isl.RULES.items() if r.name == name)


@pytest.mark.parametrize(
    ("call", "param"),
    [
        (lambda: isl.Params(d=Q(2**2000, "mm")), "d"),
        (lambda: isl.Params(l1=10**400), "l1"),
        (lambda: isl.design_stops(10**400, 1.9), "dwell_angle_right"),
        (lambda: isl.design_for(10**400, 0.1), "dwell_time_right"),
        (lambda: isl.simulate(P, DC, 10**400), "t_end"),
        (lambda: isl.kinematics(P, [10**400]), "theta"),
        (lambda: isl.sweep({"d": [10**400]}, t_end=T, progress=False), "grid['d']"),
        (lambda: isl.check_motor(RUN.metrics, LIMITS, gr=10**400), "gr"),
    ],
)
def test_a_number_no_float_holds_is_the_out_of_range_rule(call, param):
    with pytest.raises(isl.DesignError) as exc:
        call()
    assert exc.value.param == param and exc.value.rule == _rule("out_of_range")
    assert str(exc.value).startswith(param) and len(str(exc.value)) <= MAX_MESSAGE


@pytest.mark.filterwarnings("ignore::islider_rs.NoRevolutionWarning")  # 10 ms: no revolution
def test_numpy_bools_are_bools():
    got = isl.simulate(P, DC, 0.01, locate_events=np.False_)
    want = isl.simulate(P, DC, 0.01, locate_events=False)
    assert got.options["locate_events"] is False
    np.testing.assert_array_equal(got.theta, want.theta)
    assert isl.RunOptions(t_end=1.0, locate_events=np.True_).locate_events is True
    with pytest.raises(TypeError, match=r"locate_events=1 must be True or False, not int"):
        isl.RunOptions(t_end=1.0, locate_events=1)


def test_threads_beyond_a_machine_word_show_their_value_and_range():
    with pytest.raises(isl.DesignError) as exc:
        isl.simulate_batch(P, {"k": [100.0]}, DC, T, threads=2**70)
    msg = str(exc.value)
    assert exc.value.param == "threads" and exc.value.rule == _rule("bad_option")
    assert "threads=1180591620717411303424" in msg, msg  # not 18446744073709551615
    assert f"1..={isl.MAX_THREADS} (isl.MAX_THREADS)" in msg, msg


def test_a_choice_of_the_wrong_type_names_its_choices():
    with pytest.raises(TypeError) as exc:
        isl.simulate_batch(P, {"k": [100.0]}, DC, T, invalid=None)
    assert str(exc.value) == "invalid=None must be one of 'raise', 'nan' (a str), not NoneType"
    assert exc.value.param == "invalid" and exc.value.rule == _rule("wrong_type")
    with pytest.raises(TypeError, match=r"^mechanism=3 must be one of 'intermittent'"):
        isl.kinematics(P, [1.0], 3)


def test_a_study_of_more_designs_than_any_is_refused_by_name_at_once():
    for n in (10**400, 2**70):
        with pytest.raises(isl.DesignError) as exc:
            isl.tolerance(P, {"d": 1e-4}, n=n, t_end=T, progress=False)
        assert exc.value.param == "n" and len(str(exc.value)) <= MAX_MESSAGE
        assert str(exc.value).startswith("n=") and "more designs than one study takes" in str(
            exc.value
        )
