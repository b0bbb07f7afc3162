"""motor_sizing(): a design's demand on its motor, the way servo sizing is
read — the settled revolution's (speed, torque) points at the motor shaft
over the motor's continuous and peak limits, and the load inertia J_load(θ)
the motor sees, over the rotor's. The numbers are the core's
(:func:`islider_rs.simulate`, :func:`islider_rs.load_inertia`,
:func:`islider_rs.check_motor`)."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from .._api import critical_angles
from .._motor import MotorLimits, check_motor, load_inertia
from ..display import shown
from .figure import legend_below, new_figure_grid, output_stem, save


def _used(u: float) -> str:
    """'uses 82 % of it', 'uses 128 % of it: OVER' (demand / limit)."""
    if not np.isfinite(u):
        return "no value"
    return f"uses {100 * u:.0f} % of it" + (": OVER" if u > 1.0 else "")


def _key(label: str, **style: Any):
    """A legend entry: a line (or marker) of ``style`` with ``label``."""
    from matplotlib.lines import Line2D

    return Line2D([], [], label=label, **style)


def _revolution(r: Any) -> tuple[float, float]:
    starts = r.events.t[r.events.revolution_start]
    if len(starts) < 2:
        raise ValueError("the run completes no revolution: give a longer t_end")
    return float(starts[-2]), float(starts[-1])


def motor_sizing(
    r: Any,
    limits: MotorLimits | None = None,
    out: str | os.PathLike | None = None,
    units: Any = None,
) -> list[str]:
    """Two panels from a :func:`simulate` result ``r`` (best run with
    ``until="settled"``):

    * torque–speed: the reported revolution's (motor speed gr·θ̇ [rad/s],
      motor torque τa/gr [N m]) at every sample, the start-up before it in
      grey, its RMS point (mean speed, RMS torque), and the limits of
      ``limits`` (continuous torque, peak torque or the envelope, maximum
      speed) with the utilisations of :func:`check_motor` in the legend (the
      envelope is checked against every sample of the run, start-up
      included);
    * inertia: J_load(θ)/J_motor over the crank angle (J_motor = the
      drive's jm; J_load alone at constant speed), with the largest
      allowed ratio if ``limits.inertia_ratio_max`` is given.

    Speeds are shown in the display units (``units``, default the charts'
    setting: rpm; :func:`charts.set_display_units`), the data staying SI.
    Writes ``out``.png/.svg (default ``motor_sizing``); returns the paths.
    """
    f_speed, speed_unit = shown("rad/s", units)
    p = r.options["params"]
    drive = r.options["drive"]
    gr = p.gr
    t0, t1 = _revolution(r)
    rev = (r.t >= t0) & (r.t <= t1)
    early = r.t < t0
    speed, torque = f_speed * gr * r.omega, r.torque / gr
    m = r.metrics
    fig, axes = new_figure_grid(2, 1, (8.0, 9.4))
    ax, ax_j = axes[0, 0], axes[1, 0]
    handles = []
    ax.plot(speed[early], torque[early], color="0.75", lw=0.7)
    handles.append(_key("start-up (before the revolution)", color="0.75", lw=0.7))
    settled = r.settled and r.options.get("until") == "settled"
    what = "settled revolution" if settled else "last complete revolution"
    ax.plot(speed[rev], torque[rev], color="tab:blue", lw=1.6)
    handles.append(_key(what, color="tab:blue", lw=1.6))
    mean_speed = f_speed * gr * m["omega_mean"]
    ax.plot([mean_speed], [m["torque_rms"] / gr], marker="o", ms=7, color="tab:blue", ls="none")
    handles.append(_key(f"RMS torque {m['torque_rms'] / gr:.3g} N m at mean speed",
                        marker="o", ms=7, color="tab:blue", ls="none"))  # fmt: skip
    # the run's peak torque, where the core found it (the first node reaching it)
    k = min(int(np.searchsorted(r.t, m["t_torque_peak_run"])), len(r.t) - 1)
    ax.plot([speed[k]], [torque[k]], marker="*", ms=10, color="0.35", ls="none")
    handles.append(_key(f"peak of the run {m['torque_peak_run'] / gr:.3g} N m at "
                        f"t = {m['t_torque_peak_run']:.3f} s",
                        marker="*", ms=10, color="0.35", ls="none"))  # fmt: skip
    x_hi = max(float(np.max(np.abs(speed))) * 1.15, 1e-9)
    if limits is not None:
        used = check_motor(r, limits)  # demand / limit: ≤ 1 passes
        x_hi = max(x_hi, 1.05 * f_speed * (limits.speed_max or 0.0))
        if limits.envelope:
            es, et = np.array(limits.envelope).T
            es = f_speed * es
            ax.plot(es, et, color="tab:red", lw=1.4)
            ax.plot(es, -et, color="tab:red", lw=1.4)
            x_hi = max(x_hi, 1.05 * es[-1])
            text = f"peak envelope ({_used(used['utilisation_envelope'])})"
            handles.append(_key(text, color="tab:red", lw=1.4))
        elif limits.torque_peak:
            for sgn in (1, -1):
                ax.axhline(sgn * limits.torque_peak, color="tab:red", lw=1.4)
            text = f"peak torque ({_used(used['utilisation_torque_peak'])})"
            handles.append(_key(text, color="tab:red", lw=1.4))
        if limits.torque_cont:
            for sgn in (1, -1):
                ax.axhline(sgn * limits.torque_cont, color="tab:orange", lw=1.2, ls="--")
            text = f"continuous torque (the RMS {_used(used['utilisation_torque_cont'])})"
            handles.append(_key(text, color="tab:orange", lw=1.2, ls="--"))
        if limits.speed_max:
            ax.axvline(f_speed * limits.speed_max, color="tab:purple", lw=1.2, ls="-.")
            text = f"maximum speed ({_used(used['utilisation_speed_max'])})"
            handles.append(_key(text, color="tab:purple", lw=1.2, ls="-."))
        verdict = "within every limit" if used["ok"] else "OVER a limit"
    else:
        verdict = "no limits given"
    ax.axhline(0.0, color="0.5", lw=0.5)
    ax.set_xlim(0.0, x_hi)
    caps = [v for v in (limits.torque_peak, limits.torque_cont) if v] if limits else []
    if limits is not None and limits.envelope:
        caps.append(max(t for _, t in limits.envelope))
    top = 1.1 * max([float(np.max(torque))] + caps)
    bottom = min(-0.08 * top, 1.2 * float(np.min(torque)))
    ax.set_ylim(bottom, top)
    ax.set_xlabel(f"motor speed gr·θ̇ [{speed_unit}]")
    ax.set_ylabel("motor torque τa/gr [N m]")
    ax.set_title(f"torque–speed demand at the motor shaft: {verdict}", fontsize=10)
    ax.grid(True, lw=0.3, alpha=0.5)

    theta = np.linspace(0.0, 2 * np.pi, 1441)
    j = load_inertia(p, theta, drive, mechanism=r.options["mechanism"])
    jm = float(getattr(drive, "jm", 0.0))
    deg = 180.0 / np.pi
    if jm > 0:
        ax_j.plot(theta * deg, j / jm, color="tab:green", lw=1.6)
        ax_j.set_ylabel("J_load(θ) / J_motor [-]")
        ax_j.set_title(
            f"load inertia at the motor shaft over the rotor's (J_motor = {jm:.4g} kg m²): "
            f"ratio {m['inertia_ratio']:.3g} at most",
            fontsize=10,
        )
        ax_j.set_ylim(0.0, 1.15 * float(np.max(j / jm)))
        if limits is not None and limits.inertia_ratio_max:
            cap = limits.inertia_ratio_max
            if cap <= 2.0 * float(np.max(j / jm)):
                ax_j.axhline(cap, color="tab:red", lw=1.2, ls="--")
                ax_j.set_ylim(0.0, 1.15 * max(cap, float(np.max(j / jm))))
                ax_j.text(2, cap, " largest allowed ratio", color="tab:red", va="bottom",
                          fontsize=8)  # fmt: skip
            else:
                ax_j.text(0.99, 0.95, f"largest allowed ratio {cap:g}: off the scale "
                          f"({_used(m['inertia_ratio'] / cap)})", color="tab:red",
                          transform=ax_j.transAxes, ha="right", va="top", fontsize=8)  # fmt: skip
    else:
        ax_j.plot(theta * deg, j, color="tab:green", lw=1.6)
        ax_j.set_ylabel("J_load(θ) [kg m²]")
        ax_j.set_title("load inertia at the crank (constant speed: no rotor)", fontsize=10)
    if r.options["mechanism"] == "intermittent":
        for tb in critical_angles(p):
            ax_j.axvline(tb * deg, color="0.6", lw=0.6, ls=":")
    ax_j.set_xlim(0, 360)
    ax_j.set_xticks(np.arange(0, 361, 45))
    ax_j.set_xlabel("crank angle θ (°); dotted: the critical angles θ1…θ4")
    ax_j.grid(True, lw=0.3, alpha=0.5)
    o = r.options
    fig.suptitle(
        f"Motor sizing: {type(drive).__name__}, {o['cylinder']} cylinder, {o['impact']} impacts, "
        f"gear ratio {gr:g}",
        fontsize=11,
    )
    legend_below(fig, handles, ncols=2)
    return save(fig, output_stem(out, "motor_sizing"))
