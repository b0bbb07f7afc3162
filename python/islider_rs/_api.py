"""The public functions of islider_rs: thin wrappers over the Rust core that
convert arguments, check types and shape the results. No physics here."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from . import _core
from ._drives import drive_spec
from ._params import FIELDS, Params, _real

METRIC_NAMES: tuple[str, ...] = tuple(_core.metric_names())
METRIC_UNITS: dict[str, str] = dict(zip(METRIC_NAMES, _core.metric_units(), strict=True))

_CHOICES = {
    "cylinder": ("pneumatic", "spring", "hooke"),
    "impact": ("plastic", "continuous"),
    "mechanism": ("intermittent", "conventional"),
    "invalid": ("raise", "nan"),
}


def _params(p: Any) -> dict[str, float]:
    if not isinstance(p, Params):
        raise TypeError(f"p must be islider_rs.Params, not {type(p).__name__}")
    return p.to_dict()


def _choice(name: str, value: Any) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a str, not {type(value).__name__}")
    if value not in _CHOICES[name]:
        opts = ", ".join(repr(c) for c in _CHOICES[name])
        raise ValueError(f"{name}={value!r} must be one of {opts}")
    return value


def critical_angles(p: Params) -> np.ndarray:
    """θ1, θ2, θ3, θ4 [rad] of eqs. (1) and (5), shape (4,)."""
    return _core.critical_angles(_params(p))


def dwell_angles(p: Params) -> tuple[float, float]:
    """Crank angles [rad] spent at each stop: (2 θ1, θ3 − θ2)."""
    return _core.dwell_angles(_params(p))


def design_stops(
    dwell_right: float,
    dwell_left: float,
    *,
    l1: float | None = None,
    l2: float | None = None,
    l3: float | None = None,
    ls: float | None = None,
    base: Params | None = None,
) -> tuple[float, float]:
    """Stops (d, e) [m] that give the wanted dwell angles [rad] at the right
    and left stop: the closed-form inverse of eqs. (1) and (5).

    Lengths not given come from ``base`` (default: the paper's). Raises
    ValueError when no feasible design has those dwell angles.
    """
    values = (base or Params()).to_dict()
    for name, v in (("l1", l1), ("l2", l2), ("l3", l3), ("ls", ls)):
        if v is not None:
            values[name] = _real(name, v)
    return _core.design_stops(
        _real("dwell_right", dwell_right), _real("dwell_left", dwell_left), values
    )


def kinematics(p: Params, theta: Any, mechanism: str = "intermittent") -> dict[str, np.ndarray]:
    """Kinematics at crank angles ``theta`` [rad] (array-like, any shape).

    Returns arrays of theta's shape: stage (1, 2, 3), x [m], x_p [m/rad],
    x_pp [m/rad²], phi [rad], phi_p [-], phi_pp [1/rad], xd [m], xd_p [m/rad],
    xd_pp [m/rad²] (_p = d/dθ, _pp = d²/dθ²). ``mechanism="conventional"``
    gives the plain slider–crank (stage 3 everywhere).
    """
    _choice("mechanism", mechanism)
    th = np.asarray(theta)
    if not (np.issubdtype(th.dtype, np.floating) or np.issubdtype(th.dtype, np.integer)):
        raise TypeError(f"theta must be an array of real numbers, not dtype {th.dtype}")
    flat = np.ascontiguousarray(th.ravel(), dtype=np.float64)
    out = _core.kinematics(_params(p), flat, mechanism)
    return {k: v.reshape(th.shape) for k, v in out.items()}


def reduced_dynamics(
    p: Params,
    theta: Any,
    *,
    jm: float = 0.0565,
    cylinder: str = "pneumatic",
    mechanism: str = "intermittent",
    stage: int | None = None,
) -> dict[str, np.ndarray]:
    """Reduced mass M̂ [kg m²], M̂' [kg m²/rad], V' [N m] and V [J] at
    angles ``theta`` [rad] (stage chosen by θ unless given)."""
    _choice("cylinder", cylinder)
    _choice("mechanism", mechanism)
    if stage is not None:
        if isinstance(stage, bool) or not isinstance(stage, (int, np.integer)):
            raise TypeError(f"stage must be 1, 2, 3 or None, not {type(stage).__name__}")
        if stage not in (1, 2, 3):
            raise ValueError(f"stage={stage} must be 1, 2 or 3 (or None: the stage of each θ)")
        stage = int(stage)
    th = np.asarray(theta, dtype=np.float64)
    flat = np.ascontiguousarray(th.ravel())
    out = _core.reduced_dynamics(_params(p), flat, _real("jm", jm), cylinder, mechanism, stage)
    return {k: v.reshape(th.shape) for k, v in out.items()}


class Event(NamedTuple):
    """One stage change: time [s], crank angle [rad], stages, θ̇ before and
    after [rad/s], energy lost [J], drive impulse [N m s]."""

    t: float
    theta: float
    from_stage: int
    to_stage: int
    omega_before: float
    omega_after: float
    energy_lost: float
    impulse: float


class Events:
    """The stage changes of a run, as arrays (``ev.t``, ``ev.theta``, ...);
    iterating or indexing gives :class:`Event` tuples."""

    __slots__ = Event._fields

    def __init__(self, d: Mapping[str, np.ndarray]) -> None:
        for k in Event._fields:
            setattr(self, k, d[k])

    def __len__(self) -> int:
        return len(self.t)

    def __getitem__(self, i: int) -> Event:
        return Event(*(getattr(self, k)[i].item() for k in Event._fields))

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def __repr__(self) -> str:
        return f"Events({len(self)} stage changes)"

    def to_dict(self) -> dict[str, np.ndarray]:
        return {k: getattr(self, k) for k in Event._fields}


SERIES = (
    "t theta omega alpha stage x x_dot x_ddot phi phi_dot phi_ddot xd xd_dot xd_ddot torque current"
).split()
SERIES_UNITS = dict(
    zip(
        SERIES,
        "s rad rad/s rad/s^2 1 m m/s m/s^2 rad rad/s rad/s^2 m m/s m/s^2 N*m A".split(),
        strict=True,
    )
)


class Result:
    """One run of :func:`simulate`.

    Time series on the grid t_k = k dt (arrays): t [s], theta [rad],
    omega [rad/s], alpha [rad/s²], stage, x [m], x_dot [m/s], x_ddot [m/s²],
    phi [rad], phi_dot [rad/s], phi_ddot [rad/s²], xd [m], xd_dot [m/s],
    xd_ddot [m/s²], torque (τa on the crank) [N m], current [A].
    ``events``: the stage changes; ``energy``: the ledger arrays kinetic,
    potential, w_motor, w_damping, w_friction, impact_loss [J] and
    ``closure`` [J]; ``metrics``: MODEL.md section 7, last complete
    revolution, plus ``_avg`` over all of them and ``revolutions``.
    """

    def __init__(self, raw: dict, options: dict) -> None:
        self._series: dict[str, np.ndarray] = raw["series"]
        for k, v in self._series.items():
            setattr(self, k, v)
        self.events = Events(raw["events"])
        self.energy: dict[str, Any] = raw["energy"]
        self.closure: float = raw["energy"]["closure"]
        self.metrics: dict[str, float] = raw["metrics"]
        self.options = options

    def to_dict(self) -> dict[str, np.ndarray]:
        """The time series as a dict of arrays."""
        return dict(self._series)

    def to_dataframe(self):
        """The time series as a pandas DataFrame."""
        import pandas as pd

        return pd.DataFrame(self._series)

    def __repr__(self) -> str:
        m = self.metrics
        return (
            f"Result({len(self.t)} samples, {len(self.events)} stage changes, "
            f"revolutions={int(m['revolutions'])}, dwell_right={m['dwell_right']:.6g} s, "
            f"dwell_left={m['dwell_left']:.6g} s)"
        )


def _run_options(t_end, dt, cylinder, impact, mechanism, theta0, omega0) -> dict:
    return {
        "t_end": _real("t_end", t_end),
        "dt": _real("dt", dt),
        "cylinder": _choice("cylinder", cylinder),
        "impact": _choice("impact", impact),
        "mechanism": _choice("mechanism", mechanism),
        "theta0": _real("theta0", theta0),
        "omega0": _real("omega0", omega0),
    }


def simulate(
    p: Params,
    drive: Any,
    t_end: float,
    dt: float = 1e-4,
    cylinder: str = "pneumatic",
    impact: str = "plastic",
    mechanism: str = "intermittent",
    theta0: float = 0.0,
    omega0: float = 0.0,
    locate_events: bool = True,
) -> Result:
    """Simulate one design from t = 0 to ``t_end`` [s] with fixed RK4 steps
    ``dt`` [s], locating every stage change (MODEL.md sections 4–7).

    drive: ConstantSpeed, DcMotor or PmServo. cylinder: "pneumatic",
    "spring" (the paper's eq. 39) or "hooke". impact: "plastic" (default)
    or "continuous". theta0 [rad], omega0 [rad/s] (ignored at constant
    speed). locate_events=False steps across stage changes instead of
    landing on them (only to show what that costs: RK4 drops to 1st order).
    """
    opts = _run_options(t_end, dt, cylinder, impact, mechanism, theta0, omega0)
    if not isinstance(locate_events, bool):
        raise TypeError(f"locate_events must be a bool, not {type(locate_events).__name__}")
    raw = _core.simulate(_params(p), drive_spec(drive), **opts, locate_events=locate_events)
    return Result(raw, {**opts, "drive": drive, "params": p})


def _design_columns(designs: Any) -> tuple[list[str], list[np.ndarray]]:
    if not isinstance(designs, Mapping):
        raise TypeError(f"designs must be a mapping of name -> array, not {type(designs).__name__}")
    names, columns = [], []
    for name, values in designs.items():
        if name not in FIELDS:
            raise ValueError(
                f"designs has unknown parameter {name!r}: the fields are {', '.join(FIELDS)}"
            )
        arr = np.asarray(values)
        if arr.dtype == object or not (
            np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)
        ):
            raise TypeError(f"designs[{name!r}] must be an array of real numbers")
        if arr.ndim > 1:
            raise ValueError(f"designs[{name!r}] must be 1-D (got shape {arr.shape})")
        names.append(name)
        columns.append(np.ascontiguousarray(arr.reshape(-1), dtype=np.float64))
    return names, columns


def dwell_map(
    p: Params, designs: Mapping[str, Any], out: Mapping[str, np.ndarray] | None = None
) -> dict[str, np.ndarray]:
    """Kinematic dwell angles [rad] of many designs at once (analytic, no
    integration): ``right`` = 2 θ1, ``left`` = θ3 − θ2, and ``status``
    (0 = feasible, else the code of the rule broken; NaN angles there).
    ``designs`` maps Params field names to arrays broadcast to one length.
    ``out``: a previous result of the same length to write into (no new
    allocation: repeated maps over large grids run at the core's speed)."""
    names, columns = _design_columns(designs)
    bufs = None
    if out is not None:
        try:
            bufs = (out["right"], out["left"], out["status"])
        except (KeyError, TypeError) as exc:
            raise TypeError("out must be a dict with arrays 'right', 'left', 'status'") from exc
        for name, arr, dtype in zip(
            ("right", "left", "status"), bufs, (np.float64, np.float64, np.int32), strict=True
        ):
            if not (
                isinstance(arr, np.ndarray)
                and arr.dtype == dtype
                and arr.ndim == 1
                and arr.flags.c_contiguous
                and arr.flags.writeable
            ):
                raise TypeError(
                    f"out[{name!r}] must be a writeable 1-D contiguous {np.dtype(dtype).name} array"
                )
    right, left, status = _core.dwell_map(_params(p), names, columns, bufs)
    return {"right": right, "left": left, "status": status}


def simulate_batch(
    p: Params,
    designs: Mapping[str, Any],
    drive: Any,
    t_end: float,
    dt: float = 1e-4,
    cylinder: str = "pneumatic",
    impact: str = "plastic",
    mechanism: str = "intermittent",
    theta0: float = 0.0,
    omega0: float = 0.0,
    threads: int | None = None,
    invalid: str = "raise",
    record: Sequence[str] | None = None,
    record_every: int = 1,
) -> dict[str, Any]:
    """Simulate many designs at once on a rayon pool (the GIL released).

    ``designs`` maps Params field names to arrays broadcast to one length N;
    the other fields come from ``p``. Returns a dict of arrays (N,): every
    metric of :class:`Result` (``dwell_right`` ... ``revolutions``) and
    ``status`` (0 = ok, else the code of the rule the design breaks).
    invalid="raise" (default) raises ValueError naming the first bad design,
    its parameter and rule; invalid="nan" gives NaN metrics there.
    threads: None = all cores (or RAYON_NUM_THREADS), else that many.
    A design gives bit-identical metrics here and in :func:`simulate`.
    Ctrl-C stops the designs not yet started and raises KeyboardInterrupt.

    Nothing per step is kept unless ``record`` names time-series channels
    (any of :data:`SERIES`): then ``out["record"][name]`` is an (N, n_out)
    array sampled every ``record_every`` steps (and at t_end), at the times
    ``out["record_t"]`` [s] — the same values :func:`simulate` gives there.
    """
    opts = _run_options(t_end, dt, cylinder, impact, mechanism, theta0, omega0)
    _choice("invalid", invalid)
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int)):
        raise TypeError(f"threads must be an int or None, not {type(threads).__name__}")
    if threads is not None and threads < 1:
        raise ValueError(f"threads={threads} must be >= 1 (or None for all cores)")
    names, columns = _design_columns(designs)
    rec = None
    if record is not None:
        if isinstance(record, str):
            record = [record]
        rec = list(record)
        for ch in rec:
            if not isinstance(ch, str):
                raise TypeError(f"record must be a list of channel names, not {type(ch).__name__}")
        if isinstance(record_every, bool) or not isinstance(record_every, int):
            raise TypeError(f"record_every must be an int, not {type(record_every).__name__}")
        if record_every < 1:
            raise ValueError(f"record_every={record_every} must be >= 1")
    metrics, status, recorded = _core.simulate_batch(
        _params(p),
        names,
        columns,
        drive_spec(drive),
        **opts,
        threads=threads,
        invalid=invalid,
        record=rec,
        record_every=record_every,
    )
    out: dict[str, Any] = {name: metrics[:, i] for i, name in enumerate(METRIC_NAMES)}
    out["status"] = status
    if rec is not None:
        out["record"] = {ch: recorded[:, j, :] for j, ch in enumerate(rec)}
        out["record_t"] = _core.record_times(opts["t_end"], opts["dt"], record_every)
    return out
