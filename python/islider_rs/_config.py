"""The one reader of islider's TOML files (``islider simulate --config`` and
``islider sweep CONFIG``): the document, the line of every table and key,
one-line errors that name the file, the table, the key and its line
(``run.toml: [grid] d (line 7): ...``), did-you-mean for unknown tables and
keys (the package's one name lookup, :func:`islider_rs._vocab.check_name`),
and the readers of the tables both commands share: parameters, the drive
(its table of kinds) and the run options.

Values are converted to the types the API takes (numbers, integers,
strings); a number may be a quantity with a unit (``l1 = "65 mm"``,
``omega = "600 rpm"``), read by the package's one strict parser and
converted to the key's SI unit (:mod:`islider_rs.units`; text that is not
one number with a unit, a wrong dimension, an unknown unit or a magnitude
that cannot be right is one line at the key). Whether a value is allowed is
for the core to say: its DesignError
names the parameter (``exc.param``), and :meth:`Config.error_at` puts the
error at that key's line.
"""

from __future__ import annotations

import dataclasses
import os
import re
import sys
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from ._drives import FIELD_HELP, ConstantSpeed, DcMotor, PmServo
from ._errors import shown
from ._params import Params
from ._vocab import CHOICES, PARAMS, RUN_OPTIONS, UnknownNameError, check_name

#: The drive table: ``kind`` in a [drive] table -> the drive class, keyed by
#: the core's drive kinds (``isl.CHOICES["drive"]``); "constant" is accepted
#: too, as the first releases spelled it.
DRIVES: dict[str, type] = dict(
    zip(CHOICES["drive"], (ConstantSpeed, DcMotor, PmServo), strict=True),
    constant=ConstantSpeed,
)
DEFAULT_DRIVE = "dc"

#: What each drive kind is (islider simulate's --drive help, the explorer's drive menu).
DRIVE_KIND_HELP: dict[str, str] = {
    "dc": "separately excited DC motor",
    "pm": "PM servo with constant iq or a PI speed loop",
    "constant_speed": "prescribed crank speed",
    "constant": "prescribed crank speed (the old name of constant_speed)",
}


class ConfigError(ValueError):
    """A mistake in a config file, as one line naming the file, the key and
    its line."""


def _toml():
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # Python 3.10: the same parser, as a package
        try:
            import tomli as tomllib
        except ModuleNotFoundError as exc:
            raise ConfigError(
                "reading TOML on Python 3.10 needs tomli (pip install tomli)"
            ) from exc
    return tomllib


def _table_name(name: str) -> str:
    return f"[{name}]"


# a table header ([name], [[name]], ["name"]) and a key (bare, quoted, dotted)
_HEADER = re.compile(r"^\s*\[\[?\s*(?P<name>[^\[\]#]+?)\s*\]\]?\s*(?:#.*)?$")
_KEY = re.compile(r"""^\s*(?P<key>"[^"]*"|'[^']*'|[A-Za-z0-9_-]+)\s*[.=]""")


def _unquote(name: str) -> str:
    name = name.strip()
    if len(name) >= 2 and name[0] == name[-1] and name[0] in "\"'":
        return name[1:-1]
    return name


def _index_lines(text: str) -> dict[tuple[str | None, str], int]:
    """(table, key) -> the line (1-based) where it is first set; (None,
    name) for a table's header and for a top-level key."""
    lines: dict[tuple[str | None, str], int] = {}
    table: str | None = None
    in_string: str | None = None  # inside a multi-line string: its delimiter
    for i, raw in enumerate(text.splitlines(), 1):
        if in_string is not None:
            if raw.count(in_string) % 2 == 1:
                in_string = None
            continue
        head = _HEADER.match(raw)
        if head:
            parts = [_unquote(p) for p in head.group("name").split(".")]
            table = ".".join(parts)
            lines.setdefault((None, table), i)
            if len(parts) > 1:  # [a.b] sets key b of table a
                lines.setdefault((".".join(parts[:-1]), parts[-1]), i)
            continue
        key = _KEY.match(raw)
        if key:
            lines.setdefault((table, _unquote(key.group("key"))), i)
        for delim in ('"""', "'''"):
            if raw.count(delim) % 2 == 1:
                in_string = delim
                break
    return lines


class Config:
    """A parsed TOML file: ``doc`` (the dict) and where each key is."""

    def __init__(self, path: str, text: str) -> None:
        self.path = path
        self._lines = _index_lines(text)
        toml = _toml()
        try:
            self.doc: dict[str, Any] = toml.loads(text)
        except toml.TOMLDecodeError as exc:
            raise ConfigError(f"{path}: invalid TOML: {exc}") from None
        except ValueError:  # an int of more than sys.get_int_max_str_digits() digits
            raise ConfigError(
                f"{path}: an integer of thousands of digits; no value of the model has as many"
            ) from None

    # -- where ------------------------------------------------------------

    def line(self, table: str | None, key: str | None) -> int | None:
        """The line of ``key`` in ``[table]``; key None: the table's header;
        table None: a top-level key or table."""
        if key is None:
            return self._lines.get((None, table)) if table is not None else None
        return self._lines.get((table, key))

    def where(self, table: str | None, key: str | None = None) -> str:
        """'FILE: [table] key (line N)' (or '[table]', or a top-level 'key')."""
        if table is None:
            if key is None:
                return self.path
            name = _table_name(key) if isinstance(self.doc.get(key), dict) else key
        else:
            name = _table_name(table) if key is None else f"{_table_name(table)} {key}"
        line = self.line(table, key)
        return f"{self.path}: {name}" + (f" (line {line})" if line is not None else "")

    def error(self, table: str | None, key: str | None, message: Any) -> ConfigError:
        """A one-line ConfigError at that key."""
        return ConfigError(f"{self.where(table, key)}: {' '.join(str(message).split())}")

    def locate(self, param: str | None, tables: Sequence[str]) -> tuple[str | None, str | None]:
        """(table, key) of the first of ``tables`` that sets ``param``;
        (None, None) if none does (the file itself: a default value, or a
        name no table sets, is blamed on no table)."""
        for t in tables:
            if param is not None and isinstance(self.doc.get(t), dict) and param in self.doc[t]:
                return t, param
        if param is not None and param in self.doc and not isinstance(self.doc[param], dict):
            return None, param
        return None, None

    def error_at(self, exc: BaseException, tables: Sequence[str]) -> ConfigError:
        """The error ``exc`` (e.g. a DesignError of the core) at the key its
        ``param`` attribute names, in the first of ``tables`` that has it."""
        table, key = self.locate(getattr(exc, "param", None), tables)
        return self.error(table, key, exc)

    # -- structure ----------------------------------------------------------

    def check_name(
        self,
        table: str | None,
        key: str,
        known: Iterable[str],
        what: str,
        context: str = "",
        name: str | None = None,
    ) -> None:
        """ConfigError at ``key`` unless ``name`` (default: the key) is one
        of ``known``, with a did-you-mean; ``what`` says what kind of name it
        is, ``context`` where it was given."""
        try:
            check_name(what, key if name is None else name, known, context)
        except UnknownNameError as exc:
            raise self.error(table, key, exc) from None

    def check_top(self, tables: Sequence[str], keys: Sequence[str] = ()) -> None:
        """Every top-level entry is one of ``tables`` (tables) or ``keys``."""
        for name, value in self.doc.items():
            if isinstance(value, dict):
                self.check_name(None, name, tables, "table")
            elif name not in keys:
                if name in tables:
                    raise self.error(None, name, f"must be a table {_table_name(name)}")
                self.check_name(None, name, (*tables, *keys), "key")

    def table(self, name: str) -> dict[str, Any]:
        """The table ``[name]`` ({} if absent)."""
        t = self.doc.get(name, {})
        if not isinstance(t, dict):
            raise self.error(None, name, f"must be a table {_table_name(name)}")
        return t

    # -- values -----------------------------------------------------------

    def number(self, table: str | None, key: str, value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(
                table, key, f"must be a real number, not {type(value).__name__} {shown(value)}"
            )
        try:
            return float(value)
        except OverflowError:  # an int of hundreds of digits
            raise self.error(table, key, f"{shown(value)} is too large for a float") from None

    def quantity(self, table: str | None, key: str, value: Any, unit: str) -> float:
        """A number in SI ``unit``: a TOML number (SI), or a string with a
        unit ("65 mm") converted to SI; ConfigError at the key otherwise."""
        from .units import to_si

        try:
            value = to_si(value, unit, key)
        except ValueError as exc:  # a UnitError: already names the key
            if getattr(exc, "kind", "") == "unknown":  # not a number, nor a quantity
                raise self.error(
                    table, key, f"must be a real number [{unit}] or a quantity with a unit: {exc}"
                ) from None
            raise self.error(table, key, exc) from None
        return self.number(table, key, value)

    def integer(self, table: str | None, key: str, value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(
                table, key, f"must be an integer, not {type(value).__name__} {shown(value)}"
            )
        return value

    def flag(self, table: str | None, key: str, value: Any) -> bool:
        if not isinstance(value, bool):
            raise self.error(
                table, key, f"must be true or false, not {type(value).__name__} {shown(value)}"
            )
        return value

    def string(self, table: str | None, key: str, value: Any) -> str:
        if not isinstance(value, str):
            raise self.error(
                table, key, f"must be a string, not {type(value).__name__} {shown(value)}"
            )
        return value


def read_config(path: str | os.PathLike) -> Config:
    """Read and parse a TOML file; ConfigError (one line, naming the file)
    if it is missing, unreadable, not UTF-8 or not TOML."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the config: {exc.strerror or exc}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        bad = data[exc.start : exc.start + 1]
        raise ConfigError(
            f"{path}: not a UTF-8 text file (byte {exc.start} is {bad!r}); TOML files are UTF-8"
        ) from None
    return Config(path, text)


# --------------------------------------------------------------------------
# the tables both commands read


def read_params(cfg: Config, table: str) -> dict[str, float]:
    """The Params fields set in ``[table]``, as floats (checked by the core
    when the design is built or run)."""
    values = {}
    for key, value in cfg.table(table).items():
        cfg.check_name(table, key, PARAMS, "parameter")
        values[key] = cfg.quantity(table, key, value, PARAMS[key].unit)
    return values


def drive_fields(kind: str) -> tuple[str, ...]:
    """The fields of the drive of that kind."""
    return tuple(f.name for f in dataclasses.fields(DRIVES[kind]))


def all_drive_fields() -> tuple[str, ...]:
    """Every drive field, once, in the order of the kinds."""
    out: dict[str, None] = {}
    for kind in DRIVES:
        out.update(dict.fromkeys(drive_fields(kind)))
    return tuple(out)


def read_drive(cfg: Config, table: str = "drive") -> tuple[str | None, dict[str, float]]:
    """(kind or None, fields) of ``[table]``. With a kind, every field must
    be one of that kind's; without, one of any drive's."""
    t = dict(cfg.table(table))
    kind = None
    if "kind" in t:
        kind = cfg.string(table, "kind", t.pop("kind"))
        cfg.check_name(table, "kind", DRIVES, "drive kind", name=kind)
    fields = {}
    for key, value in t.items():
        if kind is None:
            cfg.check_name(table, key, ("kind", *all_drive_fields()), "drive option")
        else:
            cfg.check_name(table, key, drive_fields(kind), "drive option", f"kind = {kind!r}")
        fields[key] = cfg.quantity(table, key, value, FIELD_HELP[key][0])
    return kind, fields


def make_drive(kind: str | None, fields: Mapping[str, float]):
    """The drive of that kind (default DcMotor) with those fields."""
    return DRIVES[kind or DEFAULT_DRIVE](**fields)


def read_design(cfg: Config) -> tuple[Params, Any]:
    """(base Params, drive) from ``[base]`` and ``[drive]``, each error put
    at its table."""
    values = read_params(cfg, "base")
    try:
        base = Params(**values)
    except (TypeError, ValueError) as exc:
        raise cfg.error_at(exc, ("base",)) from None
    kind, fields = read_drive(cfg, "drive")
    try:
        drive = make_drive(kind, fields)
    except (TypeError, ValueError) as exc:
        raise cfg.error_at(exc, ("drive",)) from None
    return base, drive


def read_options(
    cfg: Config, table: str = "options", extra: Mapping[str, str] | None = None
) -> tuple[dict[str, Any], dict[str, Any]]:
    """(run options, extra options) set in ``[table]``: the run options are
    those of the vocabulary (:data:`islider_rs.RUN_OPTIONS`: numbers,
    choices, flags); ``extra`` maps the other keys allowed to their type,
    "integer" or "string"."""
    extra = dict(extra or {})
    convert = {"choice": cfg.string, "flag": cfg.flag}
    run: dict[str, Any] = {}
    more: dict[str, Any] = {}
    for key, value in cfg.table(table).items():
        cfg.check_name(table, key, (*RUN_OPTIONS, *extra), "option")
        if key in RUN_OPTIONS:
            opt = RUN_OPTIONS[key]
            if opt.kind == "number":
                run[key] = cfg.quantity(table, key, value, opt.unit)
            else:
                run[key] = convert[opt.kind](table, key, value)
        else:
            more[key] = (cfg.integer if extra[key] == "integer" else cfg.string)(table, key, value)
    return run, more
