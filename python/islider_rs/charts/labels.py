"""The words on the charts, from the vocabulary tables: axis labels with
units, metric descriptions, the labels of infeasible regions (from the rule
table: the broken condition and what breaking it means) and the titles'
description of a sweep's drive and run options."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from .._vocab import METRICS, PARAMS, RULES
from .._vocab import unit as _unit
from ..display import shown
from ..display import unit_text as _text

_GREEK = {"mu": "μ"}  # how a field's name is written as a symbol
_NEGATED = {"<": "≥", ">": "≤", "<=": ">", ">=": "<"}


def unit_text(unit: str) -> str:
    """How a unit of the tables is written on a chart ('m/s^2' -> 'm/s²')."""
    return _text(unit)


def fmt(v: float) -> str:
    return f"{v:.4g}"


def tex_unit(unit: str) -> str:
    """A unit of the tables in matplotlib's mathtext: 'm/s^2' -> 'm/s$^2$'."""
    return unit.replace("^2", "$^2$")


def axis_label(words: str, name: str) -> str:
    """'slider speed $\\dot x_D$ (m/s)': the words (with their mathtext
    symbol) and the unit of the parameter, metric or channel ``name``."""
    return f"{words} ({tex_unit(_unit(name))})"


def param_label(name: str, units: Any = "si") -> str:
    """'right stop d [mm]': in the display ``units`` (charts.units; "si":
    the field's own unit)."""
    f = PARAMS[name]
    return f"{f.long_name} {_GREEK.get(name, name)} [{shown(f.unit, units)[1]}]"


def param_scale(name: str, units: Any = None) -> tuple[float, str]:
    """(factor, unit) of a Params field in the display ``units``."""
    return shown(PARAMS[name].unit, units)


def param_value(name: str, value: float, units: Any = None) -> str:
    """'ms = 0.3 kg', 'd = 160 mm': in the display ``units``."""
    f, u = shown(PARAMS[name].unit, units)
    return f"{name} = {fmt(value * f)} {u}"


def metric_display(name: str, units: Any = None) -> tuple[str, float, str]:
    """(description, factor, unit) for showing a metric in the display
    ``units`` (default the setting of charts.set_display_units: dwell times
    in ms, lengths in mm, speeds in rpm)."""
    m = METRICS[name]
    factor, text = shown(m.unit, units)
    return m.long_name, factor, text


def capitalised(text: str) -> str:
    return text[:1].upper() + text[1:]


def _pretty(expr: str) -> str:
    """'l2+l3+ls-2*l1' -> 'l2 + l3 + ls − 2·l1'."""
    return expr.strip().replace("*", "·").replace("-", " − ").replace("+", " + ")


def rule_labels(code: int) -> tuple[str, str]:
    """(short, long) labels of the region where rule ``code`` is broken,
    from the rule table: ('d ≥ l2 + l3 + ls', 'the slider never reaches the
    right stop'). A condition on one parameter is shown negated, any other
    by the rule's name."""
    rule = RULES.get(int(code))
    if rule is None:
        return f"status {code}", "infeasible"
    if rule.op in _NEGATED and rule.lhs in PARAMS:
        return f"{rule.lhs} {_NEGATED[rule.op]} {_pretty(rule.rhs)}", rule.text
    return rule.name.replace("_", " "), rule.text


def drive_text(attrs: Mapping[str, Any]) -> str:
    """The drive of a sweep (from its attrs), for a title."""
    kind = attrs.get("drive", "?")
    if kind == "ConstantSpeed":
        return f"constant speed ω = {fmt(attrs.get('drive_omega', math.nan))} rad/s"
    if kind == "DcMotor":
        return f"DC motor, VT = {fmt(attrs.get('drive_vt', math.nan))} V"
    if kind == "PmServo":
        if "drive_iq" in attrs:
            return f"PM servo, iq = {fmt(attrs['drive_iq'])} A"
        if "drive_speed_ref" in attrs:
            return f"PM servo, speed reference {fmt(attrs['drive_speed_ref'])} rad/s"
        return "PM servo"
    return str(kind)


def drive_of(drive: Any) -> str:
    """A drive object (ConstantSpeed, DcMotor, PmServo), for a title."""
    import dataclasses

    fields: dict[str, Any] = {}
    if dataclasses.is_dataclass(drive) and not isinstance(drive, type):  # an instance
        fields = dataclasses.asdict(drive)
    attrs = {"drive": type(drive).__name__, **{f"drive_{k}": v for k, v in fields.items()}}
    return drive_text({k: v for k, v in attrs.items() if v is not None})


def run_text(attrs: Mapping[str, Any]) -> str:
    """The drive and run options of a sweep or a study, for a title: "settled
    motion (time limit 4 s)" with until="settled", else "t_end = 4 s"."""
    text = (
        f"{drive_text(attrs)}, {attrs.get('cylinder', '?')} cylinder, "
        f"{attrs.get('impact', '?')} impacts"
    )
    if attrs.get("mechanism", "intermittent") != "intermittent":
        text += f", {attrs['mechanism']} mechanism"
    if attrs.get("until") == "settled":  # the settled motion; t_end only a time limit
        limit = f" (time limit {fmt(attrs['t_end'])} s)" if "t_end" in attrs else ""
        text += f", settled motion{limit}"
    elif "t_end" in attrs:
        text += f", t_end = {fmt(attrs['t_end'])} s"
    return text


def others_text(values: Mapping[str, float], shown: Sequence[str]) -> str:
    """The fields (not ``shown``) that differ from the paper's, for a subtitle."""
    diff = [
        param_value(f, v) for f, v in values.items() if f not in shown and v != PARAMS[f].default
    ]
    if not diff:
        return "other parameters: the paper's section 5 values"
    return "other parameters as the paper's except " + ", ".join(diff)
