"""Display units of the charts and of the command line's tables: the data
stay SI; what is shown is converted, lengths in mm, times in ms, angles in
degrees, speeds in rpm by default (``"design"``), or left SI (``"si"``), or
any mapping {SI unit: shown unit}. The conversion factors are pint's.

    units = resolve("design")           # {"m": "mm", "s": "ms", "rad": "deg", "rad/s": "rpm"}
    factor, text = shown("m", units)    # (1000.0, "mm")
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache

from ..units import registry

#: What a designer reads: mm, ms, degrees, rpm.
DESIGN: dict[str, str] = {"m": "mm", "s": "ms", "rad": "deg", "rad/s": "rpm"}
#: The data's own units.
SI: dict[str, str] = {}
_PRESETS = {"design": DESIGN, "si": SI}
# how a unit is printed on a chart
_TEXT = {
    "1": "-",
    "m/s^2": "m/s²",
    "m/s^3": "m/s³",
    "rad/s^2": "rad/s²",
    "N m": "N·m",
    "N s": "N·s",
    "kg m^2": "kg·m²",
    "deg": "°",
}
_setting: dict[str, str] = dict(DESIGN)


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
    for si, show in out.items():
        factor(si, show)  # a unit of the same dimension, or ValueError
    return out


def set_display_units(units: str | Mapping[str, str]) -> dict[str, str]:
    """Set the display units every chart uses unless given ``units=``;
    returns the previous setting (pass it back to restore)."""
    global _setting
    previous, _setting = _setting, resolve(units)
    return previous


@lru_cache(maxsize=64)
def factor(si: str, show: str) -> float:
    """shown value = SI value × factor (pint's conversion); ValueError if
    ``show`` is not a unit of the dimension of ``si``."""
    import pint

    ureg = registry()
    try:
        return float(ureg.Quantity(1.0, "dimensionless" if si == "1" else si).to(show).magnitude)
    except (pint.DimensionalityError, pint.UndefinedUnitError) as exc:
        raise ValueError(f"display unit {show!r} for {si!r}: {exc}") from None


def text(unit: str) -> str:
    """How a unit is written on a chart ('m/s^2' -> 'm/s²', '1' -> '-')."""
    return _TEXT.get(unit, unit)


def shown(si: str, units: str | Mapping[str, str] | None = None) -> tuple[float, str]:
    """(factor, printed unit) for a value of SI unit ``si``."""
    table = resolve(units)
    if si not in table:
        return 1.0, text(si)
    return factor(si, table[si]), text(table[si])
