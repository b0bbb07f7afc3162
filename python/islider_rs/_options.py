"""The run options (docs/api.md): one frozen dataclass that ``simulate``,
``simulate_batch``, ``sweep``, ``design_for`` and the command line all pass
through, checked once, by the Rust core; and their types as keywords.

The options are the core's table (``options_table!`` in
rust/islider-core/src/options.rs: names, kinds, units, defaults, texts,
exported as :data:`islider_rs.RUN_OPTIONS`). Python adds only what a type
checker needs and cannot read from the compiled core, each option's type,
in this file: as a field of :class:`RunOptions` (the attributes; its
default is the core's, ``= CORE``) and as a key of one of the keyword
types below (the functions' keywords; a type checker derives neither from
the other). tests/test_options.py checks both against the core's table,
the types against its kinds (number: float, or float | None if it may be
off; choice: str; flag: bool).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypedDict, TypeVar

from . import _core
from ._vocab import RUN_OPTIONS, check_name
from .units import quantities_to_si

if TYPE_CHECKING:  # typing.Unpack is Python >= 3.11; the annotations are never evaluated
    from typing_extensions import Unpack

__all__ = ["DesignForKw", "RunOptions", "RunOptionsKw", "SimulateKw"]

_NUMBER_UNITS = {n: o.unit for n, o in RUN_OPTIONS.items() if o.kind == "number"}


# -- the run options as keywords (PEP 692: ``**run: Unpack[SimulateKw]``) --------
# One chain, each option in one class: design_for takes t_end and dt as
# arguments and has a tol of its own (the dwell-time tolerance [s]), simulate,
# simulate_batch and sweep take t_end and dt as arguments.


class DesignForKw(TypedDict, total=False):
    """The run options as keywords beside ``t_end``, ``dt`` and ``tol``
    (``design_for``; a new option goes here)."""

    cylinder: str
    impact: str
    mechanism: str
    theta0: float
    omega0: float
    locate_events: bool
    until: str
    settle_tol: float
    loads: bool


class SimulateKw(DesignForKw, total=False):
    """The run options as keywords beside ``t_end`` and ``dt``
    (``simulate``, ``simulate_batch``, ``sweep``)."""

    tol: float | None


class RunOptionsKw(SimulateKw, total=False):
    """Every run option as a keyword (the design studies: ``tolerance``,
    ``sensitivity``, ``optimize``; ``RunOptions.replace``). t_end and dt
    may be None, "not given", as the arguments of ``simulate``."""

    t_end: float | None
    dt: float | None


# -- the dataclass ---------------------------------------------------------------

#: The default of a :class:`RunOptions` field: the core's (``RUN_OPTIONS[name].default``).
CORE: Any = object()

_T = TypeVar("_T")


def _core_defaults(cls: type[_T]) -> type[_T]:
    """``cls`` with each field whose default is :data:`CORE` given the
    core's default instead (before ``@dataclass`` reads them)."""
    for name in cls.__annotations__:
        if cls.__dict__.get(name) is CORE:
            if name not in RUN_OPTIONS:
                raise TypeError(f"RunOptions.{name} is not a run option of the core")
            setattr(cls, name, RUN_OPTIONS[name].default)
    return cls


@dataclass(frozen=True)
@_core_defaults
class RunOptions:
    """How to run a design (SI units).

    t_end [s]: end time. dt [s]: fixed RK4 step. cylinder: "pneumatic",
    "spring" (the paper's eq. 39), "hooke" or "pressure" (pc, bore). impact: "plastic" (default)
    or "continuous". mechanism: "intermittent" or "conventional".
    theta0 [rad], omega0 [rad/s] (ignored at constant speed): the initial
    state. locate_events: land on every stage change (False steps across
    them, only to show what that costs: RK4 drops to first order).
    until: "t_end" (default: the metrics are the last complete
    revolution's) or "settled" (stop once the motion is periodic to within
    settle_tol; t_end is then a time limit). settle_tol [1]: the relative
    distance of a revolution's start state from the periodic orbit that
    counts as settled (default 1e-9). loads: compute the per-revolution load
    metrics (bearing, cylinder, guide and stop forces, ``stage_model_holds``;
    docs/metrics.md); off by default (they are NaN), since with it a batch
    runs each design on the scalar path instead of the SIMD kernel. tol [1]:
    a relative accuracy target (1e-12 to 1e-2; None, the default, is off):
    each design's step is then
    chosen for it and dt is not used — give one of dt and tol; the step
    chosen and the error estimated are the metrics ``dt`` and
    ``error_estimate`` (docs/accuracy.md). The defaults are the core's
    (``isl.RUN_OPTIONS[name].default``); t_end has none here: a run has no
    natural length.

    Checked on construction by the core, which also converts the values
    (ints to floats): a bad value raises DesignError (a ValueError) naming
    the option, a wrong type TypeError.
    """

    t_end: float
    dt: float = CORE
    cylinder: str = CORE
    impact: str = CORE
    mechanism: str = CORE
    theta0: float = CORE
    omega0: float = CORE
    locate_events: bool = CORE
    until: str = CORE
    settle_tol: float = CORE
    loads: bool = CORE
    tol: float | None = CORE

    def __post_init__(self) -> None:
        given = quantities_to_si(dict(self.__dict__), _NUMBER_UNITS)  # pint.Quantity too
        # the options as the core read them: its one conversion of the values
        for name, value in _core.validate_run_options(given).items():
            object.__setattr__(self, name, value)

    def to_dict(self) -> dict[str, Any]:
        """The options as a dict (``RunOptions(**o.to_dict())`` round-trips)."""
        return dataclasses.asdict(self)

    def replace(self, **changes: Unpack[RunOptionsKw]) -> RunOptions:
        """New options with some changed; None values are ignored (to
        switch tol off, ``dataclasses.replace(o, tol=None)``), an unknown
        name raises UnknownNameError with a did-you-mean."""
        kept = _given(dict(changes))
        return dataclasses.replace(self, **kept) if kept else self

    @classmethod
    def resolve(
        cls, options: RunOptions | None = None, **given: Unpack[RunOptionsKw]
    ) -> RunOptions:
        """The options of a call: ``options`` (if given) with the keywords
        given (not None) applied; t_end must come from one of them."""
        if options is not None and not isinstance(options, RunOptions):
            raise TypeError(f"options must be RunOptions, not {type(options).__name__}")
        if options is not None:
            return options.replace(**given)
        kept = _given(dict(given))
        if "t_end" not in kept:
            raise TypeError("t_end is required (or options=RunOptions(t_end=...))")
        return cls(**kept)


def _given(options: dict[str, Any]) -> dict[str, Any]:
    """The options given (not None); an unknown name raises UnknownNameError
    with a did-you-mean."""
    for name in options:
        check_name("run option", name, RUN_OPTIONS)
    return {k: v for k, v in options.items() if v is not None}
