"""islider_rs: the intermittent slider–crank mechanism of Fung, Chiang and
Chen (2009) — kinematics, dynamics by Hamilton's principle reduced to one
equation in the crank angle, motor drives, event-located RK4 — with a Rust
core, for one design precisely and for many designs at once.

All quantities are SI; angles in radians. See MODEL.md for the model.
"""

from ._api import (
    METRIC_NAMES,
    METRIC_UNITS,
    SERIES,
    SERIES_UNITS,
    Event,
    Events,
    Result,
    critical_angles,
    design_stops,
    dwell_angles,
    dwell_map,
    kinematics,
    reduced_dynamics,
    simulate,
    simulate_batch,
)
from ._core import DesignError, __version__
from ._drives import ConstantSpeed, DcMotor, PmServo
from ._params import FIELDS, UNITS, Params

__all__ = [
    "FIELDS",
    "METRIC_NAMES",
    "METRIC_UNITS",
    "SERIES",
    "SERIES_UNITS",
    "UNITS",
    "ConstantSpeed",
    "DcMotor",
    "DesignError",
    "Event",
    "Events",
    "Params",
    "PmServo",
    "Result",
    "__version__",
    "critical_angles",
    "design_stops",
    "dwell_angles",
    "dwell_map",
    "kinematics",
    "reduced_dynamics",
    "simulate",
    "simulate_batch",
]


def __getattr__(name: str):
    # sweeps, charts and design tools load on first use (xarray, matplotlib)
    # (importing the submodule binds its name here; rebind the function)
    if name == "sweep":
        from .sweeps import sweep

        globals()["sweep"] = sweep
        return sweep
    if name == "design_for":
        from .design import design_for

        globals()["design_for"] = design_for
        return design_for
    raise AttributeError(f"module 'islider_rs' has no attribute {name!r}")
