"""The display vocabulary: for every quantity of the core's tables (params,
metrics, channels, run options, motor limits) the unit a designer reads it
in, how that unit is written, its long name, and the unit a bare typed
number is taken in. The data stay SI everywhere; only what is shown and
typed is converted, by pint (:mod:`islider_rs.units` reads typed text).
The charts, the command line's tables, the reports and the explorer all
read this one module.

    units = resolve("design")           # {"m": "mm", "s": "ms", "rad": "deg", "rad/s": "rpm"}
    factor("m", "mm"), shown("m")       # 1000.0, (1000.0, "mm")
    describe("d")                       # Shown(name='d', si='m', unit='mm', text='mm', ...)
    show(0.15, "m")                     # '150 mm'
    parse_typed("150", "d", "m")        # 0.15 (a bare number in mm)
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from typing import TypeVar

import numpy as np

from ._vocab import CHANNELS, METRICS, MOTOR_LIMITS, PARAMS, RUN_OPTIONS
from .units import parse, registry

__all__ = [
    "DESIGN",
    "SI",
    "TYPED",
    "Shown",
    "denoise",
    "describe",
    "factor",
    "parse_typed",
    "resolve",
    "set_display_units",
    "show",
    "shown",
    "shown_unit",
    "to_shown",
    "from_shown",
    "input_text",
    "unit_text",
]

#: What a designer reads: mm, ms, degrees, rpm (the charts' and the CLI's default).
DESIGN: dict[str, str] = {"m": "mm", "s": "ms", "rad": "deg", "rad/s": "rpm"}
#: The data's own units.
SI: dict[str, str] = {}
#: The units a bare number is typed in and values are shown in where a
#: designer types them (the explorer's boxes): DESIGN's, angles left in rad
#: (the run options theta0 and the crank angle channels are radians there).
TYPED: dict[str, str] = {k: v for k, v in DESIGN.items() if k != "rad"}
_PRESETS = {"design": DESIGN, "si": SI}
# how a unit is written for a reader
_TEXT = {
    "1": "-",
    "": "-",
    "-": "-",
    "m/s^2": "m/s²",
    "m/s^3": "m/s³",
    "rad/s^2": "rad/s²",
    "N m": "N·m",
    "N s": "N·s",
    "kg m^2": "kg·m²",
    "deg": "°",
}
_setting: dict[str, str] = dict(DESIGN)


def _pint_unit(unit: str) -> str:
    """A unit of the tables as pint reads it ('1' is dimensionless)."""
    return "dimensionless" if unit in ("1", "", "-") else unit


def unit_text(unit: str) -> str:
    """How a unit of the tables is written for a reader: '1' -> '-',
    'm/s^2' -> 'm/s²', 'N m' -> 'N·m', 'deg' -> '°'."""
    if unit in _TEXT:
        return _TEXT[unit]
    return unit.replace("^2", "²").replace("^3", "³").replace(" ", "·")


def input_text(unit: str) -> str:
    """A unit as a designer types it (the help of the CLI, TOML examples):
    the table's spelling, pint's ('m/s^2', 'N m'), '-' for none."""
    return "-" if unit in ("1", "", "-") else unit


def resolve(units: str | Mapping[str, str] | None = None) -> dict[str, str]:
    """The display units {SI unit: shown unit}: ``None`` the current setting
    (:func:`set_display_units`), ``"design"`` (mm, ms, deg, rpm), ``"si"``,
    or a mapping (each shown unit checked by pint against its SI unit)."""
    if units is None:
        return dict(_setting)
    if isinstance(units, str):
        if units not in _PRESETS:
            raise ValueError(f"units={units!r} must be 'design', 'si' or a mapping like {DESIGN}")
        return dict(_PRESETS[units])
    if not isinstance(units, Mapping):
        raise TypeError(f"units must be 'design', 'si' or a mapping, not {type(units).__name__}")
    out = {str(k): str(v) for k, v in units.items()}
    for si, show_as in out.items():
        factor(si, show_as)  # a unit of the same dimension, or ValueError
    return out


def set_display_units(units: str | Mapping[str, str]) -> dict[str, str]:
    """Set the display units every chart uses unless given ``units=``;
    returns the previous setting (pass it back to restore)."""
    global _setting
    previous, _setting = _setting, resolve(units)
    return previous


def shown_unit(si: str, show_as: str | None = None) -> str:
    """The unit a value of SI unit ``si`` is typed and shown in where a
    designer types it (:data:`TYPED`; ``show_as`` if given: a time limit
    is in s, not ms)."""
    return show_as or TYPED.get(si, si)


@lru_cache(maxsize=128)
def factor(si: str, show_as: str | None = None) -> float:
    """shown value = SI value × factor (pint's conversion); ``show_as``
    None: :func:`shown_unit`'s. ValueError if ``show_as`` is not a unit of
    the dimension of ``si``."""
    import pint

    show_as = shown_unit(si, show_as)
    if show_as == si:
        return 1.0
    try:
        q = registry().Quantity(1.0, _pint_unit(si))
        return float(q.to(_pint_unit(show_as)).magnitude)
    except (pint.DimensionalityError, pint.UndefinedUnitError) as exc:
        raise ValueError(f"display unit {show_as!r} for {si!r}: {exc}") from None


def shown(si: str, units: str | Mapping[str, str] | None = None) -> tuple[float, str]:
    """(factor, written unit) for a value of SI unit ``si`` in the display
    ``units`` (:func:`resolve`)."""
    table = resolve(units)
    if si not in table:
        return 1.0, unit_text(si)
    return factor(si, table[si]), unit_text(table[si])


#: A value or an array of them.
_V = TypeVar("_V", float, np.ndarray)


def to_shown(value: _V, si: str, show_as: str | None = None) -> _V:
    """An SI value (or array) in the unit it is shown in (:func:`shown_unit`)."""
    return value * factor(si, show_as)


def from_shown(value: float, si: str, show_as: str | None = None) -> float:
    """A value in the shown unit back in SI."""
    return value / factor(si, show_as)


def parse_typed(text: str, name: str, si: str, show_as: str | None = None) -> float:
    """The SI value of a value of ``name`` (SI unit ``si``) a designer typed:
    a bare number in the shown unit ("150" for d is 150 mm), a number with a
    unit converted ("0.15 m", "15 cm"), by the package's one strict parser
    (:func:`islider_rs.units.parse`; ValueError naming ``name`` otherwise)."""
    return parse(str(text), si, name, bare=shown_unit(si, show_as))


#: Below this, a value in a shown unit (mm, deg, ...) is float noise: shown as 0.
NOISE = 1e-9


def denoise(value: float) -> float:
    """``value``, or 0.0 if it is float noise (|value| < :data:`NOISE` in the
    unit it is shown in: φ = 2.3e-15° at a dead centre is 0°)."""
    return 0.0 if abs(value) < NOISE else value


def show(value: float | None, si: str, digits: int = 4) -> str:
    """'150 mm' for 0.15 m: the value in its shown unit, ``digits``
    significant ('—' for None or NaN; below 1e-9 of the shown unit, float
    noise such as φ = 2.3e-15°, '0')."""
    if value is None or not math.isfinite(value):
        return "—"
    u = unit_text(shown_unit(si))
    v = denoise(to_shown(value, si))
    text = f"{v:.{digits}g}"
    return text if u == "-" else f"{text} {u}"


@dataclass(frozen=True)
class Shown:
    """How one quantity of the core's tables is shown and typed."""

    name: str
    #: what it is, from the core's table ("right stop")
    long_name: str
    #: its SI unit (the table's)
    si: str
    #: the unit it is shown and typed in by default (:data:`TYPED`)
    unit: str
    #: that unit as written ("N·m", "-")
    text: str


def describe(name: str) -> Shown:
    """The display entry of a param, metric, channel, run option or motor
    limit (KeyError for another name)."""
    for table in (PARAMS, METRICS, CHANNELS, RUN_OPTIONS, MOTOR_LIMITS):
        if name in table:
            entry = table[name]
            si = entry.unit
            long_name = next(
                (
                    getattr(entry, a)
                    for a in ("long_name", "text", "definition")
                    if hasattr(entry, a)
                ),
                name,
            )
            unit = shown_unit(si)
            return Shown(name, str(long_name), si, unit, unit_text(unit))
    raise KeyError(name)
