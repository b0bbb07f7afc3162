"""The slider's motion over one revolution at constant crank speed beside
standard cam laws with the same dwells and stroke: position, speed,
acceleration and jerk in four stacked panels, and a table of the peak
|acceleration| and |jerk| of the mechanism and of each law.

The mechanism's curves come from :func:`islider_rs.kinematics` (x_D and its
analytic θ-derivatives, one-sided at the critical angles), turned into time
derivatives at constant speed by the chain rule, ẋ_D = x_D' ω, ẍ_D = x_D'' ω²,
x⃛_D = x_D''' ω³ — the values the ``xd_dot``, ``xd_ddot``, ``xd_dddot``
channels of :func:`islider_rs.simulate` take under ``ConstantSpeed(ω)``. The
cam laws come from :func:`islider_rs.cam_law`, scaled the same way: a rise
H over the crank angle β = θ2 − θ1 gives H s, H v ω/β, H a ω²/β², H j ω³/β³.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from .._api import cam_law, critical_angles, kinematics
from .._drives import ConstantSpeed
from .._params import Params
from .._vocab import CHANNELS, CHOICES, check_name
from ..display import shown
from .figure import colours, legend_below, new_figure_grid, output_stem, save
from .labels import fmt, others_text, unit_text

LAWS = ("cycloidal", "modified_sine", "poly345")
_LAW_TEXT = {
    "cycloidal": "cycloidal",
    "modified_sine": "modified sine",
    "poly345": "3-4-5 polynomial",
}
# the four panels: channel and display factor (x_D in mm)
_PANELS = (("xd", 1e3), ("xd_dot", 1.0), ("xd_ddot", 1.0), ("xd_dddot", 1.0))
_IMPACT = "tab:red"
_KEYS = ("xd", "xd_p", "xd_pp", "xd_ppp")
_N = 1500  # samples per stage interval


def _free_interval(a: float, b: float, n: int) -> np.ndarray:
    """n angles from just after a to just before b (the open free slide)."""
    th = np.linspace(a, b, n)
    th[0], th[-1] = np.nextafter(a, b), np.nextafter(b, a)
    return th


def _segments(p: Params) -> list[tuple[np.ndarray, bool]]:
    """The revolution 0 ≤ θ ≤ 2π in its stage intervals: (θ, free slide?)."""
    t1, t2, t3, t4 = critical_angles(p)
    return [
        (np.linspace(0.0, t1, _N // 3), False),
        (_free_interval(t1, t2, _N), True),
        (np.linspace(t2, t3, _N // 3), False),
        (_free_interval(t3, t4, _N), True),
        (np.linspace(t4, 2 * np.pi, _N // 3), False),
    ]


def _mechanism(p: Params, omega: float) -> list[tuple[np.ndarray, list[np.ndarray]]]:
    """Per stage interval: (θ, [x_D, ẋ_D, ẍ_D, x⃛_D]) at constant speed ω."""
    out = []
    for th, _ in _segments(p):
        k = kinematics(p, th)
        out.append((th, [k[key] * omega**n for n, key in enumerate(_KEYS)]))
    return out


def _cam(p: Params, omega: float, law: str) -> list[tuple[np.ndarray, list[np.ndarray]]]:
    """The cam law with the mechanism's dwells and stroke: rise (right stop to
    left stop) over θ1 → θ2, return over θ3 → θ4, dwells between."""
    t1, t2, t3, t4 = critical_angles(p)
    c_d, c_e = p.l1 + p.d, p.l1 + p.e
    h, beta = p.d - p.e, t2 - t1
    out = []
    for th, free in _segments(p):
        if not free:
            x = np.full_like(th, c_d if (th[0] < t1 or th[0] >= t4) else c_e)
            zero = np.zeros_like(th)
            out.append((th, [x, zero, zero, zero]))
            continue
        rise = th[-1] <= t2
        u = (th - (t1 if rise else t3)) / beta
        r = cam_law(law, np.clip(u, 0.0, 1.0))
        sign = -1.0 if rise else 1.0  # the rise moves the slider to −X
        x = (c_d if rise else c_e) + sign * h * r["s"]
        derivs = [sign * h * r[k] * (omega / beta) ** n for n, k in ((1, "v"), (2, "a"), (3, "j"))]
        out.append((th, [x, *derivs]))
    return out


def cam_peaks(
    p: Params | None = None, omega: float | None = None, laws: Sequence[str] = LAWS
) -> dict[str, dict[str, float]]:
    """The numbers of :func:`cam_comparison`'s table: for "mechanism" and each
    law, the peak |acceleration| "accel" [m/s²] and |jerk| "jerk" [m/s³] over
    the revolution (the mechanism's over its finite parts: the impulses at the
    impacts excluded), and for each law the ratios mechanism / law,
    "accel_ratio" and "jerk_ratio"."""
    p = Params() if p is None else p
    omega = ConstantSpeed().omega if omega is None else float(omega)
    for law in laws:
        check_name("choice", law, CHOICES["cam_law"], "cam_law")

    def peaks(curves):
        return {
            "accel": max(float(np.abs(c[2]).max()) for _, c in curves),
            "jerk": max(float(np.abs(c[3]).max()) for _, c in curves),
        }

    out = {"mechanism": peaks(_mechanism(p, omega))}
    for law in laws:
        pk = peaks(_cam(p, omega, law))
        pk["accel_ratio"] = out["mechanism"]["accel"] / pk["accel"]
        pk["jerk_ratio"] = out["mechanism"]["jerk"] / pk["jerk"]
        out[law] = pk
    return out


def _speed_text(omega: float) -> str:
    """'600 rpm (62.83 rad/s)': a crank speed in the display units and SI."""
    f, unit = shown("rad/s")
    return f"{fmt(omega)} rad/s" if f == 1.0 else f"{fmt(omega * f)} {unit} ({fmt(omega)} rad/s)"


def _unit(channel: str) -> str:
    return "mm" if channel == "xd" else unit_text(CHANNELS[channel].unit)


def _label(channel: str) -> str:
    """'slider speed ẋ_D (m/s)': the channel's long name and unit (x_D in mm)."""
    return f"{CHANNELS[channel].long_name}\n({_unit(channel)})"


def cam_comparison(
    p: Params | None = None,
    omega: float | None = None,
    laws: Sequence[str] = LAWS,
    out: str | os.PathLike | None = None,
) -> list[str]:
    """The slider's position, speed, acceleration and jerk over one
    revolution at constant crank speed ``omega`` [rad/s] (default
    ``ConstantSpeed().omega``) against the crank angle, beside each cam law
    of ``laws`` (names of ``isl.CHOICES["cam_law"]``) with the same dwell
    angles and stroke: the rise from the right stop x_D = l1 + d to the left
    stop x_D = l1 + e over θ1 → θ2, the return over θ3 → θ4, dwells between
    (θ1..θ4 from :func:`islider_rs.critical_angles`).

    The mechanism's slider speed jumps at the four critical angles (plastic
    impacts): the jumps are marked "impact", the curves not joined across
    them; its acceleration and jerk there are impulses, not drawn. A table
    gives the peak |acceleration| and |jerk| of the mechanism (finite parts)
    and of each law, and their ratios (:func:`cam_peaks`). Writes
    ``out``.png/.svg (default ``cam_comparison``); returns the paths.
    """
    p = Params() if p is None else p
    omega = ConstantSpeed().omega if omega is None else float(omega)
    laws = tuple(laws)
    table = cam_peaks(p, omega, laws)
    t = critical_angles(p)
    deg = 180.0 / np.pi

    fig, axes = new_figure_grid(5, 1, (8.6, 11.8))
    axes = axes[:, 0]
    from matplotlib.lines import Line2D

    mech = _mechanism(p, omega)
    cols = colours(len(laws))
    cams = [_cam(p, omega, law) for law in laws]
    for row, (channel, factor) in enumerate(_PANELS):
        ax = axes[row]
        for law_curves, colour, law in zip(cams, cols, laws, strict=True):
            for i, (th, c) in enumerate(law_curves):
                ax.plot(th * deg, c[row] * factor, color=colour, lw=1.2, ls="--",
                        label=_LAW_TEXT.get(law, law) if i == 0 else None)  # fmt: skip
        for th, c in mech:
            ax.plot(th * deg, c[row] * factor, color="black", lw=1.8)
        for tb in t:
            ax.axvline(tb * deg, color="0.6", lw=0.6, ls=":", zorder=0)
        ax.set_ylabel(_label(channel), fontsize=9)
        ax.set_xlim(0, 360)
        ax.set_xticks(np.arange(0, 361, 45))
        ax.grid(True, lw=0.3, alpha=0.5)
        if row < 3:
            ax.tick_params(labelbottom=False)
    axes[3].set_xlabel("crank angle θ (°)")

    # the impacts: the speed's jumps as vertical markers, labelled
    v_ax = axes[1]
    # the free slide's one-sided speed at θ1, θ2, θ3, θ4 (held: 0); each
    # label on the side of the dwell
    v_free = [mech[1][1][1][0], mech[1][1][1][-1], mech[3][1][1][0], mech[3][1][1][-1]]
    for k, (tb, v) in enumerate(zip(t, v_free, strict=True)):
        v_ax.plot([tb * deg] * 2, [0.0, v], color=_IMPACT, lw=1.4, ls=(0, (2, 1.5)))
        v_ax.plot([tb * deg], [v], marker="o", ms=3.5, color=_IMPACT)
        v_ax.plot([tb * deg], [0.0], marker="o", ms=3.5, mfc="white", color=_IMPACT)
        right = k in (1, 3)
        v_ax.annotate("impact", (tb * deg, 0.5 * v), xytext=(4 if right else -4, 0),
                      textcoords="offset points", fontsize=7.5, color=_IMPACT,
                      ha="left" if right else "right", va="center")  # fmt: skip
    for ax, mark, what in ((axes[2], "v", "acceleration"), (axes[3], "^", "jerk")):
        ax.plot(t * deg, np.zeros(4), marker=mark, ms=5, color=_IMPACT, ls="none")
        ax.text(0.995, 0.03, f"{mark == 'v' and '▼' or '▲'} impacts: the {what} is an "
                "impulse there (not drawn)", transform=ax.transAxes, fontsize=7.5,
                color=_IMPACT, ha="right", va="bottom")  # fmt: skip
    # the critical angles, named on the top axis
    top = axes[0].secondary_xaxis("top")
    top.set_xticks(t * deg, [f"θ{i} = {fmt(a * deg)}°" for i, a in enumerate(t, 1)], fontsize=7.5)

    # the table of peaks
    tax = axes[4]
    tax.axis("off")
    m = table["mechanism"]
    rows = [["mechanism (finite parts)", fmt(m["accel"]), "—", fmt(m["jerk"]), "—"]]
    for law in laws:
        r = table[law]
        rows.append([_LAW_TEXT.get(law, law), fmt(r["accel"]), f"{r['accel_ratio']:.3f}",
                     fmt(r["jerk"]), f"{r['jerk_ratio']:.3f}"])  # fmt: skip
    tab = tax.table(
        cellText=rows,
        colLabels=["", "peak |ẍ_D| (m/s²)", "ratio mechanism / law", "peak |jerk| (m/s³)",
                   "ratio mechanism / law"],
        loc="center",
        cellLoc="center",
    )  # fmt: skip
    tab.auto_set_font_size(False)
    tab.set_fontsize(8.5)
    tab.scale(1.0, 1.5)
    tax.set_title("Peaks over the revolution (the mechanism's: its finite parts only). A ratio "
                  "below 1 is not 'gentler than a cam':\nthe mechanism's speed jumps at θ1 … θ4 "
                  "(impulses: its acceleration and jerk unbounded) are left out of it; a cam "
                  "has none",
                  fontsize=9)  # fmt: skip

    beta = (t[1] - t[0]) * deg
    fig.suptitle(
        f"Slider motion against cam laws with the same dwells and stroke\n"
        f"constant speed ω = {_speed_text(omega)}; stroke d − e = {fmt((p.d - p.e) * 1e3)} mm; "
        f"rise θ1 → θ2 and return θ3 → θ4 over {fmt(beta)}°\n{others_text(p.to_dict(), [])}",
        fontsize=10,
    )
    handles = [Line2D([], [], color="black", lw=1.8, label="mechanism (kinematics)")]
    handles += [
        Line2D([], [], color=c, lw=1.2, ls="--", label=f"cam: {_LAW_TEXT.get(law, law)}")
        for c, law in zip(cols, laws, strict=True)
    ]
    handles.append(
        Line2D([], [], color=_IMPACT, lw=1.4, ls=(0, (2, 1.5)), label="impact: speed jump")
    )
    legend_below(fig, handles, ncols=3)
    return save(fig, output_stem(out, "cam_comparison"))
