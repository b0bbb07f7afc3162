"""loads(): the forces of one :func:`islider_rs.simulate` run over its
reported revolution, as a designer sizes the hardware from them — the
bearing loads at O, A and D, the cylinder's axial force with the guide's
and the active stop's, the telescopic joint's side force and bending
moment, all against the crank angle with the stages shaded; and the polar
plot of the bearing loads at O and A (the force vector's direction and
size over the revolution), the usual picture for choosing a bearing. The
numbers are the core's load channels (docs/model.md §10)."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from .figure import output_stem, save
from .labels import drive_of
from .mechanism import STAGE_COLOURS, STAGE_TEXT


def _revolution(r: Any) -> np.ndarray:
    starts = r.events.t[r.events.revolution_start]
    if len(starts) < 2:
        raise ValueError("the run completes no revolution: give a longer t_end")
    return (r.t >= starts[-2]) & (r.t <= starts[-1])


def _shade(ax, deg: np.ndarray, stage: np.ndarray) -> None:
    for s, colour in STAGE_COLOURS.items():
        ax.fill_between(
            deg,
            0,
            1,
            where=stage == s,
            step="post",
            color=colour,
            alpha=0.8,
            lw=0,
            transform=ax.get_xaxis_transform(),
        )


def _headroom(ax, share: float = 0.3) -> None:
    """Room above the curves for the legend: the top raised by ``share`` of the span."""
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + share * (hi - lo))


def loads_figure(r: Any):
    """The figure of :func:`loads` (a matplotlib Figure)."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    rev = _revolution(r)
    # the crank angle from the revolution's start (θ4), in degrees
    th = np.asarray(r.theta[rev], dtype=float)
    deg = np.degrees(th - th[0])
    stage = np.asarray(r.stage[rev])
    fig = Figure(figsize=(13.0, 11.0), layout="constrained")
    gs = fig.add_gridspec(4, 2, width_ratios=[1.6, 1.0])
    axes = [fig.add_subplot(gs[i, 0]) for i in range(4)]
    for ax in axes[:-1]:
        ax.sharex(axes[-1])
        ax.tick_params(labelbottom=False)
    mag = {b: np.hypot(getattr(r, f"f_{b}_x")[rev], getattr(r, f"f_{b}_y")[rev]) for b in "OAD"}
    colour = {"O": "tab:blue", "A": "tab:red", "D": "tab:green"}
    words = {
        "O": "|F_O| main bearing (ground on crank)",
        "A": "|F_A| crank pin (crank on rod AB)",
        "D": "|F_D| slider pin (rod CD on slider)",
    }
    ax = axes[0]
    _shade(ax, deg, stage)
    for b in "OAD":
        ax.plot(deg, mag[b], color=colour[b], lw=1.2, label=words[b])
    ax.set_ylabel("bearing load [N]", fontsize=8.5)
    _headroom(ax)
    ax.legend(fontsize=7.5, loc="upper left", framealpha=0.9, ncols=3)
    ax.set_title("bearing loads", fontsize=9.5)
    ax = axes[1]
    _shade(ax, deg, stage)
    ax.axhline(0.0, color="0.4", lw=0.6)
    ax.plot(
        deg, r.f_cyl[rev], color="tab:orange", lw=1.2, label="f_cyl cylinder axial (+ compression)"
    )
    ax.plot(deg, r.f_guide[rev], color="tab:purple", lw=1.0, label="f_guide guide normal (+ up)")
    ax.set_ylabel("force [N]", fontsize=8.5)
    _headroom(ax)
    ax.legend(fontsize=7.5, loc="upper left", framealpha=0.9, ncols=2)
    ax.set_title("cylinder axial force and guide normal force", fontsize=9.5)
    ax = axes[2]
    _shade(ax, deg, stage)
    ax.axhline(0.0, color="tab:red", lw=0.8, ls=":")
    fs = np.where(stage == 3, np.nan, r.f_stop[rev])
    ax.plot(
        deg,
        fs,
        color="black",
        lw=1.4,
        label="f_stop (+ the stop pushes; < 0 it would have to pull)",
    )
    m = r.metrics
    for side, st in (("right", 1), ("left", 2)):
        low = m.get(f"stop_force_min_{side}", float("nan"))
        sel = np.flatnonzero(stage == st)
        if sel.size and np.isfinite(low):
            k = sel[np.argmin(fs[sel])]
            ax.plot([deg[k]], [fs[k]], marker="v", ms=6, color="tab:red" if low < 0 else "black")
            ax.annotate(
                f"min {low:.3g} N",
                (deg[k], fs[k]),
                fontsize=7.5,
                xytext=(4, -11),
                textcoords="offset points",
            )
    ax.set_ylabel("stop force [N]", fontsize=8.5)
    lo = np.nanmin(fs) if np.isfinite(fs).any() else 0.0
    ax.set_ylim(
        min(0.0, lo) - 0.15 * (np.nanmax(np.abs(fs)) if np.isfinite(fs).any() else 1.0), None
    )
    _headroom(ax)
    ax.legend(fontsize=7.5, loc="upper left", framealpha=0.9)
    held = m.get("stage_model_holds")
    verdict = (
        "the staged model holds (every dwell's stop force ≥ 0)"
        if held == 1.0
        else "the staged model FAILS: a stop would have to pull"
        if held == 0.0
        else "stage_model_holds not computed (simulate with loads=True)"
    )
    ax.set_title(f"the active stop's force while the slider dwells: {verdict}", fontsize=9.5)
    ax = axes[3]
    _shade(ax, deg, stage)
    ax.axhline(0.0, color="0.4", lw=0.6)
    ax.plot(deg, r.f_cyl_side[rev], color="tab:brown", lw=1.2, label="f_cyl_side [N]")
    ax.set_ylabel("side force f_cyl_side [N]", fontsize=8.5)
    ax2 = ax.twinx()
    ax2.plot(deg, r.m_cyl[rev], color="tab:cyan", lw=1.2, ls="--")
    ax2.set_ylabel("bending moment m_cyl [N m]", fontsize=8.5)
    _headroom(ax)
    _headroom(ax2)
    ax.legend(
        handles=[
            Line2D([], [], color="tab:brown", lw=1.2, label="side force f_cyl_side (left)"),
            Line2D([], [], color="tab:cyan", lw=1.2, ls="--", label="bending moment m_cyl (right)"),
        ],
        fontsize=7.5,
        loc="upper left",
        framealpha=0.9,
        ncols=2,
    )
    ax.set_title("the cylinder's telescopic joint (gland and piston bearing)", fontsize=9.5)
    ax.set_xlabel("crank angle from the revolution's start θ4 [deg]", fontsize=8.5)
    ax.set_xlim(0.0, 360.0)
    ax.set_xticks(np.arange(0, 361, 45))
    # the polar plot: the force on the crank at O and on rod AB at A, by direction
    pol = fig.add_subplot(gs[0:3, 1], projection="polar")
    for b in "OA":
        fx, fy = getattr(r, f"f_{b}_x")[rev], getattr(r, f"f_{b}_y")[rev]
        ang = np.arctan2(fy, fx)
        k = int(np.argmax(mag[b]))
        label = f"{words[b]}: peak {mag[b][k]:.0f} N (dot)"
        pol.plot(ang, mag[b], color=colour[b], lw=1.2, label=label)
        pol.plot([ang[k]], [mag[b][k]], marker="o", ms=5, color=colour[b])
    pol.set_title(
        "bearing loads by direction (x towards the stops = 0°, y up = 90°)", fontsize=9.5, pad=14
    )
    pol.tick_params(labelsize=7.5)
    pol.legend(fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, -0.06), frameon=False)
    # the metrics beside it
    txt = fig.add_subplot(gs[3, 1])
    txt.axis("off")
    rows: list[tuple[str, str, str | None, str]] = [
        ("peak / RMS load at O", "load_peak_O", "load_rms_O", "N"),
        ("peak / RMS load at A", "load_peak_A", "load_rms_A", "N"),
        ("peak / RMS load at D", "load_peak_D", "load_rms_D", "N"),
        ("cylinder force max / min", "cyl_force_max", "cyl_force_min", "N"),
        ("cylinder force to hold ls (free slide)", "cyl_force_free_max", None, "N"),
        ("stop force min right / left", "stop_force_min_right", "stop_force_min_left", "N"),
        (
            "stop force peak right / left (dwell)",
            "stop_force_peak_right",
            "stop_force_peak_left",
            "N",
        ),
        ("telescopic side force / moment peak", "cyl_side_peak", "cyl_moment_peak", "N, N m"),
        ("guide force peak", "guide_force_peak", None, "N"),
    ]
    lines = []
    for label, first, second, unit in rows:
        va = m.get(first, float("nan"))
        vals = f"{va:.4g}" if second is None else f"{va:.4g} / {m.get(second, float('nan')):.4g}"
        lines.append(f"{label}: {vals} {unit}")
    txt.text(0.0, 1.0, "\n".join(lines), va="top", ha="left", fontsize=8.5, family="monospace")
    handles = [Patch(color=STAGE_COLOURS[s], label=STAGE_TEXT[s]) for s in (1, 3, 2)]
    fig.legend(handles=handles, loc="outside lower center", ncols=3, fontsize=8, frameon=False)
    o = r.options
    fig.suptitle(
        f"loads over the reported revolution: {drive_of(o['drive'])}, {o['cylinder']} cylinder, "
        f"{o['impact']} impacts, {o['mechanism']}",
        fontsize=10,
    )
    return fig


def loads(r: Any, out: str | os.PathLike | None = None) -> list[str]:
    """The loads chart of a :func:`simulate` result ``r`` (its reported
    revolution: the last complete one, the settled one with
    ``until="settled"``; run it with ``loads=True`` for the metrics and the
    verdict shown beside the curves). Forces in N, moments in N m, crank
    angle in degrees from θ4. Writes ``out``.png/.svg (default ``loads``);
    returns the paths."""
    return save(loads_figure(r), output_stem(out, "loads"))
