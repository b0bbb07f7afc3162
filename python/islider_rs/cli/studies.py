"""``islider tolerance|sensitivity|optimize|select-motor CONFIG.toml``:
the design studies' commands, thin front ends of :mod:`.study_config` and
:mod:`.select_motor` (their parser entries: :mod:`.study_parsers`, their
example configs: :mod:`.study_examples`, :mod:`.select_motor`)."""

from __future__ import annotations

from .commands import print_or_write_example
from .parser import CliError


def cmd_study(args) -> int:
    from . import select_motor, study_config, study_examples

    kind = args.command
    if args.example:
        text = select_motor.example() if kind == "select-motor" else study_examples.example(kind)
        return print_or_write_example(text, args.config)
    if args.config is None:
        raise CliError(f"{kind} needs CONFIG.toml (or --example to print one)")
    run = {
        "tolerance": study_config.run_tolerance,
        "sensitivity": study_config.run_sensitivity,
        "optimize": study_config.run_optimize,
        "select-motor": select_motor.run_selection,
    }[kind]
    for f in run(args.config, args.out, progress=not args.no_progress):
        print(f"wrote {f}")
    return 0
