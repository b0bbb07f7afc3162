"""The table of a motor selection (docs/motor_selection.md): a row per
(motor, gear ratio) — whether it passes and why not, the utilisation of
each limit from :func:`~islider_rs.check_motor` and the binding one, the
figures of its run, the motor's ratings — and its ranking by a criterion.
Nothing is computed here that the core does not give: the utilisations
are check_motor's, the figures the core's metrics (carried to the motor
shaft by gr where named ``motor_*``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .._motor import check_motor
from .._options import RunOptions
from .._vocab import MOTOR_LIMITS, RULES
from .motors import Motor

#: What ``criterion`` may name: catalogue columns, smaller is better.
CRITERIA = ("torque_cont", "torque_peak", "current_cont", "current_peak", "mass", "price")
#: The limits a row is checked against, in the table's order.
LIMITS = tuple(MOTOR_LIMITS)
#: The figures of each candidate, as the core gives them (at the crank).
FIGURES = (
    "omega_mean",
    "period",
    "dwell_right",
    "dwell_left",
    "torque_rms",
    "torque_peak_run",
    "current_rms",
    "current_peak_run",
    "speed_peak",
    "inertia_ratio",
    "regen_energy",
    "hit_speed_right",
    "hit_speed_left",
    "revolutions",
    "t_speed_2pct",
)
#: The table's index: one candidate (motor, gear ratio) a row.
DIM = "candidate"


def rank(table: Any, criterion: str) -> Any:
    """The passing rows of ``table``, best first: ``criterion`` ascending,
    then the largest utilisation ascending, then the table's order."""
    ok = table[table["passes"]]
    order = np.lexsort((ok.index.to_numpy(), ok["utilisation"].to_numpy(), ok[criterion]))
    return ok.iloc[order]


def utilisations(check: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """{limit: demand / limit} from a :func:`check_motor` result (its
    ``utilisation_<limit>`` entries)."""
    return {
        name: np.asarray(check[f"utilisation_{name}"], dtype=float)
        for name in LIMITS
        if f"utilisation_{name}" in check
    }


def selection_table(
    metrics: Mapping[str, np.ndarray],
    motors: Sequence[Motor],
    ratios: Sequence[float],
    crank_speed: float | None,
    targets: Mapping[str, tuple[float, float]],
    opts: RunOptions,
    inertia_ratio_max: float | None,
    speed_tol: float,
) -> Any:
    import pandas as pd

    nr = len(ratios)
    n = nr * len(motors)
    gr = np.tile(np.asarray(ratios, dtype=np.float64), len(motors))
    util = {name: np.full(n, np.nan) for name in LIMITS}
    given: set[str] = set()
    checked = np.zeros(n, dtype=bool)
    for i, motor in enumerate(motors):
        seg = slice(i * nr, (i + 1) * nr)
        part = {k: v[seg] for k, v in metrics.items() if k != "status"}
        check = check_motor(part, motor.limits(inertia_ratio_max), gr=gr[seg])
        for name, v in utilisations(check).items():
            util[name][seg] = v
            given.add(name)
        checked[seg] = np.asarray(check["ok"], dtype=bool)
    used = [name for name in LIMITS if name in given]
    status = np.asarray(metrics["status"], dtype=np.int32)
    settled = np.asarray(metrics["settled"]) == 1.0
    kind = np.repeat([m.kind for m in motors], nr)
    speed_error = np.full(n, np.nan)
    if crank_speed is not None:
        pm = kind == "pm"
        speed_error[pm] = metrics["omega_mean"][pm] / crank_speed - 1.0
    u = np.column_stack([util[name] for name in used]) if used else np.full((n, 1), np.nan)
    with np.errstate(invalid="ignore"):
        finite = np.where(np.isnan(u), -np.inf, u)
        worst = finite.max(axis=1)
        arg = finite.argmax(axis=1)
    binding = np.array([used[j] if np.isfinite(worst[k]) else "" for k, j in enumerate(arg)])
    worst = np.where(np.isfinite(worst), worst, np.nan)
    failure = np.full(n, "", dtype=object)
    for k in range(n):
        failure[k] = _failure(
            k, status, settled, opts, kind, speed_error, speed_tol, checked, binding,
            util, used, metrics, targets,
        )  # fmt: skip
    passes = failure == ""
    data: dict[str, Any] = {
        "motor": np.repeat([m.name for m in motors], nr),
        "kind": kind,
        "gr": gr,
        "passes": passes,
        "failure": failure.astype(str),
        "binding": binding,
        "utilisation": worst,
    }
    for name in used:
        data[f"utilisation_{name}"] = util[name]
    data["settled"] = settled
    data["status"] = status
    data["speed_error"] = speed_error
    for name in (*FIGURES, *(t for t in targets if t not in FIGURES)):
        data[name] = np.asarray(metrics[name], dtype=float)
    data["motor_speed_mean"] = metrics["omega_mean"] * gr
    data["motor_speed_peak"] = metrics["speed_peak"] * gr
    data["motor_torque_rms"] = metrics["torque_rms"] / gr
    data["motor_torque_peak"] = metrics["torque_peak_run"] / gr
    for name in (*CRITERIA[:4], "speed_max", "inertia_ratio_max", "mass", "price"):
        values = [getattr(m, name) for m in motors]
        if name == "inertia_ratio_max":
            values = [v if v is not None else inertia_ratio_max for v in values]
        data[name] = np.repeat(np.array([np.nan if v is None else v for v in values]), nr)
    table = pd.DataFrame(data)
    table.index.name = DIM
    return table


def _failure(k, status, settled, opts, kind, speed_error, speed_tol, checked, binding, util,
             used, metrics, targets) -> str:  # fmt: skip
    """Why candidate k does not pass ("" if it does), the first reason of:
    a rule broken, a pm row off its crank speed, not settled, the limits
    exceeded (largest utilisation first), a target missed."""
    code = int(status[k])
    if code != 0:
        return RULES[code].name if code in RULES else f"status {code}"
    if kind[k] == "pm" and not abs(speed_error[k]) <= speed_tol:
        return "crank_speed not held"
    if opts.until == "settled" and not settled[k]:
        return "not_settled"
    if not checked[k]:
        over = sorted(
            (name for name in used if not util[name][k] <= 1.0), key=lambda m: -util[m][k]
        )
        return ", ".join(over or [binding[k]]) + " over"
    for name, (lo, hi) in targets.items():
        v = metrics[name][k]
        if not v >= lo:
            return f"{name} below"
        if v > hi:
            return f"{name} above"
    return ""


def table_dataset(table: Any) -> Any:
    """The table as an xarray Dataset along ``candidate`` (strings as str)."""
    import xarray as xr

    ds = xr.Dataset.from_dataframe(table)
    for name in ("motor", "kind", "failure", "binding"):
        ds[name] = ds[name].astype(str)
    return ds
