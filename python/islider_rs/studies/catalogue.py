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
import io
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .._vocab import check_name
from .catalogue_rows import check_column, check_unit, header_cell, read_row, read_text
from .motors import KINDS, CatalogueError, Motor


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
            check_column(source, col, None, None)
            check_unit(source, col, unit)
        motors: list[Motor] = []
        seen: dict[str, str] = {}
        for i, row in enumerate(rows):
            label, number = where[i] if where is not None else (f"row {i + 1}", i + 1)
            motor = read_row(source, label, number, row, units)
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
        text = read_text(source)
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
            name, unit = header_cell(source, cell)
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
        for key in cfg.doc:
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
        text = read_text(source)
        lines = [
            n
            for n, line in enumerate(text.splitlines(), 1)
            if "".join(line.split()).startswith("[[motor]]")
        ]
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

    return str(files("islider_rs") / "data" / "motors_example.csv")
