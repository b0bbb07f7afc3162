"""The ``islider`` command line.

    islider reproduce [--out DIR] [--quick]      the paper's Fig. 5, Fig. 6 and numbers
    islider simulate [options | --config F.toml] one design: metrics, series, plot
    islider sweep CONFIG.toml [--out P]          a sweep described in TOML
    islider chart P [--x d --y e --metric M]     charts of a sweep store

User errors (bad values, bad TOML, missing files) print one line
``islider: error: ...`` on stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import dataclasses
import difflib
import importlib.util
import json
import math
import re
import sys
from pathlib import Path
from typing import Any

PROG = "islider"


class CliError(Exception):
    """A user error: reported as one line on stderr, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """argparse that raises CliError instead of printing usage and exiting."""

    def error(self, message: str):  # noqa: D401 - argparse's hook
        raise CliError(message)


# ------------------------------------------------------------- descriptions

_FIELD_HELP = {
    "l1": "crank length OA",
    "l2": "rod AB length",
    "l3": "rod CD length",
    "ls": "cylinder free length",
    "d": "right stop offset: stop at x_D = l1 + d",
    "e": "left stop offset: stop at x_D = l1 + e",
    "m1": "crank mass",
    "m2": "rod AB mass",
    "m3": "rod CD mass",
    "m4": "slider mass",
    "ms": "cylinder mass",
    "g": "gravitational acceleration",
    "mu": "slider friction coefficient",
    "k": "spring constant (cylinder spring or hooke)",
    "gr": "gear ratio, motor turns per crank turn",
}

# name -> (unit, description); the drives that take it come from the dataclasses
_DRIVE_HELP = {
    "omega": ("rad/s", "crank speed"),
    "kt": ("N m/A", "torque constant"),
    "kb": ("V s/rad", "back-emf constant"),
    "ra": ("ohm", "armature resistance"),
    "la": ("H", "armature inductance"),
    "jm": ("kg m^2", "rotor inertia"),
    "bm": ("N m s/rad", "viscous damping of the motor"),
    "vt": ("V", "armature voltage"),
    "iq": ("A", "constant q-axis current"),
    "speed_ref": ("rad/s", "speed-loop reference"),
    "kp": ("A s/rad", "speed-loop proportional gain"),
    "ki": ("A/rad", "speed-loop integral gain"),
    "iq_max": ("A", "speed-loop current limit"),
}

# name -> (unit, description, default)
_RUN_NUMBERS = {
    "t_end": ("s", "simulated time", "1.4 for dc and pm, two revolutions for constant"),
    "dt": ("s", "RK4 step and sampling interval", "1e-4"),
    "theta0": ("rad", "initial crank angle", "0"),
    "omega0": ("rad/s", "initial crank speed, ignored at constant speed", "0"),
}
_RUN_CHOICES = {
    "cylinder": ("pneumatic", "spring", "hooke"),
    "impact": ("plastic", "continuous"),
    "mechanism": ("intermittent", "conventional"),
}


def _drive_classes() -> dict[str, type]:
    from ._drives import ConstantSpeed, DcMotor, PmServo

    return {"dc": DcMotor, "pm": PmServo, "constant": ConstantSpeed}


def _drive_fields(kind: str) -> dict[str, Any]:
    return {f.name: f.default for f in dataclasses.fields(_drive_classes()[kind])}


def _opt(name: str) -> str:
    return "--" + name.replace("_", "-")


# ------------------------------------------------------------------ parser


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``islider`` (all subcommands)."""
    from ._params import FIELDS, UNITS, Params

    parser = _Parser(
        prog=PROG,
        allow_abbrev=False,
        description="Intermittent slider-crank (Fung, Chiang, Chen 2009): reproduce the "
        "paper, simulate one design, sweep many, chart a sweep. SI units throughout, "
        "angles in radians.",
    )
    sub = parser.add_subparsers(
        dest="command", metavar="COMMAND", required=True, parser_class=_Parser
    )

    rep = sub.add_parser(
        "reproduce",
        allow_abbrev=False,
        help="the paper's Fig. 5, Fig. 6 and its numbers, side by side with ours",
        description="Write Fig. 5 (slider position [m], speed [m/s], acceleration [m/s^2], "
        "cylinder length [m] at a constant 4 rad/s), Fig. 6 (crank speed [rad/s], armature "
        "current [A] at DC startup, VT = 60 V), the driving torque [N m] at 4 rad/s, "
        "table.md, table.csv and report.md.",
    )
    rep.add_argument(
        "--out",
        metavar="DIR",
        default="islider-reproduce",
        help="output directory (default: islider-reproduce)",
    )
    rep.add_argument(
        "--quick",
        action="store_true",
        help="coarser sampling (dt 1 ms at constant speed, 0.5 ms at startup)",
    )

    sim = sub.add_parser(
        "simulate",
        allow_abbrev=False,
        help="simulate one design: print its metrics, write its time series and a plot",
        description="Simulate one design from t = 0 (event-located RK4). Values come from "
        "the paper's defaults, then --config FILE.toml ([params] or [base], [drive] with "
        "kind = 'dc'|'pm'|'constant', [options] with t_end, dt, cylinder, impact, mechanism, "
        "theta0, omega0), then the options below. The series file has "
        "the columns t [s], theta [rad], omega [rad/s], alpha [rad/s^2], stage [1-3], "
        "x [m], x_dot [m/s], x_ddot [m/s^2], phi [rad], phi_dot [rad/s], "
        "phi_ddot [rad/s^2], xd [m], xd_dot [m/s], xd_ddot [m/s^2], torque [N m], "
        "current [A].",
    )
    sim.add_argument(
        "--config",
        metavar="FILE.toml",
        help="TOML file with [params], [drive] and [options] tables",
    )
    g = sim.add_argument_group("mechanism parameters (paper's section 5 defaults)")
    defaults = Params().to_dict()
    for name in FIELDS:
        g.add_argument(
            _opt(name),
            dest=f"p_{name}",
            type=float,
            metavar="VALUE",
            help=f"{_FIELD_HELP.get(name, name)} [{UNITS[name]}] (default {defaults[name]:g})",
        )
    g = sim.add_argument_group("drive (defaults: the paper's DC motor values)")
    g.add_argument(
        "--drive",
        choices=tuple(_drive_classes()),
        help="dc: separately excited DC motor (default), pm: PM servo with "
        "constant iq or a PI speed loop, constant: prescribed crank speed",
    )
    for name, (unit, text) in _DRIVE_HELP.items():
        kinds = [k for k in _drive_classes() if name in _drive_fields(k)]
        dflt = {_drive_fields(k)[name] for k in kinds}
        extra = "none" if dflt == {None} else f"{dflt.pop():g}" if len(dflt) == 1 else "?"
        g.add_argument(
            _opt(name),
            dest=f"d_{name}",
            type=float,
            metavar="VALUE",
            help=f"{text} [{unit}] ({', '.join(kinds)}; default {extra})",
        )
    g = sim.add_argument_group("run")
    for name, (unit, text, dflt) in _RUN_NUMBERS.items():
        g.add_argument(
            _opt(name),
            dest=f"o_{name}",
            type=float,
            metavar="VALUE",
            help=f"{text} [{unit}] (default {dflt})",
        )
    choice_help = {
        "cylinder": "cylinder model: pneumatic (no work), spring (the paper's eq. 39), "
        "hooke (1/2 k (x - ls)^2)",
        "impact": "law at the stage changes: plastic (inelastic) or continuous (speed kept)",
        "mechanism": "intermittent (with stops) or conventional slider-crank",
    }
    for name, choices in _RUN_CHOICES.items():
        g.add_argument(
            _opt(name),
            dest=f"o_{name}",
            choices=choices,
            help=f"{choice_help[name]} (default {choices[0]})",
        )
    g = sim.add_argument_group("output")
    g.add_argument(
        "--series",
        metavar="PATH",
        default="islider-series.csv",
        help="time series file, .csv or .parquet (needs pyarrow) (default: islider-series.csv)",
    )
    g.add_argument(
        "--plot",
        metavar="PATH",
        default="islider-simulate.png",
        help="plot of crank speed [rad/s], current [A] and slider position [m] "
        "(default: islider-simulate.png)",
    )
    g.add_argument("--no-series", action="store_true", help="do not write the series")
    g.add_argument("--no-plot", action="store_true", help="do not write the plot")
    g.add_argument(
        "--json",
        action="store_true",
        help="print the metrics as JSON (NaN as null) instead of a table",
    )

    swp = sub.add_parser(
        "sweep",
        allow_abbrev=False,
        help="run a sweep described in TOML, with a progress bar",
        description="Run the outer product of the parameter values in CONFIG.toml and "
        "write the metrics (dwell times [s], mean speed [rad/s], torques [N m], "
        "currents [A], ...) to a store; a rerun resumes. --example prints an example "
        "config (or writes it to CONFIG if that file does not exist).",
    )
    swp.add_argument("config", nargs="?", metavar="CONFIG.toml")
    swp.add_argument(
        "--out",
        metavar="P",
        help="Zarr store, or a NetCDF file if it ends in .nc "
        "(default: CONFIG with the suffix .zarr)",
    )
    swp.add_argument("--example", action="store_true", help="an example config")
    swp.add_argument("--no-progress", action="store_true", help="no progress bar")

    cht = sub.add_parser(
        "chart",
        allow_abbrev=False,
        help="chart a metric of a sweep store",
        description="Chart one metric of a sweep store against one swept parameter (a line "
        "chart) or two (a map). Parameters and metrics keep their units: lengths [m], "
        "masses [kg], k [N/m], times [s], speeds [rad/s], torques [N m], currents [A].",
    )
    cht.add_argument("store", metavar="P", help="the store written by islider sweep")
    cht.add_argument("--x", default="d", help="parameter on the x axis (default d)")
    cht.add_argument(
        "--y", default="e", help="parameter on the y axis (default e); 'none' for a line chart"
    )
    cht.add_argument(
        "--metric", default="dwell_right", help="metric to show (default dwell_right [s])"
    )
    cht.add_argument(
        "--out",
        metavar="FILE",
        help="output image; its extension sets the format "
        "(default: named after the store and metric)",
    )
    cht.add_argument(
        "--sel",
        metavar="NAME=VALUE",
        nargs="+",
        action="extend",
        default=[],
        help="fix the other swept parameters, e.g. P --sel k=100 ms=0.5 (give P first)",
    )
    return parser


# ------------------------------------------------------------------ config


def _load_toml(path: str) -> tuple[dict, str]:
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        try:
            import tomli as tomllib
        except ModuleNotFoundError as exc:
            raise CliError("reading TOML on Python 3.10 needs tomli (pip install tomli)") from exc
    p = Path(path)
    if not p.is_file():
        raise CliError(f"{path}: no such file")
    text = p.read_text(encoding="utf-8")
    try:
        return tomllib.loads(text), text
    except tomllib.TOMLDecodeError as exc:
        raise CliError(f"{path}: invalid TOML: {exc}") from exc


def _key_line(text: str, table: str | None, key: str) -> int | None:
    """The line where ``key`` is set in ``[table]`` (None: the top level)."""
    current = None
    pat = re.compile(r'^\s*(?:"([^"]*)"|\'([^\']*)\'|([A-Za-z0-9_-]+))\s*=')
    head = re.compile(r"^\s*\[\s*([^\]]+?)\s*\]")
    for i, line in enumerate(text.splitlines(), 1):
        h = head.match(line)
        if h:
            current = h.group(1).strip().strip("\"'")
            if key == current and table is None:
                return i
            continue
        m = pat.match(line)
        if m and current == table and key in m.groups():
            return i
    return None


def _is_real(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


class _Settings:
    """Values and where each came from (for error messages)."""

    def __init__(self) -> None:
        self.params: dict[str, float] = {}
        self.drive: dict[str, float] = {}
        self.kind: str | None = None
        self.options: dict[str, Any] = {}
        self.origin: dict[str, str] = {}  # "argument --d" or "FILE: [params] d (line N)"


def _read_config(path: str, s: _Settings) -> None:
    from ._params import FIELDS

    data, text = _load_toml(path)

    def where(table: str | None, key: str) -> str:
        line = _key_line(text, table, key)
        at = f" (line {line})" if line else ""
        name = f"[{table}] {key}" if table else f"[{key}]"
        return f"{path}: {name}{at}"

    tables = {"params", "base", "drive", "options"}  # [base]: the name in a sweep config
    for key, value in data.items():
        if key not in tables:
            hint = difflib.get_close_matches(key, sorted(tables), n=1)
            did = f" (did you mean [{hint[0]}]?)" if hint else ""
            raise CliError(
                f"{where(None, key)}: unknown table{did}; "
                "expected [params] (or [base]), [drive] and [options]"
            )
        if not isinstance(value, dict):
            raise CliError(f"{where(None, key)}: must be a table, e.g. [{key}]")

    def number(table: str, key: str, value: Any) -> float:
        if not _is_real(value):
            raise CliError(f"{where(table, key)} = {value!r}: must be a real number")
        return float(value)

    def unknown(table: str, key: str, allowed, what: str) -> CliError:
        hint = difflib.get_close_matches(key, list(allowed), n=1)
        did = f" (did you mean {hint[0]!r}?)" if hint else ""
        return CliError(
            f"{where(table, key)}: unknown {what}{did}; expected one of {', '.join(allowed)}"
        )

    if "params" in data and "base" in data:
        raise CliError(
            f"{where(None, 'base')}: give the parameters in [params] or [base], not both"
        )
    ptable = "base" if "base" in data else "params"
    for key, value in data.get(ptable, {}).items():
        if key not in FIELDS:
            raise unknown(ptable, key, FIELDS, "parameter")
        s.params[key] = number(ptable, key, value)
        s.origin[key] = where(ptable, key)

    drive = dict(data.get("drive", {}))
    if "kind" in drive:
        kind = drive.pop("kind")
        if not isinstance(kind, str) or kind not in _drive_classes():
            raise CliError(
                f"{where('drive', 'kind')} = {kind!r}: must be one of "
                f"{', '.join(repr(k) for k in _drive_classes())}"
            )
        s.kind = kind
        s.origin["kind"] = where("drive", "kind")
    for key, value in drive.items():
        if key not in _DRIVE_HELP:
            raise unknown("drive", key, ["kind", *_DRIVE_HELP], "drive option")
        s.drive[key] = number("drive", key, value)
        s.origin[key] = where("drive", key)

    for key, value in data.get("options", {}).items():
        if key in _RUN_NUMBERS:
            s.options[key] = number("options", key, value)
        elif key in _RUN_CHOICES:
            if value not in _RUN_CHOICES[key]:
                raise CliError(
                    f"{where('options', key)} = {value!r}: must be one of "
                    f"{', '.join(repr(c) for c in _RUN_CHOICES[key])}"
                )
            s.options[key] = value
        else:
            raise unknown("options", key, [*_RUN_NUMBERS, *_RUN_CHOICES], "option")
        s.origin[key] = where("options", key)


def _settings(args: argparse.Namespace) -> _Settings:
    s = _Settings()
    if args.config:
        _read_config(args.config, s)
    for dest, value in vars(args).items():
        if value is None or dest[:2] not in ("p_", "d_", "o_"):
            continue
        name = dest[2:]
        {"p_": s.params, "d_": s.drive, "o_": s.options}[dest[:2]][name] = value
        s.origin[name] = f"argument {_opt(name)}"
    if args.drive:
        s.kind = args.drive
        s.origin["kind"] = "argument --drive"
    return s


def _blame(exc: Exception, s: _Settings) -> str:
    """The core's message, with where the value it names was set."""
    msg = str(exc)
    m = re.match(r"\s*(\w+)\b", msg)
    if m and m.group(1) in s.origin:
        return f"{s.origin[m.group(1)]}: {msg}"
    return msg


# ---------------------------------------------------------------- commands


def _cmd_reproduce(args) -> int:
    from .reproduce import reproduce

    reproduce(args.out, quick=args.quick)
    return 0


def _cmd_simulate(args) -> int:
    from ._api import METRIC_NAMES, METRIC_UNITS, simulate
    from ._params import Params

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

    s = _settings(args)
    kind = s.kind or "dc"
    allowed = _drive_fields(kind)
    for name in s.drive:
        if name not in allowed:
            raise CliError(
                f"{s.origin[name]}: does not apply to the {kind!r} drive "
                f"(it takes {', '.join(allowed)})"
            )
    try:
        p = Params(**s.params)
        drive = _drive_classes()[kind](**s.drive)
        opts = dict(s.options)
        if "t_end" not in opts:
            omega = getattr(drive, "omega", None)
            opts["t_end"] = 4 * math.pi / abs(omega) if omega else 1.4
        r = simulate(p, drive, **opts)
    except (ValueError, TypeError) as exc:
        raise CliError(_blame(exc, s)) from exc

    m = r.metrics
    if args.json:
        clean = {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in m.items()
        }
        print(json.dumps(clean, indent=2))
    else:
        print(
            f"{kind} drive, {r.options['cylinder']} cylinder, {r.options['impact']} impacts, "
            f"{r.options['mechanism']}: {len(r.t)} samples to t = {r.t[-1]:.6g} s, "
            f"{len(r.events)} stage changes, {int(m['revolutions'])} complete revolutions, "
            f"energy closure {r.closure:.3g} J"
        )
        print(f"{'metric':<18} {'last rev':>13} {'average':>13}  unit")
        for name in METRIC_NAMES:
            if name.endswith("_avg") or name == "revolutions":
                continue
            avg = m.get(f"{name}_avg", math.nan)
            print(f"{name:<18} {m[name]:>13.6g} {avg:>13.6g}  {METRIC_UNITS[name]}")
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


def _write(option: str, path: Path, write) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write()
    except OSError as exc:
        raise CliError(f"argument {option}: cannot write {path}: {exc.strerror or exc}") from exc


def _plot_run(r, kind: str, path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 7.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    rows = [
        ("omega", r"crank speed $\dot\theta$ (rad/s)"),
        ("current", "current $i$ (A)"),
        ("xd", r"slider position $x_D$ (m)"),
    ]
    for ax, (name, label) in zip(axes, rows, strict=True):
        ax.plot(r.t, getattr(r, name), lw=1.0)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, lw=0.5)
    axes[-1].set_xlabel("time t (s)")
    axes[-1].set_xlim(r.t[0], r.t[-1])
    o = r.options
    fig.suptitle(
        f"{kind} drive, {o['cylinder']} cylinder, {o['impact']} impacts, "
        f"{o['mechanism']} (dt = {o['dt']:g} s)",
        fontsize=10.5,
    )
    fig.savefig(path, dpi=120)


def _cmd_sweep(args) -> int:
    # not "from . import sweep": the package's __getattr__ maps that name to a function
    from .sweeps import example_config, run_config

    if args.example:
        text = example_config()
        if args.config is None:
            print(text, end="" if text.endswith("\n") else "\n")
            return 0
        path = Path(args.config)
        if path.exists():
            raise CliError(f"{path}: exists; not overwriting it with the example")
        path.write_text(text, encoding="utf-8")
        print(f"wrote the example config to {path}")
        return 0
    if args.config is None:
        raise CliError("sweep needs CONFIG.toml (or --example to print one)")
    out = run_config(args.config, args.out, progress=not args.no_progress)
    print(f"wrote {out}")
    return 0


def _sel_value(text: str) -> Any:
    try:
        return float(text)
    except ValueError:
        return text


def _cmd_chart(args) -> int:
    if not Path(args.store).exists():
        raise CliError(f"{args.store}: no such store")
    sel = {}
    for item in args.sel:
        name, eq, value = item.partition("=")
        if not eq or not name:
            raise CliError(f"argument --sel: {item!r} must be NAME=VALUE")
        sel[name.strip()] = _sel_value(value.strip())
    y = None if args.y is None or args.y.lower() in ("none", "") else args.y
    from .charts import chart_store

    files = chart_store(args.store, args.x, y, args.metric, args.out, **sel)
    for f in files:
        print(f"wrote {f}")
    return 0


_COMMANDS = {
    "reproduce": _cmd_reproduce,
    "simulate": _cmd_simulate,
    "sweep": _cmd_sweep,
    "chart": _cmd_chart,
}


def _suggest(message: str, parser: argparse.ArgumentParser, argv: list[str]) -> str:
    """Add 'did you mean' to argparse's 'unrecognized arguments'."""
    if not message.startswith("unrecognized arguments"):
        return message
    sub = next((a for a in argv if a in _COMMANDS), None)
    known: list[str] = []
    for action in parser._actions:  # the subcommand's options
        if isinstance(action, argparse._SubParsersAction) and sub in action.choices:
            known = [o for a in action.choices[sub]._actions for o in a.option_strings]
    bad = [a.split("=")[0] for a in message.split(":", 1)[1].split() if a.startswith("-")]
    if not bad:
        return message
    close = difflib.get_close_matches(bad[0], known, n=1)
    where = f"{PROG} {sub}" if sub else PROG
    hint = f"did you mean {close[0]}?" if close else f"see {where} --help"
    return f"unrecognized option {bad[0]} for {where} ({hint})"


def main(argv: list[str] | None = None) -> int:
    """Run ``islider``; returns the exit status (0 ok, 2 user error)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        return _COMMANDS[args.command](args)
    except CliError as exc:
        return _fail(_suggest(str(exc), parser, argv))
    except BrokenPipeError:  # e.g. piped into head: not an error of the user's
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except (ValueError, TypeError, OSError) as exc:
        return _fail(str(exc) or type(exc).__name__)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


def _fail(message: str) -> int:
    print(f"{PROG}: error: {' '.join(message.split())}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
