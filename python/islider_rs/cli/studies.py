"""``islider tolerance|sensitivity|optimize CONFIG.toml``: the design
studies' commands, thin front ends of :mod:`islider_rs.studies.config`
(their parser entries: :mod:`.study_parsers`)."""

from __future__ import annotations

from pathlib import Path

from .parser import CliError


def cmd_study(args) -> int:
    from ..studies import config, examples

    kind = args.command
    if args.example:
        text = examples.example(kind)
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
        raise CliError(f"{kind} needs CONFIG.toml (or --example to print one)")
    run = {
        "tolerance": config.run_tolerance,
        "sensitivity": config.run_sensitivity,
        "optimize": config.run_optimize,
    }[kind]
    for f in run(args.config, args.out, progress=not args.no_progress):
        print(f"wrote {f}")
    return 0
