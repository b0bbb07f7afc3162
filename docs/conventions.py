"""Draw the mechanism's geometry and sign conventions to scale
(docs/img/conventions.png, shown in docs/model.md §1).

The paper's design at one crank angle in each stage: (a) the free slide
with every convention (points, lengths, θ, φ, x_D, d, e, the stops and the
critical angles), (b) stage 1 held at the right stop, (c) stage 2 held at
the left stop. The positions come from ``islider_rs.kinematics``: with
A = l1 (cos θ, sin θ) and u = (cos φ, −sin φ) the unit vector from A to D,
B = A + l2 u, C = A + (l2 + x) u, D = (x_D, 0).

    python docs/conventions.py [--out docs/img/conventions.png]
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Arc, FancyArrowPatch, Polygon, Rectangle, Wedge

import islider_rs as isl

HERE = Path(__file__).resolve().parent
MM = 1e3  # drawn in millimetres

# link colours
CRANK = "#1f5fa8"
ROD = "#404040"
CYL = "#c0661a"
SLIDER = "#2e7d32"
STAGE_FILL = {1: "#f3c6c6", 2: "#c6d8f3", 3: "#d9ecd0"}
STAGE_NAME = {
    1: "stage 1, compression: the slider held at the right stop\nθ4 ≤ θ ≤ θ1 (through 0)",
    2: "stage 2, extension: the slider held at the left stop\nθ2 ≤ θ ≤ θ3",
    3: "stage 3, free slide: θ1 < θ < θ2 or θ3 < θ < θ4",
}

SLIDER_W, SLIDER_H = 26.0, 14.0  # slider block [mm], centred on D
BARREL_L, BARREL_W = 50.0, 11.0  # cylinder body from B [mm]
PISTON_ROD_L = 50.0  # piston rod, ending at C [mm]


@dataclass
class Pose:
    theta: float
    stage: int
    x: float  # [mm]
    phi: float
    xd: float  # [mm]
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    u: np.ndarray
    n: np.ndarray


def pose(p: isl.Params, theta: float) -> Pose:
    """Point positions [mm] at crank angle ``theta`` [rad], from the core."""
    k = isl.kinematics(p, np.array([theta]))
    x, phi, xd = float(k["x"][0]), float(k["phi"][0]), float(k["xd"][0])
    a = p.l1 * np.array([np.cos(theta), np.sin(theta)])
    u = np.array([np.cos(phi), -np.sin(phi)])
    n = np.array([-np.sin(phi), -np.cos(phi)])
    d = np.array([xd, 0.0])
    # the rod from A along u must end at the slider: loop closure
    assert np.linalg.norm(a + (p.l2 + x + p.l3) * u - d) < 1e-12
    return Pose(
        theta=theta,
        stage=int(k["stage"][0]),
        x=x * MM,
        phi=phi,
        xd=xd * MM,
        A=a * MM,
        B=(a + p.l2 * u) * MM,
        C=(a + (p.l2 + x) * u) * MM,
        D=d * MM,
        u=u,
        n=n,
    )


# --------------------------------------------------------------------------
# drawing helpers (all coordinates in mm)


def label(ax, xy, text, size, **kw):
    kw.setdefault("ha", "center")
    kw.setdefault("va", "center")
    ax.text(xy[0], xy[1], text, fontsize=size, zorder=20, **kw)


def joint(ax, xy, r=1.6):
    ax.add_patch(
        Wedge(xy, r, 0, 360, facecolor="white", edgecolor="black", linewidth=1.0, zorder=15)
    )


def dimension(ax, x0, x1, y, text, size, color="black", text_dy=2.2):
    """A horizontal dimension line from x0 to x1 at height y."""
    ax.add_patch(
        FancyArrowPatch(
            (x0, y), (x1, y), arrowstyle="<|-|>", mutation_scale=9, color=color, lw=0.9, zorder=8
        )
    )
    label(ax, ((x0 + x1) / 2, y + text_dy), text, size, color=color, va="bottom")


def extension(ax, x, y0, y1):
    ax.plot([x, x], [y0, y1], color="0.45", lw=0.6, ls=(0, (2, 2)), zorder=1)


def aligned_dimension(ax, p0, p1, offset, text, size, color):
    """A dimension parallel to p0→p1, offset to its left by ``offset`` mm."""
    t = (p1 - p0) / np.linalg.norm(p1 - p0)
    nrm = np.array([-t[1], t[0]])
    q0, q1 = p0 + offset * nrm, p1 + offset * nrm
    for p, q in ((p0, q0), (p1, q1)):
        a, b = p + 0.15 * (q - p), q + 0.2 * (q - p) / max(np.linalg.norm(q - p), 1e-9)
        ax.plot([a[0], b[0]], [a[1], b[1]], color=color, lw=0.6, zorder=8)
    ax.add_patch(
        FancyArrowPatch(
            tuple(q0),
            tuple(q1),
            arrowstyle="<|-|>",
            mutation_scale=8,
            color=color,
            lw=0.9,
            zorder=8,
        )
    )
    mid = (q0 + q1) / 2 + np.sign(offset) * 4.0 * nrm
    angle = np.degrees(np.arctan2(t[1], t[0]))
    label(ax, mid, text, size, color=color, rotation=angle, rotation_mode="anchor")


def angle_arc(ax, centre, radius, a0, a1, text, size, color, text_r=None, text_kw=None):
    """An arc from a0 to a1 [deg] with an arrow head at a1."""
    lo, hi = min(a0, a1), max(a0, a1)
    ax.add_patch(
        Arc(centre, 2 * radius, 2 * radius, theta1=lo, theta2=hi, color=color, lw=1.1, zorder=9)
    )
    # arrow head at a1, pointing along the arc's direction of travel
    sgn = 1.0 if a1 > a0 else -1.0
    e = np.radians(a1)
    tip = centre + radius * np.array([np.cos(e), np.sin(e)])
    back = np.radians(a1 - sgn * min(8.0, 0.5 * (hi - lo)))
    tail = centre + radius * np.array([np.cos(back), np.sin(back)])
    ax.add_patch(
        FancyArrowPatch(
            tuple(tail),
            tuple(tip),
            arrowstyle="-|>",
            mutation_scale=9,
            color=color,
            lw=0,
            zorder=9,
        )
    )
    mid = np.radians(0.5 * (a0 + a1))
    r = text_r if text_r is not None else radius + 4.5
    label(
        ax,
        centre + r * np.array([np.cos(mid), np.sin(mid)]),
        text,
        size,
        color=color,
        **(text_kw or {}),
    )


def ground_pivot(ax, xy):
    x, y = xy
    ax.add_patch(
        Polygon(
            [(x, y), (x - 5, y - 8), (x + 5, y - 8)],
            closed=True,
            facecolor="0.85",
            edgecolor="black",
            lw=0.9,
            zorder=4,
        )
    )
    ax.add_patch(
        Rectangle(
            (x - 8, y - 11),
            16,
            3,
            facecolor="none",
            edgecolor="black",
            hatch="////",
            lw=0.0,
            zorder=4,
        )
    )
    ax.plot([x - 8, x + 8], [y - 8, y - 8], color="black", lw=0.9, zorder=4)


def stop_block(ax, x_face, side):
    """A stop whose face (touching the slider block) is at x_face."""
    w = 7.0
    x0 = x_face if side == "right" else x_face - w
    ax.add_patch(
        Rectangle(
            (x0, -SLIDER_H / 2 - 4),
            w,
            SLIDER_H + 5,
            facecolor="0.75",
            edgecolor="black",
            hatch="xxx",
            lw=0.9,
            zorder=5,
        )
    )


def mechanism(ax, p: isl.Params, ps: Pose, size: float) -> None:
    """The linkage, guide and stops at one pose."""
    l1 = p.l1 * MM
    cd, ce = (p.l1 + p.d) * MM, (p.l1 + p.e) * MM
    # slide line (X axis) and the guide
    ax.plot([-l1 - 14, cd + 32], [0, 0], color="0.55", lw=0.7, ls=(0, (8, 3, 2, 3)), zorder=0)
    rail_x0, rail_x1 = ce - SLIDER_W / 2 - 7, cd + SLIDER_W / 2 + 7
    ax.add_patch(
        Rectangle(
            (rail_x0, -SLIDER_H / 2 - 4),
            rail_x1 - rail_x0,
            4,
            facecolor="0.9",
            edgecolor="black",
            hatch="////",
            lw=0.8,
            zorder=2,
        )
    )
    stop_block(ax, cd + SLIDER_W / 2, "right")
    stop_block(ax, ce - SLIDER_W / 2, "left")
    # crank circle
    ax.add_patch(
        Arc((0, 0), 2 * l1, 2 * l1, theta1=0, theta2=360, color="0.6", lw=0.7, ls="--", zorder=1)
    )
    ground_pivot(ax, (0, 0))
    # links
    origin, A, B, C, D = np.zeros(2), ps.A, ps.B, ps.C, ps.D
    ax.plot(
        [origin[0], A[0]], [origin[1], A[1]], color=CRANK, lw=4.0, solid_capstyle="round", zorder=10
    )
    ax.plot([A[0], B[0]], [A[1], B[1]], color=ROD, lw=3.0, solid_capstyle="round", zorder=10)
    ax.plot([C[0], D[0]], [C[1], D[1]], color=ROD, lw=3.0, solid_capstyle="round", zorder=10)
    # cylinder: body from B, piston rod ending at C
    u, n = ps.u, ps.n
    piston = C - PISTON_ROD_L * u
    ax.plot([piston[0], C[0]], [piston[1], C[1]], color=CYL, lw=1.8, zorder=11)
    b1 = B + BARREL_L * u
    half = 0.5 * BARREL_W * n
    ax.add_patch(
        Polygon(
            [B + half, b1 + half, b1 - half, B - half],
            closed=True,
            facecolor="#f6dcc2",
            edgecolor=CYL,
            lw=1.3,
            alpha=0.85,
            zorder=12,
        )
    )
    pa, pb = piston + 0.42 * BARREL_W * n, piston - 0.42 * BARREL_W * n
    ax.plot([pa[0], pb[0]], [pa[1], pb[1]], color=CYL, lw=2.4, zorder=13)
    # slider block
    ax.add_patch(
        Rectangle(
            (D[0] - SLIDER_W / 2, -SLIDER_H / 2),
            SLIDER_W,
            SLIDER_H,
            facecolor="#cfe8cf",
            edgecolor=SLIDER,
            lw=1.4,
            zorder=6,
        )
    )
    for pt in (origin, A, B, C, D):
        joint(ax, pt)
    # point labels, placed away from the links
    off = 6.5
    a_dir = np.array([-0.55, 0.85]) if A[1] >= 0 else np.array([-0.75, -0.65])
    label(ax, A + off * a_dir, "A", size + 1, weight="bold")
    # B and C on the side of the rod away from the crank pivot
    away = -n if A[1] >= 0 else n
    # (shifted along the rod, clear of the ticks of the cylinder's dimension)
    label(ax, B + 1.1 * off * away - 4.5 * u, "B", size + 1, weight="bold")
    label(ax, C + 1.1 * off * away + 4.5 * u, "C", size + 1, weight="bold")
    label(ax, D + np.array([0, SLIDER_H / 2 + 4.5]), "D", size + 1, weight="bold")
    label(ax, (-4.5, 4.0), "O", size + 1, weight="bold")
    # E (x = l1), on the side of the axis the linkage leaves free
    if A[1] >= 0:
        label(ax, (l1, -4.2), "E", size + 1, weight="bold", va="top")
    else:
        label(ax, (l1 + 3.0, 3.0), "E", size + 1, weight="bold", va="bottom")
    joint(ax, (l1, 0), r=1.0)


def stage_sector(ax, p: isl.Params, stage: int, size: float, theta: np.ndarray) -> None:
    """Shade the crank angles of ``stage`` on the crank circle and mark the
    critical angles that bound it."""
    l1 = p.l1 * MM
    t1, t2, t3, t4 = np.degrees(theta)
    spans = {1: [(t4 - 360, t1)], 2: [(t2, t3)], 3: [(t1, t2), (t3, t4)]}[stage]
    for a, b in spans:
        ax.add_patch(
            Wedge(
                (0, 0),
                l1,
                a,
                b,
                facecolor=STAGE_FILL[stage],
                edgecolor="none",
                alpha=0.9,
                zorder=0.5,
            )
        )
    marks = {1: (1, 4), 2: (2, 3), 3: (1, 2, 3, 4)}[stage]
    for i in marks:
        a = np.radians((t1, t2, t3, t4)[i - 1])
        ray = l1 * np.array([np.cos(a), np.sin(a)])
        ax.plot([0, ray[0]], [0, ray[1]], color="0.35", lw=0.7, ls=":", zorder=1)
        txt = ray * (1 - 10.0 / l1)
        label(ax, txt, f"θ{i}", size, color="0.2")


def info_box(ax, p: isl.Params, ps: Pose, size: float, xy) -> None:
    x_note = "= ls" if ps.stage == 3 else ("< ls" if ps.stage == 1 else "> ls")
    lines = [
        f"θ = {np.degrees(ps.theta):.0f}°,  φ = {np.degrees(ps.phi):+.1f}°",
        f"x = {ps.x:.1f} mm {x_note} = {p.ls * MM:.0f} mm",
        f"x_D = {ps.xd:.1f} mm",
    ]
    ax.text(
        *xy,
        "\n".join(lines),
        fontsize=size,
        va="top",
        ha="left",
        zorder=20,
        family="DejaVu Sans",
        linespacing=1.45,
        bbox=dict(boxstyle="round,pad=0.4", fc="white", ec="0.6", lw=0.7),
    )


def scale_bar(ax, x0, y0, size, length=50.0):
    ax.plot([x0, x0 + length], [y0, y0], color="black", lw=2.0, solid_capstyle="butt")
    for x in (x0, x0 + length):
        ax.plot([x, x], [y0 - 1.5, y0 + 1.5], color="black", lw=1.0)
    label(ax, (x0 + length / 2, y0 - 2.5), f"{length:.0f} mm", size - 1, va="top")


def setup(ax, xlim, ylim, title, size):
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(title, fontsize=size + 1.5, loc="left", pad=4)


# --------------------------------------------------------------------------
# the panels


def main_panel(ax, p: isl.Params, theta_c: np.ndarray, theta: float) -> None:
    size = 10.5
    ps = pose(p, theta)
    assert ps.stage == 3
    l1 = p.l1 * MM
    cd, ce = (p.l1 + p.d) * MM, (p.l1 + p.e) * MM
    setup(ax, (-l1 - 22, cd + 45), (-148, l1 + 20), f"(a)  {STAGE_NAME[3]}", size)
    stage_sector(ax, p, 3, size - 0.5, theta_c)
    mechanism(ax, p, ps, size)
    # axes and gravity
    ax.annotate(
        "",
        xy=(0, l1 + 14),
        xytext=(0, 0),
        arrowprops=dict(arrowstyle="-|>", color="0.3", lw=0.9),
        zorder=3,
    )
    label(ax, (4.0, l1 + 13), "Y", size, ha="left")
    label(ax, (cd + 40, 3.0), "X", size, va="bottom")
    gx, gy = -l1 - 8, l1 + 12
    ax.annotate(
        "",
        xy=(gx, gy - 16),
        xytext=(gx, gy),
        arrowprops=dict(arrowstyle="-|>", color="black", lw=1.3),
    )
    label(ax, (gx + 3, gy - 7), "g", size + 1, ha="left", style="italic")
    # crank angle θ, counter-clockwise from +X
    angle_arc(ax, np.zeros(2), 21.0, 0.0, np.degrees(theta), "θ", size + 1, CRANK, text_r=27.0)
    # rod angle φ at D, between the slide line (towards O) and DA
    phi = np.degrees(ps.phi)
    angle_arc(ax, ps.D, 44.0, 180.0, 180.0 - phi, "φ", size + 1, "#7b1fa2", text_r=50.0)
    # link lengths
    A, B, C, D = ps.A, ps.B, ps.C, ps.D
    mid = ps.A / 2
    nrm = np.array([-np.sin(theta), np.cos(theta)])
    label(ax, mid + 6.0 * nrm, "l1", size, color=CRANK, style="italic")
    label(ax, (A + B) / 2 - 8.0 * ps.n, "l2", size, color=ROD, style="italic")
    label(ax, (C + D) / 2 - 8.0 * ps.n, "l3", size, color=ROD, style="italic")
    aligned_dimension(ax, B, C, 13.0, "x = ls", size, CYL)
    # stop positions and dimensions from O and E
    y_rail = -SLIDER_H / 2 - 4
    for xv in (0.0, l1, ce, cd, ps.xd):
        extension(ax, xv, y_rail if xv > l1 else -2.0, -114.0)
    note = dict(va="top", color="0.25", bbox=dict(fc="white", ec="none", pad=0.5))
    label(ax, (ce, y_rail - 6.0), "D at the\nleft stop", size - 1.5, **note)
    label(ax, (cd, y_rail - 6.0), "D at the\nright stop", size - 1.5, **note)
    dimension(ax, 0.0, ps.xd, -80.0, "x_D  (from O)", size, color=SLIDER)
    dimension(ax, 0.0, l1, -95.0, "l1", size)
    dimension(ax, l1, ce, -95.0, "e", size)
    dimension(ax, l1, cd, -110.0, "d", size)
    info_box(ax, p, ps, size - 1, (cd - 20, l1 + 8))
    legend = (
        "Conventions: θ counter-clockwise from +X, A = l1(cos θ, sin θ);\n"
        "φ > 0 when A is above the slide line: l1 sin θ = (l2 + l3 + x) sin φ;\n"
        "x_D from O; right stop at x_D = l1 + d, left stop at x_D = l1 + e (E: x = l1).\n"
        "In (c) A is below the slide line, so φ < 0."
    )
    ax.text(
        -l1 - 20,
        -120,
        legend,
        fontsize=size - 1,
        va="top",
        ha="left",
        color="0.15",
        linespacing=1.45,
    )
    scale_bar(ax, cd - 25, -127.0, size)


def held_panel(ax, p: isl.Params, theta_c: np.ndarray, theta: float, stage: int) -> None:
    size = 9.5
    ps = pose(p, theta)
    assert ps.stage == stage
    l1 = p.l1 * MM
    cd, ce = (p.l1 + p.d) * MM, (p.l1 + p.e) * MM
    tag = "(b)" if stage == 1 else "(c)"
    setup(ax, (-l1 - 16, cd + 26), (-98, l1 + 16), f"{tag}  {STAGE_NAME[stage]}", size)
    stage_sector(ax, p, stage, size - 0.5, theta_c)
    mechanism(ax, p, ps, size)
    if stage == 1:
        angle_arc(ax, np.zeros(2), 34.0, 0.0, np.degrees(theta), "θ", size + 1, CRANK, text_r=43.0)
    else:  # θ past π, the linkage below the axis: label the arc at its top
        angle_arc(ax, np.zeros(2), 17.0, 0.0, np.degrees(theta), "", size + 1, CRANK)
        label(ax, (0.0, 23.5), "θ", size + 1, color=CRANK)
    x_note = "x < ls" if stage == 1 else "x > ls"
    side = 1.0 if ps.A[1] >= 0 else -1.0
    aligned_dimension(ax, ps.B, ps.C, side * 12.0, x_note, size, CYL)
    c = cd if stage == 1 else ce
    name = "d" if stage == 1 else "e"
    extension(ax, c, -SLIDER_H / 2 - 4, -84.0)
    extension(ax, 0.0, -2.0, -84.0)
    extension(ax, l1, -2.0, -84.0)
    dimension(ax, 0.0, c, -72.0, f"x_D = l1 + {name}", size, color=SLIDER)
    dimension(ax, l1, c, -84.0, name, size)
    info_box(ax, p, ps, size - 0.5, (cd - 70, l1 + 10))
    scale_bar(ax, -l1 - 10, -91.0, size)


def draw(p: isl.Params) -> Figure:
    theta_c = isl.critical_angles(p)
    fig = Figure(figsize=(11.0, 10.2), layout="constrained")
    gs = fig.add_gridspec(2, 2, height_ratios=[1.35, 1.0])
    main_panel(fig.add_subplot(gs[0, :]), p, theta_c, np.radians(65.0))
    held_panel(fig.add_subplot(gs[1, 0]), p, theta_c, np.radians(25.0), 1)
    held_panel(fig.add_subplot(gs[1, 1]), p, theta_c, np.radians(215.0), 2)
    t = ", ".join(f"θ{i + 1} = {np.degrees(v):.1f}°" for i, v in enumerate(theta_c))
    fig.suptitle(
        "The intermittent slider–crank drawn to scale: the paper's design, "
        f"L = l2 + l3 + ls = {(p.l2 + p.l3 + p.ls) * MM:.0f} mm\n{t}",
        fontsize=12,
    )
    return fig


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE / "img" / "conventions.png")
    args = ap.parse_args()
    fig = draw(isl.Params())
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=120)
    print(args.out)


if __name__ == "__main__":
    main()
