"""The explorer's units: the unit a designer reads and types each quantity
in (lengths in mm, times in ms, the rest in the SI unit of the vocabulary
tables), the conversion to and from SI, and the parsing of a typed value
("150", "150 mm", "0.15 m", "15 cm") with pint.

The SI unit of every name comes from the core's tables (``isl.PARAMS``,
``isl.METRICS``, ...); this module only says which of them are shown
scaled and reads what was typed.
"""

from __future__ import annotations

import functools
import math
import re
from typing import TypeVar

import numpy as np
import pint

from ..units import registry as _registry  # the package's one UnitRegistry

# a power of a number ("10**9", "2^64"): refused, pint would compute it exactly
_NUMBER_POWER = re.compile(r"[\d.)]\s*(\*\*|\^)")

#: SI units shown in a designer's unit (everything else is shown in SI).
SHOWN = {"m": "mm", "s": "ms"}


def _pint_unit(unit: str) -> str:
    """A unit of the tables as pint reads it ('1' is dimensionless)."""
    return "dimensionless" if unit in ("1", "", "-") else unit


def shown_unit(si_unit: str, shown: str | None = None) -> str:
    """The unit a quantity of SI unit ``si_unit`` is shown and typed in
    (``shown`` if given: a time limit is in s, not ms)."""
    return shown or SHOWN.get(si_unit, si_unit)


def unit_text(unit: str) -> str:
    """A unit for the page: '-' for none, 'N·m' for 'N m', 'm/s²'."""
    if unit in ("1", ""):
        return "-"
    return unit.replace("^2", "²").replace("^3", "³").replace(" ", "·")


@functools.cache
def factor(si_unit: str, shown: str | None = None) -> float:
    """The shown value per SI value (1000 for m -> mm)."""
    shown = shown_unit(si_unit, shown)
    if shown == si_unit:
        return 1.0
    ureg = _registry()
    return float(ureg.Quantity(1.0, _pint_unit(si_unit)).to(_pint_unit(shown)).magnitude)


#: A value or an array of them.
_V = TypeVar("_V", float, np.ndarray)


def to_shown(value: _V, si_unit: str, shown: str | None = None) -> _V:
    """An SI value (or array) in the unit it is shown in."""
    return value * factor(si_unit, shown)


def to_si(value: float, si_unit: str, shown: str | None = None) -> float:
    """A value in the shown unit back in SI."""
    return value / factor(si_unit, shown)


def parse(text: str, name: str, si_unit: str, shown: str | None = None) -> float:
    """The SI value of a typed value of ``name`` (SI unit ``si_unit``).

    A bare number is in the shown unit ("150" for d is 150 mm); a number
    with a unit is converted by pint ("0.15 m", "15 cm"). Anything else
    raises ValueError naming ``name``, what was typed and the unit expected.
    """
    shown = shown_unit(si_unit, shown)
    raw = str(text).strip()
    example = f"e.g. 150 or 150 {unit_text(shown)}" if shown != "1" else "e.g. 0.2"
    if not raw:
        raise ValueError(f"{name}: no value given [{unit_text(shown)}] ({example})")
    try:
        number = float(raw)
    except ValueError:
        number = None
    if number is not None:
        value = to_si(number, si_unit, shown)
    elif len(raw) > 60 or _NUMBER_POWER.search(raw):  # no 10**10**10 for pint to work out
        raise ValueError(
            f"{name}={raw!r} is not a number or a quantity in {unit_text(shown)} ({example})"
        )
    else:
        ureg = _registry()
        try:
            q = ureg.Quantity(raw)
        except Exception:  # pint's parser raises many kinds (even AssertionError) on nonsense
            raise ValueError(
                f"{name}={raw!r} is not a number or a quantity in {unit_text(shown)} ({example})"
            ) from None
        if not isinstance(q, pint.Quantity):  # a bare number pint read, e.g. "1e3"
            value = to_si(float(q), si_unit, shown)
        else:
            try:
                value = float(q.to(_pint_unit(si_unit)).magnitude)
            except pint.errors.DimensionalityError:
                raise ValueError(
                    f"{name}={raw!r} has the wrong unit: {name} is in {unit_text(shown)}"
                ) from None
    if not math.isfinite(value):
        raise ValueError(f"{name}={raw!r} must be a finite number [{unit_text(shown)}]")
    return value


def show(value: float, si_unit: str, digits: int = 4) -> str:
    """'150 mm' for 0.15 m: the value in its shown unit, ``digits`` significant."""
    if value is None or not math.isfinite(value):
        return "—"
    shown = shown_unit(si_unit)
    u = unit_text(shown)
    text = f"{to_shown(value, si_unit):.{digits}g}"
    return text if u == "-" else f"{text} {u}"
