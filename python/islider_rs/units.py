"""Quantities with units at the edge of the package: ``"65 mm"``,
``"600 rpm"``, ``"25 ms"`` in a TOML config, on the command line or in the
explorer, and ``pint.Quantity`` values in the Python API, converted to the
SI unit of the key they are given for (the unit comes from the vocabulary
tables of the core).

A typed value is read by one strict parser (:func:`parse`): a number (a
decimal literal, optional sign and exponent), optional blanks, an optional
unit, nothing else, at most 64 characters. The number is never evaluated
(no ``**``, ``/`` or parentheses in it); the unit is pint's, read as a unit
alone (letters, ``*``, ``/``, ``·`` and integer powers such as ``m^2`` or
``s**-1``, no tower of powers, at most 32 characters), then converted by
pint. Every refusal is one line naming the key: a wrong dimension, an
unknown unit and a magnitude that cannot be right for this mechanism (with
the unit that was probably meant) a :class:`UnitError`, a value too large
for a float or not finite a :class:`DesignError` of the core's rule
(``out_of_range``, ``not_finite``), a decimal comma a UnitError showing the
dot form.

Inside the package everything stays SI: nothing here is used past the edge.
"""

from __future__ import annotations

import math
import numbers
import re
from functools import lru_cache
from typing import Any

import numpy as np

from ._errors import design_error, rule_code, shown
from ._vocab import PLAUSIBLE, RULES

__all__ = [
    "PlausibilityWarning",
    "UnitError",
    "is_quantity",
    "parse",
    "quantities_to_si",
    "plausible_range",
    "registry",
    "to_si",
    "warn_implausible",
]

# How the core's unit strings are spelt for pint (the rest pint reads as they are).
_PINT_SPELLING = {"1": "dimensionless", "-": "dimensionless"}

# Magnitudes that can be right for this mechanism, by kind: the core's table
# (isl._vocab.PLAUSIBLE). A value outside gets a message that suggests the
# first unit that brings it inside; keys of no kind are only converted.
_PLAUSIBLE = PLAUSIBLE


class UnitError(ValueError):
    """A value with a unit that is not one of its key's (wrong dimension,
    unknown unit, a magnitude that cannot be right): one line naming the key.
    ``kind``: "unknown" (text that is not a number with a known unit),
    "dimension" or "implausible"."""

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


def _of_kind(name: str, names: tuple[str, ...]) -> bool:
    return any(
        n == "*" or n == name or (n.endswith("*") and name.startswith(n[:-1])) for n in names
    )


def _kind(name: str, unit: str) -> str | None:
    """What a key is, for its plausible range (the core's table): a length,
    a mass, a dwell time, a crank speed, ... (None: no range)."""
    for kind, (si, names, _, _) in _PLAUSIBLE.items():
        if si == unit and _of_kind(name, names):
            return kind
    return None


def plausible_range(name: str, unit: str) -> tuple[float, float] | None:
    """(lowest, highest) SI magnitude of key ``name`` (SI ``unit``) that can
    be right for this mechanism; None if the key has no such range."""
    kind = _kind(name, unit)
    return None if kind is None else _PLAUSIBLE[kind][2]


def _fmt(v: float) -> str:
    return f"{v:.6g}"


class PlausibilityWarning(UserWarning):
    """A bare number far outside what this mechanism's conventions suggest
    (a length of 65 m, a crank speed of 600 rad/s, a dwell of 30 s): the
    message names the unit that was probably meant. The value is used as
    given (SI); give it with a unit ("65 mm", ``Q_(65, "mm")``) or in SI to
    say what is meant."""


def _implausible(name: str, unit: str, si: float, magnitude: float, given: str) -> str | None:
    """Why ``si`` (``magnitude`` as given, in ``given``; "" for a bare number)
    cannot be right for key ``name``, with the unit probably meant; None if
    it can."""
    kind = _kind(name, unit)
    if kind is None or not math.isfinite(si):
        return None
    _, _, (lo, hi), candidates = _PLAUSIBLE[kind]
    if lo <= abs(si) <= hi or si == 0.0:
        return None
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
    text = f"{_fmt(magnitude)} {given}" if given else f"{_fmt(magnitude)} (a bare number: {unit})"
    return (
        f"{name}={text} is {_fmt(si)} {unit}: not a plausible {kind} for this mechanism "
        f"(expected {_fmt(lo)} to {_fmt(hi)} {unit}){hint}"
    )


def _check_plausible(name: str, unit: str, si: float, magnitude: float, given: str) -> None:
    why = _implausible(name, unit, si, magnitude, given)
    if why is not None:
        raise UnitError(why, "implausible")


def warn_implausible(values: dict[str, Any], units: dict[str, str], stacklevel: int = 3) -> None:
    """A :class:`PlausibilityWarning` for each bare number of ``values``
    (key -> value; ``units``: key -> SI unit) that cannot be right for this
    mechanism, naming the unit probably meant (``Params(l1=65)``: "did you
    mean 65 mm?"). Values with a unit were checked when converted; the
    value is used as given."""
    import warnings

    for name, v in values.items():
        if name not in units or isinstance(v, (bool, np.bool_)):
            continue
        if not isinstance(v, numbers.Real):
            continue
        try:
            x = float(v)
        except OverflowError:  # too large for a float: the caller's check says so
            continue
        why = _implausible(name, units[name], x, x, "")
        if why is not None:
            warnings.warn(
                f"{why} (used as given: {_fmt(x)} {units[name]})",
                PlausibilityWarning,
                stacklevel=stacklevel,
            )


#: Longest typed value, and longest unit in it, in characters.
MAX_TEXT = 64
MAX_UNIT = 32

# a number as typed: a decimal literal (no arithmetic), or nan/inf (refused
# by name); then blanks and whatever unit follows
_TYPED = re.compile(
    r"\s*(?P<number>[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
    r"|[+-]?(?:nan|inf(?:inity)?)(?![^\W\d]))\s*(?P<unit>.*?)\s*",
    re.IGNORECASE | re.DOTALL,
)
# a decimal comma: "1,5 mm"
_COMMA = re.compile(r"\s*[+-]?\d*,\d+")
# the characters of a unit: letters, blanks, products, quotients, powers
_UNIT_CHARS = re.compile(r"[^\W\d_]|[\s*/^·%°²³⁻¹()_\d+-]")
# an integer power of a unit, "^2", "**-1", "²", not raised again ("**9**9", "²²")
_POWER = re.compile(r"(?:(\*\*|\^)[+-]?\d{1,2}|⁻?[¹²³])(?![\d.¹²³⁻]|\s*(\*\*|\^))")


_UNIT_RULE = "names with integer powers, such as 'kg m^2'; no arithmetic"


def _unit_ok(unit: str) -> bool:
    """Whether ``unit`` is a unit alone: its characters, and digits, signs
    and powers only as integer powers of a unit."""
    if len(unit) > MAX_UNIT or not all(_UNIT_CHARS.fullmatch(c) for c in unit):
        return False
    rest = _POWER.sub("", unit)
    return not any(c.isdigit() or c in "+-^⁻" for c in rest) and "**" not in rest


def parse(text: str, unit: str, name: str, bare: str | None = None) -> float:
    """The SI value (SI ``unit``) of ``text`` typed for key ``name``: a
    number, optional blanks, an optional unit, nothing else (see the
    module). A bare number is in ``bare`` (default the SI unit). Raises
    UnitError (a ValueError) for text that is not one number with a unit
    of ``unit``'s dimension, DesignError (a ValueError) for a value too
    large for a float or not finite: one line naming ``name``.
    """
    import pint

    raw = str(text)
    quoted = shown(raw)  # the text as the messages show it, cut to a few dozen characters
    given = bare or unit
    example = _example(unit)
    if not raw.strip():
        raise UnitError(f"{name}: no value given [{given}] (e.g. {example!r})")
    if len(raw) > MAX_TEXT:
        raise UnitError(
            f"{name}={quoted} is longer than {MAX_TEXT} characters: give a number "
            f"and a unit, such as {example!r}"
        )
    if _COMMA.match(raw) and raw.count(",") == 1:
        dot = raw.strip().replace(",", ".")
        dot = f'"{dot}"' if dot.isprintable() and len(dot) <= 40 else shown(dot)
        raise UnitError(f"{name}={quoted}: a comma is not a decimal point; did you mean {dot}?")
    m = _TYPED.fullmatch(raw)
    if m is None or (m["unit"] and not _unit_ok(m["unit"])):
        what = "" if m is None else f": {shown(m['unit'])} is not a unit ({_UNIT_RULE})"
        raise UnitError(
            f"{name}={quoted} is not a number with a unit [{given}]{what} (e.g. {example!r})"
        )
    ureg = registry()
    if m["unit"]:
        try:
            units = ureg.parse_units(m["unit"])
        except pint.UndefinedUnitError as exc:
            bad = getattr(exc, "unit_names", None) or exc.args
            bad_text = ", ".join(
                repr(b) for b in (bad if isinstance(bad, (list, tuple)) else [bad])
            )
            raise UnitError(
                f"{name}={quoted}: unknown unit {bad_text} (give a real number [{given}] "
                f"or a quantity such as {example!r})"
            ) from None
        except Exception:  # pint's parser raises many kinds (even AssertionError)
            raise UnitError(
                f"{name}={quoted}: {shown(m['unit'])} is not a unit (e.g. {example!r})"
            ) from None
    else:
        units = ureg.parse_units(_pint_unit(given))
    number = float(m["number"])
    if math.isnan(number) or (math.isinf(number) and m["number"].lstrip("+-")[:1].isalpha()):
        raise design_error(name, "not_finite", f"{name}={quoted} must be a finite number")
    if math.isinf(number) or (number == 0.0 and any(c in "123456789" for c in _mantissa(m))):
        raise _out_of_range(name, quoted)
    return _convert(number, units, unit, name, quoted)


def _mantissa(m: re.Match) -> str:
    return re.split("[eE]", m["number"])[0]


def _out_of_range(name: str, text: str):
    rule = RULES[rule_code("out_of_range")]
    return design_error(
        name,
        "out_of_range",
        f"{name}={text} is outside the range the model represents: "
        f"|{name}| must be {rule.op} {rule.rhs} (SI units)",
    )


def _convert(magnitude: float, units: Any, unit: str, name: str, text: str) -> float:
    """``magnitude`` in ``units`` converted to SI ``unit`` (pint)."""
    import pint

    ureg = registry()
    try:
        si = float(ureg.Quantity(magnitude, units).to(_pint_unit(unit)).magnitude)
    except pint.DimensionalityError:
        q = ureg.Quantity(magnitude, units)
        raise UnitError(
            f"{name}={text} has the wrong unit: {q.units:~} is not a unit of {unit} "
            f"({_dimension(q)} given, {_dimension(ureg.Quantity(1.0, _pint_unit(unit)))} needed)",
            "dimension",
        ) from None
    except (OverflowError, ZeroDivisionError):
        raise _out_of_range(name, text) from None
    if not math.isfinite(si):
        raise _out_of_range(name, text)
    return si


def _real(value: Any, name: str, text: str) -> float:
    """A real number (not a bool) as a float; DesignError if too large."""
    try:
        return float(value)
    except OverflowError:
        raise _out_of_range(name, text) from None


def to_si(value: Any, unit: str, name: str, plausible: bool = True) -> Any:
    """``value`` in the SI ``unit`` of key ``name``.

    value: a number (already SI: returned as it is), a string (read by
    :func:`parse`: ``"65 mm"``, ``"600 rpm"``, ``"5 %"``; a bare number is
    SI) or a ``pint.Quantity`` (converted to a float). Anything else is
    returned unchanged, for the caller's type check. UnitError (a
    ValueError), naming ``name``, for an unknown unit, a unit of another
    dimension, text that is not one number with a unit, or (``plausible``)
    a magnitude that cannot be right for this mechanism
    (``plausible_range``), with the unit that was probably meant;
    DesignError (a ValueError) for a value too large for a float.
    """
    if isinstance(value, (bool, np.bool_)):
        return value
    if isinstance(value, numbers.Real):
        si = _real(value, name, shown(value))
        if plausible:
            _check_plausible(name, unit, si, si, "")
        return value
    if isinstance(value, str):
        si = parse(value, unit, name)
        if plausible:
            m = _TYPED.fullmatch(value)
            assert m is not None  # parse read it
            given = f"{registry().parse_units(m['unit']):~}" if m["unit"] else ""
            _check_plausible(name, unit, si, float(m["number"]), given)
        return si
    if not is_quantity(value):
        return value
    text = shown(value)
    mag = value.magnitude
    if isinstance(mag, (bool, np.bool_)) or not isinstance(mag, numbers.Real):
        raise UnitError(f"{name}={text}: must be one real number with a unit")
    magnitude = _real(mag, name, text)
    if not math.isfinite(magnitude):
        raise design_error(name, "not_finite", f"{name}={text} must be a finite number")
    si = _convert(magnitude, value.units, unit, name, text)
    if plausible:
        given = f"{value.units:~}" if str(value.units) != "dimensionless" else ""
        _check_plausible(name, unit, si, magnitude, given)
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
