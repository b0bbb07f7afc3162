"""A catalogue of motors to choose from (docs/motor_selection.md): one row
per motor — its name, its kind (``dc`` or ``pm``), the drive's constants as
:class:`~islider_rs.DcMotor` and :class:`~islider_rs.PmServo` take them, its
ratings (the limits of :class:`~islider_rs.MotorLimits`) and optionally its
mass and price — read from CSV or TOML with units (a column header, a
``[units]`` table or a cell may carry one; pint converts to SI,
:mod:`islider_rs.units`). Every value is checked where it is read: a bad
one is one line naming the file, the row and the column. The rules of the
values are the core's (the drives and the limits are built, and so
checked, for every row)."""

from __future__ import annotations

import csv
import dataclasses
import io
import math
import os
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .._drives import FIELD_HELP, DcMotor, PmServo
from .._motor import MotorLimits
from .._vocab import MOTOR_LIMITS, check_name
from ..units import to_si

#: The motor kinds a catalogue row may have, and what each runs as.
KINDS = {
    "dc": "DcMotor at its rated voltage vt",
    "pm": "PmServo under its PI speed loop, held at the crank speed the designer gives",
}

_RATINGS = ("torque_cont", "torque_peak", "current_cont", "current_peak", "speed_max")
_DC = ("kt", "kb", "ra", "la", "jm", "bm", "vt")
_PM = ("kt", "jm", "bm")
_PM_LOOP = ("iq_max", "kp", "ki")


def _columns() -> dict[str, tuple[str, str, str]]:
    """column -> (SI unit, what it is, who needs it); units and texts from
    the drives' field table and the core's motor limits."""
    cols: dict[str, tuple[str, str, str]] = {
        "name": ("", "the motor's name, unique in the catalogue", "every row"),
        "kind": ("", "dc or pm (" + "; ".join(f"{k}: {v}" for k, v in KINDS.items()) + ")", "every row"),
    }
    for name in ("kt", "kb", "ra", "la", "jm", "bm", "vt"):
        unit, text = FIELD_HELP[name]
        need = "dc and pm" if name in _PM else "dc (a pm row may give it; not used)"
        cols[name] = (unit, text + (" (the rated voltage)" if name == "vt" else ""), need)
    for name in _PM_LOOP:
        unit, text = FIELD_HELP[name]
        cols[name] = (unit, text, "pm, optional (default: docs/motor_selection.md)")
    for name in _RATINGS:
        lim = MOTOR_LIMITS[name]
        cols[name] = (lim.unit, lim.definition.split(":")[0], "every row")
    lim = MOTOR_LIMITS["inertia_ratio_max"]
    cols["inertia_ratio_max"] = (lim.unit, lim.definition, "optional")
    cols["mass"] = ("kg", "the motor's mass", "optional")
    cols["price"] = ("1", "the motor's price, in any one currency (a bare number)", "optional")
    return cols


#: The catalogue's columns: name -> (SI unit, what it is, which rows need it).
COLUMNS: dict[str, tuple[str, str, str]] = _columns()


class CatalogueError(ValueError):
    """A bad catalogue: one line naming the file, the row (``row``: its
    line in a CSV file, its position among the TOML ``[[motor]]`` tables,
    1-based) and the column (``column``)."""

    def __init__(self, message: str, row: int | None = None, column: str | None = None) -> None:
        super().__init__(message)
        self.row = row
        self.column = column


@dataclass(frozen=True)
class Motor:
    """One catalogue row, in SI units (None: not given). The fields are the
    catalogue's columns (:data:`COLUMNS`)."""

    name: str
    kind: str
    kt: float
    jm: float
    bm: float
    torque_cont: float
    torque_peak: float
    current_cont: float
    current_peak: float
    speed_max: float
    kb: float | None = None
    ra: float | None = None
    la: float | None = None
    vt: float | None = None
    iq_max: float | None = None
    kp: float | None = None
    ki: float | None = None
    inertia_ratio_max: float | None = None
    mass: float | None = None
    price: float | None = None

    def drive(self, crank_speed: float | None = None) -> DcMotor | PmServo:
        """The drive this row runs as: a ``dc`` row the DcMotor at its rated
        voltage ``vt``; a ``pm`` row the PmServo whose PI speed loop holds
        the crank at ``crank_speed`` [rad/s] (required for a pm row), with
        the row's ``iq_max``, ``kp``, ``ki`` or, where blank, the defaults:
        iq_max = current_peak (the drive limits the current to the motor's
        peak), kp = iq_max / crank_speed (the limit at a 100 % speed
        error), ki = kp · 4 · crank_speed / 2π (an integral time of a
        quarter of a cycle)."""
        if self.kind == "dc":
            return DcMotor(
                kt=self.kt,
                kb=self.kb,  # type: ignore[arg-type]  # a dc row has them (checked when read)
                ra=self.ra,  # type: ignore[arg-type]
                la=self.la,  # type: ignore[arg-type]
                jm=self.jm,
                bm=self.bm,
                vt=self.vt,  # type: ignore[arg-type]
            )
        if crank_speed is None:
            raise TypeError(
                f"motor {self.name!r} is a pm motor: its speed loop needs crank_speed "
                "(the target cycle rate [rad/s], e.g. '600 rpm')"
            )
        w = float(crank_speed)
        iq_max = self.current_peak if self.iq_max is None else self.iq_max
        kp = iq_max / abs(w) if self.kp is None else self.kp
        ki = kp * 4.0 * abs(w) / (2.0 * math.pi) if self.ki is None else self.ki
        return PmServo(
            kt=self.kt, bm=self.bm, jm=self.jm, speed_ref=w, kp=kp, ki=ki, iq_max=iq_max
        )

    def limits(self, inertia_ratio_max: float | None = None) -> MotorLimits:
        """The row's ratings as MotorLimits; ``inertia_ratio_max`` applies
        where the row gives none."""
        ratio = self.inertia_ratio_max if self.inertia_ratio_max is not None else inertia_ratio_max
        return MotorLimits(
            torque_cont=self.torque_cont,
            torque_peak=self.torque_peak,
            current_cont=self.current_cont,
            current_peak=self.current_peak,
            speed_max=self.speed_max,
            inertia_ratio_max=ratio,
        )

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class MotorCatalogue:
    """The motors to choose from, in the order given. ``source`` says where
    they were read (not compared: two files with the same rows are equal).

    Build with :meth:`from_csv`, :meth:`from_toml`, :meth:`from_rows`, or
    :meth:`example` (the illustrative catalogue shipped with the package).
    ``cat["name"]`` or ``cat[i]`` is a :class:`Motor`; ``len(cat)``,
    iteration, ``cat.names``, ``cat.to_dataframe()``."""

    motors: tuple[Motor, ...]
    source: str = field(default="rows", compare=False)

    def __post_init__(self) -> None:
        if not self.motors:
            raise CatalogueError(f"{self.source}: the catalogue has no motors")

    # -- reading --------------------------------------------------------------

    @classmethod
    def from_rows(
        cls,
        rows: Sequence[Mapping[str, Any]],
        units: Mapping[str, str] | None = None,
        source: str = "rows",
        where: Sequence[tuple[str, int]] | None = None,
    ) -> MotorCatalogue:
        """A catalogue from dicts (column -> value: a number in SI, or in
        ``units[column]`` if given; a string with a unit, "3000 rpm"; a
        pint Quantity; None or "" for blank). ``where``: how each row is
        named in errors and its number (default ("row i", i), 1-based)."""
        units = dict(units or {})
        for col, unit in units.items():
            _check_column(source, col, None, None)
            _check_unit(source, col, unit)
        motors: list[Motor] = []
        seen: dict[str, str] = {}
        for i, row in enumerate(rows):
            label, number = where[i] if where is not None else (f"row {i + 1}", i + 1)
            motor = _read_row(source, label, number, row, units)
            if motor.name in seen:
                raise CatalogueError(
                    f"{source}: {label}, column 'name': {motor.name!r} is also the name of "
                    f"{seen[motor.name]}; names must be unique",
                    number,
                    "name",
                )
            seen[motor.name] = label
            motors.append(motor)
        return cls(tuple(motors), source)

    @classmethod
    def from_csv(cls, path: str | os.PathLike) -> MotorCatalogue:
        """A catalogue from a CSV file: a header row of column names, each
        optionally with its unit in brackets (``kt [N m/A]``, ``speed_max
        [rpm]``: the unit of the column's bare numbers), then a row per
        motor; blank cells are not given; lines starting with ``#`` are
        comments. Errors name the file's line."""
        source = os.fspath(path)
        text = _read_text(source)
        kept = [
            (n, line)
            for n, line in enumerate(text.splitlines(keepends=True), 1)
            if line.strip() and not line.lstrip().startswith("#")
        ]
        if not kept:
            raise CatalogueError(f"{source}: no header row (and no motors)")
        reader = csv.reader(io.StringIO("".join(line for _, line in kept)))
        try:
            header = next(reader)
            records = []
            for cells in reader:
                records.append((kept[reader.line_num - 1][0], cells))
        except csv.Error as exc:
            raise CatalogueError(f"{source}: not valid CSV: {exc}") from None
        names, units = [], {}
        for cell in header:
            name, unit = _header(source, cell)
            if name in names:
                raise CatalogueError(f"{source}: column {name!r} appears twice in the header")
            names.append(name)
            if unit:
                units[name] = unit
        rows, where = [], []
        for line, cells in records:
            if len(cells) != len(names):
                raise CatalogueError(
                    f"{source}: line {line} has {len(cells)} cells for {len(names)} columns",
                    line,
                )
            rows.append(dict(zip(names, cells, strict=True)))
            where.append((f"line {line}", line))
        return cls.from_rows(rows, units, source, where)

    @classmethod
    def from_toml(cls, path: str | os.PathLike) -> MotorCatalogue:
        """A catalogue from a TOML file: a ``[[motor]]`` table per motor
        (keys: the columns), and optionally a ``[units]`` table giving the
        unit of a column's bare numbers (``speed_max = "rpm"``); a value may
        also be a string with its unit (``speed_max = "3000 rpm"``)."""
        from .._config import read_config

        source = os.fspath(path)
        cfg = read_config(source)
        for key, value in cfg.doc.items():
            if key not in ("motor", "units"):
                raise CatalogueError(
                    f"{source}: {key!r} is not a table of a catalogue "
                    "(only [[motor]] tables and one [units] table)"
                )
        motors = cfg.doc.get("motor", [])
        if not isinstance(motors, list) or not all(isinstance(m, dict) for m in motors):
            raise CatalogueError(f"{source}: motors are [[motor]] tables (an array of tables)")
        units = cfg.doc.get("units", {})
        if not isinstance(units, dict) or not all(isinstance(u, str) for u in units.values()):
            raise CatalogueError(f'{source}: [units] maps a column to its unit, e.g. kt = "N m/A"')
        text = _read_text(source)
        header = re.compile(r"^\s*\[\[\s*motor\s*\]\]")
        lines = [n for n, line in enumerate(text.splitlines(), 1) if header.match(line)]
        where = [
            (f"[[motor]] {i + 1}" + (f" (line {lines[i]})" if i < len(lines) else ""), i + 1)
            for i in range(len(motors))
        ]
        return cls.from_rows(motors, units, source, where)

    @classmethod
    def example(cls) -> MotorCatalogue:
        """The example catalogue shipped with the package (CSV): ILLUSTRATIVE
        values around the paper's DC motor, not any vendor's data."""
        return cls.from_csv(example_path())

    # -- access ---------------------------------------------------------------

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.motors)

    def __len__(self) -> int:
        return len(self.motors)

    def __iter__(self) -> Iterator[Motor]:
        return iter(self.motors)

    def __getitem__(self, key: int | str) -> Motor:
        if isinstance(key, str):
            check_name("motor", key, self.names, self.source)
            return self.motors[self.names.index(key)]
        return self.motors[key]

    def to_dataframe(self) -> Any:
        """The catalogue as a pandas DataFrame, a row per motor (SI)."""
        import pandas as pd

        return pd.DataFrame([m.to_dict() for m in self.motors])

    def __repr__(self) -> str:
        kinds = {k: sum(m.kind == k for m in self.motors) for k in KINDS}
        text = ", ".join(f"{n} {k}" for k, n in kinds.items() if n)
        return f"MotorCatalogue({len(self)} motors: {text}; from {self.source})"


def example_path() -> str:
    """The path of the example catalogue shipped with the package
    (``islider_rs/data/motors_example.csv``; the same rows as TOML:
    ``motors_example.toml``)."""
    from importlib.resources import files

    return os.fspath(files("islider_rs").joinpath("data", "motors_example.csv"))


# -- reading one row -------------------------------------------------------------

_HEADER = re.compile(r"^\s*(?P<name>[A-Za-z_][A-Za-z0-9_]*)\s*(?:\[(?P<unit>[^\]]*)\])?\s*$")


def _read_text(path: str) -> str:
    try:
        with open(path, encoding="utf-8-sig") as f:
            return f.read()
    except FileNotFoundError:
        raise CatalogueError(f"{path}: no such file") from None
    except UnicodeDecodeError:
        raise CatalogueError(f"{path}: not a UTF-8 text file") from None
    except OSError as exc:
        raise CatalogueError(f"{path}: cannot read it: {exc.strerror or exc}") from None


def _header(source: str, cell: str) -> tuple[str, str]:
    m = _HEADER.match(cell)
    if m is None:
        raise CatalogueError(
            f"{source}: header cell {cell!r} must be a column name, optionally with its unit "
            "in brackets, e.g. 'kt [N m/A]'"
        )
    name, unit = m.group("name"), (m.group("unit") or "").strip()
    _check_column(source, name, None, None)
    if unit:
        _check_unit(source, name, unit)
    return name, unit


def _check_column(source: str, name: str, label: str | None, row: int | None) -> None:
    try:
        check_name("catalogue column", name, COLUMNS, "")
    except ValueError as exc:
        at = f"{label}, " if label else ""
        raise CatalogueError(f"{source}: {at}{exc}", row, name) from None


def _check_unit(source: str, column: str, unit: str) -> None:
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


def _read_row(
    source: str, label: str, row: int, values: Mapping[str, Any], units: Mapping[str, str]
) -> Motor:
    if not isinstance(values, Mapping):
        raise CatalogueError(f"{source}: {label} must be a table of columns", row)
    given = {k: v for k, v in values.items() if not _blank(v)}
    for col in values:
        _check_column(source, col, label, row)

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
    needed = (*(_DC if kind == "dc" else _PM), *_RATINGS)
    for col in needed:
        if col not in given:
            raise fail(col, f"missing: a {kind} motor needs {', '.join(needed)}")
    if kind == "dc":
        for col in _PM_LOOP:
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
    motor = Motor(name=name, kind=kind, **numbers)  # type: ignore[arg-type]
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
