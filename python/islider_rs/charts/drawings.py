"""Figures made of mechanism drawings: the conventions figure (one pose per
stage, with every sign convention written out: where x_D is measured from,
the sign of φ, what d and e are) and the poses chart (the linkage at the
critical angles θ1…θ4, side by side)."""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np

from .._api import critical_angles
from .._params import Params, params_or_default
from ..display import resolve, shown
from .figure import new_figure_grid, output_stem, save
from .mechanism import LinkageDrawing, mechanism_points

_CONVENTIONS = (
    "θ: the crank angle, counter-clockwise from +X; A = l1 (cos θ, sin θ).\n"
    "φ: the rod angle, l1 sin θ = (l2 + l3 + x) sin φ: φ > 0 while A is above the slide line.\n"
    "x_D: the slider's position, measured from O along X.\n"
    "d, e: the stops, measured from E (x = l1): the slider is held at x_D = l1 + d (right)\n"
    "and x_D = l1 + e (left); the cylinder's length x is ls in the free slide."
)


def conventions(
    p: Params | None = None,
    out: str | os.PathLike | None = None,
    units: str | Mapping[str, str] | None = None,
    angles: tuple[float, float, float] | None = None,
) -> list[str]:
    """The conventions figure: the design ``p`` (default the paper's) in
    each of the three stages, at ``angles`` [rad] (default 25°, 215° and
    65°: stage 1, 2, 3 for the paper's design), with the conventions
    written below. Writes ``out``.png/.svg (default ``conventions``);
    returns the paths."""
    p = params_or_default(p, "p")
    th = np.radians((25.0, 215.0, 65.0)) if angles is None else np.asarray(angles, float)
    if th.shape != (3,):
        raise ValueError(f"angles must be 3 crank angles [rad], not shape {th.shape}")
    fig, axes = new_figure_grid(2, 2, (12.0, 9.4))
    order = (2, 0, 1)  # the free slide (every convention visible) first
    panels = (axes[0, 0], axes[0, 1], axes[1, 0])
    words = {1: "held at the right stop", 2: "held at the left stop", 3: "the free slide"}
    for tag, ax, i in zip("abc", panels, order, strict=True):
        pts = mechanism_points(p, float(th[i]))
        d = LinkageDrawing(ax, p, units=units)
        d.update(pts)
        ax.set_title(
            f"({tag})  stage {int(pts.stage)}: {words[int(pts.stage)]}",
            fontsize=10.5,
            loc="left",
            fontweight="bold",
        )
    notes = axes[1, 1]
    notes.set_axis_off()
    t = critical_angles(p)
    fa, au = shown("rad", resolve(units))
    sep = "" if au == "°" else " "
    crit = ", ".join(f"θ{i + 1} = {v * fa:.4g}{sep}{au}" for i, v in enumerate(t))
    k, lu = shown("m", resolve(units))
    big_l = (p.l2 + p.l3 + p.ls) * k
    text = (
        "Conventions\n\n" + _CONVENTIONS + "\n\nStages (a pure function of θ):\n"
        "  1 compression, θ4 ≤ θ ≤ θ1 (through 0): held at the right stop, x < ls\n"
        "  3 free slide, θ1 < θ < θ2 and θ3 < θ < θ4: x = ls, the slider moves\n"
        "  2 extension, θ2 ≤ θ ≤ θ3: held at the left stop, x > ls\n\n"
        f"This design: {crit};\nL = l2 + l3 + ls = {big_l:.4g} {lu}."
    )
    notes.text(0.0, 1.0, text, fontsize=9.5, va="top", ha="left", linespacing=1.45, wrap=True)
    fig.suptitle(
        "The intermittent slider–crank drawn to scale (from islider_rs.kinematics)", fontsize=12
    )
    return save(fig, output_stem(out, "conventions"))


def poses(
    p: Params | None = None,
    out: str | os.PathLike | None = None,
    units: str | Mapping[str, str] | None = None,
) -> list[str]:
    """The linkage at the critical angles θ1, θ2, θ3, θ4 side by side (the
    stage changes: leaving the right stop, reaching the left stop, leaving
    it, reaching the right stop). Writes ``out``.png/.svg (default
    ``poses``); returns the paths."""
    p = params_or_default(p, "p")
    t = critical_angles(p)
    fig, axes = new_figure_grid(2, 2, (12.0, 7.6))
    what = (
        "θ1: the slider leaves the right stop",
        "θ2: the slider reaches the left stop",
        "θ3: the slider leaves the left stop",
        "θ4: the slider reaches the right stop",
    )
    fa, au = shown("rad", resolve(units))
    sep = "" if au == "°" else " "
    for i, ax in enumerate(axes.ravel()):
        d = LinkageDrawing(ax, p, units=units, dimensions=False)
        d.update(mechanism_points(p, float(t[i])))
        ax.set_title(f"{what[i]}  ({t[i] * fa:.4g}{sep}{au})", fontsize=10, loc="left")
    fig.suptitle("The linkage at the critical angles θ1…θ4, drawn to scale", fontsize=12)
    return save(fig, output_stem(out, "poses"))
