"""Kinematic maps: filled contours of a dwell angle (or the stroke) over any
two Params fields, the infeasible regions hatched and labelled by the rule
they break, the base design marked. The same for any drive, cylinder
model and impact law: the angles come from the core's analytic dwell map
(:func:`islider_rs.dwell_map`, which returns the arrays; the figure is
:func:`kinematic_map`, called ``dwell_map`` before)."""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from .._params import Params, params_or_default
from .._vocab import PARAMS, UnknownNameError, check_name
from .figure import legend_below, new_figure, output_stem, save
from .kinematic_grid import dwell_grid
from .labels import capitalised, others_text, param_label, param_scale, rule_labels
from .regions import drop_clipped_labels, extend, levels, shade


def default_values(name: str, base: Params, n: int) -> np.ndarray:
    """A range of ``name`` that shows the feasibility boundaries (the stops:
    from below the shortest to beyond the longest reachable position)."""
    b = base.to_dict()
    if name in ("d", "e"):
        big_l, span = b["l2"] + b["l3"] + b["ls"], 2 * b["l1"]
        lo = max(1e-4, min(big_l - span, b["l2"] + b["l3"]) - 0.1 * span)
        return np.linspace(lo, big_l + 0.1 * span, n)
    v = b[name]
    if v == 0:
        return np.linspace(0.0, 1.0, n)
    return np.linspace(0.5 * v, 1.5 * v, n)


def dwell_map(*args: Any, units: str = "deg", **kwargs: Any) -> list[str]:
    """Deprecated name of :func:`kinematic_map` (its ``units`` is now
    ``angle``); kept for one release."""
    warnings.warn(
        "charts.dwell_map is now charts.kinematic_map (its units= is angle=); "
        "isl.dwell_map is the arrays. The old name goes in the next release.",
        DeprecationWarning,
        stacklevel=2,
    )
    new: Callable[..., list[str]] = kinematic_map  # its arguments, whatever the old call gave
    return new(*args, angle=units, **kwargs)


def kinematic_map(
    base: Params | None = None,
    x: str = "d",
    y: str = "e",
    x_values: Any = None,
    y_values: Any = None,
    metric: str = "dwell_right",
    angle: str = "deg",
    out: str | os.PathLike | None = None,
    resolution: int = 121,
    units: Any = None,
) -> list[str]:
    """Filled contours of a kinematic quantity over two Params fields (a
    figure; :func:`islider_rs.dwell_map` gives the arrays).

    metric: "dwell_right" (2 θ1), "dwell_left" (θ3 − θ2) in ``angle``
    "deg" or "fraction" (of a revolution), or "stroke" (d − e).
    x, y: any two Params fields (e.g. d and e, or l1 and d); x_values,
    y_values: their values [SI] (default: a range that shows the
    feasibility boundaries, ``resolution`` points). The infeasible region
    is hatched and labelled by the rule it breaks; ``base`` (default: the
    paper's design) is marked. Axes in the display ``units`` (default mm).
    Writes ``out``.png and ``out``.svg (default
    ``dwell_map_<metric>_<x>_<y>`` in the working directory) and returns
    their paths.
    """
    units_ = units
    units = angle
    base = params_or_default(base)
    for axis, name in (("x", x), ("y", y)):
        try:
            check_name("parameter", name, PARAMS)
        except UnknownNameError as exc:
            raise ValueError(f"{axis}={name!r} must be a Params field: {exc}") from None
    if x == y:
        raise ValueError(f"x and y must differ (both {x!r})")
    if metric not in ("dwell_right", "dwell_left", "stroke"):
        raise ValueError(f"metric={metric!r} must be 'dwell_right', 'dwell_left' or 'stroke'")
    if units not in ("deg", "fraction"):
        raise ValueError(f"angle={units!r} must be 'deg' or 'fraction'")
    xv = default_values(x, base, resolution) if x_values is None else np.asarray(x_values, float)
    yv = default_values(y, base, resolution) if y_values is None else np.asarray(y_values, float)
    for axis, v in (("x_values", xv), ("y_values", yv)):
        if v.ndim != 1 or v.size < 2 or not np.isfinite(v).all():
            raise ValueError(f"{axis} must be at least 2 finite values in 1-D")
    xx, yy = np.meshgrid(xv, yv)
    g = dwell_grid(base, (x, y), (xx, yy))
    (fx, ux), (fy, uy) = param_scale(x, units_), param_scale(y, units_)
    xx, yy = xx * fx, yy * fy
    fl, ul = param_scale("d", units_)

    if metric == "stroke":
        z = np.where(g["rule"] == 0, g["values"]["d"] - g["values"]["e"], np.nan) * fl
        text, unit = "slider stroke d − e", ul
        clabel_fmt = "%.4g"
    else:
        ang = g["right"] if metric == "dwell_right" else g["left"]
        sym = "2θ1" if metric == "dwell_right" else "θ3 − θ2"
        where = "right" if metric == "dwell_right" else "left"
        if units == "deg":
            z, unit, clabel_fmt = np.degrees(ang), "deg", "%.0f"
        else:
            z, unit, clabel_fmt = ang / (2 * np.pi), "fraction of a revolution", "%.2f"
        text = f"dwell angle at the {where} stop, {sym}"

    fig, ax = new_figure()
    handles = []
    clabels = []
    if np.isfinite(z).any():
        lv = levels(z)
        cs = ax.contourf(xx, yy, extend(z), levels=lv, cmap="viridis")
        lines = ax.contour(
            xx,
            yy,
            np.ma.masked_invalid(z),
            levels=lv[::2],
            colors="white",
            linewidths=0.6,
            alpha=0.8,
        )
        clabels = ax.clabel(lines, fmt=clabel_fmt, fontsize=8, colors="white")
        fig.colorbar(cs, ax=ax, label=f"{text} [{unit}]")
    handles += shade(ax, xx, yy, g["rule"])

    bx, by = getattr(base, x), getattr(base, y)
    here = dwell_grid(base, (x,), (np.array([bx]),))
    code = int(here["rule"][0])
    if code != 0:
        val = f"infeasible, {rule_labels(code)[1]}"
    elif metric == "stroke":
        val = f"{(base.d - base.e) * fl:.4g} {ul}"
    else:
        a = float(here["right" if metric == "dwell_right" else "left"][0])
        val = f"{math.degrees(a):.1f}°" if units == "deg" else f"{a / (2 * math.pi):.3f} rev"
    from matplotlib.lines import Line2D

    ax.plot([bx * fx], [by * fy], marker="*", ms=16, color="red", mec="white", mew=1.2, ls="none")
    handles.insert(
        0,
        Line2D(
            [],
            [],
            marker="*",
            ms=12,
            color="red",
            mec="white",
            ls="none",
            label=f"base design ({x} = {bx * fx:.4g} {ux}, {y} = {by * fy:.4g} {uy}): {val}",
        ),
    )
    ax.set_xlabel(param_label(x, units_))
    ax.set_ylabel(param_label(y, units_))
    ax.set_xlim(xv.min() * fx, xv.max() * fx)
    ax.set_ylim(yv.min() * fy, yv.max() * fy)
    ax.set_title(
        f"{capitalised(text)} [{unit}], kinematic\n"
        "(the same for any drive, cylinder model and impact law)\n"
        f"{others_text(base.to_dict(), (x, y))}",
        fontsize=10,
    )
    legend_below(fig, handles)
    drop_clipped_labels(fig, ax, clabels)
    return save(fig, output_stem(out, f"dwell_map_{metric}_{x}_{y}"))
