"""The public functions of islider_rs: thin wrappers over the Rust core that
convert arguments, check types and shape the results. No physics here."""

from __future__ import annotations

import warnings
from collections.abc import Iterator, Mapping, Sequence
from typing import TYPE_CHECKING, Any, NamedTuple, overload

import numpy as np
import numpy.typing as npt

from . import _core
from ._diagnosis import NoResultWarning as NoResultWarning  # the warnings, re-exported
from ._diagnosis import NoRevolutionWarning as NoRevolutionWarning
from ._diagnosis import NotSettledWarning as NotSettledWarning
from ._diagnosis import StageModelWarning as StageModelWarning
from ._diagnosis import batch_warnings
from ._drives import Drive, drive_spec
from ._errors import design_error, shown
from ._options import RunOptions
from ._params import Params, params_or_default
from ._vocab import CHANNELS, METRICS, Renamed, check_name
from .units import quantities_to_si

METRIC_NAMES: tuple[str, ...] = tuple(METRICS)
METRIC_UNITS: dict[str, str] = {name: m.unit for name, m in METRICS.items()}
SERIES: tuple[str, ...] = tuple(CHANNELS)
SERIES_UNITS: dict[str, str] = {name: c.unit for name, c in CHANNELS.items()}

#: A float64 array (the series, the events' times and values).
Array = npt.NDArray[np.float64]

if TYPE_CHECKING:  # typing.Unpack is Python >= 3.11; the annotations are never evaluated
    from typing_extensions import Unpack

    from ._options import SimulateKw


def _params(p: Any) -> dict[str, float]:
    if not isinstance(p, Params):
        raise TypeError(f"p must be islider_rs.Params, not {type(p).__name__}")
    return p.to_dict()


def real_array(name: str, value: Any) -> np.ndarray:
    """``value`` (array-like, any shape) as a float64 array, or TypeError
    naming ``name``; a number too large for a float is a DesignError
    (out_of_range) naming it."""
    arr = np.asarray(value)
    if arr.dtype == object:  # Python ints beyond int64, or no numbers at all
        try:
            arr = np.asarray(value, dtype=np.float64)
        except OverflowError:
            raise design_error(
                name, "out_of_range", f"{name} holds a number too large for a float"
            ) from None
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be an array of real numbers") from None
    if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
        raise TypeError(f"{name} must be an array of real numbers, not dtype {arr.dtype}")
    return arr.astype(np.float64, copy=False)


def refuse_renamed(func: str, old: Mapping[str, Any], new: Mapping[str, str]) -> None:
    """TypeError for arguments that were renamed to say their unit."""
    for name in old:
        if name in new:
            raise TypeError(
                f"{func}() takes {new[name]!r} now (the name says the unit), not {name!r}"
            )


def critical_angles(p: Params) -> np.ndarray:
    """θ1, θ2, θ3, θ4 [rad] of eqs. (1) and (5), shape (4,)."""
    return _core.critical_angles(_params(p))


def dwell_angles(p: Params) -> tuple[float, float]:
    """Crank angles [rad] spent at each stop: (2 θ1, θ3 − θ2)."""
    return _core.dwell_angles(_params(p))


def design_stops(
    dwell_angle_right: float | None = None,
    dwell_angle_left: float | None = None,
    *,
    l1: float | None = None,
    l2: float | None = None,
    l3: float | None = None,
    ls: float | None = None,
    base: Params | None = None,
    **renamed: Any,
) -> tuple[float, float]:
    """Stops (d, e) [m] that give the wanted dwell angles [rad] at the right
    and left stop: the closed-form inverse of eqs. (1) and (5).

    Lengths not given come from ``base`` (default: the paper's). Raises
    DesignError (a ValueError) when no feasible design has those dwell
    angles. (The arguments were called dwell_right, dwell_left before.)
    """
    refuse_renamed(
        "design_stops",
        renamed,
        {"dwell_right": "dwell_angle_right", "dwell_left": "dwell_angle_left"},
    )
    if renamed:
        check_name("argument", next(iter(renamed)), ["dwell_angle_right", "dwell_angle_left"])
    if dwell_angle_right is None or dwell_angle_left is None:
        raise TypeError("design_stops() needs dwell_angle_right and dwell_angle_left [rad]")
    values = params_or_default(base).to_dict()
    lengths = {k: v for k, v in (("l1", l1), ("l2", l2), ("l3", l3), ("ls", ls)) if v is not None}
    values.update(quantities_to_si(lengths, dict.fromkeys(lengths, "m")))
    angles = quantities_to_si(
        {"dwell_angle_right": dwell_angle_right, "dwell_angle_left": dwell_angle_left},
        {"dwell_angle_right": "rad", "dwell_angle_left": "rad"},
    )
    return _core.design_stops(angles["dwell_angle_right"], angles["dwell_angle_left"], values)


def kinematics(p: Params, theta: Any, mechanism: str = "intermittent") -> dict[str, np.ndarray]:
    """Kinematics at crank angles ``theta`` [rad] (array-like, any shape).

    Returns arrays of theta's shape: stage (1, 2, 3), x [m], x_p [m/rad],
    x_pp [m/rad²], x_ppp [m/rad³], phi [rad], phi_p [-], phi_pp [1/rad],
    phi_ppp [1/rad²], xd [m], xd_p [m/rad], xd_pp [m/rad²], xd_ppp [m/rad³]
    (_p = d/dθ, _pp = d²/dθ², _ppp = d³/dθ³, all analytic, of each angle's
    stage; docs/model.md §2). ``mechanism="conventional"`` gives the plain
    slider–crank (stage 3 everywhere).
    """
    th = real_array("theta", theta)
    flat = np.ascontiguousarray(th.ravel())
    out = _core.kinematics(_params(p), flat, mechanism)
    return {k: v.reshape(th.shape) for k, v in out.items()}


def cam_law(name: str, u: Any) -> dict[str, np.ndarray]:
    """A standard cam rise law, normalized: unit rise over u in [0, 1].

    ``name`` is one of ``isl.CHOICES["cam_law"]`` ("cycloidal",
    "modified_sine", "poly345"; another name is an UnknownNameError with a
    did-you-mean); ``u`` an array-like of any shape. Returns arrays of u's
    shape: s, v = ds/du, a = d²s/du², j = d³s/du³ (docs/model.md §9); for
    u < 0 the dwell before (s = 0), for u > 1 the dwell after (s = 1), with
    v = a = j = 0. A rise h over a cam angle β at speed ω gives the follower
    h s, h v ω/β, h a ω²/β², h j ω³/β³.
    """
    uu = real_array("u", u)
    flat = np.ascontiguousarray(uu.ravel())
    out = _core.cam_law(name, flat)
    return {k: v.reshape(uu.shape) for k, v in out.items()}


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
    th = real_array("theta", theta)
    flat = np.ascontiguousarray(th.ravel())
    out = _core.reduced_dynamics(_params(p), flat, jm, cylinder, mechanism, stage)
    return {k: v.reshape(th.shape) for k, v in out.items()}


def _stage_model_message(r: Result) -> str | None:
    """What failed, where and by how much, from the core's metrics (the
    verdict) and the series (where: the reported revolution's grid sample
    with the lowest stop force), or None when the model holds."""
    m = r.metrics
    if m.get("stage_model_holds") != 0.0:
        return None
    starts = r.events.t[r.events.revolution_start]
    t0, t1 = starts[-2], starts[-1]
    parts = []
    for side, stage in (("right", 1), ("left", 2)):
        low = m[f"stop_force_min_{side}"]
        if not low < 0.0:
            continue
        sel = np.flatnonzero((r.t >= t0) & (r.t <= t1) & (r.stage == stage))
        where = ""
        if sel.size:
            i = sel[np.argmin(r.f_stop[sel])]
            where = f" near t={r.t[i]:.6g} s, theta={r.theta[i] % (2 * np.pi):.6g} rad"
        parts.append(
            f"the {side} stop would have to pull on the slider with {-low:.4g} N{where} "
            f"(stop_force_min_{side}={low:.4g} N < 0)"
        )
    if not parts and r.options.get("cylinder") == "pressure":
        force = _core.cylinder_force(_params(r.options["params"]))
        need = m["cyl_force_free_max"]
        sel = np.flatnonzero((r.t >= t0) & (r.t <= t1) & (r.stage == 3))
        where = ""
        if sel.size:
            i = sel[np.argmax(np.abs(r.f_cyl[sel]))]
            where = f" near t={r.t[i]:.6g} s, theta={r.theta[i] % (2 * np.pi):.6g} rad"
        return (
            "the staged model does not hold over the reported revolution: in the free slide "
            f"the cylinder would have to take {need:.4g} N{where}, {need - force:.4g} N more "
            f"than its p·A = {force:.4g} N, so it would not stay at its free length "
            "(raise pc or the bore: isl.min_cylinder_force; docs/model.md §10)"
        )
    return (
        "the staged model does not hold over the reported revolution: "
        + "; ".join(parts)
        + ": the slider would leave the stop early, so the dwell times are not the mechanism's "
        "(a stiffer cylinder or more force on it keeps it there; docs/model.md §10)"
    )


class Event(NamedTuple):
    """One stage change: time [s], crank angle [rad], stages, θ̇ before and
    after [rad/s], energy lost [J], drive impulse [N m s] (constant speed
    only), the constraint that engages ("right_stop", "left_stop",
    "cylinder_free_length"; "none" for the conventional mechanism's
    revolution marker), the slider speed ẋ_D before and after [m/s], and
    the magnitude of the impulse the engaging constraint takes [N s]
    (docs/model.md §6); revolution_start: a forward crossing of θ4 that
    starts a revolution (the metrics' revolutions run between them)."""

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


class Events:
    """The stage changes of a run, as arrays (``ev.t``, ``ev.theta``, ...);
    iterating or indexing gives :class:`Event` tuples."""

    __slots__ = Event._fields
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

    def __init__(self, d: Mapping[str, np.ndarray]) -> None:
        for k in Event._fields:
            setattr(self, k, d[k])

    def __len__(self) -> int:
        return len(self.t)

    @overload
    def __getitem__(self, i: int) -> Event: ...
    @overload
    def __getitem__(self, i: slice) -> Events: ...
    def __getitem__(self, i: int | slice) -> Event | Events:
        if isinstance(i, slice):
            return Events({k: getattr(self, k)[i] for k in Event._fields})
        return Event(*(getattr(self, k)[i].item() for k in Event._fields))

    def __iter__(self) -> Iterator[Event]:
        return (self[i] for i in range(len(self)))

    def __repr__(self) -> str:
        return f"Events({len(self)} stage changes)"

    def to_dict(self) -> dict[str, np.ndarray]:
        return {k: getattr(self, k) for k in Event._fields}


class Result:
    """One run of :func:`simulate`.

    Time series on the grid t_k = k dt (arrays): t [s], theta [rad],
    omega [rad/s], alpha [rad/s²], stage, x [m], x_dot [m/s], x_ddot [m/s²],
    phi [rad], phi_dot [rad/s], phi_ddot [rad/s²], xd [m], xd_dot [m/s],
    xd_ddot [m/s²], torque (τa on the crank) [N m], current [A], xd_dddot [m/s³],
    and the loads [N, N m] (docs/model.md §10): f_O_x, f_O_y (the ground on the
    crank at O), f_A_x, f_A_y (the crank on rod AB at A), f_D_x, f_D_y (rod CD on
    the slider at D), f_cyl (the cylinder's axial force, + in compression),
    f_cyl_side, m_cyl (force across the axis and bending moment at the
    cylinder's telescopic joint), f_guide (+ up), f_friction (along x), f_stop
    (+ when the stop pushes; 0 in the free slide).
    ``events``: the stage changes; ``energy``: the ledger arrays kinetic,
    potential, w_motor, w_damping, w_friction, impact_loss [J] and
    ``closure`` [J]; ``metrics``: docs/model.md §7, last complete
    revolution, plus ``_avg`` over all of them and ``revolutions``.
    """

    # the series: the core's channels (isl.SERIES; tests/test_api_surface.py checks)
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
    xd_dddot: Array
    f_O_x: Array
    f_O_y: Array
    f_A_x: Array
    f_A_y: Array
    f_D_x: Array
    f_D_y: Array
    f_cyl: Array
    f_cyl_side: Array
    m_cyl: Array
    f_guide: Array
    f_friction: Array
    f_stop: Array

    def __init__(self, raw: dict[str, Any], options: dict[str, Any]) -> None:
        self._series: dict[str, np.ndarray] = raw["series"]
        for k, v in self._series.items():
            setattr(self, k, v)
        events = dict(raw["events"])
        events["constraint"] = np.asarray(events["constraint"], dtype=str)
        self.events = Events(events)
        self.energy: dict[str, Any] = raw["energy"]
        self.closure: float = raw["energy"]["closure"]
        # (a renamed metric still reads, with a DeprecationWarning: isl.RENAMED)
        self.metrics: dict[str, float] = Renamed(raw["metrics"])
        #: 0, or the code of rule no_revolution (``isl.RULES``) for a run
        #: that completed no revolution: the status a batch gives it.
        self.status: int = raw["status"]
        self.options = options

    @property
    def settled(self) -> bool:
        """Whether the reported revolution starts within settle_tol of the
        periodic orbit (``metrics["settled"] == 1``)."""
        return self.metrics["settled"] == 1.0

    def to_dict(self) -> dict[str, np.ndarray]:
        """The time series as a dict of arrays."""
        return dict(self._series)

    def to_dataframe(self) -> Any:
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


def simulate(
    p: Params,
    drive: Drive,
    t_end: float | None = None,
    dt: float | None = None,
    *,
    options: RunOptions | None = None,
    **run: Unpack[SimulateKw],
) -> Result:
    """Simulate one design from t = 0 to ``t_end`` [s] with fixed RK4 steps
    ``dt`` [s] (default 1e-4), locating every stage change (docs/model.md
    §4–7).

    drive: ConstantSpeed, DcMotor or PmServo. The run options — t_end, dt,
    cylinder ("pneumatic", "spring", "hooke", "pressure"), impact ("plastic",
    "continuous"), mechanism ("intermittent", "conventional"), theta0
    [rad], omega0 [rad/s], locate_events, until ("t_end", or "settled":
    stop once the motion is periodic, t_end then being a time limit),
    settle_tol, loads, tol — come as keywords or as ``options=RunOptions(...)``
    (keywords given override it). With until="settled" a run that has not
    settled by t_end warns (NotSettledWarning) and ``r.settled`` is False.
    A run that completes no revolution by t_end warns
    (NoRevolutionWarning, naming the fix): its per-revolution metrics are
    NaN and ``r.status`` is the code of rule ``no_revolution``.
    With loads=True the load metrics are computed (docs/metrics.md) and a
    run whose staged model does not hold (a stop would have to pull) warns
    (StageModelWarning) saying which stop, where and by how much.

    ``tol`` (e.g. 1e-7) instead of ``dt``: the step is chosen for that
    relative accuracy of the metrics of accuracy class "events" (dwell
    times, period, RMS values, impact speeds, impulses and losses;
    docs/accuracy.md); the series are those of the run at that step, and
    ``r.metrics["dt"]``, ``r.metrics["error_estimate"]`` say which step and
    how large the error is estimated to be.
    """
    opts = RunOptions.resolve(options, t_end=t_end, dt=dt, **run)
    r, said = simulate_and_warnings(p, drive, opts)
    for category, message in said:
        warnings.warn(message, category, stacklevel=2)
    return r


def simulate_and_warnings(
    p: Params | None, drive: Drive | None, opts: RunOptions
) -> tuple[Result, list[tuple[type[Warning], str]]]:
    """:func:`simulate`'s run and the warnings it gives, as (category,
    message) pairs instead of given: for a caller on a worker thread (the
    explorer's), where ``warnings.catch_warnings`` is not safe — it swaps
    the process's filters under every other thread."""
    raw = _core.simulate(_params(p), drive_spec(drive), opts.to_dict())
    r = Result(raw, {**opts.to_dict(), "drive": drive, "params": p})
    said: list[tuple[type[Warning], str]] = []
    if raw["warning"] is not None:  # the core's no_revolution, with its fix
        said.append((NoRevolutionWarning, raw["warning"]))
    elif opts.until == "settled" and not r.settled:
        said.append(
            (
                NotSettledWarning,
                f"the motion has not settled by t_end={opts.t_end:g} s "
                f"(settle_tol={opts.settle_tol:g}): the metrics are the last revolution's; "
                "give a longer t_end",
            )
        )
    msg = _stage_model_message(r)
    if msg is not None:
        said.append((StageModelWarning, msg))
    return r, said


def _design_columns(designs: Any) -> tuple[list[str], list[np.ndarray]]:
    if not isinstance(designs, Mapping):
        raise TypeError(f"designs must be a mapping of name -> array, not {type(designs).__name__}")
    names, columns = [], []
    for name, values in designs.items():
        if not isinstance(name, str):
            raise TypeError(
                f"designs: {shown(name)} is not a Params field name (a str such as 'd')"
            )
        arr = real_array(f"designs[{shown(name)}]", values)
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


def design_status(
    p: Params,
    designs: Mapping[str, Any],
    drive: Any,
    options: RunOptions,
    threads: int | None = None,
) -> np.ndarray:
    """The status (N,) int32 each design of ``designs`` would start
    :func:`simulate_batch` with, nothing integrated: 0, or the code of the
    first design-level rule it breaks (``isl.RULES[code]``; a feasible design
    can still fail while it runs). Raises as :func:`simulate_batch` does for
    a bad call (the options, the drive, threads). Ctrl-C raises
    KeyboardInterrupt."""
    names, columns = _design_columns(designs)
    return _core.check_batch(
        _params(p), names, columns, drive_spec(drive), options.to_dict(), threads
    )


def _channel_names(record: Any) -> list[str]:
    """``record`` (a channel name or names) as a list of str, or TypeError
    naming record (the core checks the names)."""
    if isinstance(record, str):
        return [record]
    if isinstance(record, Sequence) or isinstance(record, np.ndarray):
        names = list(record)
        for i, name in enumerate(names):
            if not isinstance(name, str):
                raise TypeError(f"record[{i}]={shown(name)} must be a channel name (a str)")
        return names
    raise TypeError(f"record={shown(record)} must be a channel name or a list of them (isl.SERIES)")


def simulate_batch(
    p: Params,
    designs: Mapping[str, Any],
    drive: Drive,
    t_end: float | None = None,
    dt: float | None = None,
    *,
    options: RunOptions | None = None,
    threads: int | None = None,
    invalid: str = "raise",
    record: Sequence[str] | None = None,
    record_every: int = 1,
    **run: Unpack[SimulateKw],
) -> dict[str, Any]:
    """Simulate many designs at once on a rayon pool (the GIL released).

    ``designs`` maps Params field names to arrays broadcast to one length N;
    the other fields come from ``p``. The run options are those of
    :func:`simulate` (keywords or ``options=``). Returns a dict of arrays
    (N,): every metric of :class:`Result` (``dwell_right`` ...
    ``revolutions``) and ``status`` (0 = ok, else the code of the rule the
    design breaks: ``isl.RULES[code]``; ``no_revolution`` for a run that
    completed no revolution, its run-level metrics given, a
    NoRevolutionWarning saying how many). invalid="raise" (default) raises
    DesignError naming the first bad design, its parameter and rule;
    invalid="nan" gives NaN metrics there. threads: None = all cores (or
    RAYON_NUM_THREADS), else that many (at most ``isl.MAX_THREADS``). A
    design gives bit-identical metrics here and in :func:`simulate`.
    Ctrl-C stops the designs not yet started and raises KeyboardInterrupt.
    If no design gives a result, one warning names the rule most break
    (or that none completed a revolution, or none settled) and the fix.

    Nothing per step is kept unless ``record`` names time-series channels
    (any of :data:`SERIES`): then ``out["record"][name]`` is an (N, n_out)
    array sampled every ``record_every`` steps (and at t_end), at the times
    ``out["record_t"]`` [s] — the same values :func:`simulate` gives there.

    With ``tol`` (instead of ``dt``) each design's step is chosen for that
    relative accuracy (docs/accuracy.md): ``out["dt"]`` is the step each
    design used and ``out["error_estimate"]`` its estimated relative error
    (NaN without tol), bit-identical to :func:`simulate`'s; ``record``
    needs a fixed dt.
    """
    opts = RunOptions.resolve(options, t_end=t_end, dt=dt, **run)
    names, columns = _design_columns(designs)
    rec = None if record is None else _channel_names(record)
    o = opts.to_dict()
    metrics, status, recorded = _core.simulate_batch(
        _params(p), names, columns, drive_spec(drive), o, threads, invalid, rec, record_every
    )
    out: dict[str, Any] = Renamed({name: metrics[:, i] for i, name in enumerate(METRIC_NAMES)})
    out["status"] = status
    if rec is not None:
        assert recorded is not None  # the core records the channels rec names
        out["record"] = {ch: recorded[:, j, :] for j, ch in enumerate(rec)}
        out["record_t"] = _core.record_times(o, record_every)
    for message, category in batch_warnings(
        status, out["settled"], t_end=opts.t_end, until=opts.until
    ):
        warnings.warn(message, category, stacklevel=2)
    return out
