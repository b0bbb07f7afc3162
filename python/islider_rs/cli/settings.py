"""The values of ``islider simulate``: the paper's defaults, then the config
file (read by the one config reader), then the command line; each value
remembers where it was set, so that an error of the core (which names the
parameter in ``exc.param``) says which key or argument to fix."""

from __future__ import annotations

import argparse
from typing import Any

from .._config import (
    DEFAULT_DRIVE,
    Config,
    drive_fields,
    read_config,
    read_drive,
    read_options,
    read_params,
)
from .parser import CliError, option

# [base]: the name of the table in a sweep config, accepted here too
_PARAM_TABLES = ("params", "base")
_TABLES = (*_PARAM_TABLES, "drive", "options")


class Settings:
    """Values and where each came from (for error messages)."""

    def __init__(self) -> None:
        self.params: dict[str, float] = {}
        self.drive: dict[str, float] = {}
        self.kind: str | None = None
        self.options: dict[str, Any] = {}
        self.origin: dict[str, str] = {}  # "argument --d" or "FILE: [params] d (line N)"

    def set(self, section: dict, name: str, value: Any, origin: str) -> None:
        section[name] = value
        self.origin[name] = origin

    def read(self, cfg: Config) -> None:
        """The values of a config file (``[params]`` or ``[base]``,
        ``[drive]``, ``[options]``)."""
        cfg.check_top(_TABLES)
        if all(t in cfg.doc for t in _PARAM_TABLES):
            raise cfg.error(None, "base", "give the parameters in [params] or [base], not both")
        ptable = "base" if "base" in cfg.doc else "params"
        for name, v in read_params(cfg, ptable).items():
            self.set(self.params, name, v, cfg.where(ptable, name))
        kind, fields = read_drive(cfg, "drive")
        if kind is not None:
            self.kind = kind
            self.origin["kind"] = cfg.where("drive", "kind")
        for name, v in fields.items():
            self.set(self.drive, name, v, cfg.where("drive", name))
        run, _ = read_options(cfg, "options")
        for name, v in run.items():
            self.set(self.options, name, v, cfg.where("options", name))

    def drive_kind(self) -> str:
        """The drive's kind; CliError if a field set does not apply to it."""
        kind = self.kind or DEFAULT_DRIVE
        allowed = drive_fields(kind)
        for name in self.drive:
            if name not in allowed:
                raise CliError(
                    f"{self.origin[name]}: does not apply to the {kind!r} drive "
                    f"(it takes {', '.join(allowed)})"
                )
        return kind

    def blame(self, exc: BaseException) -> str:
        """The core's message, with where the value it names was set."""
        param = getattr(exc, "param", None)
        if param in self.origin:
            return f"{self.origin[param]}: {exc}"
        return str(exc)


def settings(args: argparse.Namespace) -> Settings:
    s = Settings()
    if args.config:
        try:
            s.read(read_config(args.config))
        except ValueError as exc:  # a ConfigError: already one line at the key
            raise CliError(str(exc)) from None
    sections = {"p_": s.params, "d_": s.drive, "o_": s.options}
    for dest, value in vars(args).items():
        if value is not None and dest[:2] in sections:
            s.set(sections[dest[:2]], dest[2:], value, f"argument {option(dest[2:])}")
    if args.drive:
        s.kind = args.drive
        s.origin["kind"] = "argument --drive"
    return s
