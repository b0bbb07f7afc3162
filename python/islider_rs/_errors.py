"""The errors Python raises at the edge of the package, made as the core
makes its own: a :class:`DesignError` carrying ``param`` and ``rule`` (the
rule's code read from the core's table by its name), and values shown in a
message short enough to keep it one line (a huge int, a long string or a
Quantity of one cut to a few dozen characters)."""

from __future__ import annotations

import math
from typing import Any

from ._core import DesignError
from ._vocab import RULES

__all__ = ["design_error", "rule_code", "shown"]

#: Longest text of a value in a message.
SHOWN_MAX = 40


def rule_code(name: str) -> int:
    """The code of the core's rule called ``name`` ("out_of_range", ...)."""
    for code, rule in RULES.items():
        if rule.name == name:
            return code
    raise KeyError(f"the core has no rule {name!r}")


def design_error(param: str, rule: str, message: str) -> DesignError:
    """A DesignError naming ``param`` and the core's rule ``rule`` (by name)."""
    err = DesignError(message)
    err.param, err.rule = param, rule_code(rule)
    return err


def shown(value: Any) -> str:
    """``value`` as a message shows it: its repr, an int of many digits in
    scientific notation with its digit count, a pint Quantity as magnitude
    and unit, anything longer than :data:`SHOWN_MAX` characters cut."""
    if isinstance(value, int) and not isinstance(value, bool):
        if value.bit_length() <= 80:  # up to 24 digits, in full
            return str(value)
        # no str(): an int of more than 4300 digits has none (sys.get_int_max_str_digits)
        e = math.log10(abs(value))
        sign = "-" if value < 0 else ""
        return f"{sign}{10 ** (e - int(e)):.3f}e+{int(e)} (an int of {int(e) + 1} digits)"
    if type(value).__module__.startswith("pint") and hasattr(value, "magnitude"):
        return f"{shown(value.magnitude)} {value.units:~}".strip()
    text = repr(value)
    return text if len(text) <= SHOWN_MAX else text[:SHOWN_MAX] + "..."
