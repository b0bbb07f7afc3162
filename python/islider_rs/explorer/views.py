"""The explorer's views: Bokeh figures that are built once and updated in
place (the kinematic dwell map, the settled revolution's time series, the
sweep map with the target contours), the metrics table (HTML), and the
mechanism drawing as a PNG (``charts.mechanism``: the download; the page
draws it with Bokeh glyphs, drawing.py). Words and units come from the core's tables through
:mod:`islider_rs.charts.labels` and :mod:`islider_rs.display`.
"""

from __future__ import annotations

import html
import io
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from bokeh.core.properties import field
from bokeh.models import ColumnDataSource, LinearColorMapper, Range1d
from bokeh.models.annotations.labels import Label
from bokeh.models.annotations.legends import ColorBar
from bokeh.palettes import Viridis256
from bokeh.plotting import figure

from .. import display as units
from .._params import Params
from .._vocab import CHANNELS, METRICS, MOTOR_LIMITS, PARAMS
from ..charts.labels import rule_labels
from ..charts.mechanism import STAGE_COLOURS  # one palette: the drawing, the traces, here
from .state import Evaluation, Grid

# the infeasible regions, one colour per rule present (grey to brown)
#: The infeasible regions' colours, one per rule present: far apart from each
#: other and from viridis's data colours (greys, brown, pink, salmon).
_RULE_COLOURS = ("#9e9e9e", "#6d4c41", "#f06292", "#303030", "#ffab91", "#e0e0e0")
_STAGE_TEXT = {1: "stage 1: at the right stop", 2: "stage 2: at the left stop", 3: "stage 3: free"}

#: The metrics in the table, in groups.
METRIC_GROUPS: dict[str, Sequence[str]] = {
    "dwell": ("dwell_right", "dwell_left", "period", "omega_mean", "omega_fluctuation"),
    "motor": (
        "torque_peak",
        "torque_rms",
        "current_peak",
        "current_rms",
        "torque_peak_run",
        "current_peak_run",
        "speed_peak",
        "regen_energy",
        "inertia_ratio",
    ),
    "stops": (
        "hit_speed_right",
        "hit_speed_left",
        "hit_impulse_right",
        "hit_impulse_left",
        "hit_loss_right",
        "hit_loss_left",
    ),
    "loads": (
        "load_peak_O",
        "load_peak_A",
        "load_peak_D",
        "cyl_force_max",
        "cyl_force_min",
        "cyl_force_free_max",
        "stop_force_min_right",
        "stop_force_min_left",
        "guide_force_peak",
        "stage_model_holds",
    ),
    "run": ("settled", "t_speed_2pct", "revolutions"),
}


def axis_text(name: str) -> str:
    """'right stop d [mm]': a Params field in its shown unit."""
    f = PARAMS[name]
    return f"{f.long_name} {name} [{units.unit_text(units.shown_unit(f.unit))}]"


def metric_text(name: str) -> str:
    m = METRICS[name]
    return f"{m.long_name} [{units.unit_text(units.shown_unit(m.unit))}]"


def _image_source() -> ColumnDataSource:
    return ColumnDataSource(
        {
            "z": [np.full((2, 2), np.nan)],  # nothing shown before the first map (no fake)
            "bad": [np.full((2, 2), np.nan)],
            "x0": [0.0],
            "y0": [0.0],
            "dw": [1.0],
            "dh": [1.0],
        }
    )


def _image_data(xv, yv, z, status) -> tuple[dict, list[int]]:
    """Image columns (shown units): z where feasible, the rule index where not."""
    codes = sorted(int(c) for c in np.unique(status) if c > 0)
    bad = np.full(status.shape, np.nan)
    for i, c in enumerate(codes):
        bad[status == c] = i
    dx = (xv[-1] - xv[0]) / max(1, xv.size - 1)
    dy = (yv[-1] - yv[0]) / max(1, yv.size - 1)
    data = {
        "z": [np.where(status == 0, z, np.nan)],
        "bad": [bad],
        "x0": [xv[0] - dx / 2],
        "y0": [yv[0] - dy / 2],
        "dw": [xv[-1] - xv[0] + dx],
        "dh": [yv[-1] - yv[0] + dy],
    }
    return data, codes


def rules_legend(codes: Sequence[int]) -> str:
    """HTML: a colour swatch and the rule broken, for each infeasible region."""
    items = []
    for i, c in enumerate(codes):
        short, long = rule_labels(c)
        colour = _RULE_COLOURS[i % len(_RULE_COLOURS)]
        items.append(
            f'<span style="display:inline-block;width:12px;height:12px;background:{colour};'
            f'margin-right:4px;vertical-align:middle"></span>'
            f"infeasible: {html.escape(short)} ({html.escape(long)})"
        )
    return "<br>".join(items) if items else "every design shown is feasible"


class MapView:
    """A map over two Params fields: an image of a quantity, the infeasible
    regions coloured by the rule they break, contour lines, the design
    marked. ``figure`` takes taps (the app moves the design there)."""

    def __init__(
        self,
        title: str,
        width: int = 520,
        height: int = 430,
        css: str = "",
        max_width: int | None = None,
    ) -> None:
        """``width`` [px] fixed, or with ``max_width`` [px] the least width of
        a map that stretches (its height fixed) up to max_width."""
        self.source = _image_source()
        self.mapper = LinearColorMapper(palette=Viridis256, nan_color="rgba(0,0,0,0)")
        self.rule_mapper = LinearColorMapper(
            palette=list(_RULE_COLOURS[:1]), low=-0.5, high=0.5, nan_color="rgba(0,0,0,0)"
        )
        self.lines = {colour: ColumnDataSource({"xs": [], "ys": []}) for colour in ("white", "red")}
        stretch: dict[str, Any] = (
            {"width": width}
            if max_width is None
            else {"sizing_mode": "stretch_width", "min_width": width, "max_width": max_width}
        )
        fig = figure(
            **stretch,
            height=height,
            title=title,
            tools="tap,pan,wheel_zoom,box_zoom,reset,save",
            toolbar_location="above",
            x_range=Range1d(start=0, end=1),
            y_range=Range1d(start=0, end=1),
        )
        fig.image(
            image="z",
            x="x0",
            y="y0",
            dw="dw",
            dh="dh",
            source=self.source,
            color_mapper=self.mapper,
        )
        fig.image(
            image="bad",
            x="x0",
            y="y0",
            dw="dw",
            dh="dh",
            source=self.source,
            color_mapper=self.rule_mapper,
        )
        for colour, src in self.lines.items():
            fig.multi_line(xs="xs", ys="ys", source=src, line_color=colour, line_width=2)
        # the design: a star drawn as text in a Label on the overlay level, which
        # the page repaints alone when only the design moves (a glyph there would
        # not be clipped to the frame; an annotation is)
        self.marker = Label(
            x=0.0,
            y=0.0,
            text="★",
            text_color="red",
            text_font_size="26px",
            text_align="center",
            text_baseline="middle",
            text_outline_color="white",
            text_outline_width=1.5,
            level="overlay",
        )
        fig.add_layout(self.marker)
        self.colorbar = ColorBar(color_mapper=self.mapper, title="", width=12)
        fig.add_layout(self.colorbar, "right")
        # (bokeh types figure.title as Title | str | None; a figure has a Title)
        fig.title.text_font_size = "11pt"  # type: ignore[union-attr]
        fig.grid.visible = False  # the images cover the whole frame: nothing to paint
        if css:
            fig.css_classes = [css]  # (the page's handle on it: the browser tests)
        self.figure = fig

    def update(self, xv, yv, z, status, x_name, y_name, z_title, design) -> list[int]:
        """Show z (shown units) over xv × yv (shown units); returns the rule
        codes present."""
        data, codes = _image_data(xv, yv, z, status)
        self.source.data = data
        finite = z[np.isfinite(z) & (status == 0)]
        if finite.size:
            lo, hi = float(finite.min()), float(finite.max())
            if hi == lo:
                hi = lo + 1e-9 * max(1.0, abs(lo))
            self.mapper.update(low=lo, high=hi)
        self.rule_mapper.update(
            palette=[_RULE_COLOURS[i % len(_RULE_COLOURS)] for i in range(max(1, len(codes)))],
            low=-0.5,
            high=max(1, len(codes)) - 0.5,
        )
        self.colorbar.title = z_title
        self.figure.x_range.update(start=data["x0"][0], end=data["x0"][0] + data["dw"][0])
        self.figure.y_range.update(start=data["y0"][0], end=data["y0"][0] + data["dh"][0])
        self.figure.xaxis.axis_label = axis_text(x_name)
        self.figure.yaxis.axis_label = axis_text(y_name)
        self.mark(design)
        return codes

    def mark(self, design) -> None:
        """Mark the design (x, y in shown units) on the map."""
        self.marker.update(x=float(design[0]), y=float(design[1]))

    def contours(self, colour: str, xv, yv, z, level: float | None) -> None:
        """The contour of z = level (NaN where no value) as lines."""
        xs, ys = [], []
        if level is not None and math.isfinite(level) and np.isfinite(z).sum() >= 4:
            import contourpy

            gen = contourpy.contour_generator(xv, yv, np.ma.masked_invalid(z))
            for line in gen.lines(level):  # (N, 2) points each (line type Separate)
                pts = np.asarray(line)
                xs.append(pts[:, 0].tolist())
                ys.append(pts[:, 1].tolist())
        self.lines[colour].data = {"xs": xs, "ys": ys}


def kinematic_z(grid: Grid, which: str) -> tuple[np.ndarray, str]:
    """The dwell angle in degrees (right: 2 θ1, left: θ3 − θ2) and its title."""
    if which == "dwell_left":
        return np.degrees(grid.left), "dwell angle at the left stop θ3 − θ2 [deg]"
    return np.degrees(grid.right), "dwell angle at the right stop 2θ1 [deg]"


def shown_values(name: str, values) -> np.ndarray:
    return np.asarray(values, dtype=float) * units.factor(PARAMS[name].unit)


class SeriesView:
    """The reported (settled) revolution: θ̇, current, x_D against time,
    stages shaded."""

    def __init__(
        self, names: Sequence[str], width: int = 380, height: int = 150, name: str | None = None
    ) -> None:
        """Plots at least ``width`` [px] wide, stretched to the width of their
        column (their height fixed, ``height`` [px])."""
        self.names = tuple(names)
        # ``name``: the data source's Bokeh name (the page finds it by it)
        self.source = ColumnDataSource({"t": [], **{n: [] for n in self.names}}, name=name)
        self.stages = ColumnDataSource({"left": [], "right": [], "colour": [], "label": []})
        self.figures = []
        x_range = Range1d(start=0, end=1)
        for i, n in enumerate(self.names):
            c = CHANNELS[n]
            unit = units.unit_text(units.shown_unit(c.unit))
            fig = figure(
                sizing_mode="stretch_width",  # (a fixed height: stretching never collapses it)
                min_width=width,
                height=height + (30 if i == len(self.names) - 1 else 0),
                x_range=x_range,
                y_range=Range1d(start=0, end=1),
                tools="xpan,xwheel_zoom,reset",
                toolbar_location=None,
                min_border_left=80,  # the three plots' axes aligned, no label clipped
                css_classes=[f"isl-series-{n}"],  # (the page's handle on it: the browser tests)
            )
            shade: dict[str, Any] = dict(
                left="left",
                right="right",
                bottom=-1e9,
                top=1e9,
                source=self.stages,
                fill_color=field("colour"),
                line_alpha=0,
                fill_alpha=0.8,
            )
            if i == 0:
                shade["legend_field"] = "label"
            fig.quad(**shade)
            fig.line("t", n, source=self.source, line_width=1.5, color="#1f4e79")
            fig.yaxis.axis_label = f"{c.long_name} [{unit}]"
            # small enough that the longest label fits the plot's height
            fig.yaxis.axis_label_text_font_size = "8pt"
            if i < len(self.names) - 1:
                fig.xaxis.major_label_text_font_size = "0pt"
            else:
                fig.xaxis.axis_label = "time in the settled revolution [ms]"
            self.figures.append(fig)
        leg = self.figures[0].legend[0]
        leg.orientation = "horizontal"
        leg.label_text_font_size = "8pt"
        leg.border_line_alpha = 0
        leg.padding = 2  # type: ignore[assignment]  # (bokeh types it as the Property)
        self.figures[0].add_layout(leg, "above")  # above the plot: it hides no curve
        self.x_range = x_range

    def update(self, ev: Evaluation) -> None:
        s = ev.series
        if not s or s["t"].size < 2:
            self.source.data = {"t": [], **{n: [] for n in self.names}}
            self.stages.data = {"left": [], "right": [], "colour": [], "label": []}
            return
        t = (s["t"] - s["t"][0]) * 1e3
        data = {"t": t}
        for n in self.names:
            data[n] = units.to_shown(np.asarray(s[n]), CHANNELS[n].unit)
        self.source.data = data
        stage = np.asarray(s["stage"])
        cut = np.flatnonzero(np.diff(stage)) + 1
        starts = np.concatenate(([0], cut))
        ends = np.concatenate((cut, [stage.size - 1]))
        cols: dict[str, list] = {"left": [], "right": [], "colour": [], "label": []}
        for a, b in zip(starts, ends, strict=True):
            st = int(stage[a])
            cols["left"].append(float(t[a]))
            cols["right"].append(float(t[b]))
            cols["colour"].append(STAGE_COLOURS.get(st, "#ffffff"))
            cols["label"].append(_STAGE_TEXT.get(st, f"stage {st}"))  # one legend entry each
        self.stages.data = cols
        self.x_range.update(start=float(t[0]), end=float(t[-1]))
        for fig, n in zip(self.figures, self.names, strict=True):
            v = np.asarray(data[n])
            lo, hi = float(np.nanmin(v)), float(np.nanmax(v))
            pad = 0.08 * (hi - lo) if hi > lo else max(1e-6, 0.05 * abs(hi) + 1e-6)
            fig.y_range.update(start=lo - pad, end=hi + pad)


def _cell(name: str, value: float) -> str:
    unit = METRICS[name].unit
    if name == "settled":
        text = "yes" if value == 1.0 else "no"
    elif name == "stage_model_holds":
        # the two conditions of docs/model.md §10 (the second: the pressure cylinder)
        text = {1.0: "yes", 0.0: "NO: a stop would have to pull, or the cylinder give way"}.get(
            value, "—"
        )
    elif name == "revolutions":
        text = "—" if not math.isfinite(value) else f"{value:.0f}"
    else:
        text = units.show(value, unit, digits=6)
    return f'<td class="isl-value" id="m-{name}">{html.escape(text)}</td>'


def metrics_html(ev: Evaluation) -> str:
    """The settled metrics and the motor limits' utilisation as an HTML table."""
    if not ev.ok:
        return "<p><em>no metrics: the design is refused (see above)</em></p>"
    rows = []
    for group, names in METRIC_GROUPS.items():
        rows.append(f'<tr><th colspan="2" class="isl-group">{group}</th></tr>')
        for n in names:
            if n in ev.metrics:
                rows.append(
                    f"<tr><td>{html.escape(metric_text(n))}</td>{_cell(n, ev.metrics[n])}</tr>"
                )
    if ev.utilisation:
        rows.append(
            '<tr><th colspan="2" class="isl-group">motor limits used (demand / limit, '
            "at most 1 passes)</th></tr>"
        )
        for lim in MOTOR_LIMITS:
            key = f"utilisation_{lim}"
            if key not in ev.utilisation:
                continue
            v = float(ev.utilisation[key])
            over = math.isfinite(v) and v > 1.0
            style = ' style="color:#b00020;font-weight:bold"' if over else ""
            text = "—" if not math.isfinite(v) else f"{v:.3f}" + (" exceeded" if over else "")
            rows.append(
                f"<tr><td>{html.escape(lim.replace('_', ' '))} "
                f"({html.escape(MOTOR_LIMITS[lim].metric)})</td>"
                f'<td id="m-{key}"{style}>{text}</td></tr>'
            )
        ok = bool(ev.utilisation.get("ok"))
        no = "" if ok else ' style="color:#b00020;font-weight:bold"'
        verdict = "yes" if ok else "no"
        rows.append(f'<tr><td>motor big enough</td><td id="m-motor_ok"{no}>{verdict}</td></tr>')
    if ev.warning is not None:  # no revolution: the core's message and fix
        note = f'<p id="m-not-settled" style="color:#b00020">{html.escape(ev.warning)}</p>'
    elif ev.settled:
        note = ""
    else:
        note = (
            '<p id="m-not-settled" style="color:#b00020">not settled within the time limit: the '
            "metrics are the last complete revolution's; give a longer time limit</p>"
        )
    return (
        '<table class="isl-metrics" style="border-collapse:collapse;font-size:13px">'
        + "".join(rows)
        + "</table>"
        + note
        + f'<p style="color:#666;font-size:11px">computed in {ev.seconds * 1e3:.0f} ms</p>'
    )


def drawing_png(p: Params, theta: float, width_in: float = 5.2, height_in: float = 3.0) -> bytes:
    """The mechanism at crank angle ``theta`` [rad], drawn to scale by
    ``charts.mechanism``, as PNG bytes."""
    from matplotlib.figure import Figure

    from .. import charts

    fig = Figure(figsize=(width_in, height_in))  # a fixed layout: no layout solve per frame
    ax = fig.add_axes((0.01, 0.01, 0.98, 0.98))
    charts.mechanism(p, theta=theta, ax=ax)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=96)
    return buf.getvalue()
