"""islider_rs: the intermittent slider–crank mechanism of Fung, Chiang and
Chen (2009) — kinematics, dynamics by Hamilton's principle reduced to one
equation in the crank angle, motor drives, event-located RK4 — with a Rust
core, for one design precisely and for many designs at once.

All quantities are SI; angles in radians. The model is docs/model.md, the
API docs/api.md, the metrics docs/metrics.md (in the repository).
"""

from typing import TYPE_CHECKING, Any

from ._api import (
    METRIC_NAMES,
    METRIC_UNITS,
    SERIES,
    SERIES_UNITS,
    Event,
    Events,
    NoResultWarning,
    NoRevolutionWarning,
    NotSettledWarning,
    Result,
    StageModelWarning,
    cam_law,
    critical_angles,
    design_stops,
    dwell_angles,
    dwell_map,
    kinematics,
    reduced_dynamics,
    simulate,
    simulate_batch,
)
from ._core import MAX_THREADS, DesignError, UnknownNameError, __version__
from ._drives import ConstantSpeed, DcMotor, PmServo
from ._load_limits import LoadLimits, check_loads, min_cylinder_force
from ._motor import MotorLimits, check_motor, load_inertia
from ._options import RunOptions
from ._params import FIELDS, UNITS, Params
from ._vocab import (
    CHANNELS,
    CHOICES,
    METRICS,
    MOTOR_LIMITS,
    PARAMS,
    RENAMED,
    RULES,
    RUN_OPTIONS,
)
from .units import PlausibilityWarning

if TYPE_CHECKING:  # the names loaded on first use (below), for type checkers
    from . import charts, studies
    from . import sweeps as sweeps
    from .design import design_for
    from .explorer import explore
    from .store.reader import open_store
    from .studies.catalogue import MotorCatalogue
    from .studies.motor_select import select_motor
    from .studies.optimize import optimize
    from .studies.sensitivity import sensitivity
    from .studies.tolerance import tolerance
    from .sweeps.run import sweep

# loaded on first use (xarray, matplotlib): name -> (module, attribute or None)
_LAZY = {
    "sweep": ("sweeps", "sweep"),
    "design_for": ("design", "design_for"),
    "charts": ("charts", None),
    "sweeps": ("sweeps", None),
    # the verifying reader of stores (issue 27)
    "open_store": ("store.reader", "open_store"),
    # design studies (issue 11)
    "tolerance": ("studies", "tolerance"),
    "sensitivity": ("studies", "sensitivity"),
    "optimize": ("studies", "optimize"),
    "studies": ("studies", None),
    # motor and gearbox selection (issue 30)
    "MotorCatalogue": ("studies", "MotorCatalogue"),
    "select_motor": ("studies", "select_motor"),
    # the design explorer (needs panel: pip install islider_rs[explore])
    "explore": ("explorer", "explore"),
}

__all__ = [
    "CHANNELS",
    "CHOICES",
    "FIELDS",
    "MAX_THREADS",
    "METRICS",
    "METRIC_NAMES",
    "METRIC_UNITS",
    "MOTOR_LIMITS",
    "PARAMS",
    "RENAMED",
    "RULES",
    "RUN_OPTIONS",
    "SERIES",
    "SERIES_UNITS",
    "UNITS",
    "ConstantSpeed",
    "DcMotor",
    "DesignError",
    "Event",
    "Events",
    "MotorCatalogue",
    "LoadLimits",
    "MotorLimits",
    "NoResultWarning",
    "NoRevolutionWarning",
    "PlausibilityWarning",
    "NotSettledWarning",
    "StageModelWarning",
    "Params",
    "PmServo",
    "Result",
    "RunOptions",
    "UnknownNameError",
    "__version__",
    "cam_law",
    "charts",
    "check_loads",
    "check_motor",
    "min_cylinder_force",
    "critical_angles",
    "design_for",
    "design_stops",
    "dwell_angles",
    "dwell_map",
    "explore",
    "kinematics",
    "load_inertia",
    "open_store",
    "reduced_dynamics",
    "simulate",
    "simulate_batch",
    "sweep",
    # design studies (issue 11)
    "optimize",
    "sensitivity",
    "studies",
    "tolerance",
    # motor and gearbox selection (issue 30)
    "select_motor",
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        mod = importlib.import_module(f".{module}", __name__)
        value = mod if attr is None else getattr(mod, attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'islider_rs' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
