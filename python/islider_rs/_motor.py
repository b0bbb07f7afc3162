"""Motor sizing (docs/metrics.md, "Motor sizing"): the limits of a motor,
how much of them one design or a batch uses, and the load inertia
reflected to the motor shaft. The limits' table and every check are the
core's; this module only shapes the inputs and outputs."""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core
from ._api import real_array
from ._limit_columns import metric_columns, shaped_result
from ._params import Params, params_or_default
from ._vocab import MOTOR_LIMITS, Renamed, check_name
from .units import is_quantity, to_si, warn_implausible


@dataclass(frozen=True)
class MotorLimits:
    """The limits of a motor, at the motor shaft (None: not checked).

    torque_cont [N m]: continuous (rated) torque, against the RMS torque of
    the reported (settled) revolution. torque_peak [N m]: peak torque,
    against the whole run's peak (start-up included). current_cont [A],
    current_peak [A]: the same for the current. speed_max [rad/s]: against
    the reported revolution's peak speed. inertia_ratio_max [-]: largest
    J_load,max / J_motor. envelope: the torque–speed envelope as (speed
    [rad/s], torque [N m]) points, speeds increasing, linear between them,
    no torque beyond the last speed.

    Checked on construction by the core (DesignError naming the limit). A
    pint Quantity (``speed_max=Q_(3000, "rpm")``) is converted to SI; a bare
    number far outside a motor's range (``speed_max=3000``: 3000 rad/s)
    warns (``PlausibilityWarning``) naming the unit probably meant.
    """

    torque_cont: float | None = None
    torque_peak: float | None = None
    current_cont: float | None = None
    current_peak: float | None = None
    speed_max: float | None = None
    inertia_ratio_max: float | None = None
    envelope: tuple[tuple[float, float], ...] | None = None

    def __post_init__(self) -> None:
        _core.validate_motor_limits(self.to_dict())
        for name in MOTOR_LIMITS:
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, float(v))
        if self.envelope is not None:
            pts = tuple((float(s), float(t)) for s, t in self.envelope)
            object.__setattr__(self, "envelope", pts)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


_FIELDS_INIT = MotorLimits.__init__


def _unknown_limit(name: str) -> TypeError:
    """The error of a keyword MotorLimits does not take: a metric a limit
    bounds names that limit (torque_rms -> torque_cont), else the core's
    did-you-mean."""
    known = [*MOTOR_LIMITS, "envelope"]
    bounded = [lim for lim, e in MOTOR_LIMITS.items() if e.metric == name]
    if bounded:
        return TypeError(
            f"MotorLimits has no limit {name!r}: {name} is the metric the limit "
            f"{bounded[0]!r} is checked against; give MotorLimits({bounded[0]}=...) "
            f"(the limits: {', '.join(known)})"
        )
    try:
        check_name("motor limit", name, known, "MotorLimits")
    except TypeError as exc:
        return exc
    return TypeError(name)  # (not reached: name is not a limit)


@functools.wraps(_FIELDS_INIT)
def _init(self: MotorLimits, *args: Any, **kwargs: Any) -> None:
    for name in kwargs:
        if name not in MOTOR_LIMITS and name != "envelope":
            raise _unknown_limit(name)
    units = {name: e.unit for name, e in MOTOR_LIMITS.items()}
    # a pint Quantity ("3000 rpm") converted; a bare number far off warns
    kwargs = {
        k: to_si(v, units[k], k) if k in units and is_quantity(v) else v for k, v in kwargs.items()
    }
    warn_implausible({k: v for k, v in kwargs.items() if k in units}, units)
    _FIELDS_INIT(self, *args, **kwargs)


MotorLimits.__init__ = _init  # type: ignore[method-assign]  # (the dataclass's, checked)


def _run_points(r: Any) -> tuple[np.ndarray, np.ndarray]:
    """(crank speed, crank torque) at every sample of a Result: the peak
    envelope bounds the intermittent torque, start-up included."""
    return np.ascontiguousarray(r.omega), np.ascontiguousarray(r.torque)


def check_motor(metrics: Any, limits: MotorLimits, *, gr: Any = None) -> Any:
    """How much of a motor's limits a design or a batch uses.

    ``metrics``: a :class:`Result` (its metrics, and for the envelope every
    (speed, torque) sample of the run, start-up included), a dict of metric
    values (``r.metrics``), a dict of metric arrays (``simulate_batch``),
    or an xarray.Dataset (``sweep``). ``gr``: the gear ratio (a number or
    an array per design); default the Result's, else 1.

    Returns ``utilisation_<limit>`` = value at the motor shaft / limit (the
    demand over the capacity: ≤ 1 passes, 1.28 is 28 % over the limit) for
    each limit given (``utilisation_envelope``: the largest torque /
    envelope torque at that speed; for metrics alone, of the corner
    (speed_peak, torque_peak_run): the run's peak torque as if at the peak
    speed), and ``ok`` (every utilisation ≤ 1) — floats for one design,
    arrays (or DataArrays) for a batch. The columns were called
    ``margin_<limit>`` before: a dict result still reads them for one
    release, with a DeprecationWarning.
    """
    if not isinstance(limits, MotorLimits):
        raise TypeError(f"limits must be MotorLimits, not {type(limits).__name__}")
    points = None
    if hasattr(metrics, "events") and hasattr(metrics, "metrics"):
        if gr is None:
            gr = metrics.options["params"].gr
        if limits.envelope:
            points = _run_points(metrics)
    c = metric_columns(metrics)
    g = real_array("gr", 1.0 if gr is None else gr)
    try:
        g = np.ascontiguousarray(np.broadcast_to(g, c.shape).ravel())
    except ValueError:
        raise ValueError(f"gr has shape {g.shape}: one number, or one per design ({c.n})") from None
    return shaped_result(_core.check_motor(c.cols, limits.to_dict(), g, points), c, Renamed)


def load_inertia(
    p: Params | None, theta: Any, drive: Any = None, mechanism: str = "intermittent"
) -> np.ndarray:
    """J_load(θ) = (M̂(θ) − Jm gr²)/gr² [kg m²]: the mechanism's reduced mass
    without the rotor, reflected to the motor shaft, at crank angles
    ``theta`` [rad] (the stage chosen by θ). ``drive`` gives Jm (default
    the paper's DC motor; ConstantSpeed has none)."""
    from ._drives import drive_or_default

    d = drive_or_default(drive)
    jm = float(getattr(d, "jm", 0.0))
    th = real_array("theta", theta)
    flat = np.ascontiguousarray(th.ravel())
    out = _core.load_inertia(params_or_default(p).to_dict(), flat, jm, mechanism)
    return out.reshape(th.shape)
