"""Design for wanted dwell times: the stops (d, e) that make the slider rest
``dwell_time_right`` seconds at the right stop and ``dwell_time_left``
seconds at the left one.

At constant crank speed ω the dwell angles are ω times the dwell times and
:func:`islider_rs.design_stops` inverts eqs. (1) and (5) in closed form. Under
a motor the crank speed varies with the design, so the dwell times of the
simulated last complete revolution are matched by a damped Newton iteration
on the two dwell *angles* (each step one :func:`simulate_batch` call of five
designs: the point and forward/backward differences), starting from the
kinematic guess at the base design's mean speed.
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING, Any

import numpy as np

from ._api import NotSettledWarning, design_stops, refuse_renamed, simulate_batch
from ._api import dwell_angles as _core_dwell
from ._core import DesignError
from ._drives import ConstantSpeed, drive_or_default
from ._errors import design_error, shown
from ._options import RunOptions
from ._params import Params, params_or_default
from ._vocab import RULES
from .units import to_si, warn_implausible

if TYPE_CHECKING:  # typing.Unpack is Python >= 3.11; the annotations are never evaluated
    from typing_extensions import Unpack

    from ._drives import Drive
    from ._options import DesignForKw

__all__ = ["design_for"]

_MAX_ITER = 30
_STEP = 1e-5  # finite-difference step in the dwell angles [rad]


def _positive(name: str, value: Any, what: str = "dwell time") -> float:
    """A time [s] > 0 (a number, or a pint Quantity of time) as a float;
    TypeError or DesignError (not_finite, out_of_range, not_positive)
    naming ``name``."""
    if not isinstance(value, str):  # the Python API takes no text
        value = to_si(value, "s", name, plausible=False)
        warn_implausible({name: value}, {name: "s"}, stacklevel=4)  # design_for(30, 40): ms?
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.floating, np.integer)
    ):
        raise TypeError(
            f"{name} must be a real number [s] or a pint Quantity (Q_(30, 'ms')), "
            f"not {type(value).__name__}"
        )
    v = float(value)  # to_si refused an int too large for a float
    if not math.isfinite(v):
        raise design_error(name, "not_finite", f"{name}={shown(value)} must be a finite {what} [s]")
    if not v > 0:
        raise design_error(
            name, "not_positive", f"{name}={shown(value)} must be a finite {what} > 0 [s]"
        )
    return v


def design_for(
    dwell_time_right: float | None = None,
    dwell_time_left: float | None = None,
    drive: Drive | None = None,
    base: Params | None = None,
    t_end: float | None = None,
    dt: float | None = None,
    *,
    tol: float = 1e-6,
    options: RunOptions | None = None,
    threads: int | None = None,
    **run: Unpack[DesignForKw],
) -> tuple[float, float]:
    """The stops (d, e) [m] whose dwell times [s] at the right and left stop
    are ``dwell_time_right`` and ``dwell_time_left``; the other fields from
    ``base`` (default: the paper's design).

    drive (default :class:`DcMotor`): for :class:`ConstantSpeed` (ω) the
    closed form ``design_stops(ω·dwell_time_right, ω·dwell_time_left)``
    (exact, no simulation). For a motor, the dwell times of the settled
    (periodic) motion of ``simulate(..., until="settled")`` match the
    wanted ones within ``tol`` [s] at the returned (d, e). The run options
    come as keywords (t_end [s]: the time limit, default 4.0; dt,
    cylinder, impact, theta0, omega0, settle_tol) or
    ``options=RunOptions(...)``; ``until="t_end"`` designs for the last
    complete revolution before t_end instead (a start-up study). (The
    times were called dwell_right and dwell_left before.)

    Raises ValueError with the reason when no design has those dwell times
    (e.g. an angle the geometry cannot give, or a dwell longer than any
    feasible stop gives at the speed the motor reaches).
    """
    renamed = {"dwell_right": "dwell_time_right", "dwell_left": "dwell_time_left"}
    refuse_renamed("design_for", run, renamed)
    if dwell_time_right is None or dwell_time_left is None:
        raise TypeError("design_for() needs dwell_time_right and dwell_time_left [s]")
    if options is None:
        t_end = 4.0 if t_end is None else t_end
        run.setdefault("until", "settled")
    opts = RunOptions.resolve(options, t_end=t_end, dt=dt, **run)
    dwell_right, dwell_left = dwell_time_right, dwell_time_left
    tr = _positive("dwell_time_right", dwell_right)
    tl = _positive("dwell_time_left", dwell_left)
    base = params_or_default(base)
    drive = drive_or_default(drive)
    tol = _positive("tol", tol, "tolerance")
    if opts.mechanism != "intermittent":
        raise ValueError(
            f"mechanism={opts.mechanism!r}: only the intermittent mechanism has dwells to design"
        )
    wanted = np.array([tr, tl])

    if isinstance(drive, ConstantSpeed):
        w = drive.omega
        try:
            return design_stops(w * tr, w * tl, base=base)
        except DesignError as exc:
            # the dwell angle the core refuses is this dwell time's
            param = {"dwell_angle_right": "dwell_time_right", "dwell_angle_left": "dwell_time_left"}
            raise design_error(
                param.get(exc.param, exc.param),
                RULES[exc.rule].name,
                f"no design dwells dwell_time_right={tr:g} s and dwell_time_left={tl:g} s at "
                f"constant speed {w:g} rad/s: {exc}",
            ) from exc

    what = (
        f"dwell_time_right={tr:g} s and dwell_time_left={tl:g} s with the "
        f"{type(drive).__name__} given"
    )
    return _newton(base, drive, dict(options=opts, threads=threads), wanted, tol, what)


def _infeasible(a: np.ndarray, base: Params) -> DesignError | None:
    """None if the dwell angles ``a`` have stops, else the core's reason."""
    try:
        design_stops(float(a[0]), float(a[1]), base=base)
        return None
    except DesignError as exc:
        return exc


def _last_feasible(a: np.ndarray, b: np.ndarray, base: Params) -> np.ndarray:
    """The feasible point nearest ``b`` on the segment from feasible ``a``."""
    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if _infeasible(a + mid * (b - a), base) is None:
            lo = mid
        else:
            hi = mid
    return a + lo * (b - a)


def _batch(
    base: Params, designs: dict[str, Any], drive: Drive, opts: dict[str, Any]
) -> dict[str, Any]:
    """simulate_batch, its NotSettledWarning left out: _newton checks the
    design it steps from and says so in its error."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NotSettledWarning)
        return simulate_batch(base, designs, drive, **opts)


def _newton(
    base: Params,
    drive: Drive,
    opts: dict[str, Any],
    wanted: np.ndarray,
    tol: float,
    what: str,
) -> tuple[float, float]:
    """Damped Newton on the dwell angles a = (2 θ1, θ3 − θ2) for the
    simulated dwell times T(a) = wanted; the stops follow from
    design_stops(a). Each step: one batch of the point and its forward and
    backward differences."""
    t_end = opts["options"].t_end
    settled_mode = opts["options"].until == "settled"
    m0 = _batch(base, {"d": [base.d]}, drive, opts)
    w0 = float(m0["omega_mean"][0])
    if not math.isfinite(w0):
        raise ValueError(
            f"no design found for {what}: the base design completes no revolution within "
            f"t_end={t_end:g} s; increase t_end"
        )
    # the kinematic guess at the base design's mean speed, pulled back into the
    # feasible set along the way from the base design's angles if need be
    a_base = np.array(_core_dwell(base))
    a = wanted * w0
    if _infeasible(a, base) is not None:
        a = _last_feasible(a_base, a, base)

    h, edge = _STEP, 0
    best: tuple[float, float, np.ndarray] | None = None  # (d, e, residual) of the best step
    for _ in range(_MAX_ITER):
        trial = [a, a + (h, 0), a - (h, 0), a + (0, h), a - (0, h)]
        pts = [t for t in trial if _infeasible(t, base) is None]
        stops = [design_stops(float(t[0]), float(t[1]), base=base) for t in pts]
        m = _batch(base, {"d": [s[0] for s in stops], "e": [s[1] for s in stops]}, drive, opts)
        got = {
            tuple(t): (np.array([m["dwell_right"][i], m["dwell_left"][i]]), m["revolutions"][i])
            for i, t in enumerate(pts)
        }
        d0, e0 = stops[0]
        f0, rev0 = got[tuple(a)]
        if settled_mode and m["settled"][0] != 1.0:
            raise ValueError(
                f"no design found for {what}: the design d={d0:.6g}, e={e0:.6g} m has not "
                f"settled by t_end={t_end:g} s; increase t_end"
            )
        if not np.isfinite(f0).all():
            raise ValueError(
                f"no design found for {what}: the design d={d0:.6g}, e={e0:.6g} m completes "
                f"no revolution within t_end={t_end:g} s; increase t_end"
            )
        resid = f0 - wanted
        if best is None or np.abs(resid).max() < np.abs(best[2]).max():
            best = (d0, e0, resid)
        if np.abs(resid).max() <= tol:
            return float(d0), float(e0)
        jac = np.empty((2, 2))
        for j, (fwd, bwd) in enumerate(((trial[1], trial[2]), (trial[3], trial[4]))):
            # central where possible; one-sided where a side is infeasible or
            # completes a different number of revolutions (the last one differs)
            cols = [
                sign * (got[tuple(t)][0] - f0) / h
                for t, sign in ((fwd, 1.0), (bwd, -1.0))
                if tuple(t) in got and (settled_mode or got[tuple(t)][1] == rev0)
            ]
            if not cols:
                raise ValueError(
                    f"no design found for {what}: the dwell times jump near d={d0:.6g}, "
                    f"e={e0:.6g} m (the number of complete revolutions within "
                    f"t_end={t_end:g} s changes); increase t_end"
                )
            jac[:, j] = np.mean(cols, axis=0)
        try:
            step = np.linalg.solve(jac, -resid)
        except np.linalg.LinAlgError:
            raise ValueError(
                f"no design found for {what}: the dwell times do not change with the stops "
                f"near d={d0:.6g}, e={e0:.6g} m"
            ) from None
        cand = a + step
        reason = _infeasible(cand, base)
        if reason is not None:  # stop at the edge of the feasible designs
            edge += 1
            if edge >= 3:
                bd, be, br = best
                raise ValueError(
                    f"no design gives {what}: the nearest feasible design, d={bd:.6g}, "
                    f"e={be:.6g} m, dwells {br[0] + wanted[0]:.6g} s and "
                    f"{br[1] + wanted[1]:.6g} s, and going on breaks a rule: {reason}"
                )
            cand = _last_feasible(a, cand, base)
        a = cand
    assert best is not None  # set by the first step
    bd, be, br = best
    raise ValueError(
        f"no design found for {what} within tol={tol:g} s after {_MAX_ITER} steps: the best, "
        f"d={bd:.6g}, e={be:.6g} m, misses by {np.abs(br).max():.3g} s "
        f"(is t_end={t_end:g} s long enough for the start-up to settle?)"
    )
