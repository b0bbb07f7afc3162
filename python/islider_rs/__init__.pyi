"""Type stubs of islider_rs (SI units, angles in radians)."""

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple, overload

import numpy as np
import numpy.typing as npt
import xarray

from ._core import MAX_THREADS as MAX_THREADS
from ._core import DesignError as DesignError
from ._core import UnknownNameError as UnknownNameError
from ._motor import MotorLimits as MotorLimits
from ._motor import check_motor as check_motor
from ._motor import load_inertia as load_inertia
from ._options import RunOptions as RunOptions
from ._vocab import CHANNELS as CHANNELS
from ._vocab import CHOICES as CHOICES
from ._vocab import METRICS as METRICS
from ._vocab import MOTOR_LIMITS as MOTOR_LIMITS
from ._vocab import PARAMS as PARAMS
from ._vocab import RULES as RULES
from ._vocab import RUN_OPTIONS as RUN_OPTIONS
from .studies.results import OptimizeResult, SensitivityResult, ToleranceResult

__version__: str
FIELDS: tuple[str, ...]
UNITS: dict[str, str]
METRIC_NAMES: tuple[str, ...]
METRIC_UNITS: dict[str, str]
SERIES: tuple[str, ...]
SERIES_UNITS: dict[str, str]

Array = npt.NDArray[np.float64]

class Params:
    """Mechanism parameters [m, kg, m/s², N/m]; the paper's values by default."""

    l1: float
    l2: float
    l3: float
    ls: float
    d: float
    e: float
    m1: float
    m2: float
    m3: float
    m4: float
    ms: float
    g: float
    mu: float
    k: float
    gr: float
    def __init__(
        self,
        *,
        l1: float = ...,
        l2: float = ...,
        l3: float = ...,
        ls: float = ...,
        d: float = ...,
        e: float = ...,
        m1: float = ...,
        m2: float = ...,
        m3: float = ...,
        m4: float = ...,
        ms: float = ...,
        g: float = ...,
        mu: float = ...,
        k: float = ...,
        gr: float = ...,
    ) -> None: ...
    def replace(self, **kwargs: float) -> Params: ...
    def check(self, mechanism: str = ...) -> Params: ...
    def to_dict(self) -> dict[str, float]: ...

@dataclass(frozen=True)
class ConstantSpeed:
    omega: float = 4.0
    kt: float = 0.678
    bm: float = 0.226

@dataclass(frozen=True)
class DcMotor:
    kt: float = 0.678
    kb: float = 0.678
    ra: float = 0.4
    la: float = 0.05
    jm: float = 0.0565
    bm: float = 0.226
    vt: float = 60.0

@dataclass(frozen=True)
class PmServo:
    kt: float = 0.678
    bm: float = 0.226
    jm: float = 0.0565
    iq: float | None = None
    speed_ref: float | None = None
    kp: float | None = None
    ki: float | None = None
    iq_max: float | None = None

Drive = ConstantSpeed | DcMotor | PmServo

class Event(NamedTuple):
    t: float
    theta: float
    from_stage: int
    to_stage: int
    omega_before: float
    omega_after: float
    energy_lost: float
    impulse: float
    constraint: str
    revolution_start: bool
    slider_speed_before: float
    slider_speed_after: float
    constraint_impulse: float

class NotSettledWarning(UserWarning): ...

class Events:
    t: Array
    theta: Array
    from_stage: npt.NDArray[np.uint8]
    to_stage: npt.NDArray[np.uint8]
    omega_before: Array
    omega_after: Array
    energy_lost: Array
    impulse: Array
    constraint: npt.NDArray[np.str_]
    revolution_start: npt.NDArray[np.bool_]
    slider_speed_before: Array
    slider_speed_after: Array
    constraint_impulse: Array
    def __len__(self) -> int: ...
    @overload
    def __getitem__(self, i: int) -> Event: ...
    @overload
    def __getitem__(self, i: slice) -> Events: ...
    def __iter__(self) -> Iterator[Event]: ...
    def to_dict(self) -> dict[str, Array]: ...

class Result:
    t: Array
    theta: Array
    omega: Array
    alpha: Array
    stage: Array
    x: Array
    x_dot: Array
    x_ddot: Array
    phi: Array
    phi_dot: Array
    phi_ddot: Array
    xd: Array
    xd_dot: Array
    xd_ddot: Array
    torque: Array
    current: Array
    events: Events
    energy: dict[str, Any]
    closure: float
    metrics: dict[str, float]
    options: dict[str, Any]
    @property
    def settled(self) -> bool: ...
    def to_dict(self) -> dict[str, Array]: ...
    def to_dataframe(self) -> Any: ...

def critical_angles(p: Params) -> Array: ...
def dwell_angles(p: Params) -> tuple[float, float]: ...
def design_stops(
    dwell_angle_right: float,
    dwell_angle_left: float,
    *,
    l1: float | None = ...,
    l2: float | None = ...,
    l3: float | None = ...,
    ls: float | None = ...,
    base: Params | None = ...,
) -> tuple[float, float]: ...
def kinematics(p: Params, theta: Any, mechanism: str = ...) -> dict[str, npt.NDArray[Any]]: ...
def cam_law(name: str, u: Any) -> dict[str, Array]: ...
def reduced_dynamics(
    p: Params,
    theta: Any,
    *,
    jm: float = ...,
    cylinder: str = ...,
    mechanism: str = ...,
    stage: int | None = ...,
) -> dict[str, Array]: ...
def dwell_map(
    p: Params, designs: Mapping[str, Any], out: Mapping[str, npt.NDArray[Any]] | None = ...
) -> dict[str, npt.NDArray[Any]]: ...

# the run options (RunOptions' fields) as keywords; options=RunOptions(...) instead
def simulate(
    p: Params,
    drive: Drive,
    t_end: float | None = ...,
    dt: float | None = ...,
    *,
    options: RunOptions | None = ...,
    cylinder: str = ...,
    impact: str = ...,
    mechanism: str = ...,
    theta0: float = ...,
    omega0: float = ...,
    until: str = ...,
    settle_tol: float = ...,
    locate_events: bool = ...,
    tol: float | None = ...,
) -> Result: ...
def simulate_batch(
    p: Params,
    designs: Mapping[str, Any],
    drive: Drive,
    t_end: float | None = ...,
    dt: float | None = ...,
    *,
    options: RunOptions | None = ...,
    threads: int | None = ...,
    invalid: str = ...,
    record: Sequence[str] | None = ...,
    record_every: int = ...,
    cylinder: str = ...,
    impact: str = ...,
    mechanism: str = ...,
    theta0: float = ...,
    omega0: float = ...,
    until: str = ...,
    settle_tol: float = ...,
    tol: float | None = ...,
) -> dict[str, Any]: ...
def sweep(
    grid: Mapping[str, Any],
    base: Params | None = ...,
    drive: Drive | None = ...,
    t_end: float | None = ...,
    dt: float | None = ...,
    *,
    options: RunOptions | None = ...,
    threads: int | None = ...,
    store: str | None = ...,
    client: Any = ...,
    progress: bool = ...,
    chunk_size: int | None = ...,
    invalid: str = ...,
    cylinder: str = ...,
    impact: str = ...,
    mechanism: str = ...,
    theta0: float = ...,
    omega0: float = ...,
    until: str = ...,
    settle_tol: float = ...,
    tol: float | None = ...,
) -> xarray.Dataset: ...
def design_for(
    dwell_time_right: float,
    dwell_time_left: float,
    drive: Drive | None = ...,
    base: Params | None = ...,
    t_end: float | None = ...,
    dt: float | None = ...,
    *,
    tol: float = ...,
    options: RunOptions | None = ...,
    threads: int | None = ...,
    cylinder: str = ...,
    impact: str = ...,
    theta0: float = ...,
    omega0: float = ...,
    until: str = ...,
    settle_tol: float = ...,
) -> tuple[float, float]: ...

# design studies (issue 11): islider_rs.studies (result types: studies.results)

def tolerance(
    p: Params,
    tolerances: Mapping[str, float | str],
    n: int = ...,
    dist: str = ...,
    drive: Drive | None = ...,
    seed: Any = ...,
    spec: Mapping[str, tuple[float | None, float | None]] | None = ...,
    *,
    method: str = ...,
    sigmas: float = ...,
    options: RunOptions | None = ...,
    threads: int | None = ...,
    store: str | None = ...,
    progress: bool = ...,
    chunk_size: int | None = ...,
    t_end: float | None = ...,
    dt: float | None = ...,
    cylinder: str = ...,
    impact: str = ...,
    mechanism: str = ...,
    theta0: float = ...,
    omega0: float = ...,
    until: str = ...,
    settle_tol: float = ...,
    tol: float | None = ...,
) -> ToleranceResult:
    """Tolerance analysis: n draws around p through the batch engine."""

def sensitivity(
    p: Params,
    names: Sequence[str] | None = ...,
    drive: Drive | None = ...,
    rel_step: float = ...,
    *,
    steps: Mapping[str, float] | None = ...,
    options: RunOptions | None = ...,
    threads: int | None = ...,
    progress: bool = ...,
    t_end: float | None = ...,
    dt: float | None = ...,
    cylinder: str = ...,
    impact: str = ...,
    mechanism: str = ...,
    theta0: float = ...,
    omega0: float = ...,
    until: str = ...,
    settle_tol: float = ...,
    tol: float | None = ...,
) -> SensitivityResult:
    """∂metric/∂parameter [metric unit / parameter unit] by central differences."""

def optimize(
    objectives: Mapping[str, Any],
    bounds: Mapping[str, tuple[float, float]],
    constraints: Mapping[str, tuple[str, float]] | None = ...,
    motor: MotorLimits | None = ...,
    drive: Drive | None = ...,
    n: int = ...,
    seed: Any = ...,
    base: Params | None = ...,
    *,
    weights: Mapping[str, float] | None = ...,
    epsilon: Mapping[str, float] | None = ...,
    refine: str = ...,
    sampler: str = ...,
    maxiter: int = ...,
    popsize: int = ...,
    options: RunOptions | None = ...,
    threads: int | None = ...,
    store: str | None = ...,
    progress: bool = ...,
    chunk_size: int | None = ...,
    t_end: float | None = ...,
    dt: float | None = ...,
    cylinder: str = ...,
    impact: str = ...,
    mechanism: str = ...,
    theta0: float = ...,
    omega0: float = ...,
    until: str = ...,
    settle_tol: float = ...,
    tol: float | None = ...,
) -> OptimizeResult:
    """Multi-objective design: sample, Pareto front, scipy refinement."""

# the design explorer (needs the optional dependency panel)
def explore(p: Params | None = ...) -> Any:
    """The interactive design explorer for ``p`` (default: the paper's
    design) as a Panel layout, for display inline in Jupyter; the same app
    that ``islider explore`` serves."""
