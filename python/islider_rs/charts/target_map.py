"""Target maps: the contour of each wanted metric value (e.g. dwell_right =
25 ms and dwell_left = 35 ms) over two parameters, drawn over the feasible
region, with the designs that meet all targets at once (the contours'
intersections) marked with their coordinates, and the answer of
:func:`islider_rs.design_for` marked when it is given.

The values come from the core: kinematic dwell times at a constant crank
speed (the analytic dwell map, :func:`islider_rs.dwell_map`) for a design,
or a sweep's metrics (an :class:`xarray.Dataset`). Intersections are found
on the contour lines contourpy traces (linear between grid points).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._drives import ConstantSpeed
from .._params import Params
from .._vocab import METRICS, PARAMS, check_name
from ..display import resolve, shown
from ..units import to_si
from .figure import legend_below, new_figure, output_stem, save
from .kinematic_grid import dwell_grid
from .labels import param_label, run_text
from .regions import shade

_KINEMATIC = ("dwell_right", "dwell_left")
_COLOURS = ("#1565c0", "#c62828", "#2e7d32", "#6a1b9a")
_STYLES = ("-", "--", "-.", ":")


def _targets(targets: Any) -> dict[str, float]:
    if not isinstance(targets, Mapping) or not targets:
        raise TypeError(
            "targets must be a non-empty mapping {metric: value}, e.g. "
            "{'dwell_right': 0.025, 'dwell_left': 0.035}"
        )
    out = {}
    for name, v in targets.items():
        name = check_name("metric", name, METRICS, "targets")
        si = to_si(v, METRICS[name].unit, name)
        if isinstance(si, bool) or not isinstance(si, (int, float, np.floating, np.integer)):
            raise TypeError(f"targets[{name!r}] must be a number [{METRICS[name].unit}]")
        if not np.isfinite(float(si)):
            raise ValueError(f"targets[{name!r}]={v!r} must be finite")
        out[name] = float(si)
    return out


def _axis_values(name: str, base: Params, n: int) -> np.ndarray:
    from .kinematic_map import default_values

    return default_values(name, base, n)


def target_grid(
    source: Any,
    targets: Mapping[str, Any],
    x: str = "d",
    y: str = "e",
    drive: Any = None,
    resolution: int = 161,
    **sel: Any,
) -> dict[str, Any]:
    """The grid a target map draws: ``xv``, ``yv`` (the axes' values [SI]),
    ``z`` {metric: array (ny, nx) [SI], NaN where infeasible}, ``codes``
    (0 feasible, else the rule broken or a sweep's status), ``targets``
    [SI], ``kind`` ("kinematic" or "sweep"), ``n`` (designs the map rests
    on) and ``attrs`` (for the title)."""
    tg = _targets(targets)
    for axis, name in (("x", x), ("y", y)):
        check_name("parameter", name, PARAMS, axis)
    if x == y:
        raise ValueError(f"x and y must differ (both {x!r})")
    if source is None or isinstance(source, Params):
        base = source if source is not None else Params()
        drive = ConstantSpeed() if drive is None else drive
        if not isinstance(drive, ConstantSpeed):
            raise TypeError(
                "a kinematic target map needs drive=ConstantSpeed(omega=...); for a motor, "
                "pass a sweep (isl.sweep) of the design instead of Params"
            )
        bad = [m for m in tg if m not in _KINEMATIC]
        if bad:
            raise ValueError(
                f"targets {bad} are not kinematic: a map of a Params design shows "
                f"{' and '.join(_KINEMATIC)}; pass a sweep for other metrics"
            )
        xv = _axis_values(x, base, resolution)
        yv = _axis_values(y, base, resolution)
        xx, yy = np.meshgrid(xv, yv)
        g = dwell_grid(base, (x, y), (xx, yy))
        ok = g["rule"] == 0
        if ok.any():  # zoom to the feasible region (and a margin), at the same resolution
            iy, ix = np.nonzero(ok)
            mx = 0.06 * (xv[ix.max()] - xv[ix.min()])
            my = 0.06 * (yv[iy.max()] - yv[iy.min()])
            xv = np.linspace(xv[ix.min()] - mx, xv[ix.max()] + mx, resolution)
            yv = np.linspace(yv[iy.min()] - my, yv[iy.max()] + my, resolution)
            xx, yy = np.meshgrid(xv, yv)
            g = dwell_grid(base, (x, y), (xx, yy))
        omega = abs(float(drive.omega))
        z = {m: g["right" if m == "dwell_right" else "left"] / omega for m in tg}
        attrs = {"drive": "ConstantSpeed", "drive_omega": drive.omega}
        return dict(
            xv=xv,
            yv=yv,
            z=z,
            codes=g["rule"],
            targets=tg,
            kind="kinematic",
            n=None,
            attrs=attrs,
            base=base,
        )
    # a sweep
    from .sweep_charts import select_nearest

    ds, _ = select_nearest(source, sel)
    for name in (x, y):
        check_name("swept parameter", name, [str(d) for d in ds.dims], "this sweep")
    z = {}
    for m in tg:  # (the targets' names, checked and renamed above)
        check_name("metric", m, [v for v in ds.data_vars if v in METRICS], "this sweep")
        da = ds[m]
        rest = [d for d in da.dims if d not in (x, y)]
        if rest:
            raise ValueError(
                f"{m} also varies over {', '.join(rest)}: fix them "
                f"({', '.join(f'{o}=...' for o in rest)})"
            )
        z[m] = np.asarray(da.transpose(y, x).values, dtype=float)
    codes = np.zeros(next(iter(z.values())).shape, dtype=np.int32)
    if "status" in ds:
        st = np.asarray(ds["status"].transpose(y, x).values)
        codes = np.where(st > 0, st, 0).astype(np.int32)
    nan = ~np.all([np.isfinite(v) for v in z.values()], axis=0)
    codes = np.where((codes == 0) & nan, -2, codes)
    return dict(
        xv=np.asarray(ds[x].values, dtype=float),
        yv=np.asarray(ds[y].values, dtype=float),
        z=z,
        codes=codes,
        targets=tg,
        kind="sweep",
        n=int(ds.sizes[x] * ds.sizes[y]),
        attrs=dict(ds.attrs),
        base=None,
    )


def _lines(xv, yv, z, level) -> list[np.ndarray]:
    """The contour lines of z at ``level`` (contourpy), as (n, 2) arrays."""
    import contourpy

    gen = contourpy.contour_generator(xv, yv, np.ma.masked_invalid(z), line_type="Separate")
    return [np.asarray(s) for s in gen.lines(level) if len(s) >= 2]


def _cross(a: np.ndarray, b: np.ndarray) -> list[np.ndarray]:
    """Where the polylines a and b cross (segment pairs, vectorised)."""
    p, r = a[:-1, None, :], (a[1:] - a[:-1])[:, None, :]
    q, s = b[None, :-1, :], (b[1:] - b[:-1])[None, :, :]
    den = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
    qp = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[..., 0] * s[..., 1] - qp[..., 1] * s[..., 0]) / den
        u = (qp[..., 0] * r[..., 1] - qp[..., 1] * r[..., 0]) / den
    ok = (den != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    i, j = np.nonzero(ok)
    return [(p[k, 0] + t[k, m] * r[k, 0]) for k, m in zip(i, j, strict=True)]


def target_intersections(grid: Mapping[str, Any]) -> list[tuple[float, float]]:
    """The (x, y) [SI] where the first two targets' contours cross (every
    crossing, sorted by x), on the grid of :func:`target_grid`."""
    names = list(grid["targets"])
    if len(names) < 2:
        return []
    a = _lines(grid["xv"], grid["yv"], grid["z"][names[0]], grid["targets"][names[0]])
    b = _lines(grid["xv"], grid["yv"], grid["z"][names[1]], grid["targets"][names[1]])
    pts = [pt for la in a for lb in b for pt in _cross(la, lb)]
    out: list[tuple[float, float]] = []
    for pt in sorted(pts, key=lambda v: (v[0], v[1])):
        if not out or np.hypot(pt[0] - out[-1][0], pt[1] - out[-1][1]) > 1e-12:
            out.append((float(pt[0]), float(pt[1])))
    return out


def _design_xy(design: Any, x: str, y: str) -> tuple[float, float]:
    if isinstance(design, Params):
        return getattr(design, x), getattr(design, y)
    if isinstance(design, Mapping):
        return float(design[x]), float(design[y])
    try:
        a, b = design
        return float(a), float(b)
    except (TypeError, ValueError):
        raise TypeError(
            f"design must be Params, a mapping with {x!r} and {y!r}, or a pair ({x}, {y}) [SI] "
            "(the answer of design_for)"
        ) from None


def target_map(
    source: Any = None,
    targets: Mapping[str, Any] | None = None,
    x: str = "d",
    y: str = "e",
    design: Any = None,
    drive: Any = None,
    out: str | os.PathLike | None = None,
    units: str | Mapping[str, str] | None = None,
    resolution: int = 161,
    **sel: Any,
) -> list[str]:
    """Each target's contour over the feasible region of (x, y), the
    designs meeting all of them marked.

    source: a design (Params, default the paper's: kinematic dwell times at
    ``drive`` = ConstantSpeed(omega), default 4 rad/s, on a
    ``resolution``² grid) or a sweep Dataset (its metrics; other swept
    parameters fixed by ``**sel``). targets: {metric: value} in SI, or with
    a unit ("25 ms", a pint Quantity); default dwell_right = 25 ms and
    dwell_left = 35 ms. The crossing of the first two targets' contours is
    marked with its (x, y); ``design`` (Params, {x:, y:} or a pair, e.g.
    the answer of :func:`islider_rs.design_for`) is marked too. Infeasible
    designs are hatched by the rule they break. Axes and levels in display
    ``units`` (default mm, ms). Writes ``out``.png/.svg (default
    ``target_map_<x>_<y>``); returns the paths.
    """
    if targets is None:
        targets = {"dwell_right": 0.025, "dwell_left": 0.035}
    g = target_grid(source, targets, x, y, drive=drive, resolution=resolution, **sel)
    table = resolve(units)
    fx, ux = shown(PARAMS[x].unit, table)
    fy, uy = shown(PARAMS[y].unit, table)
    xv, yv = g["xv"], g["yv"]
    xx, yy = np.meshgrid(xv * fx, yv * fy)
    fig, ax = new_figure(7.8, 6.6)
    from matplotlib.lines import Line2D

    handles = []
    feasible = g["codes"] == 0
    if feasible.any():
        ax.contourf(xx, yy, feasible.astype(float), levels=[0.5, 1.5], colors=["#f4f8ee"])
    handles += shade(ax, xx, yy, g["codes"], {-2: ("no result", "no complete revolution")})
    for i, (m, level) in enumerate(g["targets"].items()):
        fm, um = shown(METRICS[m].unit, table)
        zz = g["z"][m] * fm
        colour, style = _COLOURS[i % len(_COLOURS)], _STYLES[i % len(_STYLES)]
        label = f"{m} = {level * fm:.4g} {um}"
        if np.isfinite(zz).sum() >= 4 and np.nanmin(zz) <= level * fm <= np.nanmax(zz):
            ax.contour(
                xx,
                yy,
                np.ma.masked_invalid(zz),
                levels=[level * fm],
                colors=[colour],
                linestyles=[style],
                linewidths=2.0,
            )
        else:
            label += " (not reached on this map)"
        handles.append(Line2D([], [], color=colour, ls=style, lw=2.0, label=label))
    crossings = target_intersections(g)
    for j, (cx, cy) in enumerate(crossings):
        ax.plot([cx * fx], [cy * fy], marker="o", ms=22, mfc="none", mec="black", mew=2.0)
        ax.annotate(
            f"{x} = {cx * fx:.5g} {ux}\n{y} = {cy * fy:.5g} {uy}",
            (cx * fx, cy * fy),
            xytext=(12, -12 - 28 * j),
            textcoords="offset points",
            fontsize=8.5,
            va="top",
            bbox=dict(boxstyle="round,pad=0.3", fc="white", ec="0.5", alpha=0.95),
            arrowprops=dict(arrowstyle="-", color="0.4", lw=0.7),
        )
    if crossings:
        handles.append(
            Line2D(
                [],
                [],
                marker="o",
                ms=9,
                mfc="none",
                mec="black",
                mew=2,
                ls="none",
                label="meets both targets (the contours cross)",
            )
        )
    elif len(g["targets"]) >= 2:
        handles.append(Line2D([], [], ls="none", label="no design on this map meets both targets"))
    if design is not None:
        dx, dy = _design_xy(design, x, y)
        ax.plot([dx * fx], [dy * fy], marker="*", ms=15, color="#ff8f00", mec="black", ls="none")
        handles.append(
            Line2D(
                [],
                [],
                marker="*",
                ms=12,
                color="#ff8f00",
                mec="black",
                ls="none",
                label=f"design given: {x} = {dx * fx:.5g} {ux}, {y} = {dy * fy:.5g} {uy}",
            )
        )
    ax.set_xlabel(param_label(x, table))
    ax.set_ylabel(param_label(y, table))
    ax.set_xlim(xx.min(), xx.max())
    ax.set_ylim(yy.min(), yy.max())
    ax.grid(alpha=0.25, lw=0.5)
    if g["kind"] == "kinematic":
        fw, uw = shown("rad/s", table)
        omega = float(g["attrs"]["drive_omega"])
        speed = f"{omega * fw:.4g} {uw}" + ("" if uw == "rad/s" else f" ({omega:.4g} rad/s)")
        basis = (
            f"kinematic, constant crank speed ω = {speed}\n"
            f"(dwell time = dwell angle / ω; {xv.size} × {yv.size} grid)"
        )
    else:
        basis = (
            f"{run_text(g['attrs'])}\nfrom a sweep of {g['n']} designs ({xv.size} × {yv.size}); "
            "contours linear between them"
        )
    ax.set_title(f"Target map: where the targets are met\n{basis}", fontsize=10)
    legend_below(fig, handles, ncols=1)
    return save(fig, output_stem(out, f"target_map_{x}_{y}"))
