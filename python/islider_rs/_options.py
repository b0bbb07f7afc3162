"""The run options (docs/api.md): one frozen dataclass that ``simulate``,
``simulate_batch``, ``sweep``, ``design_for`` and the command line all pass
through, checked once, by the Rust core."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from . import _core
from ._vocab import RUN_OPTIONS, check_name
from .units import quantities_to_si

_NUMBER_UNITS = {n: o.unit for n, o in RUN_OPTIONS.items() if o.kind == "number"}


@dataclass(frozen=True)
class RunOptions:
    """How to run a design (SI units).

    t_end [s]: end time. dt [s]: fixed RK4 step. cylinder: "pneumatic",
    "spring" (the paper's eq. 39) or "hooke". impact: "plastic" (default)
    or "continuous". mechanism: "intermittent" or "conventional".
    theta0 [rad], omega0 [rad/s] (ignored at constant speed): the initial
    state. locate_events: land on every stage change (False steps across
    them, only to show what that costs: RK4 drops to first order).
    until: "t_end" (default: the metrics are the last complete
    revolution's) or "settled" (stop once the motion is periodic to within
    settle_tol; t_end is then a time limit). settle_tol [1]: the relative
    distance of a revolution's start state from the periodic orbit that
    counts as settled (default 1e-9). tol [1]: a relative accuracy target
    (1e-12 to 1e-2; None, the default, is off): each design's step is then
    chosen for it and dt is not used — give one of dt and tol; the step
    chosen and the error estimated are the metrics ``dt`` and
    ``error_estimate`` (docs/accuracy.md).

    Checked on construction by the core: a bad value raises DesignError
    (a ValueError) naming the option, a wrong type TypeError.
    """

    t_end: float
    dt: float = 1e-4
    cylinder: str = "pneumatic"
    impact: str = "plastic"
    mechanism: str = "intermittent"
    theta0: float = 0.0
    omega0: float = 0.0
    locate_events: bool = True
    until: str = "t_end"
    settle_tol: float = 1e-9
    tol: float | None = None

    def __post_init__(self) -> None:
        given = quantities_to_si(dict(self.__dict__), _NUMBER_UNITS)  # pint.Quantity too
        for name, value in given.items():
            object.__setattr__(self, name, value)
        _core.validate_run_options(self.__dict__)
        for name, opt in RUN_OPTIONS.items():
            if opt.kind == "number" and getattr(self, name) is not None:
                object.__setattr__(self, name, float(getattr(self, name)))

    def to_dict(self) -> dict[str, Any]:
        """The options as a dict (``RunOptions(**o.to_dict())`` round-trips)."""
        return dataclasses.asdict(self)

    def replace(self, **changes: Any) -> RunOptions:
        """New options with some changed; None values are ignored (to
        switch tol off, ``dataclasses.replace(o, tol=None)``), an unknown
        name raises UnknownNameError with a did-you-mean."""
        kept = _given(changes)
        return dataclasses.replace(self, **kept) if kept else self

    @classmethod
    def resolve(cls, options: RunOptions | None = None, **given: Any) -> RunOptions:
        """The options of a call: ``options`` (if given) with the keywords
        given (not None) applied; t_end must come from one of them."""
        if options is not None and not isinstance(options, RunOptions):
            raise TypeError(f"options must be RunOptions, not {type(options).__name__}")
        if options is not None:
            return options.replace(**given)
        kept = _given(given)
        if "t_end" not in kept:
            raise TypeError("t_end is required (or options=RunOptions(t_end=...))")
        return cls(**kept)


def _given(options: dict[str, Any]) -> dict[str, Any]:
    """The options given (not None); an unknown name raises UnknownNameError
    with a did-you-mean."""
    for name in options:
        check_name("run option", name, RUN_OPTIONS)
    return {k: v for k, v in options.items() if v is not None}
