"""report.md: the template of :mod:`.template` filled with the numbers, and
every sentence that states a conclusion chosen by comparing them ("holds"
or "does not hold", "between" or "outside", "shorter" or "longer"), so the
report stays true when a parameter or the model changes."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from string import Template
from typing import Any

import numpy as np

from .._params import Params
from .._vocab import PARAMS
from .paper import OMEGA, PAPER, SETTLE_BAND, T_AVG, T_DC, THETA_ROUNDING, VT
from .table import markdown_table
from .template import REPORT

#: A relative difference below this is too small to matter ("hardly").
SIGNIFICANT = 0.01
#: A value read off one of the paper's figures is good to about this.
READ_TOLERANCE = 0.05
#: Two dwell times this close [s] are the same (event location is exact).
SAME_TIME = 1e-9
#: Lengths this close [m] agree with the paper's (given to the millimetre).
SAME_LENGTH = 0.5e-3


def _g2(v: float) -> str:
    """Two significant digits, no exponent: 269.6 -> '270'."""
    return f"{float(f'{v:.2g}'):g}"


def _relative(a: float, b: float) -> float:
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


def _parameters(p: Params) -> str:
    changed = [f"{k} = {v:g}" for k, v in p.to_dict().items() if v != PARAMS[k].default]
    if not changed:
        return "Paper defaults throughout (docs/model.md §1)."
    return "The paper's parameters (docs/model.md §1) except " + ", ".join(changed) + "."


def _stops(st: Mapping[str, float]) -> str:
    """What the slider's speed and acceleration do at a–d and at the stops."""
    jumps = min(st["jump_speed"], st["jump_accel"]) > SIGNIFICANT
    zero = st["held_speed"] == 0.0 and st["held_accel"] == 0.0
    first = "jump at a–d" if jumps else "do not jump at every one of a–d"
    second = (
        "are zero at the stops"
        if zero
        else f"are not zero at the stops (up to {st['held_speed']:.3g} m/s)"
    )
    tail = "as in the paper" if jumps and zero else "unlike the paper"
    return f"The speed and acceleration {first} and {second}, {tail}."


def _dwell_vs_paper(by: Mapping[str, Mapping[str, Any]]) -> str:
    dr = by["dwell_right_exact"]["diff"]
    dl = by["dwell_left_exact"]["diff"]
    if dr > 0 and dl > 0:
        return (
            f"{1e3 * dr:.1f} ms and {1e3 * dl:.1f} ms shorter, as reading them off "
            "sampled curves would give"
        )
    if dr < 0 and dl < 0:
        return (
            f"{-1e3 * dr:.1f} ms and {-1e3 * dl:.1f} ms longer, more than reading them off "
            "sampled curves would give"
        )
    words = [
        f"{abs(1e3 * d):.1f} ms {'shorter' if d > 0 else 'longer' if d < 0 else 'off'}"
        for d in (dr, dl)
    ]
    return f"{words[0]} and {words[1]}"


def _energy_plastic(s: Mapping[str, float]) -> str:
    if s["event_loss_min"] >= 0:
        return "which never adds energy"
    return f"which here adds up to {-s['event_loss_min']:.3g} J at one stage change"


def _energy_continuous(s: Mapping[str, float]) -> str:
    if s["leave_loss_max"] < 0:
        return "creates energy each time the slider leaves a stop"
    if s["leave_loss_min"] < 0:
        return "creates energy at some of the times the slider leaves a stop"
    return "creates no energy when the slider leaves a stop"


def _current_late(pp: Mapping[str, float], pc: Mapping[str, float]) -> str:
    loss = pp["impact_loss_rev"]
    take = (
        f"the stops take {loss:.1f} J per revolution at speed"
        if loss > 0
        else "the stops take no energy at speed"
    )
    if loss > 0 and pp["current_late"] > pc["current_late"]:
        return (
            f"With plastic impacts {take}, so the armature settles near "
            f"{pp['current_late']:.0f} A instead of the {pc['current_late']:.0f} A of the "
            "continuous law."
        )
    return (
        f"With plastic impacts {take}, yet the armature settles near "
        f"{pp['current_late']:.0f} A, no more than the {pc['current_late']:.0f} A of the "
        "continuous law."
    )


def _both(values: tuple[bool, bool], yes: str, no: str) -> str:
    """One word for two runs (plastic, continuous), or both with the run."""
    if all(values):
        return yes
    if not any(values):
        return no
    return " / ".join(
        f"{yes if v else no} ({name})"
        for v, name in zip(values, ("plastic", "continuous"), strict=True)
    )


def _settle(pp: Mapping[str, float], pc: Mapping[str, float]) -> tuple[str, str]:
    """(how the one-revolution mean settles, how that compares with the paper)."""
    band = f"±{100 * SETTLE_BAND:g} %"
    ts = (pp["t_settle"], pc["t_settle"])
    if all(math.isfinite(t) for t in ts):
        settle = f"stays within {band} from t = {ts[0]:.2f} s / {ts[1]:.2f} s on"
    else:
        shown = " / ".join(f"{t:.2f} s" if math.isfinite(t) else "never" for t in ts)
        settle = f"settles within {band} at t = {shown} (never: not by t = {T_DC:g} s)"
    paper = PAPER["t_mean"]
    finite = [t for t in ts if math.isfinite(t)]
    if len(finite) == 2 and all(t < paper for t in finite):
        vs = f"; ours settles earlier than {paper:g} s"
    elif len(finite) == 2 and all(t > paper for t in finite):
        vs = f"; ours settles later than {paper:g} s"
    else:
        vs = f"; ours settles on both sides of {paper:g} s or not at all"
    return settle, vs


def _current_vs_paper(pp: Mapping[str, float], pc: Mapping[str, float]) -> str:
    peak = PAPER["current_peak"]
    ours = (pp["current_peak"], pc["current_peak"])
    if all(_relative(c, peak) <= READ_TOLERANCE for c in ours):
        return f"; ours agree with that within the {100 * READ_TOLERANCE:g} % a reading allows"
    if all(c < peak for c in ours):
        return "; ours are lower"
    if all(c > peak for c in ours):
        return "; ours are higher"
    return "; ours lie on both sides of it"


def _claim(tq: Mapping[str, Mapping[str, float]]) -> str:
    spring = tq["spring"]["diff_rms"]
    pneumatic = tq["pneumatic"]
    if spring > max(pneumatic["diff_rms"], SIGNIFICANT * pneumatic["rms"]):
        return f"So at {OMEGA:g} rad/s the claim holds for the torque."
    return (
        f"So at {OMEGA:g} rad/s the claim does not hold for the torque: the spring changes "
        f"it by less than {100 * SIGNIFICANT:g} % of its RMS."
    )


def _hooke(tq: Mapping[str, Mapping[str, float]]) -> str:
    h, s = tq["hooke"]["diff_rms"], tq["spring"]["diff_rms"]
    return f"only {h:.4f} N m" if h < s else f"{h:.4f} N m, no less"


def _dc_matters(pp: Mapping[str, float], sp: Mapping[str, float]) -> str:
    keys = ("omega_avg_late", "omega_fluct", "current_peak")
    if all(_relative(pp[k], sp[k]) < SIGNIFICANT for k in keys):
        return "hardly matters"
    return "matters"


def _faster(pp: Mapping[str, float], sp: Mapping[str, float]) -> str:
    gain = sp["t_reach"] - pp["t_reach"]  # > 0: the pneumatic startup is faster
    ms = f"{abs(gain) * 1e3:.1f} ms"
    if not math.isfinite(gain) or abs(gain) < SIGNIFICANT * pp["t_reach"]:
        return (
            'we cannot see the "faster responses" of the pneumatic model in the startup: '
            f"the two startups differ by {ms} in the time to reach the mean speed"
        )
    if gain > 0:
        return (
            'we see the "faster responses" of the pneumatic model in the startup: it '
            f"reaches the mean speed {ms} earlier"
        )
    return (
        'we do not see the "faster responses" of the pneumatic model in the startup: it '
        f"reaches the mean speed {ms} later than the spring model"
    )


def _impulses(kin_loss: float) -> str:
    if kin_loss > 0:
        return (
            "Even at constant speed the plastic law needs angular impulses from the drive at\n"
            f"  each stage change ({kin_loss:.3f} J per revolution at {OMEGA:g} rad/s, not drawn "
            "in the\n  torque plot)."
        )
    return (
        f"At constant speed ({OMEGA:g} rad/s) the plastic law needs no angular impulses "
        "from the drive:\n  no energy is lost at the stage changes."
    )


def _startup_stops(r: Any, first: int = 4) -> str:
    """A markdown table of the stops' figures per revolution of the run
    ``r`` (the core's per-event values, grouped by revolution)."""
    ev = r.events
    starts = np.flatnonzero(ev.revolution_start)
    rows = []
    for n, (i0, i1) in enumerate(zip(starts[:-1], starts[1:], strict=True), start=1):
        cells = {}
        for side, stop, stage in (("right", "right_stop", 1), ("left", "left_stop", 2)):
            hit = [j for j in range(i0, i1) if ev.constraint[j] == stop]
            leave = [
                j
                for j in range(i0, i1)
                if ev.constraint[j] == "cylinder_free_length" and ev.from_stage[j] == stage
            ]
            cells[side] = (
                max(abs(ev.slider_speed_before[j]) for j in hit) if hit else np.nan,
                max(ev.constraint_impulse[j] for j in hit) if hit else np.nan,
                sum(ev.energy_lost[j] for j in hit),
                sum(ev.energy_lost[j] for j in leave),
            )
        rows.append((n, float(ev.t[i0]), cells))
    if not rows:
        return "(no complete revolution)"
    shown = rows if len(rows) <= first + 1 else [*rows[:first], None, rows[-1]]
    lines = [
        "| revolution | from t [s] | right stop: speed [m/s], impulse [N s], "
        "lost arriving / leaving [J] | left stop: speed, impulse, lost arriving / leaving |",
        "|---|---|---|---|",
    ]
    for row in shown:
        if row is None:
            lines.append("| … | | | |")
            continue
        n, t, c = row
        cols = [f"{v[0]:.3f}, {v[1]:.3f}, {v[2]:.2f} / {v[3]:.2f}" for v in (c["right"], c["left"])]
        lines.append(f"| {n} | {t:.3f} | {cols[0]} | {cols[1]} |")
    m = r.metrics
    lines.append("")
    lines.append(
        f"The motor's current peaks at {m['current_peak_run']:.1f} A "
        f"(t = {m['t_current_peak_run']:.3f} s) in the run-up, against "
        f"{m['current_peak']:.1f} A in the last revolution: the start-up, not "
        "the running machine, sizes the drive's peak current."
    )
    return "\n".join(lines)


def report_fields(
    p: Params,
    rows: list[dict[str, Any]],
    stats: Mapping[str, Mapping[str, float]],
    tq: Mapping[str, Mapping[str, float]],
    stops: Mapping[str, float],
    kin_loss: float,
    dt_kin: float,
    dt_dc: float,
    startup_run: Any = None,
) -> dict[str, str]:
    """Every field of the template: numbers formatted, conclusions computed.

    rows: :func:`.table.table_rows`; stats: :func:`.runs.startup` of each
    DC run; tq: :func:`.runs.torques`; stops: :func:`.runs.stop_behaviour`
    of the constant-speed pneumatic run; kin_loss: its impact loss per
    revolution [J]; dt_kin, dt_dc: the time steps [s].
    """
    by = {r["key"]: r for r in rows}
    pp, pc = stats["dc_pneumatic_plastic"], stats["dc_pneumatic_continuous"]
    sp = stats["dc_spring_plastic"]
    max_dth = max(abs(by[f"theta{i}"]["diff"]) for i in range(1, 5))
    lo, hi = sorted((pp["omega_avg_late"], pc["omega_avg_late"]))
    x_off = max(abs(by["x_min"]["diff"]), abs(by["x_max"]["diff"]))
    dwell_off = max(
        abs(by["dwell_right"]["ours"] - by["dwell_right_exact"]["ours"]),
        abs(by["dwell_left"]["ours"] - by["dwell_left_exact"]["ours"]),
    )
    band = 1 + SETTLE_BAND
    overshoot = (
        pp["omega_max"] > band * pp["omega_avg_late"],
        pc["omega_max"] > band * pc["omega_avg_late"],
    )
    settle, settle_vs_paper = _settle(pp, pc)
    w = pp["omega_avg_late"]
    return {
        "parameters": _parameters(p),
        "dt_kin_ms": f"{dt_kin * 1e3:g}",
        "dt_dc": f"{dt_dc:g}",
        "omega": f"{OMEGA:g}",
        "vt": f"{VT:g}",
        "t_avg": f"{T_AVG:g}",
        "t_dc": f"{T_DC:g}",
        # Fig. 5
        "stops": _stops(stops),
        "x_min": f"{by['x_min']['ours']:.4f}",
        "x_max": f"{by['x_max']['ours']:.4f}",
        "paper_x_min": f"{PAPER['x_min']:g}",
        "paper_x_max": f"{PAPER['x_max']:g}",
        "x_agree": (
            ", the same to the millimetre"
            if x_off <= SAME_LENGTH
            else f", up to {x_off * 1e3:.1f} mm off"
        ),
        "dwell_equal": (
            "equal" if dwell_off <= SAME_TIME else f"differ by up to {dwell_off * 1e6:.3g} µs from"
        ),
        "paper_dwell_right": f"{PAPER['dwell_right']:g}",
        "paper_dwell_left": f"{PAPER['dwell_left']:g}",
        "dwell_vs_paper": _dwell_vs_paper(by),
        "theta_rounding": f"{THETA_ROUNDING:g}",
        "max_dtheta": f"{max_dth:.3f}",
        "theta_agree": (
            ", within its rounding" if max_dth <= THETA_ROUNDING / 2 else ", more than its rounding"
        ),
        # Fig. 6
        "plastic_energy": _energy_plastic(pp),
        "continuous_energy": _energy_continuous(pc),
        "omega_plastic": f"{pp['omega_avg_late']:.1f}",
        "omega_continuous": f"{pc['omega_avg_late']:.1f}",
        "paper_omega": f"{PAPER['omega_mean']:g}",
        "between": (
            "lies between the two" if lo <= PAPER["omega_mean"] <= hi else "lies outside both"
        ),
        "current_late": _current_late(pp, pc),
        "t_reach_plastic": f"{pp['t_reach']:.3f}",
        "t_reach_continuous": f"{pc['t_reach']:.3f}",
        "overshoot": _both(overshoot, "overshoots", "does not overshoot"),
        "settle": settle,
        "settle_vs_paper": settle_vs_paper,
        "current_peak_plastic": f"{pp['current_peak']:.1f}",
        "t_current_peak": f"{pp['t_current_peak']:.3f}",
        "current_peak_continuous": f"{pc['current_peak']:.1f}",
        "paper_current_axis": f"{PAPER['current_axis']:g}",
        "paper_current_peak": f"{PAPER['current_peak']:g}",
        "current_vs_paper": _current_vs_paper(pp, pc),
        # torque
        "torque_pneumatic": f"{tq['pneumatic']['rms']:.3f}",
        "torque_spring_diff": f"{tq['spring']['diff_rms']:.3f}",
        "torque_spring": f"{tq['spring']['rms']:.3f}",
        "torque_spring_percent": f"{100 * (tq['spring']['rms'] / tq['pneumatic']['rms'] - 1):+.1f}",
        "torque_hooke": _hooke(tq),
        "claim": _claim(tq),
        "dc_matters": _dc_matters(pp, sp),
        "inertia_growth": f"{w:.0f}² / {OMEGA:g}² ≈ {_g2((w / OMEGA) ** 2)}",
        "omega_late_pneumatic": f"{pp['omega_avg_late']:.3f}",
        "omega_late_spring": f"{sp['omega_avg_late']:.3f}",
        "fluct_pneumatic": f"{pp['omega_fluct']:.4f}",
        "fluct_spring": f"{sp['omega_fluct']:.4f}",
        "peak_pneumatic": f"{pp['current_peak']:.2f}",
        "peak_spring": f"{sp['current_peak']:.2f}",
        "k": f"{p.k:g}",
        "faster": _faster(pp, sp),
        # the rest
        "table": markdown_table(rows),
        "impulses": _impulses(kin_loss),
        "paper_mu": f"{PARAMS['mu'].default:g}",
        "startup_stops": "" if startup_run is None else _startup_stops(startup_run),
    }


def report_text(fields: Mapping[str, str]) -> str:
    """The report: the template with its fields filled (all of them)."""
    return Template(REPORT).substitute(fields)


def write_report(out: Path, fields: Mapping[str, str]) -> str:
    path = out / "report.md"
    path.write_text(report_text(fields), encoding="utf-8")
    return str(path)
