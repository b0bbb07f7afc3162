"""Reading one catalogue row: its cells in SI (a number in its column's
unit, a string with its own unit, a pint Quantity; pint converts,
:mod:`islider_rs.units`), the columns its kind needs, and the core's rules
on its drive and limits (each built once) — every error one line naming
the file, the row and the column."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from .._vocab import check_name
from ..units import to_si
from .motors import (
    COLUMNS,
    DC_COLUMNS,
    KINDS,
    PM_COLUMNS,
    PM_LOOP,
    RATINGS,
    CatalogueError,
    Motor,
)


def read_text(path: str) -> str:
    try:
        with open(path, encoding="utf-8-sig") as f:
            return f.read()
    except FileNotFoundError:
        raise CatalogueError(f"{path}: no such file") from None
    except UnicodeDecodeError:
        raise CatalogueError(f"{path}: not a UTF-8 text file") from None
    except OSError as exc:
        raise CatalogueError(f"{path}: cannot read it: {exc.strerror or exc}") from None


def header_cell(source: str, cell: str) -> tuple[str, str]:
    """(column, unit) of a header cell "name" or "name [unit]"."""
    name, bracket, rest = cell.partition("[")
    name, unit = name.strip(), rest.strip()
    if not name.isidentifier() or (bracket and not unit.endswith("]")) or "[" in rest:
        raise CatalogueError(
            f"{source}: header cell {cell!r} must be a column name, optionally with its unit "
            "in brackets, e.g. 'kt [N m/A]'"
        )
    unit = unit[:-1].strip() if bracket else ""
    check_column(source, name, None, None)
    if unit:
        check_unit(source, name, unit)
    return name, unit


def check_column(source: str, name: str, label: str | None, row: int | None) -> None:
    try:
        check_name("catalogue column", name, COLUMNS, "")
    except ValueError as exc:
        at = f"{label}, " if label else ""
        raise CatalogueError(f"{source}: {at}{exc}", row, name) from None


def check_unit(source: str, column: str, unit: str) -> None:
    si = COLUMNS[column][0]
    if not si:
        raise CatalogueError(f"{source}: column {column!r} takes no unit (given {unit!r})")
    try:
        to_si(f"1 {unit}", si, column, plausible=False)
    except ValueError as exc:
        kind = getattr(exc, "kind", "unknown")
        why = f"is not a unit of {si}" if kind == "dimension" else "is not a unit pint knows"
        raise CatalogueError(
            f"{source}: column {column!r}: {unit!r} {why} (its SI unit: {si})",
            None,
            column,
        ) from None


def _blank(value: Any) -> bool:
    return value is None or (isinstance(value, str) and not value.strip())


def _value(column: str, value: Any, unit: str | None) -> float:
    """One cell in SI: a number (in ``unit`` if the column has one), a
    string with its own unit, or a pint Quantity."""
    si = COLUMNS[column][0]
    if isinstance(value, str):
        text = value.strip()
        try:
            number: Any = float(text)
        except ValueError:
            number = None
        value = text if number is None else number
    if isinstance(value, bool):
        raise ValueError(f"must be a real number [{si}], not {value!r}")
    if isinstance(value, (int, float)) and unit:
        value = f"{float(value)!r} {unit}"
    out = to_si(value, si, column)
    if isinstance(out, bool) or not isinstance(out, (int, float)):
        raise ValueError(f"must be a real number [{si}] or a quantity with a unit, not {value!r}")
    out = float(out)
    if not math.isfinite(out):
        raise ValueError(f"must be a finite number [{si}], not {out}")
    return out


def read_row(
    source: str, label: str, row: int, values: Mapping[str, Any], units: Mapping[str, str]
) -> Motor:
    if not isinstance(values, Mapping):
        raise CatalogueError(f"{source}: {label} must be a table of columns", row)
    given = {k: v for k, v in values.items() if not _blank(v)}
    for col in values:
        check_column(source, col, label, row)

    def fail(column: str, message: Any) -> CatalogueError:
        name = given.get("name")
        who = f"{label} (motor {name!r})" if isinstance(name, str) else label
        text = " ".join(str(message).split())
        return CatalogueError(f"{source}: {who}, column {column!r}: {text}", row, column)

    for col in ("name", "kind"):
        if col not in given:
            raise fail(col, "missing (every row needs a name and a kind)")
        if not isinstance(given[col], str):
            raise fail(col, f"must be a string, not {given[col]!r}")
    name, kind = given["name"].strip(), given["kind"].strip()
    try:
        check_name("motor kind", kind, KINDS, "")
    except ValueError as exc:
        raise fail("kind", exc) from None
    needed = (*(DC_COLUMNS if kind == "dc" else PM_COLUMNS), *RATINGS)
    for col in needed:
        if col not in given:
            raise fail(col, f"missing: a {kind} motor needs {', '.join(needed)}")
    if kind == "dc":
        for col in PM_LOOP:
            if col in given:
                raise fail(col, "is a pm motor's speed-loop setting; leave it blank for a dc motor")
    numbers: dict[str, float] = {}
    for col, v in given.items():
        if col in ("name", "kind"):
            continue
        try:
            numbers[col] = _value(col, v, units.get(col))
        except ValueError as exc:
            raise fail(col, exc) from None
    motor = Motor(name=name, kind=kind, **numbers)
    # the core's rules: the limits and the drive as the selection builds them
    try:
        motor.limits()
        if kind == "dc":
            motor.drive()
        else:
            motor.drive(crank_speed=1.0)
    except ValueError as exc:
        param = getattr(exc, "param", None)
        raise fail(param if isinstance(param, str) else "?", exc) from None
    return motor
