"""``islider select-motor CONFIG.toml``: a motor and gearbox selection
described in TOML — the design, the catalogue, the gear ratios, the crank
speed, the targets, the criterion — read through the one config reader
(one-line errors naming the file, the key and its line), run by
:func:`islider_rs.select_motor` into a resumable store, and written out:
the table as CSV, the two charts, and the table printed ranked."""

from __future__ import annotations

import math
import os
import warnings
from pathlib import Path
from typing import Any

from .._api import NotSettledWarning
from .._config import Config, read_config, read_options, read_params
from .._params import Params
from .._vocab import METRICS
from ..studies.catalogue import MotorCatalogue
from ..studies.motor_select import CRITERIA, load_catalogue
from ..studies.motors import COLUMNS

_STUDY = {
    "catalogue": "string",
    "gear_ratios": "numbers",
    "crank_speed": "quantity",
    "criterion": "string",
    "inertia_ratio_max": "number",
    "speed_tol": "number",
}
_CHARTS = {"motors": "integer", "best": "integer"}
_RUN_EXTRA = {"threads": "integer", "chunk_size": "integer"}
# where the parameter an error names is looked for, in this order
_ERROR_TABLES = ("study", "targets", "options", "base")


def _catalogue(cfg: Config, value: Any) -> MotorCatalogue:
    text = cfg.string("study", "catalogue", value)
    if text == "example":
        return MotorCatalogue.example()
    path = Path(text)
    if not path.is_absolute():
        path = Path(cfg.path).parent / path
    if not path.exists():
        raise cfg.error("study", "catalogue", f"{path}: no such file (or 'example')")
    return load_catalogue(path)


def load_selection(path: str | os.PathLike) -> dict[str, Any]:
    """The keyword arguments of :func:`~islider_rs.select_motor` a TOML
    file describes (plus ``charts``: {"motors": n, "best": n}, and ``cfg``)."""
    cfg = read_config(path)
    cfg.check_top(("study", "targets", "base", "options", "charts"))
    try:
        p = Params(**read_params(cfg, "base"))
    except (TypeError, ValueError) as exc:
        raise cfg.error_at(exc, ("base",)) from None
    kw: dict[str, Any] = {"p": p}
    study = cfg.table("study")
    for key, value in study.items():
        cfg.check_name("study", key, _STUDY, "key")
        kind = _STUDY[key]
        if key == "catalogue":
            kw[key] = _catalogue(cfg, value)
        elif kind == "numbers":
            if not isinstance(value, list):
                value = [value]
            kw[key] = [cfg.number("study", key, v) for v in value]
            for g in kw[key]:
                try:
                    Params(gr=g)  # the core's rule on gr, at this key
                except (TypeError, ValueError) as exc:
                    raise cfg.error("study", key, exc) from None
        elif kind == "quantity":
            kw[key] = cfg.quantity("study", key, value, "rad/s")
        elif kind == "number":
            kw[key] = cfg.number("study", key, value)
        else:
            kw[key] = cfg.string("study", key, value)
            if key == "criterion":
                cfg.check_name("study", key, CRITERIA, "criterion", name=value)
    if "catalogue" not in kw:
        raise cfg.error("study", None, 'needs catalogue = "motors.csv" (or "example")')
    targets: dict[str, Any] = {}
    for key, value in cfg.table("targets").items():
        cfg.check_name("targets", key, METRICS, "metric")
        if not isinstance(value, list) or len(value) != 2:
            raise cfg.error(
                "targets", key, f"must be a pair [lo, hi] (inf for none), not {value!r}"
            )
        unit = METRICS[key].unit
        lo, hi = (cfg.quantity("targets", key, v, unit) for v in value)
        targets[key] = (None if lo == -math.inf else lo, None if hi == math.inf else hi)
    if targets:
        kw["targets"] = targets
    run, more = read_options(cfg, "options", _RUN_EXTRA)
    charts = {"motors": 6, "best": 5}
    for key, value in cfg.table("charts").items():
        cfg.check_name("charts", key, _CHARTS, "key")
        charts[key] = cfg.integer("charts", key, value)
    return {**kw, **run, **more, "charts": charts, "cfg": cfg}


def _stem(config: str | os.PathLike, out: str | os.PathLike | None) -> Path:
    if out is None:
        return Path(config).with_suffix("")
    p = Path(out)
    return p.with_suffix("") if p.suffix in (".zarr", ".csv") else p


def run_selection(config, out=None, progress: bool = True) -> list[str]:
    """Run a selection from TOML: the store ``<out>.zarr`` (resumable; its
    group ``table``), ``<out>_table.csv``, ``<out>_torque_speed.png/.svg``
    and ``<out>_utilisation.png/.svg``; prints the table ranked. Returns
    the paths written."""
    from ..charts.motor_select import motor_selection, utilisation_chart
    from ..studies.motor_select import select_motor

    kw = load_selection(config)
    cfg, charts = kw.pop("cfg"), kw.pop("charts")
    stem = _stem(config, out)
    stem.parent.mkdir(parents=True, exist_ok=True)
    store = str(stem) + ".zarr"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotSettledWarning)  # said in the table's lines
            sel = select_motor(**kw, store=store, progress=progress)
    except (TypeError, ValueError) as exc:
        if getattr(exc, "param", None) is None:
            raise
        raise cfg.error_at(exc, _ERROR_TABLES) from None
    files = [store, f"{stem}_table.csv"]
    sel.table.to_csv(files[1])
    print_table(sel)
    if (sel.table["status"] == 0).any():
        files += motor_selection(sel, out=f"{stem}_torque_speed", max_motors=charts["motors"])
        files += utilisation_chart(sel, n=charts["best"], out=f"{stem}_utilisation")
    return files


def print_table(sel) -> None:
    """The candidates, passing ones first in their rank, then the others
    by their largest utilisation, one line each."""
    t = sel.table
    rest = t[~t["passes"]].sort_values("utilisation", kind="stable", na_position="last")
    n, ok = len(t), int(t["passes"].sum())
    crit = sel.criterion
    print(
        f"{n} candidates ({len(sel.catalogue)} motors x {len(sel.gear_ratios)} gear ratios), "
        f"{ok} pass"
        + (
            f"; best by {crit}: {sel.best['motor']} at gear ratio {sel.best['gr']:g}"
            if sel.best is not None
            else "; none passes"
        )
    )
    unsettled = int(((t["status"] == 0) & ~t["settled"]).sum())
    if sel.options.until == "settled" and unsettled:
        print(
            f"{unsettled} candidates did not settle by t_end = {sel.options.t_end:g} s (they do "
            "not pass; the table's settled column says which): a longer t_end may settle them"
        )
    width = max(len("motor"), *(len(str(m)) for m in t["motor"]))
    si = COLUMNS[crit][0]
    head = crit if si in ("", "1") else f"{crit} [{si}]"  # the price has no unit
    print(
        f"{'motor':<{width}}  {'ratio':>6}  {'passes':<6}  {'utilisation':>11}  "
        f"{'binding':<17}  {head:>18}  {'dwell_right':>11}  why not"
    )
    for _, r in [*sel.ranked.iterrows(), *rest.iterrows()]:
        util = "" if r["utilisation"] != r["utilisation"] else f"{r['utilisation']:.3f}"
        dwell = "" if r["dwell_right"] != r["dwell_right"] else f"{r['dwell_right'] * 1e3:.2f} ms"
        print(
            f"{r['motor']:<{width}}  {r['gr']:>4g}:1  {'yes' if r['passes'] else 'no':<6}  "
            f"{util:>11}  {r['binding']:<17}  {r[crit]:>18g}  {dwell:>11}  {r['failure']}"
        )


EXAMPLE = """\
# An islider_rs motor and gearbox selection: `islider select-motor select_motor.toml`.
# Every motor of the catalogue at every gear ratio, run to its settled motion (the
# impacts at the stops included), checked against its ratings and the targets, ranked.
# Writes select_motor.zarr (resumable), select_motor_table.csv and two charts.

[study]
catalogue = "example"        # a CSV or TOML catalogue (relative to this file), or "example":
                             # the package's ILLUSTRATIVE catalogue (not any vendor's data)
gear_ratios = [1, 2, 3, 5, 7, 10]   # gr = motor angle / crank angle (an ideal gearbox)
crank_speed = "600 rpm"      # the cycle rate the pm motors' speed loops hold
criterion = "torque_cont"    # the smallest of: torque_cont, torque_peak, current_cont,
                             # current_peak, mass, price (among the passing candidates)
inertia_ratio_max = 10.0     # load / rotor inertia, where a motor's row gives none

[targets]
# [lo, hi] in the metric's unit or with a unit; inf or -inf for an open side
dwell_right = ["19 ms", inf]     # {dwell_right}
period = [-inf, "105 ms"]        # {period}: the dc motors' cycle rate

[base]
# Params fields (default: the paper's section 5 values), SI units or with a unit.

[options]
t_end = 10.0                 # [s]: the time limit of the settled runs
until = "settled"            # "settled" (default) or "t_end"
# threads = 2                # threads per batch call (default: all cores)

[charts]
motors = 6                   # panels of the torque-speed chart
best = 5                     # candidates in the utilisation chart
"""


def example() -> str:
    """The commented example config (it runs as is, in seconds)."""

    def m(name: str) -> str:
        unit = METRICS[name].unit
        return f"{METRICS[name].long_name} [{'-' if unit == '1' else unit}]"

    return EXAMPLE.format(dwell_right=m("dwell_right"), period=m("period"))
