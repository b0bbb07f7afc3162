"""The run options are the core's table (options_table! in
rust/islider-core/src/options.rs): the Python types of RunOptions' fields
and of the keyword types (SimulateKw, ...) agree with its names and kinds,
the defaults are its defaults, and the values are the core's conversion."""

import dataclasses
import inspect
import typing

import numpy as np
import pytest

import islider_rs as isl
from islider_rs import _core
from islider_rs._options import DesignForKw, RunOptionsKw, SimulateKw

# the public functions and the keyword type of their **run
KEYWORDS = {
    "simulate": SimulateKw,
    "simulate_batch": SimulateKw,
    "sweep": SimulateKw,
    "design_for": DesignForKw,
    "tolerance": RunOptionsKw,
    "sensitivity": RunOptionsKw,
    "optimize": RunOptionsKw,
}


def _may_be_off(name: str) -> bool:
    """Whether the core takes None for the option (switches it off)."""
    given = {"t_end": 1.0, name: None}
    try:
        _core.validate_run_options(given)
    except TypeError:
        return False
    return True


def _kind_type(name: str) -> object:
    """The Python type of an option of the core's kind."""
    kind = isl.RUN_OPTIONS[name].kind
    if kind == "number":
        return float | None if _may_be_off(name) else float
    return {"choice": str, "flag": bool}[kind]


def test_the_table_is_exported_whole():
    for name, o in isl.RUN_OPTIONS.items():
        assert o.name == name and o.text
        if o.kind == "number":
            assert o.unit and o.choices == ()
        elif o.kind == "choice":
            assert o.unit == "" and o.choices == isl.CHOICES[name] and o.default in o.choices
        else:
            assert (o.kind, o.unit, o.choices, type(o.default)) == ("flag", "", (), bool)
    # every option once, the defaults the core's own (what it fills in)
    assert _core.validate_run_options({"t_end": 2.5}) == {
        **{n: o.default for n, o in isl.RUN_OPTIONS.items()},
        "t_end": 2.5,
    }


def test_dataclass_fields_are_the_table_with_its_types_and_defaults():
    fields = dataclasses.fields(isl.RunOptions)
    assert [f.name for f in fields] == list(isl.RUN_OPTIONS)
    hints = typing.get_type_hints(isl.RunOptions)
    for f in fields:
        assert hints[f.name] == _kind_type(f.name), f.name
        if f.name == "t_end":  # required in Python: a run has no natural length
            assert f.default is dataclasses.MISSING
        else:
            assert f.default == isl.RUN_OPTIONS[f.name].default, f.name
    assert isl.RunOptions(t_end=1.0) == isl.RunOptions(
        **{n: o.default for n, o in isl.RUN_OPTIONS.items() if n != "t_end"}, t_end=1.0
    )


def test_keyword_types_are_the_fields():
    # one chain, each option in one class of it; t_end and dt may be None
    # ("not given") as the arguments of simulate are
    fields = typing.get_type_hints(isl.RunOptions)
    assert typing.get_type_hints(RunOptionsKw) == {
        n: t | None if n in ("t_end", "dt") else t for n, t in fields.items()
    }
    assert set(SimulateKw.__annotations__) == set(fields) - {"t_end", "dt"}
    assert set(DesignForKw.__annotations__) == set(fields) - {"t_end", "dt", "tol"}
    for kw in (RunOptionsKw, SimulateKw, DesignForKw):
        assert kw.__required_keys__ == frozenset()


@pytest.mark.parametrize("func", sorted(KEYWORDS))
def test_each_function_takes_every_option_typed(func):
    sig = inspect.signature(getattr(isl, func))
    kw = KEYWORDS[func]
    assert sig.parameters["run"].annotation == f"Unpack[{kw.__name__}]"
    named = set(sig.parameters) & set(isl.RUN_OPTIONS)
    assert not named & set(kw.__annotations__)  # no option both named and in **run
    if func == "design_for":  # its tol is the dwell-time tolerance [s]: tol by options=
        assert sig.parameters["tol"].annotation == "float"
        named.remove("tol")
    assert named | set(kw.__annotations__) == set(isl.RUN_OPTIONS) - (
        {"tol"} if func == "design_for" else set()
    )


def test_values_are_the_cores_conversion():
    # ints, numpy scalars: floats as the core read them (the one conversion)
    o = isl.RunOptions(t_end=1, dt=np.float32(2.5e-4), theta0=np.int64(2), tol=None)
    assert [type(getattr(o, n)) for n in ("t_end", "dt", "theta0", "omega0")] == [float] * 4
    assert (o.t_end, o.dt, o.theta0, o.tol) == (1.0, float(np.float32(2.5e-4)), 2.0, None)
    assert o.to_dict() == _core.validate_run_options(o.to_dict())
    assert isl.RunOptions(t_end=1.0, tol=1e-7).tol == 1e-7
    with pytest.raises(TypeError, match="tol must be a real number, not str"):
        isl.RunOptions(t_end=1.0, tol="1e-7")
    with pytest.raises(
        TypeError, match="until=3 must be one of 't_end', 'settled' \\(a str\\), not int"
    ):
        isl.RunOptions(t_end=1.0, until=3)
