"""The small commands of ``islider``: reproduce, sweep and chart (each a
thin front end of its package)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .parser import CliError


def print_or_write_example(text: str, config: str | None) -> int:
    """``--example``: print the example config, or write it to ``config``
    (never over an existing file)."""
    if config is None:
        print(text, end="" if text.endswith("\n") else "\n")
        return 0
    path = Path(config)
    if path.exists():
        raise CliError(f"{path}: exists; not overwriting it with the example")
    path.write_text(text, encoding="utf-8")
    print(f"wrote the example config to {path}")
    return 0


def cmd_reproduce(args) -> int:
    from ..reproduce import reproduce

    reproduce(args.out, quick=args.quick)
    return 0


def cmd_sweep(args) -> int:
    # not "from .. import sweep": the package's __getattr__ maps that name to a function
    from ..sweeps import example_config, run_config

    if args.example:
        return print_or_write_example(example_config(), args.config)
    if args.config is None:
        raise CliError("sweep needs CONFIG.toml (or --example to print one)")
    out = run_config(args.config, args.out, progress=not args.no_progress)
    print(f"wrote {out}")
    return 0


def _sel_value(name: str, text: str) -> Any:
    """A --sel value: a parameter's number, bare (SI) or with a unit
    ("86.65 mm"), in SI; anything else a number or the text."""
    from .._vocab import PARAMS
    from ..units import to_si

    if name in PARAMS:
        try:
            return float(to_si(text, PARAMS[name].unit, name))
        except ValueError as exc:
            raise CliError(f"argument --sel: {exc}") from None
    try:
        return float(text)
    except ValueError:
        return text


def cmd_chart(args) -> int:
    if not Path(args.store).exists():
        raise CliError(f"{args.store}: no such store")
    sel = {}
    for item in args.sel:
        name, eq, value = item.partition("=")
        if not eq or not name:
            raise CliError(f"argument --sel: {item!r} must be NAME=VALUE")
        sel[name.strip()] = _sel_value(name.strip(), value.strip())
    y = None if args.y is None or args.y.lower() in ("none", "") else args.y
    from ..charts import chart_store

    files = chart_store(args.store, args.x, y, args.metric, args.out, **sel)
    for f in files:
        print(f"wrote {f}")
    return 0
