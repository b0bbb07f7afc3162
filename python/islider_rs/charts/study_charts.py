"""Charts of the design studies (:mod:`islider_rs.studies`): histograms of a
tolerance study with its spec limits, the parameters' shares of each
metric's variance, a tornado chart of elasticities per metric, and the
Pareto front of an optimisation (2-D, or every pair of 3+ objectives) with
the infeasible designs greyed and the chosen design marked."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._vocab import METRICS, check_name
from ..display import shown
from .figure import colours, legend_below, new_figure, new_figure_grid, output_stem, save
from .labels import capitalised, fmt, metric_display, param_label, run_text

_DEFAULT_METRICS = ("dwell_right", "dwell_left", "current_rms", "hit_speed_right")


def _metrics(res, metrics: Sequence[str] | None) -> list[str]:
    if metrics is None:
        metrics = list(res.spec) or list(_DEFAULT_METRICS)
    if isinstance(metrics, str):
        metrics = [metrics]
    return [check_name("metric", m, METRICS, "chart") for m in metrics]


def _shown_value(name: str, value: float, si_unit: str) -> str:
    """'d = 170 mm': a value in the charts' display units (charts.units)."""
    f, unit = shown(si_unit)
    return f"{name} = {fmt(value * f)} {unit}"


def _interval(lo: float, hi: float) -> str:
    if math.isinf(lo):
        return f"≤ {fmt(hi)}"
    if math.isinf(hi):
        return f"≥ {fmt(lo)}"
    return f"[{fmt(lo)}, {fmt(hi)}]"


def _grid(n: int) -> tuple[int, int]:
    ncols = min(n, 2 if n <= 4 else 3)
    return math.ceil(n / ncols), ncols


def tolerance_histograms(
    res,
    metrics: Sequence[str] | None = None,
    out: str | os.PathLike | None = None,
    bins: int = 60,
) -> list[str]:
    """Histograms of metrics over the feasible samples of a tolerance study
    (:class:`~islider_rs.studies.ToleranceResult`), the spec limits as red
    lines, p1 and p99 dotted, the yield in the title. ``metrics``: default
    the spec's (else dwell times, RMS current, right-stop speed). Writes
    ``out``.png/.svg (default ``tolerance_histograms``); returns the paths."""
    from matplotlib.ticker import MaxNLocator

    names = _metrics(res, metrics)
    ds = res.samples
    ok = np.asarray(ds["status"]) == 0
    rows, ncols = _grid(len(names))
    fig, axes = new_figure_grid(rows, ncols, (4.6 * ncols, 3.4 * rows + 0.9))
    for ax in axes.flat[len(names) :]:
        ax.set_visible(False)
    for ax, m in zip(axes.flat, names, strict=False):
        text, factor, unit = metric_display(m)
        v = np.asarray(ds[m])[ok]
        v = v[np.isfinite(v)] * factor
        lo, hi = res.spec.get(m, (-math.inf, math.inf))
        limits = [x * factor for x in (lo, hi) if math.isfinite(x)]
        ends = [*limits, *(v[[v.argmin(), v.argmax()]] if v.size else [])]
        a, b = (min(ends), max(ends)) if ends else (0.0, 1.0)
        pad = 0.04 * (b - a) if b > a else max(abs(a), 1.0) * 1e-6
        ax.hist(v, bins=np.linspace(a - pad, b + pad, bins + 1), color="tab:blue", alpha=0.75)
        for lim in limits:
            ax.axvline(lim, color="tab:red", lw=1.6)
        if m in res.spec:
            inside = np.mean((v >= lo * factor) & (v <= hi * factor)) if v.size else math.nan
            spec = _interval(lo * factor, hi * factor)
            ax.set_title(
                f"spec {spec} {unit}: {inside:.1%} of the feasible inside",
                fontsize=8,
                color="tab:red",
            )
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        row = res.summary.loc[m]
        for q in ("p1", "p99"):
            if math.isfinite(row[q]):
                ax.axvline(row[q] * factor, color="0.3", lw=1.0, ls=":")
        ax.set_xlabel(f"{capitalised(text)} [{unit}]", fontsize=9)
        ax.set_ylabel("samples")
        ax.ticklabel_format(axis="x", useOffset=False)
        ax.tick_params(axis="x", labelsize=8)
    fails = ", ".join(f"{k}: {c}" for k, c in res.failures.items()) or "none"
    fig.suptitle(
        f"Tolerance study, {ds.sizes['sample']} samples: yield {res.yield_fraction:.2%} "
        f"(outside: {fails})\n{run_text(ds.attrs)}; dotted: p1, p99; red: spec limits",
        fontsize=9,
    )
    return save(fig, output_stem(out, "tolerance_histograms"))


def variance_share_chart(
    res, metrics: Sequence[str] | None = None, out: str | os.PathLike | None = None
) -> list[str]:
    """Each toleranced parameter's share of each metric's variance (a linear
    fit on the samples, ``res.variance_share``) as stacked horizontal bars,
    with the share the fit explains (r²) marked. Writes ``out``.png/.svg
    (default ``tolerance_variance_share``); returns the paths."""
    names = _metrics(res, metrics)
    vs = res.variance_share.loc[names]
    params = [c for c in vs.columns if c != "r2"]
    fig, ax = new_figure(7.6, 1.2 + 0.5 * len(names))
    y = np.arange(len(names))
    left = np.zeros(len(names))
    handles = []
    for c, prm in zip(colours(len(params)), params, strict=True):
        share = np.nan_to_num(vs[prm].to_numpy(dtype=float))
        handles.append(ax.barh(y, share, left=left, color=c, label=param_label(prm)))
        left += share
    r2 = vs["r2"].to_numpy(dtype=float)
    handles.append(
        ax.scatter(r2, y, marker="|", s=300, color="k", label="r² of the linear fit", zorder=3)
    )
    ax.set_yticks(y, [METRICS[m].long_name for m in names], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlim(0, max(1.02, 1.02 * float(np.nanmax([*left, *r2, 0.0]))))
    ax.set_xlabel("share of the metric's variance [-]")
    ax.set_title(
        f"Variance shares, {res.samples.sizes['sample']} samples\n{run_text(res.samples.attrs)}",
        fontsize=9,
    )
    legend_below(fig, handles, ncols=min(3, len(handles)))
    return save(fig, output_stem(out, "tolerance_variance_share"))


def tornado(sen, metric: str, out: str | os.PathLike | None = None) -> list[str]:
    """The elasticities (∂m/∂p · p/m) of one metric of a sensitivity study
    (:class:`~islider_rs.studies.SensitivityResult`), largest on top, with
    the error estimate as whiskers; parameters where the metric is not
    differentiable are listed with the reason instead of a bar. Writes
    ``out``.png/.svg (default ``tornado_<metric>``); returns the paths."""
    metric = check_name(
        "metric", metric, list(sen.derivative.coords["metric"].values), "sensitivity"
    )
    e = sen.elasticity.sel(metric=metric).to_numpy()
    d = sen.derivative.sel(metric=metric).to_numpy()
    err = sen.error.sel(metric=metric).to_numpy()
    notes = sen.note.sel(metric=metric).to_numpy()
    params = list(sen.elasticity.coords["param"].values)
    with np.errstate(divide="ignore", invalid="ignore"):
        e_err = np.abs(err * e / d)
    e_err[~np.isfinite(e_err)] = 0.0
    given = [i for i in range(len(params)) if np.isfinite(e[i])]
    missing = [i for i in range(len(params)) if not np.isfinite(e[i])]
    given.sort(key=lambda i: -abs(e[i]))
    rows = len(given) + len(missing)
    fig, ax = new_figure(7.6, 1.6 + 0.38 * max(rows, 1))
    y = np.arange(len(given))
    ax.barh(
        y,
        e[given],
        xerr=e_err[given],
        color=["tab:red" if e[i] > 0 else "tab:blue" for i in given],
        error_kw={"ecolor": "k", "capsize": 3},
    )
    labels = [param_label(params[i]) for i in given]
    for k, i in enumerate(missing):
        ax.text(0.0, len(given) + k, f"  {notes[i]}", va="center", fontsize=7, color="0.35")
        labels.append(param_label(params[i]))
    ax.set_yticks(np.arange(rows), labels, fontsize=8)
    ax.set_ylim(rows - 0.5, -0.5)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("elasticity (∂m/∂p)·p/m [-]: % change of the metric per % of the parameter")
    text, factor, unit = metric_display(metric)
    value = float(sen.value.sel(metric=metric)) * factor
    ax.set_title(
        f"{capitalised(text)} = {fmt(value)} {unit}: sensitivities\n{run_text(sen.samples.attrs)}",
        fontsize=9,
    )
    return save(fig, output_stem(out, f"tornado_{metric}"))


def _objective_axis(opt, m: str) -> tuple[str, float]:
    text, factor, unit = metric_display(m)
    sense = opt.objectives[m]
    return f"{capitalised(text)} [{unit}] ({sense})", factor


def pareto_front(opt, out: str | os.PathLike | None = None) -> list[str]:
    """The Pareto front of an optimisation
    (:class:`~islider_rs.studies.OptimizeResult`): every evaluated design,
    the infeasible ones grey, the feasible ones light, the non-dominated
    ones dark, the chosen design a star. Two objectives: one panel; three
    or more: a panel for each pair. Writes ``out``.png/.svg (default
    ``pareto_front``); returns the paths."""
    objs = list(opt.objectives)
    if len(objs) < 2:
        raise ValueError("pareto_front needs at least two objectives")
    pairs = [(a, b) for i, a in enumerate(objs) for b in objs[i + 1 :]]
    ev = opt.evaluations
    feas = np.asarray(ev["feasible"], dtype=bool)
    ncols = min(3, len(pairs))
    nrows = math.ceil(len(pairs) / ncols)
    fig, axes = new_figure_grid(nrows, ncols, (4.9 * ncols, 4.3 * nrows + 0.8))
    for ax in axes.flat[len(pairs) :]:
        ax.set_visible(False)
    handles: list[Any] = []
    for k, (ax, (a, b)) in enumerate(zip(axes.flat, pairs, strict=False)):
        xa, fa = _objective_axis(opt, a)
        yb, fb = _objective_axis(opt, b)
        x = np.asarray(ev[a]) * fa
        y = np.asarray(ev[b]) * fb
        h1 = ax.scatter(x[~feas], y[~feas], s=5, color="0.8", label="infeasible", rasterized=True)
        h2 = ax.scatter(
            x[feas], y[feas], s=7, color="tab:blue", alpha=0.35, label="feasible", rasterized=True
        )
        fx = np.asarray(opt.front[a]) * fa
        fy = np.asarray(opt.front[b]) * fb
        h3 = ax.scatter(
            fx, fy, s=16, color="tab:orange", edgecolor="k", lw=0.4, label="non-dominated"
        )
        h4 = ax.scatter(
            [opt.best[a] * fa], [opt.best[b] * fb], marker="*", s=220, color="tab:red",
            edgecolor="k", lw=0.6, label="chosen design", zorder=4,
        )  # fmt: skip
        if k == 0:
            handles = [h1, h2, h3, h4]
        ax.set_xlabel(xa, fontsize=8)
        ax.set_ylabel(yb, fontsize=8)
        ax.tick_params(labelsize=8)
    best = ", ".join(_shown_value(k, opt.best[k], ev[k].attrs.get("units", "")) for k in opt.bounds)
    fig.suptitle(
        f"Pareto front: {opt.front.sizes['design']} non-dominated of {int(feas.sum())} feasible, "
        f"{ev.sizes['design']} designs evaluated\nchosen: {best}\n{run_text(ev.attrs)}",
        fontsize=9,
    )
    legend_below(fig, handles, ncols=4)
    return save(fig, output_stem(out, "pareto_front"))
