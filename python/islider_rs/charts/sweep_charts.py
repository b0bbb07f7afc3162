"""Charts of a sweep (an :class:`xarray.Dataset` from
:func:`islider_rs.sweep`): a map of a metric over two swept parameters
(:func:`sweep_map`: contours where the grid is dense enough, one cell per
design where it is not, the number of designs it rests on in its title)
and line charts against one (a colour bar instead of a legend for many
lines), with the kinematic prediction of the dwell times overlaid and the
designs without a result hatched by their reason, and the designs whose
staged model does not hold (``stage_model_holds`` = 0) cross-hatched."""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from .._params import Params
from .._vocab import PARAMS, check_name
from ..units import to_si
from . import model_fails
from .figure import colours, legend_below, new_figure, output_stem, save
from .kinematic_grid import dwell_grid
from .labels import (
    capitalised,
    metric_display,
    param_label,
    param_scale,
    param_value,
    run_text,
)
from .regions import (
    cell_edges,
    cells,
    dense_enough,
    drop_clipped_labels,
    extend,
    levels,
    mark_points,
    shade,
)

#: The gid of the mark on designs whose staged model does not hold.
MODEL_FAILS_GID = model_fails.GID

#: Hue values above which a line chart shows a colour bar, not a legend.
LEGEND_MAX = 8

_DWELLS = ("dwell_right", "dwell_left", "dwell_right_avg", "dwell_left_avg")
# the designs without a number that are not infeasible
_NOT_RUN = (-1, ("not run yet", "the sweep has not reached these designs"))
_NO_RESULT = (-2, ("no result", "no complete revolution within t_end"))


def _base_from_attrs(attrs: Mapping[str, Any]) -> Params:
    """The base design of a sweep, from its ``base_*`` attributes."""
    return Params(**{f: float(attrs[f"base_{f}"]) for f in PARAMS if f"base_{f}" in attrs})


def _check(ds, names: Sequence[str], metric: str) -> str:
    """The metric's current name (a renamed one warns); unknown dims or
    metrics: UnknownNameError with a did-you-mean (the core's one lookup)."""
    for n in names:
        check_name("swept parameter", n, [str(d) for d in ds.dims], "this sweep")
    known = [m for m in METRIC_NAMES if m in ds.data_vars]
    return check_name("metric", metric, known, "this sweep")


def select_nearest(ds, sel: Mapping[str, Any]):
    """ds.sel with nearest matching (a parameter's value bare in SI, or with
    a unit: "86.65 mm"); returns (sub, description)."""
    parts = []
    for k, v in sel.items():
        if k not in ds.dims:
            raise ValueError(f"cannot select {k}={v!r}: {k!r} is not swept (dims: {list(ds.dims)})")
        if k in PARAMS:  # "86.65 mm" or a pint Quantity: to the parameter's SI unit
            v = to_si(v, PARAMS[k].unit, k, plausible=False)
        try:
            v = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"{k}={v!r} must be a number") from None
        ds = ds.sel({k: v}, method="nearest")
        parts.append(param_value(k, float(ds[k])))
    return ds, ", ".join(parts)


def _reduce(da, dims: Sequence[str], how: str):
    if how not in ("min", "max", "mean"):
        raise ValueError(f"reduce={how!r} must be 'min', 'max' or 'mean'")
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        return getattr(da, how)(dim=list(dims), skipna=True)


def _kinematic_prediction(sub, metric: str):
    """2 θ1 / ω̄ or (θ3 − θ2) / ω̄ [s] at every point of ``sub`` (same dims),
    ω̄ = the sweep's omega_mean (omega_mean_avg for an _avg dwell)."""
    import xarray as xr

    omega_name = "omega_mean_avg" if metric.endswith("_avg") else "omega_mean"
    da = sub[metric]
    dims = list(da.dims)
    coords = [c.transpose(*dims).values for c in xr.broadcast(*[sub[d] for d in dims])]
    g = dwell_grid(_base_from_attrs(sub.attrs), dims, coords)
    ang = g["right"] if metric.startswith("dwell_right") else g["left"]
    omega = sub[omega_name].transpose(*dims).values
    with np.errstate(all="ignore"):
        pred = ang / omega
    return xr.DataArray(pred, dims=dims, coords=da.coords)


def _prediction_symbol(metric: str) -> str:
    return "2θ1/ω̄" if metric.startswith("dwell_right") else "(θ3 − θ2)/ω̄"


def _done_text(ds) -> str:
    if "done" in ds.data_vars:
        done = int(np.asarray(ds["done"]).astype(bool).sum())
        total = int(np.prod([ds.sizes[d] for d in ds["done"].dims]))
        if done < total:
            return f" — partial: {done} of {total} designs run"
    return ""


def _title(ds, text: str, unit: str) -> str:
    return f"{capitalised(text)} [{unit}]{_done_text(ds)}\n{run_text(ds.attrs)}"


def dynamic_map(*args: Any, **kwargs: Any) -> list[str]:
    """Deprecated name of :func:`sweep_map`; kept for one release."""
    warnings.warn(
        "charts.dynamic_map is now charts.sweep_map; the old name goes in the next release.",
        DeprecationWarning,
        stacklevel=2,
    )
    return sweep_map(*args, **kwargs)


def sweep_map(
    ds,
    x: str = "d",
    y: str = "e",
    metric: str = "dwell_right",
    reduce: str | None = None,
    out: str | os.PathLike | None = None,
    kinematic_overlay: bool = True,
    points: bool | None = None,
    units: Any = None,
    **sel: Any,
) -> list[str]:
    """A sweep metric over two swept parameters (a figure).

    With at least 8 values on both axes: filled contours; with fewer, one
    cell per design with its value written in it (no contours between a
    handful of points). The title says how many designs the map rests on.
    Other swept parameters: fix them with ``**sel`` (nearest value, e.g.
    ``k=100``) or reduce over them with ``reduce`` = "min", "max" or
    "mean". Values and axes in the display ``units`` (default: dwell
    times in ms, lengths in mm, speeds in rpm); with ``kinematic_overlay``
    the kinematic prediction 2 θ1/ω̄ (right) or (θ3 − θ2)/ω̄ (left), ω̄ the
    sweep's mean speed, is drawn as dashed contours on the same levels
    (written under each value in cells). ``points``: mark each simulated
    design (None: only up to 200 of them, on contour maps). Infeasible
    designs are hatched and labelled by the rule they break; with a
    ``stage_model_holds`` column (a sweep with ``loads=True``) the designs
    whose staged model does not hold (0) are cross-hatched in red over
    their values (with ``reduce``: where any reduced design fails). Writes
    ``out``.png/.svg (default ``map_<metric>_<x>_<y>``); returns the paths.
    """
    metric = _check(ds, (x, y), metric)
    if x == y:
        raise ValueError(f"x and y must differ (both {x!r})")
    sub, sel_text = select_nearest(ds, sel)
    others = [d for d in sub[metric].dims if d not in (x, y)]
    if others and reduce is None:
        raise ValueError(
            f"{metric} also varies over {', '.join(others)}: fix them "
            f"({', '.join(f'{o}=...' for o in others)}) or pass reduce='min'|'max'|'mean'"
        )
    for n in (x, y):
        if sub.sizes[n] < 2:
            raise ValueError(f"{n!r} has {sub.sizes[n]} value: a map needs at least 2")
    z = sub[metric]
    status = sub["status"] if "status" in sub else None
    pred = None
    if kinematic_overlay and metric in _DWELLS:
        pred = _kinematic_prediction(sub, metric)
    if others:
        assert reduce is not None  # checked above
        z = _reduce(z, others, reduce)
        if pred is not None:
            pred = _reduce(pred, others, reduce)
        if status is not None:
            status = status.max(dim=others)
    z = z.transpose(y, x)
    text, factor, unit = metric_display(metric, units)
    fx, fy = param_scale(x, units)[0], param_scale(y, units)[0]
    xv, yv = sub[x].values, sub[y].values
    xx, yy = np.meshgrid(xv * fx, yv * fy)
    zz = np.asarray(z.values, dtype=float) * factor
    pz = None
    if pred is not None:
        pz = np.asarray(pred.transpose(y, x).values, dtype=float) * factor
    dense = dense_enough(zz)

    fig, ax = new_figure()
    from matplotlib.lines import Line2D

    handles = []
    clabels = []
    lv = None
    if np.isfinite(zz).any():
        lv = levels(zz)
        if dense:
            cs = ax.contourf(xx, yy, extend(zz), levels=lv, cmap="viridis")
        else:

            def value_text(iy: int, ix: int) -> str:
                v = f"{zz[iy, ix]:.4g}"
                if pz is not None and np.isfinite(pz[iy, ix]):
                    v += f"\n({pz[iy, ix]:.4g})"
                return v

            cs = cells(ax, xx, yy, zz, lv, annotate=value_text)
        fig.colorbar(cs, ax=ax, label=f"{text} [{unit}]")
    else:
        ax.text(0.5, 0.5, "no results", transform=ax.transAxes, ha="center", fontsize=14)
    if pz is not None and lv is not None:
        sym = _prediction_symbol(metric)
        if dense and np.isfinite(pz).sum() >= 4:
            lines = ax.contour(
                xx,
                yy,
                np.ma.masked_invalid(pz),
                levels=lv,
                colors="black",
                linestyles="--",
                linewidths=1.0,
            )
            clabels = ax.clabel(lines, fmt="%.4g", fontsize=8)
            handles.append(
                Line2D(
                    [],
                    [],
                    color="black",
                    ls="--",
                    label=f"kinematic prediction {sym} [{unit}], ω̄ from the sweep",
                )
            )
        elif not dense:
            handles.append(
                Line2D(
                    [],
                    [],
                    ls="none",
                    label=f"in each cell: simulated [{unit}], below in brackets the kinematic "
                    f"prediction {sym}, ω̄ from the sweep",
                )
            )
    # infeasible and unfinished designs
    # (codes > 0: the rule broken, labelled from the rule table)
    codes = np.zeros(zz.shape, dtype=np.int32)
    if status is not None:
        st = np.asarray(status.transpose(y, x).values)
        codes = np.where(st > 0, st, 0).astype(np.int32)
        codes = np.where((codes == 0) & (st < 0), _NOT_RUN[0], codes)
    codes = np.where((codes == 0) & ~np.isfinite(zz), _NO_RESULT[0], codes)
    handles += shade(ax, xx, yy, codes, dict([_NOT_RUN, _NO_RESULT]))
    # designs that ran but whose staged model does not hold (sweeps with loads=True)
    mark = model_fails.hatch_map(ax, sub, x, y, others, xv * fx, yv * fy)
    if mark is not None:
        handles.append(mark)
    if dense and mark_points(ax, xx, yy, zz, points):
        handles.append(
            Line2D(
                [],
                [],
                ls="none",
                marker="o",
                ms=3,
                mfc="none",
                mec="0.4",
                label="simulated designs",
            )
        )

    ax.set_xlabel(param_label(x, units))
    ax.set_ylabel(param_label(y, units))
    if dense:
        ax.set_xlim(xx.min(), xx.max())
        ax.set_ylim(yy.min(), yy.max())
    else:  # the cells' outer edges
        ax.set_xlim(*_cell_edges(xv * fx))
        ax.set_ylim(*_cell_edges(yv * fy))
    third = []
    if sel_text:
        third.append(sel_text)
    if others:
        third.append(f"{reduce} over {', '.join(others)}")
    n_designs = int(np.isfinite(zz).sum())
    how = "contours between them" if dense else "one cell each (too few for contours)"
    third.append(
        f"rests on {n_designs} simulated designs ({len(xv)} × {len(yv)}"
        + (f", of {int(np.prod([sub.sizes[d] for d in sub[metric].dims]))}" if others else "")
        + f"); {how}"
    )
    title = _title(ds, text, unit) + "\n" + "; ".join(third)
    ax.set_title(title, fontsize=9.5)
    if handles:
        legend_below(fig, handles)
    drop_clipped_labels(fig, ax, clabels)
    return save(fig, output_stem(out, f"map_{metric}_{x}_{y}"))


def _cell_edges(v: np.ndarray) -> tuple[float, float]:
    """The outer edges of cells centred on the values v."""
    lo, hi = cell_edges(v)
    return float(lo.min()), float(hi.max())


def line_chart(
    ds,
    x: str,
    metric: str,
    hue: str | None = None,
    out: str | os.PathLike | None = None,
    kinematic_overlay: bool = True,
    units: Any = None,
    **sel: Any,
) -> list[str]:
    """A sweep metric against one swept parameter ``x``, one line per value
    of ``hue`` (another swept parameter); the others fixed by ``**sel``.
    Up to 8 hue values get a legend, more a colour bar of the hue. Values
    and axes in the display ``units`` (default: ms, mm, rpm), dwell metrics
    with the kinematic prediction dashed; with a ``stage_model_holds``
    column the designs whose staged model does not hold (0) get a red
    cross. Writes ``out``.png/.svg (default ``line_<metric>_<x>``);
    returns the paths."""
    metric = _check(ds, [x] + ([hue] if hue else []), metric)
    sub, sel_text = select_nearest(ds, sel)
    rest = [d for d in sub[metric].dims if d not in (x, hue)]
    if rest:
        raise ValueError(
            f"{metric} also varies over {', '.join(rest)}: fix them "
            f"({', '.join(f'{o}=...' for o in rest)}) or pass hue=..."
        )
    text, factor, unit = metric_display(metric, units)
    fx, _ = param_scale(x, units)
    pred = None
    if kinematic_overlay and metric in _DWELLS:
        pred = _kinematic_prediction(sub, metric)
    fig, ax = new_figure(7.6, 5.4)
    from matplotlib.lines import Line2D

    hue_values: Any = sub[hue].values if hue else [None]
    many = hue is not None and len(hue_values) > LEGEND_MAX
    if hue is not None and many:
        from matplotlib import colormaps
        from matplotlib.colors import Normalize

        fh, uh = param_scale(hue, units)
        norm = Normalize(float(np.min(hue_values)) * fh, float(np.max(hue_values)) * fh)
        cmap = [colormaps["viridis"](norm(float(v) * fh)) for v in hue_values]
    else:
        cmap = colours(len(hue_values))
    xv = sub[x].values
    marker = "o" if len(xv) <= 25 and not many else None
    failed_x: list[np.ndarray] = []
    failed_y: list[np.ndarray] = []
    for i, hv in enumerate(hue_values):
        pick = {hue: i} if hue else {}
        yv = np.asarray(sub[metric].isel(pick).transpose(x).values, dtype=float) * factor
        if "stage_model_holds" in sub.data_vars:
            fails = np.asarray(sub["stage_model_holds"].isel(pick).transpose(x).values) == 0.0
            failed_x.append(xv[fails] * fx)
            failed_y.append(yv[fails])
        label = param_value(hue, hv) if hue and not many else ("_" if many else "simulated")
        ax.plot(xv * fx, yv, marker=marker, ms=4, color=cmap[i], label=label)
        if pred is not None:
            pv = np.asarray(pred.isel(pick).transpose(x).values, dtype=float) * factor
            ax.plot(xv * fx, pv, ls="--", lw=1.0, color=cmap[i])
    if hue is not None and many:
        from matplotlib.cm import ScalarMappable

        fig.colorbar(
            ScalarMappable(norm=norm, cmap="viridis"),
            ax=ax,
            label=f"{param_label(hue, units)}: {len(hue_values)} lines",
        )
    ax.set_xlabel(param_label(x, units))
    ax.set_ylabel(f"{text} [{unit}]")
    ax.grid(True, alpha=0.3)
    handles, _ = ax.get_legend_handles_labels()
    # the designs whose staged model does not hold: a red cross on their point
    crosses = model_fails.cross_points(ax, failed_x, failed_y)
    marked = crosses is not None
    if crosses is not None:
        handles.append(crosses)
    # the swept values without any result: shaded, with the reason
    vals = np.asarray(sub[metric].transpose(x, ...).values, dtype=float).reshape(len(xv), -1)
    empty = ~np.isfinite(vals).any(axis=1)
    if empty.any() and len(xv) > 1:
        from matplotlib.patches import Patch

        order = np.argsort(xv)
        xs = xv[order] * fx
        mids = np.concatenate([[xs[0]], 0.5 * (xs[1:] + xs[:-1]), [xs[-1]]])
        for k in np.flatnonzero(empty[order]):
            ax.axvspan(mids[k], mids[k + 1], facecolor="0.88", hatch="//", edgecolor="0.5", lw=0)
        why = "no complete revolution in t_end"
        if "status" in sub:
            st = np.asarray(sub["status"].transpose(x, ...).values).reshape(len(xv), -1)
            why = "infeasible designs" if (st[empty] > 0).any() else why
        handles.append(
            Patch(facecolor="0.88", hatch="//", edgecolor="0.5", label=f"no result: {why}")
        )
        ax.set_xlim(xs[0], xs[-1])
    if pred is not None:
        sym = _prediction_symbol(metric)
        if hue:
            handles.append(Line2D([], [], color="0.3", label="solid: simulated"))
        handles.append(Line2D([], [], color="0.3", ls="--", label=f"dashed: kinematic {sym}"))
    if handles and (hue or pred is not None or empty.any() or marked):
        title = param_label(hue, units) if hue and not many else None
        if many:  # below the axes: nothing over the curves
            legend_below(fig, handles, ncols=min(3, len(handles)))
        elif marked:  # the crosses' long entry: below the axes, off the curves
            fig.legend(
                handles=handles, loc="outside lower center", ncols=2 if hue else 1, fontsize=8,
                title=title, title_fontsize=8, frameon=False,
            )  # fmt: skip
        else:
            ax.legend(handles=handles, fontsize=8, title=title, title_fontsize=8)
    title = _title(ds, text, unit)
    if sel_text:
        title += "\n" + sel_text
    ax.set_title(title, fontsize=10)
    return save(fig, output_stem(out, f"line_{metric}_{x}"))
