"""The explorer's units: the unit a designer reads and types each quantity
in (lengths in mm, times in ms, the rest in the SI unit of the vocabulary
tables), the conversion to and from SI, and the parsing of a typed value
("150", "150 mm", "0.15 m", "15 cm") by the package's one parser.

The SI unit of every name comes from the core's tables (``isl.PARAMS``,
``isl.METRICS``, ...); this module only says which of them are shown
scaled and reads what was typed.
"""

from __future__ import annotations

import functools
import math
from typing import TypeVar

import numpy as np

from ..units import parse as _parse  # the package's one parser of typed values
from ..units import registry as _registry  # the package's one UnitRegistry

#: SI units shown in a designer's unit (everything else is shown in SI):
#: mm, ms and rpm, as the charts and the command line show them.
SHOWN = {"m": "mm", "s": "ms", "rad/s": "rpm"}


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
    with a unit is converted ("0.15 m", "15 cm"). Read by the package's one
    strict parser (:func:`islider_rs.units.parse`): anything else raises
    ValueError naming ``name``, what was typed and the unit expected.
    """
    return _parse(str(text), si_unit, name, bare=shown_unit(si_unit, shown))


def show(value: float, si_unit: str, digits: int = 4) -> str:
    """'150 mm' for 0.15 m: the value in its shown unit, ``digits`` significant."""
    if value is None or not math.isfinite(value):
        return "—"
    shown = shown_unit(si_unit)
    u = unit_text(shown)
    text = f"{to_shown(value, si_unit):.{digits}g}"
    return text if u == "-" else f"{text} {u}"
