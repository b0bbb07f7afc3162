"""``islider tolerance|sensitivity|optimize CONFIG.toml``: the design
studies' commands, thin front ends of :mod:`islider_rs.studies.config`
(their parser entries: :mod:`.study_parsers`)."""

from __future__ import annotations

from .commands import print_or_write_example
from .parser import CliError


def cmd_study(args) -> int:
    from ..studies import config, examples

    kind = args.command
    if args.example:
        return print_or_write_example(examples.example(kind), args.config)
    if args.config is None:
        raise CliError(f"{kind} needs CONFIG.toml (or --example to print one)")
    run = {
        "tolerance": config.run_tolerance,
        "sensitivity": config.run_sensitivity,
        "optimize": config.run_optimize,
    }[kind]
    for f in run(args.config, args.out, progress=not args.no_progress):
        print(f"wrote {f}")
    return 0
