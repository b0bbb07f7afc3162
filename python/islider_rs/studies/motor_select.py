"""select_motor(): choose the motor and the gear ratio from a catalogue —
every motor × ratio run on the batch engine (the settled motion by default,
the impacts at the stops included), each checked against its motor's
ratings by :func:`~islider_rs.check_motor` and against the designer's
targets, ranked by a stated criterion (docs/motor_selection.md).

Each motor is one drive, so each motor's ratios are one
:func:`~islider_rs.simulate_batch` call; the candidates are cut into
chunks (a progress bar over them), optionally into a resumable Zarr store
(the flat layout of :mod:`islider_rs.store`, dim ``candidate``). The
numbers are the core's; this module shapes the table and ranks it."""

from __future__ import annotations

import json
import math
import os
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from .._api import METRIC_NAMES, NotSettledWarning
from .._core import __version__
from .._drives import drive_spec
from .._motor import MotorLimits, check_motor
from .._options import RunOptions
from .._params import Params
from .._vocab import METRICS, MOTOR_LIMITS, RULES, check_name
from ..store.chunks import Block, block_size, blocks
from ..store.layouts import FlatLayout
from ..store.zarr_store import Store
from ..sweeps.chunk import run_chunk
from ..units import to_si
from .batch import Runner
from .catalogue import Motor, MotorCatalogue
from .tolerance import check_spec

if TYPE_CHECKING:  # typing.Unpack is Python >= 3.11; the annotations are never evaluated
    from typing_extensions import Unpack

    from .._options import RunOptionsKw

#: What ``criterion`` may name: catalogue columns, smaller is better.
CRITERIA = ("torque_cont", "torque_peak", "current_cont", "current_peak", "mass", "price")
#: The limits a row is checked against, in the table's order.
LIMITS = tuple(k for k in MOTOR_LIMITS)
#: The time limit of a settled run when none is given [s].
T_END = 10.0
#: How far a pm row's mean crank speed may be from the one asked for.
SPEED_TOL = 1e-3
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
    "t_settle",
)
DIM = "candidate"


class Candidate(NamedTuple):
    """What one row of the table ran: the design (``gr`` = the row's
    ratio), the drive built from its motor and the motor's limits."""

    params: Params
    drive: Any
    limits: MotorLimits


@dataclass
class MotorSelection:
    """The result of :func:`select_motor`.

    table: pandas.DataFrame, a row per (motor, gear ratio), motor-major in
    the catalogue's order (docs/motor_selection.md lists the columns):
    ``passes``, ``failure`` (why not: "" if it passes), ``binding`` (the
    limit of the largest utilisation), ``utilisation`` (that largest
    utilisation), ``utilisation_<limit>`` = demand / limit from
    :func:`~islider_rs.check_motor`, the figures (dwell times, RMS and
    peak torque and current, speeds; at the crank as the core gives them
    and at the motor shaft as ``motor_*``) and the motor's ratings.
    ranked: the passing rows, best first. best: the first of them (a
    pandas Series), None when no row passes.
    """

    table: Any
    ranked: Any
    best: Any
    criterion: str
    catalogue: MotorCatalogue
    gear_ratios: tuple[float, ...]
    crank_speed: float | None
    targets: dict[str, tuple[float, float]]
    base: Params
    options: RunOptions
    inertia_ratio_max: float | None = None
    store: str | None = None
    attrs: dict[str, Any] = field(default_factory=dict)

    def candidate(self, row: int) -> Candidate:
        """The design, drive and limits of table row ``row``: what a direct
        :func:`~islider_rs.simulate` of that motor and ratio takes."""
        r = self.table.loc[row]
        motor = self.catalogue[str(r["motor"])]
        return Candidate(
            self.base.replace(gr=float(r["gr"])),
            motor.drive(self.crank_speed),
            motor.limits(self.inertia_ratio_max),
        )

    def __repr__(self) -> str:
        n = len(self.table)
        ok = int(self.table["passes"].sum())
        best = (
            "none passes"
            if self.best is None
            else f"best by {self.criterion}: {self.best['motor']} at gear ratio {self.best['gr']:g}"
        )
        return f"MotorSelection({n} candidates, {ok} pass; {best})"


def _ratios(p: Params, gear_ratios: Any) -> tuple[float, ...]:
    if isinstance(gear_ratios, (int, float, np.integer, np.floating)):
        gear_ratios = [gear_ratios]
    try:
        values = [float(g) for g in gear_ratios]
    except (TypeError, ValueError):
        raise TypeError(f"gear_ratios must be a list of numbers, not {gear_ratios!r}") from None
    if not values:
        raise ValueError("gear_ratios must give at least one ratio")
    for g in values:
        if values.count(g) > 1:
            raise ValueError(f"gear_ratios has {g:g} more than once")
        p.replace(gr=g)  # the core's rule on gr (DesignError naming it)
    return tuple(values)


def _targets(targets: Any) -> dict[str, tuple[float, float]]:
    """{metric: (lo, hi)} in SI; a bound may be a quantity ("20 ms")."""
    if targets is None:
        return {}
    if not isinstance(targets, Mapping):
        raise TypeError(f"targets must be a mapping of metric -> (lo, hi), not {targets!r}")
    si = {}
    for name, pair in targets.items():
        check_name("metric", name, METRIC_NAMES, "targets")
        try:
            lo, hi = pair
        except (TypeError, ValueError):
            raise TypeError(f"targets[{name!r}] must be a pair (lo, hi) [{METRICS[name].unit}]")
        si[name] = tuple(
            None if v is None else to_si(v, METRICS[name].unit, name) for v in (lo, hi)
        )
    return check_spec(si)


def _criterion(criterion: Any, catalogue: MotorCatalogue) -> str:
    check_name("criterion", criterion, CRITERIA, "select_motor")
    missing = [m.name for m in catalogue if getattr(m, criterion) is None]
    if missing:
        shown = ", ".join(repr(n) for n in missing[:3]) + (" ..." if len(missing) > 3 else "")
        raise ValueError(
            f"criterion={criterion!r}: {len(missing)} motor(s) of the catalogue have no "
            f"{criterion} ({shown}); give it for every motor or choose another criterion"
        )
    return criterion


def _crank_speed(crank_speed: Any, catalogue: MotorCatalogue) -> float | None:
    pm = [m.name for m in catalogue if m.kind == "pm"]
    if crank_speed is None:
        if pm:
            raise TypeError(
                f"the catalogue has pm motors ({pm[0]!r} first): give crank_speed, the cycle "
                "rate their speed loop holds [rad/s] (e.g. crank_speed='600 rpm')"
            )
        return None
    w = to_si(crank_speed, "rad/s", "crank_speed")
    if isinstance(w, bool) or not isinstance(w, (int, float)) or not w > 0 or math.isinf(w):
        raise ValueError(f"crank_speed={crank_speed!r} must be a speed > 0 [rad/s]")
    return float(w)


def _options(options: RunOptions | None, run: dict[str, Any]) -> RunOptions:
    if options is None:
        run.setdefault("until", "settled")
        if run.get("t_end") is None:
            run["t_end"] = T_END
    return RunOptions.resolve(options, **run)


def _spec(p: Params, opts: RunOptions, motors, drives, ratios, crank_speed) -> dict[str, Any]:
    """What determines the stored numbers (compared when a store resumes):
    not the ratings, the targets or the criterion, which only judge them."""
    return {
        "islider_rs_version": __version__,
        "study": "select_motor",
        "base": {k: v for k, v in p.to_dict().items() if k != "gr"},
        "options": opts.to_dict(),
        "motors": [m.name for m in motors],
        "drives": {m.name: drive_spec(d) for m, d in zip(motors, drives, strict=True)},
        "gear_ratios": list(ratios),
        "crank_speed": crank_speed,
    }


def _attrs(p: Params, opts: RunOptions, catalogue: MotorCatalogue, ratios) -> dict[str, Any]:
    attrs: dict[str, Any] = {
        "title": f"islider_rs motor selection: {len(catalogue)} motors x {len(ratios)} gear ratios",
        "study": "select_motor",
        "islider_rs_version": __version__,
        "catalogue": catalogue.source,
        "motors": json.dumps(list(catalogue.names)),
        "gear_ratios": json.dumps(list(ratios)),
    }
    for k, v in opts.to_dict().items():
        if v is not None:
            attrs[k] = int(v) if isinstance(v, bool) else v
    for k, v in p.to_dict().items():
        if k != "gr":
            attrs[f"base_{k}"] = float(v)
    return attrs


def select_motor(
    p: Params,
    catalogue: MotorCatalogue | str | os.PathLike,
    gear_ratios: Sequence[float] | float = (1.0,),
    *,
    crank_speed: Any = None,
    targets: Mapping[str, Any] | None = None,
    criterion: str = "torque_cont",
    inertia_ratio_max: float | None = None,
    speed_tol: float = SPEED_TOL,
    options: RunOptions | None = None,
    threads: int | None = None,
    store: str | os.PathLike | None = None,
    progress: bool = True,
    chunk_size: int | None = None,
    **run: Unpack[RunOptionsKw],
) -> MotorSelection:
    """Every motor of ``catalogue`` at every ratio of ``gear_ratios`` (gr,
    motor angle / crank angle) on design ``p``, checked, ranked.

    catalogue: a :class:`MotorCatalogue`, or the path of a CSV or TOML one.
    Each dc motor runs at its rated voltage ``vt``; each pm motor under its
    PI speed loop, held at ``crank_speed`` [rad/s] (a quantity such as
    "600 rpm", the cycle rate: required when the catalogue has pm motors),
    with the row's loop settings or the defaults of :meth:`Motor.drive`.
    The run options (``options`` or keywords) default to ``until="settled"``
    with ``t_end`` = 10 s as the time limit.

    A row passes when its design is feasible (status 0), its motion has
    settled (with until="settled"), a pm row's mean crank speed is within
    ``speed_tol`` (relative) of crank_speed, every utilisation of
    :func:`~islider_rs.check_motor` against the motor's ratings is ≤ 1
    (``inertia_ratio_max`` [-] applies to motors whose row gives none), and
    every target holds: ``targets`` = {metric: (lo, hi)} [the metric's
    unit, or quantities like "20 ms"], None for an open side (e.g.
    ``{"dwell_right": ("20 ms", None)}``).

    criterion: the catalogue column to minimise among the passing rows
    (``CRITERIA``: "torque_cont" (default), "torque_peak", "current_cont",
    "current_peak", "mass", "price"; every motor must give it); ties go to
    the row of the smaller largest utilisation (more headroom), then to
    the catalogue's order.

    store: a Zarr directory the candidates' metrics are written to chunk by
    chunk (a rerun resumes; Ctrl-C keeps what finished; the ratings,
    targets and criterion may change between runs, the designs and drives
    not). progress: a tqdm bar over the candidates. threads, chunk_size: as
    :func:`islider_rs.sweep`.

    Returns a :class:`MotorSelection` (``table``, ``ranked``, ``best``).
    """
    if not isinstance(p, Params):
        raise TypeError(f"p must be islider_rs.Params, not {type(p).__name__}")
    if isinstance(catalogue, (str, os.PathLike)):
        catalogue = load_catalogue(catalogue)
    if not isinstance(catalogue, MotorCatalogue):
        raise TypeError(f"catalogue must be a MotorCatalogue, not {type(catalogue).__name__}")
    ratios = _ratios(p, gear_ratios)
    w = _crank_speed(crank_speed, catalogue)
    goals = _targets(targets)
    criterion = _criterion(criterion, catalogue)
    if inertia_ratio_max is not None:
        MotorLimits(inertia_ratio_max=inertia_ratio_max)  # the core's rule (> 0)
    if isinstance(speed_tol, bool) or not isinstance(speed_tol, (int, float)) or not speed_tol > 0:
        raise ValueError(f"speed_tol={speed_tol!r} must be a number > 0")
    opts = _options(options, dict(run))
    p.check(opts.mechanism)
    motors = list(catalogue)
    drives = [m.drive(w) for m in motors]
    nr = len(ratios)
    gr = np.tile(np.asarray(ratios, dtype=np.float64), len(motors))
    columns = {"gr": gr}
    runner = Runner(p, None, opts, threads, chunk_size, progress)
    attrs = _attrs(p, opts, catalogue, ratios)
    st = None
    if store is not None:
        spec = _spec(p, opts, motors, drives, ratios, w)
        st = runner.open_store(store, DIM, columns, attrs, spec)
    metrics = _run(runner, gr, drives, nr, st)
    if st is not None:
        from ..store.zarr_store import add_group

        table = _table(metrics, motors, ratios, w, goals, opts, inertia_ratio_max, speed_tol)
        add_group(os.fspath(store), "table", _table_dataset(table))
    else:
        table = _table(metrics, motors, ratios, w, goals, opts, inertia_ratio_max, speed_tol)
    unsettled = int(((table["status"] == 0) & ~table["settled"]).sum())
    if opts.until == "settled" and unsettled:
        warnings.warn(
            f"{unsettled} of {len(table)} candidates did not settle by t_end={opts.t_end:g} s: "
            "they do not pass (failure 'not_settled'); give a longer t_end",
            NotSettledWarning,
            stacklevel=2,
        )
    ranked = rank(table, criterion)
    return MotorSelection(
        table=table,
        ranked=ranked,
        best=None if ranked.empty else ranked.iloc[0],
        criterion=criterion,
        catalogue=catalogue,
        gear_ratios=ratios,
        crank_speed=w,
        targets=goals,
        base=p,
        options=opts,
        inertia_ratio_max=inertia_ratio_max,
        store=None if store is None else os.fspath(store),
        attrs=attrs,
    )


def load_catalogue(path: str | os.PathLike) -> MotorCatalogue:
    """A catalogue from a .csv or .toml file (by its suffix)."""
    text = os.fspath(path)
    if text.lower().endswith(".csv"):
        return MotorCatalogue.from_csv(text)
    if text.lower().endswith(".toml"):
        return MotorCatalogue.from_toml(text)
    raise ValueError(f"{text}: a catalogue is a .csv or a .toml file")


def rank(table: Any, criterion: str) -> Any:
    """The passing rows of ``table``, best first: ``criterion`` ascending,
    then the largest utilisation ascending, then the table's order."""
    ok = table[table["passes"]]
    order = np.lexsort((ok.index.to_numpy(), ok["utilisation"].to_numpy(), ok[criterion]))
    return ok.iloc[order]


# -- running ---------------------------------------------------------------------


def _run(
    runner: Runner, gr: np.ndarray, drives: list[Any], nr: int, store: Store | None
) -> dict[str, np.ndarray]:
    """Every candidate's metrics and status, (n,) each: chunk by chunk,
    each chunk one simulate_batch call per motor it holds; with a store,
    each finished chunk written there and the finished ones read back."""
    from tqdm.auto import tqdm

    n = gr.size
    out = {m: np.full(n, np.nan) for m in METRIC_NAMES}
    out["status"] = np.full(n, -1, dtype=np.int32)
    try:
        if store is None:
            todo = blocks((n,), (runner.chunk_for(n),))
        else:
            todo = []
            for block in store.blocks():
                if store.done[block].all():
                    for k, v in store.read_block(block).items():
                        out[k][block] = v
                else:
                    todo.append(block)
        bar = tqdm(
            total=n,
            initial=n - sum(block_size(b) for b in todo),
            unit="candidate",
            desc="select_motor",
            disable=not runner.progress,
            smoothing=0.1,
            dynamic_ncols=True,
        )
        try:
            for block in todo:
                res = _run_block(runner, gr, drives, nr, block)
                for k, arr in out.items():
                    arr[block] = res[k]
                if store is not None:
                    store.write(block, res)
                bar.update(block_size(block))
        finally:
            bar.close()
    finally:
        if store is not None:
            store.close()
    return out


def _run_block(
    runner: Runner, gr: np.ndarray, drives: list[Any], nr: int, block: Block
) -> dict[str, np.ndarray]:
    """One chunk: the candidates of ``block``, one call per motor."""
    a, b = block[0].start, block[0].stop
    base = runner.base.to_dict()
    pieces = []
    for i in range(a // nr, (b - 1) // nr + 1):
        lo, hi = max(a, i * nr), min(b, (i + 1) * nr)
        col = np.ascontiguousarray(gr[lo:hi])
        pieces.append(
            run_chunk(base, ("gr",), [col], drives[i], runner.options, runner.threads, "nan")
        )
    return {k: np.concatenate([pc[k] for pc in pieces]) for k in (*METRIC_NAMES, "status")}


# -- the table -------------------------------------------------------------------


def utilisations(check: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """{limit: demand / limit} from a :func:`check_motor` result: its
    ``utilisation_<limit>`` entries, or (as check_motor reports them
    today) its ``margin_<limit>`` ones, which are demand / limit."""
    out = {}
    for name in LIMITS:
        for key in (f"utilisation_{name}", f"margin_{name}"):
            if key in check:
                out[name] = np.asarray(check[key], dtype=float)
                break
    return out


def _table(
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


def _table_dataset(table: Any) -> Any:
    """The table as an xarray Dataset along ``candidate`` (strings as str)."""
    import xarray as xr

    ds = xr.Dataset.from_dataframe(table)
    for name in ("motor", "kind", "failure", "binding"):
        ds[name] = ds[name].astype(str)
    return ds
