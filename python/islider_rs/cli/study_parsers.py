"""The design studies' subcommands on the parser (``islider tolerance|
sensitivity|optimize|select-motor CONFIG.toml``): their help texts and
options. Their commands are in :mod:`.studies`."""

from __future__ import annotations

STUDIES = {
    "tolerance": (
        "a tolerance study: Monte Carlo spread, yield inside a spec, variance shares",
        "Draw designs around a nominal one within tolerances, run them (a progress bar with "
        "the ETA) and write the samples and their metrics to a Zarr store (a rerun resumes), "
        "a summary (mean, std, p1, p50, p99 of every metric), the yield inside the spec, the "
        "rules the failing draws break, each parameter's share of the variance, histograms "
        "with the spec limits and a variance-share chart.",
    ),
    "sensitivity": (
        "sensitivities: d metric / d parameter and elasticities, with error estimates",
        "Central differences at two step sizes in one batch call: the derivative of every "
        "metric with respect to each parameter [metric unit / parameter unit], its estimated "
        "error and the elasticity (dm/dp) p/m; where a metric is not differentiable the "
        "reason instead of a number. Writes a Zarr store, a CSV table and tornado charts.",
    ),
    "optimize": (
        "multi-objective design under constraints and motor limits: the Pareto front",
        "A space-filling sample of the bounds (a progress bar with the ETA; a resumable "
        "store), its non-dominated feasible designs, the chosen design refined with "
        "scipy.optimize, the front as CSV and a chart (infeasible designs grey, the chosen "
        "one marked).",
    ),
    "select-motor": (
        "choose the motor and the gear ratio from a catalogue, the impacts in the loop",
        "Run every motor of a catalogue (CSV or TOML, units in headers or cells) at every "
        "gear ratio to its settled motion on the batch engine (a progress bar; a resumable "
        "store), check each against its motor's ratings (check_motor: utilisation = demand / "
        "limit, <= 1 passes) and the targets, and rank the passing ones by a criterion "
        "(torque_cont, price, mass, ...). Prints the table, writes it as CSV, and charts the "
        "candidates on the torque-speed plane and the best few's utilisations.",
    ),
}


def add_parsers(sub) -> None:
    """Register the studies' subcommands on ``sub`` (argparse subparsers)."""
    for name, (help_text, description) in STUDIES.items():
        p = sub.add_parser(
            name,
            allow_abbrev=False,
            help=help_text,
            description=description
            + " --example prints an example config (or writes it to CONFIG if that file "
            "does not exist).",
        )
        p.add_argument("config", nargs="?", metavar="CONFIG.toml")
        p.add_argument(
            "--out",
            metavar="STEM",
            help="output path without suffix: STEM.zarr, STEM_*.csv, STEM_*.png/.svg "
            "(default: CONFIG without its suffix)",
        )
        p.add_argument("--example", action="store_true", help="an example config")
        p.add_argument("--no-progress", action="store_true", help="no progress bar")
