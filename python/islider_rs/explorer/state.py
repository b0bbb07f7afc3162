"""The explorer's state and work, without any user interface: what the
designer set (a :class:`Setting`: the design, the drive, the run options,
the motor's limits), what one design gives (:func:`evaluate`: the settled
metrics, the motor's limits they use, the settled revolution's time
series, or the rule the design breaks), the kinematic dwell map around the
design (:func:`kinematic_grid`), a sweep around it in parts so that its
progress can be shown (:func:`sweep_around`), the stops for wanted dwell
times (:func:`find_stops`) and a sweep's files (:func:`sweep_netcdf`,
:func:`sweep_csv`).

Every number comes from the public API on the Rust core (``simulate``,
``simulate_batch`` through ``sweep``, ``dwell_map``, ``design_for``,
``check_motor``); every rule from the core's table ``RULES``. Nothing here
knows the user interface: the unit tests drive it directly.
"""

from __future__ import annotations

import math
import re
import time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import display as units
from .._api import NoRevolutionWarning, NotSettledWarning, dwell_map, simulate_and_warnings
from .._config import DRIVES
from .._core import DesignError
from .._diagnosis import diagnose
from .._motor import MotorLimits, check_motor
from .._options import RunOptions
from .._params import Params
from .._vocab import PARAMS, RULES, Rule

#: The time limit of a run [s]: a motor's start-up settles well within it
#: for the paper's design (2.84 s); the run stops once settled.
T_LIMIT = 4.0
#: The crank angles at which the drawing is shown, per revolution.
CHANNELS_SHOWN = ("omega", "current", "xd")
#: The loads panel's channels (docs/model.md §10): what the cylinder, the
#: stop and the guide carry over the settled revolution.
LOAD_CHANNELS_SHOWN = ("f_cyl", "f_stop", "f_guide")


@dataclass(frozen=True)
class Setting:
    """Everything the designer set: design (SI), drive, run options, limits."""

    params: Params
    drive: Any
    options: RunOptions
    limits: MotorLimits


def make_setting(
    params: Mapping[str, float],
    drive_kind: str,
    drive_fields: Mapping[str, float | None],
    cylinder: str,
    impact: str,
    t_limit: float = T_LIMIT,
    dt: float = 1e-4,
    limits: Mapping[str, float | None] | None = None,
) -> Setting:
    """A checked Setting from plain values (SI). The run goes until the
    motion is periodic (``until="settled"``) with ``t_limit`` [s] as the
    time limit. Raises what the core raises (DesignError naming the
    parameter and the rule, TypeError) for values it refuses."""
    if drive_kind not in DRIVES:
        raise ValueError(f"drive={drive_kind!r} must be one of {', '.join(DRIVES)}")
    p = Params(**dict(params))
    drive = DRIVES[drive_kind](**{k: v for k, v in drive_fields.items()})
    opts = RunOptions(t_end=t_limit, dt=dt, cylinder=cylinder, impact=impact, until="settled")
    given: dict[str, Any] = {k: v for k, v in (limits or {}).items() if v is not None}
    lim = MotorLimits(**given)
    return Setting(p, drive, opts, lim)


#: "e=0.1500000018": a parameter's SI value in a message of the core
# (or "l2+l3+ls = 0.18": a sum of parameters of one unit)
_NAME = "(?:" + "|".join(sorted(PARAMS, key=len, reverse=True)) + ")"
_VALUE_IN_TEXT = re.compile(
    rf"\b({_NAME}(?:[+\-−]{_NAME})*)( ?= ?)"
    r"([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)(?!\w|\.\d)"
)


def in_shown_units(text: str) -> str:
    """A message of the core with each ``name=<SI value>`` of a parameter in
    the unit the page shows and the designer types it in, to 6 significant
    digits (no float noise): "e=0.1500000018 must be < d=0.05999999552"
    -> "e=150 mm must be < d=60 mm"."""

    def one(m: re.Match) -> str:
        names = re.split("[+\\-−]", m[1])
        unit = {PARAMS[n].unit for n in names}
        given = len(unit) == 1 and re.match(
            rf" {re.escape(next(iter(unit)))}(?![\w/^²³·])", m.string[m.end() :]
        )
        if len(unit) != 1 or given:
            return m[0]  # mixed units, or a value that has its unit already
        return f"{m[1]}{m[2]}{units.show(float(m[3]), unit.pop(), digits=6)}"

    return _VALUE_IN_TEXT.sub(one, text)


def problem(exc: BaseException) -> tuple[str, Rule | None]:
    """(the message to show, the core's rule) for an error the core raised,
    its parameters' values in the page's units."""
    code = getattr(exc, "rule", None)
    rule = RULES.get(code) if isinstance(code, int) else None
    text = " ".join(str(exc).split()) or type(exc).__name__
    return in_shown_units(text), rule


@dataclass
class Evaluation:
    """What one design gives: the settled metrics, the utilisation of the
    motor's limits, the reported revolution's series — or the problem."""

    metrics: dict[str, float] = field(default_factory=dict)
    #: check_motor's utilisations (demand / limit) and ok
    utilisation: dict[str, Any] = field(default_factory=dict)
    series: dict[str, np.ndarray] = field(default_factory=dict)
    settled: bool = False
    #: what the run warns of (no revolution completed, with the fix), or None
    warning: str | None = None
    problem: str | None = None
    rule: Rule | None = None
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return self.problem is None


def reported_window(r) -> tuple[float, float]:
    """(start, end) [s] of the revolution a Result reports: between its last
    two revolution starts (a forward crossing of θ4); the whole run if it
    completed none."""
    ev = r.events
    starts = np.asarray(ev.t)[np.asarray(ev.revolution_start, dtype=bool)]
    if starts.size >= 2:
        return float(starts[-2]), float(starts[-1])
    return float(r.t[0]), float(r.t[-1])


def evaluate(setting: Setting) -> Evaluation:
    """Simulate the design to its settled motion; the metrics, the utilisation,
    the reported revolution's series (t, theta, omega, current, torque, xd,
    stage). A design the core refuses gives an Evaluation with the message
    and the rule instead."""
    t0 = time.perf_counter()
    try:
        setting.params.check()  # the stop rules, before anything runs
        # the warnings as values, not given (this runs on the server's worker
        # thread): not settled is shown as settled = no, a staged model that
        # does not hold as stage_model_holds = 0, no revolution with its fix
        opts = setting.options.replace(loads=True)  # the load metrics for the loads panel
        r, said = simulate_and_warnings(setting.params, setting.drive, opts)
    except (DesignError, ValueError, TypeError) as exc:
        text, rule = problem(exc)
        return Evaluation(problem=text, rule=rule, seconds=time.perf_counter() - t0)
    metrics = dict(r.metrics)
    used = check_motor(r, setting.limits) if _any_limit(setting.limits) else {}
    a, b = reported_window(r)
    keep = (r.t >= a) & (r.t <= b)
    series = {k: np.asarray(getattr(r, k))[keep] for k in ("t", "theta", "torque", "stage")}
    for k in (*CHANNELS_SHOWN, *LOAD_CHANNELS_SHOWN):
        series[k] = np.asarray(getattr(r, k))[keep]
    return Evaluation(
        metrics=metrics,
        utilisation=used,
        series=series,
        settled=r.settled,
        warning=next((m for c, m in said if c is NoRevolutionWarning), None),
        seconds=time.perf_counter() - t0,
    )


def _any_limit(limits: MotorLimits) -> bool:
    return any(v is not None for v in limits.to_dict().values())


def default_range(name: str, p: Params, n: int) -> np.ndarray:
    """Values of ``name`` for the kinematic map: the stops over the range
    that shows the feasibility boundaries, other fields 0.5 to 1.5 times
    the design's value (the kinematic map's ranges)."""
    from ..charts.kinematic_map import default_values

    return default_values(name, p, n)


def around(value: float, span: float, n: int) -> np.ndarray:
    """``n`` values from value·(1 − span) to value·(1 + span) (span > 0;
    0 ± span for a zero value)."""
    if not (span > 0 and math.isfinite(span)):
        raise ValueError(f"span={span!r} must be a finite fraction > 0")
    if not (isinstance(n, int) and 2 <= n <= 400):
        raise ValueError(f"n={n!r} must be an integer from 2 to 400")
    half = abs(value) * span if value != 0 else span
    return np.linspace(value - half, value + half, n)


@dataclass
class Grid:
    """A kinematic map: x and y values, the dwell angles [rad] and the rule
    codes over the grid (shape (len(y), len(x)))."""

    x: str
    y: str
    xv: np.ndarray
    yv: np.ndarray
    right: np.ndarray
    left: np.ndarray
    status: np.ndarray


def kinematic_grid(p: Params, x: str, y: str, xv: Any, yv: Any) -> Grid:
    """The core's analytic dwell angles and rule codes over x × y."""
    xv = np.asarray(xv, dtype=float)
    yv = np.asarray(yv, dtype=float)
    xx, yy = np.meshgrid(xv, yv)
    m = dwell_map(p, {x: xx.ravel(), y: yy.ravel()})
    shape = xx.shape
    return Grid(
        x,
        y,
        xv,
        yv,
        m["right"].reshape(shape),
        m["left"].reshape(shape),
        m["status"].reshape(shape),
    )


def sweep_around(
    setting: Setting,
    x: str,
    y: str,
    xv: Any,
    yv: Any,
    progress: Callable[[int, int], None] | None = None,
    parts: int = 8,
):
    """The sweep of ``setting`` over x × y (``isl.sweep``, infeasible designs
    NaN with their rule code in ``status``), run in ``parts`` slices of y so
    that ``progress(done, total)`` [designs] is called after each. Returns
    the xarray.Dataset (dims x, y) and the number of designs that did not
    settle within the time limit."""
    import xarray as xr

    from ..sweeps import sweep

    for axis, name in (("x", x), ("y", y)):
        if name not in PARAMS:
            raise ValueError(f"{axis}={name!r} must be a Params field")
    if x == y:
        raise ValueError(f"the two swept parameters must differ (both {x!r})")
    xv = np.asarray(xv, dtype=float)
    yv = np.asarray(yv, dtype=float)
    total = xv.size * yv.size
    pieces, done = [], 0
    if progress is not None:
        progress(0, total)
    for ys in np.array_split(yv, max(1, min(parts, yv.size))):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotSettledWarning)  # counted below
            warnings.simplefilter("ignore", NoRevolutionWarning)  # sweep_diagnosis
            pieces.append(
                sweep(
                    {x: xv, y: ys},
                    base=setting.params,
                    drive=setting.drive,
                    options=setting.options,
                    progress=False,
                    invalid="nan",
                )
            )
        done += xv.size * ys.size
        if progress is not None:
            progress(done, total)
    ds = xr.concat(pieces, dim=y)
    unsettled = int(((ds["status"] == 0) & (ds["settled"] != 1.0)).sum())
    return ds, unsettled


def sweep_diagnosis(ds, setting: Setting) -> str | None:
    """What went wrong across every design of a sweep (none settled, none
    completed a revolution, all refused by one rule) and the fix; None if
    some gave a result."""
    d = diagnose(
        ds["status"].values,
        ds["settled"].values,
        t_end=setting.options.t_end,
        until=setting.options.until,
    )
    return None if d is None else d.message.replace("t_end", "the time limit t_end")


def find_stops(setting: Setting, dwell_time_right: float, dwell_time_left: float):
    """(d, e) [m] whose settled dwell times are the wanted ones [s]
    (``design_for`` with the setting's drive and run options)."""
    from ..design import design_for

    return design_for(
        dwell_time_right,
        dwell_time_left,
        drive=setting.drive,
        base=setting.params,
        options=setting.options,
    )


def sweep_netcdf(ds) -> bytes:
    """A sweep as NetCDF bytes (NetCDF 3, written with SciPy)."""
    return bytes(ds.to_netcdf(engine="scipy"))


def sweep_csv(ds) -> bytes:
    """A sweep as CSV: one row per design, the swept values and every metric."""
    return ds.to_dataframe().reset_index().to_csv(index=False).encode("utf-8")
