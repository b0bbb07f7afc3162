"""``islider simulate``: one design from the settings, its metrics printed
(a table or JSON), its time series written (CSV or Parquet) and a plot."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
import warnings
from pathlib import Path

from .._api import NotSettledWarning
from .._config import make_drive
from ..charts.labels import axis_label
from .parser import PLOT_CHANNELS, CliError
from .settings import settings

# the plot's axis words, with their symbols in mathtext (units: the vocabulary)
_PLOT_WORDS = {
    "omega": r"crank speed $\dot\theta$",
    "current": "current $i$",
    "xd": r"slider position $x_D$",
}


def _check_outputs(args) -> Path | None:
    """The series path (None: not written); CliError for an output that
    cannot be written, before anything runs."""
    series = None if args.no_series else Path(args.series)
    if series is not None:
        if series.suffix.lower() not in (".csv", ".parquet"):
            raise CliError(f"argument --series: {args.series!r} must end in .csv or .parquet")
        if series.suffix.lower() == ".parquet" and importlib.util.find_spec("pyarrow") is None:
            raise CliError(
                "argument --series: writing Parquet needs pyarrow "
                "(pip install pyarrow); or give a .csv path"
            )
    if not args.no_plot:
        from matplotlib.backend_bases import FigureCanvasBase

        fmt = Path(args.plot).suffix.lower().lstrip(".")
        if fmt not in FigureCanvasBase.get_supported_filetypes():
            raise CliError(
                f"argument --plot: {args.plot!r} needs an image extension such as "
                ".png, .svg or .pdf"
            )
    return series


def cmd_simulate(args) -> int:
    from .._api import METRIC_NAMES, simulate
    from .._options import RunOptions
    from .._params import Params
    from .._vocab import METRICS

    series = _check_outputs(args)
    s = settings(args)
    kind = s.drive_kind()
    try:
        p = Params(**s.params)
        drive = make_drive(kind, s.drive)
        given = dict(s.options)
        if "t_end" not in given:  # two revolutions at constant speed
            omega = getattr(drive, "omega", None)
            if omega:
                given["t_end"] = 4 * math.pi / abs(omega)
            else:  # a motor: from start-up until the motion has settled
                given["t_end"] = 4.0
                given.setdefault("until", "settled")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotSettledWarning)  # said below
            r = simulate(p, drive, options=RunOptions.resolve(None, **given))
    except (ValueError, TypeError) as exc:
        raise CliError(s.blame(exc)) from exc

    m = r.metrics
    if args.json:
        clean = {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in m.items()
        }
        print(json.dumps(clean, indent=2))
    else:
        o = r.options
        print(
            f"{kind} drive, {o['cylinder']} cylinder, {o['impact']} impacts, "
            f"{o['mechanism']}: {len(r.t)} samples to t = {r.t[-1]:.6g} s, "
            f"{len(r.events)} stage changes, {int(m['revolutions'])} complete revolutions, "
            f"energy closure {r.closure:.3g} J"
        )
        print(_step_line(r))
        print(_settled_line(r))
        head = "settled rev" if o["until"] == "settled" and r.settled else "last rev"
        print(f"{'metric':<18} {head:>13} {'average':>13}  unit")
        for name in METRIC_NAMES:
            if name.endswith("_avg") or f"{name}_avg" not in m:
                continue
            print(f"{name:<18} {m[name]:>13.6g} {m[f'{name}_avg']:>13.6g}  {METRICS[name].unit}")
        for line in _design_lines(m, r.options["params"].gr):
            print(line)
    out = sys.stderr if args.json else sys.stdout
    if series is not None:
        df = r.to_dataframe()
        _write(
            "--series",
            series,
            lambda: (
                df.to_parquet(series, index=False)
                if series.suffix.lower() == ".parquet"
                else df.to_csv(series, index=False)
            ),
        )
        print(f"wrote {series} ({len(df)} rows)", file=out)
    if not args.no_plot:
        plot = Path(args.plot)
        _write("--plot", plot, lambda: _plot_run(r, kind, plot))
        print(f"wrote {plot}", file=out)
    return 0


def _step_line(r) -> str:
    """The step of the run: the fixed dt, or the one chosen for tol."""
    m, tol = r.metrics, r.options.get("tol")
    if tol is None:
        return f"fixed step dt = {m['dt']:.6g} s"
    return (
        f"step dt = {m['dt']:.6g} s chosen for tol = {tol:g}: "
        f"estimated relative error {m['error_estimate']:.2g} (docs/accuracy.md)"
    )


def _settled_line(r) -> str:
    m, o = r.metrics, r.options
    n = int(m["revolutions"])
    if r.settled:
        stop = "stopped there" if o["until"] == "settled" else f"by t_end = {o['t_end']:g} s"
        return (
            f"settled (periodic to settle_tol = {o['settle_tol']:g}) after {n} revolutions, "
            f"{stop}; the one-revolution mean speed stays within ±2 % from "
            f"t = {m['t_settle']:.3g} s"
        )
    if o["until"] == "settled":
        return (
            f"NOT settled by the time limit t_end = {o['t_end']:g} s: the metrics are "
            "the last complete revolution's; give a longer --t-end"
        )
    return (
        f"still settling at t_end = {o['t_end']:g} s: the metrics are of a transient "
        "revolution (--until settled gives the periodic motion)"
    )


def _design_lines(m, gr: float) -> list[str]:
    """The stops' and the motor's figures, as a designer reads them."""

    def f(name: str, fmt: str = ".4g") -> str:
        v = m[name]
        return "n/a" if not math.isfinite(v) else format(v, fmt)

    lines = ["", "stops (per revolution):"]
    for side in ("right", "left"):
        lines.append(
            f"  {side:<5} stop: arrives at {f(f'hit_speed_{side}')} m/s, takes "
            f"{f(f'hit_impulse_{side}')} N s; energy lost arriving {f(f'hit_loss_{side}')} J, "
            f"leaving {f(f'leave_loss_{side}')} J"
        )
    lines += [
        "",
        f"motor sizing (crank side; the motor shaft: torque / gr, speed × gr, gr = {gr:g}):",
        f"  whole run:  peak torque {f('torque_peak_run')} N m at t = "
        f"{f('t_torque_peak_run', '.4f')} s, peak current {f('current_peak_run')} A at "
        f"t = {f('t_current_peak_run', '.4f')} s",
        f"  revolution: RMS torque {f('torque_rms')} N m, peak {f('torque_peak')} N m; "
        f"RMS current {f('current_rms')} A, peak {f('current_peak')} A; "
        f"peak speed {f('speed_peak')} rad/s; returned to the drive {f('regen_energy')} J",
        f"  load inertia at the motor shaft {f('j_load_min')} … {f('j_load_max')} kg m², "
        f"ratio to the rotor {f('inertia_ratio', '.3g')}",
    ]
    return lines


def _write(option: str, path: Path, write) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write()
    except OSError as exc:
        raise CliError(f"argument {option}: cannot write {path}: {exc.strerror or exc}") from exc


def _plot_run(r, kind: str, path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 7.5), layout="constrained")
    axes = fig.subplots(len(PLOT_CHANNELS), 1, sharex=True)
    for ax, name in zip(axes, PLOT_CHANNELS, strict=True):
        ax.plot(r.t, getattr(r, name), lw=1.0)
        ax.set_ylabel(axis_label(_PLOT_WORDS[name], name))
        ax.grid(alpha=0.3, lw=0.5)
    axes[-1].set_xlabel(axis_label("time t", "t"))
    axes[-1].set_xlim(r.t[0], r.t[-1])
    o = r.options
    fig.suptitle(
        f"{kind} drive, {o['cylinder']} cylinder, {o['impact']} impacts, "
        f"{o['mechanism']} (dt = {r.metrics['dt']:.4g} s"
        + ("" if o.get("tol") is None else f", chosen for tol = {o['tol']:g}")
        + ")",
        fontsize=10.5,
    )
    fig.savefig(path, dpi=120)
