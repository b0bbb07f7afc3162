"""Quantities with units at the edge of the package: ``"65 mm"``,
``"600 rpm"``, ``"25 ms"`` in a TOML config or on the command line, and
``pint.Quantity`` values in the Python API, converted to the SI unit of the
key they are given for (the unit comes from the vocabulary tables of the
core). Parsing and conversion are pint's; this module adds the messages:
a wrong dimension, an unknown unit and a magnitude that cannot be right for
this mechanism each give one line naming the key, the last with the unit
that was probably meant.

Inside the package everything stays SI: nothing here is used past the edge.
"""

from __future__ import annotations

import math
import numbers
from functools import lru_cache
from typing import Any

__all__ = [
    "UnitError",
    "is_quantity",
    "quantities_to_si",
    "plausible_range",
    "registry",
    "to_si",
]

# How the core's unit strings are spelt for pint (the rest pint reads as they are).
_PINT_SPELLING = {"1": "dimensionless", "-": "dimensionless"}

# Magnitudes that can be right for this mechanism, by the key's SI unit and
# what the key is, with the units a designer may have meant instead (tried in
# order). A value outside gets an error that suggests the first unit that
# brings it inside. Keys without an entry are only converted.
_LENGTH = ((1e-4, 5.0), ("mm", "cm", "m", "in"))
_MASS = ((0.0, 1e4), ("g", "kg"))
_DWELL = ((1e-4, 10.0), ("ms", "s"))
_SPEED = ((0.0, 2000.0), ("rpm", "rad/s", "deg/s"))
_PLAUSIBLE = {
    "length": _LENGTH,
    "mass": _MASS,
    "dwell": _DWELL,
    "speed": _SPEED,
}


class UnitError(ValueError):
    """A value with a unit that is not one of its key's (wrong dimension,
    unknown unit, a magnitude that cannot be right): one line naming the key.
    ``kind``: "unknown" (unit or text pint does not know), "dimension" or
    "implausible"."""

    def __init__(self, message: str, kind: str = "unknown") -> None:
        super().__init__(message)
        self.kind = kind


@lru_cache(maxsize=1)
def registry():
    """The package's one :class:`pint.UnitRegistry` (loaded on first use;
    pint's own cache makes later processes start faster)."""
    import pint

    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except OSError:  # no writable cache directory
        return pint.UnitRegistry()


def is_quantity(value: Any) -> bool:
    """Whether ``value`` is a pint Quantity (without importing pint)."""
    return type(value).__module__.startswith("pint") and hasattr(value, "magnitude")


def _pint_unit(unit: str) -> str:
    return _PINT_SPELLING.get(unit, unit)


def _kind(name: str, unit: str) -> str | None:
    """What a key is, for its plausible range: a length, a mass, a dwell
    time, a crank speed (None: no range)."""
    if unit == "m":
        return "length"
    if unit == "kg":
        return "mass"
    if unit == "s" and name.startswith("dwell_"):
        return "dwell"
    if unit == "rad/s" and name in ("omega", "speed_ref"):
        return "speed"
    return None


def plausible_range(name: str, unit: str) -> tuple[float, float] | None:
    """(lowest, highest) SI magnitude of key ``name`` (SI ``unit``) that can
    be right for this mechanism; None if the key has no such range."""
    kind = _kind(name, unit)
    return None if kind is None else _PLAUSIBLE[kind][0]


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def _check_plausible(name: str, unit: str, si: float, magnitude: float, given: str) -> None:
    kind = _kind(name, unit)
    if kind is None or not math.isfinite(si):
        return
    (lo, hi), candidates = _PLAUSIBLE[kind]
    if lo <= abs(si) <= hi or si == 0.0:
        return
    ureg = registry()
    target = _pint_unit(unit)
    hint = ""
    for cand in candidates:
        if cand == given:
            continue
        v = float(ureg.Quantity(magnitude, cand).to(target).magnitude)
        if lo <= abs(v) <= hi:
            hint = f'; did you mean "{_fmt(magnitude)} {cand}"?'
            break
    shown = f"{_fmt(magnitude)} {given}" if given else f"{_fmt(magnitude)} (a bare number: {unit})"
    raise UnitError(
        f"{name} = {shown} is {_fmt(si)} {unit}: not a plausible {kind} for this mechanism "
        f"(expected {_fmt(lo)} to {_fmt(hi)} {unit}){hint}",
        "implausible",
    )


def to_si(value: Any, unit: str, name: str, plausible: bool = True) -> Any:
    """``value`` in the SI ``unit`` of key ``name``, as a float.

    value: a number (already SI: returned as it is), a string with a unit
    (``"65 mm"``, ``"600 rpm"``, ``"5 %"``; a string without one is SI) or a
    ``pint.Quantity``. Anything else is returned unchanged, for the caller's
    type check. UnitError (a ValueError), naming ``name``, for an unknown
    unit, a unit of another dimension, or (``plausible``) a magnitude that
    cannot be right for this mechanism (``plausible_range``), with the unit
    that was probably meant.
    """
    if isinstance(value, bool):
        return value
    if isinstance(value, numbers.Real):
        if plausible:
            _check_plausible(name, unit, float(value), float(value), "")
        return value
    if not isinstance(value, str) and not is_quantity(value):
        return value
    import pint

    ureg = registry()
    target = _pint_unit(unit)
    try:
        q = ureg.Quantity(value.strip()) if isinstance(value, str) else value
    except pint.UndefinedUnitError as exc:
        bad = getattr(exc, "unit_names", None) or exc.args
        bad_text = ", ".join(repr(b) for b in (bad if isinstance(bad, (list, tuple)) else [bad]))
        raise UnitError(
            f"{name} = {value!r}: unknown unit {bad_text} (give a real number [{unit}] "
            f"or a quantity such as {_example(unit)!r})"
        ) from None
    except (pint.PintError, SyntaxError, TypeError, ValueError, AttributeError):
        raise UnitError(
            f"{name} = {value!r} is neither a real number [{unit}] nor a quantity such as "
            f"{_example(unit)!r}"
        ) from None
    if isinstance(value, str) and not hasattr(q, "units"):  # a bare number in a string
        q = ureg.Quantity(float(q), target)
    if not isinstance(q.magnitude, numbers.Real):
        raise UnitError(f"{name} = {value!r}: must be one number with a unit")
    try:
        si = float(q.to(target).magnitude)
    except pint.DimensionalityError:
        raise UnitError(
            f"{name} = {value!r}: {q.units:~} is not a unit of {unit} "
            f"({_dimension(q)} given, {_dimension(ureg.Quantity(1.0, target))} needed)",
            "dimension",
        ) from None
    if plausible:
        given = f"{q.units:~}" if str(q.units) != "dimensionless" else ""
        _check_plausible(name, unit, si, float(q.magnitude), given)
    return si


def _example(unit: str) -> str:
    return {"m": "65 mm", "s": "25 ms", "rad/s": "600 rpm", "kg": "300 g"}.get(unit, f"1 {unit}")


def quantities_to_si(values: dict[str, Any], units: dict[str, str]) -> dict[str, Any]:
    """``values`` with each pint Quantity converted to the SI unit of its
    key (``units``: key -> SI unit); everything else untouched (the Python
    API stays SI)."""
    return {
        k: to_si(v, units[k], k) if k in units and is_quantity(v) else v for k, v in values.items()
    }


def _dimension(q) -> str:
    d = str(q.dimensionality)
    return "no dimension" if d == "dimensionless" else d
