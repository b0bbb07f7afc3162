"""The charts of a motor selection (:func:`islider_rs.select_motor`): the
candidates on the torque–speed plane at the motor shaft against each
motor's continuous and peak zones (the usual servo-sizing picture, one
panel per motor), and the utilisation of every limit for the best few.
Every number is the selection's table (the core's metrics and
:func:`islider_rs.check_motor`'s utilisations)."""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from ..display import shown, unit_text
from ..studies.motors import COLUMNS
from .figure import legend_below, new_figure_grid, output_stem, save

_PASS, _FAIL, _BEST = "tab:green", "tab:red", "black"


def _key(label: str, **style: Any):
    from matplotlib.lines import Line2D

    return Line2D([], [], label=label, **style)


def _patch(label: str, **style: Any):
    from matplotlib.patches import Patch

    return Patch(label=label, **style)


def _ratio(gr: float) -> str:
    return f"{gr:g}:1"


def _best_key(sel) -> tuple[str, float] | None:
    return None if sel.best is None else (str(sel.best["motor"]), float(sel.best["gr"]))


def chosen_motors(sel, max_motors: int = 6) -> list[str]:
    """The motors a chart shows: those with a passing row in the order of
    their best-ranked row, then the others by their smallest largest
    utilisation (the nearest misses first); at most ``max_motors``."""
    names = list(dict.fromkeys(sel.ranked["motor"]))
    rest = sel.table[~sel.table["motor"].isin(names) & (sel.table["status"] == 0)]
    near = rest.groupby("motor", sort=False)["utilisation"].min().sort_values(kind="stable")
    names += [str(n) for n in near.index]
    return names[:max_motors]


def motor_selection(
    sel,
    out: str | os.PathLike | None = None,
    motors: list[str] | None = None,
    max_motors: int = 6,
    units: Any = None,
) -> list[str]:
    """The candidates on the torque–speed plane at the motor shaft, one
    panel per motor (``motors``, default :func:`chosen_motors`): the
    motor's continuous zone (torque_cont up to speed_max) and peak zone
    (torque_peak), and for each gear ratio its RMS point (mean speed, RMS
    torque: against the continuous rating) and its peak point (peak speed,
    the run's peak torque: the corner check_motor takes against the peak
    rating), joined, green where the row passes, red where it does not,
    the chosen row starred. Speeds in the display units (``units``,
    default the charts' setting: rpm). Writes ``out``.png/.svg (default
    ``motor_selection``); returns the paths."""
    names = chosen_motors(sel, max_motors) if motors is None else list(motors)
    if not names:
        raise ValueError("no motor to show: no candidate ran (every row breaks a rule)")
    f_speed, speed_unit = shown("rad/s", units)
    ncols = min(3, len(names))
    nrows = math.ceil(len(names) / ncols)
    fig, axes = new_figure_grid(nrows, ncols, (4.3 * ncols, 3.5 * nrows + 1.3))
    best = _best_key(sel)
    for k, ax in enumerate(axes.flat):
        if k >= len(names):
            ax.set_axis_off()
            continue
        _panel(ax, sel, names[k], best, f_speed, speed_unit)
    n_pass = int(sel.table["passes"].sum())
    head = (
        f"Motor selection: {len(sel.catalogue)} motors × {len(sel.gear_ratios)} gear ratios, "
        f"{n_pass} of {len(sel.table)} candidates pass"
    )
    if best is None:
        head += "; none passes"
    else:
        head += f"; best by {sel.criterion}: {best[0]} at {_ratio(best[1])}"
    if len(names) < len(sel.catalogue):
        head += (
            f"\nshown: {len(names)} of the {len(sel.catalogue)} motors "
            "(those that pass, best-ranked first, then the nearest misses)"
        )
    fig.suptitle(head, fontsize=11)
    handles = [
        _patch("continuous zone (torque_cont to speed_max)", facecolor="#d9f0d3",
               edgecolor="tab:green"),
        _patch("peak zone (torque_peak)", facecolor="#fdebd0", edgecolor="tab:orange"),
        _key("RMS torque at mean speed", marker="o", color="0.3", ls="none"),
        _key("run's peak torque at peak speed", marker="^", color="0.3", ls="none"),
        _key("passes", marker="s", color=_PASS, ls="none"),
        _key("fails (open marker)", marker="s", mfc="white", color=_FAIL, ls="none"),
        _key("chosen", marker="*", ms=12, color=_BEST, ls="none"),
    ]  # fmt: skip
    legend_below(fig, handles, ncols=4)
    return save(fig, output_stem(out, "motor_selection"))


def _panel(ax, sel, name: str, best, f_speed: float, speed_unit: str) -> None:
    from matplotlib.patches import Rectangle

    rows = sel.table[sel.table["motor"] == name]
    motor = sel.catalogue[name]
    vmax = f_speed * motor.speed_max
    ax.add_patch(Rectangle((0, 0), vmax, motor.torque_peak, facecolor="#fdebd0",
                           edgecolor="tab:orange", lw=1.0, zorder=0))  # fmt: skip
    ax.add_patch(Rectangle((0, 0), vmax, motor.torque_cont, facecolor="#d9f0d3",
                           edgecolor="tab:green", lw=1.0, zorder=1))  # fmt: skip
    ran = rows[rows["status"] == 0]
    x_top = max([vmax, *(f_speed * ran["motor_speed_peak"])]) * 1.08
    y_cap = 2.0 * motor.torque_peak  # demand beyond it is drawn at the edge
    y_top = min(max([motor.torque_peak, *ran["motor_torque_peak"], *ran["motor_torque_rms"]]),
                y_cap) * 1.1  # fmt: skip
    groups: list[list] = []  # labels of points close together: one text each
    for _, r in ran.iterrows():
        colour = _PASS if r["passes"] else _FAIL
        face = colour if r["passes"] else "white"
        xs = f_speed * np.array([r["motor_speed_mean"], r["motor_speed_peak"]])
        ys = np.array([r["motor_torque_rms"], r["motor_torque_peak"]])
        off = bool(ys[0] > y_top)
        ys = np.minimum(ys, y_top * 0.97)
        ax.plot(xs, ys, color=colour, lw=0.8, alpha=0.7, zorder=2)
        # a point on an axis is drawn whole (not cut by the frame)
        ax.plot(xs[:1], ys[:1], marker="o", ms=6, mfc=face, mec=colour, ls="none", zorder=3,
                clip_on=False)  # fmt: skip
        ax.plot(xs[1:], ys[1:], marker="^", ms=6, mfc=face, mec=colour, ls="none", zorder=3,
                clip_on=False)  # fmt: skip
        label = _ratio(r["gr"]) + (" (off scale)" if off else "")
        for g in groups:
            if (
                g[3] == colour
                and abs(g[0] - xs[0]) < 0.05 * x_top
                and abs(g[1] - ys[0]) < 0.06 * y_top
            ):
                g[2].append(label)
                break
        else:
            groups.append([xs[0], ys[0], [label], colour])
        if best == (name, float(r["gr"])):
            ax.plot(xs[:1], ys[:1], marker="*", ms=15, color=_BEST, ls="none", zorder=4,
                    clip_on=False)  # fmt: skip
    for x, y, labels, colour in groups:
        text = labels[0] if len(labels) <= 2 else f"{labels[0]} … {labels[-1]}"
        if len(labels) == 2:
            text = ", ".join(labels)
        # below right of its point (its peak point is up and to the right); beside it near
        # the bottom, to its left near the right edge: the frame cuts no label
        low, left = y < 0.12 * y_top, x > 0.8 * x_top
        dy = -2.5 if low else -9
        dx = -6 if left else (7 if low else 5)
        ax.annotate(text, (x, y), xytext=(dx, dy), textcoords="offset points", fontsize=7,
                    color=colour, ha="right" if left else "left", va="baseline",
                    annotation_clip=False)  # fmt: skip
    ok = rows[rows["passes"]]
    if len(ok):
        verdict = "passes at " + ", ".join(_ratio(g) for g in ok["gr"])
    elif len(ran) and ran["utilisation"].notna().any():
        first = ran.loc[ran["utilisation"].idxmin()]
        why = str(first["failure"])
        if why.endswith(" over"):  # the largest of the limits exceeded
            why = why.split(", ")[0].removesuffix(" over") + " over"
        verdict = f"fails (nearest {_ratio(first['gr'])}: {why})"
    elif len(ran):
        verdict = "fails"
    else:
        verdict = "no ratio runs"
    ax.set_title(f"{name} ({motor.kind}): {verdict}", fontsize=8.5)
    ax.set_xlim(0, x_top)
    ax.set_ylim(-0.03 * y_top, y_top)  # a margin below 0: the labels there whole
    ax.set_xlabel(f"motor speed [{speed_unit}]", fontsize=8)
    ax.set_ylabel("motor torque [N·m]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, lw=0.3, alpha=0.5)


def utilisation_chart(sel, n: int = 5, out: str | os.PathLike | None = None) -> list[str]:
    """The utilisation (demand / limit) of every limit for the best ``n``
    candidates (passing rows in their rank; if fewer than ``n`` pass, the
    nearest misses after them, by their largest utilisation), as grouped
    horizontal bars with the line at 1 (≤ 1 passes) and each row's binding
    limit outlined. Writes ``out``.png/.svg (default ``utilisation``);
    returns the paths."""
    table = sel.table
    rows = sel.ranked.head(n)
    if len(rows) < n:
        rest = table[~table["passes"] & (table["status"] == 0)]
        rest = rest.sort_values("utilisation", kind="stable")
        import pandas as pd

        rows = pd.concat([rows, rest.head(n - len(rows))])
    if rows.empty:
        raise ValueError("no candidate ran (every row breaks a rule): nothing to chart")
    limits = [c.removeprefix("utilisation_") for c in table.columns
              if c.startswith("utilisation_")]  # fmt: skip
    from .figure import colours

    col = dict(zip(limits, colours(len(limits)), strict=True))
    height = 0.8 / len(limits)
    fig, axes = new_figure_grid(1, 1, (8.6, 1.0 + 0.75 * len(rows) * max(1, len(limits) / 4)))
    ax = axes[0, 0]
    labels = []
    x_hi = 1.2
    si = COLUMNS[sel.criterion][0]
    unit = "" if si in ("", "1") else " " + unit_text(si)  # the price has none
    for i, (_, r) in enumerate(rows.iterrows()):
        for j, lim in enumerate(limits):
            u = r[f"utilisation_{lim}"]
            if not np.isfinite(u):
                continue
            y = i + (j - (len(limits) - 1) / 2) * height
            binding = lim == r["binding"]
            ax.barh(y, u, height=height * 0.9, color=col[lim], zorder=2,
                    edgecolor="black" if binding else "none", lw=1.2 if binding else 0)  # fmt: skip
            # on a white ground: legible where it crosses the line at 1
            ground = dict(facecolor="white", edgecolor="none", alpha=0.8, pad=0.3)
            ax.annotate(f"{u:.2f}", (u, y), xytext=(3, 0), textcoords="offset points",
                        va="center", fontsize=6.5, zorder=4, bbox=ground)  # fmt: skip
            x_hi = max(x_hi, u * 1.12)
        verdict = "passes" if r["passes"] else f"fails: {r['failure']}"
        crit = f"{sel.criterion} {r[sel.criterion]:g}{unit}"
        # the cycle period too: a dc motor's cycle rate is what it reaches at each ratio
        period = "" if not np.isfinite(r["period"]) else f"; period {r['period'] * 1e3:.0f} ms"
        labels.append(f"{r['motor']} at {_ratio(r['gr'])}\n{crit}{period}; {verdict}")
    ax.axvline(1.0, color="black", lw=1.2, ls="--", zorder=3)
    ax.set_yticks(range(len(rows)), labels, fontsize=7.5)
    ax.invert_yaxis()
    ax.set_xlim(0, min(x_hi, 3.0))
    ax.set_xlabel("utilisation = demand / limit (≤ 1 passes; outlined: the binding limit)")
    ax.grid(True, axis="x", lw=0.3, alpha=0.5)
    k = min(len(sel.ranked), len(rows))  # the passing rows shown
    if k == len(rows):
        which = f"the best {k} candidates by {sel.criterion}"
    elif k == 0:
        which = f"none passes; the {len(rows)} nearest misses (smallest largest utilisation)"
    else:
        which = f"the {k} passing by {sel.criterion}, then the nearest misses"
    ax.set_title(f"Utilisation of each motor limit: {which}", fontsize=10)
    handles = [_patch(lim, facecolor=col[lim]) for lim in limits]
    legend_below(fig, handles, ncols=min(len(limits), 6))
    return save(fig, output_stem(out, "utilisation"))
