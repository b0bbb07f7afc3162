"""Type stubs of the compiled core (islider_rs._core). Use the package API
(islider_rs.*) rather than these low-level functions."""

from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
KERNEL: str
LANES: int
MAX_THREADS: int
__all__ = [
    "DesignError",
    "KERNEL",
    "LANES",
    "MAX_THREADS",
    "UnknownNameError",
    "__version__",
    "cam_law",
    "check_batch",
    "check_loads",
    "check_motor",
    "critical_angles",
    "cylinder_force",
    "design_stops",
    "dwell_angles",
    "dwell_map",
    "kinematics",
    "load_inertia",
    "lookup",
    "pressure_for_force",
    "record_times",
    "reduced_dynamics",
    "simulate",
    "simulate_batch",
    "validate_drive",
    "validate_load_limits",
    "validate_motor_limits",
    "validate_params",
    "validate_run_options",
    "vocabulary",
]

class DesignError(ValueError):
    param: str
    rule: int

class UnknownNameError(DesignError, TypeError): ...

_F64 = npt.NDArray[np.float64]

def vocabulary() -> dict[str, Any]: ...
def lookup(what: str, name: object, known: list[str], context: str = "") -> int: ...
def validate_params(params: dict[str, Any], mechanism: object = None) -> None: ...
def validate_drive(drive: dict[str, Any]) -> None: ...
def validate_run_options(options: dict[str, Any]) -> dict[str, Any]: ...
def validate_motor_limits(limits: dict[str, Any]) -> None: ...
def check_motor(
    metrics: dict[str, Any],
    limits: dict[str, Any],
    gr: _F64,
    points: tuple[_F64, _F64] | None = None,
) -> dict[str, Any]: ...
def load_inertia(params: dict[str, Any], theta: _F64, jm: object, mechanism: object) -> _F64: ...
def validate_load_limits(limits: dict[str, Any]) -> None: ...
def check_loads(metrics: dict[str, Any], limits: dict[str, Any], n: int) -> dict[str, Any]: ...
def cylinder_force(params: dict[str, Any]) -> float: ...
def pressure_for_force(params: dict[str, Any], force: _F64) -> _F64: ...
def critical_angles(params: dict[str, Any]) -> _F64: ...
def dwell_angles(params: dict[str, Any]) -> tuple[float, float]: ...
def design_stops(
    dwell_angle_right: object, dwell_angle_left: object, params: dict[str, Any]
) -> tuple[float, float]: ...
def kinematics(
    params: dict[str, Any], theta: _F64, mechanism: object
) -> dict[str, npt.NDArray[Any]]: ...
def cam_law(name: object, u: _F64) -> dict[str, _F64]: ...
def reduced_dynamics(
    params: dict[str, Any],
    theta: _F64,
    jm: object,
    cylinder: object,
    mechanism: object,
    stage: Any = None,
) -> dict[str, _F64]: ...
def simulate(
    params: dict[str, Any], drive: dict[str, Any], options: dict[str, Any]
) -> dict[str, Any]: ...
def simulate_batch(
    params: dict[str, Any],
    names: list[str],
    columns: list[_F64],
    drive: dict[str, Any],
    options: dict[str, Any],
    threads: object,
    invalid: object,
    record: list[str] | None,
    record_every: object,
) -> tuple[_F64, npt.NDArray[np.int32], _F64 | None]: ...
def check_batch(
    params: dict[str, Any],
    names: list[str],
    columns: list[_F64],
    drive: dict[str, Any],
    options: dict[str, Any],
    threads: Any = None,
) -> npt.NDArray[np.int32]: ...
def dwell_map(
    params: dict[str, Any],
    names: list[str],
    columns: list[_F64],
    out: tuple[_F64, _F64, npt.NDArray[np.int32]] | None = None,
) -> tuple[_F64, _F64, npt.NDArray[np.int32]]: ...
def record_times(options: dict[str, Any], every: Any) -> _F64: ...
