"""The explorer app: the controls, the views and the work put together in a
Panel layout, one :class:`Explorer` per browser session (or notebook
cell). Every change of a control recomputes the design off the event loop
(:class:`~islider_rs.explorer.tasks.Latest`: the newest change wins) and
updates the metrics, the drawing, the dwell map and the time series (the
drawing's glyph data computed with the metrics, shown with them, in one
message to the page; the dwell map computed and sent again only when its
inputs change, else only its star moves); the crank angle moves only the
drawing's moving glyphs (on the event loop: one ``kinematics`` call and
new data for a few sources); a tap on the dwell map moves the design
there; "find the stops" runs ``design_for``; "sweep" runs a grid around
the design with a progress bar and offers it as NetCDF and CSV; "choose a
motor" (once a catalogue is loaded) runs ``select_motor`` on the design.
"""

from __future__ import annotations

import asyncio
import functools
import html
import io
import math
import socket
import threading
from concurrent.futures import ThreadPoolExecutor

import panel as pn
from bokeh.events import Tap
from tornado.ioloop import IOLoop
from tornado.web import Application as TornadoApplication

from .. import display as units
from .._diagnosis import NO_REVOLUTION
from .._params import Params
from .._vocab import METRICS, PARAMS
from ..charts.linkage import mechanism_points
from . import drawing
from .controls import DesignControls, DriveControls, LimitControls, OptionalControl, RunControls
from .hosts import WILDCARDS, Allowed, refuse_other_hosts
from .motor_choice import MotorChoice
from .state import (
    CHANNELS_SHOWN,
    LOAD_CHANNELS_SHOWN,
    Evaluation,
    Setting,
    around,
    default_range,
    evaluate,
    find_stops,
    kinematic_grid,
    make_setting,
    problem,
    sweep_around,
    sweep_csv,
    sweep_diagnosis,
    sweep_netcdf,
)
from .tasks import Latest
from .views import (
    MapView,
    SeriesView,
    drawing_png,
    kinematic_z,
    metric_text,
    metrics_html,
    rules_legend,
    shown_values,
)

#: Points per side of the kinematic dwell map.
MAP_POINTS = 121
#: The sweep's default size per side and span (± fraction of the design's values).
SWEEP_POINTS = 40
SWEEP_SPAN = 0.05

_CSS = """
.isl-metrics { width: 100%; }
.isl-metrics td, .isl-metrics th { padding: 2px 8px; border-bottom: 1px solid #eee; }
.isl-metrics th.isl-group { text-align: left; background: #f3f3f3; }
.isl-metrics td.isl-value { text-align: right; font-variant-numeric: tabular-nums; }
"""


class Explorer:
    """One session of the explorer; ``layout`` is what Panel shows."""

    def __init__(self, p: Params | None = None) -> None:
        p = Params() if p is None else p
        if not isinstance(p, Params):
            raise TypeError(f"p must be islider_rs.Params, not {type(p).__name__}")
        self.pool = ThreadPoolExecutor(max_workers=2, thread_name_prefix="islider-explore")
        self.design = DesignControls(p)
        self.drive = DriveControls()
        self.run = RunControls()
        self.limits = LimitControls()
        self.setting: Setting | None = None
        self.evaluation: Evaluation | None = None
        self.sweep_ds = None
        self._sweep_setting: Setting | None = None
        self._tasks: set[asyncio.Task] = set()
        self._gen = 0  # changes made
        self._refused_gen = -1  # the last change that could not be read
        self._grid: tuple | None = None  # (its inputs, the last kinematic Grid computed)
        self._map_shown: tuple | None = None  # (the Grid, the angle) the dwell map shows
        self._message_source = ""  # what the message is about ("find": find the stops)

        # --- views ---------------------------------------------------------
        self.message = pn.pane.HTML(
            "",
            visible=False,
            width=560,
            css_classes=["isl-problem"],
            styles={
                "background": "#fdecea",
                "border": "1px solid #f5c2c7",
                "color": "#842029",
                "padding": "4px 12px",
                "border-radius": "4px",
            },
        )
        self.status = pn.pane.Markdown("", css_classes=["isl-status"], width=560)
        self.metrics = pn.pane.HTML(
            "",
            sizing_mode="stretch_width",
            min_width=380,
            max_width=640,  # wider, a value would sit far from its name
            css_classes=["isl-metrics-pane"],
            stylesheets=[_CSS],
        )
        self.theta = pn.widgets.Player(
            label="crank angle θ [deg]",
            start=0,
            end=355,
            step=5,
            value=60,  # a general pose (at 0 the linkage lies on the slide line)
            interval=120,
            loop_policy="loop",
            width=520,
            show_value=True,
        )
        self.drawing = drawing.MechanismView()
        self.drawing_pane = pn.pane.Bokeh(self.drawing.figure)
        self.drawing_note = pn.pane.Markdown("", width=520)
        self.drawing_png = pn.widgets.FileDownload(
            callback=self._drawing_png,
            filename="mechanism.png",
            label="download the drawing (PNG, dimensioned)",
            width=300,
        )
        self.map_x = pn.widgets.Select(label="map x", options=list(PARAMS), value="d", width=120)
        self.map_y = pn.widgets.Select(label="map y", options=list(PARAMS), value="e", width=120)
        self.map_which = pn.widgets.Select(
            label="map of",
            options={"right dwell angle": "dwell_right", "left dwell angle": "dwell_left"},
            value="dwell_right",
            width=160,
        )
        self.map = MapView("Kinematic dwell map (click to move the design)", css="isl-dwell-map")
        self.map.figure.on_event(Tap, self._tapped)
        self.map_legend = pn.pane.HTML("", width=520)
        self.series = SeriesView(CHANNELS_SHOWN)
        # the loads panel: what the cylinder, the stop and the guide carry
        self.loads = SeriesView(LOAD_CHANNELS_SHOWN, name="isl-loads-series")

        # --- targets and "find the stops" -----------------------------------
        self.target_right = OptionalControl(
            "dwell_time_right", "wanted dwell at the right stop", "s", 0.021
        )
        self.target_left = OptionalControl(
            "dwell_time_left", "wanted dwell at the left stop", "s", 0.0285
        )
        self.find = pn.widgets.Button(
            label="find the stops (design_for)", color="primary", width=290
        )
        self.find.on_click(self._find_clicked)

        # --- sweep ------------------------------------------------------------
        self.sweep_x = pn.widgets.Select(
            label="sweep x", options=list(PARAMS), value="d", width=110, css_classes=["isl-sweep-x"]
        )
        self.sweep_y = pn.widgets.Select(
            label="sweep y", options=list(PARAMS), value="e", width=110
        )
        self.sweep_span = pn.widgets.FloatInput(
            label="± span [%]", value=100 * SWEEP_SPAN, start=0.1, end=90, step=0.5, width=100
        )
        self.sweep_n = pn.widgets.IntInput(
            label="points per side",
            value=SWEEP_POINTS,
            start=2,
            end=200,
            width=110,
            css_classes=["isl-sweep-n"],
        )
        self.sweep_metric = pn.widgets.Select(
            label="show",
            options={metric_text(m): m for m in METRICS if not m.endswith("_avg")},
            value="dwell_right",
            width=330,
        )
        self.sweep_button = pn.widgets.Button(
            label="run the sweep", width=220, color="success", css_classes=["isl-sweep-run"]
        )
        self.sweep_button.on_click(self._sweep_clicked)
        self.sweep_progress = pn.indicators.Progress(value=0, max=100, width=330, visible=False)
        self.sweep_status = pn.pane.Markdown("", width=520, css_classes=["isl-sweep-status"])
        self.sweep_map = MapView(
            "Sweep around the design (simulated)", css="isl-sweep-map", max_width=900
        )
        self.sweep_map.figure.on_event(Tap, self._tapped)
        self.sweep_legend = pn.pane.HTML(
            "<em>no sweep yet: the map fills once a sweep has run</em>", width=520
        )
        self.download_nc = pn.widgets.FileDownload(
            callback=self._netcdf,
            filename="sweep.nc",
            label="download NetCDF",
            disabled=True,
            width=160,
        )
        self.download_csv = pn.widgets.FileDownload(
            callback=self._csv, filename="sweep.csv", label="download CSV", disabled=True, width=160
        )
        self.sweep_metric.param.watch(lambda e: self._show_sweep(), "value")

        # --- choose a motor (a catalogue's motors at gear ratios, on this design) ----
        self.motor = MotorChoice(self.read, self.pool, self._later, self._spawn)

        # --- the work, off the event loop -------------------------------------
        # results reach the page through the session's document (its lock held)
        self._doc = pn.state.curdoc
        failed = self._later(self._failed)
        self._design_task = Latest(self.pool, self._compute, self._later(self._show), failed)

        for c in (
            *self.design.fields.values(),
            *self.drive.controls(),
            self.run.t_limit,
            self.run.dt,
            *self.limits.fields.values(),
        ):
            c.on_change(self.changed)
        for w in (
            self.drive.kind,
            self.run.cylinder,
            self.run.impact,
            self.map_x,
            self.map_y,
            self.map_which,
        ):
            w.param.watch(lambda e: self.changed(), "value")
        self.theta.param.watch(lambda e: self._held(self.redraw), "value")
        self.run.cylinder.param.watch(lambda e: self._spring_used(), "value")
        self._spring_used()
        for c in (self.target_right, self.target_left):
            c.on_change(self._show_sweep)
            c.on_change(self._targets_changed)
        if self._doc is not None and self._doc.session_context is not None:
            self._doc.on_session_destroyed(lambda ctx: self.pool.shutdown(wait=False))
        self.layout = self._layout()
        self.changed()

    # --- layout ----------------------------------------------------------------
    def _layout(self):
        sidebar = pn.Column(
            pn.pane.Markdown("### Design"),
            self.design.main,
            self.design.more,
            pn.Card(self.drive.panel, title="drive", collapsed=False, width=320),
            pn.Card(self.run.panel, title="cylinder, impacts, run", collapsed=True, width=320),
            pn.Card(self.limits.panel, title="motor limits", collapsed=True, width=320),
            pn.Card(
                self.target_right.text,
                self.target_left.text,
                self.find,
                title="wanted dwell times",
                collapsed=False,
                width=320,
            ),
            width=330,
        )
        design_tab = pn.Column(
            self.message,
            self.status,
            pn.Row(
                pn.Column(
                    pn.Row(self.drawing_pane),  # its own row: its frame not aligned to the map's
                    self.theta,
                    self.drawing_note,
                    self.drawing_png,
                    pn.Row(self.map_x, self.map_y, self.map_which),
                    self.map.figure,
                    self.map_legend,
                ),
                pn.Column(
                    pn.pane.Markdown("#### Settled metrics"),
                    self.metrics,
                    pn.pane.Markdown("#### The settled revolution"),
                    *self.series.figures,
                    pn.pane.Markdown("#### Loads over the settled revolution"),
                    *self.loads.figures,
                    sizing_mode="stretch_width",  # the revolution's plots take the width left
                    min_width=380,
                ),
                sizing_mode="stretch_width",
            ),
            sizing_mode="stretch_width",
        )
        sweep_tab = pn.Column(
            pn.Row(self.sweep_x, self.sweep_y, self.sweep_span, self.sweep_n),
            pn.Row(self.sweep_button, self.sweep_progress),
            self.sweep_status,
            self.sweep_metric,
            self.sweep_map.figure,
            self.sweep_legend,
            pn.Row(self.download_nc, self.download_csv),
            sizing_mode="stretch_width",
        )
        tabs = pn.Tabs(
            ("design", design_tab),
            ("sweep around this design", sweep_tab),
            ("choose a motor", self.motor.panel),
            dynamic=False,
            sizing_mode="stretch_width",
        )
        # shown only in a saved page (layout.save): a snapshot, not the app
        self.static_note = pn.pane.HTML(
            "<p><b>A static snapshot of the explorer</b>: this page shows one design and "
            "does nothing when its controls change (no Python runs behind it). For the live "
            "explorer run <code>islider explore</code>, or "
            "<code>pn.serve(isl.explore())</code>.</p>",
            visible=False,
            css_classes=["isl-static-note"],
            styles={"background": "#fff4e5", "border": "1px solid #f0a040", "padding": "4px 8px"},
        )
        # the sidebar and the drawing column fixed; the rest stretches with the window
        # (every stretching Bokeh figure has a fixed height, every container up to the
        # page stretches too: a stretching figure in a fixed-size parent collapses)
        layout = pn.Row(
            sidebar,
            pn.Column(
                pn.pane.Markdown("## islider explorer"),
                self.static_note,
                tabs,
                sizing_mode="stretch_width",
                margin=(5, 20, 5, 5),  # [px] nothing touches the window's right edge
            ),
            sizing_mode="stretch_width",
        )
        save = layout.save

        def saved(filename, *args, **kwargs):
            """Panel's save, the page saying it is a static snapshot."""
            self.static_note.visible = True
            try:
                return save(filename, *args, **kwargs)
            finally:
                self.static_note.visible = False

        layout.save = saved  # type: ignore[method-assign]  # (this layout's save only)
        return layout

    def _later(self, fn):
        """``fn`` as a callback that runs on the session's document with its
        lock held (Bokeh models may only change so), its changes sent to
        the page in one message (``pn.io.hold``: the page applies them and
        paints once, not once per model); called at once when there is no
        server session (a notebook, a test)."""

        def held(doc, *args):
            with pn.io.hold(doc):
                fn(*args)

        def run(*args):
            doc = self._document()  # at the time of the call: the object may be served later
            if doc is not None:
                doc.add_next_tick_callback(functools.partial(held, doc, *args))
            else:
                fn(*args)

        return run

    def _document(self):
        """The server session's document the page shows, or None (a
        notebook, a test): the one current when the explorer was made
        (``islider explore``, a function served), else the one its layout
        was rendered into (``pn.serve(isl.explore())``: the object is made
        before any session, and is rendered into one when a page opens)."""
        if self._doc is not None and self._doc.session_context is not None:
            return self._doc
        layout = getattr(self, "layout", None)
        for model, _ in list(getattr(layout, "_models", {}).values()):
            doc = model.document
            if doc is not None and doc.session_context is not None:
                return doc
        return None

    def _held(self, fn) -> None:
        """``fn()`` with the session's changes sent in one message."""
        doc = self._document()
        if doc is not None:
            with pn.io.hold(doc):
                fn()
        else:
            fn()

    def servable(self):
        """The layout (for a notebook cell, or ``pn.serve``)."""
        return self.layout

    # --- reading the controls ----------------------------------------------------
    def read(self) -> Setting:
        """The Setting of the controls; ValueError (what cannot be read)
        or what the core raises (a DesignError naming the rule)."""
        errors = (
            self.design.errors() + self.drive.errors() + self.run.errors() + self.limits.errors()
        )
        if errors:
            raise ValueError("; ".join(errors))
        kind, fields = self.drive.values()
        t_limit, dt = self.run.t_limit.value, self.run.dt.value
        assert t_limit is not None and dt is not None  # else an error of run.errors()
        return make_setting(
            self.design.values(),
            kind,
            fields,
            self.run.cylinder.value,
            self.run.impact.value,
            t_limit=t_limit,
            dt=dt,
            limits=self.limits.values(),
        )

    # --- one design ----------------------------------------------------------------
    def changed(self) -> None:
        """A control changed: recompute (newest change wins)."""
        self._gen += 1
        try:
            setting = self.read()
        except (ValueError, TypeError) as exc:
            self._refused_gen = self._gen  # results of earlier changes must not hide it
            self._refused(exc)
            return
        args = (setting, self._theta(), self.map_x.value, self.map_y.value, self._gen)
        try:
            asyncio.get_running_loop()
        except RuntimeError:  # no loop (a script, a test): the work done now
            asyncio.run(self._design_task.request(*args))
        else:  # on the loop (a server, a notebook): the work starts in the pool now
            self._design_task.submit(*args)

    def redraw(self) -> None:
        """The crank angle changed: move the drawing's moving glyphs (one
        ``kinematics`` call and the glyphs' columns, on the event loop: about
        2 ms)."""
        frame = self.drawing.frame
        if frame is None or self.evaluation is None or not self.evaluation.ok:
            return
        try:
            pic = drawing.pose(frame, mechanism_points(frame.p, self._theta()))
        except (ValueError, TypeError) as exc:
            self.drawing_note.object = f"*drawing: {problem(exc)[0]}*"
            return
        self.drawing.show(pic)

    def _theta(self) -> float:
        return math.radians(float(self.theta.value))

    def _spawn(self, coro) -> None:
        """Run ``coro`` on the running loop (kept referenced until done);
        without one (constructed outside a server or notebook), now."""
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            asyncio.run(coro)
            return
        task = loop.create_task(coro)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)

    def _compute(self, setting: Setting, theta: float, mx: str, my: str, gen: int = 0):
        ev = evaluate(setting)
        grid = self._kinematic_grid(setting.params, mx, my) if mx != my else None
        pic = self._draw(setting.params, theta) if ev.ok else (None, "")
        return setting, ev, grid, pic, gen

    def _kinematic_grid(self, p: Params, mx: str, my: str):
        """The kinematic dwell map over ``mx`` × ``my`` around ``p``: the
        last one computed (the same object) when its inputs are the same.
        The map sets ``mx`` and ``my`` itself, so it depends on ``p`` only
        through the other fields and the two ranges (a stop's range comes
        from l1, l2, l3, ls; another field's from its value): a change of d
        on the d × e map moves only the design's marker on it."""
        xv, yv = default_range(mx, p, MAP_POINTS), default_range(my, p, MAP_POINTS)
        rest = tuple((k, v) for k, v in p.to_dict().items() if k not in (mx, my))
        key = (mx, my, xv.tobytes(), yv.tobytes(), rest)
        last = self._grid  # one _compute at a time (Latest): no race
        if last is not None and last[0] == key:
            return last[1]
        grid = kinematic_grid(p, mx, my, xv, yv)
        self._grid = (key, grid)
        return grid

    def _draw(self, p: Params, theta: float):
        """(the drawing's :class:`~.drawing.Picture`, a note) for ``p`` at
        ``theta``: the glyphs' data, computed with the metrics."""
        try:
            return drawing.picture(p, theta), ""
        except (ValueError, TypeError) as exc:
            return None, f"*drawing: {problem(exc)[0]}*"

    def _drawing_png(self):
        """The download: ``charts.mechanism`` (matplotlib, all dimensions)
        rendered on demand for the design and crank angle shown."""
        if self.setting is None or self.evaluation is None or not self.evaluation.ok:
            return None
        return io.BytesIO(drawing_png(self.setting.params, self._theta(), 8.6, 5.0))

    def _show(self, result) -> None:
        setting, ev, grid, (pic, note), gen = result
        if gen < self._refused_gen:  # a later change was refused: its message stays
            return
        self.setting, self.evaluation = setting, ev
        if not ev.ok:
            self._refused_text(ev.problem, ev.rule)
        else:
            self.message.visible = False
            self.message.object = ""
            self._message_source = ""
            for c in self.design.fields.values():  # accepted: a typed value may widen its slider
                c.accept()
            drive = type(setting.drive).__name__
            # (the time it took is under the metrics: this line changes only with
            # what it names, and a change of d sends nothing for it)
            self.status.object = (
                f"**{drive}**, {setting.options.cylinder} cylinder, {setting.options.impact} "
                f"impacts — {'settled' if ev.settled else 'not settled'}"
            )
            self.series.update(ev)
            self.loads.update(ev)
            if pic is not None:
                self.drawing.show(pic)
                if pic.theta != self._theta():  # the angle moved while it was computed
                    self.redraw()
            self.drawing_note.object = note
        self.metrics.object = metrics_html(ev)
        if grid is not None:
            p = setting.params
            design = (
                float(shown_values(grid.x, getattr(p, grid.x))),
                float(shown_values(grid.y, getattr(p, grid.y))),
            )
            which = self.map_which.value
            shown = self._map_shown
            if shown is not None and shown[0] is grid and shown[1] == which:
                self.map.mark(design)  # the same map: only the design moves on it
            else:
                xv, yv = shown_values(grid.x, grid.xv), shown_values(grid.y, grid.yv)
                z, title = kinematic_z(grid, which)
                codes = self.map.update(xv, yv, z, grid.status, grid.x, grid.y, title, design)
                self.map_legend.object = rules_legend(codes)
                self._map_shown = (grid, which)
        self._mark_sweep_design()

    def _refused(self, exc: BaseException) -> None:
        text, rule = problem(exc)
        self._refused_text(text, rule)

    def _refused_text(self, text: str | None, rule) -> None:
        self._message_source = ""  # about the design: only a computed design clears it
        body = html.escape(text or "refused")
        if rule is not None:
            body += (
                f"<br><b>rule {rule.code} ({html.escape(rule.name.replace('_', ' '))})</b>: "
                f"requires {html.escape(rule.condition)} — {html.escape(rule.text)}"
            )
        self.message.object = f"<p>{body}</p>"
        self.message.visible = True
        self.status.object = "*the views show the last design that could be computed*"
        self.metrics.object = metrics_html(Evaluation(problem=body))

    def _spring_used(self) -> None:
        """k is the spring's stiffness: the pneumatic cylinder has no spring,
        so its control is disabled, and says why, while that model is chosen."""
        pneumatic = self.run.cylinder.value == "pneumatic"
        self.design.fields["k"].set_disabled(
            pneumatic, "k [N/m]: not used by the pneumatic cylinder"
        )

    def _failed(self, message: str, source: str = "") -> None:
        """Show ``message``; ``source`` ("find": find the stops) lets a change
        of what it was about clear it (:meth:`_targets_changed`)."""
        self.message.object = f"<p>{html.escape(message)}</p>"
        self.message.visible = True
        self._message_source = source

    def _targets_changed(self) -> None:
        """The wanted dwell times changed: an error of "find the stops" about
        the old ones is stale (the next click says what holds now)."""
        if getattr(self, "_message_source", "") == "find":
            self.message.visible = False
            self.message.object = ""
            self._message_source = ""

    # --- the map ---------------------------------------------------------------------
    def _tapped(self, event) -> None:
        """A tap on a map: move the design to that point, on the axes the map
        shows (not the dropdowns, which may have changed since); nothing on a
        map that shows nothing yet (no sweep run)."""
        axes = self._shown_axes(event.model)
        if axes is None or event.x is None or event.y is None:
            return
        x, y = axes
        fx, fy = units.factor(PARAMS[x].unit), units.factor(PARAMS[y].unit)
        self.design.fields[x].set(float(event.x) / fx)
        self.design.fields[y].set(float(event.y) / fy)

    def _shown_axes(self, figure) -> tuple[str, str] | None:
        """(x, y) parameters of what the map ``figure`` shows now, or None."""
        if figure is self.map.figure:
            return None if self._map_shown is None else (self._map_shown[0].x, self._map_shown[0].y)
        if self.sweep_ds is None:
            return None
        x, y = (str(d) for d in self.sweep_ds["status"].dims)
        return x, y

    # --- find the stops --------------------------------------------------------------
    def _find_clicked(self, event) -> None:
        errs = [c.error for c in (self.target_right, self.target_left) if c.error]
        tr, tl = self.target_right.value, self.target_left.value
        if errs or tr is None or tl is None:
            self._failed("; ".join(errs) or "give both wanted dwell times [ms]", "find")
            return
        try:
            setting = self.read()
        except (ValueError, TypeError) as exc:
            self._refused(exc)
            return
        self.find.loading = True
        self._spawn(self._find(setting, tr, tl))

    async def _find(self, setting: Setting, tr: float, tl: float) -> None:
        loop = asyncio.get_running_loop()
        try:
            d, e = await loop.run_in_executor(self.pool, find_stops, setting, tr, tl)
        except (ValueError, TypeError) as exc:
            self._later(self._found)(None, f"find the stops: {problem(exc)[0]}")
        else:
            self._later(self._found)((d, e), None)

    def _found(self, stops, message) -> None:
        self.find.loading = False
        if stops is None:
            self._failed(message, "find")
            return
        self.design.fields["d"].set(stops[0])
        self.design.fields["e"].set(stops[1])

    # --- sweep -----------------------------------------------------------------------
    def _sweep_clicked(self, event) -> None:
        try:
            setting = self.read()
            x, y = self.sweep_x.value, self.sweep_y.value
            # (panel types the inputs' values as optional; these have values)
            span = float(self.sweep_span.value) / 100.0  # type: ignore[arg-type]
            n = int(self.sweep_n.value)  # type: ignore[arg-type]
            xv = around(getattr(setting.params, x), span, n)
            yv = around(getattr(setting.params, y), span, n)
        except (ValueError, TypeError) as exc:
            self.sweep_status.object = f"**cannot sweep**: {problem(exc)[0]}"
            return
        self.sweep_button.disabled = True
        self.sweep_progress.visible = True
        self.sweep_progress.value = 0
        self.sweep_status.object = f"running {n * n} designs ..."
        self._spawn(self._sweep(setting, x, y, xv, yv))

    async def _sweep(self, setting: Setting, x: str, y: str, xv, yv) -> None:
        loop = asyncio.get_running_loop()
        progress = self._later(self._sweep_progress)  # called in the worker thread
        t0 = loop.time()
        try:
            ds, unsettled = await loop.run_in_executor(
                self.pool, sweep_around, setting, x, y, xv, yv, progress
            )
        except (ValueError, TypeError) as exc:
            self._later(self._swept)(None, f"**cannot sweep**: {problem(exc)[0]}")
            return
        status = ds["status"].values
        no_rev = int((status == NO_REVOLUTION).sum())
        bad = int((status != 0).sum()) - no_rev
        text = (
            f"{ds.sizes[x] * ds.sizes[y]} designs in {loop.time() - t0:.2f} s"
            f" — {bad} infeasible, {unsettled} not settled within the time limit"
            + (f", {no_rev} without a complete revolution" if no_rev else "")
        )
        why = sweep_diagnosis(ds, setting)
        if why is not None:
            text += f"<br>**{why}**"
        self._later(self._swept)((ds, setting), text)

    def _swept(self, result, text: str) -> None:
        self.sweep_button.disabled = False
        self.sweep_status.object = text
        if result is None:
            return
        self.sweep_ds, self._sweep_setting = result
        self.download_nc.disabled = False
        self.download_csv.disabled = False
        self._show_sweep()

    def _sweep_progress(self, done: int, total: int) -> None:
        self.sweep_progress.value = int(round(100 * done / max(1, total)))

    def _show_sweep(self) -> None:
        ds = self.sweep_ds
        if ds is None:
            return
        x, y = (str(d) for d in ds["status"].dims)
        metric = self.sweep_metric.value
        sub = ds.transpose(y, x)
        xv, yv = shown_values(x, ds[x].values), shown_values(y, ds[y].values)
        z = sub[metric].values * units.factor(METRICS[metric].unit)
        status = sub["status"].values
        p = self._sweep_setting.params
        codes = self.sweep_map.update(
            xv,
            yv,
            z,
            status,
            x,
            y,
            metric_text(metric),
            (float(shown_values(x, getattr(p, x))), float(shown_values(y, getattr(p, y)))),
        )
        tf = units.factor("s")
        for colour, name, target in (
            ("white", "dwell_right", self.target_right.value),
            ("red", "dwell_left", self.target_left.value),
        ):
            zz = sub[name].values * tf
            self.sweep_map.contours(colour, xv, yv, zz, None if target is None else target * tf)
        self.sweep_legend.object = (
            "contours: <b style='color:#888'>white</b> the wanted right dwell, "
            "<b style='color:red'>red</b> the wanted left dwell (simulated); where they cross, "
            "both hold<br>" + rules_legend(codes)
        )
        self._mark_sweep_design()

    def _mark_sweep_design(self) -> None:
        ds = self.sweep_ds
        if ds is None or self.setting is None:
            return
        x, y = (str(d) for d in ds["status"].dims)
        p = self.setting.params
        self.sweep_map.mark(
            (float(shown_values(x, getattr(p, x))), float(shown_values(y, getattr(p, y))))
        )

    def _netcdf(self):
        return io.BytesIO(sweep_netcdf(self.sweep_ds)) if self.sweep_ds is not None else None

    def _csv(self):
        return io.BytesIO(sweep_csv(self.sweep_ds)) if self.sweep_ds is not None else None


def explore(p: Params | None = None):
    """The design explorer for ``p`` (default: the paper's design) as a
    Panel layout: shown inline in Jupyter (after ``pn.extension()``), or
    served with ``islider explore``. Every number comes from the Rust
    core; a change of a control recomputes the design in a worker thread."""
    pn.extension()
    return Explorer(p).layout


def free_port(address: str = "127.0.0.1") -> int:
    """A TCP port free on ``address`` now (the OS's choice)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((address, 0))
        return int(s.getsockname()[1])


def serve(
    port: int = 0,
    address: str = "127.0.0.1",
    show: bool = True,
    p: Params | None = None,
    threaded: bool = False,
    allow_hosts: list[str] | tuple[str, ...] = (),
):
    """Serve the explorer on ``address``:``port`` (localhost unless told
    otherwise; port 0: a free one). It answers only requests that name it:
    the ``Host`` header ``localhost``, ``127.0.0.1`` or ``address`` at
    ``port``, or one of ``allow_hosts`` (``name`` or ``name:port``), or,
    bound to ``0.0.0.0``, any IP address at ``port``; an ``Origin`` header,
    if sent, the same host or one of those. Anything else gets 403 before
    Bokeh or Panel see it (:mod:`~islider_rs.explorer.hosts`). ``threaded``:
    in a background thread, listening when this returns (the thread:
    ``.stop()``, ``.url``), else blocks until interrupted."""
    if not isinstance(port, int) or isinstance(port, bool) or not 0 <= port <= 65535:
        raise ValueError(f"port={port!r} must be an integer from 0 to 65535")
    if isinstance(allow_hosts, str):
        raise TypeError(f"allow_hosts={allow_hosts!r} must be a list of host names, not a string")
    port = port or free_port(address)
    allowed = Allowed(address, port, tuple(allow_hosts))

    def make(loop):
        return _guarded_server(p, address, port, allowed, show, loop)

    if threaded:
        host = (
            "127.0.0.1" if address in WILDCARDS else f"[{address}]" if ":" in address else address
        )
        served = Served(make, f"http://{host}:{port}/")
        served.start()
        served.ready.wait()
        if served.error is not None:
            served.join()
            raise served.error
        return served
    loop = IOLoop(make_current=False)
    server = make(loop)
    try:
        server.start()
        loop.start()  # until Ctrl-C (Panel's SIGINT handler stops the loop)
    finally:
        server.stop()
        loop.close()
    return server


def _guarded_server(p, address, port, allowed, show, loop):
    """Panel's Bokeh server for the explorer, bound and not yet started,
    its tornado application refusing the hosts ``allowed`` does not allow."""
    server = pn.serve(
        {"/": lambda: Explorer(p).layout},
        port=port,
        address=address,
        websocket_origin=allowed.origins(),
        show=show,
        title="islider explorer",
        start=False,
        loop=loop,
        verbose=False,
    )
    app = getattr(server, "_tornado", None)  # the Bokeh server's tornado application
    if not isinstance(app, TornadoApplication):
        server.stop()
        raise RuntimeError(
            "cannot check the Host of requests: this Bokeh server has no tornado application "
            "(_tornado); not serving"
        )
    refuse_other_hosts(app, allowed)
    return server


class Served(threading.Thread):
    """The explorer served in a background thread (``serve(threaded=True)``):
    listening once ``ready`` is set (``error``: why it could not start);
    ``stop()`` ends it (then ``join()``)."""

    def __init__(self, make, url: str):
        super().__init__(name="islider-explorer", daemon=True)
        self._make = make
        self.url = url
        self.ready = threading.Event()
        self.error: BaseException | None = None
        self.server = None

    def run(self) -> None:
        loop = IOLoop(make_current=False)
        try:
            server = self._make(loop)
        except BaseException as exc:  # handed to serve(), which raises it
            self.error = exc
            self.ready.set()
            loop.close()
            return
        self.server = server
        try:
            server.start()
            self.ready.set()
            loop.start()
        except BaseException as exc:
            self.error = exc
            raise
        finally:
            self.ready.set()
            server.stop()
            loop.close()

    def stop(self) -> None:
        if self.server is not None and self.is_alive():
            self.server.io_loop.add_callback(self._shutdown)

    async def _shutdown(self) -> None:
        here = asyncio.current_task()
        tasks = [t for t in asyncio.all_tasks() if t is not here]
        for task in tasks:
            task.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        assert self.server is not None
        self.server.io_loop.stop()


__all__ = ["Explorer", "Served", "explore", "free_port", "serve"]
