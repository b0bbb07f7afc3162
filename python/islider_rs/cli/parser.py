"""The argument parser of ``islider``: the subcommands and their options,
with help texts, units and defaults read from the vocabulary tables and
the drive classes."""

from __future__ import annotations

import argparse
import dataclasses

from .._config import DEFAULT_DRIVE, DRIVE_KIND_HELP, DRIVES, all_drive_fields
from .._drives import FIELD_HELP
from .._vocab import CHANNELS, METRICS, PARAMS, RUN_OPTIONS
from ..reproduce.paper import OMEGA, VT
from .study_parsers import add_parsers as add_study_parsers
from .verify import add_parser as add_verify_parser

PROG = "islider"
#: The channels ``islider simulate --plot`` draws, one panel each.
PLOT_CHANNELS = ("omega", "current", "xd")
# the metrics named in the help of sweep and chart
_HELP_METRICS = ("dwell_right", "omega_mean", "torque_rms", "current_rms")


class CliError(Exception):
    """A user error: reported as one line on stderr, exit status 2."""


class Parser(argparse.ArgumentParser):
    """argparse that raises CliError instead of printing usage and exiting."""

    def error(self, message: str):  # noqa: D401 - argparse's hook
        raise CliError(message)


def option(name: str) -> str:
    """The command-line option of a name: t_end -> --t-end."""
    return "--" + name.replace("_", "-")


#: t_end of a motor's run when none is given [s], and whether that run then
#: goes on until settled (t_end a time limit): islider simulate's and
#: islider animate's (the parser stores them in the parsed args, which
#: simulate.run_design reads: the help text and the run share them).
SIMULATE_MOTOR_RUN = (4.0, True)
ANIMATE_MOTOR_RUN = (2.0, False)


def _run_defaults(motor_t_end: float, settle: bool) -> dict[str, str]:
    """The help's defaults of t_end and until, which depend on the drive."""
    if settle:
        return {
            "t_end": f"{motor_t_end:g} s for dc and pm, a time limit: the run stops once "
            "settled; two periods (4π/ω) for constant_speed",
            "until": "settled for dc and pm without --t-end, else t_end",
        }
    return {
        "t_end": f"{motor_t_end:g} s for dc and pm, two periods (4π/ω) for constant_speed",
        "until": "t_end",
    }


def _unit(unit: str) -> str:
    """A unit as the help and the examples write it, as it is typed (the
    display vocabulary's input_text)."""
    from ..display import input_text

    return input_text(unit)


def _channel_text(name: str) -> str:
    c = CHANNELS[name]
    return f"{c.long_name} [{_unit(c.unit)}]"


def _metric_text(name: str) -> str:
    m = METRICS[name]
    return f"{m.long_name} [{_unit(m.unit)}]"


def _drive_defaults(name: str) -> tuple[list[str], str]:
    """(kinds that take the drive field ``name``, its default as text)."""
    kinds, values = [], set()
    for kind, cls in DRIVES.items():
        for f in dataclasses.fields(cls):
            if f.name == name:
                kinds.append(kind)
                values.add(f.default)
    if values == {None}:
        return kinds, "none"
    return kinds, f"{values.pop():g}" if len(values) == 1 else "?"


def _add_simulate(sub) -> None:
    sim = sub.add_parser(
        "simulate",
        allow_abbrev=False,
        help="simulate one design: print its metrics, write its time series and a plot",
        description="Simulate one design from t = 0 (event-located RK4). Values come from "
        "the paper's defaults, then --config FILE.toml ([params] or [base], [drive] with "
        f"kind = {'|'.join(repr(k) for k in DRIVES)}, [options] with "
        f"{', '.join(RUN_OPTIONS)}), then the options below. The series file has "
        "the columns " + ", ".join(f"{c.name} [{_unit(c.unit)}]" for c in CHANNELS.values()) + ".",
    )
    add_run_arguments(sim, SIMULATE_MOTOR_RUN)
    _add_simulate_outputs(sim)


def quantity(name: str, unit: str):
    """An argparse ``type``: a number in SI ``unit`` or a quantity with a
    unit ("65 mm", "600 rpm"), read and converted to SI by the package's one
    strict parser (islider_rs.units); an implausible magnitude is an error
    suggesting the likely unit."""

    def convert(text: str) -> float:
        from ..units import to_si

        try:
            si = to_si(text, unit, name)  # the package's one strict parser
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
        return float(si)

    convert.__name__ = f"quantity in {unit}"
    return convert


def add_run_arguments(sim, motor_run: tuple[float, bool]) -> None:
    """--config, the mechanism parameters, the drive and the run options
    (islider simulate and islider animate); numbers take units ("65 mm").
    ``motor_run``: (t_end of a motor's run when none is given [s], whether
    it then runs until settled), stored in the args for run_design."""
    sim.set_defaults(motor_run=motor_run)
    drive_dependent = _run_defaults(*motor_run)
    sim.add_argument(
        "--config",
        metavar="FILE.toml",
        help="TOML file with [params], [drive] and [options] tables",
    )
    g = sim.add_argument_group(
        "mechanism parameters (paper's section 5 defaults; a bare number is SI, "
        "or give a unit: --l1 '65 mm')"
    )
    for name, f in PARAMS.items():
        g.add_argument(
            option(name),
            dest=f"p_{name}",
            type=quantity(name, f.unit),
            metavar="VALUE",
            help=f"{f.long_name} [{_unit(f.unit)}] (default {f.default:g})",
        )
    g = sim.add_argument_group("drive (defaults: the paper's DC motor values)")
    g.add_argument(
        "--drive",
        choices=tuple(DRIVES),
        help=", ".join(f"{k}: {DRIVE_KIND_HELP[k]}" for k in DRIVES)
        + f" (default {DEFAULT_DRIVE})",
    )
    for name in all_drive_fields():
        kinds, default = _drive_defaults(name)
        unit, text = FIELD_HELP[name]
        g.add_argument(
            option(name),
            dest=f"d_{name}",
            type=quantity(name, unit),
            metavar="VALUE",
            help=f"{text} [{unit}] ({', '.join(kinds)}; default {default})",
        )
    g = sim.add_argument_group("run")
    for name, opt in RUN_OPTIONS.items():
        if opt.kind == "number":
            if name in drive_dependent:
                default = drive_dependent[name]
            else:
                default = "off" if opt.default is None else f"{opt.default:g}"
            g.add_argument(
                option(name),
                dest=f"o_{name}",
                type=quantity(name, opt.unit),
                metavar="VALUE",
                help=f"{opt.text} [{opt.unit}] (default {default})",
            )
        elif opt.kind == "choice":  # the core checks the name
            g.add_argument(
                option(name),
                dest=f"o_{name}",
                metavar="{" + ",".join(opt.choices) + "}",
                help=f"{opt.text}: {', '.join(opt.choices)} "
                f"(default {drive_dependent.get(name, opt.default)})",
            )
        elif opt.kind == "flag":
            g.add_argument(
                option(name),
                dest=f"o_{name}",
                action=argparse.BooleanOptionalAction,
                help=f"{opt.text} (default {'yes' if opt.default else 'no'})",
            )


def _add_simulate_outputs(sim) -> None:
    g = sim.add_argument_group("output (nothing is written unless asked for)")
    g.add_argument(
        "--out",
        metavar="DIR",
        help="write the series (DIR/series.csv) and the figure (DIR/simulate.png) into DIR",
    )
    g.add_argument(
        "--series",
        metavar="PATH",
        help="time series file, .csv or .parquet (needs pyarrow)",
    )
    g.add_argument(
        "--plot",
        metavar="PATH",
        help="figure of "
        + ", ".join(_channel_text(c) for c in PLOT_CHANNELS)
        + " with the stages shaded, the stops, the impacts and the dwell times (.png, .svg, .pdf)",
    )
    g.add_argument(
        "--units",
        choices=("design", "si"),
        default="design",
        help="units of the figure and the table: design (mm, ms, deg, rpm; default) or si",
    )
    g.add_argument("--no-series", action="store_true", help="do not write the series (with --out)")
    g.add_argument("--no-plot", action="store_true", help="do not write the figure (with --out)")
    g.add_argument(
        "--json",
        action="store_true",
        help="print the metrics as JSON (NaN as null) instead of a table",
    )


def _add_animate(sub) -> None:
    ani = sub.add_parser(
        "animate",
        allow_abbrev=False,
        help="animate one design's run: the linkage moving beside its traces (GIF or MP4)",
        description="Simulate one design (the options of islider simulate; default: the "
        "paper's design at DC start-up from rest, t_end "
        f"{ANIMATE_MOTOR_RUN[0]:g} s) and write an animation of the "
        "linkage drawn to scale beside the crank speed, the current and x_D, the stages "
        "shaded, a cursor, the stops flashing at each impact. Frames are the run's own "
        "samples. GIF through Pillow; MP4 needs ffmpeg on the PATH.",
    )
    add_run_arguments(ani, ANIMATE_MOTOR_RUN)
    g = ani.add_argument_group("animation")
    g.add_argument(
        "--out",
        metavar="FILE",
        default="islider-animate.gif",
        help="FILE.gif or FILE.mp4 (default: islider-animate.gif)",
    )
    g.add_argument(
        "--fps", type=float, default=30.0, help="frames per second of the animation (default 30)"
    )
    g.add_argument(
        "--speed",
        type=float,
        default=1.0,
        help="run time per animation time: 0.1 plays ten times slower than real (default 1)",
    )
    g.add_argument(
        "--units",
        choices=("design", "si"),
        default="design",
        help="units of the drawing and traces: design (mm, deg, rpm; default) or si",
    )
    g.add_argument("--no-progress", action="store_true", help="no progress bar")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``islider`` (all subcommands)."""
    parser = Parser(
        prog=PROG,
        allow_abbrev=False,
        description="Intermittent slider-crank (Fung, Chiang, Chen 2009): reproduce the "
        "paper, simulate one design, sweep many, chart a sweep. SI units throughout, "
        "angles in radians.",
    )
    sub = parser.add_subparsers(
        dest="command", metavar="COMMAND", required=True, parser_class=Parser
    )

    rep = sub.add_parser(
        "reproduce",
        allow_abbrev=False,
        help="the paper's Fig. 5, Fig. 6 and its numbers, side by side with ours",
        description="Write Fig. 5 ("
        + ", ".join(_channel_text(c) for c in ("xd", "xd_dot", "xd_ddot", "x"))
        + f" at a constant {OMEGA:g} rad/s), Fig. 6 ("
        + ", ".join(_channel_text(c) for c in ("omega", "current"))
        + f" at DC startup, VT = {VT:g} V), the {_channel_text('torque')} at {OMEGA:g} rad/s, "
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

    _add_simulate(sub)
    _add_animate(sub)

    swp = sub.add_parser(
        "sweep",
        allow_abbrev=False,
        help="run a sweep described in TOML, with a progress bar",
        description="Run the outer product of the parameter values in CONFIG.toml and "
        "write the metrics ("
        + ", ".join(_metric_text(m) for m in _HELP_METRICS)
        + ", ...) to a store; a rerun resumes. --example prints an example "
        "config (or writes it to CONFIG if that file does not exist).",
    )
    swp.add_argument("config", nargs="?", metavar="CONFIG.toml")
    swp.add_argument(
        "--out",
        metavar="P",
        help="Zarr store (.zarr), NetCDF file (.nc) or CSV table (.csv), by the suffix "
        "(default: CONFIG with the suffix .zarr)",
    )
    swp.add_argument("--example", action="store_true", help="an example config")
    swp.add_argument("--no-progress", action="store_true", help="no progress bar")

    cht = sub.add_parser(
        "chart",
        allow_abbrev=False,
        help="chart a metric of a sweep store",
        description="Chart one metric of a sweep store against one swept parameter (a line "
        "chart) or two (a map). Parameters and metrics keep their units ("
        + ", ".join(f"{n} [{_unit(PARAMS[n].unit)}]" for n in ("d", "m4", "k"))
        + ", "
        + ", ".join(f"{n} [{_unit(METRICS[n].unit)}]" for n in _HELP_METRICS)
        + ").",
    )
    cht.add_argument("store", metavar="P", help="the store written by islider sweep")
    cht.add_argument("--x", default="d", help="parameter on the x axis (default d)")
    cht.add_argument(
        "--y", default="e", help="parameter on the y axis (default e); 'none' for a line chart"
    )
    cht.add_argument(
        "--metric",
        default="dwell_right",
        help=f"metric to show (default {_metric_text('dwell_right')})",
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
        help='fix the other swept parameters, e.g. P --sel k=100 "e=86.65 mm" '
        "(a number is SI, or give its unit; give P first)",
    )
    add_study_parsers(sub)  # the design studies (issue 11)
    add_verify_parser(sub)  # the verifying reader (issue 27)
    _add_explore(sub)
    return parser


def _add_explore(sub) -> None:
    exp = sub.add_parser(
        "explore",
        allow_abbrev=False,
        help="the interactive design explorer in the browser",
        description="Serve the design explorer (a Panel app on the Rust core): the design's "
        "parameters in mm, kg, N/m, the drive, the settled metrics, the mechanism drawn to "
        "scale, the kinematic dwell map and sweeps around the design. Binds to 127.0.0.1 "
        "only unless --address is given. Needs pip install 'islider_rs[explore]'.",
    )
    exp.add_argument(
        "--port", type=int, default=0, metavar="N", help="TCP port (default: a free one)"
    )
    exp.add_argument("--no-browser", action="store_true", help="do not open a browser")
    exp.add_argument(
        "--address",
        default="127.0.0.1",
        help="address to bind (default 127.0.0.1: this machine only; 0.0.0.0 serves the network)",
    )
    exp.add_argument(
        "--allow-host",
        action="append",
        default=[],
        metavar="NAME[:PORT]",
        help="another name the browser may reach the explorer by (repeatable; default port: "
        "--port). Requests naming anything else (a Host other than localhost, 127.0.0.1, "
        "--address or, with 0.0.0.0, an IP address) are refused with 403",
    )
