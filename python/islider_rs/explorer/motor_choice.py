"""The explorer's "choose a motor" tab: a motor catalogue (a path on the
server, ``example`` for the package's illustrative one, or an uploaded
CSV/TOML file), the gear ratios, the crank speed the pm motors' loops
hold and the criterion; once a catalogue is loaded, "choose a motor" runs
:func:`islider_rs.select_motor` on the design being explored (in a worker
thread) and shows the candidates ranked, the chosen one, and the table as
CSV. The work (:func:`choose_motor`) knows nothing of the page."""

from __future__ import annotations

import asyncio
import io
import os
import tempfile
import warnings
from collections.abc import Callable
from typing import Any

import panel as pn

from .._api import NotSettledWarning
from ..studies.catalogue import MotorCatalogue
from ..studies.motor_select import CRITERIA, T_END, load_catalogue, select_motor
from ..units import to_si
from .state import Setting, problem

#: The columns the tab shows (the CSV has them all); times in ms.
SHOWN = ("motor", "gr", "passes", "utilisation", "binding", "period", "dwell_right", "failure")


def parse_ratios(text: str) -> list[float]:
    """Gear ratios from "1, 2, 3.5" (commas or spaces); ValueError naming
    what cannot be read."""
    parts = [t for t in text.replace(",", " ").split() if t]
    if not parts:
        raise ValueError("gear ratios: give at least one, e.g. 1, 2, 3, 5")
    try:
        return [float(t) for t in parts]
    except ValueError:
        raise ValueError(f"gear ratios: {text!r} must be numbers, e.g. 1, 2, 3, 5") from None


def read_catalogue(text: str) -> MotorCatalogue:
    """The catalogue a path names ("example": the package's)."""
    text = text.strip()
    if text == "example":
        return MotorCatalogue.example()
    return load_catalogue(os.path.expanduser(text))


def choose_motor(
    setting: Setting,
    catalogue: MotorCatalogue,
    gear_ratios: list[float],
    crank_speed: str | float | None,
    criterion: str,
    targets: dict[str, tuple[Any, Any]] | None = None,
):
    """select_motor on the setting's design and run options (its time limit
    at least select_motor's, 10 s; the motion settled), for the catalogue's
    motors at ``gear_ratios``; ``crank_speed`` [rad/s, or text with a unit;
    None or "" for none]; ``targets`` as select_motor's. Returns the
    MotorSelection."""
    w = None if crank_speed in (None, "") else to_si(crank_speed, "rad/s", "crank_speed")
    opts = setting.options.replace(t_end=max(setting.options.t_end, T_END), until="settled")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NotSettledWarning)  # the table's settled column
        return select_motor(
            setting.params,
            catalogue,
            gear_ratios,
            crank_speed=w,
            criterion=criterion,
            targets=targets,
            options=opts,
            progress=False,
        )


def ranked_rows(sel) -> Any:
    """The table's rows in the order shown: the passing ones in their rank,
    then the others, nearest misses first."""
    import pandas as pd

    t = sel.table
    rest = t[~t["passes"]].sort_values("utilisation", kind="stable", na_position="last")
    return pd.concat([sel.ranked, rest])


class MotorChoice:
    """The tab's widgets and work. ``read``: the current design's Setting
    (raises what cannot be read); ``pool``: the worker threads; ``later``:
    wraps a callback so that it runs on the session's document;
    ``spawn``: runs a coroutine on the session's loop."""

    def __init__(
        self,
        read: Callable[[], Setting],
        pool: Any,
        later: Callable[[Callable], Callable],
        spawn: Callable[[Any], None],
    ) -> None:
        self._read, self._pool, self._later, self._spawn = read, pool, later, spawn
        self.catalogue: MotorCatalogue | None = None
        self.selection = None
        self.path = pn.widgets.TextInput(
            label="catalogue (a .csv or .toml path, or 'example')",
            placeholder="motors.csv, motors.toml or example",
            width=420,
        )
        self.upload = pn.widgets.FileInput(accept=".csv,.toml", width=300)
        self.loaded = pn.pane.Markdown("no catalogue loaded", width=600)
        self.ratios = pn.widgets.TextInput(label="gear ratios", value="1, 2, 3, 5, 7", width=200)
        self.crank_speed = pn.widgets.TextInput(
            label="crank speed of the pm motors' loops", value="600 rpm", width=220
        )
        self.dwell_min = pn.widgets.TextInput(
            label="right dwell at least (optional)", placeholder="19 ms", width=200
        )
        self.period_max = pn.widgets.TextInput(
            label="cycle period at most (optional)", placeholder="105 ms", width=220
        )
        self.criterion = pn.widgets.Select(
            label="smallest", options=list(CRITERIA), value=CRITERIA[0], width=150
        )
        self.button = pn.widgets.Button(
            label="choose a motor", color="primary", disabled=True, width=200
        )
        self.status = pn.pane.Markdown("", width=700)
        # wide enough that a motor's name and the reasons it fails stay on one line
        self.table = pn.pane.DataFrame(
            None,
            index=False,
            sizing_mode="stretch_width",
            min_width=900,
            max_width=1200,
            stylesheets=["td, th { white-space: nowrap !important; }"],  # one line a row
            max_rows=60,
        )
        self.download = pn.widgets.FileDownload(
            callback=self._csv, filename="motor_selection.csv", label="download the table (CSV)",
            disabled=True, width=240,
        )  # fmt: skip
        self.path.param.watch(lambda e: self.load_path(e.new), "value")
        self.upload.param.watch(lambda e: self.load_upload(), "value")
        self.button.on_click(lambda e: self.clicked())
        self.panel = pn.Column(
            pn.pane.Markdown(
                width=720,
                object="Every motor of a catalogue at every gear ratio, run on this design to its "
                "settled motion (the impacts included), checked against its ratings "
                "(utilisation = demand / limit, ≤ 1 passes) and ranked. Each motor is its own "
                "drive: the drive of the design tab is not used; the cylinder, impacts and "
                "step are. A dc motor runs at its rated voltage, so its cycle rate is what it "
                "reaches: bound the cycle period to require one.",
            ),
            pn.Row(self.path, self.upload),
            self.loaded,
            pn.Row(self.ratios, self.crank_speed, self.criterion),
            pn.Row(self.dwell_min, self.period_max),
            pn.Row(self.button, self.download),
            self.status,
            self.table,
            sizing_mode="stretch_width",  # the ranked table takes the width there is
        )

    # --- the catalogue --------------------------------------------------------------
    def _loaded(self, cat: MotorCatalogue | None, message: str) -> None:
        self.catalogue = cat
        self.button.disabled = cat is None
        self.loaded.object = message

    def load_path(self, text: str) -> None:
        if not text.strip():
            self._loaded(None, "no catalogue loaded")
            return
        try:
            cat = read_catalogue(text)
        except (OSError, ValueError, TypeError) as exc:
            self._loaded(None, f"**cannot load the catalogue**: {problem(exc)[0]}")
            return
        kinds = ", ".join(f"{sum(m.kind == k for m in cat)} {k}" for k in ("dc", "pm"))
        self._loaded(cat, f"loaded {len(cat)} motors ({kinds}) from {cat.source}")

    def load_upload(self) -> None:
        data, name = self.upload.value, self.upload.filename or "upload.csv"
        if not data:
            return
        suffix = os.path.splitext(name)[1].lower()
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, os.path.basename(name) or f"upload{suffix}")
            with open(path, "wb") as f:
                f.write(data)
            self.load_path(path)

    # --- the choice -----------------------------------------------------------------
    def clicked(self) -> None:
        if self.catalogue is None:
            return
        try:
            setting = self._read()
            ratios = parse_ratios(self.ratios.value or "")
            targets: dict[str, tuple[str | None, str | None]] = {}
            dwell_min = (self.dwell_min.value or "").strip()
            period_max = (self.period_max.value or "").strip()
            if dwell_min:
                targets["dwell_right"] = (dwell_min, None)
            if period_max:
                targets["period"] = (None, period_max)
        except (ValueError, TypeError) as exc:
            self.status.object = f"**cannot choose**: {problem(exc)[0]}"
            return
        self.button.disabled = True
        n = len(self.catalogue) * len(ratios)
        self.status.object = f"running {n} candidates ..."
        args = (
            setting, self.catalogue, ratios, self.crank_speed.value, self.criterion.value, targets
        )  # fmt: skip
        self._spawn(self._choose(*args))

    async def _choose(self, *args: Any) -> None:
        loop = asyncio.get_running_loop()
        t0 = loop.time()
        try:
            sel = await loop.run_in_executor(self._pool, choose_motor, *args)
        except (ValueError, TypeError) as exc:
            self._later(self._chosen)(None, f"**cannot choose**: {problem(exc)[0]}")
            return
        self._later(self._chosen)(sel, f"{len(sel.table)} candidates in {loop.time() - t0:.2f} s")

    def _chosen(self, sel, text: str) -> None:
        self.button.disabled = self.catalogue is None
        if sel is None:
            self.status.object = text
            return
        self.selection = sel
        ok = int(sel.table["passes"].sum())
        if sel.best is None:
            best = "none passes"
        else:
            b = sel.best
            best = (
                f"**best by {sel.criterion}: {b['motor']} at gear ratio {b['gr']:g}** "
                f"(largest utilisation {b['utilisation']:.3f}, {b['binding']})"
            )
        self.status.object = f"{text}; {ok} pass — {best}"
        rows = ranked_rows(sel)
        shown = rows[[*SHOWN, sel.criterion]].copy()
        shown["period"] *= 1e3
        shown["dwell_right"] *= 1e3
        shown = shown.rename(columns={"period": "period [ms]", "dwell_right": "dwell_right [ms]"})
        # utilisations to 3 decimals (1.000 is the limit), times to 0.01 ms
        self.table.object = shown.round({"utilisation": 3, "period [ms]": 2, "dwell_right [ms]": 2})
        self.download.disabled = False

    def _csv(self):
        if self.selection is None:
            return None
        return io.BytesIO(self.selection.table.to_csv().encode("utf-8"))
