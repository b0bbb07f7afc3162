"""The explorer's controls (Panel widgets): a slider with a box to type in
for each Params field, in the unit a designer types (mm, kg, N/m); the
drive and its fields; the cylinder model, impact law and run limits; the
motor's limits; the wanted dwell times. Names, long names, units and
defaults come from the core's tables (``PARAMS``, ``RUN_OPTIONS``,
``CHOICES``, ``MOTOR_LIMITS``) and the drive classes; a typed value is
read by :func:`islider_rs.display.parse_typed`. Whether a value is
allowed is for the core to say (:mod:`islider_rs.explorer.state`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import panel as pn

from .. import display as units
from .._config import DRIVE_KIND_HELP, DRIVES
from .._drives import FIELD_HELP
from .._params import Params
from .._vocab import CHOICES, MOTOR_LIMITS, PARAMS, RUN_OPTIONS
from .state import T_LIMIT, default_range

#: The fields shown first; the others are under "more".
MAIN_FIELDS = ("l1", "d", "e", "k", "ms")
#: The drives offered (the core's kinds; "constant" is an old spelling).
DRIVE_KINDS = tuple(CHOICES["drive"])
#: Example limits of a motor for the paper's design (edit for yours) [SI].
EXAMPLE_LIMITS = {"torque_cont": 15.0, "torque_peak": 45.0, "speed_max": 100.0}


def _prompt(widget):
    """``widget`` with its changes from the page handled as they arrive.
    Panel holds a change from the browser for 50 ms (``_debounce``) to
    gather the changes that follow it; a typed value (sent on Enter) or a
    slider's step then waited up to 50 ms before the work began. Here the
    work already runs the newest request only (:class:`~.tasks.Latest`),
    so there is nothing to gather: the change is handled on the next turn
    of the event loop."""
    widget._debounce = 0
    return widget


def _nice(x: float) -> float:
    """The 1-2-5 number at or below x (> 0)."""
    e = math.floor(math.log10(x))
    for m in (5, 2, 1):
        if m * 10**e <= x:
            return m * 10**e
    return 10**e


class ValueControl:
    """One SI quantity: a slider and a box to type in, both in the shown
    unit; ``value`` [SI] is the last value read without error, ``error``
    the message for the last one typed that could not be read."""

    def __init__(
        self,
        name: str,
        label: str,
        si_unit: str,
        value: float,
        start: float | None = None,
        end: float | None = None,
        slider: bool = True,
        width: int = 300,
    ) -> None:
        self.name = name
        self.si_unit = si_unit
        self.value = float(value)
        self.error: str | None = None
        self._watchers: list[Callable[[], None]] = []
        self._quiet = False
        shown = units.unit_text(units.shown_unit(si_unit))
        self.label = f"{label} [{shown}]"
        self.text = _prompt(
            pn.widgets.TextInput(
                label=self.label if not slider else "",
                value=self._fmt(self.value),
                width=110 if slider else width - 10,
                css_classes=[f"isl-text-{name}"],
            )
        )
        self.slider = None
        if slider:
            lo = units.to_shown(start if start is not None else 0.5 * value, si_unit)
            hi = units.to_shown(end if end is not None else 1.5 * value, si_unit)
            if not hi > lo:
                lo, hi = (lo - 1.0, hi + 1.0)
            step = _nice((hi - lo) / 200)
            lo, hi = math.floor(lo / step) * step, math.ceil(hi / step) * step
            v = units.to_shown(value, si_unit)
            self.slider = _prompt(
                pn.widgets.FloatSlider(
                    label=self.label,
                    start=float(lo),
                    end=float(hi),
                    step=float(step),
                    value=float(np.clip(round(v / step) * step, lo, hi)) if v != 0 else 0.0,
                    width=width - 130,
                    show_value=False,  # the box beside it shows (and takes) the value
                    css_classes=[f"isl-slider-{name}"],
                )
            )
            self.slider.param.watch(self._slid, "value")
        self.text.param.watch(self._typed, "value")
        self.row = pn.Row(*(w for w in (self.slider, self.text) if w is not None), margin=0)

    def _fmt(self, si: float) -> str:
        return f"{units.to_shown(si, self.si_unit):.6g}"

    def on_change(self, fn: Callable[[], None]) -> None:
        """Call ``fn()`` after each change (slid or typed)."""
        self._watchers.append(fn)

    def _notify(self) -> None:
        for fn in self._watchers:
            fn()

    def _slid(self, event) -> None:
        if self._quiet:
            return
        self.value = units.from_shown(float(event.new), self.si_unit)
        self.error = None
        self._quiet = True
        try:
            self.text.value = f"{float(event.new):.6g}"
        finally:
            self._quiet = False
        self._notify()

    def _typed(self, event) -> None:
        if self._quiet:
            return
        try:
            self.value = units.parse_typed(event.new, self.name, self.si_unit)
            self.error = None
        except ValueError as exc:
            self.error = str(exc)
            self._notify()
        else:
            self._notify()  # the work first (it starts in the pool), then the slider
            # (at its end for a value beyond its range: it widens only once the
            # core has accepted the design, accept(); a refused value leaves it)
            self._move_slider(self.value, widen=False)

    def _move_slider(self, si: float, widen: bool = True) -> None:
        if self.slider is None:
            return
        v = units.to_shown(si, self.si_unit)
        self._quiet = True
        try:  # a value beyond the slider's range widens it (or the slider stops at its end)
            if widen and v < self.slider.start:
                self.slider.start = v
            if widen and v > self.slider.end:
                self.slider.end = v
            self.slider.value = float(np.clip(v, self.slider.start, self.slider.end))
        finally:
            self._quiet = False

    def set_disabled(self, disabled: bool, label: str) -> None:
        """Disable the control (its value kept), its label ``label`` (short:
        one line of the sidebar), or enable it again with its own label."""
        label = label if disabled else self.label
        for w in (self.slider, self.text):
            if w is not None:
                w.disabled = disabled
        shown = self.slider if self.slider is not None else self.text  # the one labelled
        setattr(shown, "label" if "label" in shown.param else "name", label)

    def accept(self) -> None:
        """The core accepted the design with this value: a typed value beyond
        the slider's range widens it now (a refused one never does)."""
        self._move_slider(self.value, widen=True)

    def set(self, si: float) -> None:
        """Set the value [SI] (from the map or "find the stops"), notify."""
        self.value = float(si)
        self.error = None
        self._quiet = True
        try:
            self.text.value = self._fmt(self.value)
        finally:
            self._quiet = False
        self._move_slider(self.value)
        self._notify()


class OptionalControl:
    """A box for a value that may be left empty (None): a drive's optional
    field, a motor limit."""

    def __init__(
        self, name: str, label: str, si_unit: str, value: float | None, shown: str | None = None
    ) -> None:
        self.name = name
        self.si_unit = si_unit
        self.shown = shown
        text = units.unit_text(units.shown_unit(si_unit, shown))
        self.text = _prompt(
            pn.widgets.TextInput(
                label=f"{label} [{text}]",
                value="" if value is None else f"{units.to_shown(value, si_unit, shown):.6g}",
                placeholder="none",
                width=290,
                css_classes=[f"isl-text-{name}"],
            )
        )
        self.value: float | None = value
        self.error: str | None = None
        self.text.param.watch(self._typed, "value")
        self._watchers: list[Callable[[], None]] = []

    def on_change(self, fn: Callable[[], None]) -> None:
        self._watchers.append(fn)

    def _typed(self, event) -> None:
        raw = str(event.new).strip()
        try:
            self.value = (
                None
                if raw.lower() in ("", "none")
                else units.parse_typed(raw, self.name, self.si_unit, self.shown)
            )
            self.error = None
        except ValueError as exc:
            self.error = str(exc)
        for fn in self._watchers:
            fn()


def _slider_range(name: str, p: Params) -> tuple[float, float]:
    v = getattr(p, name)
    if name in ("d", "e"):
        r = default_range(name, p, 2)
        return float(r[0]), float(r[-1])
    if v == 0:
        return 0.0, 1.0
    return 0.5 * v, 1.5 * v


class DesignControls:
    """The Params fields: l1, d, e, k, ms in front, the others under "more"."""

    def __init__(self, p: Params) -> None:
        self.fields: dict[str, ValueControl] = {}
        for name, f in PARAMS.items():
            lo, hi = _slider_range(name, p)
            self.fields[name] = ValueControl(
                name, f"{f.long_name} {name}", f.unit, getattr(p, name), lo, hi
            )
        more = [c.row for n, c in self.fields.items() if n not in MAIN_FIELDS]
        self.main = pn.Column(*(self.fields[n].row for n in MAIN_FIELDS), margin=0)
        self.more = pn.Card(*more, title="more parameters", collapsed=True, width=320)

    def values(self) -> dict[str, float]:
        return {n: c.value for n, c in self.fields.items()}

    def errors(self) -> list[str]:
        return [c.error for c in self.fields.values() if c.error]


class DriveControls:
    """The drive kind and its fields (defaults: the drive classes')."""

    def __init__(self) -> None:
        self.kind = pn.widgets.Select(
            label="drive",
            options={f"{k}: {DRIVE_KIND_HELP[k]}": k for k in DRIVE_KINDS},
            value="dc",
            width=300,
            css_classes=["isl-drive"],
        )
        self.fields: dict[str, dict[str, OptionalControl]] = {}
        self.boxes: dict[str, pn.Column] = {}
        for kind in DRIVE_KINDS:
            ctl = {}
            for f in dataclasses.fields(DRIVES[kind]):
                unit, text = FIELD_HELP[f.name]
                default = None if f.default is dataclasses.MISSING else f.default
                ctl[f.name] = OptionalControl(f"{kind}.{f.name}", f"{text} {f.name}", unit, default)
            self.fields[kind] = ctl
            self.boxes[kind] = pn.Column(
                *(c.text for c in ctl.values()), visible=kind == "dc", margin=0
            )
        self.kind.param.watch(self._kind, "value")
        self.panel = pn.Column(self.kind, *self.boxes.values(), margin=0)

    def _kind(self, event) -> None:
        for kind, box in self.boxes.items():
            box.visible = kind == event.new

    def values(self) -> tuple[str, dict[str, float | None]]:
        kind = self.kind.value
        return kind, {n: c.value for n, c in self.fields[kind].items()}

    def errors(self) -> list[str]:
        return [c.error for c in self.fields[self.kind.value].values() if c.error]

    def controls(self):
        return [c for ctl in self.fields.values() for c in ctl.values()]


class RunControls:
    """Cylinder model, impact law, the run's time limit and step."""

    def __init__(self) -> None:
        opt = RUN_OPTIONS
        self.cylinder = pn.widgets.Select(
            label=f"cylinder model ({opt['cylinder'].text})",
            options=list(opt["cylinder"].choices),
            value=opt["cylinder"].default,
            width=300,
        )
        self.impact = pn.widgets.Select(
            label=f"impact law ({opt['impact'].text})",
            options=list(opt["impact"].choices),
            value=opt["impact"].default,
            width=300,
        )
        self.t_limit = OptionalControl(
            "t_end",
            "time limit (the run stops once settled) t_end",
            opt["t_end"].unit,
            T_LIMIT,
            shown="s",
        )
        self.dt = OptionalControl("dt", f"{opt['dt'].text} dt", opt["dt"].unit, opt["dt"].default)
        self.panel = pn.Column(
            self.cylinder, self.impact, self.t_limit.text, self.dt.text, margin=0
        )

    def errors(self) -> list[str]:
        out = [c.error for c in (self.t_limit, self.dt) if c.error]
        for c in (self.t_limit, self.dt):
            if c.error is None and c.value is None:
                out.append(f"{c.name}: no value given [{units.shown_unit(c.si_unit)}]")
        return out


class LimitControls:
    """The motor's limits (empty: not checked), at the motor shaft."""

    def __init__(self) -> None:
        self.fields = {
            name: OptionalControl(
                name,
                f"{lim.name.replace('_', ' ')} (against {lim.metric})",
                lim.unit,
                EXAMPLE_LIMITS.get(name),
            )
            for name, lim in MOTOR_LIMITS.items()
            if name != "envelope"
        }
        self.panel = pn.Column(*(c.text for c in self.fields.values()), margin=0)

    def values(self) -> dict[str, float | None]:
        return {n: c.value for n, c in self.fields.items()}

    def errors(self) -> list[str]:
        return [c.error for c in self.fields.values() if c.error]
