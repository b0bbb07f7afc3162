"""Charts of the mechanism's design space: kinematic dwell maps, maps and
line charts of sweep metrics. Every chart is written as PNG and SVG with
labelled axes and units, a colour bar with units, and a title stating the
drive, cylinder model and impact law ("kinematic" for kinematic maps).

Matplotlib's object API only (no pyplot, no global state, no windows).
Physics stays in the Rust core: the kinematic predictions come from
:func:`islider_rs.dwell_angles`, the dynamic numbers from a sweep.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._api import METRIC_NAMES, METRIC_UNITS, dwell_angles
from ._api import dwell_map as _dwell_angles_many
from ._core import DesignError, __version__
from ._labels import METRIC_LONG_NAMES, PARAM_LONG_NAMES
from ._params import _DEFAULTS, FIELDS, UNITS, Params

__all__ = ["chart_store", "dwell_map", "dynamic_map", "line_chart"]

# one hatch per rule code (DesignError.rule), so a rule looks the same on every map
# (-1: not run yet, -2: no complete revolution)
_RULE_HATCHES = {
    4: "//",
    5: "\\\\",
    6: "x",
    7: "..",
    8: "--",
    9: "|",
    2: "*",
    1: "O",
    -1: "++",
    -2: "oo",
}
_HATCHES = ("xx", "//", "\\\\", "..")
_NEG = {"<": "≥", ">": "≤", "<=": ">", ">=": "<"}
_DWELLS = ("dwell_right", "dwell_left", "dwell_right_avg", "dwell_left_avg")


# --------------------------------------------------------------------------
# the kinematic grid (one helper, so a vectorised core function can replace it)


def _dwell_grid(base: Params, names: Sequence[str], grids: Sequence[Any]) -> dict[str, Any]:
    """Kinematic dwell angles over a grid.

    names: Params fields; grids: arrays (broadcast to one shape) of their
    values, the other fields from ``base``. Returns a dict: ``right``,
    ``left`` [rad] (NaN where infeasible), ``rule`` (int, 0 = feasible,
    else :attr:`DesignError.rule`), ``reasons`` {rule: (param, message)}
    (the first message per rule) and ``values`` {field: array} for every
    field (the grid's, or base's broadcast).
    """
    arrays = np.broadcast_arrays(*[np.asarray(g, dtype=np.float64) for g in grids])
    shape = arrays[0].shape if arrays else ()
    bd = base.to_dict()
    flat = [np.ascontiguousarray(a.ravel()) for a in arrays]
    m = _dwell_angles_many(base, dict(zip(names, flat, strict=True)))
    right = m["right"].reshape(shape)
    left = m["left"].reshape(shape)
    rule = m["status"].astype(np.int32).reshape(shape)
    # one message per broken rule, from the first design that breaks it
    reasons: dict[int, tuple[str, str]] = {}
    codes, first = np.unique(m["status"], return_index=True)
    for code, i in zip(codes, first, strict=True):
        if code == 0:
            continue
        kw = dict(bd)
        for n, f in zip(names, flat, strict=True):
            kw[n] = float(f[i])
        try:
            Params(**kw)
        except DesignError as exc:
            reasons[int(code)] = (getattr(exc, "param", "?"), str(exc))
    values = {f: np.full(shape, bd[f]) for f in FIELDS}
    for n, a in zip(names, arrays, strict=True):
        values[n] = np.array(a)
    return {"right": right, "left": left, "rule": rule, "reasons": reasons, "values": values}


# --------------------------------------------------------------------------
# labels


_SYMBOL = {"mu": "μ"}
_PARAM_TEXT = {k: f"{v} {_SYMBOL.get(k, k)}" for k, v in PARAM_LONG_NAMES.items()}
_METRIC_TEXT = METRIC_LONG_NAMES

_DISPLAY = {"s": (1e3, "ms"), "m": (1e3, "mm")}


def _unit_text(unit: str) -> str:
    return {"1": "-", "m/s^2": "m/s²", "N m": "N·m"}.get(unit, unit)


def _param_label(name: str) -> str:
    unit = _unit_text(UNITS.get(name, ""))
    return f"{_PARAM_TEXT.get(name, name)} [{unit}]"


def _metric_display(name: str) -> tuple[str, float, str]:
    """(description, factor, unit) for showing a metric."""
    unit = METRIC_UNITS.get(name, "")
    factor, shown = _DISPLAY.get(unit, (1.0, unit)) if name != "revolutions" else (1.0, unit)
    base = name[:-4] if name.endswith("_avg") else name
    text = _METRIC_TEXT.get(base, name)
    if name.endswith("_avg"):
        text += " (mean over revolutions)"
    return text, factor, _unit_text(shown)


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def _generic_reason(message: str) -> str:
    """'d=0.3 must be < l2+l3+ls=0.18: ...' -> 'd must be < l2+l3+ls: ...'."""
    return re.sub(r"=\s*(?:-?\d[\d.]*(?:e[-+]?\d+)?|NaN|-?inf)", "", message)


def _rule_labels(message: str) -> tuple[str, str]:
    """(short, long) labels for an infeasible region, from a DesignError
    message: ('d ≥ l2+l3+ls', 'the slider never reaches the right stop')."""
    generic = _generic_reason(message)
    m = re.match(r"^(\S+) must be ([<>]=?) ([^:]+)(?::\s*(.*))?$", generic)
    if not m:
        return generic.split(":")[0], generic
    param, op, rhs, why = m.groups()
    rhs = rhs.strip().replace("2*l1", "2·l1").replace("-", " − ").replace("+", " + ")
    short = f"{param} {_NEG[op]} {rhs}"
    return short, (why or generic).strip()


def _drive_text(attrs: Mapping[str, Any]) -> str:
    kind = attrs.get("drive", "?")
    if kind == "ConstantSpeed":
        return f"constant speed ω = {_fmt(attrs.get('drive_omega', math.nan))} rad/s"
    if kind == "DcMotor":
        return f"DC motor, VT = {_fmt(attrs.get('drive_vt', math.nan))} V"
    if kind == "PmServo":
        if "drive_iq" in attrs:
            return f"PM servo, iq = {_fmt(attrs['drive_iq'])} A"
        if "drive_speed_ref" in attrs:
            return f"PM servo, speed reference {_fmt(attrs['drive_speed_ref'])} rad/s"
        return "PM servo"
    return str(kind)


def _run_text(attrs: Mapping[str, Any]) -> str:
    text = (
        f"{_drive_text(attrs)}, {attrs.get('cylinder', '?')} cylinder, "
        f"{attrs.get('impact', '?')} impacts"
    )
    if attrs.get("mechanism", "intermittent") != "intermittent":
        text += f", {attrs['mechanism']} mechanism"
    if "t_end" in attrs:
        text += f", t_end = {_fmt(attrs['t_end'])} s"
    return text


def _base_from_attrs(attrs: Mapping[str, Any]) -> Params:
    kw = {f: float(attrs[f"base_{f}"]) for f in FIELDS if f"base_{f}" in attrs}
    return Params(**kw)


def _others_text(base: Params, shown: Sequence[str]) -> str:
    """The base fields that differ from the paper's, for a subtitle."""
    diff = [
        f"{f} = {_fmt(v)} {_unit_text(UNITS[f])}"
        for f, v in base.to_dict().items()
        if f not in shown and v != _DEFAULTS[f]
    ]
    if not diff:
        return "other parameters: the paper's section 5 values"
    return "other parameters as the paper's except " + ", ".join(diff)


# --------------------------------------------------------------------------
# figure plumbing


def _figure(width: float = 7.6, height: float = 6.2):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    return fig, fig.add_subplot()


def _outputs(out: str | os.PathLike | None, default: str) -> tuple[Path, Path]:
    stem = Path(default if out is None else os.fspath(out))
    if stem.suffix.lower() in (".png", ".svg"):
        stem = stem.with_suffix("")
    stem.parent.mkdir(parents=True, exist_ok=True)
    return stem.with_name(stem.name + ".png"), stem.with_name(stem.name + ".svg")


def _save(fig, out, default: str) -> list[str]:
    png, svg = _outputs(out, default)
    title = " / ".join(line.strip() for line in fig.axes[0].get_title().splitlines())
    meta = {"Title": title, "Creator": f"islider_rs {__version__}"}
    fig.savefig(png, dpi=150, metadata={"Title": title, "Software": meta["Creator"]})
    fig.savefig(svg, metadata=meta)
    return [str(png), str(svg)]


def _levels(z: np.ndarray, n: int = 12) -> np.ndarray:
    from matplotlib.ticker import MaxNLocator

    finite = z[np.isfinite(z)]
    lo, hi = float(finite.min()), float(finite.max())
    if hi - lo <= 1e-12 * max(1.0, abs(hi)):
        pad = max(abs(hi) * 1e-3, 1e-9)
        return np.array([lo - pad, hi + pad])
    return MaxNLocator(nbins=n).tick_values(lo, hi)


def _extend(z: np.ndarray) -> np.ma.MaskedArray:
    """z with one ring of NaN points next to finite ones set to the mean of
    their finite neighbours, masked elsewhere: the filled contours then
    reach half-way to the infeasible points, where the hatching starts, and
    a single row or column of results still shows."""
    f = np.isfinite(z)
    vals = np.pad(np.where(f, z, 0.0), 1)
    cnt = np.pad(f.astype(float), 1)
    total = np.zeros(z.shape)
    n = np.zeros(z.shape)
    ny, nx = z.shape
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            total += vals[1 + dy : 1 + dy + ny, 1 + dx : 1 + dx + nx]
            n += cnt[1 + dy : 1 + dy + ny, 1 + dx : 1 + dx + nx]
    out = np.array(z, dtype=float)
    ring = ~f & (n > 0)
    out[ring] = total[ring] / n[ring]
    return np.ma.masked_invalid(out)


def _mark_points(ax, xx, yy, z) -> bool:
    """Small dots at the designs of a coarse sweep (where the numbers are)."""
    ok = np.isfinite(z)
    if xx.shape[0] > 30 or xx.shape[1] > 30 or not ok.any():
        return False
    ax.plot(xx[ok], yy[ok], ls="none", marker=".", ms=4, color="black", alpha=0.45, clip_on=False)
    return True


def _label_region(ax, xx, yy, mask, iy, ix, text: str, rotation: float) -> None:
    """Write ``text`` in a hatched region: at the centre of its bounding box
    (half a grid step beyond its points, clipped to the axes) if that lies
    in it, else at its most central point; kept inside the axes."""
    ny, nx = mask.shape
    fx, fy = ix / max(1, nx - 1), iy / max(1, ny - 1)  # axes fractions of the points
    hx, hy = 0.5 / max(1, nx - 1), 0.5 / max(1, ny - 1)
    bx = 0.5 * (max(0.0, fx.min() - hx) + min(1.0, fx.max() + hx))
    by = 0.5 * (max(0.0, fy.min() - hy) + min(1.0, fy.max() + hy))
    style = {
        "rotation": rotation,
        "fontsize": 9,
        "clip_on": True,
        "bbox": {"boxstyle": "round", "fc": "white", "ec": "0.5", "alpha": 0.9},
    }
    if mask[int(round(by * (ny - 1))), int(round(bx * (nx - 1)))]:
        ax.text(bx, by, text, ha="center", va="center", transform=ax.transAxes, **style)
        return
    j = np.argmin((fy - fy.mean()) ** 2 + (fx - fx.mean()) ** 2)
    ax.text(
        xx[iy[j], ix[j]],
        yy[iy[j], ix[j]],
        text,
        ha="left" if fx[j] < 0.15 else "right" if fx[j] > 0.85 else "center",
        va="bottom" if fy[j] < 0.15 else "top" if fy[j] > 0.85 else "center",
        **style,
    )


def _shade(ax, xx, yy, codes: np.ndarray, labels: Mapping[int, tuple[str, str]]) -> list:
    """Hatch each region where ``codes`` == a non-zero code; returns legend
    handles. Large regions also get their short label written inside."""
    from matplotlib.patches import Patch

    handles = []
    present = [int(c) for c in np.unique(codes) if c != 0]
    if present:  # grey under all of them: no white seams where two rules meet
        ax.contourf(xx, yy, (codes != 0).astype(float), levels=[0.5, 1.5], colors=["0.88"])
    for i, code in enumerate(present):
        mask = (codes == code).astype(float)
        hatch = _RULE_HATCHES.get(code, _HATCHES[i % len(_HATCHES)])
        short, long = labels.get(code, (f"status {code}", "infeasible"))
        # the boundary half-way between grid points; the colours reach it (_extend)
        ax.contourf(
            xx, yy, mask, levels=[0.5, 1.5], colors=["0.88"], hatches=[hatch], extend="neither"
        )
        handles.append(
            Patch(facecolor="0.88", edgecolor="0.35", hatch=hatch, label=f"{short}: {long}")
        )
        iy, ix = np.nonzero(mask)
        wide = (ix.max() - ix.min() + 1) / mask.shape[1]
        tall = (iy.max() - iy.min() + 1) / mask.shape[0]
        along = wide < 0.25 and tall > wide  # a tall strip: write along it
        if mask.mean() > 0.02 and (
            (not along and wide >= 0.3 and tall >= 0.07) or (along and tall >= 0.3 and wide >= 0.05)
        ):
            _label_region(ax, xx, yy, mask, iy, ix, short, rotation=90 if along else 0)
    return handles


# --------------------------------------------------------------------------
# kinematic dwell map


def _default_values(name: str, base: Params, n: int) -> np.ndarray:
    b = base.to_dict()
    if name in ("d", "e"):
        big_l, span = b["l2"] + b["l3"] + b["ls"], 2 * b["l1"]
        lo = max(1e-4, min(big_l - span, b["l2"] + b["l3"]) - 0.1 * span)
        return np.linspace(lo, big_l + 0.1 * span, n)
    v = b[name]
    if v == 0:
        return np.linspace(0.0, 1.0, n)
    return np.linspace(0.5 * v, 1.5 * v, n)


def dwell_map(
    base: Params | None = None,
    x: str = "d",
    y: str = "e",
    x_values: Any = None,
    y_values: Any = None,
    metric: str = "dwell_right",
    units: str = "deg",
    out: str | os.PathLike | None = None,
    resolution: int = 121,
) -> list[str]:
    """Filled contours of a kinematic quantity over two Params fields.

    metric: "dwell_right" (2 θ1), "dwell_left" (θ3 − θ2) in ``units``
    "deg" or "fraction" (of a revolution), or "stroke" (d − e [m]).
    x, y: any two Params fields (e.g. d and e, or l1 and d); x_values,
    y_values: their values (default: a range that shows the feasibility
    boundaries, ``resolution`` points). The infeasible region is hatched
    and labelled by the rule it breaks; ``base`` (default: the paper's
    design) is marked. Writes ``out``.png and ``out``.svg (default
    ``dwell_map_<metric>_<x>_<y>`` in the working directory) and returns
    their paths.
    """
    if base is None:
        base = Params()
    if not isinstance(base, Params):
        raise TypeError(f"base must be islider_rs.Params, not {type(base).__name__}")
    for axis, name in (("x", x), ("y", y)):
        if name not in FIELDS:
            raise ValueError(f"{axis}={name!r} must be a Params field ({', '.join(FIELDS)})")
    if x == y:
        raise ValueError(f"x and y must differ (both {x!r})")
    if metric not in ("dwell_right", "dwell_left", "stroke"):
        raise ValueError(f"metric={metric!r} must be 'dwell_right', 'dwell_left' or 'stroke'")
    if units not in ("deg", "fraction"):
        raise ValueError(f"units={units!r} must be 'deg' or 'fraction'")
    xv = _default_values(x, base, resolution) if x_values is None else np.asarray(x_values, float)
    yv = _default_values(y, base, resolution) if y_values is None else np.asarray(y_values, float)
    for axis, v in (("x_values", xv), ("y_values", yv)):
        if v.ndim != 1 or v.size < 2 or not np.isfinite(v).all():
            raise ValueError(f"{axis} must be at least 2 finite values in 1-D")
    xx, yy = np.meshgrid(xv, yv)
    g = _dwell_grid(base, (x, y), (xx, yy))

    if metric == "stroke":
        z = np.where(g["rule"] == 0, g["values"]["d"] - g["values"]["e"], np.nan)
        text, unit = "slider stroke d − e", "m"
        fmt = "%.3f"
    else:
        ang = g["right"] if metric == "dwell_right" else g["left"]
        sym = "2θ1" if metric == "dwell_right" else "θ3 − θ2"
        where = "right" if metric == "dwell_right" else "left"
        if units == "deg":
            z, unit, fmt = np.degrees(ang), "deg", "%.0f"
        else:
            z, unit, fmt = ang / (2 * np.pi), "fraction of a revolution", "%.2f"
        text = f"dwell angle at the {where} stop, {sym}"

    fig, ax = _figure()
    handles = []
    if np.isfinite(z).any():
        levels = _levels(z)
        cs = ax.contourf(xx, yy, _extend(z), levels=levels, cmap="viridis")
        lines = ax.contour(
            xx,
            yy,
            np.ma.masked_invalid(z),
            levels=levels[::2],
            colors="white",
            linewidths=0.6,
            alpha=0.8,
        )
        ax.clabel(lines, fmt=fmt, fontsize=8, colors="white")
        fig.colorbar(cs, ax=ax, label=f"{text} [{unit}]")
    reasons = {c: _rule_labels(msg) for c, (_, msg) in g["reasons"].items()}
    handles += _shade(ax, xx, yy, g["rule"], reasons)

    bx, by = getattr(base, x), getattr(base, y)
    if metric == "stroke":
        val = f"{base.d - base.e:.3f} m"
    else:
        r, left = dwell_angles(base)
        a = r if metric == "dwell_right" else left
        val = f"{math.degrees(a):.1f}°" if units == "deg" else f"{a / (2 * math.pi):.3f} rev"
    from matplotlib.lines import Line2D

    ax.plot([bx], [by], marker="*", ms=16, color="red", mec="white", mew=1.2, ls="none")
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
            label=f"current design ({x} = {_fmt(bx)}, {y} = {_fmt(by)}): {val}",
        ),
    )
    ax.set_xlabel(_param_label(x))
    ax.set_ylabel(_param_label(y))
    ax.set_xlim(xv.min(), xv.max())
    ax.set_ylim(yv.min(), yv.max())
    ax.set_title(
        f"{text[0].upper()}{text[1:]} [{unit}], kinematic\n"
        "(the same for any drive, cylinder model and impact law)\n"
        f"{_others_text(base, (x, y))}",
        fontsize=10,
    )
    fig.legend(
        handles=handles,
        loc="outside lower center",
        fontsize=8,
        frameon=False,
        handlelength=3.0,
        handleheight=1.6,
    )
    return _save(fig, out, f"dwell_map_{metric}_{x}_{y}")


# --------------------------------------------------------------------------
# sweep charts


def _check(ds, names: Sequence[str], metric: str) -> None:
    for n in names:
        if n not in ds.dims:
            raise ValueError(
                f"{n!r} is not a swept parameter of this sweep (dims: {list(ds.dims)})"
            )
    if metric not in ds.data_vars:
        known = [m for m in METRIC_NAMES if m in ds.data_vars]
        raise ValueError(f"metric={metric!r} is not in this sweep (metrics: {', '.join(known)})")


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
        parts.append(f"{k} = {_fmt(float(ds[k]))} {_unit_text(UNITS.get(k, ''))}")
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
    g = _dwell_grid(_base_from_attrs(sub.attrs), dims, coords)
    ang = g["right"] if metric.startswith("dwell_right") else g["left"]
    omega = sub[omega_name].transpose(*dims).values
    with np.errstate(all="ignore"):
        pred = ang / omega
    return xr.DataArray(pred, dims=dims, coords=da.coords), g


def _done_text(ds) -> str:
    if "done" in ds.data_vars:
        done = int(np.asarray(ds["done"]).astype(bool).sum())
        total = int(np.prod([ds.sizes[d] for d in ds["done"].dims]))
        if done < total:
            return f" — partial: {done} of {total} designs run"
    return ""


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
    pred = g = None
    if kinematic_overlay and metric in _DWELLS:
        pred, g = _kinematic_prediction(sub, metric)
    if others:
        z = _reduce(z, others, reduce)
        if pred is not None:
            pred = _reduce(pred, others, reduce)
        if status is not None:
            status = status.max(dim=others)
    z = z.transpose(y, x)
    text, factor, unit = _metric_display(metric)
    xv, yv = sub[x].values, sub[y].values
    xx, yy = np.meshgrid(xv, yv)
    zz = np.asarray(z.values, dtype=float) * factor

    fig, ax = _figure()
    from matplotlib.lines import Line2D

    handles = []
    levels = None
    if np.isfinite(zz).any():
        levels = _levels(zz)
        cs = ax.contourf(xx, yy, _extend(zz), levels=levels, cmap="viridis")
        fig.colorbar(cs, ax=ax, label=f"{text} [{unit}]")
    else:
        ax.text(0.5, 0.5, "no results", transform=ax.transAxes, ha="center", fontsize=14)
    if pred is not None and levels is not None:
        pz = np.asarray(pred.transpose(y, x).values, dtype=float) * factor
        if np.isfinite(pz).sum() >= 4:
            lines = ax.contour(
                xx,
                yy,
                np.ma.masked_invalid(pz),
                levels=levels,
                colors="black",
                linestyles="--",
                linewidths=1.0,
            )
            ax.clabel(lines, fmt="%.4g", fontsize=8)
            sym = "2θ1/ω̄" if metric.startswith("dwell_right") else "(θ3 − θ2)/ω̄"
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
    codes = np.zeros(zz.shape, dtype=np.int32)
    labels: dict[int, tuple[str, str]] = {}
    if status is not None:
        st = np.asarray(status.transpose(y, x).values)
        codes = np.where(st > 0, st, 0).astype(np.int32)
        if g is None and (codes > 0).any():
            g = _dwell_grid(_base_from_attrs(sub.attrs), (x, y), (xx, yy))
        for c, (_, msg) in (g["reasons"] if g is not None else {}).items():
            labels[c] = _rule_labels(msg)
        codes = np.where((codes == 0) & (st < 0), -1, codes)
        labels[-1] = ("not run yet", "the sweep has not reached these designs")
    codes = np.where((codes == 0) & ~np.isfinite(zz), -2, codes)
    labels[-2] = ("no result", "no complete revolution within t_end")
    handles += _shade(ax, xx, yy, codes, labels)
    if _mark_points(ax, xx, yy, zz):
        handles.append(
            Line2D(
                [], [], ls="none", marker=".", color="black", alpha=0.45, label="simulated designs"
            )
        )

    ax.set_xlabel(_param_label(x))
    ax.set_ylabel(_param_label(y))
    ax.set_xlim(xv.min(), xv.max())
    ax.set_ylim(yv.min(), yv.max())
    third = []
    if sel_text:
        third.append(sel_text)
    if others:
        third.append(f"{reduce} over {', '.join(others)}")
    title = f"{text[0].upper()}{text[1:]} [{unit}]{_done_text(ds)}\n{_run_text(ds.attrs)}"
    if third:
        title += "\n" + "; ".join(third)
    ax.set_title(title, fontsize=10)
    if handles:
        fig.legend(
            handles=handles,
            loc="outside lower center",
            fontsize=8,
            frameon=False,
            handlelength=3.0,
            handleheight=1.6,
        )
    return _save(fig, out, f"map_{metric}_{x}_{y}")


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
    text, factor, unit = _metric_display(metric)
    pred = None
    if kinematic_overlay and metric in _DWELLS:
        pred, _ = _kinematic_prediction(sub, metric)
    fig, ax = _figure(7.6, 5.4)
    from matplotlib.lines import Line2D

    hue_values = sub[hue].values if hue else [None]
    cmap = _colours(len(hue_values))
    xv = sub[x].values
    marker = "o" if len(xv) <= 25 else None
    for i, hv in enumerate(hue_values):
        pick = {hue: i} if hue else {}
        yv = np.asarray(sub[metric].isel(pick).transpose(x).values, dtype=float) * factor
        label = f"{hue} = {_fmt(hv)} {_unit_text(UNITS[hue])}" if hue else "simulated"
        ax.plot(xv, yv, marker=marker, ms=4, color=cmap[i], label=label)
        if pred is not None:
            pv = np.asarray(pred.isel(pick).transpose(x).values, dtype=float) * factor
            ax.plot(xv, pv, ls="--", lw=1.0, color=cmap[i])
    ax.set_xlabel(_param_label(x))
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
        sym = "2θ1/ω̄" if metric.startswith("dwell_right") else "(θ3 − θ2)/ω̄"
        if hue:
            handles.append(Line2D([], [], color="0.3", label="solid: simulated"))
        handles.append(Line2D([], [], color="0.3", ls="--", label=f"dashed: kinematic {sym}"))
    if hue or pred is not None or empty.any():
        ax.legend(
            handles=handles, fontsize=8, title=_param_label(hue) if hue else None, title_fontsize=8
        )
    title = f"{text[0].upper()}{text[1:]} [{unit}]{_done_text(ds)}\n{_run_text(ds.attrs)}"
    if sel_text:
        title += "\n" + sel_text
    ax.set_title(title, fontsize=10)
    return _save(fig, out, f"line_{metric}_{x}")


def _colours(n: int) -> list:
    from matplotlib import colormaps

    if n <= 10:
        return [colormaps["tab10"](i) for i in range(n)]
    return [colormaps["viridis"](i / max(1, n - 1)) for i in range(n)]


def open_store(path: str | os.PathLike):
    """A sweep store (Zarr directory, or NetCDF file) as a loaded Dataset."""
    import xarray as xr

    p = os.fspath(path)
    if not os.path.exists(p):
        raise ValueError(f"{p}: no such sweep store")
    if os.path.isfile(p):
        with xr.open_dataset(p) as ds:
            return ds.load()
    with xr.open_zarr(p, chunks=None) as ds:
        return ds.load()


def chart_store(
    path: str | os.PathLike,
    x: str = "d",
    y: str | None = "e",
    metric: str = "dwell_right",
    out: str | os.PathLike | None = None,
    reduce: str | None = None,
    **sel: Any,
) -> list[str]:
    """Open a sweep store (Zarr or NetCDF) and chart it: :func:`dynamic_map`
    of ``metric`` over (x, y), or with ``y=None`` a :func:`line_chart`
    against x (one line per value of the one other swept parameter left
    after ``**sel``). Default output beside the store,
    ``<store>_<metric>_<x>[_<y>]``; returns the files written."""
    ds = open_store(path)
    stem = re.sub(r"\.(zarr|nc|nc4|netcdf)$", "", os.fspath(path).rstrip("/\\"))
    if y is None:
        left = [d for d in ds[metric].dims if d != x and d not in sel] if metric in ds else []
        hue = left[0] if len(left) == 1 else None
        default = f"{stem}_{metric}_{x}"
        return line_chart(ds, x, metric, hue=hue, out=out if out else default, **sel)
    default = f"{stem}_{metric}_{x}_{y}"
    return dynamic_map(ds, x, y, metric, reduce=reduce, out=out if out else default, **sel)
