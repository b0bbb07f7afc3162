"""Type stubs of the compiled core (islider_rs._core). Use the package API
(islider_rs.*) rather than these low-level functions."""

from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
CHANNELS: list[str]
KERNEL: str
LANES: int

class DesignError(ValueError):
    param: str
    rule: int

def param_fields() -> list[str]: ...
def param_units() -> list[str]: ...
def default_params() -> dict[str, float]: ...
def validate_params(params: dict[str, float], mechanism: str = ...) -> None: ...
def validate_drive(drive: dict[str, Any]) -> None: ...
def critical_angles(params: dict[str, float]) -> npt.NDArray[np.float64]: ...
def dwell_angles(params: dict[str, float]) -> tuple[float, float]: ...
def design_stops(
    dwell_right: float, dwell_left: float, params: dict[str, float]
) -> tuple[float, float]: ...
def kinematics(
    params: dict[str, float], theta: npt.NDArray[np.float64], mechanism: str = ...
) -> dict[str, npt.NDArray[Any]]: ...
def reduced_dynamics(
    params: dict[str, float],
    theta: npt.NDArray[np.float64],
    jm: float = ...,
    cylinder: str = ...,
    mechanism: str = ...,
    stage: int | None = ...,
) -> dict[str, npt.NDArray[np.float64]]: ...
def simulate(
    params: dict[str, float],
    drive: dict[str, Any],
    t_end: float,
    dt: float,
    cylinder: str,
    impact: str,
    mechanism: str,
    theta0: float,
    omega0: float,
    locate_events: bool = ...,
) -> dict[str, Any]: ...
def simulate_batch(
    params: dict[str, float],
    names: list[str],
    columns: list[npt.NDArray[np.float64]],
    drive: dict[str, Any],
    t_end: float,
    dt: float,
    cylinder: str,
    impact: str,
    mechanism: str,
    theta0: float,
    omega0: float,
    threads: int | None,
    invalid: str,
    record: list[str] | None = ...,
    record_every: int = ...,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32], npt.NDArray[np.float64] | None]: ...
def dwell_map(
    params: dict[str, float], names: list[str], columns: list[npt.NDArray[np.float64]]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.int32]]: ...
def record_times(t_end: float, dt: float, every: int) -> npt.NDArray[np.float64]: ...
def metric_names() -> list[str]: ...
def metric_units() -> list[str]: ...
