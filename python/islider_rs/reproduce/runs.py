"""The simulations the reproduction needs (constant speed for Fig. 5 and the
torque, DC startups for Fig. 6), timed, and the numbers taken from them:
the startup figures, the torques and what the Fig. 5 curves do at the
stops."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .._api import Result, simulate
from .._drives import ConstantSpeed, DcMotor
from .._options import RunOptions
from .._params import Params
from .paper import OMEGA, SETTLE_BAND, T_AVG, T_DC, VT

CYLINDERS = ("pneumatic", "spring", "hooke")  # at constant speed
DC_CYLINDERS = ("pneumatic", "spring")  # at startup
IMPACTS = ("plastic", "continuous")


def run_all(p: Params, quick: bool) -> dict[str, Any]:
    """Every simulation the reproduction needs, with their timings."""
    # At constant speed nothing is integrated (θ = ω t): dt only sets the
    # sampling of the curves; 1 ms resolves every jump to < 0.23° of crank.
    dt_kin = 1e-3 if quick else 5e-4
    dt_dc = 5e-4 if quick else 1e-4
    runs: dict[str, Any] = {"dt_kin": dt_kin, "dt_dc": dt_dc, "seconds": {}}

    def timed(name: str, drive, options: RunOptions) -> Result:
        t0 = time.perf_counter()
        runs[name] = simulate(p, drive, options=options)
        runs["seconds"][name] = time.perf_counter() - t0
        return runs[name]

    const = ConstantSpeed(OMEGA)
    kin = RunOptions(t_end=2 * 2 * math.pi / OMEGA, dt=dt_kin)  # two revolutions
    for cyl in CYLINDERS:
        timed(f"kin_{cyl}", const, kin.replace(cylinder=cyl))
    timed("kin_conv", const, kin.replace(mechanism="conventional"))
    dc = DcMotor(vt=VT)
    startup = RunOptions(t_end=T_DC, dt=dt_dc)
    for cyl in DC_CYLINDERS:
        for imp in IMPACTS:
            timed(f"dc_{cyl}_{imp}", dc, startup.replace(cylinder=cyl, impact=imp))
    return runs


def settling_time(r: Result, mean: float, band: float = SETTLE_BAND) -> float:
    """First t after which the speed averaged over one revolution (a running
    mean, window = the last revolution's period) stays within ±band of ``mean``."""
    dt = float(r.t[1] - r.t[0])
    period = float(r.metrics["period"])
    n = int(round(period / dt)) if math.isfinite(period) else 0
    if n < 1 or n >= len(r.t):
        return math.nan
    run = np.convolve(r.omega, np.ones(n) / n, mode="valid")
    centre = r.t[: len(run)] + 0.5 * (n - 1) * dt
    bad = np.nonzero(np.abs(run - mean) > band * abs(mean))[0]
    if bad.size == 0:
        return float(centre[0])
    return float(centre[bad[-1] + 1]) if bad[-1] + 1 < len(run) else math.nan


def startup(r: Result) -> dict[str, float]:
    """Fig. 6 numbers of one DC startup run."""
    late = r.t >= T_AVG - 1e-12
    mean = float(np.mean(r.omega[late]))
    reached = np.nonzero(r.omega >= mean)[0]
    leave = (r.events.from_stage != 3) & (r.events.to_stage == 3)
    return {
        "t_settle": settling_time(r, mean),
        "omega_avg_late": mean,
        "omega_max": float(np.max(r.omega)),
        "omega_mean_rev": float(r.metrics["omega_mean"]),
        "omega_fluct": float(r.metrics["omega_fluctuation"]),
        "t_reach": float(r.t[reached[0]]) if reached.size else math.nan,
        "current_peak": float(np.max(np.abs(r.current))),
        "t_current_peak": float(r.t[np.argmax(np.abs(r.current))]),
        "current_late": float(np.mean(r.current[late])),
        "impact_loss_rev": float(r.metrics["impact_loss"]),
        # the least energy lost at one stage change (< 0: energy created),
        # and the least and most at the changes where the slider leaves a stop
        "event_loss_min": float(np.min(r.events.energy_lost, initial=math.inf)),
        "leave_loss_min": float(np.min(r.events.energy_lost[leave], initial=math.inf)),
        "leave_loss_max": float(np.max(r.events.energy_lost[leave], initial=-math.inf)),
        "dwell_right": float(r.metrics["dwell_right"]),
        "dwell_left": float(r.metrics["dwell_left"]),
    }


def torques(runs: dict[str, Any]) -> dict[str, dict[str, float]]:
    """RMS torque of each cylinder model at constant speed (last complete
    revolution) and RMS of its difference from the pneumatic one over the
    first revolution."""
    base = runs["kin_pneumatic"]
    one = base.t <= 2 * math.pi / OMEGA + 1e-12
    out = {}
    for cyl in CYLINDERS:
        r = runs[f"kin_{cyl}"]
        diff = r.torque[one] - base.torque[one]
        out[cyl] = {
            "rms": float(r.metrics["torque_rms"]),
            "diff_rms": float(np.sqrt(np.mean(diff**2))),
        }
    return out


def stop_behaviour(r: Result, n_events: int = 4) -> dict[str, float]:
    """What the slider's speed and acceleration do at the stops (Fig. 5):
    their largest magnitude while held (stages 1, 2), and the smallest
    magnitude, relative to the largest overall, at the free-slide sample
    next to each of the first ``n_events`` stage changes (a jump if > 0)."""
    held = r.stage != 3
    out = {
        "held_speed": float(np.max(np.abs(r.xd_dot[held]), initial=0.0)),
        "held_accel": float(np.max(np.abs(r.xd_ddot[held]), initial=0.0)),
    }
    for name, series in (("speed", r.xd_dot), ("accel", r.xd_ddot)):
        peak = float(np.max(np.abs(series)))
        jumps = []
        for ev in list(r.events)[:n_events]:
            i = int(np.searchsorted(r.t, ev.t))
            free = [j for j in (i - 1, i) if 0 <= j < len(r.t) and r.stage[j] == 3]
            if free:
                jumps.append(abs(float(series[free[0]])) / peak if peak > 0 else 0.0)
        out[f"jump_{name}"] = min(jumps) if jumps else 0.0
    out["events"] = float(min(n_events, len(r.events)))
    return out
