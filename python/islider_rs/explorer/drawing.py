"""The explorer's mechanism drawing in native Bokeh glyphs, to scale in mm:
the frame pivot O with its ground symbol, the crank OA, the rods AB and
CD, the cylinder BC (body and rod, its current length x written beside
it), the slider D as a box on its guide, both stops at l1 + d and l1 + e,
the points labelled, l1, e, d and x_D dimensioned, the stages' sectors of
the crank circle with θ1…θ4, and the stage written and coloured in the
top-left corner (the colours of ``charts.mechanism``).

Every position comes from the core: the points are
:func:`~islider_rs.charts.linkage.mechanism_points` (``isl.kinematics``),
the cylinder's body and rod are sized from ``isl.kinematics`` over a
revolution and the sectors from ``isl.critical_angles``, as in
``charts.mechanism`` (the package's matplotlib drawing, which this follows
in look). Nothing here computes a motion.

    picture(p, theta)   the columns of every glyph for one design and angle
    pose(frame, pts)    the moving glyphs' columns for one pose (a scrub)
    MechanismView       the figure, built once; ``show`` replaces the data
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from bokeh.models import ColumnDataSource, HoverTool, Range1d
from bokeh.models.annotations.arrows import Arrow, VeeHead
from bokeh.models.annotations.labels import Label
from bokeh.plotting import figure

from .._api import critical_angles, kinematics
from .._params import Params
from ..charts.linkage import LinkagePoints, mechanism_points
from ..charts.mechanism import CRANK, CYLINDER, ROD, SLIDER, STAGE_COLOURS, STAGE_TEXT
from ..display import denoise

MM = 1e3  # the drawing's unit: mm per m
STOP = "#999999"  # charts.mechanism's grey "0.6"
#: The drawing area [px] (equal scales: the data ranges are fitted to it).
FRAME_WIDTH, FRAME_HEIGHT = 510, 330

#: The glyphs whose data are replaced per design (static) and per pose (moving).
STATIC = (
    "slide",
    "rail",
    "circle",
    "sectors",
    "rays",
    "pivot",
    "ground",
    "stops",
    "fixed_text",
    "dims",
    "dim_ext",
)
MOVING = (
    "links",
    "body",
    "piston",
    "slider",
    "joints",
    "names",
    "lengths",
    "x_dim",
    "xd_dim",
    "x_text",
    "xd_ext",
)


@dataclass(frozen=True)
class Frame:
    """One design's sizes in mm (what does not move with θ) and its
    static glyphs' columns."""

    p: Params
    big_l: float  # l2 + l3 + ls: the drawing's length scale
    sw: float  # slider block width, height
    sh: float
    rod_len: float  # the cylinder's rod (ends at C) and body (starts at B)
    body_len: float
    body_w: float
    dim_gap: float  # from the rods to the dimension of x
    y_dims: tuple[float, float, float]  # the dimension lines below the guide
    x_range: tuple[float, float]
    y_range: tuple[float, float]
    static: dict[str, dict]


@dataclass(frozen=True)
class Picture:
    """Everything the view shows for one design at one crank angle."""

    frame: Frame
    theta: float  # the crank angle [rad] drawn
    moving: dict[str, dict]
    info: str  # the stage box's text
    colour: str  # ... and its colour (the stage's)
    stage: int


def _fit(x0: float, x1: float, y0: float, y1: float) -> tuple[tuple, tuple]:
    """The ranges holding the box, widened so that one mm is as many pixels
    across as up (the drawing to scale)."""
    scale = max((x1 - x0) / FRAME_WIDTH, (y1 - y0) / FRAME_HEIGHT)
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    hw, hh = 0.5 * scale * FRAME_WIDTH, 0.5 * scale * FRAME_HEIGHT
    return (cx - hw, cx + hw), (cy - hh, cy + hh)


def frame(p: Params) -> Frame:
    """The static part of the drawing of ``p`` (DesignError if infeasible)."""
    big_l = (p.l2 + p.l3 + p.ls) * MM
    l1, cd, ce = p.l1 * MM, (p.l1 + p.d) * MM, (p.l1 + p.e) * MM
    sw, sh = 0.16 * big_l, 0.08 * big_l
    # the cylinder: the rod reaches into the body over the whole range of x (the core's)
    xs = kinematics(p, np.linspace(0.0, 2 * np.pi, 721))["x"] * MM
    x_lo, x_hi = float(xs.min()), float(xs.max())
    rod_len = 0.9 * x_lo
    body_len = float(np.clip(0.5 * (x_hi - rod_len + x_lo), 0.3 * x_lo, 0.95 * x_lo))
    y_rail, rail_h, stop_w = -sh / 2, 0.025 * big_l, 0.045 * big_l
    rx0, rx1 = ce - sw / 2 - stop_w, cd + sw / 2 + stop_w
    tri = 0.035 * big_l
    yg = -1.6 * tri

    t = np.degrees(critical_angles(p))
    spans = {1: [(t[3] - 360, t[0])], 2: [(t[1], t[2])], 3: [(t[0], t[1]), (t[2], t[3])]}
    sectors: dict[str, list] = {"start": [], "end": [], "colour": [], "r": []}
    for stage, pairs in spans.items():
        for a, b in pairs:
            sectors["start"].append(math.radians(a))
            sectors["end"].append(math.radians(b))
            sectors["colour"].append(STAGE_COLOURS[stage])
            sectors["r"].append(l1)
    rays: dict[str, list] = {"x1": [], "y1": [], "tx": [], "ty": [], "text": []}
    for i, a in enumerate(t, 1):
        rr, r = math.radians(a), math.radians(a + (12.0 if i in (1, 3) else -12.0))
        rays["x1"].append(l1 * math.cos(rr))
        rays["y1"].append(l1 * math.sin(rr))
        rays["tx"].append(0.8 * l1 * math.cos(r))
        rays["ty"].append(0.8 * l1 * math.sin(r))
        rays["text"].append(f"θ{i}")

    y0 = min(-l1, y_rail - rail_h) - 0.08 * big_l
    y_dims = (y0, y0 - 0.11 * big_l, y0 - 0.22 * big_l)
    _, y1, y2 = y_dims
    hatch = np.linspace(-1.6 * tri, 1.4 * tri, 6)
    static: dict[str, dict] = {
        "slide": {
            "x": [-l1 - 0.1 * big_l, cd + sw / 2 + stop_w + 0.1 * big_l],
            "y": [0.0, 0.0],
        },
        "rail": {"left": [rx0], "right": [rx1], "bottom": [y_rail - rail_h], "top": [y_rail]},
        "circle": {"x": [0.0], "y": [0.0], "r": [l1]},
        "sectors": sectors,
        "rays": rays,
        "pivot": {"x": [[0.0, -tri, tri]], "y": [[0.0, yg, yg]]},  # the frame pivot
        "ground": {  # the ground line under it and its hatching
            "xs": [[-1.6 * tri, 1.6 * tri], *[[h, h + 0.35 * tri] for h in hatch]],
            "ys": [[yg, yg], *[[yg - 0.45 * tri, yg] for _ in hatch]],
        },
        "stops": {  # their faces touch the slider block when D is at l1 + d, l1 + e
            "left": [cd + sw / 2, ce - sw / 2 - stop_w],
            "right": [cd + sw / 2 + stop_w, ce - sw / 2],
            "bottom": [y_rail - rail_h] * 2,
            "top": [y_rail + sh + 0.02 * big_l] * 2,
            "side": ["right", "left"],
        },
        "fixed_text": {
            "x": [-0.05 * big_l, cd, ce],
            "y": [0.045 * big_l, y_rail - rail_h - 0.015 * big_l, y_rail - rail_h - 0.015 * big_l],
            "text": ["O", "right\nstop", "left\nstop"],
            "align": ["center", "left", "right"],
            "baseline": ["middle", "top", "top"],
            "size": ["11pt", "8pt", "8pt"],
            "style": ["bold", "normal", "normal"],
        },
        "dims": {  # l1 from O, e and d from E; the extension lines dashed
            "x0": [0.0, l1, l1],
            "x1": [l1, ce, cd],
            "y": [y1, y1, y2],
            "tx": [0.5 * l1, 0.5 * (l1 + ce), 0.5 * (l1 + cd)],
            "ty": [y1 + 0.012 * big_l, y1 + 0.012 * big_l, y2 + 0.012 * big_l],
            "text": [
                f"l1 = {p.l1 * MM:.4g} mm",
                f"e = {p.e * MM:.4g} mm",
                f"d = {p.d * MM:.4g} mm",
            ],
        },
        "dim_ext": {
            "x": [0.0, l1, ce, cd],
            "top": [0.0, 0.0, y_rail - rail_h, y_rail - rail_h],
            "bottom": [y2 - 0.02 * big_l] * 4,
        },
    }
    xr, yr = _fit(
        -l1 - 0.14 * big_l,
        cd + sw / 2 + stop_w + 0.14 * big_l,
        y2 - 0.08 * big_l,
        l1 + 0.22 * big_l,
    )
    return Frame(
        p, big_l, sw, sh, rod_len, body_len, 0.065 * big_l, 0.07 * big_l, y_dims, xr, yr, static
    )


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.hypot(v[0], v[1]))
    return v / n if n > 0 else np.array([0.0, 1.0])


def pose(fr: Frame, pts: LinkagePoints) -> Picture:
    """The moving glyphs at one pose (``pts`` of one crank angle, in m)."""
    big_l, p = fr.big_l, fr.p
    A, B, C, D = (np.asarray(getattr(pts, n), dtype=float) * MM for n in ("A", "B", "C", "D"))
    phi, x, theta, stage = float(pts.phi), float(pts.x) * MM, float(pts.theta), int(pts.stage)
    u = np.array([np.cos(phi), -np.sin(phi)])  # from A to D, along the rods
    up = np.array([np.sin(phi), np.cos(phi)])  # normal to them, upwards
    piston = C - fr.rod_len * u
    b1 = B + fr.body_len * u
    half = 0.5 * fr.body_w * up
    body = np.array([B + half, b1 + half, b1 - half, B - half])
    pa, pb = piston + 0.42 * fr.body_w * up, piston - 0.42 * fr.body_w * up
    side = up if A[1] >= 0 else -up  # the labels on the side away from the crank pivot
    off = 0.055 * big_l
    n_a = np.array([-A[1], A[0]]) / max(float(np.hypot(*A)), 1e-300)
    if float(n_a @ u) > 0:  # the crank's name on the side away from the rod
        n_a = -n_a
    names = {
        "A": A + off * _unit(A),
        "B": B + 0.8 * off * side - off * u,
        "C": C + 0.8 * off * side + off * u,
        "D": D + np.array([0.0, fr.sh / 2 + 0.04 * big_l]),
        "E": np.array([p.l1 * MM, -0.05 * big_l if A[1] >= 0 else 0.05 * big_l]),
    }
    lengths = {
        "l1": (A / 2 + 0.045 * big_l * n_a, CRANK),
        "l2": ((A + B) / 2 + 0.04 * big_l * side, ROD),
        "l3": ((C + D) / 2 + 0.04 * big_l * side, ROD),
    }
    q0, q1 = B + fr.dim_gap * side, C + fr.dim_gap * side
    ls = p.ls * MM
    if abs(x - ls) <= 1e-9 * big_l:  # the free slide, or a critical angle
        x_text = f"x = ls = {ls:.4g} mm"
    else:
        x_text = f"x = {x:.4g} mm {'<' if stage == 1 else '>'} ls = {ls:.4g} mm"
    mid = 0.5 * (q0 + q1) + 0.035 * big_l * side
    y0 = fr.y_dims[0]
    xd = float(pts.xd) * MM
    moving: dict[str, dict] = {
        "links": {
            "xs": [[0.0, A[0]], [A[0], B[0]], [C[0], D[0]], [piston[0], C[0]]],
            "ys": [[0.0, A[1]], [A[1], B[1]], [C[1], D[1]], [piston[1], C[1]]],
            "colour": [CRANK, ROD, ROD, CYLINDER],
            "width": [5.0, 4.0, 4.0, 2.4],
            "name": ["OA", "AB", "CD", "piston rod"],
        },
        "body": {"x": [body[:, 0].tolist()], "y": [body[:, 1].tolist()]},
        "piston": {"x0": [pa[0]], "y0": [pa[1]], "x1": [pb[0]], "y1": [pb[1]]},
        "slider": {"x": [D[0]], "y": [D[1]], "w": [fr.sw], "h": [fr.sh]},
        "joints": {
            "x": [0.0, A[0], B[0], C[0], D[0], p.l1 * MM],
            "y": [0.0, A[1], B[1], C[1], D[1], 0.0],
            "name": ["O", "A", "B", "C", "D", "E"],
            "size": [9, 9, 9, 9, 9, 6],
        },
        "names": {
            "x": [v[0] for v in names.values()],
            "y": [v[1] for v in names.values()],
            "text": list(names),
        },
        "lengths": {
            "x": [v[0][0] for v in lengths.values()],
            "y": [v[0][1] for v in lengths.values()],
            "text": list(lengths),
            "colour": [v[1] for v in lengths.values()],
        },
        # the cylinder's length x beside it, x_D from O below the guide
        "x_dim": {"x0": [q0[0]], "y0": [q0[1]], "x1": [q1[0]], "y1": [q1[1]]},
        "xd_dim": {"x0": [0.0], "y0": [y0], "x1": [xd], "y1": [y0]},
        "xd_ext": {"x": [xd], "y0": [-fr.sh / 2], "y1": [y0 - 0.02 * big_l]},
        "x_text": {
            "x": [mid[0], 0.5 * xd],
            "y": [mid[1], y0 + 0.012 * big_l],
            "text": [x_text, f"x_D = {xd:.4g} mm (from O)"],
            "angle": [math.atan2(u[1], u[0]), 0.0],
            "colour": [CYLINDER, SLIDER],
            "baseline": ["middle", "bottom"],
        },
    }
    deg = math.degrees
    info = (
        f"{STAGE_TEXT.get(stage, f'stage {stage}')}\n"
        f"θ = {deg(theta % (2 * math.pi)):.4g}°,  φ = {denoise(deg(phi)):+.3g}°,  "
        f"x = {x:.4g} mm,  x_D = {xd:.4g} mm"
    )
    return Picture(fr, theta, moving, info, STAGE_COLOURS.get(stage, "#ffffff"), stage)


def picture(p: Params, theta: float) -> Picture:
    """The drawing of ``p`` at crank angle ``theta`` [rad] (DesignError if
    the design is infeasible)."""
    return pose(frame(p), mechanism_points(p, float(theta)))


def _same(a: dict | None, b: dict) -> bool:
    """Whether two sources' columns (lists of numbers or strings, maybe
    nested) hold the same values."""
    if a is None or a.keys() != b.keys():
        return False
    try:
        return all(bool(a[k] == b[k]) for k in b)
    except ValueError:  # an array among them: compare element by element
        return all(np.array_equal(np.asarray(a[k]), np.asarray(b[k])) for k in b)


class MechanismView:
    """The drawing's Bokeh figure (``figure``), built once; :meth:`show`
    replaces the data of its sources (a new design: all of them; a new
    crank angle: the moving ones only)."""

    def __init__(self) -> None:
        # every source with its columns from the start (empty until the first design)
        blank = picture(Params(), 0.0)
        columns = {**blank.frame.static, **blank.moving}
        self.sources = {
            n: ColumnDataSource({c: [] for c in columns[n]}, name=f"isl-mech-{n}")
            for n in STATIC + MOVING
        }
        self.frame: Frame | None = None
        self._shown: dict[str, dict] = {}  # the data each source was last given
        fig = figure(
            frame_width=FRAME_WIDTH,
            frame_height=FRAME_HEIGHT,
            x_range=Range1d(start=0, end=1),
            y_range=Range1d(start=0, end=1),
            tools="pan,wheel_zoom,reset,save",
            toolbar_location="above",
            min_border_left=4,  # (explicitly: Panel's theme sets wider ones)
            min_border_right=4,
            min_border_top=4,
            min_border_bottom=4,
            x_axis_type=None,
            y_axis_type=None,
            name="isl-mechanism",
            css_classes=["isl-drawing"],
        )
        fig.grid.visible = False
        fig.outline_line_color = "#cccccc"
        fig.toolbar.logo = None
        self._glyphs(fig)
        self.info = Label(
            x=6,
            y=FRAME_HEIGHT - 6,
            x_units="screen",
            y_units="screen",
            text="",
            text_font_size="9pt",
            text_baseline="top",
            background_fill_color="#ffffff",
            background_fill_alpha=0.95,
            border_line_color="#999999",
            padding=4,  # type: ignore[arg-type]  # bokeh types it as the Property
            border_radius=4,  # type: ignore[arg-type]  # bokeh types it as the Property
            name="isl-mech-info",
        )
        fig.add_layout(self.info)
        self.figure = fig

    def _glyphs(self, fig) -> None:
        s = self.sources
        dashed = dict(line_color="#999999", line_width=1)
        fig.wedge(
            x=0,
            y=0,
            radius="r",
            start_angle="start",
            end_angle="end",
            fill_color="colour",
            fill_alpha=0.55,
            line_alpha=0,
            source=s["sectors"],
        )
        fig.line("x", "y", source=s["slide"], line_dash="dashdot", **dashed)
        fig.circle(
            "x", "y", radius="r", source=s["circle"], fill_alpha=0, line_dash="dashed", **dashed
        )
        fig.segment(0, 0, "x1", "y1", source=s["rays"], line_color="#666666", line_dash="dotted")
        fig.text(
            "tx",
            "ty",
            "text",
            source=s["rays"],
            text_font_size="8pt",
            text_color="#404040",
            text_align="center",
            text_baseline="middle",
        )
        fig.quad(
            left="left",
            right="right",
            bottom="bottom",
            top="top",
            source=s["rail"],
            fill_color="#ebebeb",
            line_color="#4d4d4d",
            hatch_pattern="/",
            hatch_color="#808080",
            hatch_scale=6,
        )
        fig.patches("x", "y", source=s["pivot"], fill_color="#d9d9d9", line_color="black")
        fig.multi_line("xs", "ys", source=s["ground"], line_color="black", line_width=1.2)
        fig.quad(
            left="left",
            right="right",
            bottom="bottom",
            top="top",
            source=s["stops"],
            fill_color=STOP,
            line_color="black",
            hatch_pattern="x",
            hatch_color="#555555",
            hatch_scale=6,
        )
        fig.segment(
            "x",
            "top",
            "x",
            "bottom",
            source=s["dim_ext"],
            line_color="#737373",
            line_dash=[2, 2],
            line_width=0.8,
        )
        fig.add_layout(
            Arrow(
                x_start="x0",
                y_start="y",
                x_end="x1",
                y_end="y",
                source=s["dims"],
                start=VeeHead(size=7, fill_color="black"),
                end=VeeHead(size=7, fill_color="black"),
                line_width=1,  # type: ignore[call-arg]  # bokeh's stub lacks Arrow's line_*
            )
        )
        fig.text(
            "tx",
            "ty",
            "text",
            source=s["dims"],
            text_font_size="9pt",
            text_align="center",
            text_baseline="bottom",
        )
        fig.text(
            "x",
            "y",
            "text",
            source=s["fixed_text"],
            text_font_size="size",
            text_font_style="style",
            text_align="align",
            text_baseline="baseline",
            text_color="#333333",
        )
        # the moving parts, in drawing order
        fig.rect(
            "x",
            "y",
            "w",
            "h",
            source=s["slider"],
            fill_color="#cfe8cf",
            line_color=SLIDER,
            line_width=2,
        )
        fig.multi_line(
            "xs", "ys", source=s["links"], line_color="colour", line_width="width", line_cap="round"
        )
        fig.patches(
            "x",
            "y",
            source=s["body"],
            fill_color="#f6dcc2",
            fill_alpha=0.9,
            line_color=CYLINDER,
            line_width=1.6,
        )
        fig.segment("x0", "y0", "x1", "y1", source=s["piston"], line_color=CYLINDER, line_width=3)
        fig.segment(
            "x",
            "y0",
            "x",
            "y1",
            source=s["xd_ext"],
            line_color="#737373",
            line_dash=[2, 2],
            line_width=0.8,
        )
        joints = fig.scatter(
            "x",
            "y",
            source=s["joints"],
            size="size",
            fill_color="white",
            line_color="black",
            line_width=1.3,
        )
        for name, colour in (("x_dim", CYLINDER), ("xd_dim", SLIDER)):
            head: dict[str, Any] = dict(size=7, fill_color=colour, line_color=colour)
            fig.add_layout(
                Arrow(
                    x_start="x0",
                    y_start="y0",
                    x_end="x1",
                    y_end="y1",
                    source=s[name],
                    start=VeeHead(**head),
                    end=VeeHead(**head),
                    # (bokeh's stub lacks Arrow's line_* properties)
                    line_color=colour,  # type: ignore[call-arg]
                    line_width=1,
                )
            )
        fig.text(
            "x",
            "y",
            "text",
            source=s["x_text"],
            angle="angle",
            text_color="colour",
            text_font_size="8.5pt",
            text_align="center",
            text_baseline="baseline",
            background_fill_color="white",
            background_fill_alpha=0.75,
        )
        fig.text(
            "x",
            "y",
            "text",
            source=s["names"],
            text_font_size="11pt",
            text_font_style="bold",
            text_align="center",
            text_baseline="middle",
        )
        fig.text(
            "x",
            "y",
            "text",
            source=s["lengths"],
            text_font_size="9pt",
            text_font_style="italic",
            text_color="colour",
            text_align="center",
            text_baseline="middle",
        )
        fig.add_tools(
            HoverTool(
                renderers=[joints], tooltips=[("", "@name"), ("x, y [mm]", "@x{0.00}, @y{0.00}")]
            )
        )

    def show(self, pic: Picture) -> None:
        """Show ``pic``: its moving glyphs' data, and for a new design (a
        new :class:`Frame`) the static glyphs' and the ranges too."""
        if pic.frame is not self.frame:
            for name, data in pic.frame.static.items():
                self._set(name, data)
            (x0, x1), (y0, y1) = pic.frame.x_range, pic.frame.y_range
            self.figure.x_range.update(start=x0, end=x1, reset_start=x0, reset_end=x1)
            self.figure.y_range.update(start=y0, end=y1, reset_start=y0, reset_end=y1)
            self.frame = pic.frame
        for name, data in pic.moving.items():
            self._set(name, data)
        self.info.update(text=pic.info, background_fill_color=pic.colour)

    def _set(self, name: str, data: dict) -> None:
        """Replace a source's data, unless it already holds the same (a
        change of e leaves the crank circle, the pivot and the ground as
        they were: nothing sent for them, nothing for the page to redo)."""
        if not _same(self._shown.get(name), data):
            self.sources[name].data = data
            self._shown[name] = data
