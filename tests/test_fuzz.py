"""Fuzzing the public entry points as a hostile user would (docs/reliability.md):
random Params, drives, run options and batch columns, ordinary values
mixed with extreme, non-finite, huge-int, bool, numpy-bool and string ones.
Every call either raises a documented exception (ValueError, DesignError,
TypeError) that names its parameter in a message of bounded length, or
returns a result whose every state and metric is finite (NaN only where a
metric is undefined) and whose energy ledger closes. Typed text (the one
parser of the CLI, the configs and the explorer) either reads as its number
times its unit's factor or is a one-line ValueError naming the key, at once.

Deterministic in CI (hypothesis ``derandomize``, a few thousand examples
in all); ``ISLIDER_FUZZ_EXAMPLES=1000000 python -m pytest -q tests/test_fuzz.py``
runs a million examples per property.
"""

from __future__ import annotations

import math
import os
import time
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ledger_bound import bound, relative_closure

import islider_rs as isl
from islider_rs import units

EXAMPLES = int(os.environ.get("ISLIDER_FUZZ_EXAMPLES", "0"))
DEFAULTS = isl.Params().to_dict()
MAX_MESSAGE = 300  # characters: floats print short, one sentence
NO_REV = next(c for c, r in isl.RULES.items() if r.name == "no_revolution")


def fuzz(n: int):
    """The settings of a property: n examples in CI (or ISLIDER_FUZZ_EXAMPLES),
    derandomized, no deadline (the machine is shared)."""
    return settings(
        max_examples=EXAMPLES or n,
        derandomize=True,
        deadline=None,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    )


def values(base: float):
    """A value for a field whose default is ``base``: mostly near it, else
    something a hostile user would try."""
    near = st.floats(0.3, 1.7).map(lambda f: base * f)
    extreme = st.sampled_from(
        [
            math.nan,
            math.inf,
            -math.inf,
            0.0,
            -0.0,
            -base,
            1e300,
            1e-300,
            5e-324,
            1e30,
            1e-30,
            1e12,
            10**400,
            2**64,
            True,
            np.True_,
            np.float32(base),
            np.int64(3),
            "x",
            None,
            [1.0],
        ]
    )
    return st.one_of(near, near, near, extreme, st.floats(allow_nan=True, allow_infinity=True))


def params_kwargs():
    return st.fixed_dictionaries({}, optional={k: values(v) for k, v in DEFAULTS.items()})


def drives():
    dc = st.fixed_dictionaries(
        {},
        optional={
            "kt": values(0.678),
            "kb": values(0.678),
            "ra": values(0.4),
            "la": values(0.05),
            "jm": values(0.0565),
            "bm": values(0.226),
            "vt": values(60.0),
        },
    ).map(lambda kw: (isl.DcMotor, kw))
    cs = st.fixed_dictionaries(
        {}, optional={"omega": values(4.0), "kt": values(0.678), "bm": values(0.226)}
    ).map(lambda kw: (isl.ConstantSpeed, kw))
    pm = st.fixed_dictionaries(
        {"iq": values(20.0)},
        optional={"kp": values(1.0), "bm": values(0.226), "jm": values(0.0565)},
    ).map(lambda kw: (isl.PmServo, kw))
    speed = st.fixed_dictionaries(
        {"speed_ref": values(30.0), "kp": values(2.0)},
        optional={"ki": values(10.0), "iq_max": values(40.0)},
    ).map(lambda kw: (isl.PmServo, kw))
    return st.one_of(dc, cs, pm, speed)


def run_kwargs():
    return st.fixed_dictionaries(
        {"t_end": st.one_of(st.floats(0.01, 0.08), values(0.05))},
        optional={
            "dt": st.one_of(st.sampled_from([1e-4, 2e-4, 5e-4]), values(1e-4)),
            "theta0": values(1.0),
            "omega0": values(5.0),
        },
    )


def check_error(exc: BaseException, given: set[str]) -> None:
    """A documented exception, naming a parameter, in a short message."""
    assert isinstance(exc, (ValueError, TypeError)), repr(exc)
    msg = str(exc)
    assert 0 < len(msg) <= MAX_MESSAGE, msg
    param = getattr(exc, "param", None)
    if param is not None:
        assert param in msg or param in ("design", "designs", "run"), (param, msg)
    else:  # raised before the core (a Python TypeError): names the argument
        assert any(name in msg for name in given | {"t_end", "options"}), msg


def finite_or_nan(v: float) -> bool:
    return not math.isinf(v)


def build(args):
    """Params, drive and run keywords; or the exception a constructor raised."""
    pkw, (cls, dkw), rkw = args
    p = isl.Params(**pkw)
    drive = cls(**dkw)
    return p, drive, rkw


def ledger_closes(r: isl.Result, drive, gr: float) -> bool:
    """Within the documented bound, recomputed from the series (a run with
    status 0 whose ledger is open would be a wrong answer passed off as good)."""
    return math.isfinite(r.closure) and relative_closure(r) <= bound(r, drive, gr)


@fuzz(1500)
@given(st.tuples(params_kwargs(), drives(), run_kwargs()))
def test_simulate_raises_a_named_error_or_gives_a_finite_result(args):
    given_names = set(args[0]) | set(args[1][1]) | set(args[2])
    try:
        p, drive, rkw = build(args)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", isl.NoRevolutionWarning)
            r = isl.simulate(p, drive, **rkw)
    except (ValueError, TypeError) as exc:
        check_error(exc, given_names)
        return
    # a run warns that it completed no revolution exactly when it did not (status no_revolution)
    warned = any(issubclass(w.category, isl.NoRevolutionWarning) for w in caught)
    assert warned == (r.metrics["revolutions"] == 0) == (r.status == NO_REV), r.status
    for name in ("theta", "omega", "torque", "current", "x"):
        assert np.isfinite(getattr(r, name)).all(), name
    assert all(finite_or_nan(v) for v in r.metrics.values()), r.metrics
    assert ledger_closes(r, drive, p.gr), r.closure


def columns():
    """Batch columns: 1 to 5 values of one or two fields, some hostile."""
    field = st.sampled_from(sorted(DEFAULTS))

    def column(name):
        base = DEFAULTS[name]
        v = st.one_of(
            st.floats(0.3, 1.7).map(lambda f: base * f),
            st.sampled_from([math.nan, math.inf, 0.0, -base, 1e300, 1e-300, 1e30]),
        )
        return st.lists(v, min_size=1, max_size=5)

    return st.dictionaries(field, st.just(None), min_size=1, max_size=2).flatmap(
        lambda d: st.fixed_dictionaries({k: column(k) for k in d})
    )


def lengths_broadcast(cols: dict) -> bool:
    n = {len(v) for v in cols.values()} - {1}
    return len(n) <= 1


@fuzz(800)
@given(columns(), drives(), run_kwargs(), st.sampled_from([None, 1, 2]))
def test_batch_statuses_agree_with_simulate(cols, drive_args, rkw, threads):
    """Each design of a batch: status 0 (or no_revolution) with metrics
    bit-identical to simulate()'s and none infinite, or a rule's code with
    NaN metrics — and the same code simulate()'s DesignError carries."""
    cls, dkw = drive_args
    try:
        drive = cls(**dkw)
        out = isl.simulate_batch(isl.Params(), cols, drive, invalid="nan", threads=threads, **rkw)
    except (ValueError, TypeError) as exc:
        check_error(exc, set(dkw) | set(rkw) | set(cols) | {"threads", "designs"})
        return
    assert lengths_broadcast(cols)
    n = len(out["status"])
    for i in range(n):
        design = {k: float(v[i] if len(v) > 1 else v[0]) for k, v in cols.items()}
        code = int(out["status"][i])
        row = {m: out[m][i] for m in isl.METRIC_NAMES}
        if code in (0, NO_REV):  # a run's result (no_revolution: no revolution, the run's metrics)
            assert all(finite_or_nan(v) for v in row.values()), row
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", isl.NoRevolutionWarning)
                r = isl.simulate(isl.Params(**design), drive, **rkw)
            assert r.status == code
            for m in isl.METRIC_NAMES:
                assert np.float64(r.metrics[m]).tobytes() == np.float64(row[m]).tobytes(), m
        else:
            assert code in isl.RULES, code
            assert all(math.isnan(v) for v in row.values()), (code, row)


@fuzz(600)
@given(st.one_of(values(4.0), st.integers(-(2**70), 2**70)), st.sampled_from(["threads"]))
def test_counts_are_bounded_ints(value, name):
    """threads: None (the default) or an int in 1..MAX_THREADS, anything
    else a named error (never OverflowError, never a hang)."""
    try:
        isl.simulate_batch(isl.Params(), {"k": [100.0, 110.0]}, isl.DcMotor(), 0.002, threads=value)
    except (ValueError, TypeError) as exc:
        assert "threads" in str(exc)
        return
    assert value is None or (isinstance(value, (int, np.integer)) and 1 <= value <= isl.MAX_THREADS)


@pytest.mark.parametrize(
    "kwargs, param",
    [
        ({"m2": 1e300}, "m2"),
        ({"l1": 1e300}, "l1"),
        ({"m1": 1e-30}, "m1"),
        ({"l1": 10**400}, "l1"),
    ],
)
def test_magnitudes_outside_the_model_are_refused(kwargs, param):
    with pytest.raises(isl.DesignError) as info:
        isl.Params(**kwargs)
    assert info.value.param == param
    assert len(str(info.value)) < MAX_MESSAGE


# -- typed text -------------------------------------------------------------------

TYPED_UNITS = ["", "mm", "cm", "m", "km", "in", "ft", "um", "µm", "kg", "s", "rpm", "mm**2"]
HOSTILE_UNITS = ["mm**9**9", "m;", "m; 2", "/0", "()", "(m", "**400 mm", "^9^9", "m²²", "furlongz"]


def typed_numbers():
    """Numbers as a user types them, and some a user should not."""
    return st.one_of(
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.integers(-(10**30), 10**30).map(str),
        st.sampled_from(
            ["1e400", "1e-400", "-0", ".5", "5.", "1,5", "9**9**9", "1/0", "(1", "0x10"]
        ),
    )


def typed_text():
    parts = st.tuples(
        typed_numbers(),
        st.sampled_from(["", " ", "  "]),
        st.sampled_from(TYPED_UNITS + HOSTILE_UNITS),
    ).map("".join)
    return st.one_of(
        parts,
        parts,
        st.text(max_size=80),
        st.text(alphabet="0123456789.,eE+-*/^() ;m", max_size=40),
    )


def _number_and_unit(text: str) -> tuple[float, str]:
    """The number a text starts with (its longest prefix float() reads of
    digits, point, exponent and sign) and the rest: the oracle of the parser."""
    t = text.strip()
    for i in range(len(t), 0, -1):
        head = t[:i]
        if all(c in "0123456789.eE+-" for c in head):
            try:
                return float(head), t[i:].strip()
            except ValueError:
                continue
    raise AssertionError(f"{text!r} was read but starts with no number")


@fuzz(3000)
@given(typed_text())
def test_typed_text_reads_as_number_times_unit_or_is_a_named_error(text):
    started = time.perf_counter()
    try:
        si = units.parse(text, "m", "d")
    except ValueError as exc:
        msg = str(exc)
        assert "\n" not in msg and len(msg) <= MAX_MESSAGE, msg
        assert msg.startswith(("d=", "d:")), msg
    else:
        number, unit = _number_and_unit(text)
        factor = units.registry().Quantity(1.0, unit or "m").to("m").magnitude
        assert math.isfinite(si) and si == pytest.approx(number * factor, rel=1e-12), text
    assert time.perf_counter() - started < 1.0, text  # nothing is computed from the text
