"""The traces of one :func:`islider_rs.simulate` run as a designer reads
them: crank speed, current and slider position against time with the
stages shaded, the stops drawn on x_D and every impact marked, and a panel
of the revolution the metrics report, its dwell times dimensioned. The
figure of ``islider simulate``; the animation draws the same traces."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._vocab import CHANNELS
from ..display import resolve, shown
from .figure import output_stem, save
from .labels import drive_of
from .mechanism import STAGE_COLOURS, STAGE_TEXT

#: The traces, one panel each (series of the run).
TRACES = ("omega", "current", "xd")
_WORDS = {"omega": "crank speed θ̇", "current": "current i", "xd": "slider x_D"}
IMPACT = "#e53935"


def impacts(result) -> dict[str, np.ndarray]:
    """The times [s] the slider hits each stop ("right", "left"), from the
    run's events (the constraint that engages)."""
    ev = result.events
    cons = np.asarray(ev.constraint)
    t = np.asarray(ev.t, dtype=float)
    return {side: t[cons == f"{side}_stop"] for side in ("right", "left")}


def shade_stages(ax, t: np.ndarray, stage: np.ndarray, alpha: float = 0.8) -> None:
    """The stages as background bands over the whole height of ``ax``."""
    for s, colour in STAGE_COLOURS.items():
        ax.fill_between(
            t,
            0,
            1,
            where=stage == s,
            step="post",
            color=colour,
            alpha=alpha,
            lw=0,
            transform=ax.get_xaxis_transform(),
        )


def draw_trace(ax, result, name: str, units: Mapping[str, str], fontsize: float = 8.5):
    """One channel against t with the stages shaded (x_D with the stops and
    the impacts marked); returns the plotted values (display units)."""
    t = np.asarray(result.t, dtype=float)
    f, u = shown(CHANNELS[name].unit, units)
    y = np.asarray(getattr(result, name), dtype=float) * f
    shade_stages(ax, t, np.asarray(result.stage))
    ax.plot(t, y, color="black", lw=0.8)
    ax.set_ylabel(f"{_WORDS.get(name, CHANNELS[name].long_name)} [{u}]", fontsize=fontsize)
    ax.tick_params(labelsize=fontsize - 0.5)
    ax.grid(alpha=0.3, lw=0.5)
    ax.set_xlim(t[0], t[-1])
    if name == "xd":
        p = result.options["params"]
        hits = impacts(result)
        for side, c in (("right", p.l1 + p.d), ("left", p.l1 + p.e)):
            ax.axhline(c * f, color="0.3", lw=0.8, ls="--")
            ax.annotate(
                f"{side} stop, l1 + {'d' if side == 'right' else 'e'}",
                (1.0, c * f),
                xycoords=("axes fraction", "data"),
                xytext=(-3, 2 if side == "right" else -2),
                textcoords="offset points",
                fontsize=fontsize - 1.5,
                ha="right",
                va="bottom" if side == "right" else "top",
                color="0.25",
            )
            if hits[side].size:
                ax.plot(
                    hits[side],
                    np.full(hits[side].shape, c * f),
                    ls="none",
                    marker="v" if side == "right" else "^",
                    ms=3.5,
                    color=IMPACT,
                )
        lo, hi = (p.l1 + p.e) * f, (p.l1 + p.d) * f
        pad = 0.3 * (hi - lo)
        ax.set_ylim(min(lo, np.nanmin(y)) - pad, max(hi, np.nanmax(y)) + pad)
    return y


def _reported_revolution(result) -> tuple[float, float] | None:
    """(start, end) [s] of the revolution the metrics report: the last two
    revolution starts (None if the run completes none)."""
    ev = result.events
    starts = np.asarray(ev.t, dtype=float)[np.asarray(ev.revolution_start, dtype=bool)]
    if starts.size < 2:
        return None
    return float(starts[-2]), float(starts[-1])


def _stays(result, stage: int, t0: float, t1: float) -> list[tuple[float, float]]:
    """The intervals [s] of ``stage`` within [t0, t1], from the events that
    enter and leave it (the stage changes are located exactly)."""
    ev = result.events
    et = np.asarray(ev.t, dtype=float)
    inside = (et >= t0) & (et <= t1)
    stays, start = [], None
    for ti, a, b in zip(
        et[inside], np.asarray(ev.from_stage)[inside], np.asarray(ev.to_stage)[inside], strict=True
    ):
        if b == stage and start is None:
            start = float(ti)
        elif a == stage and start is not None:
            stays.append((start, float(ti)))
            start = None
    if start is not None and t1 > start:
        stays.append((start, t1))
    return stays


def _dwell_panel(ax, result, units: Mapping[str, str]) -> None:
    """x_D over the reported revolution, each stay at a stop dimensioned
    with its duration, the impacts marked."""
    span = _reported_revolution(result)
    t = np.asarray(result.t, dtype=float)
    if span is None:
        ax.text(
            0.5, 0.5, "no complete revolution: no dwell times", ha="center", transform=ax.transAxes
        )
        ax.set_axis_off()
        return
    t0, t1 = span
    pick = (t >= t0) & (t <= t1)
    f, u = shown("m", units)
    ft, ut = shown("s", units)
    stage = np.asarray(result.stage)
    shade_stages(ax, t[pick], stage[pick])
    ax.plot(t[pick], np.asarray(result.xd)[pick] * f, color="black", lw=1.0)
    p = result.options["params"]
    hits = impacts(result)
    for side, c, s in (("right", p.l1 + p.d, 1), ("left", p.l1 + p.e, 2)):
        ax.axhline(c * f, color="0.3", lw=0.8, ls="--")
        h = hits[side][(hits[side] >= t0) & (hits[side] <= t1)]
        ax.plot(
            h, np.full(h.shape, c * f), ls="none", marker="v" if s == 1 else "^", ms=6, color=IMPACT
        )
        # each stay at this stop inside the revolution (event to event), as a dimension
        for ta, tb in _stays(result, s, t0, t1):
            y = c * f + (1 if s == 1 else -1) * 0.12 * (p.d - p.e) * f
            ax.annotate(
                "",
                (ta, y),
                (tb, y),
                arrowprops=dict(arrowstyle="<|-|>", lw=0.9, color="#1a237e"),
            )
            ax.text(
                0.5 * (ta + tb),
                y,
                f"{(tb - ta) * ft:.4g} {ut}",
                ha="center",
                va="bottom" if s == 1 else "top",
                fontsize=8,
                color="#1a237e",
            )
    m = result.metrics
    ax.set_title(
        f"the revolution the metrics report (t = {t0:.4g} … {t1:.4g} s): dwell at the right "
        f"stop {m['dwell_right'] * ft:.4g} {ut}, at the left stop {m['dwell_left'] * ft:.4g} {ut}"
        "",
        fontsize=8.5,
        loc="left",
    )
    lo, hi = (p.l1 + p.e) * f, (p.l1 + p.d) * f
    pad = 0.35 * (hi - lo)
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(t0, t1)
    ax.set_ylabel(f"slider x_D [{u}]", fontsize=8.5)
    ax.set_xlabel("time t [s]", fontsize=8.5)
    ax.tick_params(labelsize=8)
    ax.grid(alpha=0.3, lw=0.5)


def run_figure(result, units: str | Mapping[str, str] | None = None, title: str | None = None):
    """The figure of a run (a matplotlib Figure): the traces of
    :data:`TRACES` over the whole run, stages shaded, stops and impacts on
    x_D, and the reported revolution with its dwell times."""
    from matplotlib.artist import Artist
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    table = resolve(units)
    fig = Figure(figsize=(9.5, 9.0), layout="constrained")
    gs = fig.add_gridspec(len(TRACES) + 1, 1, height_ratios=[1.0] * len(TRACES) + [1.3])
    axes = [fig.add_subplot(gs[i, 0]) for i in range(len(TRACES))]
    for ax in axes[:-1]:
        ax.sharex(axes[-1])
        ax.tick_params(labelbottom=False)
    for ax, name in zip(axes, TRACES, strict=True):
        draw_trace(ax, result, name, table)
    axes[-1].set_xlabel("time t [s]", fontsize=8.5)
    _dwell_panel(fig.add_subplot(gs[-1, 0]), result, table)
    handles: list[Artist] = [Patch(color=STAGE_COLOURS[s], label=STAGE_TEXT[s]) for s in (1, 3, 2)]
    handles.append(Line2D([], [], ls="none", marker="v", color=IMPACT, label="slider hits a stop"))
    fig.legend(handles=handles, loc="outside lower center", ncols=2, fontsize=8, frameon=False)
    if title is None:
        o = result.options
        title = (
            f"{drive_of(o['drive'])}, {o['cylinder']} cylinder, {o['impact']} impacts, "
            f"{o['mechanism']}: {len(result.t)} samples, {len(result.events)} stage changes"
        )
    fig.suptitle(title, fontsize=10)
    return fig


def run_chart(result, out: str | os.PathLike | None = None, units: Any = None) -> list[str]:
    """:func:`run_figure` written as ``out``.png/.svg (default ``run``);
    returns the paths."""
    return save(run_figure(result, units), output_stem(out, "run"))
