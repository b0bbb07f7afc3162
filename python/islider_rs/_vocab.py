"""The vocabularies of islider_rs — parameters, metrics, time-series
channels, option choices and rules — read from the Rust core's tables
(one definition each, in ``rust/islider-core``). Every label, unit, long
name, help text and "unknown name" message in the package comes from here.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from . import _core
from ._core import DesignError, UnknownNameError

__all__ = [
    "ACCURACY",
    "CHANNELS",
    "CHOICES",
    "METRICS",
    "PARAMS",
    "PLAUSIBLE",
    "RULES",
    "RENAMED",
    "RUN_OPTIONS",
    "Channel",
    "DesignError",
    "Field",
    "Metric",
    "Renamed",
    "Rule",
    "RunOption",
    "UnknownNameError",
    "check_name",
    "renamed",
    "label",
    "unit",
]


@dataclass(frozen=True)
class Field:
    """A Params field: name, SI unit, long name, the paper's default."""

    name: str
    unit: str
    long_name: str
    default: float


@dataclass(frozen=True)
class Metric:
    """A metric column: name, SI unit, long name, definition (docs/metrics.md)
    and accuracy, how it converges with the step h (docs/accuracy.md):
    "events" (located events and RK4 integrals, O(h⁴): what ``tol``
    covers), "grid" (sampled at grid nodes or trapezoids, O(h²)),
    "discrete" (counts, flags, threshold choices), "exact" (none)."""

    name: str
    unit: str
    long_name: str
    definition: str
    accuracy: str


@dataclass(frozen=True)
class Channel:
    """A time-series channel: name, SI unit, long name."""

    name: str
    unit: str
    long_name: str


@dataclass(frozen=True)
class Rule:
    """A rule a design, an option or a run can break: its status code,
    name, the condition it requires (also as the comparison lhs op rhs; op
    "is" for a rule that is no comparison), what breaking it means, and
    what to change so that it holds (``fix``)."""

    code: int
    name: str
    condition: str
    text: str
    lhs: str
    op: str
    rhs: str
    fix: str


@dataclass(frozen=True)
class RunOption:
    """A run option: name, kind ("number", "choice", "flag"), unit (numbers)
    or choices, what it is, and its default (a float, a str, a bool, or
    None for an option that is off)."""

    name: str
    kind: str
    unit: str
    choices: tuple[str, ...]
    text: str
    default: Any


_V = _core.vocabulary()

#: The Params fields in order: name -> Field.
PARAMS: dict[str, Field] = {r[0]: Field(*r) for r in _V["params"]}
#: The metric columns in output order (``_avg`` variants and ``revolutions`` included).
METRICS: dict[str, Metric] = {r[0]: Metric(*r) for r in _V["metrics"]}
#: The accuracy classes of the metrics (``Metric.accuracy``): class -> what it means.
ACCURACY: dict[str, str] = dict(_V["accuracy"])
#: The time-series channels in output order.
CHANNELS: dict[str, Channel] = {r[0]: Channel(*r) for r in _V["channels"]}
#: The choices of each option: cylinder, impact, mechanism, invalid, drive.
CHOICES: dict[str, tuple[str, ...]] = {k: tuple(v) for k, v in _V["choices"].items()}
#: The rules by status code.
RULES: dict[int, Rule] = {r[0]: Rule(*r) for r in _V["rules"]}
#: The run options in order (their defaults are the core's: RunOptions' come from here).
RUN_OPTIONS: dict[str, RunOption] = {
    name: RunOption(name, kind, unit, tuple(choices), text, default)
    for name, kind, unit, choices, text, default in _V["run_options"]
}


@dataclass(frozen=True)
class MotorLimit:
    """A motor limit: name, SI unit at the motor shaft, the metric it bounds, definition."""

    name: str
    unit: str
    metric: str
    definition: str


#: The motor limits of MotorLimits, in order (docs/metrics.md, motor sizing).
MOTOR_LIMITS: dict[str, MotorLimit] = {r[0]: MotorLimit(*r) for r in _V["motor_limits"]}

#: The magnitudes a typed value can plausibly have, by kind (the core's
#: ``vocab::PLAUSIBLE``): kind -> (SI unit, the keys of that kind — "*"
#: every key of that unit, "dwell_*" a prefix —, (lo, hi), the units
#: probably meant instead). Read by :mod:`islider_rs.units`.
PLAUSIBLE: dict[str, tuple[str, tuple[str, ...], tuple[float, float], tuple[str, ...]]] = {
    kind: (unit, tuple(names), (float(lo), float(hi)), tuple(meant))
    for kind, unit, names, lo, hi, meant in _V["plausible"]
}


#: Names renamed to say what they are, old -> new (the core's list: a metric,
#: and the motor check's ``margin_<limit>`` columns, now ``utilisation_<limit>``).
#: For one release the old name still reads the new one, with a
#: DeprecationWarning (:func:`renamed`, :class:`Renamed`, :func:`check_name`).
RENAMED: dict[str, str] = dict(_V["renamed"])


def renamed(name: str, stacklevel: int = 3) -> str:
    """The current name of ``name``: itself, or the new name of a renamed
    one, with a DeprecationWarning saying the new name (the old one goes in
    the next release)."""
    new = RENAMED.get(name) if isinstance(name, str) else None
    if new is None:
        return name
    warnings.warn(
        f"{name!r} is now called {new!r} (the same value); the old name goes in the next release",
        DeprecationWarning,
        stacklevel=stacklevel,
    )
    return new


class Renamed(dict):
    """A dict of results (metrics, a motor check) that still reads a renamed
    key (:data:`RENAMED`) for one release: ``r.metrics["t_settle"]`` gives
    ``r.metrics["t_speed_2pct"]`` with a DeprecationWarning. The old names
    are not listed (iteration, ``in``, ``keys()`` show the current ones)."""

    def __missing__(self, key: str) -> Any:
        new = RENAMED.get(key) if isinstance(key, str) else None
        if new is None or not dict.__contains__(self, new):
            raise KeyError(_missing(key, self))
        return self[renamed(key)]

    def get(self, key: str, default: Any = None) -> Any:
        if dict.__contains__(self, key):
            return dict.__getitem__(self, key)
        new = RENAMED.get(key) if isinstance(key, str) else None
        if new is not None and dict.__contains__(self, new):
            return self[renamed(key)]
        return default


def _missing(key: object, known: Iterable[str]) -> str:
    """A KeyError's text: the core's one lookup's message (the closest
    known key, did-you-mean)."""
    names = [str(k) for k in known]
    try:
        _core.lookup("key", key, names, "")
    except (UnknownNameError, TypeError) as exc:
        return str(exc)
    return repr(key)


@dataclass(frozen=True)
class LoadLimit:
    """A load limit: name, SI unit, the metrics whose largest magnitude is
    its demand, definition."""

    name: str
    unit: str
    metrics: tuple[str, ...]
    definition: str


#: The load limits of LoadLimits, in order (docs/metrics.md, "Loads").
LOAD_LIMITS: dict[str, LoadLimit] = {
    r[0]: LoadLimit(r[0], r[1], tuple(r[2]), r[3]) for r in _V["load_limits"]
}


def check_name(what: str, name: object, known: Iterable[str], context: str = "") -> str:
    """``name`` if it is one of ``known``, else :class:`UnknownNameError`
    (a DesignError and a TypeError) with a did-you-mean, from the core's one
    lookup; ``what`` says what kind of name ("parameter", "metric", ...),
    ``context`` where it was given. A renamed name (:data:`RENAMED`) whose
    new name is known gives the new name, with a DeprecationWarning."""
    known = [str(k) for k in known]
    if isinstance(name, str) and RENAMED.get(name) in known:
        return renamed(name)
    return known[_core.lookup(what, name, known, context)]


def unit(name: str) -> str:
    """The SI unit of a parameter, metric or channel ('' if none)."""
    for table in (PARAMS, METRICS, CHANNELS):
        if name in table:
            return table[name].unit
    return ""


def label(name: str) -> str:
    """'right stop d [m]' for a parameter, 'dwell time at the right stop [s]'
    for a metric, 'crank speed θ̇ [rad/s]' for a channel."""
    if name in PARAMS:
        text = f"{PARAMS[name].long_name} {name}"
    elif name in METRICS:
        text = METRICS[name].long_name
    elif name in CHANNELS:
        text = CHANNELS[name].long_name
    else:
        return name
    u = unit(name)
    return f"{text} [{'-' if u == '1' else u}]"
