"""main(): parse the command line, run the command, and turn user errors
into one line ``islider: error: ...`` on stderr with exit status 2."""

from __future__ import annotations

import argparse
import difflib
import os
import sys
import warnings

from .animate import cmd_animate
from .commands import cmd_chart, cmd_reproduce, cmd_sweep
from .explore import cmd_explore
from .parser import PROG, CliError, build_parser
from .simulate import cmd_simulate
from .studies import cmd_study
from .study_parsers import STUDIES
from .verify import cmd_verify

COMMANDS = {
    "reproduce": cmd_reproduce,
    "simulate": cmd_simulate,
    "sweep": cmd_sweep,
    "chart": cmd_chart,
    **dict.fromkeys(STUDIES, cmd_study),  # tolerance, sensitivity, optimize
    "animate": cmd_animate,
    "explore": cmd_explore,
    "verify": cmd_verify,
}


def _suggest(message: str, parser: argparse.ArgumentParser, argv: list[str]) -> str:
    """Add 'did you mean' to argparse's 'unrecognized arguments'."""
    if not message.startswith("unrecognized arguments"):
        return message
    sub = next((a for a in argv if a in COMMANDS), None)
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
        with warnings.catch_warnings():  # the package's warnings as one line each
            warnings.showwarning = _show_warning
            return COMMANDS[args.command](args)
    except CliError as exc:
        return _fail(_suggest(str(exc), parser, argv))
    except BrokenPipeError:  # e.g. piped into head: not an error of the user's
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except (ValueError, TypeError, OSError) as exc:
        return _fail(str(exc) or type(exc).__name__)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning as ``islider: warning: <text>`` on stderr (no source line)."""
    text = " ".join(str(message).split())
    print(f"{PROG}: warning: {text}", file=file or sys.stderr)


def _fail(message: str) -> int:
    print(f"{PROG}: error: {' '.join(message.split())}", file=sys.stderr)
    return 2
