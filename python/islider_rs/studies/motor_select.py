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
from .._motor import MotorLimits
from .._options import RunOptions
from .._params import Params
from .._vocab import METRICS, check_name
from ..units import to_si
from .batch import Runner
from .catalogue import MotorCatalogue
from .motor_runs import motor_options, run_candidates
from .motor_table import CRITERIA, DIM, rank, selection_table, table_dataset

if TYPE_CHECKING:  # typing.Unpack is Python >= 3.11; the annotations are never evaluated
    from typing_extensions import Unpack

    from .._options import RunOptionsKw

#: The time limit of a settled run when none is given [s].
T_END = 10.0
#: How far a pm row's mean crank speed may be from the one asked for.
SPEED_TOL = 1e-3


class Candidate(NamedTuple):
    """What one row of the table ran: the design (``gr`` = the row's
    ratio), the drive built from its motor, the motor's limits and the run
    options (a pm row's start at the crank speed included)."""

    params: Params
    drive: Any
    limits: MotorLimits
    options: RunOptions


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
            motor_options(motor, self.options, self.crank_speed),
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
    """{metric: (lo, hi)} in SI, ∓inf for an open side (None); a bound may
    be a quantity ("20 ms")."""
    if targets is None:
        return {}
    if not isinstance(targets, Mapping):
        raise TypeError(f"targets must be a mapping of metric -> (lo, hi), not {targets!r}")
    out = {}
    for name, pair in targets.items():
        name = check_name("metric", name, METRIC_NAMES, "targets")
        unit = METRICS[name].unit
        where = f"targets[{name!r}]"
        try:
            lo, hi = pair
        except (TypeError, ValueError):
            raise TypeError(f"{where} must be a pair (lo, hi) [{unit}]") from None
        bounds = []
        for side, v, open_side in (("lo", lo, -math.inf), ("hi", hi, math.inf)):
            v = open_side if v is None else to_si(v, unit, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or math.isnan(v):
                raise TypeError(f"{where} {side} must be a number [{unit}] or None, not {v!r}")
            bounds.append(float(v))
        if not bounds[0] <= bounds[1]:
            raise ValueError(f"{where}=({lo!r}, {hi!r}) must have lo <= hi")
        out[name] = (bounds[0], bounds[1])
    return out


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
    starts = [motor_options(m, opts, w) for m in motors]
    nr = len(ratios)
    gr = np.tile(np.asarray(ratios, dtype=np.float64), len(motors))
    columns = {"gr": gr}
    runner = Runner(p, None, opts, threads, chunk_size, progress)
    attrs = _attrs(p, opts, catalogue, ratios)
    st = None
    if store is not None:
        spec = _spec(p, opts, motors, drives, ratios, w)
        st = runner.open_store(store, DIM, columns, attrs, spec)
    metrics = run_candidates(runner, gr, drives, starts, nr, st)
    table = selection_table(metrics, motors, ratios, w, goals, opts, inertia_ratio_max, speed_tol)
    if store is not None:
        from ..store.finished import add_group

        add_group(os.fspath(store), "table", table_dataset(table))
    unsettled = int(((table["status"] == 0) & ~table["settled"]).sum())
    if opts.until == "settled" and unsettled:
        warnings.warn(
            f"{unsettled} of {len(table)} candidates did not settle by t_end={opts.t_end:g} s: "
            "table['settled'] is False there and they do not pass; give a longer t_end",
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
