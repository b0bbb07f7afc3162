"""The public names of docs/api.md exist at run time, typed inline as the core's tables say."""

import inspect
from pathlib import Path

import numpy as np

import islider_rs as isl

API = [
    "Params", "critical_angles", "dwell_angles", "design_stops", "kinematics", "ConstantSpeed",
    "DcMotor", "PmServo", "simulate", "simulate_batch", "sweep", "design_for", "open_store",
]  # fmt: skip
RESULT = (
    "t theta omega alpha stage x x_dot x_ddot phi phi_dot phi_ddot xd xd_dot xd_ddot "
    "torque current events energy metrics"
).split()
METRICS = (
    "dwell_right dwell_left period omega_mean omega_fluctuation torque_peak torque_rms "
    "current_peak current_rms accel_peak x_min x_max impact_loss"
).split()


def test_api_md_names():
    for name in API:
        assert callable(getattr(isl, name)), name
    r = isl.simulate(isl.Params(), isl.DcMotor(), 0.5)
    for name in RESULT:
        assert hasattr(r, name), name
    for m in METRICS:
        assert m in r.metrics and f"{m}_avg" in r.metrics
    assert "revolutions" in r.metrics
    for k in ("kinetic", "potential", "w_motor", "w_damping", "w_friction", "impact_loss"):
        assert r.energy[k].shape == r.t.shape
    assert np.isfinite(r.energy["closure"])
    for k in ("t", "theta", "from_stage", "to_stage", "omega_before", "omega_after",
              "energy_lost"):  # fmt: skip
        assert len(getattr(r.events, k)) == len(r.events)
    b = isl.simulate_batch(isl.Params(), {"d": [0.16]}, isl.DcMotor(), 0.3)
    assert set(METRICS) <= set(b) and "status" in b and "revolutions_avg" not in b


def test_public_names_exist_and_are_typed_inline():
    # the package's types are its inline annotations (py.typed, no __init__.pyi
    # to drift from the code); mypy checks them (pyproject.toml, .ci/run)
    missing = sorted(n for n in isl.__all__ if not hasattr(isl, n))
    assert not missing, missing
    package = Path(isl.__file__).parent
    assert (package / "py.typed").exists()
    assert not (package / "__init__.pyi").exists()
    assert (package / "_core.pyi").exists()  # the compiled module's stubs (stubtest)


def test_lazy_modules_are_listed_and_reachable():
    names = dir(isl)
    for name in ("charts", "sweep", "design_for", "RunOptions", "UnknownNameError", "RULES"):
        assert name in names, name
    assert callable(isl.charts.dwell_map) and callable(isl.sweep) and callable(isl.design_for)


def test_typed_params_and_series_are_the_core_tables():
    import typing

    from islider_rs._params import ParamsKw

    fields = [n for n, t in isl.Params.__annotations__.items() if t == "float"]
    assert tuple(fields) == isl.FIELDS == tuple(isl.PARAMS)
    assert typing.get_type_hints(ParamsKw) == dict.fromkeys(isl.FIELDS, float)
    series = [n for n, t in isl.Result.__annotations__.items() if t == "Array"]
    assert tuple(series) == isl.SERIES
    assert tuple(isl.Events.__annotations__) == isl.Event._fields
    # every run option is a keyword of simulate (the argument or **run's type)
    from islider_rs._options import SimulateKw

    sig = inspect.signature(isl.simulate)
    assert sig.parameters["run"].annotation == "Unpack[SimulateKw]"
    assert set(isl.RUN_OPTIONS) <= set(sig.parameters) | set(SimulateKw.__annotations__)


def test_every_error_carries_param_and_rule():
    # a rule, an unknown name, a bad choice, a bad count: one mapping each
    cases = [
        (lambda: isl.Params(l1=-1.0), isl.DesignError, "l1"),
        (lambda: isl.Params(l11=1.0), isl.UnknownNameError, "l11"),
        (lambda: isl.RunOptions(t_end=1.0, cylinder="air"), isl.UnknownNameError, "cylinder"),
        (lambda: isl.RunOptions(t_end=1.0, dtt=1e-4), TypeError, None),
        (lambda: isl.simulate_batch(isl.Params(), {"d": [0.16]}, isl.DcMotor(), 0.1, threads=0),
         isl.DesignError, "threads"),
        (lambda: isl.simulate_batch(isl.Params(), {"dd": [0.16]}, isl.DcMotor(), 0.1),
         isl.UnknownNameError, "dd"),
        (lambda: isl.simulate(isl.Params(), isl.DcMotor(), 0.1, dt=0.2), isl.DesignError, "dt"),
    ]  # fmt: skip
    for call, exc_type, param in cases:
        try:
            call()
        except exc_type as exc:
            if param is not None:
                assert exc.param == param and exc.rule in isl.RULES, (exc.param, exc.rule)
        else:
            raise AssertionError(f"{call} did not raise {exc_type.__name__}")
    # an unknown name is caught as a ValueError and as a TypeError alike
    assert issubclass(isl.UnknownNameError, ValueError)
    assert issubclass(isl.UnknownNameError, TypeError)


def test_events_index_and_slice():
    r = isl.simulate(isl.Params(), isl.DcMotor(), 0.5)
    first = r.events[:3]
    assert isinstance(first, isl.Events) and len(first) == 3
    assert first[2] == r.events[2]
    np.testing.assert_array_equal(first.t, r.events.t[:3])


def test_run_options_dataclass_is_the_core_table():
    import dataclasses

    fields = {f.name: f.default for f in dataclasses.fields(isl.RunOptions)}
    assert list(fields) == list(isl.RUN_OPTIONS)
    for name, opt in isl.RUN_OPTIONS.items():
        if name != "t_end":  # required in Python: a run has no natural length
            assert fields[name] == opt.default, name


def test_errors_pickle():
    import pickle

    for make in (lambda: isl.Params(l1=-1.0), lambda: isl.Params(l11=1.0)):
        try:
            make()
        except isl.DesignError as exc:
            back = pickle.loads(pickle.dumps(exc))
            assert type(back) is type(exc) and str(back) == str(exc)


def test_design_study_names():
    # API.md, second round: the studies and what their results carry
    run = dict(drive=isl.ConstantSpeed(), t_end=3.15, progress=False)
    res = isl.tolerance(isl.Params(), tolerances={"d": 0.1e-3, "k": "5%"}, n=8, seed=1,
                        spec={"dwell_right": (0.3, 0.4)}, **run)  # fmt: skip
    assert res.samples.sizes["sample"] == 8 and 0 <= res.yield_fraction <= 1
    assert list(res.summary.columns[1:]) == ["mean", "std", "p1", "p50", "p99"]
    sen = isl.sensitivity(isl.Params(), names=["d", "e"], rel_step=1e-4, drive=run["drive"],
                          t_end=3.15)  # fmt: skip
    for da in (sen.derivative, sen.elasticity, sen.error):
        assert da.dims == ("metric", "param")
    opt = isl.optimize(objectives={"dwell_right": "max", "current_rms": "min"},
                       bounds={"d": (0.15, 0.17)}, constraints={"current_peak": ("<=", 60.0)},
                       n=8, seed=1, refine="none", **run)  # fmt: skip
    assert "design" in opt.front.dims and {"d", "dwell_right"} <= set(opt.best)


def test_motor_selection_names():
    # api.md "Motor and gearbox selection": the catalogue, select_motor, its result, the charts
    from islider_rs import charts
    from islider_rs.studies import CatalogueError, MotorSelection

    assert issubclass(CatalogueError, ValueError)
    cat = isl.MotorCatalogue.example()
    assert len(cat) == len(cat.names) and cat[cat.names[0]] == cat[0]
    assert len(cat.to_dataframe()) == len(cat)
    one = isl.MotorCatalogue.from_rows([cat[0].to_dict()])
    sel = isl.select_motor(isl.Params(), one, [1.0], t_end=0.05, until="t_end", progress=False)
    assert isinstance(sel, MotorSelection)
    for col in ("motor", "kind", "gr", "passes", "failure", "binding", "utilisation",
                "utilisation_torque_cont", "settled", "status", "speed_error", "dwell_right",
                "torque_rms", "motor_speed_mean", "motor_speed_peak", "motor_torque_rms",
                "motor_torque_peak", "torque_cont", "mass", "price"):  # fmt: skip
        assert col in sel.table.columns, col
    assert {"params", "drive", "limits", "options"} <= set(sel.candidate(0)._fields)
    for name in ("motor_selection", "utilisation_chart"):
        assert callable(getattr(charts, name)), name


def test_second_round_picture_names():
    from islider_rs import charts

    for name in ("mechanism", "animate", "target_map"):
        assert callable(getattr(charts, name)), name


def test_explore_is_listed_and_lazy():
    # the design explorer (docs/explorer.md): imported on first use, it needs panel
    assert "explore" in dir(isl) and "explore" in isl.__all__
    import sys

    assert "islider_rs.explorer" not in sys.modules or "panel" in sys.modules
