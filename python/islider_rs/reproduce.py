"""Reproduce the paper's section 5 (Fig. 5, Fig. 6 and its numbers) side by side
with ours: figures (PNG + SVG), a table (stdout, table.md, table.csv) and a
one-page report.md.

Everything physical comes from the Rust core (:func:`islider_rs.simulate`,
:func:`islider_rs.critical_angles`); this module only runs it, plots and writes.

    >>> from islider_rs.reproduce import reproduce
    >>> out = reproduce("islider-reproduce")        # doctest: +SKIP
    >>> [r["key"] for r in out["rows"]][:4]          # doctest: +SKIP
    ['theta1', 'theta2', 'theta3', 'theta4']
"""

from __future__ import annotations

import csv
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from ._api import Result, critical_angles, simulate
from ._drives import ConstantSpeed, DcMotor
from ._params import Params

# What the paper states (section 5). The peak current is read from Fig. 6b only.
PAPER = {
    "theta_deg": (39.9, 124.5, 235.5, 320.1),
    "dwell_right": 0.346,  # s, at 4 rad/s
    "dwell_left": 0.482,  # s
    "x_min": 0.055,  # m
    "x_max": 0.095,  # m
    "omega_mean": 70.0,  # rad/s, "reaches its averaged speed 70 rad/s after 0.8 s"
    "t_mean": 0.8,  # s
    "current_peak": 80.0,  # A, read from Fig. 6b (no number in the text)
}

OMEGA = 4.0  # rad/s, section 5.1
VT = 60.0  # V, section 5.2
T_DC = 1.4  # s, the span of Fig. 6
T_AVG = 0.8  # s, the speed is averaged over [T_AVG, T_DC]
SETTLE_BAND = 0.02  # the one-revolution mean speed stays within ±2 % of it

_STAGE_COLOR = {1: "#cfe3f7", 2: "#fde2c4", 3: None}
_STAGE_NAME = {1: "1 compression", 2: "2 extension", 3: "3 free slide"}


# --------------------------------------------------------------------- runs


def _runs(p: Params, quick: bool) -> dict[str, Any]:
    """Every simulation the reproduction needs, with their timings."""
    # At constant speed nothing is integrated (θ = ω t): dt only sets the
    # sampling of the curves; 1 ms resolves every jump to < 0.23° of crank.
    dt_kin = 1e-3 if quick else 5e-4
    dt_dc = 5e-4 if quick else 1e-4
    two_revs = 2 * 2 * math.pi / OMEGA
    runs: dict[str, Any] = {"dt_kin": dt_kin, "dt_dc": dt_dc, "seconds": {}}

    def timed(name: str, *args, **kw) -> Result:
        t0 = time.perf_counter()
        r = simulate(*args, **kw)
        runs["seconds"][name] = time.perf_counter() - t0
        return r

    const = ConstantSpeed(OMEGA)
    for cyl in ("pneumatic", "spring", "hooke"):
        runs[f"kin_{cyl}"] = timed(f"kin_{cyl}", p, const, two_revs, dt=dt_kin, cylinder=cyl)
    runs["kin_conv"] = timed("kin_conv", p, const, two_revs, dt=dt_kin, mechanism="conventional")
    dc = DcMotor(vt=VT)
    for cyl in ("pneumatic", "spring"):
        for imp in ("plastic", "continuous"):
            name = f"dc_{cyl}_{imp}"
            runs[name] = timed(name, p, dc, T_DC, dt=dt_dc, cylinder=cyl, impact=imp)
    return runs


def _startup(r: Result) -> dict[str, float]:
    """Fig. 6 numbers of one DC startup run."""
    late = r.t >= T_AVG - 1e-12
    mean = float(np.mean(r.omega[late]))
    reached = np.nonzero(r.omega >= mean)[0]
    return {
        "t_settle": _settling_time(r, mean),
        "omega_avg_late": mean,
        "omega_mean_rev": float(r.metrics["omega_mean"]),
        "omega_fluct": float(r.metrics["omega_fluctuation"]),
        "t_reach": float(r.t[reached[0]]) if reached.size else math.nan,
        "current_peak": float(np.max(np.abs(r.current))),
        "t_current_peak": float(r.t[np.argmax(np.abs(r.current))]),
        "current_late": float(np.mean(r.current[late])),
        "impact_loss_rev": float(r.metrics["impact_loss"]),
        "dwell_right": float(r.metrics["dwell_right"]),
        "dwell_left": float(r.metrics["dwell_left"]),
    }


def _settling_time(r: Result, mean: float, band: float = SETTLE_BAND) -> float:
    """First t after which the speed averaged over one revolution (a running
    mean, window = the last revolution's period) stays within ±band of ``mean``."""
    dt = float(r.t[1] - r.t[0])
    period = float(r.metrics["period"])
    n = int(round(period / dt)) if math.isfinite(period) else 0
    if n < 1 or n >= len(r.t):
        return math.nan
    run = np.convolve(r.omega, np.ones(n) / n, mode="valid")
    centre = r.t[: len(run)] + 0.5 * (n - 1) * dt
    bad = np.nonzero(np.abs(run - mean) > band * abs(mean))[0]
    if bad.size == 0:
        return float(centre[0])
    return float(centre[bad[-1] + 1]) if bad[-1] + 1 < len(run) else math.nan


# ------------------------------------------------------------------ figures


def _figure(nrows: int, ncols: int, size: tuple[float, float]):
    # The object-oriented API: no pyplot, no global state, works headless.
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


def _save(fig, out: Path, stem: str) -> list[str]:
    files = []
    for ext in ("png", "svg"):
        path = out / f"{stem}.{ext}"
        fig.savefig(path, dpi=150 if ext == "png" else None)
        files.append(str(path))
    return files


def _stage_spans(t: np.ndarray, stage: np.ndarray) -> list[tuple[float, float, int]]:
    """Contiguous (start, end, stage) runs of the sampled stage series."""
    cut = np.nonzero(np.diff(stage))[0] + 1
    starts = np.concatenate(([0], cut))
    ends = np.concatenate((cut, [len(t) - 1]))
    return [(float(t[a]), float(t[b]), int(stage[a])) for a, b in zip(starts, ends, strict=True)]


def _shade(ax, spans, label: bool) -> None:
    for a, b, s in spans:
        if _STAGE_COLOR[s]:
            ax.axvspan(a, b, color=_STAGE_COLOR[s], lw=0, zorder=0)
        if label:
            ax.text(
                (a + b) / 2,
                0.97,
                str(s),
                transform=ax.get_xaxis_transform(),
                ha="center",
                va="top",
                fontsize=8,
                color="0.35",
            )


def _fig5(runs, out: Path) -> list[str]:
    r, c = runs["kin_pneumatic"], runs["kin_conv"]
    spans = _stage_spans(r.t, r.stage)
    fig, axes = _figure(2, 2, (11, 7))
    panels = [
        ("xd", "xd", r"slider position $x_D$ (m)", "(a) slider position"),
        ("xd_dot", "xd_dot", r"slider speed $\dot x_D$ (m/s)", "(b) slider speed"),
        (
            "xd_ddot",
            "xd_ddot",
            r"slider acceleration $\ddot x_D$ (m/s$^2$)",
            "(c) slider acceleration",
        ),
        ("x", "x", r"cylinder length $x$ (m)", "(d) current length of the pneumatic cylinder"),
    ]
    for ax, (ki, kc, ylabel, title) in zip(axes.ravel(), panels, strict=True):
        _shade(ax, spans, label=True)
        ax.plot(r.t, getattr(r, ki), "-", color="C0", lw=1.4, label="intermittent")
        ax.plot(c.t, getattr(c, kc), "--", color="C3", lw=1.1, label="conventional")
        ax.set_xlim(0, r.t[-1])
        ax.set_xlabel("time t (s)")
        ax.set_ylabel(ylabel)
        ax.set_title(title, loc="left", fontsize=10)
        ax.grid(alpha=0.3, lw=0.5)
        ax.margins(y=0.12)
    # Points a, b, c, d of the first cycle (ends and starts of the stops).
    ax = axes[0, 0]
    for ev, name in zip(list(r.events)[:4], "abcd", strict=False):
        xd = float(np.interp(ev.t, r.t, r.xd))
        ax.plot([ev.t], [xd], "o", color="k", ms=4, zorder=5)
        dy = 0.008 if name in "ad" else -0.008
        ax.annotate(
            name, (ev.t, xd), (ev.t + 0.03, xd + dy), fontsize=11, weight="bold", va="center"
        )
    from matplotlib.patches import Patch

    handles, _ = axes[0, 0].get_legend_handles_labels()
    handles += [Patch(color=_STAGE_COLOR[s], label=f"stage {_STAGE_NAME[s]}") for s in (1, 2)]
    axes[0, 1].legend(handles=handles, fontsize=8, loc="lower right")
    fig.suptitle(
        f"Fig. 5 — intermittent vs conventional slider–crank at constant "
        f"$\\dot\\theta$ = {OMEGA:g} rad/s, $\\theta_0$ = 0, two revolutions "
        "(stage numbers on top)",
        fontsize=11,
    )
    return _save(fig, out, "fig5")


def _fig6(runs, out: Path, cylinder: str, stem: str, stats) -> list[str]:
    fig, axes = _figure(1, 2, (11, 4.2))
    (ax_w, ax_i) = axes[0]
    styles = {"plastic": ("-", "C0", 1.1), "continuous": ("-", "C3", 0.9)}
    for imp, (ls, col, lw) in styles.items():
        r = runs[f"dc_{cylinder}_{imp}"]
        s = stats[f"dc_{cylinder}_{imp}"]
        ax_w.plot(
            r.t,
            r.omega,
            ls,
            color=col,
            lw=lw,
            label=f"{imp} impacts (mean {s['omega_avg_late']:.1f} rad/s)",
        )
        ax_w.hlines(s["omega_avg_late"], T_AVG, T_DC, color=col, lw=2.2, alpha=0.8)
        ax_i.plot(
            r.t,
            r.current,
            ls,
            color=col,
            lw=lw,
            label=f"{imp} impacts (peak {s['current_peak']:.1f} A)",
        )
    ax_w.axhline(PAPER["omega_mean"], color="k", ls=":", lw=1, label="paper: mean 70 rad/s")
    ax_w.axvline(T_AVG, color="0.5", ls=":", lw=1)
    ax_i.axhline(
        PAPER["current_peak"],
        color="k",
        ls=":",
        lw=1,
        label="paper: peak ≈ 80 A (read from Fig. 6b)",
    )
    ax_w.set_ylabel(r"crank speed $\dot\theta$ (rad/s)")
    ax_i.set_ylabel(r"armature current $i_a$ (A)")
    ax_w.set_title("(a) crank angular speed", loc="left", fontsize=10)
    ax_i.set_title("(b) armature current", loc="left", fontsize=10)
    for ax in (ax_w, ax_i):
        ax.set_xlim(0, T_DC)
        ax.set_ylim(bottom=0)
        ax.set_xlabel("time t (s)")
        ax.grid(alpha=0.3, lw=0.5)
        ax.legend(fontsize=8, loc="lower right")
    ax_w.set_ylim(0, 1.18 * ax_w.get_ylim()[1])
    ax_i.set_ylim(0, 1.35 * ax_i.get_ylim()[1])
    fig.suptitle(
        f"Fig. 6 — startup from rest with the separately excited DC motor "
        f"($V_T$ = {VT:g} V, paper's motor values), {cylinder.upper()} cylinder model\n"
        f"thick bars: mean over t ∈ [{T_AVG:g}, {T_DC:g}] s; dotted: the paper's numbers",
        fontsize=10.5,
    )
    return _save(fig, out, stem)


def _torque_fig(runs, out: Path, tq) -> list[str]:
    base = runs["kin_pneumatic"]
    one = base.t <= 2 * math.pi / OMEGA + 1e-12
    deg = np.degrees(base.theta[one])
    spans = _stage_spans(deg, base.stage[one])
    fig, axes = _figure(2, 1, (9, 6.5))
    ax, axd = axes[:, 0]
    labels = {
        "pneumatic": "pneumatic",
        "spring": "spring, paper's law (39)",
        "hooke": "spring, Hooke's law",
    }
    styles = {"pneumatic": ("-", "C0", 1.5), "spring": ("--", "C2", 1.3), "hooke": (":", "C4", 1.3)}
    for cyl in ("pneumatic", "spring", "hooke"):
        r = runs[f"kin_{cyl}"]
        ls, col, lw = styles[cyl]
        ax.plot(
            deg,
            r.torque[one],
            ls,
            color=col,
            lw=lw,
            label=f"{labels[cyl]} (RMS {tq[cyl]['rms']:.3f} N m)",
        )
        if cyl != "pneumatic":
            axd.plot(
                deg,
                r.torque[one] - base.torque[one],
                ls,
                color=col,
                lw=lw,
                label=f"{labels[cyl]} − pneumatic (RMS {tq[cyl]['diff_rms']:.3f} N m)",
            )
    for a in (ax, axd):
        _shade(a, spans, label=True)
        a.axhline(0, color="0.4", lw=0.6)
        a.set_xlim(0, 360)
        a.set_xticks(np.arange(0, 361, 45))
        a.grid(alpha=0.3, lw=0.5)
        a.margins(y=0.15)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, 0.93))
    lo, hi = axd.get_ylim()
    axd.set_ylim(lo, hi + 0.45 * (hi - lo))  # an empty band on top for the legend
    axd.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, 0.93), ncols=2)
    ax.set_ylabel(r"driving torque $\tau_a$ (N m)")
    axd.set_ylabel(r"$\Delta\tau_a$ (N m)")
    axd.set_xlabel(r"crank angle $\theta$ (deg)")
    ax.set_title(
        f"(a) torque to drive the crank at a constant {OMEGA:g} rad/s "
        "(inverse dynamics, impulses at the stage changes not drawn)",
        loc="left",
        fontsize=9.5,
    )
    axd.set_title("(b) difference from the pneumatic model", loc="left", fontsize=9.5)
    fig.suptitle(
        "Driving torque over one revolution: pneumatic vs spring cylinder (stage numbers on top)",
        fontsize=11,
    )
    return _save(fig, out, "torque")


# -------------------------------------------------------------------- table


def _row(key, quantity, case, unit, paper, ours, note="") -> dict[str, Any]:
    diff = ours - paper if isinstance(paper, (int, float)) and not math.isnan(paper) else math.nan
    return {
        "key": key,
        "quantity": quantity,
        "case": case,
        "unit": unit,
        "paper": paper,
        "ours": ours,
        "diff": diff,
        "note": note,
    }


def _table(p: Params, runs, stats, tq) -> list[dict[str, Any]]:
    nan = math.nan
    crit = critical_angles(p)
    th = np.degrees(crit)
    m = runs["kin_pneumatic"].metrics
    k4 = f"{OMEGA:g} rad/s"
    rows = [
        _row(
            f"theta{i + 1}",
            f"critical angle θ{i + 1}",
            "geometry",
            "deg",
            PAPER["theta_deg"][i],
            float(th[i]),
            "eqs. (1), (5)",
        )
        for i in range(4)
    ]
    rows += [
        _row(
            "dwell_right",
            "dwell at the right stop (stage 1)",
            k4,
            "s",
            PAPER["dwell_right"],
            float(m["dwell_right"]),
            "metrics['dwell_right']",
        ),
        _row(
            "dwell_right_exact",
            "  exact 2θ1/ω",
            k4,
            "s",
            PAPER["dwell_right"],
            float(2 * crit[0] / OMEGA),
            "paper read it off sampled curves",
        ),
        _row(
            "dwell_left",
            "dwell at the left stop (stage 2)",
            k4,
            "s",
            PAPER["dwell_left"],
            float(m["dwell_left"]),
            "metrics['dwell_left']",
        ),
        _row(
            "dwell_left_exact",
            "  exact (θ3 − θ2)/ω",
            k4,
            "s",
            PAPER["dwell_left"],
            float((crit[2] - crit[1]) / OMEGA),
            "",
        ),
        _row(
            "x_min",
            "cylinder length, minimum",
            k4,
            "m",
            PAPER["x_min"],
            float(m["x_min"]),
            "Fig. 5d",
        ),
        _row(
            "x_max",
            "cylinder length, maximum",
            k4,
            "m",
            PAPER["x_max"],
            float(m["x_max"]),
            "Fig. 5d",
        ),
    ]
    for cyl in ("pneumatic", "spring"):
        for imp in ("plastic", "continuous"):
            s = stats[f"dc_{cyl}_{imp}"]
            case = f"DC, {cyl}, {imp}"
            rows += [
                _row(
                    f"omega_avg_{cyl}_{imp}",
                    "mean crank speed, t ∈ [0.8, 1.4] s",
                    case,
                    "rad/s",
                    PAPER["omega_mean"],
                    s["omega_avg_late"],
                    "Fig. 6a",
                ),
                _row(
                    f"omega_mean_{cyl}_{imp}",
                    "  mean crank speed, last revolution",
                    case,
                    "rad/s",
                    PAPER["omega_mean"],
                    s["omega_mean_rev"],
                    "metrics['omega_mean']",
                ),
                _row(
                    f"t_reach_{cyl}_{imp}",
                    "  first t with θ̇ ≥ that mean",
                    case,
                    "s",
                    PAPER["t_mean"],
                    s["t_reach"],
                    "paper: 'after 0.8 s'",
                ),
                _row(
                    f"t_settle_{cyl}_{imp}",
                    "  settled: 1-rev mean within ±2 % after",
                    case,
                    "s",
                    PAPER["t_mean"],
                    s["t_settle"],
                    "running mean, 1 revolution",
                ),
                _row(
                    f"current_peak_{cyl}_{imp}",
                    "  peak armature current",
                    case,
                    "A",
                    PAPER["current_peak"],
                    s["current_peak"],
                    f"at t = {s['t_current_peak']:.3f} s; paper: read from Fig. 6b",
                ),
                _row(
                    f"omega_fluct_{cyl}_{imp}",
                    "  speed fluctuation (max − min)/mean",
                    case,
                    "1",
                    nan,
                    s["omega_fluct"],
                    "last revolution",
                ),
            ]
    for cyl in ("pneumatic", "spring", "hooke"):
        rows.append(
            _row(
                f"torque_rms_{cyl}",
                "RMS driving torque",
                f"{k4}, {cyl}",
                "N m",
                nan,
                tq[cyl]["rms"],
                "last complete revolution",
            )
        )
    for cyl in ("spring", "hooke"):
        rows.append(
            _row(
                f"torque_diff_rms_{cyl}",
                "  RMS of (model − pneumatic) torque",
                f"{k4}, {cyl}",
                "N m",
                nan,
                tq[cyl]["diff_rms"],
                "one revolution from θ = 0",
            )
        )
    return rows


def _fmt(v: Any, unit: str) -> str:
    if isinstance(v, str):
        return v
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if unit == "deg":
        return f"{v:.3f}"
    if unit == "s":
        return f"{v:.6f}" if abs(v) < 10 else f"{v:.3f}"
    if unit == "m":
        return f"{v:.6f}" if abs(v) >= 5e-7 else "0.000000"
    return f"{v:.4g}" if abs(v) < 1 else f"{v:.2f}"


def _paper_fmt(row) -> str:
    v = row["paper"]
    if isinstance(v, float) and math.isnan(v):
        return "—"
    if row["key"].startswith("current_peak"):
        return "≈80 (fig.)"
    if row["key"].startswith(("omega_avg", "omega_mean")):
        return "≈70"
    if row["key"].startswith(("t_reach", "t_settle")):
        return "≈0.8"
    return f"{v:g}"


def _markdown_table(rows) -> str:
    lines = [
        "| quantity | case | unit | paper | ours | ours − paper | note |",
        "|---|---|---|---:|---:|---:|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['quantity'].strip()} | {r['case']} | {r['unit']} | {_paper_fmt(r)} | "
            f"{_fmt(r['ours'], r['unit'])} | {_fmt(r['diff'], r['unit'])} | {r['note']} |"
        )
    return "\n".join(lines) + "\n"


def _text_table(rows) -> str:
    w = max(len(r["quantity"]) for r in rows)
    wc = max(len(r["case"]) for r in rows)
    head = (
        f"{'quantity':<{w}}  {'case':<{wc}}  {'unit':>5}  {'paper':>12}  {'ours':>10}  "
        f"{'ours-paper':>10}"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r['quantity']:<{w}}  {r['case']:<{wc}}  {r['unit']:>5}  {_paper_fmt(r):>12}  "
            f"{_fmt(r['ours'], r['unit']):>10}  {_fmt(r['diff'], r['unit']):>10}"
        )
    return "\n".join(lines)


def _write_tables(rows, out: Path) -> list[str]:
    md = out / "table.md"
    md.write_text(_markdown_table(rows), encoding="utf-8")
    path = out / "table.csv"
    with path.open("w", newline="", encoding="utf-8") as f:
        names = ["key", "quantity", "case", "unit", "paper", "ours", "diff", "note"]
        w = csv.DictWriter(f, fieldnames=names)
        w.writeheader()
        for r in rows:
            w.writerow(
                {
                    k: (
                        ""
                        if isinstance(v, float) and math.isnan(v)
                        else (v.strip() if isinstance(v, str) else repr(float(v)))
                    )
                    for k, v in r.items()
                }
            )
    return [str(md), str(path)]


# ------------------------------------------------------------------- report


def _report(rows, runs, stats, tq, out: Path) -> str:
    by = {r["key"]: r for r in rows}
    pp, pc = stats["dc_pneumatic_plastic"], stats["dc_pneumatic_continuous"]
    sp = stats["dc_spring_plastic"]
    kin_loss = runs["kin_pneumatic"].metrics["impact_loss"]
    max_dth = max(abs(by[f"theta{i}"]["diff"]) for i in range(1, 5))
    lo, hi = sorted((pp["omega_avg_late"], pc["omega_avg_late"]))
    between = "lies between the two" if lo <= PAPER["omega_mean"] <= hi else "lies outside both"
    text = f"""# islider_rs reproduces Fung, Chiang & Chen (2009), section 5

Paper defaults throughout (MODEL.md section 1). Generated by
`islider reproduce` (`islider_rs.reproduce.reproduce`); constant-speed curves
sampled every {runs["dt_kin"] * 1e3:g} ms (nothing is integrated there), DC
startup integrated with event-located RK4 at dt = {runs["dt_dc"]:g} s.

## Fig. 5 — constant crank speed {OMEGA:g} rad/s, two revolutions from θ0 = 0

![Fig. 5](fig5.png)

Solid: intermittent mechanism; dashed: the conventional slider–crank
(stage-3 equations for every θ, no stops). Shading and the numbers on top
mark the stages (1 compression at the right stop, 2 extension at the left
stop, 3 free slide); a–d are the paper's points (end of stage 1, start and
end of stage 2, start of stage 1). The speed and acceleration jump at a–d
and are zero at the stops, as in the paper. The cylinder length spans
{by["x_min"]["ours"]:.4f}–{by["x_max"]["ours"]:.4f} m (paper 0.055–0.095 m).
The dwell times come from the located stage changes and equal the exact
2θ1/ω and (θ3 − θ2)/ω; the paper's 0.346 s and 0.482 s are
{1e3 * by["dwell_right_exact"]["diff"]:.1f} ms and {1e3 * by["dwell_left_exact"]["diff"]:.1f} ms
shorter, as reading them off sampled curves would give. The critical angles
differ from the paper's (rounded to 0.1°) by at most {max_dth:.3f}°.

## Fig. 6 — startup with the SEDC motor (VT = {VT:g} V, from rest, ia(0) = 0)

![Fig. 6, pneumatic](fig6.png)

![Fig. 6, spring](fig6_spring.png)

Primary model: the **pneumatic** cylinder (the paper's Fig. 6 does not say
which; Fig. 5d is the pneumatic one); θ0 = 0 ("an initial input displacement is
chosen"). Two impact laws at the stage changes (MODEL.md section 6): **plastic**
(our default: the one-degree-of-freedom inelastic impact, which never adds energy)
and **continuous** (θ̇ carried across the switch unchanged, which is what a naive
change of equations does and which creates energy each time the slider leaves a
stop). Mean speed over [0.8, 1.4] s: plastic {pp["omega_avg_late"]:.1f} rad/s,
continuous {pc["omega_avg_late"]:.1f} rad/s; the paper's 70 rad/s {between}.
With plastic impacts the stops take {pp["impact_loss_rev"]:.1f} J per revolution at
speed, so the armature settles near {pp["current_late"]:.0f} A instead of the
{pc["current_late"]:.0f} A of the continuous law. The speed first reaches its later
mean at t = {pp["t_reach"]:.3f} s (plastic) / {pc["t_reach"]:.3f} s (continuous),
overshoots, and its one-revolution mean stays within ±2 % from
t = {pp["t_settle"]:.2f} s / {pc["t_settle"]:.2f} s on; the paper says the speed
"reaches its averaged speed 70 rad/s after 0.8 s". The current peaks at {pp["current_peak"]:.1f} A
(t = {pp["t_current_peak"]:.3f} s, plastic) and {pc["current_peak"]:.1f} A
(continuous); the paper gives no number, only Fig. 6b (axis to 100 A, a peak of
roughly 80 A as read).

## Driving torque at {OMEGA:g} rad/s — pneumatic vs spring

![torque](torque.png)

The paper concludes that "the pneumatic model solutions are closer to the
kinematic solutions". At constant speed the pneumatic cylinder does no work, so
its torque is the inertia, gravity and friction torque of the kinematic motion
alone (RMS {tq["pneumatic"]["rms"]:.3f} N m). The spring of the paper's law (39),
whose force is k·x rather than k·(x − ls), adds a torque of RMS
{tq["spring"]["diff_rms"]:.3f} N m (total RMS {tq["spring"]["rms"]:.3f} N m, i.e.
{100 * (tq["spring"]["rms"] / tq["pneumatic"]["rms"] - 1):+.1f} %); a Hooke spring of
the same k adds only {tq["hooke"]["diff_rms"]:.4f} N m. So at 4 rad/s the claim holds
for the torque. Under the DC motor it hardly matters: the inertia torques grow with
θ̇² (about 65² / 4² ≈ 260 times) while the spring's do not, and the mean speed over
[0.8, 1.4] s is {pp["omega_avg_late"]:.3f} rad/s (pneumatic) vs
{sp["omega_avg_late"]:.3f} rad/s (spring), speed fluctuation {pp["omega_fluct"]:.4f} vs
{sp["omega_fluct"]:.4f}, peak current {pp["current_peak"]:.2f} vs
{sp["current_peak"]:.2f} A (plastic impacts). With k = 100 N/m we cannot see the
"faster responses" of the pneumatic model in the startup: the two startups differ by
{abs(pp["t_reach"] - sp["t_reach"]) * 1e3:.1f} ms in the time to reach the mean speed.

## The numbers

{_markdown_table(rows)}
## Choices we made (MODEL.md)

- **Impacts**: plastic by default; the continuous law is shown for comparison.
  Even at constant speed the plastic law needs angular impulses from the drive at
  each stage change ({kin_loss:.3f} J per revolution at 4 rad/s, not drawn in the
  torque plot).
- **Friction**: the paper lists μ = 0.1 but never uses it; we apply Coulomb
  friction μ m4 g to the slider in stage 3 (smoothed with tanh, v_ε = 1 mm/s).
- **Energies**: two terms of the paper's printed energies are wrong and we use
  the derivation instead: eq. (26) drops the translation of rod CD's centre
  (m3 l3² φ̇²/8 when D is held) and one cross term of eq. (27) has the wrong sign.
  Eq. (30)'s "Ta" is the rotor's energy (eq. 28).
- **Cylinder**: a uniform rod of its current length (eq. 27); its own stretching
  energy is left out, as in the paper.
"""
    path = out / "report.md"
    path.write_text(text, encoding="utf-8")
    return str(path)


# --------------------------------------------------------------------- main


def reproduce(out_dir: str, quick: bool = False, *, echo: bool = True) -> dict:
    """Run the paper's section 5 and write, into ``out_dir``: fig5.png/.svg
    (Fig. 5a–d), fig6.png/.svg (Fig. 6a–b, pneumatic), fig6_spring.png/.svg,
    torque.png/.svg, table.md, table.csv and report.md.

    ``quick=True`` samples more coarsely (for tests). ``echo`` prints the
    table to stdout. Returns ``{"rows": [...], "files": [...], "out_dir": ...,
    "seconds": {...}}``; each row has key, quantity, unit, paper, ours, diff
    (ours − paper, NaN where the paper gives no number) and note.
    """
    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    p = Params()
    runs = _runs(p, quick)
    stats = {k: _startup(v) for k, v in runs.items() if k.startswith("dc_")}

    base = runs["kin_pneumatic"]
    one = base.t <= 2 * math.pi / OMEGA + 1e-12
    tq = {}
    for cyl in ("pneumatic", "spring", "hooke"):
        r = runs[f"kin_{cyl}"]
        diff = r.torque[one] - base.torque[one]
        tq[cyl] = {
            "rms": float(r.metrics["torque_rms"]),
            "diff_rms": float(np.sqrt(np.mean(diff**2))),
        }

    rows = _table(p, runs, stats, tq)
    t_sim = time.perf_counter() - t0
    files = []
    files += _fig5(runs, out)
    files += _fig6(runs, out, "pneumatic", "fig6", stats)
    files += _fig6(runs, out, "spring", "fig6_spring", stats)
    files += _torque_fig(runs, out, tq)
    files += _write_tables(rows, out)
    files.append(_report(rows, runs, stats, tq, out))
    seconds = {"simulate": t_sim, "total": time.perf_counter() - t0, "runs": runs["seconds"]}
    if echo:
        print(_text_table(rows))
        print(f"\nwrote {len(files)} files to {out} in {seconds['total']:.1f} s")
    return {"rows": rows, "files": files, "out_dir": str(out), "seconds": seconds}
