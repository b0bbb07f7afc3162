"""The linkage drawn to scale: the frame pivot O, the crank OA, the rods AB
and CD, the cylinder BC (body and rod, its current length x dimensioned),
the slider D on its guide, both stops, the points labelled, the lengths l1,
l2, l3, ls, d, e dimensioned and the stage written on it.

The positions come from the core (:func:`islider_rs.kinematics`, or a run's
own series in the animation): with A = l1 (cos θ, sin θ) and
u = (cos φ, −sin φ) the unit vector from A to D, B = A + l2 u,
C = A + (l2 + x) u, D = (x_D, 0) (docs/model.md §1). Nothing here computes
a motion; :func:`mechanism_points` returns the coordinates the drawing uses.

    mechanism(p, theta=0.0, ax=None)   the linkage at one crank angle (a Figure)
    mechanism_points(p, theta)         the points it draws [m] (linkage.py)
    LinkageDrawing                     the artists, updated in place (the animation)
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .._api import critical_angles, kinematics
from .._params import Params, params_or_default
from ..display import denoise, resolve, shown
from .linkage import LinkagePoints, barrel, mechanism_points

#: The stages' names and what the slider does in each (docs/model.md §2).
STAGE_TEXT = {
    1: "stage 1, compression: slider held at the right stop (x < ls)",
    2: "stage 2, extension: slider held at the left stop (x > ls)",
    3: "stage 3, free slide: cylinder rigid (x = ls)",
}
#: The stages' shading, the same on the drawings, the traces and the animation.
_SHORT = {1: "at the right stop", 2: "at the left stop", 3: "free slide"}
STAGE_COLOURS = {1: "#cfe3f7", 2: "#fde2c4", 3: "#e6f2df"}
CRANK, ROD, CYLINDER, SLIDER, STOP = "#1f5fa8", "#404040", "#c0661a", "#2e7d32", "0.6"
STOP_FLASH = "#e53935"


def _unit_vec(v: np.ndarray) -> np.ndarray:
    n = float(np.hypot(v[0], v[1]))
    return v / n if n > 0 else np.array([0.0, 1.0])


class LinkageDrawing:
    """The linkage's artists on ``ax``, in display units: the frame, guide,
    stops and dimensions drawn once; the links, the cylinder, the slider,
    the labels and the stage text updated in place by :meth:`update` (so
    an animation redraws only what moves: :attr:`moving`)."""

    def __init__(
        self,
        ax,
        p: Params,
        units: str | Mapping[str, str] | None = None,
        dimensions: bool = True,
        critical: bool = True,
        fontsize: float = 9.0,
        lean: bool = False,
    ) -> None:
        """``lean``: no moving length labels or dimension texts (l1, l2, l3,
        x, x_D): fewer texts to redraw per frame of an animation."""
        from matplotlib.patches import Arc, FancyArrowPatch, Polygon, Rectangle

        self.ax, self.p, self.fs, self.lean = ax, p, fontsize, lean
        self.units = resolve(units)
        self.k, self.lu = shown("m", self.units)
        k = self.k
        big_l = (p.l2 + p.l3 + p.ls) * k
        self.big_l = big_l
        l1, cd, ce = p.l1 * k, (p.l1 + p.d) * k, (p.l1 + p.e) * k
        self.sw, self.sh = 0.16 * big_l, 0.08 * big_l  # slider block, centred on D
        # the cylinder's body from B and its rod ending at C: the rod reaches into the
        # body over the whole range of x (sampled from the core's kinematics)
        xs = kinematics(p, np.linspace(0.0, 2 * np.pi, 721))["x"] * k
        x_lo, x_hi = float(xs.min()), float(xs.max())
        self.body_len, self.rod_len = barrel(x_lo, x_hi)
        self.body_w = 0.065 * big_l
        self.dim_gap = 0.07 * big_l
        y_rail = -self.sh / 2
        rail_h = 0.025 * big_l
        stop_w = 0.045 * big_l

        # the frame: slide line, guide rail, crank circle, ground pivot
        ax.plot(
            [-l1 - 0.1 * big_l, cd + self.sw / 2 + stop_w + 0.1 * big_l],
            [0, 0],
            color="0.6",
            lw=0.7,
            ls=(0, (8, 3, 2, 3)),
            zorder=0,
        )
        rx0, rx1 = ce - self.sw / 2 - stop_w, cd + self.sw / 2 + stop_w
        ax.add_patch(
            Rectangle(
                (rx0, y_rail - rail_h),
                rx1 - rx0,
                rail_h,
                facecolor="0.92",
                edgecolor="0.3",
                hatch="////",
                lw=0.7,
                zorder=2,
            )
        )
        ax.add_patch(
            Arc((0, 0), 2 * l1, 2 * l1, theta1=0, theta2=360, color="0.6", lw=0.7, ls="--")
        )
        tri = 0.035 * big_l
        ax.add_patch(
            Polygon(
                [(0, 0), (-tri, -1.6 * tri), (tri, -1.6 * tri)],
                closed=True,
                facecolor="0.85",
                edgecolor="black",
                lw=0.8,
                zorder=4,
            )
        )
        ax.plot([-1.6 * tri, 1.6 * tri], [-1.6 * tri, -1.6 * tri], color="black", lw=0.9)
        # the stops: their faces touch the slider block when D is at l1 + d, l1 + e
        self.stops = {}
        for side, x0 in (("right", cd + self.sw / 2), ("left", ce - self.sw / 2 - stop_w)):
            self.stops[side] = Rectangle(
                (x0, y_rail - rail_h),
                stop_w,
                self.sh + rail_h + 0.02 * big_l,
                facecolor=STOP,
                edgecolor="black",
                hatch="xx",
                lw=0.8,
                zorder=5,
            )
            ax.add_patch(self.stops[side])
        if critical:
            self._critical_angles(l1)
        # the moving parts
        self.crank = ax.plot([], [], color=CRANK, lw=4.0, solid_capstyle="round", zorder=10)[0]
        self.rod_ab = ax.plot([], [], color=ROD, lw=3.0, solid_capstyle="round", zorder=10)[0]
        self.rod_cd = ax.plot([], [], color=ROD, lw=3.0, solid_capstyle="round", zorder=10)[0]
        self.piston_rod = ax.plot([], [], color=CYLINDER, lw=1.8, zorder=11)[0]
        self.body = Polygon(
            np.zeros((4, 2)),
            closed=True,
            facecolor="#f6dcc2",
            edgecolor=CYLINDER,
            lw=1.3,
            alpha=0.9,
            zorder=12,
        )
        ax.add_patch(self.body)
        self.piston = ax.plot([], [], color=CYLINDER, lw=2.4, zorder=13)[0]
        self.slider = Rectangle(
            (0, -self.sh / 2),
            self.sw,
            self.sh,
            facecolor="#cfe8cf",
            edgecolor=SLIDER,
            lw=1.4,
            zorder=6,
        )
        ax.add_patch(self.slider)
        self.joints = ax.plot(
            [], [], ls="none", marker="o", ms=5, mfc="white", mec="black", mew=1.0, zorder=15
        )[0]
        fs = fontsize
        bold = dict(fontsize=fs + 1, fontweight="bold", ha="center", va="center", zorder=20)
        self.names = {n: ax.text(0, 0, n, **bold) for n in ("A", "B", "C", "D")}
        ax.text(-0.05 * big_l, 0.045 * big_l, "O", **bold)
        ax.plot([l1], [0], marker="o", ms=3, mfc="white", mec="black", mew=0.8, zorder=15)
        self.e_name = ax.text(l1, -0.05 * big_l, "E", **bold)
        it = dict(fontsize=fs, style="italic", ha="center", va="center", zorder=20)
        self.len_names = {
            "l1": ax.text(0, 0, "l1", color=CRANK, **it),
            "l2": ax.text(0, 0, "l2", color=ROD, **it),
            "l3": ax.text(0, 0, "l3", color=ROD, **it),
        }
        self.x_dim = FancyArrowPatch(
            (0, 0), (1, 0), arrowstyle="<|-|>", mutation_scale=8, color=CYLINDER, lw=0.9, zorder=8
        )
        ax.add_patch(self.x_dim)
        self.x_text = ax.text(
            0,
            0,
            "",
            color=CYLINDER,
            fontsize=fs - 0.5,
            ha="center",
            zorder=20,
            bbox=dict(fc="white", ec="none", alpha=0.75, pad=0.6),
        )
        self.info = ax.text(
            0.01,
            0.99,
            "",
            transform=ax.transAxes,
            fontsize=fs - 0.5,
            ha="left",
            va="top",
            family="DejaVu Sans",
            linespacing=1.4,
            zorder=21,
            bbox=dict(boxstyle="round,pad=0.35", fc="white", ec="0.6", lw=0.7),
        )
        self.stage_text = self.info  # the stage is the info box's first line
        # the dimensions below the guide: x_D from O (moves), l1 and e from O and E, d
        y0 = min(-l1, y_rail - rail_h) - 0.08 * big_l
        self.y_dims = (y0, y0 - 0.11 * big_l, y0 - 0.22 * big_l)
        self.xd_dim = FancyArrowPatch(
            (0, y0), (1, y0), arrowstyle="<|-|>", mutation_scale=8, color=SLIDER, lw=0.9, zorder=8
        )
        ax.add_patch(self.xd_dim)
        self.xd_text = ax.text(
            0, y0 + 0.012 * big_l, "x_D", color=SLIDER, fontsize=fs, ha="center", va="bottom"
        )
        self.xd_ext = ax.plot([], [], color="0.45", lw=0.6, ls=(0, (2, 2)), zorder=1)[0]
        if dimensions:
            self._dimensions(l1, ce, cd, y_rail - rail_h)
        self.ylim = (self.y_dims[2] - 0.08 * big_l, l1 + 0.22 * big_l)
        self.xlim = (-l1 - 0.14 * big_l, cd + self.sw / 2 + stop_w + 0.14 * big_l)
        ax.set_xlim(*self.xlim)
        ax.set_ylim(*self.ylim)
        ax.set_aspect("equal")
        ax.set_axis_off()
        self.moving = [
            self.crank,
            self.rod_ab,
            self.rod_cd,
            self.piston_rod,
            self.body,
            self.piston,
            self.slider,
            self.joints,
            *self.names.values(),
            *self.len_names.values(),
            self.x_dim,
            self.x_text,
            self.info,
            self.xd_dim,
            self.xd_text,
            self.xd_ext,
            *self.stops.values(),
        ]
        if lean:
            for a in (*self.len_names.values(), self.x_text):
                a.set_visible(False)
                self.moving.remove(a)
            self.moving.remove(self.xd_text)  # x_D's arrow keeps a still label at O
            self.xd_text.set(text="x_D (from O)", x=0.02 * big_l, ha="left")

    def _critical_angles(self, l1: float) -> None:
        """Rays at θ1…θ4 on the crank circle, the stages' sectors shaded."""
        from matplotlib.patches import Wedge

        t1, t2, t3, t4 = np.degrees(critical_angles(self.p))
        for stage, spans in {1: [(t4 - 360, t1)], 2: [(t2, t3)], 3: [(t1, t2), (t3, t4)]}.items():
            for a, b in spans:
                self.ax.add_patch(
                    Wedge(
                        (0, 0),
                        l1,
                        a,
                        b,
                        facecolor=STAGE_COLOURS[stage],
                        edgecolor="none",
                        alpha=0.55,
                        zorder=0.5,
                    )
                )
        for i, a in enumerate((t1, t2, t3, t4), 1):
            # the label beside its ray, inside the free slide (where the crank is not, at θi)
            r = np.radians(a + (12.0 if i in (1, 3) else -12.0))
            ray = l1 * np.array([np.cos(r), np.sin(r)])
            rr = np.radians(a)
            self.ax.plot(
                [0, l1 * np.cos(rr)], [0, l1 * np.sin(rr)], color="0.4", lw=0.6, ls=":", zorder=1
            )
            self.ax.text(
                *(ray * 0.8),
                f"θ{i}",
                fontsize=self.fs - 1,
                color="0.25",
                ha="center",
                va="center",
                zorder=3,
            )

    def _hdim(self, x0: float, x1: float, y: float, text: str, colour: str = "black") -> None:
        from matplotlib.patches import FancyArrowPatch

        self.ax.add_patch(
            FancyArrowPatch(
                (x0, y), (x1, y), arrowstyle="<|-|>", mutation_scale=8, color=colour, lw=0.9
            )
        )
        self.ax.text(
            0.5 * (x0 + x1),
            y + 0.012 * self.big_l,
            text,
            fontsize=self.fs,
            color=colour,
            ha="center",
            va="bottom",
        )

    def _dimensions(self, l1: float, ce: float, cd: float, y_rail: float) -> None:
        p, u = self.p, self.lu
        _, y1, y2 = self.y_dims
        ext = dict(color="0.45", lw=0.6, ls=(0, (2, 2)), zorder=1)
        for xv, top in ((0.0, 0.0), (l1, 0.0), (ce, y_rail), (cd, y_rail)):
            self.ax.plot([xv, xv], [top, y2 - 0.02 * self.big_l], **ext)
        self._hdim(0.0, l1, y1, f"l1 = {p.l1 * self.k:.4g} {u}")
        self._hdim(l1, ce, y1, f"e = {p.e * self.k:.4g} {u}")
        self._hdim(l1, cd, y2, f"d = {p.d * self.k:.4g} {u}")
        self.ax.text(
            cd,
            y_rail - 0.015 * self.big_l,
            "right\nstop",
            fontsize=self.fs - 0.5,
            color="0.3",
            ha="left",
            va="top",
        )
        self.ax.text(
            ce,
            y_rail - 0.015 * self.big_l,
            "left\nstop",
            fontsize=self.fs - 0.5,
            color="0.3",
            ha="right",
            va="top",
        )

    def update(self, pts: LinkagePoints, flash: Mapping[str, bool] | None = None) -> list:
        """Move the artists to one pose (``pts`` of a single sample, in
        metres); ``flash`` {"right": bool, "left": bool} colours a stop that
        has just been hit. Returns the artists changed."""
        k, big_l = self.k, self.big_l
        A, B, C, D = (np.asarray(getattr(pts, n), dtype=float) * k for n in ("A", "B", "C", "D"))
        phi, x, theta, stage = float(pts.phi), float(pts.x) * k, float(pts.theta), int(pts.stage)
        u = np.array([np.cos(phi), -np.sin(phi)])
        up = np.array([np.sin(phi), np.cos(phi)])  # normal to the rod, upwards
        self.crank.set_data([0, A[0]], [0, A[1]])
        self.rod_ab.set_data([A[0], B[0]], [A[1], B[1]])
        self.rod_cd.set_data([C[0], D[0]], [C[1], D[1]])
        piston = C - self.rod_len * u
        self.piston_rod.set_data([piston[0], C[0]], [piston[1], C[1]])
        b1 = B + self.body_len * u
        half = 0.5 * self.body_w * up
        self.body.set_xy(np.array([B + half, b1 + half, b1 - half, B - half]))
        pa, pb = piston + 0.42 * self.body_w * up, piston - 0.42 * self.body_w * up
        self.piston.set_data([pa[0], pb[0]], [pa[1], pb[1]])
        self.slider.set_x(D[0] - self.sw / 2)
        self.joints.set_data([0, A[0], B[0], C[0], D[0]], [0, A[1], B[1], C[1], D[1]])
        # labels on the side of the rod away from the crank pivot
        side = up if A[1] >= 0 else -up
        off = 0.055 * big_l
        self.names["A"].set_position(A + off * _unit_vec(A))
        # (beyond the ends of the cylinder's dimension, which runs from B to C on this side)
        self.names["B"].set_position(B + 0.8 * off * side - 0.055 * big_l * u)
        self.names["C"].set_position(C + 0.8 * off * side + 0.055 * big_l * u)
        self.names["D"].set_position(D + np.array([0.0, self.sh / 2 + 0.04 * big_l]))
        self.e_name.set_y(-0.05 * big_l if A[1] >= 0 else 0.05 * big_l)
        n_a = np.array([-A[1], A[0]]) / max(float(np.hypot(*A)), 1e-300)
        if float(n_a @ u) > 0:  # the crank's label on the side away from the rod
            n_a = -n_a
        self.len_names["l1"].set_position(A / 2 + 0.045 * big_l * n_a)
        self.len_names["l2"].set_position((A + B) / 2 + 0.04 * big_l * side)
        self.len_names["l3"].set_position((C + D) / 2 + 0.04 * big_l * side)
        # the cylinder's current length, dimensioned beside it
        q0, q1 = B + self.dim_gap * side, C + self.dim_gap * side
        self.x_dim.set_positions(tuple(q0), tuple(q1))
        ls = self.p.ls * k
        if abs(x - ls) <= 1e-9 * big_l:  # the free slide, or a critical angle
            self.x_text.set_text(f"x = ls = {ls:.4g} {self.lu}")
        else:
            rel = "<" if stage == 1 else ">"
            self.x_text.set_text(f"x = {x:.4g} {self.lu} {rel} ls = {ls:.4g} {self.lu}")
        mid = 0.5 * (q0 + q1) + 0.035 * big_l * side
        self.x_text.set_position(mid)
        self.x_text.set_rotation(np.degrees(np.arctan2(u[1], u[0])))
        self.x_text.set_rotation_mode("anchor")
        self.x_text.set_va("center")
        # x_D, from O
        y0 = self.y_dims[0]
        self.xd_dim.set_positions((0.0, y0), (D[0], y0))
        if not self.lean:
            self.xd_text.set_text(f"x_D = {float(pts.xd) * k:.4g} {self.lu} (from O)")
            self.xd_text.set_x(0.5 * D[0])
        self.xd_ext.set_data([D[0], D[0]], [-self.sh / 2, y0 - 0.02 * big_l])
        fa, ang = shown("rad", self.units)
        sep = "" if ang == "°" else " "
        if self.lean:  # one short line: fewer glyphs to draw per frame
            self.info.set_text(
                f"stage {stage}: {_SHORT.get(stage, '')},  "
                f"θ = {(theta % (2 * np.pi)) * fa:.0f}{sep}{ang}"
            )
        else:
            self.info.set_text(
                f"{STAGE_TEXT.get(stage, f'stage {stage}')}\n"
                f"θ = {(theta % (2 * np.pi)) * fa:.4g}{sep}{ang},  "
                f"φ = {denoise(phi * fa):+.3g}{sep}{ang},  "
                f"x = {x:.4g} {self.lu},  x_D = {float(pts.xd) * k:.4g} {self.lu}"
            )
        self.info.set_bbox(
            dict(boxstyle="round,pad=0.35", fc=STAGE_COLOURS.get(stage, "white"), ec="0.6", lw=0.6)
        )
        for s, patch in self.stops.items():
            patch.set_facecolor(STOP_FLASH if flash and flash.get(s) else STOP)
        return self.moving


def mechanism(
    p: Params | None = None,
    theta: float = 0.0,
    ax=None,
    units: str | Mapping[str, str] | None = None,
    dimensions: bool = True,
    critical: bool = True,
    title: str | None = None,
):
    """The linkage drawn to scale at crank angle ``theta`` [rad].

    p: the design (default: the paper's); ax: a matplotlib Axes to draw on
    (default: a new figure). Draws O, the crank OA, the rods AB and CD, the
    cylinder BC (body and rod, its current length x against ls), the
    slider D on its guide and both stops at x_D = l1 + d and l1 + e, the
    points labelled, l1, d, e and x_D dimensioned, the stage's sectors of
    the crank circle and the critical angles θ1…θ4 (``critical``), and the
    stage written on it. Lengths in the display units (``units``: default
    the setting of :func:`islider_rs.charts.set_display_units`, mm; the
    angle in degrees). Returns the Figure; the points it draws are
    :func:`mechanism_points` (p, theta) [m].
    """
    p = params_or_default(p, "p")
    if isinstance(theta, bool) or not isinstance(theta, (int, float, np.floating, np.integer)):
        raise TypeError(f"theta must be a real number [rad], not {type(theta).__name__}")
    pts = mechanism_points(p, float(theta))
    if ax is None:
        from .figure import new_figure

        fig, ax = new_figure(8.6, 5.0)
    drawing = LinkageDrawing(ax, p, units=units, dimensions=dimensions, critical=critical)
    drawing.update(pts)
    if title is not None:
        ax.set_title(title, fontsize=10, loc="left")
    return ax.figure
