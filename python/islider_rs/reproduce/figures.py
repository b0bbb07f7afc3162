"""The reproduction's figures: Fig. 5 (constant speed, intermittent vs
conventional), Fig. 6 (DC startup, two impact laws) and the driving torque
of the cylinder models, drawn with the charts' figure helpers and saved as
PNG + SVG."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..charts.figure import legend_below, new_figure_grid, save
from ..charts.labels import axis_label
from ..charts.mechanism import STAGE_COLOURS
from .paper import OMEGA, PAPER, T_AVG, T_DC, VT
from .runs import CYLINDERS

# the package's stage colours (the drawings, traces and animation), stage 3 unshaded here
_STAGE_COLOR = {**STAGE_COLOURS, 3: None}
_STAGE_NAME = {1: "1 compression", 2: "2 extension", 3: "3 free slide"}
_TIME = axis_label("time t", "t")


def _save(fig, out: Path, stem: str) -> list[str]:
    return save(fig, out / stem)


def _stage_spans(t: np.ndarray, stage: np.ndarray) -> list[tuple[float, float, int]]:
    """Contiguous (start, end, stage) runs of the sampled stage series."""
    cut = np.nonzero(np.diff(stage))[0] + 1
    starts = np.concatenate(([0], cut))
    ends = np.concatenate((cut, [len(t) - 1]))
    return [(float(t[a]), float(t[b]), int(stage[a])) for a, b in zip(starts, ends, strict=True)]


def _shade(ax, spans, label: bool) -> None:
    for a, b, s in spans:
        if _STAGE_COLOR[s]:
            ax.axvspan(a, b, color=_STAGE_COLOR[s], lw=0, zorder=0)
        if label:
            ax.text(
                (a + b) / 2,
                0.97,
                str(s),
                transform=ax.get_xaxis_transform(),
                ha="center",
                va="top",
                fontsize=8,
                color="0.35",
            )


def fig5(runs, out: Path) -> list[str]:
    r, c = runs["kin_pneumatic"], runs["kin_conv"]
    spans = _stage_spans(r.t, r.stage)
    fig, axes = new_figure_grid(2, 2, (11, 7))
    panels = [
        ("xd", r"slider position $x_D$", "(a) slider position"),
        ("xd_dot", r"slider speed $\dot x_D$", "(b) slider speed"),
        ("xd_ddot", r"slider acceleration $\ddot x_D$", "(c) slider acceleration"),
        ("x", r"cylinder length $x$", "(d) current length of the pneumatic cylinder"),
    ]
    for ax, (name, words, title) in zip(axes.ravel(), panels, strict=True):
        _shade(ax, spans, label=True)
        ax.plot(r.t, getattr(r, name), "-", color="C0", lw=1.4, label="intermittent")
        ax.plot(c.t, getattr(c, name), "--", color="C3", lw=1.1, label="conventional")
        ax.set_xlim(0, r.t[-1])
        ax.set_xlabel(_TIME)
        ax.set_ylabel(axis_label(words, name))
        ax.set_title(title, loc="left", fontsize=10)
        ax.grid(alpha=0.3, lw=0.5)
        ax.margins(y=0.12)
    # Points a, b, c, d of the first cycle (ends and starts of the stops).
    ax = axes[0, 0]
    for ev, name in zip(list(r.events)[:4], "abcd", strict=False):
        xd = float(np.interp(ev.t, r.t, r.xd))
        ax.plot([ev.t], [xd], "o", color="k", ms=4, zorder=5)
        dy = 0.008 if name in "ad" else -0.008
        ax.annotate(
            name, (ev.t, xd), (ev.t + 0.03, xd + dy), fontsize=11, weight="bold", va="center"
        )
    from matplotlib.patches import Patch

    handles, _ = axes[0, 0].get_legend_handles_labels()
    handles += [Patch(color=_STAGE_COLOR[s], label=f"stage {_STAGE_NAME[s]}") for s in (1, 2)]
    legend_below(fig, handles, ncols=len(handles))  # below the panels: none covered
    fig.suptitle(
        f"Fig. 5 — intermittent vs conventional slider–crank at constant "
        f"$\\dot\\theta$ = {OMEGA:g} rad/s, $\\theta_0$ = 0, two revolutions "
        "(stage numbers on top)",
        fontsize=11,
    )
    return _save(fig, out, "fig5")


def fig6(runs, out: Path, cylinder: str, stem: str, stats) -> list[str]:
    fig, axes = new_figure_grid(1, 2, (11, 4.2))
    (ax_w, ax_i) = axes[0]
    styles = {"plastic": ("-", "C0", 1.1), "continuous": ("-", "C3", 0.9)}
    for imp, (ls, col, lw) in styles.items():
        r = runs[f"dc_{cylinder}_{imp}"]
        s = stats[f"dc_{cylinder}_{imp}"]
        ax_w.plot(
            r.t,
            r.omega,
            ls,
            color=col,
            lw=lw,
            label=f"{imp} impacts (mean {s['omega_avg_late']:.1f} rad/s)",
        )
        ax_w.hlines(s["omega_avg_late"], T_AVG, T_DC, color=col, lw=2.2, alpha=0.8)
        ax_i.plot(
            r.t,
            r.current,
            ls,
            color=col,
            lw=lw,
            label=f"{imp} impacts (peak {s['current_peak']:.1f} A)",
        )
    ax_w.axhline(
        PAPER["omega_mean"],
        color="k",
        ls=":",
        lw=1,
        label=f"paper: mean {PAPER['omega_mean']:g} rad/s",
    )
    ax_w.axvline(T_AVG, color="0.5", ls=":", lw=1)
    ax_i.axhline(
        PAPER["current_peak"],
        color="k",
        ls=":",
        lw=1,
        label=f"paper: peak ≈ {PAPER['current_peak']:g} A (read from Fig. 6b)",
    )
    ax_w.set_ylabel(axis_label(r"crank speed $\dot\theta$", "omega"))
    ax_i.set_ylabel(axis_label(r"armature current $i_a$", "current"))
    ax_w.set_title("(a) crank angular speed", loc="left", fontsize=10)
    ax_i.set_title("(b) armature current", loc="left", fontsize=10)
    for ax in (ax_w, ax_i):
        ax.set_xlim(0, T_DC)
        ax.set_ylim(bottom=0)
        ax.set_xlabel(_TIME)
        ax.grid(alpha=0.3, lw=0.5)
        ax.legend(fontsize=8, loc="lower right")
    ax_w.set_ylim(0, 1.18 * ax_w.get_ylim()[1])
    ax_i.set_ylim(0, 1.35 * ax_i.get_ylim()[1])
    fig.suptitle(
        f"Fig. 6 — startup from rest with the separately excited DC motor "
        f"($V_T$ = {VT:g} V, paper's motor values), {cylinder.upper()} cylinder model\n"
        f"thick bars: mean over t ∈ [{T_AVG:g}, {T_DC:g}] s; dotted: the paper's numbers",
        fontsize=10.5,
    )
    return _save(fig, out, stem)


def torque_figure(runs, out: Path, tq) -> list[str]:
    base = runs["kin_pneumatic"]
    one = base.t <= 2 * math.pi / OMEGA + 1e-12
    deg = np.degrees(base.theta[one])
    spans = _stage_spans(deg, base.stage[one])
    fig, axes = new_figure_grid(2, 1, (9, 6.5))
    ax, axd = axes[:, 0]
    labels = {
        "pneumatic": "pneumatic",
        "spring": "spring, paper's law (39)",
        "hooke": "spring, Hooke's law",
    }
    styles = {"pneumatic": ("-", "C0", 1.5), "spring": ("--", "C2", 1.3), "hooke": (":", "C4", 1.3)}
    for cyl in CYLINDERS:
        r = runs[f"kin_{cyl}"]
        ls, col, lw = styles[cyl]
        ax.plot(
            deg,
            r.torque[one],
            ls,
            color=col,
            lw=lw,
            label=f"{labels[cyl]} (RMS {tq[cyl]['rms']:.3f} N m)",
        )
        if cyl != "pneumatic":
            axd.plot(
                deg,
                r.torque[one] - base.torque[one],
                ls,
                color=col,
                lw=lw,
                label=f"{labels[cyl]} − pneumatic (RMS {tq[cyl]['diff_rms']:.3f} N m)",
            )
    for a in (ax, axd):
        _shade(a, spans, label=True)
        a.axhline(0, color="0.4", lw=0.6)
        a.set_xlim(0, 360)
        a.set_xticks(np.arange(0, 361, 45))
        a.grid(alpha=0.3, lw=0.5)
        a.margins(y=0.15)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, 0.93))
    lo, hi = axd.get_ylim()
    axd.set_ylim(lo, hi + 0.45 * (hi - lo))  # an empty band on top for the legend
    axd.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, 0.93), ncols=2)
    ax.set_ylabel(axis_label(r"driving torque $\tau_a$", "torque"))
    axd.set_ylabel(axis_label(r"$\Delta\tau_a$", "torque"))
    axd.set_xlabel(r"crank angle $\theta$ (deg)")
    ax.set_title(
        f"(a) torque to drive the crank at a constant {OMEGA:g} rad/s "
        "(inverse dynamics, impulses at the stage changes not drawn)",
        loc="left",
        fontsize=9.5,
    )
    axd.set_title("(b) difference from the pneumatic model", loc="left", fontsize=9.5)
    fig.suptitle(
        "Driving torque over one revolution: pneumatic vs spring cylinder (stage numbers on top)",
        fontsize=11,
    )
    return _save(fig, out, "torque")
