"""``islider simulate``: one design from the settings, its metrics printed
(a table in display units, or JSON in SI), and, when asked for (``--out
DIR``, ``--series``, ``--plot``), its time series (CSV or Parquet) and its
figure (the traces with the stages, stops, impacts and dwell times)."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
import warnings
from pathlib import Path

from .._api import NotSettledWarning
from .._config import make_drive
from .parser import CliError
from .settings import settings


def _outputs(args) -> tuple[Path | None, Path | None]:
    """(series path, figure path), None where nothing is to be written:
    ``--series``/``--plot`` as given, else DIR/series.csv and
    DIR/simulate.png with ``--out DIR`` (unless --no-series/--no-plot)."""
    out = Path(args.out) if args.out else None
    series = Path(args.series) if args.series else None
    plot = Path(args.plot) if args.plot else None
    if out is not None:
        series = series or (None if args.no_series else out / "series.csv")
        plot = plot or (None if args.no_plot else out / "simulate.png")
    return series, plot


def _check_outputs(args) -> tuple[Path | None, Path | None]:
    """The outputs (None: not written); CliError for an output that cannot
    be written, before anything runs."""
    series, plot = _outputs(args)
    if series is not None:
        if series.suffix.lower() not in (".csv", ".parquet"):
            raise CliError(f"argument --series: {args.series!r} must end in .csv or .parquet")
        if series.suffix.lower() == ".parquet" and importlib.util.find_spec("pyarrow") is None:
            raise CliError(
                "argument --series: writing Parquet needs pyarrow "
                "(pip install pyarrow); or give a .csv path"
            )
    if plot is not None:
        from matplotlib.backend_bases import FigureCanvasBase

        fmt = plot.suffix.lower().lstrip(".")
        if fmt not in FigureCanvasBase.get_supported_filetypes():
            raise CliError(
                f"argument --plot: {str(plot)!r} needs an image extension such as "
                ".png, .svg or .pdf"
            )
    return series, plot


def run_design(args):
    """(result, drive kind): simulate the design of the settings. Without
    t_end: two periods (4π/ω) at constant speed; for a motor the command's
    ``args.motor_run`` = (t_end, until settled?) from start-up (the parser's,
    which its help states)."""
    from .._api import simulate
    from .._options import RunOptions
    from .._params import Params

    motor_t_end, settle = args.motor_run
    s = settings(args)
    kind = s.drive_kind()
    try:
        p = Params(**s.params)
        drive = make_drive(kind, s.drive)
        given = dict(s.options)
        given.setdefault("loads", True)  # the load metrics, printed below
        if "t_end" not in given:  # two periods (4π/ω) at constant speed
            omega = getattr(drive, "omega", None)
            if omega:
                given["t_end"] = 4 * math.pi / abs(omega)
            else:  # a motor: from start-up (until the motion has settled)
                given["t_end"] = motor_t_end
                if settle:
                    given.setdefault("until", "settled")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotSettledWarning)  # said by the caller
            r = simulate(p, drive, options=RunOptions.resolve(None, **given))
    except (ValueError, TypeError) as exc:
        raise CliError(s.blame(exc)) from exc
    return r, kind


def cmd_simulate(args) -> int:
    from .._api import METRIC_NAMES
    from .._vocab import METRICS
    from ..display import resolve, shown

    series, plot = _check_outputs(args)
    r, kind = run_design(args)
    units = resolve(args.units)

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
            f"{len(r.events)} stage changes, {int(m['revolutions'])} complete "
            f"revolution{'' if m['revolutions'] == 1 else 's'}, "
            f"energy closure {r.closure:.3g} J"
        )
        print(_step_line(r))
        print(_settled_line(r))
        head = "settled rev" if o["until"] == "settled" and r.settled else "last rev"
        print(f"{'metric':<22} {head:>13} {'average':>13}  unit")
        for name in METRIC_NAMES:
            if name.endswith("_avg") or f"{name}_avg" not in m:
                continue
            f, u = shown(METRICS[name].unit, units)
            print(f"{name:<22} {m[name] * f:>13.6g} {m[f'{name}_avg'] * f:>13.6g}  {u}")
        for line in _design_lines(m, r.options["params"].gr, units):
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
    if plot is not None:
        _write("--plot", plot, lambda: _plot_run(r, plot, units))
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
    if r.status != 0:  # no revolution: the metrics of a revolution are NaN
        return (
            f"NO complete revolution by t_end = {o['t_end']:g} s: the metrics of a "
            "revolution are NaN; give a longer --t-end"
        )
    if r.settled:
        stop = "stopped there" if o["until"] == "settled" else f"by t_end = {o['t_end']:g} s"
        return (
            f"settled (periodic to settle_tol = {o['settle_tol']:g}) after {n} revolutions, "
            f"{stop}; the one-revolution mean speed stays within ±2 % from "
            f"t = {m['t_speed_2pct']:.3g} s"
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


def _design_lines(m, gr: float, units) -> list[str]:
    """The stops' and the motor's figures, as a designer reads them (in the
    display ``units``, each value with its unit)."""
    from .._vocab import METRICS
    from ..display import shown

    def f(name: str, fmt: str = ".4g") -> str:
        v = m[name]
        if not math.isfinite(v):
            return "n/a"
        k, u = shown(METRICS[name].unit, units)
        return format(v * k, fmt) + ("" if u == "-" else f" {u}")

    def t(name: str) -> str:  # a time of the run, in s
        return "n/a" if not math.isfinite(m[name]) else f"{m[name]:.4f} s"

    lines = ["", "stops (per revolution):"]
    for side in ("right", "left"):
        lines.append(
            f"  {side:<5} stop: arrives at {f(f'hit_speed_{side}')}, takes "
            f"{f(f'hit_impulse_{side}')}; energy lost arriving {f(f'hit_loss_{side}')}, "
            f"leaving {f(f'leave_loss_{side}')}"
        )
    lines += [
        "",
        f"motor sizing (crank side; the motor shaft: torque / gr, speed × gr, gr = {gr:g}):",
        f"  whole run:  peak torque {f('torque_peak_run')} at t = "
        f"{t('t_torque_peak_run')}, peak current {f('current_peak_run')} at "
        f"t = {t('t_current_peak_run')}",
        f"  revolution: RMS torque {f('torque_rms')}, peak {f('torque_peak')}; "
        f"RMS current {f('current_rms')}, peak {f('current_peak')}; "
        f"peak speed {f('speed_peak')}; returned to the drive {f('regen_energy')}",
        f"  load inertia at the motor shaft {f('j_load_min')} … {f('j_load_max')}, "
        f"ratio to the rotor {f('inertia_ratio', '.3g')}",
    ]
    holds = m.get("stage_model_holds", math.nan)
    verdict = (
        "holds (every dwell's stop force >= 0)"
        if holds == 1.0
        else "FAILS: a stop would have to pull (StageModelWarning)"
        if holds == 0.0
        else "n/a (run with loads = true)"
    )
    lines += [
        "",
        "loads (per revolution; docs/metrics.md, Loads):",
        "  bearings: "
        + "; ".join(
            f"{b} peak {f(f'load_peak_{b}')}, RMS {f(f'load_rms_{b}')}" for b in ("O", "A", "D")
        ),
        f"  cylinder: axial {f('cyl_force_min')} … {f('cyl_force_max')} (+ compression), "
        f"to hold ls in the free slide {f('cyl_force_free_max')}; telescopic joint side "
        f"force {f('cyl_side_peak')}, bending {f('cyl_moment_peak')}",
        f"  guide: normal force peak {f('guide_force_peak')}",
        "  stops while dwelling: "
        + "; ".join(
            f"{side} min {f(f'stop_force_min_{side}')}, peak {f(f'stop_force_peak_{side}')}"
            for side in ("right", "left")
        ),
        f"  staged model: {verdict}",
    ]
    return lines


def _write(option: str, path: Path, write) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write()
    except OSError as exc:
        raise CliError(f"argument {option}: cannot write {path}: {exc.strerror or exc}") from exc


def _plot_run(r, path: Path, units) -> None:
    from ..charts.run_chart import run_figure

    run_figure(r, units).savefig(path, dpi=120)
