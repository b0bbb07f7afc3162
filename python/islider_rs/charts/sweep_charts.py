"""Charts of a sweep (an :class:`xarray.Dataset` from
:func:`islider_rs.sweep`): a map of a metric over two swept parameters and
line charts against one, with the kinematic prediction of the dwell times
overlaid and the designs without a result hatched by their reason."""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from .._params import Params
from .._vocab import PARAMS, check_name
from .figure import colours, legend_below, new_figure, output_stem, save
from .kinematic_grid import dwell_grid
from .labels import capitalised, metric_display, param_label, param_value, run_text
from .regions import extend, levels, mark_points, shade

_DWELLS = ("dwell_right", "dwell_left", "dwell_right_avg", "dwell_left_avg")
# the designs without a number that are not infeasible
_NOT_RUN = (-1, ("not run yet", "the sweep has not reached these designs"))
_NO_RESULT = (-2, ("no result", "no complete revolution within t_end"))


def _base_from_attrs(attrs: Mapping[str, Any]) -> Params:
    """The base design of a sweep, from its ``base_*`` attributes."""
    return Params(**{f: float(attrs[f"base_{f}"]) for f in PARAMS if f"base_{f}" in attrs})


def _check(ds, names: Sequence[str], metric: str) -> None:
    """Unknown dims or metrics: UnknownNameError with a did-you-mean (the
    core's one lookup)."""
    for n in names:
        check_name("swept parameter", n, [str(d) for d in ds.dims], "this sweep")
    known = [m for m in METRIC_NAMES if m in ds.data_vars]
    check_name("metric", metric, known, "this sweep")


def _select(ds, sel: Mapping[str, Any]):
    """ds.sel with nearest matching; returns (sub, description)."""
    parts = []
    for k, v in sel.items():
        if k not in ds.dims:
            raise ValueError(f"cannot select {k}={v!r}: {k!r} is not swept (dims: {list(ds.dims)})")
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
    coords = xr.broadcast(*[sub[d] for d in dims])
    coords = [c.transpose(*dims).values for c in coords]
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


def dynamic_map(
    ds,
    x: str = "d",
    y: str = "e",
    metric: str = "dwell_right",
    reduce: str | None = None,
    out: str | os.PathLike | None = None,
    kinematic_overlay: bool = True,
    **sel: Any,
) -> list[str]:
    """Filled contours of a sweep metric over two swept parameters.

    Other swept parameters: fix them with ``**sel`` (nearest value, e.g.
    ``k=100``) or reduce over them with ``reduce`` = "min", "max" or
    "mean". Dwell metrics are shown in ms, and (``kinematic_overlay``) the
    kinematic prediction 2 θ1/ω̄ (right) or (θ3 − θ2)/ω̄ (left), ω̄ the
    sweep's mean speed, is drawn as dashed contour lines on the same levels.
    Infeasible designs are hatched and labelled by the rule they break.
    Writes ``out``.png/.svg (default ``map_<metric>_<x>_<y>``); returns the
    paths.
    """
    _check(ds, (x, y), metric)
    if x == y:
        raise ValueError(f"x and y must differ (both {x!r})")
    sub, sel_text = _select(ds, sel)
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
        z = _reduce(z, others, reduce)
        if pred is not None:
            pred = _reduce(pred, others, reduce)
        if status is not None:
            status = status.max(dim=others)
    z = z.transpose(y, x)
    text, factor, unit = metric_display(metric)
    xv, yv = sub[x].values, sub[y].values
    xx, yy = np.meshgrid(xv, yv)
    zz = np.asarray(z.values, dtype=float) * factor

    fig, ax = new_figure()
    from matplotlib.lines import Line2D

    handles = []
    lv = None
    if np.isfinite(zz).any():
        lv = levels(zz)
        cs = ax.contourf(xx, yy, extend(zz), levels=lv, cmap="viridis")
        fig.colorbar(cs, ax=ax, label=f"{text} [{unit}]")
    else:
        ax.text(0.5, 0.5, "no results", transform=ax.transAxes, ha="center", fontsize=14)
    if pred is not None and lv is not None:
        pz = np.asarray(pred.transpose(y, x).values, dtype=float) * factor
        if np.isfinite(pz).sum() >= 4:
            lines = ax.contour(
                xx,
                yy,
                np.ma.masked_invalid(pz),
                levels=lv,
                colors="black",
                linestyles="--",
                linewidths=1.0,
            )
            ax.clabel(lines, fmt="%.4g", fontsize=8)
            sym = _prediction_symbol(metric)
            handles.append(
                Line2D(
                    [],
                    [],
                    color="black",
                    ls="--",
                    label=f"kinematic prediction {sym} [{unit}], ω̄ from the sweep",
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
    if mark_points(ax, xx, yy, zz):
        handles.append(
            Line2D(
                [], [], ls="none", marker=".", color="black", alpha=0.45, label="simulated designs"
            )
        )

    ax.set_xlabel(param_label(x))
    ax.set_ylabel(param_label(y))
    ax.set_xlim(xv.min(), xv.max())
    ax.set_ylim(yv.min(), yv.max())
    third = []
    if sel_text:
        third.append(sel_text)
    if others:
        third.append(f"{reduce} over {', '.join(others)}")
    title = _title(ds, text, unit)
    if third:
        title += "\n" + "; ".join(third)
    ax.set_title(title, fontsize=10)
    if handles:
        legend_below(fig, handles)
    return save(fig, output_stem(out, f"map_{metric}_{x}_{y}"))


def line_chart(
    ds,
    x: str,
    metric: str,
    hue: str | None = None,
    out: str | os.PathLike | None = None,
    kinematic_overlay: bool = True,
    **sel: Any,
) -> list[str]:
    """A sweep metric against one swept parameter ``x``, one line per value
    of ``hue`` (another swept parameter); the others fixed by ``**sel``.
    Dwell metrics in ms, with the kinematic prediction dashed. Writes
    ``out``.png/.svg (default ``line_<metric>_<x>``); returns the paths."""
    _check(ds, [x] + ([hue] if hue else []), metric)
    sub, sel_text = _select(ds, sel)
    rest = [d for d in sub[metric].dims if d not in (x, hue)]
    if rest:
        raise ValueError(
            f"{metric} also varies over {', '.join(rest)}: fix them "
            f"({', '.join(f'{o}=...' for o in rest)}) or pass hue=..."
        )
    text, factor, unit = metric_display(metric)
    pred = None
    if kinematic_overlay and metric in _DWELLS:
        pred = _kinematic_prediction(sub, metric)
    fig, ax = new_figure(7.6, 5.4)
    from matplotlib.lines import Line2D

    hue_values = sub[hue].values if hue else [None]
    cmap = colours(len(hue_values))
    xv = sub[x].values
    marker = "o" if len(xv) <= 25 else None
    for i, hv in enumerate(hue_values):
        pick = {hue: i} if hue else {}
        yv = np.asarray(sub[metric].isel(pick).transpose(x).values, dtype=float) * factor
        label = param_value(hue, hv) if hue else "simulated"
        ax.plot(xv, yv, marker=marker, ms=4, color=cmap[i], label=label)
        if pred is not None:
            pv = np.asarray(pred.isel(pick).transpose(x).values, dtype=float) * factor
            ax.plot(xv, pv, ls="--", lw=1.0, color=cmap[i])
    ax.set_xlabel(param_label(x))
    ax.set_ylabel(f"{text} [{unit}]")
    ax.grid(True, alpha=0.3)
    handles, _ = ax.get_legend_handles_labels()
    # the swept values without any result: shaded, with the reason
    vals = np.asarray(sub[metric].transpose(x, ...).values, dtype=float).reshape(len(xv), -1)
    empty = ~np.isfinite(vals).any(axis=1)
    if empty.any() and len(xv) > 1:
        from matplotlib.patches import Patch

        order = np.argsort(xv)
        xs = xv[order]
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
    if hue or pred is not None or empty.any():
        ax.legend(
            handles=handles, fontsize=8, title=param_label(hue) if hue else None, title_fontsize=8
        )
    title = _title(ds, text, unit)
    if sel_text:
        title += "\n" + sel_text
    ax.set_title(title, fontsize=10)
    return save(fig, output_stem(out, f"line_{metric}_{x}"))
