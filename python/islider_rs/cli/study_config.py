"""The design studies described in TOML (``islider tolerance|sensitivity|
optimize CONFIG``): read through the one config reader
(:mod:`islider_rs._config`; one-line errors naming the file, the key and
its line), run, and written out — a Zarr store, CSV tables and charts (so
it sits above :mod:`islider_rs.studies` and :mod:`islider_rs.charts`, in
the command line's layer; the example configs: :mod:`.study_examples`)."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from .._config import (
    Config,
    read_config,
    read_design,
    read_options,
)
from .._motor import MotorLimits
from .._vocab import METRICS, MOTOR_LIMITS, RENAMED, check_name
from ..studies.optimize import REFINE
from ..studies.problem import check_constraints, check_objectives
from ..studies.sampling import (
    DISTS,
    METHODS,
    SPACE_FILLING,
    check_bounds,
    check_count,
    tolerance_widths,
)
from ..studies.tolerance import check_spec
from ..sweeps.run import run_options

_RUN_EXTRA = {"threads": "integer", "chunk_size": "integer"}
# where the parameter an error names is looked for, in this order
_ERROR_TABLES = ("bounds", "tolerances", "study", "options", "base", "drive")


def _at(cfg: Config, table: str, key: str, check: Callable[..., Any], *args: Any) -> Any:
    """``check(*args)``, its TypeError/ValueError put at ``[table] key``."""
    try:
        return check(*args)
    except (TypeError, ValueError) as exc:
        raise cfg.error(table, key, exc) from None


def _common(cfg: Config, tables: tuple[str, ...]) -> dict[str, Any]:
    """base, drive, options (RunOptions) and threads, chunk_size."""
    cfg.check_top((*tables, "base", "drive", "options", "charts"))
    base, drive = read_design(cfg)
    run, more = read_options(cfg, "options", _RUN_EXTRA)
    try:
        options = run_options(None, **run)
    except (TypeError, ValueError) as exc:
        raise cfg.error_at(exc, ("options",)) from None
    return {"base": base, "drive": drive, "options": options, **more}


def _study_keys(cfg: Config, keys: Mapping[str, str]) -> dict[str, Any]:
    """The [study] table: key -> "integer" | "number" | "string" |
    "strings" (a list of names) | "table" (of numbers)."""
    out: dict[str, Any] = {}
    for key, value in cfg.table("study").items():
        cfg.check_name("study", key, keys, "key")
        kind = keys[key]
        if kind == "integer":
            out[key] = cfg.integer("study", key, value)
        elif kind == "number":
            out[key] = cfg.number("study", key, value)
        elif kind == "string":
            out[key] = cfg.string("study", key, value)
        elif kind == "strings":
            if not isinstance(value, list):
                raise cfg.error("study", key, f"must be a list of names, not {value!r}")
            out[key] = [cfg.string("study", key, v) for v in value]
        else:
            if not isinstance(value, dict):
                raise cfg.error("study", key, f"must be a table, e.g. {{ k = 1.0 }}, not {value!r}")
            out[key] = {k: cfg.number("study", key, v) for k, v in value.items()}
    return out


def _chart_metrics(cfg: Config) -> list[str] | None:
    t = cfg.table("charts")
    for key in t:
        cfg.check_name("charts", key, ("metrics",), "key")
    if "metrics" not in t:
        return None
    names = t["metrics"]
    if not isinstance(names, list):
        raise cfg.error("charts", "metrics", f"must be a list of metric names, not {names!r}")
    for m in names:
        _at(cfg, "charts", "metrics", check_name, "metric", m, METRICS, "charts")
    return list(names)


def _check_study(cfg: Config, kw: Mapping[str, Any], choices: Mapping[str, tuple]) -> None:
    """The [study] values the functions would refuse, refused here at their key."""
    for key, value in kw.items():
        if key in choices:
            _at(cfg, "study", key, check_name, key, value, choices[key])
        elif key in ("n", "maxiter", "popsize"):
            _at(cfg, "study", key, check_count, key, value)


def _metric_unit(key: str) -> str | None:
    """The SI unit of metric ``key`` (a renamed one's too); None for a name
    that is no metric (check_spec then says so, with a did-you-mean)."""
    name = RENAMED.get(key, key)
    return METRICS[name].unit if name in METRICS else None


def _pair(cfg: Config, table: str, key: str, value: Any) -> tuple:
    if not isinstance(value, list) or len(value) != 2:
        raise cfg.error(table, key, f"must be a pair [a, b], not {value!r}")
    return tuple(value)


# --------------------------------------------------------------------------


def load_tolerance(path: str | os.PathLike) -> dict[str, Any]:
    """The keyword arguments of :func:`~islider_rs.tolerance` a TOML file
    describes (plus ``charts``: the metrics to chart, or None)."""
    cfg = read_config(path)
    kw = _common(cfg, ("study", "tolerances", "spec"))
    kw.update(
        _study_keys(
            cfg,
            {
                "n": "integer",
                "dist": "string",
                "method": "string",
                "seed": "integer",
                "sigmas": "number",
            },
        )
    )
    _check_study(cfg, kw, {"dist": DISTS, "method": METHODS})
    p = kw.pop("base")
    tol = {}
    for key, value in cfg.table("tolerances").items():
        if not isinstance(value, str):
            value = cfg.number("tolerances", key, value)
        tol[key] = value
        _at(cfg, "tolerances", key, tolerance_widths, p, {key: value})
    if not tol:
        raise cfg.error("tolerances", None, "must give at least one tolerance, e.g. d = 0.1e-3")
    spec = {}
    for key, value in cfg.table("spec").items():
        lo, hi = _pair(cfg, "spec", key, value)
        unit = _metric_unit(key)  # "29.95 ms" converted to the metric's unit
        lo = cfg.number("spec", key, lo) if unit is None else cfg.quantity("spec", key, lo, unit)
        hi = cfg.number("spec", key, hi) if unit is None else cfg.quantity("spec", key, hi, unit)
        spec[key] = (lo, hi)
        _at(cfg, "spec", key, check_spec, {key: (lo, hi)})
    charts = _chart_metrics(cfg)
    return {"p": p, "tolerances": tol, "spec": spec, **kw, "charts": charts, "cfg": cfg}


def load_sensitivity(path: str | os.PathLike) -> dict[str, Any]:
    """The keyword arguments of :func:`~islider_rs.sensitivity` a TOML file
    describes (plus ``charts``)."""
    cfg = read_config(path)
    kw = _common(cfg, ("study",))
    kw.pop("chunk_size", None)
    kw.update(_study_keys(cfg, {"names": "strings", "rel_step": "number", "steps": "table"}))
    p = kw.pop("base")
    return {"p": p, **kw, "charts": _chart_metrics(cfg), "cfg": cfg}


def load_optimize(path: str | os.PathLike) -> dict[str, Any]:
    """The keyword arguments of :func:`~islider_rs.optimize` a TOML file
    describes (plus ``charts``)."""
    cfg = read_config(path)
    tables = ("study", "objectives", "bounds", "constraints", "motor", "weights", "epsilon")
    kw = _common(cfg, tables)
    kw.update(
        _study_keys(
            cfg,
            {
                "n": "integer",
                "seed": "integer",
                "sampler": "string",
                "refine": "string",
                "maxiter": "integer",
                "popsize": "integer",
            },
        )
    )
    _check_study(cfg, kw, {"sampler": SPACE_FILLING, "refine": REFINE})
    objectives: dict[str, Any] = {}
    for key, value in cfg.table("objectives").items():
        if isinstance(value, list):
            value = tuple(_pair(cfg, "objectives", key, value))
        objectives[key] = value
        _at(cfg, "objectives", key, check_objectives, {key: value})
    if not objectives:
        raise cfg.error("objectives", None, 'needs a metric, e.g. dwell_right = "max"')
    bounds = {}
    for key, value in cfg.table("bounds").items():
        lo, hi = _pair(cfg, "bounds", key, value)
        bounds[key] = (cfg.number("bounds", key, lo), cfg.number("bounds", key, hi))
        _at(cfg, "bounds", key, check_bounds, {key: bounds[key]})
    if not bounds:
        raise cfg.error("bounds", None, "must give at least one parameter, e.g. d = [0.15, 0.17]")
    constraints = {}
    for key, value in cfg.table("constraints").items():
        op, bound = _pair(cfg, "constraints", key, value)
        constraints[key] = (op, cfg.number("constraints", key, bound))
        _at(cfg, "constraints", key, check_constraints, {key: constraints[key]})
    motor = None
    if cfg.table("motor"):
        fields: dict[str, Any] = {}
        for key, value in cfg.table("motor").items():
            limits = [k for k in MOTOR_LIMITS if k != "envelope"]
            cfg.check_name("motor", key, limits, "motor limit")
            fields[key] = cfg.number("motor", key, value)
        try:
            motor = MotorLimits(**fields)
        except (TypeError, ValueError) as exc:
            raise cfg.error_at(exc, ("motor",)) from None
    extra = {}
    for table in ("weights", "epsilon"):
        t = cfg.table(table)
        for key, value in t.items():
            cfg.check_name(table, key, objectives, "objective")
            t[key] = cfg.number(table, key, value)
        if t:
            extra[table] = dict(t)
    return {
        "objectives": objectives,
        "bounds": bounds,
        "constraints": constraints,
        "motor": motor,
        **kw,
        **extra,
        "charts": _chart_metrics(cfg),
        "cfg": cfg,
    }


def _run(cfg: Config, fn: Callable[..., Any], kw: Mapping[str, Any]) -> Any:
    try:
        return fn(**kw)
    except (TypeError, ValueError) as exc:
        if getattr(exc, "param", None) is None:
            raise
        raise cfg.error_at(exc, _ERROR_TABLES) from None


def _stem(config: str | os.PathLike, out: str | os.PathLike | None, suffix: str) -> Path:
    if out is None:
        return Path(config).with_suffix("")
    p = Path(out)
    return p.with_suffix("") if p.suffix == suffix else p


def run_tolerance(config, out=None, progress: bool = True) -> list[str]:
    """Run a tolerance study from TOML: the store ``<out>.zarr`` (default
    the config's name), ``<out>_summary.csv``, ``<out>_variance_share.csv``,
    ``<out>_histograms.png/.svg`` and ``<out>_variance_share.png/.svg``.
    Returns the paths written."""
    from ..charts.study_charts import tolerance_histograms, variance_share_chart

    kw = load_tolerance(config)
    cfg, charts = kw.pop("cfg"), kw.pop("charts")
    stem = _stem(config, out, ".zarr")
    stem.parent.mkdir(parents=True, exist_ok=True)
    store = str(stem) + ".zarr"
    res = _run(cfg, _tolerance(), {**kw, "store": store, "progress": progress})
    files = [store]
    res.summary.to_csv(f"{stem}_summary.csv")
    res.variance_share.to_csv(f"{stem}_variance_share.csv")
    files += [f"{stem}_summary.csv", f"{stem}_variance_share.csv"]
    files += tolerance_histograms(res, charts, out=f"{stem}_histograms")
    files += variance_share_chart(res, charts, out=f"{stem}_variance_share")
    _print_tolerance(res)
    return files


def _tolerance():
    from ..studies.tolerance import tolerance

    return tolerance


def _print_tolerance(res) -> None:
    n = res.samples.sizes["sample"]
    inside = round(res.yield_fraction * n)
    print(f"yield {res.yield_fraction:.4%} ({inside} of {n} samples inside spec)")
    for reason, count in res.failures.items():
        print(f"  outside: {reason}: {count}")
    for m in res.spec or []:
        r = res.summary.loc[m]
        print(
            f"  {m} [{METRICS[m].unit}]: mean {r['mean']:.6g}, std {r['std']:.3g}, "
            f"p1 {r['p1']:.6g}, p99 {r['p99']:.6g}"
        )


def run_sensitivity(config, out=None, progress: bool = True) -> list[str]:
    """Run a sensitivity study from TOML: ``<out>.zarr`` (derivative,
    error, elasticity, note, value; written whole and checksummed, read
    with :func:`islider_rs.open_store`), ``<out>_sensitivity.csv`` (a row per
    metric and parameter) and a tornado chart per charted metric. Returns
    the paths written."""
    import xarray as xr

    from ..charts.study_charts import tornado
    from ..store.finished import write_finished
    from ..studies.sensitivity import sensitivity

    kw = load_sensitivity(config)
    cfg, charts = kw.pop("cfg"), kw.pop("charts")
    stem = _stem(config, out, ".zarr")
    stem.parent.mkdir(parents=True, exist_ok=True)
    sen = _run(cfg, sensitivity, {**kw, "progress": progress})
    ds = xr.Dataset(
        {
            "derivative": sen.derivative,
            "error": sen.error,
            "elasticity": sen.elasticity,
            "note": sen.note,
            "value": sen.value,
        },
        attrs=sen.samples.attrs,
    )
    store = str(stem) + ".zarr"
    write_finished(store, ds)  # whole, checksummed, under the lock
    table = ds[["derivative", "error", "elasticity", "note"]].to_dataframe()
    table.to_csv(f"{stem}_sensitivity.csv")
    files = [store, f"{stem}_sensitivity.csv"]
    for m in charts or ["dwell_right", "dwell_left", "current_rms"]:
        files += tornado(sen, m, out=f"{stem}_tornado_{m}")
    n_notes = int((sen.note != "").sum())
    print(f"{sen.derivative.size - n_notes} derivatives, {n_notes} not differentiable (see note)")
    return files


def run_optimize(config, out=None, progress: bool = True) -> list[str]:
    """Run a design optimisation from TOML: ``<out>.zarr`` (the sample,
    resumable; then the groups ``front`` and ``evaluations``, each written
    under the store's lock and checksummed),
    ``<out>_front.csv``, ``<out>_best.csv`` and the front's chart. Returns
    the paths written."""
    import pandas as pd

    from ..charts.study_charts import pareto_front
    from ..store.finished import add_group
    from ..studies.optimize import optimize

    kw = load_optimize(config)
    cfg, _ = kw.pop("cfg"), kw.pop("charts")
    stem = _stem(config, out, ".zarr")
    stem.parent.mkdir(parents=True, exist_ok=True)
    store = str(stem) + ".zarr"
    opt = _run(cfg, optimize, {**kw, "store": store, "progress": progress})
    add_group(store, "front", opt.front)
    add_group(store, "evaluations", opt.evaluations)
    cols = [*opt.bounds, *opt.objectives, *opt.constraints, "stage"]
    opt.front[cols].to_dataframe().to_csv(f"{stem}_front.csv")
    pd.Series(opt.best).to_csv(f"{stem}_best.csv", header=["value"])
    files = [store, f"{stem}_front.csv", f"{stem}_best.csv"]
    if len(opt.objectives) >= 2:
        files += pareto_front(opt, out=f"{stem}_front")
    best = ", ".join(f"{k} = {opt.best[k]:.6g}" for k in (*opt.bounds, *opt.objectives))
    print(f"{opt.front.sizes['design']} designs on the front; chosen: {best}")
    return files
